//! `study-observer` (issue 8): the reduced study runs end to end and writes its files, the
//! same bytes serial and parallel; the analysis computes known main effects; and the
//! conclusions paragraph follows the numbers (synthetic tables naming different factors).
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests may unwrap.

use std::collections::BTreeMap;

use experiments::study::analysis::{self, conclusions, factorial_effects};
use experiments::study::factor2::{Factor2Cell, Factor2Results};
use experiments::study::stats::Estimate;
use experiments::study::{
    Cell, CellResult, CellStats, Factor, GainSelection, Method, Mode, ParameterError,
    PlantFriction, RunStatus, StudyDesign, StudyResults, classify, factor2, output, run_study,
};

fn files(dir: &std::path::Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| !p.file_name().unwrap().to_string_lossy().starts_with('.'))
        .map(|p| {
            (p.file_name().unwrap().to_string_lossy().into_owned(), std::fs::read(&p).unwrap())
        })
        .collect()
}

#[test]
fn reduced_study_runs_and_is_deterministic_serial_vs_parallel() {
    let design = StudyDesign::reduced(6.0);
    let parallel = run_study(&design, true, &|| {}).unwrap();
    let serial = run_study(&design, false, &|| {}).unwrap();
    assert_eq!(parallel, serial);
    // Every cell has every method, and the factorial has all 32 masks.
    assert_eq!(parallel.factorial.len(), 32);
    for r in
        parallel.one_factor.iter().map(|(_, r)| r).chain(parallel.factorial.iter().map(|(_, r)| r))
    {
        for m in Method::ALL {
            assert_eq!(r.methods[&m].j.len(), design.report_seeds.len());
        }
    }
    assert_eq!(parallel.factor2.cells.len(), parallel.factor2.gains.len() * 2 * 5);
    // The gain was chosen on the selection seeds only.
    for r in &parallel.selection.cells {
        assert_eq!(r.methods[&Method::Observer].seeds, design.selection_seeds);
        assert_eq!(r.velocity[&Method::Observer].seeds, design.selection_seeds);
    }
    let base = std::env::temp_dir().join(format!("study-test-{}", std::process::id()));
    let (a, b) = (base.join("parallel"), base.join("serial"));
    let md_a = output::write_study(&a, &parallel, "study-observer/").unwrap();
    let md_b = output::write_study(&b, &serial, "study-observer/").unwrap();
    assert_eq!(md_a, md_b);
    let (fa, fb) = (files(&a), files(&b));
    for name in [
        "study-cells.csv",
        "factor2.csv",
        "study.json",
        "study.md",
        "j-vs-sample-period.png",
        "j-vs-gain.svg",
        "j-vs-parameter-error.svg",
        "factor2.png",
    ] {
        assert!(fa.contains_key(name), "{name} missing");
    }
    assert_eq!(fa, fb, "serial and parallel studies wrote different bytes");
    // The report section carries the generated conclusions and links the figures.
    let text = conclusions(&analysis::analyse(&parallel));
    assert!(md_a.contains(&text));
    assert!(md_a.contains("study-observer/j-vs-sample-period.png"));
    let json: serde_json::Value = serde_json::from_slice(&fa["study.json"]).unwrap();
    assert_eq!(json["conclusions"].as_str().unwrap(), text);
    // CSV: a header and one row per (cell, mode, method).
    let csv = String::from_utf8(fa["study-cells.csv"].clone()).unwrap();
    let rows = csv.lines().count() - 1;
    let modes = |r: &CellResult| if r.velocity.is_empty() { 1 } else { 2 };
    let want: usize = parallel.selection.cells.iter().map(|r| 3 * modes(r)).sum::<usize>()
        + parallel.one_factor.iter().map(|(_, r)| 3 * modes(r)).sum::<usize>()
        + 32 * 3;
    assert_eq!(rows, want);
    assert!(csv.lines().next().unwrap().contains("status_0"));
    // The factorial tables have no empty column (other tables may: the gain table shows
    // "-" where every run at a gain was unstable, as the lab's gain is in these 6 s runs).
    let md = String::from_utf8(fa["study.md"].clone()).unwrap();
    let factorial = md.split("### Effect of each factor on the gap").nth(1).expect("section");
    let factorial = factorial.split("\n### ").next().unwrap_or_default();
    assert!(factorial.contains("| interaction |"), "{md}");
    assert!(!factorial.contains("| - | - |"), "{md}");
    std::fs::remove_dir_all(&base).unwrap();
}

/// A deterministic zero-mean "noise" in −0.5 … 0.5 per seed.
fn wobble(seed: u64, salt: u64) -> f64 {
    // splitmix64 of (seed, salt)
    let mut z = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ salt.wrapping_mul(0xD1B5_4A32_D192_ED03);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z % 1_000_000) as f64 / 1_000_000.0 - 0.5
}

type JFn<'a> = &'a dyn Fn(&Cell, Method, Mode, u64) -> Option<f64>;

fn cell_result(c: &Cell, seeds: &[u64], velocity: bool, j: JFn<'_>) -> CellResult {
    let map = |mode: Mode| {
        let none: Vec<Option<f64>> = seeds.iter().map(|&s| j(c, Method::None, mode, s)).collect();
        Method::ALL
            .iter()
            .map(|&m| {
                let v: Vec<Option<f64>> = seeds.iter().map(|&s| j(c, m, mode, s)).collect();
                let reference: &[Option<f64>] = if m == Method::None { &[] } else { &none };
                (m, CellStats::from_runs(seeds.to_vec(), v, reference))
            })
            .collect()
    };
    let vel = if velocity { map(Mode::Velocity) } else { BTreeMap::default() };
    CellResult::new(*c, map(Mode::Position), vel)
}

/// Study results made of `j` on the full design's cells and seeds.
fn synthetic(j: JFn<'_>) -> StudyResults {
    let design = StudyDesign::full();
    let sel: Vec<CellResult> = design
        .gain_cells()
        .iter()
        .map(|c| cell_result(c, &design.selection_seeds, true, j))
        .collect();
    let best_gain = GainSelection::choose(&sel, design.baseline.gain);
    let one_factor = design
        .one_factor_cells()
        .into_iter()
        .map(|(f, c)| {
            let v = matches!(f, None | Some(Factor::Gain));
            (f, cell_result(&c, &design.report_seeds, v, j))
        })
        .collect();
    let ideal = Cell { gain: best_gain, ..design.ideal };
    let factorial = design
        .factorial_cells(&ideal)
        .into_iter()
        .map(|(m, c)| (m, cell_result(&c, &design.report_seeds, false, j)))
        .collect();
    StudyResults {
        lab_sigma0: 2.0,
        lab_integral_rate: 3.0,
        selection: GainSelection { cells: sel, best_gain },
        one_factor,
        ideal,
        factorial,
        factor2: Factor2Results::default(),
        design,
    }
}

/// Which factors of `c` are at their ideal level (of the full design).
fn ideal_bits(c: &Cell) -> [bool; 5] {
    let i = StudyDesign::full().ideal;
    [
        c.sample_period == i.sample_period,
        c.noise == i.noise,
        c.plant == PlantFriction::Dahl,
        c.parameters == i.parameters,
        c.gain != 1.0,
    ]
}

/// An additive synthetic lab: `J_ffb = 0.5`, `J_none = 1.25`, `J_obs = 0.5 + g0 + Σ effects
/// at their ideal level + noise·wobble`, velocity mode `J = 2 × J_pos`.
fn additive_lab(
    g0: f64,
    effects: [f64; 5],
    noise: f64,
) -> impl Fn(&Cell, Method, Mode, u64) -> Option<f64> {
    move |c, m, mode, s| {
        let scale = if mode == Mode::Velocity { 2.0 } else { 1.0 };
        let j = match m {
            Method::None => 1.25,
            Method::FrictionFeedback => 0.5 + 0.01 * wobble(s, 1),
            Method::Observer => {
                let bits = ideal_bits(c);
                0.5 + g0
                    + (0..5).filter(|&i| bits[i]).map(|i| effects[i]).sum::<f64>()
                    + noise * wobble(s, 2)
            }
        };
        Some(scale * j)
    }
}

fn text_of(r: &StudyResults) -> String {
    conclusions(&analysis::analyse(r))
}

#[test]
fn stability_rule() {
    assert_eq!(classify(None, Some(1.0)), RunStatus::Diverged);
    assert_eq!(classify(Some(11.0), Some(1.0)), RunStatus::Unstable);
    assert_eq!(classify(Some(9.0), Some(1.0)), RunStatus::Stable);
    assert_eq!(classify(Some(f64::NAN), Some(1.0)), RunStatus::Unstable);
    assert_eq!(classify(Some(100.0), None), RunStatus::Stable);
    let s = CellStats::from_runs(
        vec![0, 1, 2],
        vec![Some(1.0), Some(50.0), None],
        &[Some(1.0), Some(1.0), Some(1.0)],
    );
    assert_eq!((s.unstable, s.diverged), (1, 1));
    assert_eq!(s.estimate.unwrap().n, 1);
    assert_eq!(s.mean(), Some(1.0));
}

#[test]
fn main_effects_have_standard_errors_from_per_seed_effects() {
    let effects = [-0.1, 0.02, -0.3, 0.05, -0.01];
    let per_seed: Vec<BTreeMap<u32, f64>> = (0..8u64)
        .map(|s| {
            (0..32u32)
                .map(|m| {
                    let g = 0.5
                        + (0..5).filter(|i| m & (1 << i) != 0).map(|i| effects[i]).sum::<f64>()
                        // Seed-level noise on the mask-31 cell only: effects vary by seed.
                        + if m == 31 { 0.05 * wobble(s, 3) } else { 0.0 };
                    (m, g)
                })
                .collect()
        })
        .collect();
    let (fx, inter) = factorial_effects(&per_seed);
    for (e, want) in fx.iter().zip(effects) {
        let m = e.main_effect.unwrap();
        assert_eq!(m.n, 8);
        assert!(m.se.unwrap() > 0.0, "{e:?}");
        assert!((m.mean - want).abs() < 0.05 / 16.0 + 1e-12, "{e:?}");
        assert!((e.alone.unwrap().mean - want).abs() < 1e-12);
        assert_eq!(e.pairs, 16 * 8);
    }
    assert_eq!(inter.len(), 10);
    // A pure h × plant interaction is found, with the right sign and significant.
    let g: Vec<BTreeMap<u32, f64>> = (0..8u64)
        .map(|s| {
            (0..32u32)
                .map(|m| {
                    (
                        m,
                        0.5 + 0.01 * wobble(s, m.into())
                            - if m & 0b101 == 0b101 { 0.4 } else { 0.0 },
                    )
                })
                .collect()
        })
        .collect();
    let (_, inter) = factorial_effects(&g);
    let i =
        inter.iter().max_by(|a, b| a.effect.mean.abs().total_cmp(&b.effect.mean.abs())).unwrap();
    assert_eq!((i.a, i.b), (Factor::SamplePeriod, Factor::PlantFriction));
    assert!((i.effect.mean + 0.2).abs() < 0.01);
    assert!(i.effect.significant());
}

#[test]
fn baseline_sentence_follows_the_sign_and_interval_of_the_gap() {
    let trails = text_of(&synthetic(&additive_lab(0.3, [0.0; 5], 0.02)));
    assert!(
        trails.contains("the observer trails friction feedback (the interval excludes 0)"),
        "{trails}"
    );
    let ahead = text_of(&synthetic(&additive_lab(-0.3, [0.0; 5], 0.02)));
    assert!(
        ahead.contains("the observer is ahead of friction feedback, unlike the rig"),
        "{ahead}"
    );
    // A gap of 0.01 with a spread of 0.5: the interval includes 0.
    let none = text_of(&synthetic(&additive_lab(0.01, [0.0; 5], 0.5)));
    assert!(none.contains("at the baseline the observer does not lose"), "{none}");
    assert!(
        !none.contains("the observer trails friction feedback (the interval excludes 0)"),
        "{none}"
    );
    // The quoted interval is the estimate's.
    let a = analysis::analyse(&synthetic(&additive_lab(0.3, [0.0; 5], 0.02)));
    assert!(trails.contains(&a.baseline_gap.unwrap().text(3, true)), "{trails}");
    // Its size relative to friction feedback's J is quoted beside the rig's.
    let ffb = a.baseline_j[&Method::FrictionFeedback].unwrap().mean;
    let pct = 100.0 * a.baseline_gap.unwrap().mean / ffb;
    assert!((55.0..65.0).contains(&pct), "{pct}");
    let want = format!("{pct:.0} % of friction feedback's J (rig: +0.543, 106 %)");
    assert!(trails.contains(&want), "{trails}");
}

#[test]
fn effect_sentences_name_significant_factors_with_their_direction() {
    // The plant's mismatch moves the gap in the observer's favour, the parameters against it.
    let r = synthetic(&additive_lab(0.3, [0.0, 0.0, -0.4, 0.2, 0.0], 0.02));
    let text = text_of(&r);
    let plant = format!("{} moves it in the observer's favour", Factor::PlantFriction.name());
    let params =
        format!("{} moves it in friction feedback's favour", Factor::ParameterError.name());
    assert!(text.contains(&plant), "{text}");
    assert!(text.contains(&params), "{text}");
    assert!(text.contains("significantly for 2 factor(s)"), "{text}");
    // Flip the signs: the words flip.
    let text = text_of(&synthetic(&additive_lab(0.3, [0.0, 0.0, 0.4, -0.2, 0.0], 0.02)));
    assert!(
        text.contains(&format!(
            "{} moves it in friction feedback's favour",
            Factor::PlantFriction.name()
        )),
        "{text}"
    );
    assert!(
        text.contains(&format!(
            "{} moves it in the observer's favour",
            Factor::ParameterError.name()
        )),
        "{text}"
    );
    // Effects far below the seed spread: nothing is significant. The wobble of the observer
    // is the same in every cell of a seed, so paired effects cancel it: use a per-cell noise.
    let noisy = |c: &Cell, m: Method, mode: Mode, s: u64| {
        let base = additive_lab(0.3, [0.0, 0.0, 0.001, 0.0, 0.0], 0.0)(c, m, mode, s)?;
        let salt = (c.sample_period * 1e4) as u64
            + (c.noise * 10.0) as u64
            + c.gain.to_bits() % 97
            + c.plant as u64 * 3
            + u64::from(c.parameters == ParameterError::Identified) * 7;
        Some(base + if m == Method::Observer { 0.5 * wobble(s, salt) } else { 0.0 })
    };
    let text = text_of(&synthetic(&noisy));
    assert!(
        text.contains("no main effect on the gap is significant") || !text.contains("moves it in"),
        "{text}"
    );
}

#[test]
fn interaction_sentence_says_significant_only_when_the_interval_excludes_zero() {
    let with = |size: f64| {
        move |c: &Cell, m: Method, mode: Mode, s: u64| {
            let base = additive_lab(0.3, [0.0, 0.0, -0.05, 0.0, 0.0], 0.0)(c, m, mode, s)?;
            let b = ideal_bits(c);
            // A crossed interaction: +size where h and plant are both ideal or both not.
            let extra = match (m, b[0] == b[2]) {
                (Method::Observer, true) => size,
                (Method::Observer, false) => -size,
                _ => 0.0,
            };
            Some(base + extra + 0.01 * wobble(s, u64::from(b[0]) + 2 * u64::from(b[2])))
        }
    };
    let text = text_of(&synthetic(&with(-0.2)));
    assert!(text.contains("The largest two-factor interaction, h × plant"), "{text}");
    assert!(text.contains(", significant, and larger than every main effect"), "{text}");
    let text = text_of(&synthetic(&with(0.0)));
    assert!(text.contains("not significant"), "{text}");
}

#[test]
fn parameter_sentence_compares_true_and_identified_the_right_way_round() {
    // True parameters (e = 0) worse by 0.2 than identified.
    let lab = |worse: f64| {
        move |c: &Cell, m: Method, mode: Mode, s: u64| {
            let base = additive_lab(0.1, [0.0; 5], 0.02)(c, m, mode, s)?;
            let truth = c.parameters == ParameterError::Relative { error: 0.0 };
            Some(base + if m == Method::Observer && truth { worse } else { 0.0 })
        }
    };
    let text = text_of(&synthetic(&lab(0.2)));
    assert!(
        text.contains("the true parameters make the observer worse than the identified ones"),
        "{text}"
    );
    let text = text_of(&synthetic(&lab(-0.2)));
    assert!(
        text.contains("the true parameters make the observer better than the identified ones"),
        "{text}"
    );
    let text = text_of(&synthetic(&lab(0.0)));
    assert!(
        text.contains("no significant difference between true and identified parameters"),
        "{text}"
    );
}

#[test]
fn gain_is_chosen_on_the_selection_seeds_and_unstable_levels_are_excluded() {
    // Observer J against the gain multiple: best at ×3 on the selection seeds, at ×9 on the
    // report seeds; ×27 and ×81 leave the stability region (J ≫ no compensation's) in velocity
    // mode (×27) and in both modes (×81).
    let lab = |c: &Cell, m: Method, mode: Mode, s: u64| {
        let base = additive_lab(0.1, [0.0; 5], 0.01)(c, m, mode, s)?;
        if m != Method::Observer {
            return Some(base);
        }
        let selection = s < 8;
        let bonus = match (c.gain, selection) {
            (g, true) if (g - 3.0).abs() < 1e-9 => -0.2,
            (g, false) if (g - 9.0).abs() < 1e-9 => -0.2,
            _ => 0.0,
        };
        let unstable = (c.gain - 81.0).abs() < 1e-9
            || ((c.gain - 27.0).abs() < 1e-9 && mode == Mode::Velocity);
        Some(if unstable { 300.0 } else { base + bonus })
    };
    let r = synthetic(&lab);
    assert_eq!(r.selection.best_gain, 3.0);
    let a = analysis::analyse(&r);
    let text = conclusions(&a);
    assert!(
        text.contains("chosen on the selection seeds")
            && text.contains("× 3 of the lab's integral rate"),
        "{text}"
    );
    assert!(
        text.contains("left the stability region")
            && text.contains("× 27 (0 of 8 seeds in position mode, 8 of 8 in velocity mode)")
            && text.contains("× 81 (8 of 8"),
        "{text}"
    );
    // An unstable level is not "falling behind as on the rig".
    let trailing = text.split("trails friction feedback significantly").nth(1).unwrap_or("");
    let trailing = &trailing[..trailing.find('.').unwrap_or(trailing.len())];
    assert!(!trailing.contains("gain × 81"), "{text}");
    // And the figure marks it instead of stretching the axis to 300.
    let figs = output::figures(&r);
    let (_, gain_fig) = figs.iter().find(|(s, _)| *s == "j-vs-gain").unwrap();
    for p in &gain_fig.panels {
        let max = p
            .series
            .iter()
            .filter(|s| s.style != experiments::plot::LineStyle::OffScale)
            .flat_map(|s| s.y.iter().copied())
            .filter(|y| y.is_finite())
            .fold(0.0f64, f64::max);
        assert!(max < 10.0, "{max}");
        assert!(p.series.iter().any(|s| s.style == experiments::plot::LineStyle::OffScale));
    }
    // The mean over the report seeds never includes an unstable run.
    let level = a.gain.level(81.0).unwrap();
    assert!(level.position.is_none() && level.lost_position == 8);
}

#[test]
fn one_factor_sentence_lists_only_significant_stable_levels() {
    let lab = |c: &Cell, m: Method, mode: Mode, s: u64| {
        let base = additive_lab(0.0, [0.0; 5], 0.01)(c, m, mode, s)?;
        let slow = c.sample_period == 0.02;
        Some(base + if m == Method::Observer && slow { 0.3 } else { 0.0 })
    };
    let text = text_of(&synthetic(&lab));
    assert!(text.contains("trails friction feedback significantly at h = 20 ms"), "{text}");
    assert!(!text.contains("at h = 5 ms ("), "{text}");
}

fn factor2_table(f: &dyn Fn(f64, f64, &str, u64) -> Option<f64>) -> Factor2Results {
    let gains = vec![0.5, 0.6, 0.75, 1.0];
    let seeds: Vec<u64> = (8..16).collect();
    let mut cells = Vec::new();
    for &g in &gains {
        for &fac in &factor2::FACTORS {
            let none: Vec<Option<f64>> = seeds.iter().map(|&s| f(g, fac, "lab-none", s)).collect();
            for m in factor2::METHODS {
                let j: Vec<Option<f64>> = seeds.iter().map(|&s| f(g, fac, m, s)).collect();
                let reference: &[Option<f64>] = if m == "lab-none" { &[] } else { &none };
                cells.push(Factor2Cell {
                    actuator_gain: g,
                    factor: fac,
                    method: m.to_owned(),
                    stats: CellStats::from_runs(seeds.clone(), j, reference),
                });
            }
        }
    }
    Factor2Results { lab_gain: 0.6, gains, cells }
}

#[test]
fn factor2_argues_from_the_pendulum_staying_up_first() {
    // Loop gain g·f below 0.9: the pendulum falls; else J = |g f − 1| + 0.1.
    let matched = factor2_table(&|g, f, _, s| {
        (g * f >= 0.9).then(|| (g * f - 1.0).abs() + 0.1 + 0.001 * wobble(s, 5))
    });
    let v = factor2::verdicts(&matched);
    let lab = v.iter().find(|x| x.actuator_gain == 0.6).unwrap();
    assert!(lab.factor_keeps_it_up());
    assert_eq!(lab.falls_without, (40, 40));
    let text = factor2::conclusions(&matched);
    assert!(
        text.contains(
            "as in the thesis, the bare state feedback (lab-none) needs the factor 2 to keep the pendulum upright with the lab's actuator gain 0.6 (without it, it falls in 8 of 8 runs)"
        ),
        "{text}"
    );
    assert!(text.contains("it falls in 40 of 40 runs without it (lab-none 8 of 8, "), "{text}");
    // Only the observer falls without the factor: the need is reproduced only in part, and
    // the sentence names the method that falls.
    let observer_only = factor2_table(&|g, f, m, s| {
        (m != "lab-dahl-observer" || g * f >= 0.9).then(|| 1.0 / (g * f) + 0.001 * wobble(s, 7))
    });
    let text = factor2::conclusions(&observer_only);
    assert!(text.contains("reproduces the thesis's need for the factor 2 only in part"), "{text}");
    assert!(text.contains("stays up without it in 8 of 8 runs"), "{text}");
    assert!(text.contains("(lab-dahl-observer 8 of 8)"), "{text}");
    assert!(!text.contains("as in the thesis"), "{text}");
    // Nothing ever falls: the lab does not reproduce the need, whatever J does.
    let upright = factor2_table(&|g, f, _, s| Some(1.0 / (g * f) + 0.001 * wobble(s, 6)));
    let text = factor2::conclusions(&upright);
    assert!(text.contains("does not reproduce the thesis's need for the factor 2"), "{text}");
    assert!(text.contains("the pendulum stays up with and without the factor 2"), "{text}");
    // J falls with the loop gain: the factor lowers J significantly for every method.
    assert!(
        text.contains("lowers J significantly (paired, 95 %) for lab-none, lab-static"),
        "{text}"
    );
    assert!(text.contains("raises it for no method"), "{text}");
    let v = factor2::verdicts(&upright);
    assert!(v.iter().all(|g| g.lowers.len() == 5 && g.raises.is_empty()));
}

mod properties {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        /// Any additive design (same on every seed): main effects and alone effects
        /// recovered, no interaction; a constant shift of every gap changes nothing.
        #[test]
        fn additive_designs_are_decomposed_exactly(
            g0 in 0.05..2.0f64,
            e in prop::array::uniform5(-1.0..1.0f64),
            shift in -1.0..1.0f64,
        ) {
            let gaps = |sh: f64| -> Vec<BTreeMap<u32, f64>> {
                (0..3).map(|_| (0..32u32).map(|m| (m, sh + g0 + (0..5).filter(|i| m & (1 << i) != 0).map(|i| e[i]).sum::<f64>())).collect()).collect()
            };
            let (fx, inter) = factorial_effects(&gaps(0.0));
            let (fs, _) = factorial_effects(&gaps(shift));
            for i in 0..5 {
                prop_assert!((fx[i].main_effect.unwrap().mean - e[i]).abs() < 1e-9);
                prop_assert!((fx[i].alone.unwrap().mean - e[i]).abs() < 1e-9);
                prop_assert!((fs[i].main_effect.unwrap().mean - e[i]).abs() < 1e-9);
            }
            for i in inter {
                prop_assert!(i.effect.mean.abs() < 1e-9);
            }
        }

        /// Mean within the range of the stable runs, se non-negative, statuses counted, and
        /// the interval contains the mean.
        #[test]
        fn cell_stats_invariants(j in prop::collection::vec(prop::option::of(0.0..30.0f64), 1..12)) {
            let none = vec![Some(1.0); j.len()];
            let seeds: Vec<u64> = (0..j.len() as u64).collect();
            let s = CellStats::from_runs(seeds, j.clone(), &none);
            let ok: Vec<f64> = j.iter().filter_map(|x| *x).filter(|x| *x <= 10.0).collect();
            prop_assert_eq!(s.diverged, j.iter().filter(|x| x.is_none()).count());
            prop_assert_eq!(s.unstable, j.iter().filter(|x| x.is_some_and(|x| x > 10.0)).count());
            match s.estimate {
                None => prop_assert!(ok.is_empty()),
                Some(e) => {
                    let lo = ok.iter().copied().fold(f64::INFINITY, f64::min);
                    let hi = ok.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                    prop_assert!(e.mean >= lo - 1e-12 && e.mean <= hi + 1e-12);
                    if let (Some(se), Some(l), Some(h)) = (e.se, e.lo, e.hi) {
                        prop_assert!(se >= 0.0 && l <= e.mean && e.mean <= h);
                    }
                    let _ = Estimate::of(&ok);
                }
            }
        }
    }
}
