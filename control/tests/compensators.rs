//! Compensator blocks against closed forms (SPEC §3.2).
#![allow(clippy::unwrap_used)]

use control::ControlError;
use control::compensator::{
    Compensator, CompensatorInput, DeadZone, LowPass, NoCompensation, ObserverCompensation,
    PiParams, Saturation, StaticMapCompensation,
};
use control::thesis::FrictionFeedback;
use proptest::prelude::*;

fn input(t: f64, h: f64, velocity: f64, friction_estimate: f64) -> CompensatorInput {
    CompensatorInput { t, h, velocity, friction_estimate }
}

#[test]
fn low_pass_step_response_is_exact() {
    let (tau, h) = (0.05, 0.01);
    let mut lp = LowPass::new(tau).unwrap();
    for k in 1..=50 {
        let y = lp.update(1.0, h).unwrap();
        let exact = 1.0 - (-f64::from(k) * h / tau).exp();
        assert!((y - exact).abs() < 1e-14, "k = {k}");
    }
    lp.reset();
    assert_eq!(lp.output(), 0.0);
    assert!(LowPass::new(0.0).is_err() && LowPass::new(f64::NAN).is_err());
}

/// Issue 15: a NaN or negative step gave NaN or −2.7e43; now a typed error, state kept.
#[test]
fn low_pass_rejects_bad_steps_and_inputs() {
    let mut lp = LowPass::new(0.01).unwrap();
    let y = lp.update(1.0, 1e-3).unwrap();
    for h in [f64::NAN, -1.0, -1e-3, f64::INFINITY, f64::NEG_INFINITY] {
        assert!(
            matches!(lp.update(1.0, h), Err(ControlError::InvalidSamplePeriod { value }) if value.to_bits() == h.to_bits()),
            "h = {h}"
        );
        assert_eq!(lp.output(), y, "state kept for h = {h}");
    }
    assert!(matches!(
        lp.update(f64::NAN, 1e-3),
        Err(ControlError::NonFiniteSignal { name: "x", .. })
    ));
    assert_eq!(lp.output(), y);
    // h = 0 is a valid (empty) sample: the output stays.
    assert_eq!(lp.update(5.0, 0.0).unwrap(), y);

    // Friction feedback: the checked call gives the error, the plain one a NaN torque and
    // keeps the filter state.
    let mut ffb =
        FrictionFeedback::new(Saturation::symmetric(0.2).unwrap(), LowPass::new(0.05).unwrap());
    let bad = input(0.0, -1e-3, 0.0, 0.1);
    assert!(matches!(ffb.try_compensate(0.0, &bad), Err(ControlError::InvalidSamplePeriod { .. })));
    assert!(ffb.compensate(0.0, &bad).is_nan());
    assert_eq!(ffb.compensation(), 0.0);
    let good = input(0.0, 1e-3, 0.0, 0.1);
    assert!(ffb.try_compensate(0.0, &good).unwrap() > 0.0);
    assert!(matches!(
        ffb.try_compensate(f64::NAN, &good),
        Err(ControlError::NonFiniteSignal { name: "v", .. })
    ));
}

#[test]
fn pi_sequence() {
    // u_k = v_k + Ki I_k, I_{k+1} = I_k + h v_k, I_0 = 0.
    let mut pi = PiParams::plain(30.0).check().unwrap();
    let h = 0.001;
    let v = [1.0, 2.0, -1.0, 0.5];
    let expected = [1.0, 2.0 + 30.0 * 0.001, -1.0 + 30.0 * 0.003, 0.5 + 30.0 * 0.002];
    for (k, (&vk, &uk)) in (0u32..).zip(v.iter().zip(&expected)) {
        let u = pi.compensate(vk, &input(f64::from(k) * h, h, 0.0, 0.0));
        assert!((u - uk).abs() < 1e-15, "k = {k}: {u} vs {uk}");
    }
    pi.reset();
    assert_eq!(pi.integral(), 0.0);
}

#[test]
fn pi_ramp_and_anti_windup() {
    let mut pi = PiParams { ki: 60.0, ramp_time: 2.0, integral_limit: 0.3 }.check().unwrap();
    // Constant v = 1 over 1 s at h = 0.01: I reaches 1 unclamped, but |Ki I| ≤ 0.3 caps it.
    let h = 0.01;
    let mut last = 0.0;
    for k in 0..100 {
        last = pi.compensate(1.0, &input(f64::from(k) * h, h, 0.0, 0.0));
    }
    assert!((pi.integral() - 0.3 / 60.0).abs() < 1e-15);
    // At t = 0.99 the ramp gives Ki = 60·0.495.
    assert!((last - (1.0 + 60.0 * 0.495 * 0.005)).abs() < 1e-12, "{last}");
    assert!(PiParams { ki: -1.0, ramp_time: 0.0, integral_limit: 1.0 }.check().is_err());
    assert!(PiParams { ki: 1.0, ramp_time: 0.0, integral_limit: 0.0 }.check().is_err());
}

#[test]
fn static_map_respects_dead_zone() {
    let map = |w: f64| 0.1 * w.signum() + 0.04 * w;
    let mut comp = StaticMapCompensation::new(map, DeadZone::thesis());
    assert_eq!(comp.compensate(0.7, &input(0.0, 0.001, 0.005, 0.0)), 0.7);
    assert_eq!(comp.compensate(0.7, &input(0.0, 0.001, -0.0099, 0.0)), 0.7);
    let u = comp.compensate(0.7, &input(0.0, 0.001, 0.5, 0.0));
    assert!((u - (0.7 + 0.1 + 0.02)).abs() < 1e-15);
    let u = comp.compensate(0.7, &input(0.0, 0.001, -0.01, 0.0));
    assert!((u - (0.7 - 0.1 - 0.0004)).abs() < 1e-15);
    assert!(DeadZone::new(-0.1).is_err());
}

#[test]
fn friction_feedback_saturates_then_filters() {
    let mut ffb =
        FrictionFeedback::new(Saturation::symmetric(0.2).unwrap(), LowPass::new(0.05).unwrap());
    let h = 0.01;
    for k in 1..=20 {
        let u = ffb.compensate(1.0, &input(f64::from(k) * h, h, 0.3, 5.0));
        let exact = 0.2 * (1.0 - (-f64::from(k) * h / 0.05).exp());
        assert!((u - 1.0 - exact).abs() < 1e-14);
    }
    ffb.reset();
    assert_eq!(ffb.compensation(), 0.0);
    assert!(Saturation::new(1.0, -1.0).is_err());
}

#[test]
fn trivial_compensators() {
    let i = input(0.0, 0.01, 0.3, -0.25);
    assert_eq!(NoCompensation.compensate(0.5, &i), 0.5);
    assert_eq!(ObserverCompensation.compensate(0.5, &i), 0.25);
    let mut boxed: Box<dyn Compensator> = Box::new(ObserverCompensation);
    assert_eq!(boxed.compensate(0.5, &i), 0.25);
}

proptest! {
    #![proptest_config(ProptestConfig {
        rng_seed: proptest::test_runner::RngSeed::Fixed(0xc0),
        ..ProptestConfig::with_cases(64)
    })]

    /// The low pass is a convex combination: its output stays within the input range and
    /// its DC gain is 1.
    #[test]
    fn low_pass_is_bounded(inputs in proptest::collection::vec(-5.0..5.0f64, 1..50), tau in 1e-3..1.0f64, h in 1e-4..0.1f64) {
        let mut lp = LowPass::new(tau).unwrap();
        let (lo, hi) = inputs.iter().fold((0.0f64, 0.0f64), |(l, u), &x| (l.min(x), u.max(x)));
        for &x in &inputs {
            let y = lp.update(x, h).unwrap();
            prop_assert!(y >= lo - 1e-12 && y <= hi + 1e-12);
        }
    }

    #[test]
    fn saturation_bounds(x in -1e3..1e3f64, limit in 0.0..10.0f64) {
        let y = Saturation::symmetric(limit).unwrap().apply(x);
        prop_assert!(y.abs() <= limit);
        if x.abs() <= limit { prop_assert_eq!(y, x); }
    }
}
