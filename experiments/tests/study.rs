//! `study-observer` (issue 8): the reduced study runs end to end and writes its files, the
//! same bytes serial and parallel; the analysis computes known main effects; and the
//! conclusions paragraph follows the numbers (synthetic tables naming different factors).
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests may unwrap.

use std::collections::BTreeMap;

use experiments::study::analysis::{self, Analysis, conclusions, factorial_effects};
use experiments::study::{Factor, Method, StudyDesign, factor2, output, run_study};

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
    let design = StudyDesign::reduced(2.0);
    let parallel = run_study(&design, true, &|| {}).unwrap();
    let serial = run_study(&design, false, &|| {}).unwrap();
    assert_eq!(parallel, serial);
    // Every cell has every method, and the factorial has all 32 masks.
    assert_eq!(parallel.factorial.len(), 32);
    for r in
        parallel.one_factor.iter().map(|(_, r)| r).chain(parallel.factorial.iter().map(|(_, r)| r))
    {
        for m in Method::ALL {
            assert_eq!(r.methods[&m].j.len(), design.seeds as usize);
        }
    }
    assert_eq!(parallel.factor2.cells.len(), 3 * 2 * 5);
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
    // CSV: a header and one row per (cell, method).
    let csv = String::from_utf8(fa["study-cells.csv"].clone()).unwrap();
    let rows = csv.lines().count() - 1;
    assert_eq!(rows, (parallel.one_factor.len() + 32) * 3);
    std::fs::remove_dir_all(&base).unwrap();
}

/// Gaps of a synthetic additive 2⁵ design: `g0 + Σ effects[i] · bit_i`.
fn additive(g0: f64, effects: [f64; 5]) -> BTreeMap<u32, f64> {
    (0..32u32)
        .map(|m| (m, g0 + (0..5).filter(|i| m & (1 << i) != 0).map(|i| effects[i]).sum::<f64>()))
        .collect()
}

#[test]
fn main_effects_of_an_additive_design_are_recovered() {
    let effects = [-0.1, 0.02, -0.3, 0.05, -0.01];
    let (fx, inter) = factorial_effects(&additive(0.5, effects));
    for (e, want) in fx.iter().zip(effects) {
        assert!((e.main_effect.unwrap() - want).abs() < 1e-12, "{e:?}");
        assert!((e.main_effect_share.unwrap() + want / 0.5).abs() < 1e-12);
        assert!((e.alone_share.unwrap() + want / 0.5).abs() < 1e-12);
        assert_eq!(e.pairs, 16);
    }
    // No interaction in an additive design.
    assert!(inter.unwrap().effect.abs() < 1e-12);
    // A pure h × plant interaction is found.
    let mut g = additive(0.5, [0.0; 5]);
    for (m, v) in &mut g {
        if m & 0b101 == 0b101 {
            *v -= 0.4;
        }
    }
    let (_, inter) = factorial_effects(&g);
    let i = inter.unwrap();
    assert_eq!((i.a, i.b), (Factor::SamplePeriod, Factor::PlantFriction));
    assert!((i.effect + 0.2).abs() < 1e-12);
}

fn synthetic(g0: f64, effects: [f64; 5]) -> Analysis {
    let gaps = additive(g0, effects);
    let (fx, inter) = factorial_effects(&gaps);
    let j_ffb = 0.5;
    Analysis {
        baseline_j: [
            (Method::None, Some(1.25)),
            (Method::FrictionFeedback, Some(j_ffb)),
            (Method::Observer, Some(j_ffb + g0)),
        ]
        .into_iter()
        .collect(),
        baseline_gap: Some(g0),
        all_ideal_gap: gaps.get(&31).copied(),
        effects: fx,
        largest_interaction: inter,
        best_gain: 1.0,
        baseline_gain: 1.0,
        cells_without_gap: 0,
        one_factor_gaps: Factor::ALL
            .iter()
            .enumerate()
            .map(|(i, f)| (*f, format!("level {i}"), Some(g0 + effects[i])))
            .collect(),
        gain_sweep: vec![(0.5, Some(0.6)), (1.0, Some(0.55)), (3.0, Some(9.0))],
        one_factor_ratios: Factor::ALL
            .iter()
            .enumerate()
            .map(|(i, f)| (*f, format!("level {i}"), Some(0.2 * i as f64), Some(0.41)))
            .collect(),
    }
}

/// The clause naming the explaining factors.
fn explaining_clause(text: &str) -> &str {
    let start = text.find("the gap is explained by").expect(text);
    let rest = &text[start..];
    &rest[..rest.find('.').unwrap()]
}

#[test]
fn conclusions_name_the_factor_the_numbers_point_to() {
    // The plant's model mismatch closes most of the gap.
    let a = synthetic(0.5, [-0.02, -0.03, -0.4, -0.01, 0.0]);
    let text = conclusions(&a);
    let clause = explaining_clause(&text);
    assert!(clause.contains(Factor::PlantFriction.name()), "{text}");
    assert!(!clause.contains(Factor::Noise.name()), "{text}");
    assert!(text.contains("trails by 0.500"), "{text}");
    // Change the numbers: now the noise and the sample period explain it, not the plant.
    let b = synthetic(0.5, [-0.2, -0.3, -0.01, 0.0, 0.0]);
    let text = conclusions(&b);
    let clause = explaining_clause(&text);
    assert!(
        clause.contains(Factor::Noise.name()) && clause.contains(Factor::SamplePeriod.name()),
        "{text}"
    );
    assert!(!clause.contains(Factor::PlantFriction.name()), "{text}");
    // Noise (60 %) is named before the sample period (40 %).
    assert!(clause.find(Factor::Noise.name()) < clause.find(Factor::SamplePeriod.name()), "{text}");
    // All ideal: 0.5 − 0.51 < 0, the observer then wins.
    assert!(text.contains("the observer then beats friction feedback"), "{text}");
    // No factor reaches the threshold.
    let c = synthetic(0.5, [-0.05, -0.05, -0.05, -0.05, -0.05]);
    assert!(conclusions(&c).contains("No single factor explains the gap"), "{}", conclusions(&c));
    // A factor whose ideal level widens the gap is reported as such.
    let d = synthetic(0.5, [0.0, 0.0, -0.4, 0.3, 0.0]);
    let text = conclusions(&d);
    assert!(
        text.contains(&format!("At its ideal level {}", Factor::ParameterError.name())),
        "{text}"
    );
    // No gap at the baseline: the text says so and lists where one opens.
    let e = synthetic(-0.3, [0.0, 0.5, 0.0, 0.0, 0.0]);
    let text = conclusions(&e);
    assert!(text.contains("does not reproduce the rig's gap"), "{text}");
    assert!(text.contains("level 1 (gap +0.200)"), "{text}");
    assert!(!text.contains("level 0 (gap"), "{text}");
    // Level 4 has J_obs/J_none = 0.8, nearest the rig's 0.84.
    assert!(text.contains("closest to the rig's pattern") && text.contains("is level 4"), "{text}");
    // The gain sweep jumps from 0.55 to 9.0 one level above the best gain.
    assert!(text.contains("J jumps to 9.000"), "{text}");
}

#[test]
fn factor2_verdict_follows_the_numbers() {
    use experiments::study::CellStats;
    use experiments::study::factor2::{Factor2Cell, Factor2Results, FactorVerdict};
    // J = |gain · factor − 1| + 0.1: the factor helps a weak actuator and hurts a correct one.
    let table = |f: &dyn Fn(f64, f64) -> f64| Factor2Results {
        cells: factor2::ACTUATOR_GAINS
            .iter()
            .flat_map(|&g| {
                factor2::FACTORS
                    .iter()
                    .flat_map(move |&fac| factor2::METHODS.iter().map(move |m| (g, fac, *m)))
            })
            .map(|(g, fac, m)| Factor2Cell {
                actuator_gain: g,
                factor: fac,
                method: m.to_owned(),
                stats: CellStats::from_runs(vec![Some(f(g, fac))]),
            })
            .collect(),
    };
    let matched = table(&|g, f| (g * f - 1.0).abs() + 0.1);
    let v = factor2::verdicts(&matched);
    assert_eq!(v["0.5"].2, FactorVerdict::Helps);
    assert_eq!(v["1"].2, FactorVerdict::Hurts);
    assert!(
        factor2::conclusions(&matched).contains("explains it"),
        "{}",
        factor2::conclusions(&matched)
    );
    // J falling with the loop gain everywhere: the factor always helps, no mismatch needed.
    let monotone = table(&|g, f| 1.0 / (g * f));
    assert_eq!(factor2::verdicts(&monotone)["1"].2, FactorVerdict::Helps);
    assert!(factor2::conclusions(&monotone).contains("helps even with a correct actuator"));
}

mod properties {
    use super::*;
    use experiments::study::CellStats;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        /// Any additive design: main effects, alone-shares recovered, no interaction; a
        /// constant shift of every gap leaves the main effects unchanged.
        #[test]
        fn additive_designs_are_decomposed_exactly(
            g0 in 0.05..2.0f64,
            e in prop::array::uniform5(-1.0..1.0f64),
            shift in -1.0..1.0f64,
        ) {
            let (fx, inter) = factorial_effects(&additive(g0, e));
            let shifted: BTreeMap<u32, f64> = additive(g0, e).into_iter().map(|(m, g)| (m, g + shift)).collect();
            let (fs, _) = factorial_effects(&shifted);
            for i in 0..5 {
                prop_assert!((fx[i].main_effect.unwrap() - e[i]).abs() < 1e-9);
                prop_assert!((fx[i].alone_share.unwrap() + e[i] / g0).abs() < 1e-9);
                prop_assert!((fs[i].main_effect.unwrap() - e[i]).abs() < 1e-9);
            }
            prop_assert!(inter.unwrap().effect.abs() < 1e-9);
        }

        /// Mean within the range of the finite runs, spread non-negative, divergences counted.
        #[test]
        fn cell_stats_invariants(j in prop::collection::vec(prop::option::of(0.0..10.0f64), 1..10)) {
            let s = CellStats::from_runs(j.clone());
            let ok: Vec<f64> = j.iter().filter_map(|x| *x).collect();
            prop_assert_eq!(s.diverged, j.len() - ok.len());
            match s.mean {
                None => prop_assert!(ok.is_empty()),
                Some(m) => {
                    let lo = ok.iter().copied().fold(f64::INFINITY, f64::min);
                    let hi = ok.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                    prop_assert!(m >= lo - 1e-12 && m <= hi + 1e-12);
                    prop_assert!(s.std.unwrap() >= 0.0);
                }
            }
        }
    }
}
