//! The LuGre track (issue 8): every `sim-lugre-*` scenario runs, the staged identification
//! recovers the plant, the LuGre observers beat no compensation, Theorem 3.1 and 3.2 agree
//! where the derivation says they must, the registered gains are their sweeps' minima, and
//! the new compensators survive a TOML round trip. Run with `-- --nocapture` for the tables.
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests may unwrap.

use experiments::lugre_track;
use experiments::registry;
use experiments::spec::{
    AdaptiveObserverSpec, CompensatorSpec, DahlSource, DisturbanceObserverSpec, FrictionSpec,
    LugreGainSpec, LugreObserverSpec, LugreSource,
};

fn j(id: &str, horizon: f64) -> f64 {
    let mut spec = registry::find(id).unwrap();
    spec.horizon = horizon;
    let r = experiments::scenario::run(&spec).unwrap();
    r.summary.j.unwrap_or_else(|| panic!("{id} diverged: {:?}", r.summary.reason))
}

#[test]
fn every_lugre_scenario_is_registered_and_runs() {
    let ids = registry::ids();
    for spec in lugre_track::specs() {
        assert!(ids.contains(&spec.id), "{} not registered", spec.id);
        let mut short = spec.clone();
        short.horizon = 5.0;
        let r = experiments::scenario::run(&short).unwrap();
        let jv =
            r.summary.j.unwrap_or_else(|| panic!("{} diverged: {:?}", spec.id, r.summary.reason));
        assert!(jv.is_finite() && jv > 0.0, "{}: {jv}", spec.id);
        let identified = matches!(
            spec.compensator,
            CompensatorSpec::LugreObserver(LugreObserverSpec {
                parameters: LugreSource::Identified,
                ..
            }) | CompensatorSpec::AdaptiveLugreObserver(AdaptiveObserverSpec {
                parameters: LugreSource::Identified,
                ..
            }) | CompensatorSpec::DahlObserver { parameters: DahlSource::Identified, .. }
        );
        assert_eq!(!r.summary.identified.is_empty(), identified, "{}", spec.id);
    }
}

#[test]
fn staged_identification_recovers_the_track_plant() {
    let spec = registry::find("sim-lugre-observer31-pos").unwrap();
    let p = lugre_track::identify_lugre(&spec).unwrap();
    let FrictionSpec::Lugre { sigma0, sigma1, coulomb, stiction, stribeck_velocity, viscous } =
        lugre_track::SIM_LUGRE
    else {
        panic!("the track plant is LuGre")
    };
    for (name, est, truth) in [
        ("sigma0", p.sigma0, sigma0),
        ("sigma1", p.sigma1, sigma1),
        ("coulomb", p.coulomb, coulomb),
        ("stiction", p.stiction, stiction),
        ("stribeck_velocity", p.stribeck_velocity, stribeck_velocity),
        ("viscous", p.viscous, viscous),
    ] {
        assert!((est / truth - 1.0).abs() < 0.01, "{name}: {est} vs {truth}");
    }
    // The cache returns the same numbers.
    assert_eq!(lugre_track::identify_lugre(&spec).unwrap(), p);
}

#[test]
fn lugre_observers_beat_no_compensation_and_the_theorems_agree() {
    let none = j("sim-lugre-none-pos", 20.0);
    for id in [
        "sim-lugre-oracle-pos",
        "sim-lugre-observer31-pos",
        "sim-lugre-observer32-pos",
        "sim-lugre-adaptive-pos",
    ] {
        let jv = j(id, 20.0);
        println!("{id}: J = {jv:.4} (none {none:.4})");
        assert!(jv < 0.5 * none, "{id}: {jv} vs none {none}");
    }
    // Theorem 3.1 with ρ = 2Rσ0/k is Theorem 3.2 with k for an LQ loop (observers::lq):
    // the same run to rounding.
    let base = registry::find("sim-lugre-observer32-pos").unwrap();
    let sigma0 = lugre_track::identify_lugre(&base).unwrap().sigma0;
    let k = lugre_track::OBSERVER32_GAIN;
    let mut s31 = base.clone();
    s31.compensator = CompensatorSpec::LugreObserver(LugreObserverSpec {
        parameters: LugreSource::Identified,
        gain: LugreGainSpec::PassiveOutput {
            rho: 2.0 * experiments::modes::POSITION_R * sigma0 / k,
        },
    });
    let a = experiments::scenario::run(&base).unwrap().summary.j.unwrap();
    let b = experiments::scenario::run(&s31).unwrap().summary.j.unwrap();
    assert!((a / b - 1.0).abs() < 1e-9, "{a} vs {b}");
}

fn sweep(id: &str, grid: &[f64], set: impl Fn(&mut CompensatorSpec, f64)) -> f64 {
    let base = registry::find(id).unwrap();
    let s = lugre_track::gain_sweep(&base, grid, set).unwrap();
    for (g, jv) in &s {
        println!("{id}: {g:>10} -> J = {jv:?}");
    }
    lugre_track::best(&s).unwrap()
}

#[test]
fn registered_gains_are_their_sweeps_minima() {
    let k_grid = [0.003, 0.01, 0.03, 0.1, 0.3, 1.0];
    let best = sweep("sim-lugre-observer32-pos", &k_grid, |c, k| {
        *c = CompensatorSpec::LugreObserver(LugreObserverSpec {
            parameters: LugreSource::Identified,
            gain: LugreGainSpec::Control { k },
        });
    });
    assert_eq!(best, lugre_track::OBSERVER32_GAIN);
    let best = sweep(
        "sim-lugre-observer31-pos",
        &[14_000.0, 42_000.0, 140_000.0, 420_000.0, 1_400_000.0],
        |c, rho| {
            *c = CompensatorSpec::LugreObserver(LugreObserverSpec {
                parameters: LugreSource::Identified,
                gain: LugreGainSpec::PassiveOutput { rho },
            });
        },
    );
    assert_eq!(best, lugre_track::OBSERVER31_RHO);
    let best = sweep("sim-lugre-dahl-observer-pos", &[0.1, 0.3, 1.0, 3.0, 10.0], |c, k| {
        *c = CompensatorSpec::DahlObserver { parameters: DahlSource::Identified, k };
    });
    assert_eq!(best, lugre_track::DAHL_OBSERVER_GAIN);
    let best = sweep("sim-lugre-dob-pos", &[10.0, 30.0, 100.0, 300.0], |c, bandwidth| {
        *c = CompensatorSpec::DisturbanceObserver(DisturbanceObserverSpec { bandwidth });
    });
    assert_eq!(best, lugre_track::DOB_BANDWIDTH);
    let best = sweep("sim-lugre-adaptive-pos", &[0.001, 0.01, 0.1, 1.0], |c, adaptation_gain| {
        *c = CompensatorSpec::AdaptiveLugreObserver(AdaptiveObserverSpec {
            parameters: LugreSource::Identified,
            rho: lugre_track::OBSERVER31_RHO,
            adaptation_gain,
        });
    });
    assert_eq!(best, lugre_track::ADAPTATION_GAIN);
}

#[test]
fn new_compensators_round_trip_through_toml() {
    for spec in lugre_track::specs() {
        let text = experiments::config::to_toml(&spec).unwrap();
        let back = experiments::config::parse(&text, std::path::Path::new("rt.toml")).unwrap();
        assert_eq!(back, spec, "{text}");
    }
    // An unknown key inside the new compensator is rejected with its line.
    let mut text =
        experiments::config::to_toml(&registry::find("sim-lugre-dob-pos").unwrap()).unwrap();
    text = text.replace("bandwidth =", "bandwith =");
    let err = experiments::config::parse(&text, std::path::Path::new("bad.toml")).unwrap_err();
    assert!(err.to_string().contains("bad.toml:"), "{err}");
}

#[test]
fn invalid_gains_are_errors_not_runs() {
    let mut spec = registry::find("sim-lugre-observer32-pos").unwrap();
    spec.compensator = CompensatorSpec::LugreObserver(LugreObserverSpec {
        parameters: LugreSource::Given(lugre_track::true_values()),
        gain: LugreGainSpec::Control { k: -1.0 },
    });
    assert!(experiments::scenario::run(&spec).is_err());
    spec.compensator =
        CompensatorSpec::DisturbanceObserver(DisturbanceObserverSpec { bandwidth: f64::NAN });
    assert!(experiments::scenario::run(&spec).is_err());
}

mod properties {
    use experiments::lugre_track::LqPassiveOutput;
    use friction_models::{LuGreParams, MicroDamping};
    use observers::{FrictionObserver, Gain, LuGreObserverParams, ObserverInput};
    use proptest::prelude::*;

    fn observer(gain: Gain) -> observers::LuGreObserver {
        LuGreObserverParams {
            friction: LuGreParams {
                sigma0: 30.0,
                sigma1: 0.05,
                viscous: 0.04,
                coulomb: 0.1,
                stiction: 0.15,
                stribeck_velocity: 0.1,
                micro_damping: MicroDamping::Constant,
            },
            gain,
        }
        .check()
        .unwrap()
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        /// The adapter feeds Theorem 3.1 the LQ passive output y = −2Rv: the wrapped
        /// observer then moves exactly like Theorem 3.2 with k = 2Rσ0/ρ.
        #[test]
        fn passive_output_adapter_matches_theorem_3_2(
            inputs in prop::collection::vec((-2.0..2.0f64, -1.0..1.0f64), 1..40),
            rho in 100.0..1e6f64,
            r in 1.0..100.0f64,
        ) {
            let mut a = LqPassiveOutput { inner: observer(Gain::PassiveOutput { rho }), r };
            let mut b = observer(Gain::Control { k: 2.0 * r * 30.0 / rho });
            for (velocity, control) in inputs {
                let input = ObserverInput { velocity, control, ..ObserverInput::default() };
                let (fa, fb) = (a.estimate(&input), b.estimate(&input));
                prop_assert!((fa - fb).abs() <= 1e-9 * (1.0 + fb.abs()), "{} vs {}", fa, fb);
                a.update(&input, 1e-3).unwrap();
                b.update(&input, 1e-3).unwrap();
            }
            prop_assert!((a.state() - b.state()).abs() <= 1e-9 * (1.0 + b.state().abs()));
        }
    }
}
