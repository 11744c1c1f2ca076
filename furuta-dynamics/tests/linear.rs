//! Linearisations (SPEC §1.4) against the nonlinear model.
#![allow(clippy::unwrap_used, clippy::expect_used)]
use friction_models::NoFriction;
use furuta_dynamics::{Furuta, FurutaParams, FurutaState, linearize_position, linearize_velocity};
use nalgebra::{Matrix4, Vector4};
use proptest::prelude::*;

fn rhs(p: &Furuta<NoFriction>, y: &Vector4<f64>, u: f64) -> Vector4<f64> {
    let s =
        FurutaState { theta: y[0], theta_dot: y[1], phi: y[2], phi_dot: y[3], friction_state: 0.0 };
    let (a, b) = p.accelerations(&s, u);
    Vector4::new(y[1], a, y[3], b)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn analytic_equals_numerical_jacobian(phi_dot0 in -10.0f64..10.0) {
        let params = FurutaParams::lund_2002();
        let p = Furuta::new(params, NoFriction);
        let x0 = Vector4::new(0.0, 0.0, 0.0, phi_dot0);
        let e = 1e-6;
        let mut a = Matrix4::zeros();
        for k in 0..4 {
            let mut d = Vector4::zeros();
            d[k] = e;
            a.set_column(k, &((rhs(&p, &(x0 + d), 0.0) - rhs(&p, &(x0 - d), 0.0)) / (2.0 * e)));
        }
        let b = (rhs(&p, &x0, e) - rhs(&p, &x0, -e)) / (2.0 * e);
        let lin = linearize_position(&params, phi_dot0);
        let scale = 1.0 + lin.a.norm();
        prop_assert!((lin.a - a).norm() < 1e-6 * scale, "A {} vs {}", lin.a, a);
        prop_assert!((lin.b - b).norm() < 1e-6 * (1.0 + lin.b.norm()));
        // The velocity model is the position model without the arm-angle row and column.
        let vel = linearize_velocity(&params, phi_dot0);
        let keep = [0usize, 1, 3];
        for (i, &ri) in keep.iter().enumerate() {
            prop_assert_eq!(vel.b[i], lin.b[ri]);
            for (j, &cj) in keep.iter().enumerate() {
                prop_assert_eq!(vel.a[(i, j)], lin.a[(ri, cj)]);
            }
        }
    }
}

#[test]
fn spec_formula_known_values() {
    // SPEC §1.4 evaluated by hand for φ̇0 = 0: θ̈/θ = Ja δ/D, θ̈/u = −γ/D.
    let p = FurutaParams::lund_2002();
    let d = 0.003840221667 * 0.003544330092 - 0.002578625f64.powi(2);
    let lin = linearize_position(&p, 0.0);
    assert!((lin.a[(1, 0)] - 0.003544330092 * 0.10325025 / d).abs() < 1e-6);
    assert!((lin.a[(3, 0)] + 0.002578625 * 0.10325025 / d).abs() < 1e-6);
    assert!((lin.b[1] + 0.002578625 / d).abs() < 1e-6);
    assert!((lin.b[3] - 0.003840221667 / d).abs() < 1e-6);
}

#[test]
fn linear_response_matches_nonlinear_for_small_angles() {
    let params = FurutaParams::lund_2002();
    let p = Furuta::new(params, NoFriction);
    let lin = linearize_position(&params, 0.0);
    let eps = 1e-4;
    let mut x =
        FurutaState { theta: eps, theta_dot: 0.0, phi: 0.0, phi_dot: 0.0, friction_state: 0.0 };
    let mut y = x.mechanical();
    let h = 1e-3;
    let u = 2e-4;
    for _ in 0..300 {
        p.step(&mut x, u, h, 4).unwrap();
        // The linear model by RK4 with the same step.
        let f = |v: &Vector4<f64>| lin.a * v + lin.b * u;
        for _ in 0..4 {
            let dt = h / 4.0;
            let k1 = f(&y);
            let k2 = f(&(y + k1 * (dt / 2.0)));
            let k3 = f(&(y + k2 * (dt / 2.0)));
            let k4 = f(&(y + k3 * dt));
            y += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0);
        }
    }
    let diff = (x.mechanical() - y).norm();
    let size = y.norm();
    // After 0.3 s the unstable mode has grown the state by a large factor, still small.
    assert!(size > 10.0 * eps && size < 0.2, "{size}");
    // Nonlinear terms are cubic in θ: relative error ~ θ² ~ 1e-6.
    assert!(diff / size < 1e-4, "relative deviation {}", diff / size);
}
