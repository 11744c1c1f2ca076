//! Parameter presets and validation (SPEC §1.1, §1.2).
#![allow(clippy::unwrap_used, clippy::expect_used)]
use furuta_dynamics::{DynamicsError, FurutaParams, LumpedParams, PhysicalParams, PointMassParams};

#[test]
fn lund_2002_derived_numbers_match_spec() {
    let p = PhysicalParams::lund_2002();
    let close = |a: f64, b: f64| assert!((a - b).abs() < 1e-9, "{a} vs {b}");
    close(p.pendulum_center_of_mass(), 0.3007142857);
    close(p.arm_inertia(), 0.001405355092);
    let l = p.lumped();
    close(l.jp, 0.003840221667);
    close(l.ja, 0.003544330092);
    close(l.gamma, 0.002578625);
    close(l.delta, 0.10325025);
    let checked = l.check().unwrap();
    assert_eq!(checked, FurutaParams::lund_2002());
    close(checked.jp(), 0.003840221667);
    close(checked.ja(), 0.003544330092);
    close(checked.gamma(), 0.002578625);
    close(checked.delta(), 0.10325025);
}

#[test]
fn point_mass_special_case() {
    let pm = PointMassParams { m1: 0.2, m2: 0.05, l1: 0.25, l2: 0.4, g: 9.81 };
    let l = pm.lumped();
    assert!((l.jp - 0.05 * 0.16).abs() < 1e-15);
    assert!((l.ja - 0.25 * 0.0625).abs() < 1e-15);
    assert!((l.gamma - 0.05 * 0.25 * 0.4).abs() < 1e-15);
    assert!((l.delta - 9.81 * 0.05 * 0.4).abs() < 1e-15);
    // D = m1 m2 l1² l2² for the point-mass model.
    let d = l.check().unwrap().determinant_upright();
    assert!((d - 0.2 * 0.05 * 0.0625 * 0.16).abs() < 1e-15);
    // Without an arm mass the inertia matrix is singular at upright.
    let singular = PointMassParams { m1: 0.0, ..pm }.lumped().check();
    assert!(matches!(singular, Err(DynamicsError::SingularInertia { .. })));
}

#[test]
fn validation_names_the_field() {
    let good = FurutaParams::lund_2002().lumped();
    let cases = [
        (LumpedParams { jp: 0.0, ..good }, "jp"),
        (LumpedParams { jp: f64::NAN, ..good }, "jp"),
        (LumpedParams { ja: -1.0, ..good }, "ja"),
        (LumpedParams { gamma: f64::INFINITY, ..good }, "gamma"),
        (LumpedParams { delta: -0.1, ..good }, "delta"),
    ];
    for (p, field) in cases {
        match p.check() {
            Err(DynamicsError::InvalidParameter { name, .. }) => assert_eq!(name, field),
            other => panic!("{field}: {other:?}"),
        }
    }
    let e = LumpedParams { gamma: 0.01, ..good }.check().unwrap_err();
    match e {
        DynamicsError::SingularInertia { jp_ja, gamma_squared } => {
            assert!((jp_ja - good.jp * good.ja).abs() < 1e-18);
            assert!((gamma_squared - 1e-4).abs() < 1e-18);
        }
        other => panic!("{other:?}"),
    }
    assert!(e.to_string().contains("gamma"));
}
