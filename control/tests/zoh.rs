//! Zero-order hold and the matrix exponential against closed forms.
#![allow(clippy::unwrap_used)]

use control::ControlError;
use control::discretize::{Discretisation, c2d_state_space, expm, zoh, zoh_dynamic, zoh_static};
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

/// `c2d_state_space` on a scalar system, every method against its closed form.
fn scalar(a: f64, h: f64, method: Discretisation) -> [f64; 4] {
    let (b, c) = (0.7, 1.3);
    let d = if method == Discretisation::Impulse { 0.0 } else { 0.2 };
    let sys = c2d_state_space(&mat![[a]], &mat![[b]], &mat![[c]], &mat![[d]], h, method).unwrap();
    [sys.a[(0, 0)], sys.b[(0, 0)], sys.c[(0, 0)], sys.d[(0, 0)]]
}

fn close(x: [f64; 4], y: [f64; 4], tol: f64) -> bool {
    x.iter().zip(y).all(|(u, v)| (u - v).abs() <= tol * (1.0 + v.abs()))
}

proptest! {
    /// Scalar closed forms: FOH `Γ₁ = (e^{ah} − 1)b/a`, `Γ₂ = (e^{ah} − 1 − ah)b/(a²h)`,
    /// `B_d = Γ₁ − Γ₂ + e^{ah}Γ₂`, `D_d = D + CΓ₂`; impulse `B_d = e^{ah}bh`,
    /// `D_d = cbh`; the bilinear family `(1 + (1 − α)ah)/(1 − αah)`.
    #[test]
    fn scalar_methods_closed_form(a in -5.0..5.0f64, h in 1e-3..0.5f64, alpha in 0.0..=1.0f64) {
        prop_assume!(a.abs() > 1e-3 && (1.0 - alpha * a * h).abs() > 0.1);
        let (b, c, d) = (0.7, 1.3, 0.2);
        let e = (a * h).exp();
        let g1 = (e - 1.0) * b / a;
        let g2 = (e - 1.0 - a * h) * b / (a * a * h);
        let foh = [e, g1 - g2 + e * g2, c, d + c * g2];
        prop_assert!(close(scalar(a, h, Discretisation::Foh), foh, 1e-9));
        prop_assert!(close(scalar(a, h, Discretisation::Impulse), [e, e * b * h, c, c * b * h], 1e-12));
        let with_d = c2d_state_space(&mat![[a]], &mat![[b]], &mat![[c]], &mat![[d]], h, Discretisation::Impulse);
        let refused = matches!(with_d, Err(ControlError::InvalidParameter { name: "D", .. }));
        prop_assert!(refused, "impulse with D = {}", d);
        prop_assert!(close(scalar(a, h, Discretisation::Zoh), [e, g1, c, d], 1e-12));
        let ima = 1.0 - alpha * a * h;
        let bd = h * b / ima;
        let gbt = [(1.0 + (1.0 - alpha) * a * h) / ima, bd, c / ima, d + alpha * c * bd];
        prop_assert!(close(scalar(a, h, Discretisation::Gbt(alpha)), gbt, 1e-13));
    }
}

#[test]
fn named_methods_are_the_bilinear_family() {
    for (name, alpha) in [
        ("bilinear", 0.5),
        ("tustin", 0.5),
        ("euler", 0.0),
        ("forward_diff", 0.0),
        ("backward_diff", 1.0),
    ] {
        let method = Discretisation::from_name(name, None).unwrap();
        assert_eq!(
            scalar(-2.0, 0.1, method),
            scalar(-2.0, 0.1, Discretisation::Gbt(alpha)),
            "{name}"
        );
    }
    assert_eq!(Discretisation::from_name("gbt", Some(0.3)), Some(Discretisation::Gbt(0.3)));
    assert_eq!(Discretisation::from_name("gbt", None), None);
    assert_eq!(Discretisation::from_name("matched", None), None);
    // Forward Euler is exactly I + hA, hB.
    let sys = c2d_state_space(
        &mat![[0.0, 1.0], [-4.0, -0.4]],
        &mat![[0.0], [1.0]],
        &mat![[1.0, 0.0]],
        &mat![[0.0]],
        0.1,
        Discretisation::Euler,
    )
    .unwrap();
    assert_eq!(
        [sys.a[(0, 1)], sys.a[(1, 0)], sys.a[(1, 1)], sys.b[(1, 0)]],
        [0.1, -0.4, 1.0 - 0.04, 0.1]
    );
}

#[test]
fn double_integrator_tustin_and_foh() {
    // Tustin: A_d = [[1, h], [0, 1]], B_d = [h²/2, h], C_d = C(I − hA/2)⁻¹ = [1, h/2],
    // D_d = ½CB_d = h²/4. FOH: Γ₁ = [h²/2, h], Γ₂ = [h²/6, h/2], so
    // B_d = Γ₁ + (Φ − I)Γ₂ = [h², h] and D_d = CΓ₂ = h²/6.
    let h = 0.2;
    let (a, b, c, d) =
        (mat![[0.0, 1.0], [0.0, 0.0]], mat![[0.0], [1.0]], mat![[1.0, 0.0]], mat![[0.0]]);
    let t = c2d_state_space(&a, &b, &c, &d, h, Discretisation::Bilinear).unwrap();
    let got = [t.a[(0, 1)], t.b[(0, 0)], t.b[(1, 0)], t.c[(0, 1)], t.d[(0, 0)]];
    let want = [h, h * h / 2.0, h, h / 2.0, h * h / 4.0];
    assert!(got.iter().zip(want).all(|(x, y)| (x - y).abs() < 1e-15), "{got:?}");
    let f = c2d_state_space(&a, &b, &c, &d, h, Discretisation::Foh).unwrap();
    let got = [f.a[(0, 1)], f.b[(0, 0)], f.b[(1, 0)], f.c[(0, 0)], f.d[(0, 0)]];
    let want = [h, h * h, h, 1.0, h * h / 6.0];
    assert!(got.iter().zip(want).all(|(x, y)| (x - y).abs() < 1e-15), "{got:?}");
}

#[test]
fn bad_discretisations_are_errors() {
    let one = mat![[1.0]];
    // I − αhA = 1 − 1·0.5·2 = 0.
    assert!(matches!(
        c2d_state_space(&mat![[2.0]], &one, &one, &one, 0.5, Discretisation::BackwardDiff),
        Err(ControlError::SingularDiscretisation { .. })
    ));
    for alpha in [-0.1, 1.5, f64::NAN] {
        assert!(matches!(
            c2d_state_space(&one, &one, &one, &one, 0.1, Discretisation::Gbt(alpha)),
            Err(ControlError::InvalidParameter { name: "alpha", .. })
        ));
    }
    assert!(matches!(
        c2d_state_space(&one, &one, &mat![[1.0, 2.0]], &one, 0.1, Discretisation::Foh),
        Err(ControlError::DimensionMismatch { name: "C", .. })
    ));
    assert!(matches!(
        c2d_state_space(&one, &one, &one, &mat![[f64::NAN]], 0.1, Discretisation::Zoh),
        Err(ControlError::NonFinite { name: "D", .. })
    ));
    assert!(matches!(
        c2d_state_space(&one, &one, &one, &one, -0.1, Discretisation::Zoh),
        Err(ControlError::InvalidParameter { name: "h", .. })
    ));
}
