//! Equations of motion: energy, structure, stability (SPEC §1.3).
#![allow(clippy::unwrap_used, clippy::expect_used)]
use friction_models::NoFriction;
use furuta_dynamics::{Furuta, FurutaParams, FurutaState, SampledPlant};
use proptest::prelude::*;

fn plant() -> Furuta<NoFriction> {
    Furuta::new(FurutaParams::lund_2002(), NoFriction)
}

/// `∇E · ẋ` computed by central differences of `energy` (a check independent of the
/// analytic identity).
fn energy_rate(p: &Furuta<NoFriction>, x: &FurutaState, tau: f64) -> f64 {
    let (tdd, pdd) = p.accelerations(x, tau);
    let e = 1e-6;
    let d = |f: &dyn Fn(&mut FurutaState, f64)| {
        let mut a = *x;
        let mut b = *x;
        f(&mut a, e);
        f(&mut b, -e);
        (p.energy(&a) - p.energy(&b)) / (2.0 * e)
    };
    d(&|s, h| s.theta += h) * x.theta_dot
        + d(&|s, h| s.theta_dot += h) * tdd
        + d(&|s, h| s.phi_dot += h) * pdd
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn energy_rate_is_arm_power(theta in -3.2f64..3.2, td in -5.0f64..5.0, pd in -5.0f64..5.0,
                                 tau in -1.0f64..1.0, bp in 0.0f64..0.01) {
        let p = plant().with_pendulum_damping(bp).unwrap();
        let x = FurutaState { theta, theta_dot: td, phi: 0.3, phi_dot: pd, friction_state: 0.0 };
        let (tdd, pdd) = p.accelerations(&x, tau);
        let e = 1e-6;
        let de = |f: &dyn Fn(&mut FurutaState, f64)| {
            let mut a = x; let mut b = x; f(&mut a, e); f(&mut b, -e);
            (p.energy(&a) - p.energy(&b)) / (2.0 * e)
        };
        let rate = de(&|s, h| s.theta += h) * td + de(&|s, h| s.theta_dot += h) * tdd
            + de(&|s, h| s.phi_dot += h) * pdd;
        let expected = tau * pd - bp * td * td;
        prop_assert!((rate - expected).abs() < 1e-6 * (1.0 + expected.abs()), "{} vs {}", rate, expected);
    }

    #[test]
    fn mass_matrix_coriolis_structure(theta in -3.2f64..3.2, td in -5.0f64..5.0,
                                       pd in -5.0f64..5.0, tau in -1.0f64..1.0) {
        let p = plant();
        let x = FurutaState { theta, theta_dot: td, phi: 0.0, phi_dot: pd, friction_state: 0.0 };
        let m = p.mass_matrix(theta);
        // Positive definite for every angle.
        prop_assert!(m[(0, 0)] > 0.0 && m.determinant() > 0.0);
        // Ṁ − 2C is skew-symmetric (Christoffel form).
        let e = 1e-6;
        let mdot = (p.mass_matrix(theta + e) - p.mass_matrix(theta - e)) / (2.0 * e) * td;
        let n = mdot - p.coriolis(&x) * 2.0;
        prop_assert!((n + n.transpose()).norm() < 1e-8);
        prop_assert!(n[(0, 0)].abs() < 1e-8 && n[(1, 1)].abs() < 1e-8);
        // M q̈ + C q̇ + G = (0, τ).
        let (tdd, pdd) = p.accelerations(&x, tau);
        let qd = nalgebra::Vector2::new(td, pd);
        let lhs = m * nalgebra::Vector2::new(tdd, pdd) + p.coriolis(&x) * qd + p.gravity(theta);
        prop_assert!((lhs - nalgebra::Vector2::new(0.0, tau)).norm() < 1e-9 * (1.0 + lhs.norm()));
    }
}

#[test]
fn energy_rate_helper_agrees_without_damping() {
    let p = plant();
    let x =
        FurutaState { theta: 0.7, theta_dot: -1.2, phi: 0.0, phi_dot: 2.0, friction_state: 0.0 };
    assert!((energy_rate(&p, &x, 0.3) - 0.3 * 2.0).abs() < 1e-6);
}

#[test]
fn energy_conserved_without_friction_and_torque() {
    let p = plant();
    let mut x =
        FurutaState { theta: 0.1, theta_dot: 0.0, phi: 0.0, phi_dot: 1.0, friction_state: 0.0 };
    let e0 = p.energy(&x);
    let mut worst: f64 = 0.0;
    for _ in 0..20_000 {
        p.step(&mut x, 0.0, 1e-3, 4).unwrap();
        worst = worst.max((p.energy(&x) - e0).abs() / e0.abs());
    }
    // The pendulum swung through large angles, so this is a real test of conservation.
    assert!(x.theta.abs() > 1.0 || x.theta_dot.abs() > 1.0);
    assert!(worst < 1e-8, "relative energy drift {worst:e}");
}

#[test]
fn energy_rate_matches_power_along_solution() {
    // ∫ τ φ̇ dt over a sample (trapezoid on a fine step) equals the energy change.
    let p = plant();
    let mut x =
        FurutaState { theta: 2.5, theta_dot: 0.3, phi: 0.0, phi_dot: -0.5, friction_state: 0.0 };
    let tau = 0.05;
    let mut work = 0.0;
    let e0 = p.energy(&x);
    for _ in 0..2000 {
        let v0 = x.phi_dot;
        p.step(&mut x, tau, 1e-4, 1).unwrap();
        work += 0.5 * 1e-4 * tau * (v0 + x.phi_dot);
    }
    let de = p.energy(&x) - e0;
    assert!((de - work).abs() < 1e-8 * (1.0 + work.abs()), "{de} vs {work}");
    assert!(work.abs() > 1e-3);
}

/// Numerical Jacobian of the frictionless mechanics at the state `x` (u = 0).
fn jacobian(p: &Furuta<NoFriction>, x: [f64; 4]) -> nalgebra::Matrix4<f64> {
    let f = |y: [f64; 4]| {
        let s = FurutaState {
            theta: y[0],
            theta_dot: y[1],
            phi: y[2],
            phi_dot: y[3],
            friction_state: 0.0,
        };
        let (a, b) = p.accelerations(&s, 0.0);
        nalgebra::Vector4::new(y[1], a, y[3], b)
    };
    let mut j = nalgebra::Matrix4::zeros();
    for k in 0..4 {
        let mut a = x;
        let mut b = x;
        a[k] += 1e-6;
        b[k] -= 1e-6;
        j.set_column(k, &((f(a) - f(b)) / 2e-6));
    }
    j
}

#[test]
fn upright_unstable_hanging_stable() {
    let p = plant();
    let up = jacobian(&p, [0.0; 4]).complex_eigenvalues();
    assert!(up.iter().any(|l| l.re > 1.0), "upright eigenvalues {up:?}");
    let down = jacobian(&p, [core::f64::consts::PI, 0.0, 0.0, 0.0]).complex_eigenvalues();
    // Hanging: eigenvalues on the imaginary axis (undamped oscillation plus the free arm).
    assert!(down.iter().all(|l| l.re.abs() < 1e-6), "hanging eigenvalues {down:?}");
    let w = FurutaParams::lund_2002().hanging_frequency();
    assert!(down.iter().any(|l| (l.im.abs() - w).abs() < 1e-6));
    // With pendulum damping the hanging position is asymptotically stable for the pendulum.
    let damped = plant().with_pendulum_damping(1e-3).unwrap();
    let mut x = FurutaState::at_rest(core::f64::consts::PI - 0.05);
    for _ in 0..20_000 {
        damped.step_sample(&mut x, 0.0, 1e-3).unwrap();
    }
    assert!((x.theta - core::f64::consts::PI).abs() < 0.05 * 0.2);
}

#[test]
fn small_oscillation_frequency_hanging() {
    let p = plant();
    let pi = core::f64::consts::PI;
    let mut x = FurutaState::at_rest(pi - 1e-4);
    let h = 1e-4;
    let mut crossings = Vec::new();
    let mut prev = x.theta - pi;
    for k in 0..100_000 {
        p.step(&mut x, 0.0, h, 1).unwrap();
        let now = x.theta - pi;
        if prev < 0.0 && now >= 0.0 {
            // Linear interpolation of the upward zero crossing.
            crossings.push((f64::from(k) + prev / (prev - now)) * h);
        }
        prev = now;
    }
    assert!(crossings.len() > 5);
    let n = crossings.len() - 1;
    let period = (crossings[n] - crossings[0]) / n as f64;
    let expected = 2.0 * pi / FurutaParams::lund_2002().hanging_frequency();
    assert!((period - expected).abs() / expected < 1e-5, "{period} vs {expected}");
}
