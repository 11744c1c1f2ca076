//! The fused evaluations (`force_and_rate`, `linearise`) against the separate calls and
//! against finite differences.

#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests may unwrap.

use friction_models::{
    AnyFriction, AsymmetricLuGreParams, DahlParams, FrictionModel, LuGreParams, MicroDamping,
    StribeckParams,
};
use proptest::prelude::*;
use proptest::test_runner::RngSeed;

fn seeded() -> ProptestConfig {
    ProptestConfig { rng_seed: RngSeed::Fixed(0x00F0_5ED0_0001), ..ProptestConfig::with_cases(256) }
}

/// Velocity from a sign and a decade.
fn velocity(neg: bool, lv: f64) -> f64 {
    if neg { -(10_f64.powf(lv)) } else { 10_f64.powf(lv) }
}

/// The fused calls equal the separate ones bit for bit, also through `AnyFriction` and `&dyn`;
/// the closed-form Jacobian equals central differences (in `v`: step `1e-6 |v|`; in `z`, where
/// the model is affine, the difference is exact up to rounding).
fn check<M: FrictionModel + Into<AnyFriction> + Copy>(m: M, v: f64, z: f64, z_scale: f64) {
    let separate = (m.force(v, z), m.state_derivative(v, z));
    assert_eq!(m.force_and_rate(v, z), separate);
    let ((f, g), jacobian) = m.linearise(v, z);
    assert_eq!((f, g), separate);
    let any: AnyFriction = m.into();
    assert_eq!(any.linearise(v, z), m.linearise(v, z));
    let dynamic: &dyn FrictionModel = &m;
    assert_eq!(dynamic.force_and_rate(v, z), separate);
    let [[dfdv, dfdz], [dgdv, dgdz]] = jacobian.unwrap();

    let hv = 1e-6 * v.abs();
    let (fp, gp) = m.force_and_rate(v + hv, z);
    let (fm, gm) = m.force_and_rate(v - hv, z);
    let hz = 1e-6 * z_scale;
    let (fzp, gzp) = m.force_and_rate(v, z + hz);
    let (fzm, gzm) = m.force_and_rate(v, z - hz);
    let close = |exact: f64, fd: f64, scale: f64, what: &str| {
        assert!(
            (exact - fd).abs() <= 1e-6 * (exact.abs() + scale),
            "{what}: {exact} vs {fd} at v = {v}, z = {z}"
        );
    };
    close(dfdv, (fp - fm) / (2.0 * hv), f.abs() / v.abs(), "dF/dv");
    close(dgdv, (gp - gm) / (2.0 * hv), 1.0 + g.abs() / v.abs(), "dz'/dv");
    close(dfdz, (fzp - fzm) / (2.0 * hz), f.abs() / z_scale, "dF/dz");
    close(dgdz, (gzp - gzm) / (2.0 * hz), g.abs() / z_scale, "dz'/dz");
}

proptest! {
    #![proptest_config(seeded())]

    #[test]
    fn lugre_fused_calls_match(
        l0 in 0.0_f64..6.0, l1 in -3.0_f64..3.0, l2 in -3.0_f64..1.0, lfc in -2.0_f64..1.0,
        ratio in 1.0_f64..3.0, lvs in -4.0_f64..0.0, lvd in prop::option::of(-4.0_f64..0.0),
        neg in any::<bool>(), rv in -3.0_f64..2.0, w in -1.0_f64..1.0,
    ) {
        let p = LuGreParams {
            sigma0: 10_f64.powf(l0),
            sigma1: 10_f64.powf(l1),
            viscous: 10_f64.powf(l2),
            coulomb: 10_f64.powf(lfc),
            stiction: 10_f64.powf(lfc) * ratio,
            stribeck_velocity: 10_f64.powf(lvs),
            micro_damping: lvd.map_or(MicroDamping::Constant, |l| {
                MicroDamping::VelocityDependent { vd: 10_f64.powf(l + lvs) }
            }),
        };
        let m = p.check().unwrap();
        // Velocities from 1e-3 to 100 Stribeck velocities, bristle within its bound.
        let v = velocity(neg, rv + lvs);
        let bound = p.stiction / p.sigma0;
        check(m, v, w * bound, bound);
    }

    #[test]
    fn asymmetric_lugre_fused_calls_match(
        l0 in 0.0_f64..6.0, l1 in -3.0_f64..1.0, neg in any::<bool>(), rv in -3.0_f64..1.5,
        w in -1.0_f64..1.0, exponent in 0.5_f64..3.0,
    ) {
        let side = |fc: f64, fs: f64, vs: f64, e: f64, fv: f64| StribeckParams {
            coulomb: fc, stiction: fs, stribeck_velocity: vs, exponent: e, viscous: fv,
        };
        let p = AsymmetricLuGreParams {
            sigma0: 10_f64.powf(l0),
            sigma1: 10_f64.powf(l1),
            micro_damping: MicroDamping::Constant,
            positive: side(0.1, 0.15, 0.05, 2.0, 0.04),
            negative: side(0.07, 0.12, 0.03, exponent, 0.03),
        };
        let m = p.check().unwrap();
        let v = velocity(neg, rv + if neg { 0.03_f64.log10() } else { 0.05_f64.log10() });
        let bound = 0.15 / p.sigma0;
        check(m, v, w * bound, bound);
    }

    #[test]
    fn dahl_fused_calls_match(
        l0 in 0.0_f64..6.0, fc in 0.01_f64..10.0, fv in 0.0_f64..1.0, neg in any::<bool>(),
        lv in -4.0_f64..1.0, w in -1.0_f64..1.0,
    ) {
        let m = DahlParams { sigma0: 10_f64.powf(l0), coulomb: fc, viscous: fv }.check().unwrap();
        let bound = fc / m.params().sigma0;
        check(m, velocity(neg, lv), w * bound, bound);
    }
}

#[test]
fn static_maps_leave_the_jacobian_to_the_caller() {
    let m = StribeckParams {
        coulomb: 0.1,
        stiction: 0.15,
        stribeck_velocity: 0.05,
        exponent: 2.0,
        viscous: 0.04,
    }
    .check()
    .unwrap();
    let ((f, g), jacobian) = m.linearise(0.02, 0.0);
    assert_eq!((f, g), (m.force(0.02, 0.0), 0.0));
    assert!(jacobian.is_none());
}

#[test]
fn lugre_jacobian_known_values() {
    // Constant σ1 at v = vs, z = 0: g = fc + (fs − fc)/e, g' = −2 (fs − fc) e⁻¹/vs,
    // ∂ż/∂v = 1, ∂ż/∂z = −σ0 vs/g, ∂F/∂v = σ1 + σ2, ∂F/∂z = σ0 + σ1 ∂ż/∂z.
    let p = LuGreParams {
        sigma0: 100.0,
        sigma1: 2.0,
        viscous: 0.5,
        coulomb: 1.0,
        stiction: 2.0,
        stribeck_velocity: 0.1,
        micro_damping: MicroDamping::Constant,
    };
    let m = p.check().unwrap();
    let g = 1.0 + (-1.0_f64).exp();
    let ((f, zdot), jacobian) = m.linearise(0.1, 0.0);
    let [[dfdv, dfdz], [dgdv, dgdz]] = jacobian.unwrap();
    assert_eq!(zdot, 0.1);
    assert!((f - (2.0 * 0.1 + 0.5 * 0.1)).abs() < 1e-15);
    assert!((dgdv - 1.0).abs() < 1e-15);
    assert!((dgdz + 100.0 * 0.1 / g).abs() < 1e-12);
    assert!((dfdv - 2.5).abs() < 1e-15);
    assert!((dfdz - (100.0 - 2.0 * 100.0 * 0.1 / g)).abs() < 1e-12);
    // With the bristle deflected, ∂ż/∂v carries the curve's slope: at z = g/σ0 (steady state)
    // ∂ż/∂v = 1 − (1 − vs g'/g) = vs g'/g.
    let z = g / 100.0;
    let slope = -2.0 * (-1.0_f64).exp() / 0.1;
    let [_, [dgdv, _]] = m.linearise(0.1, z).1.unwrap();
    assert!((dgdv - 0.1 * slope / g).abs() < 1e-12, "{dgdv}");
}
