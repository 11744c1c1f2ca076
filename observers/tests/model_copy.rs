//! `K = 0` with exact parameters: the observer is a copy of the model and its error obeys
//! `ė = −(σ0|v|/g(v)) e` (SPEC §3.3). For a velocity held over each sample the exact
//! updates of plant and observer give `e_{k+1} = e_k exp(−σ0|v_k|h/g(v_k))`.
#![allow(clippy::unwrap_used)] // tests and benches may unwrap

mod common;

use friction_models::{DahlParams, FrictionModel, LuGreParams, MicroDamping};
use observers::{DahlObserverParams, FrictionObserver, Gain, LuGreObserverParams, ObserverInput};
use proptest::prelude::*;

fn lugre_params() -> impl Strategy<Value = LuGreParams> {
    (0.0..4.0f64, 0.0..2.0f64, 0.0..1.0f64, 0.05..1.0f64, 1.0..2.0f64, -4.0..-1.0f64).prop_map(
        |(ls0, s1, s2, fc, ratio, lvs)| LuGreParams {
            sigma0: 10f64.powf(ls0 + 1.0),
            sigma1: s1,
            viscous: s2,
            coulomb: fc,
            stiction: fc * ratio,
            stribeck_velocity: 10f64.powf(lvs),
            micro_damping: MicroDamping::Constant,
        },
    )
}

/// A velocity signal with sign changes, stops and fast stretches.
fn velocities() -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(prop_oneof![Just(0.0), -1e-3..1e-3f64, -2.0..2.0f64], 1..200)
}

/// Checks one step against the predicted decay factor; returns the factor.
fn check_step(e_before: f64, e_after: f64, factor: f64, scale: f64) -> Result<(), TestCaseError> {
    let tol = 1e-12 * (e_before.abs() + scale);
    prop_assert!(e_after.abs() <= e_before.abs() + tol, "error grew: {e_before} -> {e_after}");
    prop_assert!(
        (e_after - factor * e_before).abs() <= tol,
        "rate: {e_after} vs predicted {}",
        factor * e_before
    );
    Ok(())
}

proptest! {
    #![proptest_config(common::seeded(64))]

    #[test]
    fn dahl_error_decays_at_the_predicted_rate(
        (ls0, fc, fv) in (0.0..5.0f64, 0.01..1.0f64, 0.0..0.1f64),
        z0 in -1.0..1.0f64, zhat0 in -1.0..1.0f64,
        lh in -5.0..-1.0f64,
        vs in velocities(),
    ) {
        let friction = DahlParams { sigma0: 10f64.powf(ls0), coulomb: fc, viscous: fv };
        let plant = friction.check().unwrap();
        let mut obs = DahlObserverParams { friction, gain: Gain::None }.check().unwrap();
        let (s0, h) = (friction.sigma0, 10f64.powf(lh));
        let (mut z, scale) = (z0 * fc / s0, fc / s0);
        obs.set_state(zhat0 * fc / s0).unwrap();
        let e0 = z - obs.state();
        let mut log_decay = 0.0;
        for &v in &vs {
            let input = ObserverInput { velocity: v, ..ObserverInput::default() };
            // The estimate error is σ0 e: the force error tracks the state error.
            let f_err = plant.force(v, z) - obs.estimate(&input);
            prop_assert!((f_err - s0 * (z - obs.state())).abs() <= 1e-12 * (fc + fv * v.abs()));
            let e = z - obs.state();
            z = plant.advance(v, z, h);
            obs.update(&input, h).unwrap();
            let rate = s0 * v.abs() / fc;
            log_decay += rate * h;
            check_step(e, z - obs.state(), (-rate * h).exp(), scale)?;
        }
        let e_n = z - obs.state();
        let predicted = e0 * (-log_decay).exp();
        prop_assert!((e_n - predicted).abs() <= 1e-9 * (e0.abs() + scale));
    }

    #[test]
    fn lugre_error_decays_at_the_predicted_rate(
        friction in lugre_params(),
        z0 in -1.0..1.0f64, zhat0 in -1.0..1.0f64,
        lh in -5.0..-1.0f64,
        vs in velocities(),
    ) {
        let plant = friction.check().unwrap();
        let mut obs = LuGreObserverParams { friction, gain: Gain::None }.check().unwrap();
        let (s0, h) = (friction.sigma0, 10f64.powf(lh));
        let scale = friction.stiction / s0;
        let mut z = z0 * scale;
        obs.set_state(zhat0 * scale).unwrap();
        let e0 = z - obs.state();
        let mut log_decay = 0.0;
        for &v in &vs {
            let input = ObserverInput { velocity: v, ..ObserverInput::default() };
            let g = plant.stribeck_curve(v);
            let e = z - obs.state();
            // F − F̂ = (σ0 − σ1 σ0|v|/g) e for K = 0.
            let f_err = plant.force(v, z) - obs.estimate(&input);
            let expected = (s0 - friction.sigma1 * s0 * v.abs() / g) * e;
            prop_assert!((f_err - expected).abs() <= 1e-9 * (friction.stiction + v.abs() * (friction.sigma1 + friction.viscous)));
            z = plant.advance(v, z, h);
            obs.update(&input, h).unwrap();
            let rate = s0 * v.abs() / g;
            log_decay += rate * h;
            check_step(e, z - obs.state(), (-rate * h).exp(), scale)?;
        }
        let e_n = z - obs.state();
        prop_assert!((e_n - e0 * (-log_decay).exp()).abs() <= 1e-9 * (e0.abs() + scale));
    }

    /// The velocity-dependent micro-damping does not change the bristle error dynamics.
    #[test]
    fn lugre_velocity_dependent_damping_error_never_grows(
        friction in lugre_params(), vd in 1e-3..1.0f64,
        zhat0 in -1.0..1.0f64, vs in velocities(),
    ) {
        let friction = LuGreParams { micro_damping: MicroDamping::VelocityDependent { vd }, ..friction };
        let plant = friction.check().unwrap();
        let mut obs = LuGreObserverParams { friction, gain: Gain::None }.check().unwrap();
        let scale = friction.stiction / friction.sigma0;
        obs.set_state(zhat0 * scale).unwrap();
        let mut z = 0.0;
        for &v in &vs {
            let e = z - obs.state();
            let input = ObserverInput { velocity: v, ..ObserverInput::default() };
            z = plant.advance(v, z, 1e-3);
            obs.update(&input, 1e-3).unwrap();
            let rate = friction.sigma0 * v.abs() / plant.stribeck_curve(v);
            check_step(e, z - obs.state(), (-rate * 1e-3).exp(), scale)?;
        }
    }
}

/// Known answer: at a standstill the model copy does not correct anything, and at a held
/// speed the error after time t is e0 exp(−σ0|v|t/fc) exactly.
#[test]
fn dahl_known_answer() {
    let friction = DahlParams { sigma0: 2.0, coulomb: 0.1, viscous: 0.04 };
    let mut obs = DahlObserverParams { friction, gain: Gain::None }.check().unwrap();
    obs.set_state(0.01).unwrap();
    let still = ObserverInput::default();
    obs.update(&still, 1.0).unwrap();
    assert_eq!(obs.state(), 0.01);
    // Plant at its steady state fc/σ0 = 0.05 for v = 0.3; error 0.04 decays with rate 6/s.
    let input = ObserverInput { velocity: 0.3, ..ObserverInput::default() };
    for _ in 0..500 {
        obs.update(&input, 1e-3).unwrap();
    }
    let expected = 0.05 - 0.04 * (-6.0f64 * 0.5).exp();
    assert!((obs.state() - expected).abs() < 1e-14, "{} vs {expected}", obs.state());
    assert!((obs.estimate(&input) - (2.0 * expected + 0.04 * 0.3)).abs() < 1e-14);
}
