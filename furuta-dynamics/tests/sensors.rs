//! Sensor and actuator models.
#![allow(clippy::unwrap_used, clippy::expect_used)]
use furuta_dynamics::{ActuatorParams, DynamicsError, FurutaState, SensorParams, Sensors};
use proptest::prelude::*;

fn state() -> FurutaState {
    FurutaState {
        theta: 0.123456,
        theta_dot: -0.5,
        phi: 1.0001,
        phi_dot: 0.25,
        friction_state: 0.0,
    }
}

#[test]
fn ideal_sensors_are_exact() {
    let m = Sensors::ideal().measure(&state());
    assert_eq!(m.as_vector(), state().mechanical());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn quantisation_step_and_error(theta in -4.0f64..4.0, phi in -10.0f64..10.0, counts in 100u32..5000) {
        let mut s = SensorParams { encoder_counts_per_rev: Some(counts), ..SensorParams::ideal() }
            .check().unwrap();
        let q = core::f64::consts::TAU / f64::from(counts);
        prop_assert!((s.quantum().unwrap() - q).abs() < 1e-15);
        let x = FurutaState { theta, phi, ..state() };
        let m = s.measure(&x);
        for (meas, truth) in [(m.theta, theta), (m.phi, phi)] {
            prop_assert!((meas - truth).abs() <= 0.5 * q + 1e-12);
            let k = meas / q;
            prop_assert!((k - k.round()).abs() < 1e-9);
        }
        // Velocities are not quantised.
        prop_assert_eq!(m.theta_dot, x.theta_dot);
    }
}

#[test]
fn offset_shifts_pendulum_angle_only() {
    let mut s =
        SensorParams { pendulum_angle_offset: 0.02, ..SensorParams::ideal() }.check().unwrap();
    let m = s.measure(&state());
    assert!((m.theta - (state().theta + 0.02)).abs() < 1e-15);
    assert_eq!(m.phi, state().phi);
}

#[cfg(feature = "noise")]
#[test]
fn noise_statistics_and_determinism() {
    let params =
        SensorParams { noise_std: [1e-3, 2e-2, 0.0, 5e-2], seed: 42, ..SensorParams::ideal() };
    let mut a = params.check().unwrap();
    let mut b = params.check().unwrap();
    let n = 20_000_i32;
    let mut sum = [0.0; 4];
    let mut sq = [0.0; 4];
    let x = state();
    for _ in 0..n {
        let ma = a.measure(&x);
        let mb = b.measure(&x);
        assert_eq!(ma, mb, "same seed, same noise");
        let e = ma.as_vector() - x.mechanical();
        for k in 0..4 {
            sum[k] += e[k];
            sq[k] += e[k] * e[k];
        }
    }
    for k in 0..4 {
        let mean = sum[k] / f64::from(n);
        let std = (sq[k] / f64::from(n) - mean * mean).sqrt();
        let s = params.noise_std[k];
        // Standard error of the mean s/√n, of the std ≈ s/√(2n): 5 sigma bounds.
        assert!(mean.abs() <= 5.0 * s / (f64::from(n)).sqrt() + 1e-15, "mean {k}: {mean}");
        assert!((std - s).abs() <= 5.0 * s / (2.0 * f64::from(n)).sqrt() + 1e-15, "std {k}: {std}");
    }
    let mut c = SensorParams { seed: 43, ..params }.check().unwrap();
    assert_ne!(c.measure(&x), params.check().unwrap().measure(&x));
}

/// The seeded noise stream is pinned bit for bit: the `noise` feature only moved it behind a
/// feature gate, scenarios that use it must keep their numbers.
#[cfg(feature = "noise")]
#[test]
fn seeded_noise_is_bit_identical() {
    let mut s =
        SensorParams { noise_std: [1e-3, 2e-2, 0.0, 5e-2], seed: 42, ..SensorParams::ideal() }
            .check()
            .unwrap();
    let x = state();
    let got: Vec<[u64; 4]> = (0..3)
        .map(|_| {
            let m = s.measure(&x);
            [m.theta.to_bits(), m.theta_dot.to_bits(), m.phi.to_bits(), m.phi_dot.to_bits()]
        })
        .collect();
    let expected: Vec<[u64; 4]> = PINNED_NOISE.to_vec();
    assert_eq!(got, expected, "{got:x?}");
}

#[cfg(feature = "noise")]
const PINNED_NOISE: [[u64; 4]; 3] = [
    [0x3fbfba232c4823bb, 0xbfde4ada0bcae128, 0x3ff00068db8bac71, 0x3fcea6841a49d2d6],
    [0x3fbfba07c0f44c07, 0xbfe053e6a32f9083, 0x3ff00068db8bac71, 0x3fca05c50b9e1177],
    [0x3fbf591ede6fa8d6, 0xbfded3a0aff35807, 0x3ff00068db8bac71, 0x3fd6c9fedf79f4d1],
];

/// Without the `noise` feature a noise level is a typed error, not silently ignored.
#[cfg(not(feature = "noise"))]
#[test]
fn noise_needs_the_feature() {
    let bad = SensorParams { noise_std: [0.0, 0.0, 0.0, 1e-3], ..SensorParams::ideal() }.check();
    assert!(matches!(
        bad,
        Err(DynamicsError::FeatureRequired { feature: "noise", name: "noise_std[phi_dot]", .. })
    ));
    // Quantisation and offset still work.
    let mut s = SensorParams { encoder_counts_per_rev: Some(1000), ..SensorParams::ideal() }
        .check()
        .unwrap();
    let q = core::f64::consts::TAU / 1000.0;
    let m = s.measure(&state());
    assert!((m.phi / q - (m.phi / q).round()).abs() < 1e-9);
}

#[test]
fn sensor_validation() {
    let bad = SensorParams { noise_std: [0.0, -1.0, 0.0, 0.0], ..SensorParams::ideal() }.check();
    assert!(matches!(
        bad,
        Err(DynamicsError::InvalidParameter { name: "noise_std[theta_dot]", .. })
    ));
    let bad = SensorParams { encoder_counts_per_rev: Some(0), ..SensorParams::ideal() }.check();
    assert!(matches!(
        bad,
        Err(DynamicsError::InvalidParameter { name: "encoder_counts_per_rev", .. })
    ));
    let bad = SensorParams { pendulum_angle_offset: f64::NAN, ..SensorParams::ideal() }.check();
    assert!(bad.is_err());
}

#[test]
fn defaults_are_the_ideal_devices() {
    assert_eq!(SensorParams::default(), SensorParams::ideal());
    let a = ActuatorParams::default().check().unwrap();
    assert_eq!(a, furuta_dynamics::Actuator::ideal());
}

#[test]
fn actuator_gain_and_saturation() {
    let a = ActuatorParams { gain: 2.0, saturation: Some(0.5) }.check().unwrap();
    assert_eq!(a.apply(0.1), 0.2);
    assert_eq!(a.apply(3.0), 1.0);
    assert_eq!(a.apply(-3.0), -1.0);
    assert!(a.apply(f64::NAN).is_nan());
    let free = ActuatorParams { gain: 1.5, saturation: None }.check().unwrap();
    assert_eq!(free.apply(10.0), 15.0);
    assert!(ActuatorParams { gain: 1.0, saturation: Some(0.0) }.check().is_err());
    assert!(ActuatorParams { gain: f64::NAN, saturation: None }.check().is_err());
}
