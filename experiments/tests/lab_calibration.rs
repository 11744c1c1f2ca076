//! The calibrated virtual lab (issue 12): the stored calibration is what the code produces,
//! the `lab-*` scenarios use it, and the §7 evidence is met — or missed exactly as the
//! experiments README documents — on runs whose outputs these tests read.
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests may unwrap.

use experiments::calibration::evidence::{self, Held, ORDER};
use experiments::calibration::{self, Settings};
use experiments::lab::{self, THESIS_J, calibrated, family};
use experiments::{registry, scenario};

fn stored() -> serde_json::Value {
    calibration::stored().expect("the stored calibration parses and is of this version")
}

/// The evidence items the calibrated lab misses on the report seeds, as the experiments
/// README's prose states them (its tables are generated; this list keeps the prose true).
const DOCUMENTED_MISSES: &[&str] = &["j-ffb", "ordering", "velocity-upright"];

/// Methods outside the 20 % band in `furuta run lab-*-pos` (the registry's seed), and the
/// pairs in the thesis's order there, as the README states them.
const DOCUMENTED_BAND_MISSES: &[&str] = &["lab-ffb"];
const DOCUMENTED_PAIRS: usize = 9;

#[test]
fn stored_best_vector_is_the_compiled_one() {
    let v = stored();
    let best: Vec<f64> = v["best"]
        .as_array()
        .expect("best is an array")
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect();
    // The JSON parser reads the last bit of a float up to one rounding.
    assert_eq!(best.len(), family::DIM);
    for (a, b) in best.iter().zip(lab::calibrated::BEST) {
        assert!((a - b).abs() <= 4.0 * f64::EPSILON * b.abs(), "{a} vs {b}");
    }
    assert_eq!(v["parameters"].as_array().map(Vec::len), Some(family::DIM));
}

#[test]
fn reduced_budget_fingerprint_is_what_the_code_produces() {
    let got = calibration::reduced_fingerprint(true).unwrap();
    assert_eq!(v_str(&stored(), "fingerprint_reduced"), got);
}

fn v_str(v: &serde_json::Value, k: &str) -> String {
    v[k].as_str().unwrap_or_default().to_owned()
}

#[test]
fn lab_scenarios_use_the_calibrated_member() {
    let m = calibrated();
    for (stem, _) in THESIS_J {
        for mode in ["pos", "vel"] {
            let s = registry::find(&format!("{stem}-{mode}")).unwrap();
            assert_eq!(s.rig, Some(m.rig()), "{stem}-{mode}");
            assert_eq!(s.friction, m.friction());
            assert_eq!(s.sensors, m.sensors());
            assert_eq!(s.actuator, m.actuator());
        }
    }
}

#[test]
fn evidence_on_the_report_seeds_is_as_stored_and_documented() {
    let settings = Settings::full(0);
    let sim = calibration::sim_amplitude(settings.horizon).unwrap();
    let (runs, k) = calibration::run_member_with(
        &calibrated(),
        &settings.report_seeds,
        settings.horizon,
        true,
        calibration::ObserverGain::Fixed(calibrated::OBSERVER_GAIN),
        settings.velocity_upright_in_cost,
    )
    .unwrap();
    assert_eq!(k, calibrated::OBSERVER_GAIN);
    assert_eq!(registry::LAB_OBSERVER_GAIN, calibrated::OBSERVER_GAIN);
    let items = evidence::evaluate(&runs, sim, Held::None);
    let v = stored();
    let stored_items = v["report"]["evidence"].as_array().unwrap();
    assert_eq!(items.len(), stored_items.len());
    for (i, s) in items.iter().zip(stored_items) {
        println!(
            "{:<18} {:>10.4} vs {:<8.4} margin {:+.4} met {}",
            i.id, i.value, i.target, i.margin, i.met
        );
        assert_eq!(s["id"].as_str(), Some(i.id.as_str()));
        assert_eq!(s["met"].as_bool(), Some(i.met), "{}", i.id);
        if let Some(x) = s["value"].as_f64() {
            assert!((x - i.value).abs() <= 1e-9 * x.abs().max(1.0), "{}: {x} vs {}", i.id, i.value);
        }
    }
    let missed: Vec<&str> = items.iter().filter(|i| !i.met).map(|i| i.id.as_str()).collect();
    assert_eq!(missed, DOCUMENTED_MISSES, "the README's list of missed evidence is stale");
}

/// The §7 procedure checks the calibrated lab misses, as the experiments README states them.
const DOCUMENTED_PROCEDURE_MISSES: &[&str] = &["factor-2", "velocity-upright"];

#[test]
fn procedure_checks_on_the_report_seeds_are_as_stored_and_documented() {
    let settings = Settings::full(0);
    let checks = calibration::procedure_checks(
        &calibrated(),
        calibrated::OBSERVER_GAIN,
        &settings.report_seeds,
        settings.horizon,
        true,
    )
    .unwrap();
    let v = stored();
    let stored_checks: Vec<calibration::ProcedureCheck> =
        serde_json::from_value(v["checks"].clone()).unwrap();
    assert_eq!(checks, stored_checks);
    let ids: Vec<&str> = checks.iter().map(|c| c.id.as_str()).collect();
    assert_eq!(ids, ["pi-ramp", "factor-2", "velocity-upright"]);
    for c in &checks {
        println!("{:<10} fell {} of {} met {}", c.id, c.fallen, c.runs, c.met());
        let methods = if c.id == "velocity-upright" { 5 } else { 1 };
        assert_eq!(c.runs, methods * settings.report_seeds.len());
    }
    let missed: Vec<&str> = checks.iter().filter(|c| !c.met()).map(|c| c.id.as_str()).collect();
    assert_eq!(missed, DOCUMENTED_PROCEDURE_MISSES, "the README's list is stale");
    // The ramped PI of the registry stays up on the same seeds: the ramp is what holds it.
    let (runs, _) = calibration::run_member(
        &calibrated(),
        &settings.report_seeds[..2],
        settings.horizon,
        true,
        calibration::ObserverGain::Fixed(calibrated::OBSERVER_GAIN),
    )
    .unwrap();
    assert!(runs.iter().all(|r| r.j[2].is_some()), "the ramped PI fell");
}

#[test]
fn tuning_the_observer_gain_lowers_its_j_by_about_a_fifth() {
    // README: at today's k = 1.5 the calibrated member's observer is within 10 % of the
    // thesis's 1.055; at its tuned gain its J is at least 15 % lower (about a fifth).
    let settings = Settings::full(0);
    let run = |k: f64| {
        let (runs, _) = calibration::run_member(
            &calibrated(),
            &settings.report_seeds,
            settings.horizon,
            true,
            calibration::ObserverGain::Fixed(k),
        )
        .unwrap();
        evidence::mean_j(&runs)[4]
    };
    let (today, tuned) = (run(registry::TODAY_LAB_OBSERVER_GAIN), run(calibrated::OBSERVER_GAIN));
    println!(
        "k = 1.5: {today:?}; tuned: {tuned:?}; {:.1} % lower",
        100.0 * (1.0 - tuned.0 / today.0)
    );
    assert!((today.0 / 1.055 - 1.0).abs() < 0.1, "{today:?}");
    assert!(tuned.0 < 0.85 * today.0, "{tuned:?} vs {today:?}");
}

#[test]
fn readme_section_is_generated_from_the_stored_calibration() {
    let cal = calibration::parse(calibration::STORED).unwrap();
    let readme = include_str!("../README.md");
    let regenerated = calibration::with_readme_section(readme, &cal).expect("markers present");
    assert!(
        regenerated == readme,
        "experiments/README.md's calibration section is stale: run `cargo xtask calibrate-lab --from experiments/data/lab-calibration.json`"
    );
    // The prose's claims: the pairs and the J within the band on the report seeds.
    let pairs = cal.report.pairs_in_order;
    assert!(readme.contains(&format!("{pairs} of the 10 method pairs")), "pairs {pairs}");
    let outside: Vec<&str> = cal
        .report
        .j
        .iter()
        .filter(|m| m.deviation_pct.abs() > 20.0)
        .map(|m| m.method.as_str())
        .collect();
    assert_eq!(outside, ["lab-ffb"], "the README says only friction feedback misses the band");
}

#[test]
fn furuta_run_of_the_five_lab_scenarios_meets_the_band_and_order_as_documented() {
    let specs: Vec<_> =
        THESIS_J.iter().map(|(s, _)| registry::find(&format!("{s}-pos")).unwrap()).collect();
    let j: Vec<f64> =
        specs.iter().map(|s| scenario::run(s).unwrap().summary.j.unwrap_or(f64::NAN)).collect();
    let mut band_misses = Vec::new();
    for ((stem, thesis), j) in THESIS_J.iter().zip(&j) {
        println!("{stem}: J = {j:.4} (thesis {thesis})");
        if (j / thesis - 1.0).abs().is_nan() || (j / thesis - 1.0).abs() > 0.2 {
            band_misses.push(*stem);
        }
    }
    let at = |s: &str| j[THESIS_J.iter().position(|(t, _)| *t == s).unwrap()];
    let mut pairs = 0;
    for (a, upper) in ORDER.iter().enumerate() {
        for lower in &ORDER[a + 1..] {
            if at(upper) > at(lower) {
                pairs += 1;
            }
        }
    }
    assert_eq!(band_misses, DOCUMENTED_BAND_MISSES);
    assert_eq!(pairs, DOCUMENTED_PAIRS);
}

#[test]
fn rig_fields_are_bounded_and_unknown_keys_rejected() {
    let bad = lab::RigSpec { dead_zone: 1.0, ..lab::RigSpec::default() };
    let e = bad.check().unwrap_err().to_string();
    assert!(e.contains("rig.dead_zone"), "{e}");
    let nan = lab::RigSpec { delay_fraction: f64::NAN, ..lab::RigSpec::default() };
    assert!(nan.check().is_err());
    assert!(toml::from_str::<lab::RigSpec>("dead_zone = 0.01\nwobble = 1").is_err());
    let ok: lab::RigSpec = toml::from_str("dead_zone = 0.01\ndelay_samples = 1").unwrap();
    assert!(ok.check().is_ok());
    let mut spec = registry::find("lab-none-pos").unwrap();
    spec.rig = Some(bad);
    assert!(scenario::run(&spec).is_err());
}

#[test]
fn a_whole_sample_delay_holds_the_command_back() {
    use furuta_dynamics::{ActuatorParams, FurutaParams, FurutaState, SampledPlant};
    let act = ActuatorParams { gain: 1.0, saturation: None }.check().unwrap();
    let rig = |delay_samples| {
        let spec = lab::RigSpec { delay_samples, ..lab::RigSpec::default() };
        lab::LabRig::new(FurutaParams::lund_2002(), friction_models::NoFriction, spec, act, 10, 0.0)
            .unwrap()
    };
    let (now, late) = (rig(0), rig(1));
    let (mut a, mut b) = (FurutaState::at_rest(0.0), FurutaState::at_rest(0.0));
    now.step_sample(&mut a, 0.1, 0.01).unwrap();
    late.step_sample(&mut b, 0.1, 0.01).unwrap();
    assert!(a.phi_dot.abs() > 1e-6, "{a:?}");
    assert_eq!(b.phi_dot, 0.0, "the delayed command must not act in the first sample");
    late.step_sample(&mut b, 0.0, 0.01).unwrap();
    assert!((b.phi_dot - a.phi_dot).abs() < 1e-12, "it acts one sample later: {a:?} {b:?}");
}

#[test]
fn the_labs_sub_step_count_gives_the_seed_means_of_four_times_as_many() {
    // lab::SUBSTEPS is chosen by a convergence study over seeds (the lab is chaotic: one
    // seed's J moves with any change of the numerics). The calibration keeps a member only
    // if it passes this check on its numerics seeds; here on 16 others: no run falls at
    // SUBSTEPS or 4 × SUBSTEPS, and every method's mean J agrees within 3 combined
    // standard errors plus 2 %.
    let cal = calibration::parse(calibration::STORED).unwrap();
    // Disjoint from the calibration's, report and numerics seeds, and from lab_substeps'.
    let seeds: Vec<u64> = (400..416).collect();
    assert!(seeds.iter().all(|s| !cal.settings.numerics_seeds.contains(s)));
    let check = calibration::numerics_check(
        &calibrated(),
        cal.best_cost,
        calibrated::OBSERVER_GAIN,
        &seeds,
        20.0,
        true,
    )
    .unwrap();
    for (i, (a, b)) in check.coarse.iter().zip(&check.fine).enumerate() {
        println!(
            "{}: {:.4} ± {:.4} ({} fell) vs {:.4} ± {:.4} ({} fell), tolerance {:.4}",
            THESIS_J[i].0,
            a.mean,
            a.se,
            a.fell,
            b.mean,
            b.se,
            b.fell,
            calibration::NumericsCheck::tolerance(a, b)
        );
    }
    assert!(check.passed(), "{}", check.failures());
}

/// The stored best is the member that passed the calibration's numerics check, and every
/// member checked before it failed.
#[test]
fn the_stored_best_passed_the_numerics_check() {
    let cal = calibration::parse(calibration::STORED).unwrap();
    let (last, before) = cal.numerics.split_last().expect("a numerics check");
    assert!(last.passed());
    assert_eq!(last.cost, cal.best_cost);
    assert_eq!(last.seeds, cal.settings.numerics_seeds);
    assert!(before.iter().all(|c| !c.passed() && c.cost <= cal.best_cost));
    // A rejected member is in no ensemble.
    assert!(cal.ensemble.iter().all(|(_, cost)| before.iter().all(|c| c.cost != *cost)));
}

#[test]
fn both_velocity_sources_are_refined_and_reported_as_the_readme_says() {
    let cal = calibration::parse(calibration::STORED).unwrap();
    let sources: Vec<f64> = cal.branches.iter().map(|b| b.analog_velocity).collect();
    assert_eq!(sources, [0.0, 1.0]);
    for b in &cal.branches {
        assert_eq!(b.member.get("analog_velocity"), b.analog_velocity);
        assert!(b.cost >= cal.best_cost, "a branch's best cannot beat the best");
        assert_eq!(b.report.j.len(), 5);
    }
    let of_best = cal.branches.iter().find(|b| b.member == cal.best).expect("best's branch");
    assert_eq!(of_best.cost, cal.best_cost);
    // The README's prose quotes the two branch costs.
    let (enc, ana) = (cal.branches[0].cost, cal.branches[1].cost);
    let readme = include_str!("../README.md").split_whitespace().collect::<Vec<_>>().join(" ");
    let claim =
        format!("the best analog member costs {ana:.1} against the encoder branch's {enc:.1}");
    assert!(readme.contains(&claim), "README should say: {claim}");
}

/// `evidence::with_identification_share` takes the identification phase's `J` from the
/// no-compensation run of the same seed: that run is the identification run, sample for
/// sample, for both model-based methods.
#[test]
fn the_identification_run_is_the_run_without_compensation() {
    let none = scenario::run(&registry::find("lab-none-pos").unwrap()).unwrap();
    for id in ["lab-static-pos", "lab-dahl-observer-pos"] {
        let r = scenario::run(&registry::find(id).unwrap()).unwrap();
        let ident = r.identification_trace.expect("an identification trace");
        assert_eq!(ident.len(), none.trace.len(), "{id}");
        for col in ["t", "theta", "theta_dot", "phi", "phi_dot", "u"] {
            assert_eq!(ident.column(col), none.trace.column(col), "{id}: {col}");
        }
    }
}

/// The calibration under the other reading of the penalty window (README, "Another reading
/// of the penalty window"): its tables are the rendering of its stored result, which is of
/// this family and was made with that reading.
#[test]
fn the_identification_share_calibration_is_rendered_from_its_result() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data");
    let json =
        std::fs::read_to_string(dir.join("lab-calibration-identification-share-0.5.json")).unwrap();
    let cal = calibration::parse(&json).unwrap();
    assert!((cal.settings.identification_share - 0.5).abs() < 1e-15);
    let md = calibration::markdown(&cal);
    let path = dir.join("lab-calibration-identification-share-0.5.md");
    if std::env::var_os("WRITE_IDENTIFICATION_SHARE_MD").is_some() {
        std::fs::write(&path, &md).unwrap();
    }
    assert_eq!(std::fs::read_to_string(&path).unwrap(), md);
    // What the README says of it: a lower cost than the stored calibration's; 10 of 10
    // pairs, the static map below the observer by less than one combined standard error;
    // friction feedback, the Dahl spread and velocity-upright missed; and friction feedback
    // outside the band on both branches.
    let stored_cost = stored()["best_cost"].as_f64().unwrap();
    assert!(cal.best_cost < stored_cost, "{} vs {stored_cost}", cal.best_cost);
    let missed: Vec<&str> =
        cal.report.evidence.iter().filter(|i| !i.met).map(|i| i.id.as_str()).collect();
    assert_eq!(missed, ["j-ffb", "dahl-spread", "velocity-upright"]);
    assert_eq!(cal.report.pairs_in_order, 10);
    let j = |r: &calibration::Report, stem: &str| {
        r.j.iter().find(|m| m.method == stem).map_or((f64::NAN, f64::NAN), |m| (m.mean, m.se))
    };
    let (st, obs) = (j(&cal.report, "lab-static"), j(&cal.report, "lab-dahl-observer"));
    assert!(st.0 < obs.0 && obs.0 - st.0 < st.1.hypot(obs.1), "{st:?} {obs:?}");
    assert_eq!(cal.branches.len(), 2);
    for b in &cal.branches {
        assert!(j(&b.report, "lab-ffb").0 > 1.2 * 0.512, "branch {}", b.analog_velocity);
    }
}
