//! Controllers: fixed feedback, per-sample velocity designs, mode switching.
#![allow(clippy::unwrap_used)]

use control::ControlError;
use control::controller::{Controller, StateFeedback};
use control::discretize::zoh_static;
use control::lq::{dlqr_static, lqr_static};
use control::thesis::{Design, Mode, ModeSwitching, VelocityTracking, Weights};
use furuta_dynamics::{FurutaParams, linearize_position, linearize_velocity};
use nalgebra::{Matrix3, RowVector4, Vector3, Vector4};

fn velocity_model(w0: f64) -> (Matrix3<f64>, Vector3<f64>) {
    let m = linearize_velocity(&FurutaParams::lund_2002(), w0);
    (m.a, m.b)
}

#[test]
fn state_feedback_applies_factor_and_reference() {
    let gain = RowVector4::new(-2.0, -0.5, -0.25, -0.125);
    let mut c = StateFeedback::new(gain)
        .unwrap()
        .with_reference(Vector4::new(0.0, 0.0, 1.0, 0.0))
        .unwrap()
        .with_factor(2.0)
        .unwrap();
    let v = c.control(0.0, &Vector4::new(0.1, 0.2, 0.5, -1.0)).unwrap();
    // −2·(−0.2 − 0.1 + 0.125 + 0.125) = 0.1
    assert!((v - 0.1).abs() < 1e-15);
    assert!(matches!(
        c.control(0.0, &Vector4::new(0.0, f64::NAN, 0.0, 0.0)),
        Err(ControlError::NonFiniteMeasurement { index: 1, .. })
    ));
    assert!(StateFeedback::new(gain).unwrap().with_factor(f64::INFINITY).is_err());
}

#[test]
fn velocity_tracking_redesigns_at_the_reference() {
    let reference = |t: f64| (-std::f64::consts::PI * t / 10.0).sin();
    let w = Weights::velocity();
    for design in [Design::Continuous, Design::Discrete { h: 0.01 }] {
        let mut c = VelocityTracking::new(reference, velocity_model, design).unwrap();
        for &t in &[0.0, 1.3, 7.7] {
            let y = Vector3::new(0.05, -0.1, 0.2);
            let v = c.control(t, &y).unwrap();
            let w0 = reference(t);
            let (a, b) = velocity_model(w0);
            let gain = match design {
                Design::Continuous => lqr_static(&a, &b, &w.q, w.r).unwrap().gain,
                Design::Discrete { h } => {
                    let (ad, bd) = zoh_static(&a, &b, h).unwrap();
                    dlqr_static(&ad, &bd, &w.q, w.r).unwrap().gain
                }
            };
            let expected = -(gain * Vector3::new(0.05, -0.1, 0.2 - w0))[(0, 0)];
            assert!((v - expected).abs() < 1e-12, "{design:?} t = {t}");
            assert_eq!(c.last_gain().unwrap().0, w0);
        }
    }
    assert!(VelocityTracking::new(reference, velocity_model, Design::Discrete { h: 0.0 }).is_err());
}

/// Closed loop on the discretised linear velocity model: the tracking error decays.
#[test]
fn velocity_tracking_stabilises_the_linear_model() {
    let h = 0.01;
    let w_ref = 0.5;
    let mut c = VelocityTracking::new(move |_| w_ref, velocity_model, Design::Discrete { h })
        .unwrap()
        .with_factor(1.0)
        .unwrap();
    let (a, b) = velocity_model(w_ref);
    let (ad, bd) = zoh_static(&a, &b, h).unwrap();
    // Error coordinates x = (θ, θ̇, φ̇ − φ̇_ref).
    let mut x = Vector3::new(0.1, 0.0, -w_ref);
    for k in 0..500 {
        let y = Vector3::new(x[0], x[1], x[2] + w_ref);
        let u = c.control(f64::from(k) * h, &y).unwrap();
        x = ad * x + bd * u;
    }
    assert!(x.norm() < 1e-4, "final error {x}");
}

#[test]
fn mode_switching_parks_in_position_mode_when_reference_is_held() {
    let reference = |t: f64| if (1.0..3.0).contains(&t) { 0.0 } else { 0.3 };
    let velocity = VelocityTracking::new(reference, velocity_model, Design::Continuous).unwrap();
    let p = linearize_position(&FurutaParams::lund_2002(), 0.0);
    let w = Weights::position();
    let gain = lqr_static(&p.a, &p.b, &w.q, w.r).unwrap().gain;
    let position = StateFeedback::new(gain).unwrap();
    let mut c = ModeSwitching::new(velocity, position, 1e-9, 0.5).unwrap();
    let y = Vector4::new(0.01, 0.0, 0.7, 0.0);
    for k in 0..40 {
        let t = f64::from(k) * 0.1;
        let v = c.control(t, &y).unwrap();
        let expected =
            if (1.5 - 1e-9..3.0 - 1e-9).contains(&t) { Mode::Position } else { Mode::Velocity };
        assert_eq!(c.mode(), expected, "t = {t}");
        if expected == Mode::Position {
            // The arm is held where position mode was entered (φ_ref = 0.7).
            assert!((v + (gain * Vector4::new(0.01, 0.0, 0.0, 0.0))[(0, 0)]).abs() < 1e-15);
        }
    }
    c.reset();
    assert_eq!(c.mode(), Mode::Velocity);
}

#[test]
fn sine_reference_never_enters_position_mode() {
    let reference = |t: f64| (-std::f64::consts::PI * t / 10.0).sin();
    let velocity = VelocityTracking::new(reference, velocity_model, Design::Continuous).unwrap();
    let position = StateFeedback::new(RowVector4::zeros()).unwrap();
    let mut c = ModeSwitching::new(velocity, position, 1e-3, 0.05).unwrap();
    for k in 0..2000 {
        c.control(f64::from(k) * 0.01, &Vector4::new(0.0, 0.0, 0.0, 0.0)).unwrap();
        assert_eq!(c.mode(), Mode::Velocity);
    }
}
