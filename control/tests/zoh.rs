//! Zero-order hold and the matrix exponential against closed forms.
#![allow(clippy::unwrap_used)]

use control::ControlError;
use control::discretize::{expm, zoh, zoh_dynamic, zoh_static};
use faer::mat;
use nalgebra::{DMatrix, Matrix2, Matrix4, SMatrix, Vector2, Vector4};
use proptest::prelude::*;

#[test]
fn double_integrator_closed_form() {
    for &h in &[1e-3, 0.01, 0.5, 3.0, 40.0] {
        let (ad, bd) =
            zoh(mat![[0.0, 1.0], [0.0, 0.0]].as_ref(), mat![[0.0], [1.0]].as_ref(), h).unwrap();
        let tol = 1e-14 * (1.0 + h * h);
        assert!((ad[(0, 0)] - 1.0).abs() < tol && (ad[(1, 1)] - 1.0).abs() < tol);
        assert!((ad[(0, 1)] - h).abs() < tol && ad[(1, 0)].abs() < tol);
        assert!((bd[(0, 0)] - h * h / 2.0).abs() < tol && (bd[(1, 0)] - h).abs() < tol);
        let (sad, sbd) =
            zoh_static(&Matrix2::new(0.0, 1.0, 0.0, 0.0), &Vector2::new(0.0, 1.0), h).unwrap();
        assert!((sad - Matrix2::new(1.0, h, 0.0, 1.0)).norm() < tol);
        assert!((sbd - Vector2::new(h * h / 2.0, h)).norm() < tol);
    }
}

#[test]
fn rotation_generator_closed_form() {
    // e^{[[0, w], [−w, 0]]} = [[cos w, sin w], [−sin w, cos w]], including large w (squaring).
    for &w in &[0.1, 1.0, 7.5, 100.0] {
        let e = expm(mat![[0.0, w], [-w, 0.0]].as_ref()).unwrap();
        let tol = 1e-13 * w.max(1.0);
        assert!((e[(0, 0)] - w.cos()).abs() < tol, "w = {w}");
        assert!((e[(0, 1)] - w.sin()).abs() < tol);
        assert!((e[(1, 0)] + w.sin()).abs() < tol);
    }
}

proptest! {
    #![proptest_config(ProptestConfig {
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x20f),
        ..ProptestConfig::with_cases(64)
    })]

    #[test]
    fn scalar_closed_form(a in -20.0..20.0f64, b in -5.0..5.0f64, h in 1e-4..2.0f64) {
        let (ad, bd) = zoh(mat![[a]].as_ref(), mat![[b]].as_ref(), h).unwrap();
        let exact_bd = if a.abs() < 1e-12 { b * h } else { b * (a * h).exp_m1() / a };
        prop_assert!((ad[(0, 0)] - (a * h).exp()).abs() <= 1e-13 * (a * h).exp().max(1.0));
        prop_assert!((bd[(0, 0)] - exact_bd).abs() <= 1e-12 * exact_bd.abs().max(1e-3));
    }

    /// Static (block Taylor) and dynamic (augmented Padé) paths agree; the semigroup
    /// property A_d(2h) = A_d(h)², B_d(2h) = A_d(h)B_d(h) + B_d(h) holds.
    #[test]
    fn static_matches_dynamic_and_doubles(entries in proptest::collection::vec(-3.0..3.0f64, 20), h in 1e-3..1.0f64) {
        let a = Matrix4::from_fn(|i, j| entries[4 * i + j]);
        let b = Vector4::from_fn(|i, _| entries[16 + i]);
        let (sad, sbd) = zoh_static(&a, &b, h).unwrap();
        let (dad, dbd) = zoh_dynamic(
            &DMatrix::from_fn(4, 4, |i, j| a[(i, j)]),
            &DMatrix::from_fn(4, 1, |i, _| b[i]),
            h,
        ).unwrap();
        let scale = sad.norm().max(1.0);
        prop_assert!((sad - Matrix4::from_fn(|i, j| dad[(i, j)])).norm() <= 1e-12 * scale);
        prop_assert!((sbd - Vector4::from_fn(|i, _| dbd[(i, 0)])).norm() <= 1e-12 * scale);
        let (ad2, bd2) = zoh_static(&a, &b, 2.0 * h).unwrap();
        prop_assert!((ad2 - sad * sad).norm() <= 1e-11 * ad2.norm().max(1.0));
        prop_assert!((bd2 - (sad * sbd + sbd)).norm() <= 1e-11 * ad2.norm().max(1.0));
    }

    #[test]
    fn exponential_inverse(entries in proptest::collection::vec(-2.0..2.0f64, 9)) {
        let a = faer::Mat::from_fn(3, 3, |i, j| entries[3 * i + j]);
        let minus = faer::Mat::from_fn(3, 3, |i, j| -entries[3 * i + j]);
        let product = expm(a.as_ref()).unwrap() * expm(minus.as_ref()).unwrap();
        let err = (product - faer::Mat::<f64>::identity(3, 3)).norm_max();
        prop_assert!(err < 1e-11);
    }
}

#[test]
fn invalid_input_is_rejected() {
    let a = mat![[0.0, 1.0], [0.0, 0.0]];
    let b = mat![[0.0], [1.0]];
    for h in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            zoh(a.as_ref(), b.as_ref(), h),
            Err(ControlError::InvalidParameter { name: "h", .. })
        ));
        assert!(
            zoh_static(&SMatrix::<f64, 1, 1>::new(1.0), &SMatrix::<f64, 1, 1>::new(1.0), h)
                .is_err()
        );
    }
    assert!(matches!(
        zoh(a.as_ref(), mat![[0.0], [1.0], [2.0]].as_ref(), 0.1),
        Err(ControlError::DimensionMismatch { name: "B", .. })
    ));
    assert!(matches!(
        zoh(mat![[f64::NAN]].as_ref(), mat![[1.0]].as_ref(), 0.1),
        Err(ControlError::NonFinite { name: "A", .. })
    ));
}
