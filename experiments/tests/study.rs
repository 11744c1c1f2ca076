//! `study-observer` (issues 8, 25): its cells are the registered lab scenarios (bit for bit)
//! with only their factors changed; the reduced study runs end to end and writes its files,
//! the same bytes serial and parallel; the analysis computes known effects (half fraction,
//! Holm); and the conclusions paragraph follows the numbers (synthetic tables).
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests may unwrap.

use std::collections::BTreeMap;

use experiments::study::analysis::{self, conclusions, factorial_effects};
use experiments::study::factor2::{Factor2Cell, Factor2Results};
use experiments::study::stats::Estimate;
use experiments::study::{
    Cell, CellResult, CellStats, Factor, Method, Mode, Outcome, ParameterError, PlantFriction,
    RunStatus, Selection, StudyDesign, StudyResults, classify, factor2, output, run_study, wiring,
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

const HORIZON: f64 = 3.0;

/// Runs the reduced study made (its progress ticks).
static REDUCED_RUNS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

/// The reduced study, run once per test binary (in parallel).
fn reduced() -> &'static StudyResults {
    static R: std::sync::OnceLock<StudyResults> = std::sync::OnceLock::new();
    R.get_or_init(|| {
        let tick = || {
            REDUCED_RUNS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        };
        run_study(&StudyDesign::reduced(HORIZON), true, &tick).unwrap()
    })
}

#[test]
fn the_study_makes_the_runs_it_counts_and_the_full_design_did_not_grow() {
    let r = reduced();
    let made = REDUCED_RUNS.load(std::sync::atomic::Ordering::Relaxed);
    let d = &r.design;
    assert_eq!(made, experiments::study::run_count_for(d, r.ideal.sample_period, r.ideal.gain));
    assert!(made <= experiments::study::run_count(d));
    // Shared runs: the factorial's cell with every factor at the lab's level is the
    // baseline, and the factor-2 sweep's lab cells are the baseline cell's runs.
    let base = &r.one_factor[0].1;
    let mask0 = &r.factorial.iter().find(|(m, _)| *m == 0).unwrap().1;
    assert_eq!(base.methods, mask0.methods);
    let lab = r.factor2.lab_gain;
    let methods = [
        ("lab-none", Method::None),
        ("lab-ffb", Method::FrictionFeedback),
        ("lab-dahl-observer", Method::Observer),
    ];
    for (stem, m) in methods {
        let c = r.factor2.cell(lab, 2.0, stem).unwrap();
        assert_eq!(c.stats.j, base.methods[&m].j, "{stem}");
    }
    // Issue 25: the study may change shape, not grow (1401 runs before it).
    let full = StudyDesign::full();
    let n = experiments::study::run_count(&full);
    assert!(n <= 1401, "{n}");
    assert!(full.selection_seeds.iter().all(|s| !full.report_seeds.contains(s)));
}

/// The registered scenario of `method` in `mode` with noise seed index `seed` and the
/// study's horizon: what `furuta run --config` of `furuta spec ID` with that seed runs.
fn registered_j(method: Method, mode: Mode, seed: u64) -> Option<f64> {
    let mut spec = wiring::registered(method, mode).unwrap();
    spec.seed = experiments::lab::SEED + seed;
    spec.horizon = HORIZON;
    spec.identification_horizon = HORIZON;
    experiments::scenario::run(&spec).unwrap().summary.j
}

#[test]
fn the_baseline_cell_is_the_registered_lab_scenario_bit_for_bit() {
    let r = reduced();
    let base = &r.one_factor.iter().find(|(f, _)| f.is_none()).unwrap().1;
    assert_eq!(base.cell, r.design.baseline);
    for mode in [Mode::Position, Mode::Velocity] {
        for m in Method::ALL {
            let st = base.stats(m, mode).unwrap();
            for (i, &seed) in r.design.report_seeds.iter().enumerate() {
                let want = registered_j(m, mode, seed);
                // (At this short horizon the velocity-mode identification may fail: then
                // both are `None`.)
                assert!(want.is_some() || mode == Mode::Velocity, "{m:?} {mode:?} {seed}");
                assert_eq!(
                    st.j[i].map(f64::to_bits),
                    want.map(f64::to_bits),
                    "{m:?} {mode:?} seed {seed}"
                );
            }
        }
    }
    // The scenario itself: the registered one up to id, seed and horizon.
    let b = r.design.baseline;
    for m in Method::ALL {
        let mut reg = wiring::registered(m, Mode::Position).unwrap();
        let mut own = wiring::run_spec(&b, m, 5, HORIZON, Mode::Position, 1.0).unwrap();
        reg.seed = experiments::lab::SEED + 5;
        (reg.horizon, reg.identification_horizon) = (HORIZON, HORIZON);
        own.id.clone_from(&reg.id);
        assert_eq!(own, reg, "{m:?}");
    }
}

#[test]
fn cells_derive_everything_from_the_calibrated_member() {
    use experiments::spec::FrictionSpec;
    let member = experiments::lab::calibrated();
    let design = StudyDesign::full();
    let b = design.baseline;
    assert_eq!(Some(b.encoder_counts), member.sensors().encoder_counts_per_rev);
    // The Dahl plant is the member's Dahl equivalent: its σ0, the mean of the two
    // directions' Coulomb and viscous levels.
    let (s, a) = (member.get("friction_scale"), member.get("asymmetry"));
    let want = (member.get("bristle_stiffness"), 0.12 * s * (1.0 + a) / 2.0, 0.045 * s);
    let dahl = Cell { plant: PlantFriction::Dahl, ..b };
    match wiring::cell_spec(&dahl, Method::None, 0, 1.0).unwrap().friction {
        FrictionSpec::Dahl(p) => {
            assert!((p.sigma0 - want.0).abs() < 1e-12, "{p:?}");
            assert!((p.coulomb - want.1).abs() < 1e-12, "{p:?}");
            assert!((p.viscous - want.2).abs() < 1e-12, "{p:?}");
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(wiring::dahl_equivalent().unwrap().0, member.get("bristle_stiffness"));
    // The observer's true parameters are the same numbers.
    let truth = Cell { parameters: ParameterError::Relative { error: 0.0 }, ..b };
    let m = experiments::study::observer_model(&truth, None).unwrap().unwrap();
    assert!((m.0 - want.0).abs() < 1e-12 && (m.1 - want.1).abs() < 1e-12);
    // Noise levels are multiples of the member's velocity noise.
    let noisy = wiring::cell_spec(&Cell { noise: 2.0, ..b }, Method::None, 0, 1.0).unwrap();
    let n = member.get("velocity_noise");
    assert_eq!(noisy.sensors.noise_std, [0.0, 2.0 * n, 0.0, 2.0 * n]);
    // h with the velocity quantum held: N·h constant, plant sub-step 1 ms.
    let fast = wiring::cell_spec(&Cell { sample_period: 1e-3, ..b }, Method::None, 0, 1.0).unwrap();
    assert_eq!(fast.sensors.encoder_counts_per_rev, Some(10 * b.encoder_counts));
    assert_eq!(fast.substeps, Some(1));
    let slow = wiring::cell_spec(&Cell { sample_period: 2e-2, ..b }, Method::None, 0, 1.0).unwrap();
    assert_eq!(slow.sensors.encoder_counts_per_rev, Some(b.encoder_counts / 2));
    assert_eq!(slow.substeps, Some(20));
    // Encoder resolution at 10 ms changes the counts only.
    let fine =
        wiring::cell_spec(&Cell { encoder_counts: 16384, ..b }, Method::None, 0, 1.0).unwrap();
    let lab = wiring::cell_spec(&b, Method::None, 0, 1.0).unwrap();
    assert_eq!(fine.sensors.encoder_counts_per_rev, Some(16384));
    assert_eq!((fine.sample_period, fine.substeps), (lab.sample_period, lab.substeps));
    // Removing the torques zeroes cogging, constant torque and pendulum offset, nothing else.
    let bare = wiring::cell_spec(&Cell { torques: false, ..b }, Method::None, 0, 1.0).unwrap();
    let (r0, r1) = (lab.rig.unwrap(), bare.rig.unwrap());
    assert!(r0.cogging_amplitude > 0.0 && r0.disturbance_torque != 0.0);
    assert_eq!((r1.cogging_amplitude, r1.disturbance_torque), (0.0, 0.0));
    assert_eq!(bare.sensors.pendulum_angle_offset, 0.0);
    let mut back = bare.clone();
    back.rig = lab.rig;
    back.sensors.pendulum_angle_offset = lab.sensors.pendulum_angle_offset;
    assert_eq!(back, lab);
}

#[test]
fn reduced_study_runs_and_is_deterministic_serial_vs_parallel() {
    let design = StudyDesign::reduced(HORIZON);
    let parallel = reduced().clone();
    let serial = run_study(&design, false, &|| {}).unwrap();
    assert_eq!(parallel, serial);
    // Every cell has every method, and the half fraction has its 32 masks.
    assert_eq!(parallel.factorial.len(), 32);
    assert!(parallel.factorial.iter().all(|(m, _)| m.count_ones() % 2 == 0));
    for r in
        parallel.one_factor.iter().map(|(_, r)| r).chain(parallel.factorial.iter().map(|(_, r)| r))
    {
        for m in Method::ALL {
            assert_eq!(r.methods[&m].j.len(), design.report_seeds.len());
        }
    }
    assert_eq!(parallel.factor2.cells.len(), parallel.factor2.gains.len() * 2 * 5);
    // The gain and h were chosen on the selection seeds only, in position mode.
    for r in &parallel.selection.cells {
        assert_eq!(r.methods[&Method::Observer].seeds, design.selection_seeds);
        assert!(r.velocity.is_empty());
    }
    assert!(design.sample_periods.contains(&parallel.ideal.sample_period));
    assert_eq!(parallel.ideal.gain, parallel.selection.best_gain);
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
        "j-vs-encoder-counts.png",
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
        .selection_cells()
        .iter()
        .map(|c| cell_result(c, &design.selection_seeds, false, j))
        .collect();
    let gains: Vec<CellResult> =
        sel.iter().filter(|r| design.in_gain_sweep(&r.cell)).cloned().collect();
    let best_gain = Selection::choose(&gains, design.baseline.gain);
    let best_sample_period = design.ideal.sample_period;
    let one_factor = design
        .one_factor_cells()
        .into_iter()
        .map(|(f, c)| {
            let v = matches!(f, None | Some(Factor::Gain));
            (f, cell_result(&c, &design.report_seeds, v, j))
        })
        .collect();
    let ideal = Cell { gain: best_gain, sample_period: 1e-3, ..design.ideal };
    let factorial = design
        .factorial_cells(&ideal)
        .into_iter()
        .map(|(m, c)| (m, cell_result(&c, &design.report_seeds, false, j)))
        .collect();
    StudyResults {
        lab_sigma0: 2.0,
        lab_integral_rate: 3.0,
        selection: Selection { cells: sel, best_gain, best_sample_period },
        one_factor,
        ideal,
        factorial,
        factor2: Factor2Results::default(),
        design,
    }
}

/// Which factorial factors of `c` are at their ideal level (of the full design, h = 1 ms).
fn ideal_bits(c: &Cell) -> [bool; 6] {
    let i = StudyDesign::full().ideal;
    [
        c.sample_period == 1e-3,
        c.noise == i.noise && c.encoder_counts == i.encoder_counts,
        c.plant == PlantFriction::Dahl,
        c.parameters == i.parameters,
        c.gain != 1.0,
        !c.torques,
    ]
}

/// An additive synthetic lab: `J_ffb = 0.5`, `J_none = 1.25`, `J_obs = 0.5 + g0 + Σ effects
/// at their ideal level + noise·wobble`, velocity mode `J = 2 × J_pos`.
fn additive_lab(
    g0: f64,
    effects: [f64; 6],
    noise: f64,
) -> impl Fn(&Cell, Method, Mode, u64) -> Option<f64> {
    move |c, m, mode, s| {
        let scale = if mode == Mode::Velocity { 2.0 } else { 1.0 };
        let j = match m {
            Method::None => 1.25 + 0.01 * wobble(s, 9),
            Method::FrictionFeedback => 0.5 + 0.01 * wobble(s, 1),
            Method::Observer => {
                let bits = ideal_bits(c);
                0.5 + g0
                    + (0..6).filter(|&i| bits[i]).map(|i| effects[i]).sum::<f64>()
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
    assert_eq!((s.unstable, s.diverged, s.identification_failed), (1, 1, 0));
    assert_eq!(s.estimate.unwrap().n, 1);
    assert_eq!(s.mean(), Some(1.0));
    // A failed identification is counted apart from divergence and instability.
    let failed = Outcome { j: None, identification_failed: true };
    let s = CellStats::from_outcomes(
        vec![0, 1, 2],
        &[Outcome::run(Some(1.0)), failed, Outcome::run(None)],
        &[Some(1.0), Some(1.0), Some(1.0)],
    );
    assert_eq!(s.status[1], RunStatus::IdentificationFailed);
    assert_eq!((s.unstable, s.diverged, s.identification_failed, s.lost()), (0, 1, 1, 2));
}

/// Gaps of the half fraction from per-factor effects and optional extras.
fn half_fraction(seeds: u64, f: &dyn Fn(u32, u64) -> f64) -> Vec<BTreeMap<u32, f64>> {
    (0..seeds)
        .map(|s| StudyDesign::factorial_masks().into_iter().map(|m| (m, f(m, s))).collect())
        .collect()
}

#[test]
fn half_fraction_effects_have_holm_adjusted_tests() {
    assert_eq!(StudyDesign::factorial_masks().len(), 32);
    let effects = [-0.1, 0.0, -0.3, 0.05, -0.01, -0.2];
    let add = |m: u32| (0..6).filter(|i| m & (1 << i) != 0).map(|i| effects[i]).sum::<f64>();
    let g = half_fraction(8, &|m, s| 0.5 + add(m) + 0.01 * wobble(s, m.into()));
    let (fx, inter, _) = factorial_effects(&g);
    for (e, want) in fx.iter().zip(effects) {
        let m = e.main_effect.unwrap();
        assert_eq!((m.n, e.cells), (8, 32 * 8));
        assert!((m.mean - want).abs() < 0.01, "{e:?}");
        assert!(e.p_holm.unwrap() >= e.p.unwrap());
    }
    assert_eq!(inter.len(), 15);
    // Holm over all 21 tests: the smallest raw p is multiplied by 21 (capped at 1).
    let raw: Vec<f64> =
        fx.iter().filter_map(|e| e.p).chain(inter.iter().filter_map(|i| i.p)).collect();
    let min = raw.iter().copied().fold(1.0, f64::min);
    let min_adj = fx
        .iter()
        .filter_map(|e| e.p_holm)
        .chain(inter.iter().filter_map(|i| i.p_holm))
        .fold(1.0, f64::min);
    assert!((min_adj - (21.0 * min).min(1.0)).abs() < 1e-12);
    // The −0.3 and −0.2 effects are significant after the correction; the null one is not.
    assert!(fx[2].significant() && fx[5].significant() && !fx[1].significant());
    // A pure h × plant interaction (−0.4 where both ideal) is found with its sign, and the
    // h effect is read within the plant's levels: 0 with the LuGre plant, −0.4 with Dahl.
    let g = half_fraction(8, &|m, s| {
        0.5 + 0.01 * wobble(s, m.into()) - if m & 0b101 == 0b101 { 0.4 } else { 0.0 }
    });
    let (fx, inter, within) = factorial_effects(&g);
    let i =
        inter.iter().max_by(|a, b| a.effect.mean.abs().total_cmp(&b.effect.mean.abs())).unwrap();
    assert_eq!((i.a, i.b), (Factor::SamplePeriod, Factor::PlantFriction));
    assert!((i.effect.mean + 0.2).abs() < 0.01 && i.significant());
    assert!((fx[0].main_effect.unwrap().mean + 0.2).abs() < 0.01);
    let w = within.iter().find(|w| w.factor == Factor::SamplePeriod).unwrap();
    assert_eq!(w.other, Factor::PlantFriction);
    assert!(w.at_lab.unwrap().mean.abs() < 0.01);
    assert!((w.at_ideal.unwrap().mean + 0.4).abs() < 0.01);
}

#[test]
fn baseline_sentence_follows_the_sign_and_interval_of_the_gap() {
    let trails = text_of(&synthetic(&additive_lab(0.3, [0.0; 6], 0.02)));
    assert!(
        trails.contains("the observer trails friction feedback (the interval excludes 0)"),
        "{trails}"
    );
    let ahead = text_of(&synthetic(&additive_lab(-0.3, [0.0; 6], 0.02)));
    assert!(
        ahead.contains("the observer is ahead of friction feedback, unlike the rig"),
        "{ahead}"
    );
    // A gap of 0.01 with a spread of 0.5: the interval includes 0.
    let none = text_of(&synthetic(&additive_lab(0.01, [0.0; 6], 0.5)));
    assert!(none.contains("at the baseline the observer does not lose"), "{none}");
    assert!(
        !none.contains("the observer trails friction feedback (the interval excludes 0)"),
        "{none}"
    );
    // The quoted interval is the estimate's.
    let a = analysis::analyse(&synthetic(&additive_lab(0.3, [0.0; 6], 0.02)));
    assert!(trails.contains(&a.baseline_gap.unwrap().text(3, true)), "{trails}");
    let ffb = a.baseline_j[&Method::FrictionFeedback].unwrap().mean;
    let pct = 100.0 * a.baseline_gap.unwrap().mean / ffb;
    assert!((55.0..65.0).contains(&pct), "{pct}");
    let want = format!("{pct:.0} % of friction feedback's J (rig: +0.543, 106 %)");
    assert!(trails.contains(&want), "{trails}");
    // The answer is stated as conditional on this lab.
    assert!(trails.contains("These answers are conditional on this lab"), "{trails}");
}

#[test]
fn effect_sentences_name_holm_significant_factors_with_their_direction() {
    let r = synthetic(&additive_lab(0.3, [0.0, 0.0, -0.4, 0.2, 0.0, 0.0], 0.02));
    let text = text_of(&r);
    let plant = format!("{} moves it in the observer's favour", Factor::PlantFriction.name());
    let params =
        format!("{} moves it in friction feedback's favour", Factor::ParameterError.name());
    assert!(text.contains(&plant), "{text}");
    assert!(text.contains(&params), "{text}");
    assert!(text.contains("after Holm's correction over its 21 tests"), "{text}");
    assert!(text.contains("significantly for 2 factor(s)"), "{text}");
    // The quoted effect is the analysis's.
    let a = analysis::analyse(&r);
    let e = a.effects.iter().find(|e| e.factor == Factor::PlantFriction).unwrap();
    assert!(text.contains(&e.main_effect.unwrap().text(3, true)), "{text}");
    // Flip the signs: the words flip.
    let text = text_of(&synthetic(&additive_lab(0.3, [0.0, 0.0, 0.4, -0.2, 0.0, 0.0], 0.02)));
    assert!(
        text.contains(&format!(
            "{} moves it in friction feedback's favour",
            Factor::PlantFriction.name()
        )),
        "{text}"
    );
    // Effects far below a per-cell spread: nothing is significant.
    let noisy = |c: &Cell, m: Method, mode: Mode, s: u64| {
        let base = additive_lab(0.3, [0.0, 0.0, 0.001, 0.0, 0.0, 0.0], 0.0)(c, m, mode, s)?;
        let salt = (c.sample_period * 1e4) as u64
            + (c.noise * 10.0) as u64
            + c.gain.to_bits() % 97
            + c.plant as u64 * 3
            + u64::from(c.torques) * 11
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
fn interaction_sentence_reads_effects_within_comparable_interactions() {
    let with = |size: f64| {
        move |c: &Cell, m: Method, mode: Mode, s: u64| {
            let base = additive_lab(0.3, [-0.05, 0.0, -0.05, 0.0, 0.0, 0.0], 0.0)(c, m, mode, s)?;
            let b = ideal_bits(c);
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
    assert!(text.contains("(significant after Holm's correction)"), "{text}");
    assert!(
        text.contains("The main effect of h (")
            && text.contains("so it is read within plant's levels"),
        "{text}"
    );
    let text = text_of(&synthetic(&with(0.0)));
    assert!(text.contains("not significant after Holm's correction"), "{text}");
    assert!(!text.contains("so it is read within"), "{text}");
}

#[test]
fn torque_hypothesis_and_observer_wins_are_stated_from_their_numbers() {
    // Removing the torques moves the gap by −0.35: the observer then leads by 0.05.
    let r = synthetic(&additive_lab(0.3, [0.0, 0.0, 0.0, 0.0, 0.0, -0.35], 0.02));
    let a = analysis::analyse(&r);
    let text = conclusions(&a);
    let t = a.one_factor_gaps.iter().find(|l| l.factor == Factor::Torques).unwrap();
    let change = t.change.unwrap();
    assert!((change.mean + 0.35).abs() < 0.02 && change.negative());
    assert!(
        text.contains("moves the gap in the observer's favour (the interval excludes 0): change")
            && text.contains(&change.text(3, true)),
        "{text}"
    );
    // Every cell with a negative mean gap is listed; the best one named.
    assert!(!a.wins.is_empty() && a.wins.iter().all(|w| w.gap.mean < 0.0));
    let best = a.best_cell.as_ref().unwrap();
    assert!(best.label.contains("torques removed"), "{}", best.label);
    assert!(
        text.contains(&format!(
            "The observer's best cell (smallest mean gap with every run stable) is {}",
            best.label
        )),
        "{text}"
    );
    assert!(text.contains(&format!("in {} cell(s)", a.wins.len())), "{text}");
    // Without the effect there is no win.
    let text = text_of(&synthetic(&additive_lab(0.3, [0.0; 6], 0.02)));
    assert!(
        text.contains("In no cell is the observer's mean J below friction feedback's."),
        "{text}"
    );
}

#[test]
fn gain_is_chosen_on_position_j_of_the_selection_seeds_and_lost_levels_are_excluded() {
    // Observer J_pos against the gain multiple: best at ×3 on the selection seeds, at ×1/3 on
    // the report seeds; ×1/9 leaves the stability region in velocity mode only (its velocity
    // mode is the best of all on the selection seeds, which must not matter), ×9 in both
    // modes.
    let lab = |c: &Cell, m: Method, mode: Mode, s: u64| {
        let base = additive_lab(0.1, [0.0; 6], 0.01)(c, m, mode, s)?;
        if m != Method::Observer {
            return Some(base);
        }
        let selection = s < 8;
        let bonus = match (c.gain, selection, mode) {
            (g, true, Mode::Position) if (g - 3.0).abs() < 1e-9 => -0.2,
            (g, true, Mode::Velocity) if (g - 1.0 / 9.0).abs() < 1e-9 => -0.9,
            (g, false, _) if (g - 1.0 / 3.0).abs() < 1e-9 => -0.2,
            _ => 0.0,
        };
        let unstable = (c.gain - 9.0).abs() < 1e-9
            || ((c.gain - 1.0 / 9.0).abs() < 1e-9 && mode == Mode::Velocity && !selection);
        Some(if unstable { 300.0 } else { base + bonus })
    };
    let r = synthetic(&lab);
    assert_eq!(r.selection.best_gain, 3.0);
    let a = analysis::analyse(&r);
    let text = conclusions(&a);
    assert!(
        text.contains("chosen on the selection seeds")
            && text.contains("the gain × 3 (smallest observer J"),
        "{text}"
    );
    assert!(
        text.contains("The observer was lost")
            && text.contains("× 0.111 (0 of 8 seeds in position mode, 8 of 8 in velocity mode)")
            && text.contains("× 9 (8 of 8"),
        "{text}"
    );
    let trailing = text.split("trails friction feedback significantly").nth(1).unwrap_or("");
    let trailing = &trailing[..trailing.find('.').unwrap_or(trailing.len())];
    assert!(!trailing.contains("gain × 9 "), "{text}");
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
    let level = a.gain.level(9.0).unwrap();
    assert!(level.position.is_none() && level.lost_position == 8);
}

#[test]
fn sample_period_is_chosen_on_the_gap_among_stable_levels() {
    let cell = |h: f64, gap: f64, stable: bool| {
        let c = Cell { sample_period: h, ..StudyDesign::full().baseline };
        let seeds = vec![0, 1, 2];
        let none = vec![Some(1.0); 3];
        let obs = if stable { vec![Some(0.5 + gap); 3] } else { vec![Some(0.4), None, Some(0.4)] };
        let mut m = BTreeMap::new();
        m.insert(Method::Observer, CellStats::from_runs(seeds.clone(), obs, &none));
        m.insert(
            Method::FrictionFeedback,
            CellStats::from_runs(seeds.clone(), vec![Some(0.5); 3], &none),
        );
        m.insert(Method::None, CellStats::from_runs(seeds, none, &[]));
        CellResult::new(c, m, BTreeMap::new())
    };
    // 1 ms has the smallest mean gap but lost a run; 5 ms is the best stable level.
    let cells = [cell(1e-3, -0.5, false), cell(5e-3, 0.1, true), cell(1e-2, 0.3, true)];
    assert_eq!(Selection::choose_sample_period(&cells, 0.01), 5e-3);
    assert_eq!(Selection::choose_sample_period(&cells[..1], 0.01), 0.01);
}

#[test]
fn noise_free_caveat_follows_the_seed_spread() {
    let r = synthetic(&additive_lab(0.3, [0.0; 6], 0.02));
    let a = analysis::analyse(&r);
    let e = a.noise_free_none.unwrap();
    assert!(e.sd.unwrap() > 0.0);
    let c = output::noise_free_caveat(&a).unwrap();
    assert!(c.contains("the seeds still differ") && c.contains(&e.mean_se(3)), "{c}");
}

#[test]
fn parameter_sentence_compares_true_and_identified_the_right_way_round() {
    let lab = |worse: f64| {
        move |c: &Cell, m: Method, mode: Mode, s: u64| {
            let base = additive_lab(0.1, [0.0; 6], 0.02)(c, m, mode, s)?;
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
fn one_factor_sentence_lists_only_significant_stable_levels() {
    let lab = |c: &Cell, m: Method, mode: Mode, s: u64| {
        let base = additive_lab(0.0, [0.0; 6], 0.01)(c, m, mode, s)?;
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

        /// Any additive design (same on every seed, up to a small per-seed wobble): main
        /// effects recovered, no interaction; a constant shift of every gap changes nothing.
        #[test]
        fn additive_designs_are_decomposed_exactly(
            g0 in 0.05..2.0f64,
            e in prop::array::uniform6(-1.0..1.0f64),
            shift in -1.0..1.0f64,
        ) {
            let gaps = |sh: f64| half_fraction(3, &|m, _| sh + g0 + (0..6).filter(|i| m & (1 << i) != 0).map(|i| e[i]).sum::<f64>());
            let (fx, inter, _) = factorial_effects(&gaps(0.0));
            let (fs, _, _) = factorial_effects(&gaps(shift));
            for i in 0..6 {
                prop_assert!((fx[i].main_effect.unwrap().mean - e[i]).abs() < 1e-9);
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
