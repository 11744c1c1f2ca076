//! `lq::lqr_cross` / `lq::dlqr_cross` (python-control's `lqr(A, B, Q, R, N)`): scalar
//! closed forms, the reduction to a standard problem (`Ā = A − BR⁻¹Nᵀ`,
//! `Q̄ = Q − NR⁻¹Nᵀ` give the same `S`, and `L = R⁻¹(BᵀS + Nᵀ)`), `N = 0` against `lqr`,
//! and shape / finiteness errors for `N`.
#![allow(clippy::unwrap_used, clippy::type_complexity)]

use control::ControlError;
use control::lq::{dlqr, dlqr_cross, lqr, lqr_cross};
use control::matrix::to_nalgebra as na;
use nalgebra::DMatrix;

fn scalar(v: f64) -> DMatrix<f64> {
    DMatrix::from_element(1, 1, v)
}

#[test]
fn scalar_closed_forms() {
    // Continuous, a = 0, b = q = r = 1, n = 1/2: −(s + n)² + 1 = 0, s = 1/2, L = 1,
    // closed loop −1.
    let d = lqr_cross(0.0, 1.0, 1.0, 1.0, 0.5).unwrap();
    assert!((d.s[(0, 0)] - 0.5).abs() < 1e-12);
    assert!((d.k[(0, 0)] - 1.0).abs() < 1e-12);
    assert!((d.e[0].re + 1.0).abs() < 1e-12);
    // Discrete, a = b = q = r = 1, n = 1/2: s = s − (s + n)²/(1 + s) + 1, i.e.
    // (s + 1/2)² = 1 + s, s = √3/2; L = (s + n)/(1 + s).
    let d = dlqr_cross(scalar(1.0), scalar(1.0), scalar(1.0), scalar(1.0), scalar(0.5)).unwrap();
    let s = 3f64.sqrt() / 2.0;
    assert!((d.s[(0, 0)] - s).abs() < 1e-12);
    assert!((d.k[(0, 0)] - (s + 0.5) / (1.0 + s)).abs() < 1e-12);
    assert!(d.residual < 1e-12);
}

fn example() -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let a = DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 0.0, 2.0, -0.5, 1.0, 0.0, 0.3, -1.0]);
    let b = DMatrix::from_row_slice(3, 2, &[0.0, 0.0, 1.0, 0.2, 0.0, 1.0]);
    let q = DMatrix::from_row_slice(3, 3, &[4.0, 0.5, 0.0, 0.5, 2.0, 0.1, 0.0, 0.1, 1.0]);
    let r = DMatrix::from_row_slice(2, 2, &[2.0, 0.3, 0.3, 1.0]);
    let n = DMatrix::from_row_slice(3, 2, &[0.4, -0.2, 0.1, 0.3, 0.0, 0.2]);
    (a, b, q, r, n)
}

#[test]
fn cross_term_equals_the_reduced_standard_problem() {
    let (a, b, q, r, n) = example();
    let r_inv = r.clone().try_inverse().unwrap();
    let a_bar = &a - &b * &r_inv * n.transpose();
    let q_bar = &q - &n * &r_inv * n.transpose();
    let q_bar = (&q_bar + q_bar.transpose()) * 0.5;

    let cross = lqr_cross(&a, &b, &q, &r, &n).unwrap();
    let reduced = lqr(&a_bar, &b, &q_bar, &r).unwrap();
    assert!((&na(&cross.s) - &na(&reduced.s)).amax() < 1e-10 * na(&reduced.s).amax());
    let gain = &r_inv * (b.transpose() * &na(&cross.s) + n.transpose());
    assert!((&na(&cross.k) - &gain).amax() < 1e-10 * gain.amax());
    assert!(cross.e.iter().all(|p| p.re < 0.0));

    // Discrete: the same system scaled, the reduction with R + BᵀSB.
    let ad = &a * 0.4;
    let cross = dlqr_cross(&ad, &b, &q, &r, &n).unwrap();
    let s = &na(&cross.s);
    let gain = (&r + b.transpose() * s * &b).try_inverse().unwrap()
        * (b.transpose() * s * &ad + n.transpose());
    assert!((&na(&cross.k) - &gain).amax() < 1e-10 * gain.amax());
    let k = &ad.transpose() * s * &b + &n;
    let res = ad.transpose() * s * &ad
        - s
        - &k * (&r + b.transpose() * s * &b).try_inverse().unwrap() * k.transpose()
        + &q;
    assert!(res.amax() < 1e-10 * s.amax());
    assert!(cross.e.iter().all(|p| p.norm() < 1.0));
}

#[test]
fn zero_cross_term_is_lqr() {
    let (a, b, q, r, _) = example();
    let zero = DMatrix::zeros(3, 2);
    let cross = lqr_cross(&a, &b, &q, &r, &zero).unwrap();
    let plain = lqr(&a, &b, &q, &r).unwrap();
    assert!((&na(&cross.s) - &na(&plain.s)).amax() < 1e-10 * na(&plain.s).amax());
    assert!((&na(&cross.k) - &na(&plain.k)).amax() < 1e-10 * na(&plain.k).amax());
    let ad = &a * 0.4;
    let cross = dlqr_cross(&ad, &b, &q, &r, &zero).unwrap();
    let plain = dlqr(&ad, &b, &q, &r).unwrap();
    assert!((&na(&cross.k) - &na(&plain.k)).amax() < 1e-10 * na(&plain.k).amax());
}

#[test]
fn bad_cross_terms_are_errors() {
    let (a, b, q, r, n) = example();
    let err = lqr_cross(&a, &b, &q, &r, n.transpose()).unwrap_err();
    assert!(matches!(err, ControlError::DimensionMismatch { name: "S", .. }), "{err}");
    let mut bad = n.clone();
    bad[(1, 1)] = f64::NAN;
    let err = dlqr_cross(&a, &b, &q, &r, &bad).unwrap_err();
    assert_eq!(err, ControlError::NonFinite { name: "S", row: 1, col: 1 });
}
