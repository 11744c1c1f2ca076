//! The adaptive Dormand–Prince 5(4) integrator against closed-form solutions.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use furuta_dynamics::dopri::integrate;
use furuta_dynamics::{DoPriOptions, DynamicsError};
use nalgebra::{Vector1, Vector2};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn linear_decay_matches_exponential(lambda in -5.0f64..2.0, x0 in -3.0f64..3.0,
                                        t1 in 0.1f64..3.0) {
        let opts = DoPriOptions { rtol: 1e-10, atol: 1e-12, ..DoPriOptions::default() };
        let (x, stats) = integrate(|_t, x: &Vector1<f64>| x * lambda, 0.0, Vector1::new(x0), t1, &opts).unwrap();
        let exact = x0 * (lambda * t1).exp();
        prop_assert!((x[0] - exact).abs() < 1e-8 * (1.0 + exact.abs()), "{} vs {}", x[0], exact);
        prop_assert!(stats.accepted > 0);
        prop_assert_eq!(stats.evaluations, 1 + 6 * (stats.accepted + stats.rejected));
    }

    #[test]
    fn harmonic_oscillator_and_time_dependence(w in 0.5f64..20.0) {
        // ẍ = −w² x + cos t: x(t) = (cos t − cos w t)/(w² − 1) from rest (w ≠ 1).
        prop_assume!((w - 1.0).abs() > 0.1);
        let opts = DoPriOptions { rtol: 1e-11, atol: 1e-13, ..DoPriOptions::default() };
        let f = |t: f64, x: &Vector2<f64>| Vector2::new(x[1], -w * w * x[0] + t.cos());
        let t1 = 5.0;
        let (x, _) = integrate(f, 0.0, Vector2::zeros(), t1, &opts).unwrap();
        let exact = (t1.cos() - (w * t1).cos()) / (w * w - 1.0);
        prop_assert!((x[0] - exact).abs() < 1e-8, "{} vs {}", x[0], exact);
    }
}

#[test]
fn tolerance_controls_the_error() {
    let f = |_t: f64, x: &Vector2<f64>| Vector2::new(x[1], -x[0]);
    let mut last = f64::INFINITY;
    for rtol in [1e-4, 1e-7, 1e-10] {
        let opts = DoPriOptions { rtol, atol: rtol * 1e-2, ..DoPriOptions::default() };
        let (x, _) = integrate(f, 0.0, Vector2::new(1.0, 0.0), 10.0, &opts).unwrap();
        let err = (x[0] - 10f64.cos()).abs() + (x[1] + 10f64.sin()).abs();
        assert!(err < last, "error {err:e} at rtol {rtol:e}");
        assert!(err < 1e3 * rtol);
        last = err;
    }
}

#[test]
fn failures_are_errors() {
    let opts = DoPriOptions { max_steps: 10, ..DoPriOptions::default() };
    let f = |_t: f64, x: &Vector1<f64>| x * -1e4;
    let r = integrate(f, 0.0, Vector1::new(1.0), 10.0, &opts);
    assert!(matches!(r, Err(DynamicsError::TooManySteps { max_steps: 10, .. })));
    let r = integrate(f, 1.0, Vector1::new(1.0), 0.0, &DoPriOptions::default());
    assert!(matches!(r, Err(DynamicsError::InvalidStep { .. })));
    // Finite-time blow-up ẋ = x²: the step size collapses near t = 1.
    let g = |_t: f64, x: &Vector1<f64>| Vector1::new(x[0] * x[0]);
    let r = integrate(g, 0.0, Vector1::new(1.0), 2.0, &DoPriOptions::default());
    assert!(r.is_err(), "{r:?}");
}
