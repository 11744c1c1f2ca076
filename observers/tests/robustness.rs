//! Finite inputs never give non-finite estimates (huge σ0, huge h included); invalid
//! parameters and inputs are errors that name the field and leave the state unchanged.
#![allow(clippy::unwrap_used)] // tests and benches may unwrap

mod common;

use friction_models::{DahlParams, LuGreParams, MicroDamping};
use observers::{
    AdaptiveLuGreObserverParams, DahlObserverParams, DisturbanceObserverParams, FrictionObserver,
    Gain, LuGreObserverParams, ObserverError, ObserverInput,
};
use proptest::prelude::*;

fn gain() -> impl Strategy<Value = Gain> {
    prop_oneof![
        Just(Gain::None),
        (-6.0..6.0f64).prop_map(|l| Gain::PassiveOutput { rho: 10f64.powf(l) }),
        (-6.0..6.0f64).prop_map(|l| Gain::Control { k: 10f64.powf(l) }),
    ]
}

fn inputs() -> impl Strategy<Value = Vec<(ObserverInput, f64)>> {
    let signal = prop_oneof![Just(0.0), -1e6..1e6f64, -1e-6..1e-6f64];
    prop::collection::vec(
        (signal.clone(), signal.clone(), signal.clone(), signal, -9.0..6.0f64),
        1..30,
    )
    .prop_map(|v| {
        v.into_iter()
            .map(|(velocity, control, passive_output, applied, lh)| {
                (ObserverInput { velocity, control, passive_output, applied }, 10f64.powf(lh))
            })
            .collect()
    })
}

fn lugre(ls0: f64) -> LuGreParams {
    LuGreParams {
        sigma0: 10f64.powf(ls0),
        sigma1: 10f64.powf(ls0 / 2.0),
        viscous: 0.4,
        coulomb: 1.0,
        stiction: 1.5,
        stribeck_velocity: 1e-3,
        micro_damping: MicroDamping::Constant,
    }
}

fn all_finite(
    obs: &mut dyn FrictionObserver,
    seq: &[(ObserverInput, f64)],
) -> Result<(), TestCaseError> {
    for (input, h) in seq {
        let f = obs.estimate(input);
        prop_assert!(f.is_finite(), "estimate {f} for {input:?}");
        obs.update(input, *h).unwrap();
        prop_assert!(obs.state().is_finite(), "state {} after {input:?}, h = {h}", obs.state());
    }
    Ok(())
}

proptest! {
    #![proptest_config(common::seeded(64))]

    #[test]
    fn dahl_estimates_stay_finite(ls0 in 0.0..12.0f64, gain in gain(), seq in inputs()) {
        let friction = DahlParams { sigma0: 10f64.powf(ls0), coulomb: 0.1, viscous: 0.04 };
        let mut obs = DahlObserverParams { friction, gain }.check().unwrap();
        all_finite(&mut obs, &seq)?;
    }

    #[test]
    fn lugre_estimates_stay_finite(ls0 in 0.0..12.0f64, gain in gain(), seq in inputs()) {
        let mut obs = LuGreObserverParams { friction: lugre(ls0), gain }.check().unwrap();
        all_finite(&mut obs, &seq)?;
    }

    #[test]
    fn adaptive_estimates_stay_finite(ls0 in 0.0..12.0f64, lg in -3.0..6.0f64, seq in inputs()) {
        let mut obs = AdaptiveLuGreObserverParams {
            friction: lugre(ls0),
            rho: 1.0,
            adaptation_gain: 10f64.powf(lg),
            initial_level: 1.0,
            min_level: 0.1,
            max_level: 10.0,
        }
        .check()
        .unwrap();
        all_finite(&mut obs, &seq)?;
        prop_assert!((0.1..=10.0).contains(&obs.level()));
    }

    #[test]
    fn disturbance_estimates_stay_finite(lj in -6.0..2.0f64, lw in -2.0..5.0f64, seq in inputs()) {
        let mut obs = DisturbanceObserverParams { inertia: 10f64.powf(lj), bandwidth: 10f64.powf(lw) }
            .check()
            .unwrap();
        all_finite(&mut obs, &seq)?;
    }
}

#[test]
fn invalid_parameters_name_the_field() {
    let friction = DahlParams { sigma0: 2.0, coulomb: 0.1, viscous: 0.04 };
    for (gain, name) in [
        (Gain::PassiveOutput { rho: 0.0 }, "rho"),
        (Gain::PassiveOutput { rho: f64::NAN }, "rho"),
        (Gain::Control { k: -1.0 }, "k"),
        (Gain::Control { k: f64::INFINITY }, "k"),
    ] {
        match (DahlObserverParams { friction, gain }).check() {
            Err(ObserverError::InvalidParameter { name: n, .. }) => assert_eq!(n, name),
            other => panic!("{gain:?}: {other:?}"),
        }
    }
    let bad = DahlParams { sigma0: -2.0, ..friction };
    assert!(matches!(
        DahlObserverParams { friction: bad, gain: Gain::None }.check(),
        Err(ObserverError::Friction(_))
    ));
    let bad = LuGreParams { stiction: 0.5, ..lugre(5.0) };
    assert!(matches!(
        LuGreObserverParams { friction: bad, gain: Gain::None }.check(),
        Err(ObserverError::Friction(_))
    ));
    assert!(matches!(
        DisturbanceObserverParams { inertia: 0.0, bandwidth: 1.0 }.check(),
        Err(ObserverError::InvalidParameter { name: "inertia", .. })
    ));
    let adaptive = AdaptiveLuGreObserverParams {
        friction: lugre(5.0),
        rho: 1.0,
        adaptation_gain: 1.0,
        initial_level: 3.0,
        min_level: 0.5,
        max_level: 2.0,
    };
    assert!(matches!(
        adaptive.check(),
        Err(ObserverError::InvalidParameter { name: "initial_level", .. })
    ));
    assert!(matches!(
        AdaptiveLuGreObserverParams { max_level: 0.4, ..adaptive }.check(),
        Err(ObserverError::InvalidParameter { name: "max_level", .. })
    ));
}

#[test]
fn invalid_inputs_are_errors_and_leave_the_state() {
    let friction = DahlParams { sigma0: 2.0, coulomb: 0.1, viscous: 0.04 };
    let mut obs = DahlObserverParams { friction, gain: Gain::Control { k: 1.0 } }.check().unwrap();
    obs.set_state(0.01).unwrap();
    let ok = ObserverInput { velocity: 0.1, ..ObserverInput::default() };
    assert_eq!(obs.update(&ok, -1e-3), Err(ObserverError::InvalidSamplePeriod { value: -1e-3 }));
    assert!(matches!(obs.update(&ok, f64::NAN), Err(ObserverError::InvalidSamplePeriod { .. })));
    let nan = ObserverInput { control: f64::NAN, ..ok };
    assert!(matches!(
        obs.update(&nan, 1e-3),
        Err(ObserverError::NonFiniteInput { name: "control", .. })
    ));
    assert_eq!(obs.state(), 0.01);
    // reset returns to ẑ(0) = 0 (thesis eq. 10), h = 0 changes nothing.
    obs.update(&ok, 0.0).unwrap();
    assert_eq!(obs.state(), 0.01);
    obs.reset();
    assert_eq!(obs.state(), 0.0);
    // Object safety: the same through a box.
    let mut boxed: Box<dyn FrictionObserver> = Box::new(obs);
    boxed.update(&ok, 1e-3).unwrap();
    assert!(boxed.state() > 0.0);
}
