//! The warm-started per-sample design against cold designs: along the thesis's sine
//! reference (SPEC §5), through `VelocityTracking`, on random systems, and its fallback.
#![allow(clippy::unwrap_used)]

use control::Controller;
use control::discretize::zoh_static;
use control::lq::{
    LqDesignN, Solver, WARM_MAX_STEPS, dlqr_static, dlqr_warm_static, lqr_static, lqr_warm_static,
};
use control::riccati::RiccatiOptions;
use control::thesis::Weights;
use control::thesis::{Design, VelocityTracking};
use furuta_dynamics::{FurutaParams, linearize_velocity};
use nalgebra::{Matrix2, Matrix3, SMatrix, SVector, Vector2, Vector3};
use proptest::prelude::*;

fn velocity_model(w0: f64) -> (Matrix3<f64>, Vector3<f64>) {
    let m = linearize_velocity(&FurutaParams::lund_2002(), w0);
    (m.a, m.b)
}

/// SPEC §5: `φ̇_ref(t) = sin(−πt/10)`.
fn sine(t: f64) -> f64 {
    (-std::f64::consts::PI * t / 10.0).sin()
}

fn relative_gain_error<const N: usize>(warm: &LqDesignN<N>, cold: &LqDesignN<N>) -> f64 {
    (warm.gain - cold.gain).norm() / cold.gain.norm()
}

/// Follows the sine for 20 s at period `h`, warm-starting every design from the previous
/// one, and compares each with a cold design of the same sample.
fn follow_sine(h: f64, discrete: bool) -> (usize, f64) {
    let w = Weights::velocity();
    let options = RiccatiOptions::default();
    let samples = (20.0 / h).round() as usize;
    let model = |t: f64| {
        let (a, b) = velocity_model(sine(t));
        if discrete { zoh_static(&a, &b, h).unwrap() } else { (a, b) }
    };
    let cold_at = |a: &Matrix3<f64>, b: &Vector3<f64>| {
        if discrete {
            dlqr_static(a, b, &w.q, w.r).unwrap()
        } else {
            lqr_static(a, b, &w.q, w.r).unwrap()
        }
    };
    let (a, b) = model(0.0);
    let mut previous = cold_at(&a, &b).s;
    let (mut warm_count, mut worst) = (0, 0.0f64);
    for k in 1..=samples {
        let (a, b) = model(k as f64 * h);
        let warm = if discrete {
            dlqr_warm_static::<3, 6>(&a, &b, &w.q, w.r, &previous, &options).unwrap()
        } else {
            lqr_warm_static::<3, 6>(&a, &b, &w.q, w.r, &previous, &options).unwrap()
        };
        let cold = cold_at(&a, &b);
        let err = relative_gain_error(&warm, &cold);
        assert!(err <= 1e-9, "sample {k}: relative gain error {err:e}");
        assert!(warm.residual <= 1e-10);
        if warm.solver == Solver::WarmStart {
            warm_count += 1;
            assert!(warm.iterations <= 2, "sample {k}: {} steps", warm.iterations);
        }
        worst = worst.max(err);
        previous = warm.s;
    }
    assert_eq!(warm_count, samples, "every sample along the sine is warm");
    (samples, worst)
}

#[test]
fn warm_continuous_design_follows_the_sine_reference() {
    let (samples, worst) = follow_sine(1e-3, false);
    assert_eq!(samples, 20_000);
    assert!(worst <= 1e-9);
}

#[test]
fn warm_discrete_design_follows_the_sine_reference() {
    let (samples, worst) = follow_sine(1e-2, true);
    assert_eq!(samples, 2000);
    assert!(worst <= 1e-9);
}

/// The controller's warm-started gains equal the cold `gain_at` at every sample of a 20 s
/// run, and the statistics count one cold start and no fallback.
#[test]
fn velocity_tracking_warm_equals_cold_along_the_sine() {
    for (design, h) in [(Design::Continuous, 1e-3f64), (Design::Discrete { h: 1e-2 }, 1e-2)] {
        let mut c = VelocityTracking::new(sine, velocity_model, design).unwrap();
        assert!(c.warm_start());
        let samples = (20.0 / h).round() as u64;
        for k in 0..samples {
            let t = k as f64 * h;
            let y = Vector3::new(0.01, -0.02, 0.3);
            let v = c.control(t, &y).unwrap();
            let (w0, gain) = c.last_gain().unwrap();
            let cold = c.gain_at(w0).unwrap();
            let err = (gain - cold).norm() / cold.norm();
            assert!(err <= 1e-9, "{design:?} t = {t}: {err:e}");
            let expected = -(cold * Vector3::new(0.01, -0.02, 0.3 - w0))[(0, 0)];
            assert!((v - expected).abs() <= 1e-9 * (1.0 + expected.abs()));
        }
        let stats = c.design_stats();
        assert_eq!(stats.cold, 1, "{design:?} {stats:?}");
        assert_eq!(stats.fallbacks, 0, "{design:?} {stats:?}");
        // t = 0 and t = 10 s both give φ̇_ref = 0 up to rounding: no repeated design is
        // skipped other than exact repeats, so cold + warm covers every sample.
        assert_eq!(stats.cold + stats.warm, samples, "{design:?} {stats:?}");
        assert!(stats.warm_steps <= 2 * stats.warm);
        assert_eq!(stats.fallback_rate(), 0.0);
        c.reset();
        assert_eq!(c.design_stats(), control::thesis::DesignStats::default());
    }
}

/// A jump of the reference from 0 to 20 rad/s takes the previous `S` too far for
/// `WARM_MAX_STEPS` steps: the warm start falls back, and the gain is the cold one.
#[test]
fn reference_jump_falls_back_to_the_cold_design() {
    let jump = |t: f64| if t < 0.5 { 0.0 } else { 20.0 };
    for design in [Design::Continuous, Design::Discrete { h: 1e-2 }] {
        let mut c = VelocityTracking::new(jump, velocity_model, design).unwrap();
        let y = Vector3::new(0.0, 0.0, 0.0);
        c.control(0.0, &y).unwrap();
        c.control(0.6, &y).unwrap();
        let stats = c.design_stats();
        assert_eq!((stats.cold, stats.warm, stats.fallbacks), (1, 0, 1), "{design:?}");
        assert_eq!(stats.fallback_rate(), 1.0);
        let (w0, gain) = c.last_gain().unwrap();
        assert_eq!(w0, 20.0);
        assert_eq!(gain, c.gain_at(20.0).unwrap());
        // The next sample warm-starts from the cold design at the new reference.
        c.control(0.7, &Vector3::new(0.0, 0.0, 20.0)).unwrap();
        assert_eq!(c.design_stats().fallbacks, 1);
    }
    let mut off = VelocityTracking::new(sine, velocity_model, Design::Continuous)
        .unwrap()
        .with_warm_start(false);
    for k in 0..10 {
        off.control(f64::from(k) * 1e-3, &Vector3::zeros()).unwrap();
    }
    let stats = off.design_stats();
    assert_eq!((stats.cold, stats.warm, stats.fallbacks), (10, 0, 0));
}

/// Direct fallbacks of the function: a non-finite or non-stabilising start, and a start
/// too far away, all return exactly the cold design.
#[test]
fn bad_starts_return_the_cold_design() {
    let w = Weights::velocity();
    let options = RiccatiOptions::default();
    let (a, b) = velocity_model(0.3);
    let cold = lqr_static(&a, &b, &w.q, w.r).unwrap();
    let (ad, bd) = zoh_static(&a, &b, 1e-2).unwrap();
    let dcold = dlqr_static(&ad, &bd, &w.q, w.r).unwrap();
    let far = lqr_static(&velocity_model(20.0).0, &velocity_model(20.0).1, &w.q, w.r).unwrap();
    for start in [Matrix3::from_element(f64::NAN), Matrix3::zeros(), far.s] {
        let warm = lqr_warm_static::<3, 6>(&a, &b, &w.q, w.r, &start, &options).unwrap();
        assert_ne!(warm.solver, Solver::WarmStart);
        assert_eq!(warm.gain, cold.gain);
        let warm = dlqr_warm_static::<3, 6>(&ad, &bd, &w.q, w.r, &start, &options).unwrap();
        assert_ne!(warm.solver, Solver::WarmStart);
        assert_eq!(warm.gain, dcold.gain);
    }
    // Ill-posed problems still report the cold path's errors.
    assert!(lqr_warm_static::<3, 6>(&a, &b, &w.q, -1.0, &cold.s, &options).is_err());
    assert!(dlqr_warm_static::<3, 6>(&ad, &bd, &w.q, 0.0, &dcold.s, &options).is_err());
}

/// Known answers: the double integrator (`Q = I`, `r = 1`: `L = [1, √3]`) and the scalar
/// equations, warm-started from a perturbed solution.
#[test]
fn warm_start_known_answers() {
    let options = RiccatiOptions::default();
    let a = Matrix2::new(0.0, 1.0, 0.0, 0.0);
    let b = Vector2::new(0.0, 1.0);
    let exact = Matrix2::new(3f64.sqrt(), 1.0, 1.0, 3f64.sqrt());
    let start = exact + Matrix2::new(1e-3, -2e-3, -2e-3, 5e-4);
    let d = lqr_warm_static::<2, 3>(&a, &b, &Matrix2::identity(), 1.0, &start, &options).unwrap();
    assert_eq!(d.solver, Solver::WarmStart);
    assert!(d.iterations <= WARM_MAX_STEPS);
    assert!((d.s - exact).norm() < 1e-12);
    assert!((d.gain[0] - 1.0).abs() < 1e-12 && (d.gain[1] - 3f64.sqrt()).abs() < 1e-12);

    // Scalar CARE 2as − s²b²/r + q = 0: s = r(a + √(a² + b²q/r))/b².
    let (a1, b1, q1, r1) = (0.7f64, 2.0f64, 3.0f64, 0.5f64);
    let s = r1 * (a1 + (a1 * a1 + b1 * b1 * q1 / r1).sqrt()) / (b1 * b1);
    let m = |x: f64| SMatrix::<f64, 1, 1>::new(x);
    let v = SVector::<f64, 1>::new(b1);
    let d = lqr_warm_static::<1, 1>(&m(a1), &v, &m(q1), r1, &m(1.01 * s), &options).unwrap();
    assert_eq!(d.solver, Solver::WarmStart);
    assert!((d.s[(0, 0)] - s).abs() < 1e-12 * s);
    // Scalar DARE s = a²s − a²b²s²/(r + b²s) + q  ⇔  b²s² + (r(1 − a²) − qb²)s − qr = 0.
    let (a1, b1, q1, r1) = (1.2f64, 0.5f64, 1.0f64, 2.0f64);
    let p = r1 * (1.0 - a1 * a1) - q1 * b1 * b1;
    let s = (-p + (p * p + 4.0 * b1 * b1 * q1 * r1).sqrt()) / (2.0 * b1 * b1);
    let v = SVector::<f64, 1>::new(b1);
    let d = dlqr_warm_static::<1, 1>(&m(a1), &v, &m(q1), r1, &m(0.99 * s), &options).unwrap();
    assert_eq!(d.solver, Solver::WarmStart);
    assert!((d.s[(0, 0)] - s).abs() < 1e-12 * s);
}

fn random_system<const N: usize>(
    entries: &[f64],
    inputs: &[f64],
) -> (SMatrix<f64, N, N>, SVector<f64, N>) {
    let a = SMatrix::<f64, N, N>::from_fn(|i, j| entries[i * N + j]);
    // A companion-like last row keeps (A, b) controllable for almost every draw.
    let b = SVector::<f64, N>::from_fn(|i, _| inputs[i] + if i + 1 == N { 1.0 } else { 0.0 });
    (a, b)
}

/// `1e-9` where the cold design's residual is at most 1e-13; otherwise unbounded.
fn tolerance<const N: usize>(_warm: &LqDesignN<N>, cold: &LqDesignN<N>) -> f64 {
    if cold.residual <= 1e-13 { 1e-9 } else { f64::INFINITY }
}

fn perturbation<const N: usize>(entries: &[f64], size: f64) -> SMatrix<f64, N, N> {
    SMatrix::<f64, N, N>::from_fn(|i, j| size * entries[(i * N + j + 7) % entries.len()])
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 64,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x3a4d_2004),
        ..ProptestConfig::default()
    })]

    /// From the solution at a nearby `A` (perturbed by 1e-4), the warm start equals the
    /// cold design, and when it is accepted its closed loop is stable.
    ///
    /// The cold design is the yardstick only where it is itself accurate: on
    /// ill-conditioned draws its residual (up to ~1e-11, against ~1e-14 of the warm start)
    /// moves its gain by more than 1e-9, so those draws compare warm against cold only
    /// through the residual check, not the gain.
    #[test]
    fn warm_equals_cold_on_random_systems(
        entries in prop::collection::vec(-1.0..1.0f64, 16),
        inputs in prop::collection::vec(-0.5..0.5f64, 4),
        qd in prop::collection::vec(0.1..10.0f64, 4),
        r in 0.1..10.0f64,
    ) {
        let options = RiccatiOptions::default();
        let (a, b) = random_system::<4>(&entries, &inputs);
        let q = SMatrix::<f64, 4, 4>::from_diagonal(&SVector::<f64, 4>::from_column_slice(&qd));
        let near = a + perturbation::<4>(&entries, 1e-4);
        let Ok(start) = lqr_static(&near, &b, &q, r) else { return Ok(()) };
        let Ok(cold) = lqr_static(&a, &b, &q, r) else { return Ok(()) };
        let warm = lqr_warm_static::<4, 10>(&a, &b, &q, r, &start.s, &options).unwrap();
        prop_assert!(relative_gain_error(&warm, &cold) <= tolerance(&warm, &cold));
        prop_assert!(warm.residual <= 1e-10);
        if warm.solver == Solver::WarmStart {
            for p in warm.closed_loop_poles().unwrap() {
                prop_assert!(p.re < 0.0);
            }
        }

        let (ad, bd) = zoh_static(&a, &b, 0.1).unwrap();
        let (nd, nbd) = zoh_static(&near, &b, 0.1).unwrap();
        let Ok(start) = dlqr_static(&nd, &nbd, &q, r) else { return Ok(()) };
        let Ok(cold) = dlqr_static(&ad, &bd, &q, r) else { return Ok(()) };
        let warm = dlqr_warm_static::<4, 10>(&ad, &bd, &q, r, &start.s, &options).unwrap();
        prop_assert!(relative_gain_error(&warm, &cold) <= tolerance(&warm, &cold));
        prop_assert!(warm.residual <= 1e-10);
        if warm.solver == Solver::WarmStart {
            for p in warm.closed_loop_poles().unwrap() {
                prop_assert!(p.norm() < 1.0);
            }
        }
    }
}

/// Along the thesis's sine the extrapolated warm start needs one Newton–Kleinman / Hewer
/// step per sample, bar the first few samples and the turns of the reference.
#[test]
fn velocity_tracking_takes_one_step_per_sample_along_the_sine() {
    for (design, h) in [(Design::Continuous, 1e-3f64), (Design::Discrete { h: 1e-2 }, 1e-2)] {
        let mut c = VelocityTracking::new(sine, velocity_model, design).unwrap();
        let samples = (20.0 / h).round() as u32;
        for k in 0..samples {
            c.control(f64::from(k) * h, &Vector3::zeros()).unwrap();
        }
        let stats = c.design_stats();
        assert_eq!((stats.cold, stats.fallbacks), (1, 0), "{design:?} {stats:?}");
        let mean = stats.warm_steps as f64 / stats.warm as f64;
        eprintln!("{design:?}: {stats:?}, mean {mean}");
        assert!(mean <= 1.05, "{design:?}: {mean} steps per sample, {stats:?}");
    }
}
