//! The disturbance observer: known answer for a constant disturbance, and tracking of a
//! Dahl friction torque on a simulated arm inertia.
#![allow(clippy::unwrap_used)] // tests and benches may unwrap

mod common;

use common::InertiaDahl;
use friction_models::{DahlParams, FrictionModel};
use observers::{DisturbanceObserverParams, FrictionObserver, ObserverInput};
use proptest::prelude::*;

proptest! {
    #![proptest_config(common::seeded(64))]

    /// `J ω̇ = u − d` at a constant speed (`u = d`): the sampled observer reproduces the
    /// continuous error solution `d̂(t) = d (1 − e^{−ω0 t}(1 + ω0 t))` at every sample,
    /// for any sample period (the update is the exact zero-order-hold solution).
    #[test]
    fn constant_disturbance_known_answer(
        lj in -4.0..0.0f64, lw in 0.0..3.0f64, d in -5.0..5.0f64, omega in -3.0..3.0f64,
        lh in -5.0..0.0f64, n in 1usize..200,
    ) {
        let (inertia, w0, h) = (10f64.powf(lj), 10f64.powf(lw), 10f64.powf(lh));
        let mut obs = DisturbanceObserverParams { inertia, bandwidth: w0 }.check().unwrap();
        obs.set_state(omega, 0.0).unwrap();
        let input = ObserverInput { velocity: omega, applied: d, ..ObserverInput::default() };
        for k in 1..=n {
            obs.update(&input, h).unwrap();
            let t = k as f64 * h;
            let expected = d * (1.0 - (-w0 * t).exp() * (1.0 + w0 * t));
            prop_assert!((obs.estimate(&input) - expected).abs() <= 1e-9 * (d.abs() + 1e-12),
                "t = {t}: {} vs {expected}", obs.estimate(&input));
            let w_expected = omega + d * t * (-w0 * t).exp() / inertia;
            prop_assert!((obs.velocity_estimate() - w_expected).abs() <= 1e-9 * (omega.abs() + d.abs() / (inertia * w0)));
        }
    }
}

/// A sinusoidal torque on the Furuta-sized arm inertia with Dahl friction: after the
/// transient the estimate follows the friction torque with the lag of a double pole at
/// `−ω0`: a ramp `Ḟ` is followed with the error `(2/ω0) Ḟ`.
#[test]
fn tracks_dahl_friction_on_an_arm() {
    let inertia = 3.544330092e-3; // Ja of lund-2002 (SPEC §1.2)
    let model = DahlParams { sigma0: 2.0, coulomb: 0.1, viscous: 0.04 }.check().unwrap();
    let plant = InertiaDahl { inertia, model };
    let h = 1e-3;
    let w0 = 200.0;
    let mut obs = DisturbanceObserverParams { inertia, bandwidth: w0 }.check().unwrap();
    let mut s = [0.0, 0.0, 0.0];
    let mut worst: f64 = 0.0;
    let mut max_rate: f64 = 0.0;
    let mut f_prev = 0.0;
    for k in 0..4000_u32 {
        let t = f64::from(k) * h;
        let u = 0.2 * (2.0 * t).sin();
        let input = ObserverInput { velocity: s[1], applied: u, ..ObserverInput::default() };
        let f = model.force(s[1], s[2]);
        if t > 0.5 {
            worst = worst.max((obs.estimate(&input) - f).abs());
            max_rate = max_rate.max((f - f_prev).abs() / h);
        }
        f_prev = f;
        obs.update(&input, h).unwrap();
        s = plant.step(s, u, h, 10);
    }
    let lag_bound = 2.0 / w0 * max_rate;
    assert!(
        worst > 0.0 && worst <= 1.2 * lag_bound,
        "worst error {worst} N·m, lag bound {lag_bound}"
    );
    assert!(worst < 0.02, "worst tracking error {worst} N·m (friction ~0.1 N·m)");
}
