//! Known answers and invariants of the friction models.

#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests may unwrap.

use approx::assert_relative_eq;
use friction_models::bristle::{advance_exact, sgn};
use friction_models::{
    AnyFriction, AsymmetricLuGre, AsymmetricLuGreParams, CoulombViscous, CoulombViscousParams,
    Dahl, DahlParams, Directional, FilteredParams, FrictionError, FrictionModel, KarnoppParams,
    LuGre, LuGreParams, MicroDamping, NoFriction, Regularisation, RegularisedParams,
    StaticFriction, Stribeck, StribeckParams,
};
use proptest::prelude::*;
use proptest::test_runner::RngSeed;

/// 64 cases from a fixed seed: the suite is reproducible (CONTRIBUTING: randomness is seeded).
fn seeded() -> ProptestConfig {
    ProptestConfig { rng_seed: RngSeed::Fixed(0x00F0_1C71_0A11), ..ProptestConfig::with_cases(64) }
}

fn stribeck(fc: f64, fs: f64, vs: f64, fv: f64) -> Stribeck {
    StribeckParams { coulomb: fc, stiction: fs, stribeck_velocity: vs, exponent: 2.0, viscous: fv }
        .check()
        .unwrap()
}

fn coulomb_viscous(fc: f64, fv: f64) -> CoulombViscous {
    CoulombViscousParams { coulomb: fc, viscous: fv }.check().unwrap()
}

fn lugre(sigma0: f64, sigma1: f64, viscous: f64, fc: f64, fs: f64, vs: f64) -> LuGre {
    LuGreParams {
        sigma0,
        sigma1,
        viscous,
        coulomb: fc,
        stiction: fs,
        stribeck_velocity: vs,
        micro_damping: MicroDamping::Constant,
    }
    .check()
    .unwrap()
}

fn asym_params() -> AsymmetricLuGreParams {
    AsymmetricLuGreParams {
        sigma0: 1e4,
        sigma1: 10.0,
        micro_damping: MicroDamping::Constant,
        positive: StribeckParams {
            coulomb: 0.1,
            stiction: 0.15,
            stribeck_velocity: 0.05,
            exponent: 2.0,
            viscous: 0.04,
        },
        negative: StribeckParams {
            coulomb: 0.07,
            stiction: 0.12,
            stribeck_velocity: 0.03,
            exponent: 1.5,
            viscous: 0.03,
        },
    }
}

fn rejected(r: Result<impl core::fmt::Debug, FrictionError>) -> (&'static str, &'static str, f64) {
    match r.unwrap_err() {
        FrictionError::InvalidParameter { model, name, value, .. } => (model, name, value),
        e => panic!("unexpected error {e:?}"),
    }
}

// ---- validation -----------------------------------------------------------------------------

#[test]
fn invalid_parameters_are_named() {
    let d = DahlParams { sigma0: 0.0, coulomb: 1.0, viscous: 0.0 };
    assert_eq!(rejected(d.check()), ("Dahl", "sigma0", 0.0));
    let d = DahlParams { sigma0: 1.0, coulomb: f64::NAN, viscous: 0.0 };
    assert_eq!(rejected(d.check()).1, "coulomb");
    let d = DahlParams { sigma0: 1.0, coulomb: 1.0, viscous: -0.1 };
    assert_eq!(rejected(d.check()), ("Dahl", "viscous", -0.1));

    let mut l = LuGreParams::canudas_1995();
    l.stiction = 0.5;
    assert_eq!(rejected(l.check()), ("LuGre", "stiction", 0.5));
    let mut l = LuGreParams::canudas_1995();
    l.stribeck_velocity = 0.0;
    assert_eq!(rejected(l.check()), ("LuGre", "stribeck_velocity", 0.0));
    let mut l = LuGreParams::canudas_1995();
    l.sigma1 = f64::INFINITY;
    assert_eq!(rejected(l.check()).1, "sigma1");
    let mut l = LuGreParams::canudas_1995();
    l.micro_damping = MicroDamping::VelocityDependent { vd: -1.0 };
    assert_eq!(rejected(l.check()), ("LuGre", "vd", -1.0));

    let mut a = asym_params();
    a.negative.stiction = 0.01;
    assert_eq!(rejected(a.check()), ("AsymmetricLuGre", "negative.stiction", 0.01));
    let mut a = asym_params();
    a.positive.viscous = -1.0;
    assert_eq!(rejected(a.check()), ("AsymmetricLuGre", "positive.viscous", -1.0));

    let s = StribeckParams {
        coulomb: 1.0,
        stiction: 1.2,
        stribeck_velocity: 0.1,
        exponent: 0.0,
        viscous: 0.0,
    };
    assert_eq!(rejected(s.check()), ("Stribeck", "exponent", 0.0));
    let c = CoulombViscousParams { coulomb: -1.0, viscous: 0.0 };
    assert_eq!(rejected(c.check()), ("CoulombViscous", "coulomb", -1.0));

    let cv = coulomb_viscous(1.0, 0.0);
    assert_eq!(rejected(FilteredParams { map: cv, time_constant: 0.0 }.check()).1, "time_constant");
    let r = RegularisedParams { map: cv, epsilon: -1.0, kind: Regularisation::Tanh };
    assert_eq!(rejected(r.check()).1, "epsilon");
    assert_eq!(
        rejected(KarnoppParams { map: cv, stick_velocity: f64::NAN }.check()).1,
        "stick_velocity"
    );
}

#[test]
fn canudas_preset_matches_checked_parameters() {
    assert_eq!(LuGre::canudas_1995(), LuGreParams::canudas_1995().check().unwrap());
}

// ---- static maps ----------------------------------------------------------------------------

#[test]
fn static_maps_known_values() {
    assert_eq!(sgn(0.0), 0.0);
    let cv = coulomb_viscous(0.1, 0.04);
    assert_relative_eq!(cv.force(2.0, 0.0), 0.1 + 0.08);
    assert_relative_eq!(cv.force(-2.0, 0.0), -0.18);
    assert_eq!(cv.force(0.0, 0.0), 0.0);
    let pure_c = CoulombViscousParams::coulomb_only(0.3).check().unwrap();
    assert_eq!(pure_c.force(1e-9, 0.0), 0.3);
    let pure_v = CoulombViscousParams::viscous_only(0.5).check().unwrap();
    assert_eq!(pure_v.force(-4.0, 0.0), -2.0);

    let s = stribeck(1.0, 1.5, 1e-3, 0.4);
    assert_relative_eq!(
        s.force(1e-3, 0.0),
        1.0 + 0.5 * (-1.0_f64).exp() + 0.4e-3,
        max_relative = 1e-15
    );
    assert_relative_eq!(
        s.force(-1e-3, 0.0),
        -(1.0 + 0.5 * (-1.0_f64).exp() + 0.4e-3),
        max_relative = 1e-15
    );
    let s1 = StribeckParams {
        coulomb: 1.0,
        stiction: 2.0,
        stribeck_velocity: 0.5,
        exponent: 1.0,
        viscous: 0.0,
    }
    .check()
    .unwrap();
    assert_relative_eq!(s1.curve(-1.0), 1.0 + (-2.0_f64).exp(), max_relative = 1e-15);
    assert_eq!(s1.breakaway_force(1.0), 2.0);
}

#[test]
fn karnopp_sticks_up_to_the_breakaway_force() {
    let map = stribeck(1.0, 1.5, 0.01, 0.2);
    let k = KarnoppParams { map, stick_velocity: 1e-4 }.check().unwrap();
    assert_eq!(k.force_with_applied(0.0, 0.0, 1.2), 1.2);
    assert_eq!(k.force_with_applied(5e-5, 0.0, -1.4), -1.4);
    assert_eq!(k.force_with_applied(0.0, 0.0, 2.0), 1.5);
    assert_eq!(k.force_with_applied(-5e-5, 0.0, -3.0), -1.5);
    // Outside the band the static map applies whatever the push.
    assert_eq!(k.force_with_applied(0.1, 0.0, 0.0), map.force(0.1, 0.0));
    // Directional break-away levels.
    let d = Directional::new(coulomb_viscous(0.2, 0.0), coulomb_viscous(0.1, 0.0));
    let k = KarnoppParams { map: d, stick_velocity: 1e-3 }.check().unwrap();
    assert_eq!(k.force_with_applied(0.0, 0.0, 0.5), 0.2);
    assert_eq!(k.force_with_applied(0.0, 0.0, -0.5), -0.1);
}

#[test]
fn directional_uses_the_side_of_the_velocity() {
    let d = Directional::new(coulomb_viscous(0.2, 0.05), coulomb_viscous(0.1, 0.03));
    assert_relative_eq!(d.force(2.0, 0.0), 0.2 + 0.1);
    assert_relative_eq!(d.force(-2.0, 0.0), -0.1 - 0.06);
    assert_eq!(d.force(0.0, 0.0), 0.0);
}

#[test]
fn asymmetric_lugre_steady_state_is_the_directional_map() {
    let a = asym_params().check().unwrap();
    let s_pos = asym_params().positive.check().unwrap();
    let s_neg = asym_params().negative.check().unwrap();
    for &v in &[0.01, 0.2, -0.01, -0.2] {
        let z = a.steady_state(v);
        let expected = if v > 0.0 { s_pos.force(v, 0.0) } else { s_neg.force(v, 0.0) };
        assert_relative_eq!(a.force(v, z), expected, max_relative = 1e-12);
    }
    // σ1 = 10 ≫ σ2± fc±/(fs± − fc±): not certified; σ1 = 0.04 is, in both directions.
    assert!(!a.is_dissipative());
    let mut p = asym_params();
    p.sigma1 = 0.04;
    assert!(p.check().unwrap().is_dissipative());
    p.negative.viscous = 0.02;
    assert!(!p.check().unwrap().is_dissipative());
}

#[test]
fn filtered_map_is_the_exact_low_pass() {
    let f =
        FilteredParams { map: coulomb_viscous(0.1, 0.04), time_constant: 0.01 }.check().unwrap();
    let v = 0.5;
    let target = 0.1 + 0.02;
    let state = f.advance(v, 0.0, 0.02);
    assert_relative_eq!(state, target * (1.0 - (-2.0_f64).exp()), max_relative = 1e-14);
    assert_eq!(f.force(v, state), state);
    assert_relative_eq!(f.steady_state(v), target);
    // Agrees with a fine RK4 of τ Ḟ = M(v) − F.
    let rk = rk4(&f, v, -0.3, 0.02, 2000);
    assert_relative_eq!(f.advance(v, -0.3, 0.02), rk, max_relative = 1e-12);
}

#[test]
fn regularised_map_is_smooth_and_approaches_the_map() {
    let map = coulomb_viscous(0.1, 0.04);
    for kind in [Regularisation::Tanh, Regularisation::Algebraic] {
        let r = RegularisedParams { map, epsilon: 1e-3, kind }.check().unwrap();
        assert_eq!(r.force(0.0, 0.0), 0.0);
        assert_relative_eq!(r.force(1.0, 0.0), map.force(1.0, 0.0), max_relative = 1e-5);
        assert_relative_eq!(r.force(-1e-4, 0.0), -r.force(1e-4, 0.0));
        assert!(r.force(1e-4, 0.0) < 0.1 * 0.2);
        let at_epsilon = match kind {
            Regularisation::Tanh => 1.0_f64.tanh(),
            Regularisation::Algebraic => 0.5_f64.sqrt(),
        };
        assert_relative_eq!(r.force(1e-3, 0.0), 0.1 * at_epsilon + 0.04e-3, max_relative = 1e-15);
    }
}

#[test]
fn any_friction_dispatches_to_the_model() {
    let l = LuGre::canudas_1995();
    let any: AnyFriction = l.into();
    assert_eq!(any.force(1e-3, 1e-5), l.force(1e-3, 1e-5));
    assert_eq!(any.advance(1e-3, 1e-5, 1e-3), l.advance(1e-3, 1e-5, 1e-3));
    assert!(any.is_dynamic());
    let k =
        KarnoppParams { map: stribeck(1.0, 1.5, 0.01, 0.0), stick_velocity: 1e-3 }.check().unwrap();
    let any = AnyFriction::from(k);
    assert_eq!(any.force_with_applied(0.0, 0.0, 0.7), 0.7);
    assert!(!AnyFriction::from(NoFriction).is_dynamic());
}

#[test]
fn passivity_threshold() {
    let l = LuGre::canudas_1995();
    // σ1 (fs − fc)/fc = √1e5 · 0.5 ≈ 158 ≫ σ2 = 0.4: the 1995 set is not certified.
    assert_relative_eq!(l.dissipative_viscous_threshold(), 1e5_f64.sqrt() * 0.5);
    assert!(!l.is_dissipative());
    let mut p = LuGreParams::canudas_1995();
    // vd = vs: ρ = 1, factor (1/2)^1/2 = 1/4.
    p.micro_damping = MicroDamping::VelocityDependent { vd: 1e-3 };
    let v = p.check().unwrap();
    assert_relative_eq!(
        v.dissipative_viscous_threshold(),
        1e5_f64.sqrt() * 0.5 * 0.25,
        max_relative = 1e-14
    );
    // vd ≪ vs: the restriction vanishes.
    p.micro_damping = MicroDamping::VelocityDependent { vd: 1e-5 };
    assert!(p.check().unwrap().dissipative_viscous_threshold() < 0.4);
    assert!(p.check().unwrap().is_dissipative());
}

// ---- helpers --------------------------------------------------------------------------------

/// Fine RK4 of the model's own state equation with `v` held.
fn rk4<M: FrictionModel>(m: &M, v: f64, z0: f64, dt: f64, n: usize) -> f64 {
    let h = dt / n as f64;
    let mut z = z0;
    for _ in 0..n {
        let k1 = m.state_derivative(v, z);
        let k2 = m.state_derivative(v, z + 0.5 * h * k1);
        let k3 = m.state_derivative(v, z + 0.5 * h * k2);
        let k4 = m.state_derivative(v, z + h * k3);
        z += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    z
}

/// Exact `∫ F v dt` over a step with `v` held, for LuGre (linear in `z` over the step).
fn lugre_step_work(m: &LuGre, v: f64, z0: f64, h: f64) -> (f64, f64) {
    let p = m.params();
    let z1 = m.advance(v, z0, h);
    if v == 0.0 {
        return (z1, 0.0);
    }
    let g = m.stribeck_curve(v);
    let a = p.sigma0 * v.abs() / g;
    let z_ss = g * sgn(v) / p.sigma0;
    let integral_z = z_ss * h + (z0 - z1) / a;
    let work = v * (p.sigma0 * integral_z + m.micro_damping(v) * (z1 - z0) + p.viscous * v * h);
    (z1, work)
}

fn lugre_params() -> impl Strategy<Value = LuGreParams> {
    (
        1.0_f64..8.0,
        0.0_f64..3.0,
        0.0_f64..2.0,
        -2.0_f64..1.0,
        1.0_f64..3.0,
        -4.0_f64..0.0,
        prop::option::of(-5.0_f64..0.0),
    )
        .prop_map(|(l0, l1, l2, lfc, ratio, lvs, lvd)| LuGreParams {
            sigma0: 10_f64.powf(l0),
            sigma1: 10_f64.powf(l1) - 1.0,
            viscous: 10_f64.powf(l2) - 1.0,
            coulomb: 10_f64.powf(lfc),
            stiction: 10_f64.powf(lfc) * ratio,
            stribeck_velocity: 10_f64.powf(lvs),
            micro_damping: lvd.map_or(MicroDamping::Constant, |l| {
                MicroDamping::VelocityDependent { vd: 10_f64.powf(l) }
            }),
        })
}

fn velocity_steps() -> impl Strategy<Value = Vec<(f64, f64)>> {
    // (velocity, step): velocities across many decades and both signs, steps from 1 ns to 1 s.
    prop::collection::vec((-1.0_f64..1.0, -6.0_f64..1.0, -9.0_f64..0.0), 1..60).prop_map(|v| {
        v.into_iter()
            .map(|(s, lv, lh)| {
                (if s.abs() < 0.05 { 0.0 } else { s.signum() * 10_f64.powf(lv) }, 10_f64.powf(lh))
            })
            .collect()
    })
}

proptest! {
    #![proptest_config(seeded())]

    #[test]
    fn lugre_and_dahl_steady_state_is_the_static_map(p in lugre_params(), lv in -5.0_f64..1.0, neg in any::<bool>()) {
        let v = if neg { -10_f64.powf(lv) } else { 10_f64.powf(lv) };
        let m = p.check().unwrap();
        let z = m.steady_state(v);
        let g = m.stribeck_curve(v);
        prop_assert!((m.force(v, z) - (g * sgn(v) + p.viscous * v)).abs() <= 1e-12 * (g + (p.viscous * v).abs()));
        prop_assert!(m.state_derivative(v, z).abs() <= 1e-12 * v.abs());
        // The exact update settles there from any admissible start.
        let z_far = m.advance(v, -z, 1e3 * g / (p.sigma0 * v.abs()));
        prop_assert!((z_far - z).abs() <= 1e-12 * z.abs());
        let d = DahlParams { sigma0: p.sigma0, coulomb: p.coulomb, viscous: p.viscous }.check().unwrap();
        let zd = d.steady_state(v);
        prop_assert!((d.force(v, zd) - (p.coulomb * sgn(v) + p.viscous * v)).abs() <= 1e-12 * (p.coulomb + (p.viscous * v).abs()));
    }

    #[test]
    fn bristle_stays_bounded(p in lugre_params(), steps in velocity_steps(), start in -1.0_f64..1.0) {
        let m = p.check().unwrap();
        let bound = p.stiction / p.sigma0;
        let mut z = start * bound;
        for &(v, h) in &steps {
            z = m.advance(v, z, h);
            prop_assert!(z.is_finite());
            prop_assert!(z.abs() <= bound, "z = {z:e}, bound {bound:e}");
            prop_assert!(m.force(v, z).is_finite());
        }
        let d = DahlParams { sigma0: p.sigma0, coulomb: p.coulomb, viscous: p.viscous }.check().unwrap();
        let bound = p.coulomb / p.sigma0;
        let mut z = start * bound;
        for &(v, h) in &steps {
            z = d.advance(v, z, h);
            prop_assert!(z.abs() <= bound);
        }
    }

    #[test]
    fn asymmetric_bristle_stays_in_its_interval(steps in velocity_steps(), start in 0.0_f64..1.0, l0 in 2.0_f64..8.0) {
        let mut params = asym_params();
        params.sigma0 = 10_f64.powf(l0);
        let m: AsymmetricLuGre = params.check().unwrap();
        let hi = params.positive.stiction / params.sigma0;
        let lo = -params.negative.stiction / params.sigma0;
        let mut z = lo + start * (hi - lo);
        for &(v, h) in &steps {
            z = m.advance(v, z, h);
            prop_assert!(z >= lo && z <= hi);
        }
    }

    #[test]
    fn exact_update_matches_fine_rk4(p in lugre_params(), lv in -5.0_f64..0.0, neg in any::<bool>(), start in -1.0_f64..1.0, frac in 0.01_f64..3.0) {
        let v = if neg { -10_f64.powf(lv) } else { 10_f64.powf(lv) };
        let m = p.check().unwrap();
        // A step of `frac` bristle time constants: RK4 with 2000 sub-steps is accurate there.
        let dt = frac * m.stribeck_curve(v) / (p.sigma0 * v.abs());
        let z0 = start * p.stiction / p.sigma0;
        let exact = m.advance(v, z0, dt);
        let reference = rk4(&m, v, z0, dt, 2000);
        prop_assert!((exact - reference).abs() <= 1e-10 * p.stiction / p.sigma0, "{exact:e} vs {reference:e}");
    }

    #[test]
    fn dahl_is_lugre_with_flat_curve_and_no_micro_damping(l0 in 0.0_f64..6.0, fc in 0.01_f64..10.0, fv in 0.0_f64..1.0, v in -2.0_f64..2.0, start in -1.0_f64..1.0, lh in -6.0_f64..0.0) {
        let sigma0 = 10_f64.powf(l0);
        let d = DahlParams { sigma0, coulomb: fc, viscous: fv }.check().unwrap();
        let l = lugre(sigma0, 0.0, fv, fc, fc, 1.0);
        let z = start * fc / sigma0;
        let h = 10_f64.powf(lh);
        prop_assert!((d.force(v, z) - l.force(v, z)).abs() <= 1e-14 * (fc + fv * v.abs()));
        prop_assert!((d.state_derivative(v, z) - l.state_derivative(v, z)).abs() <= 1e-14 * (v.abs() + 1e-300));
        prop_assert!((d.advance(v, z, h) - l.advance(v, z, h)).abs() <= 1e-14 * fc / sigma0);
    }

    #[test]
    fn certified_sets_dissipate(p in lugre_params(), extra in 0.0_f64..2.0, steps in velocity_steps(), start in -1.0_f64..1.0) {
        let mut p = p;
        // Make σ2 meet the threshold of the set.
        let threshold = p.check().unwrap().dissipative_viscous_threshold();
        p.viscous = threshold * (1.0 + extra);
        let m = p.check().unwrap();
        prop_assert!(m.is_dissipative());
        let mut z = start * p.stiction / p.sigma0;
        let stored = p.sigma0 * z * z / 2.0;
        let (mut work, mut scale) = (0.0, stored);
        for &(v, h) in &steps {
            let (z1, w) = lugre_step_work(&m, v, z, h);
            work += w;
            scale += w.abs();
            z = z1;
            prop_assert!(work >= -stored - 1e-9 * scale, "work {work:e} < −{stored:e}");
        }
    }
}

#[test]
fn an_uncertified_set_generates_energy() {
    // Canudas 1995 (σ2 = 0.4 < 158): start at full deflection fs/σ0, then slide fast. The
    // micro-damping term σ1 ż v is negative while the bristle relaxes from fs/σ0 to fc/σ0.
    let m = LuGre::canudas_1995();
    let z0 = 1.5 / 1e5;
    let stored = 1e5 * z0 * z0 / 2.0;
    let (mut z, mut work) = (z0, 0.0);
    for _ in 0..100 {
        let (z1, w) = lugre_step_work(&m, 1.0, z, 1e-6);
        z = z1;
        work += w;
    }
    assert!(work < -stored, "work {work:e} ≥ −{stored:e}");
    // Velocity-dependent damping with a large vd and σ2 = 0 does not help.
    let mut p = LuGreParams::canudas_1995();
    p.viscous = 0.0;
    p.micro_damping = MicroDamping::VelocityDependent { vd: 10.0 };
    let m = p.check().unwrap();
    assert!(!m.is_dissipative());
    let (mut z, mut work) = (z0, 0.0);
    for _ in 0..100 {
        let (z1, w) = lugre_step_work(&m, 1.0, z, 1e-6);
        z = z1;
        work += w;
    }
    assert!(work < -stored);
}

#[test]
fn advance_is_exact_for_long_steps_and_stiff_bristles() {
    // σ0 = 1e8, h = 1 s: one step lands on the steady state, no overshoot.
    let z = advance_exact(1.0, -1e-8, 1.0, 1e8, 1.0);
    assert_eq!(z, 1e-8);
    // Zero velocity: the state holds.
    assert_eq!(advance_exact(0.0, 3e-6, 10.0, 1e5, 1.5), 3e-6);
    // NaN input is not hidden.
    assert!(advance_exact(f64::NAN, 0.0, 1e-3, 1e5, 1.0).is_nan());
    let _ = Dahl::params;
}

proptest! {
    #![proptest_config(seeded())]

    #[test]
    fn combined_step_equals_advance_then_force(p in lugre_params(), lv in -6.0_f64..1.0, neg in any::<bool>(), start in -1.0_f64..1.0, lh in -7.0_f64..0.0) {
        let v = if neg { -10_f64.powf(lv) } else { 10_f64.powf(lv) };
        let h = 10_f64.powf(lh);
        let m = p.check().unwrap();
        let z0 = start * p.stiction / p.sigma0;
        let (z, f) = m.advance_with_force(v, z0, h);
        prop_assert_eq!(z, m.advance(v, z0, h));
        // ż = v − rate·z cancels at steady state; σ1 amplifies the rounding of that difference.
        let scale = p.stiction + (p.sigma1 + p.viscous) * v.abs();
        prop_assert!((f - m.force(v, z)).abs() <= 1e-13 * scale);
        let a = asym_params().check().unwrap();
        let (z, f) = a.advance_with_force(v, 0.0, h);
        prop_assert_eq!(z, a.advance(v, 0.0, h));
        prop_assert!((f - a.force(v, z)).abs() <= 1e-13 * (1.0 + 10.0 * v.abs()));
    }

    /// Skipping `exp` where it no longer changes the result is exact: the curve equals the
    /// plain formula bit for bit on both sides of the threshold, for any level ratio and
    /// exponent.
    #[test]
    fn stribeck_curve_skip_is_bit_exact(
        fc in 1e-3_f64..10.0, lratio in -6.0_f64..6.0, lvs in -4.0_f64..1.0,
        exponent in 0.5_f64..3.0, e in 30.0_f64..60.0, square in proptest::bool::ANY,
    ) {
        let fs = fc * (1.0 + 10_f64.powf(lratio));
        let vs = 10_f64.powf(lvs);
        let exponent = if square { 2.0 } else { exponent };
        let map = StribeckParams { coulomb: fc, stiction: fs, stribeck_velocity: vs, exponent, viscous: 0.0 }
            .check()
            .unwrap();
        // The velocity at which |v/vs|^δ = e, on either side.
        for v in [vs * e.powf(1.0 / exponent), -vs * e.powf(1.0 / exponent)] {
            let r = (v * (1.0 / vs)).abs();
            let ee = if exponent == 2.0 { r * r } else { r.powf(exponent) };
            let plain = fc + (fs - fc) * (-ee).exp();
            prop_assert_eq!(map.curve(v).to_bits(), plain.to_bits(), "v = {}", v);
        }
    }

    /// `1 − e^{−x}` without `exp` beyond the threshold is the same double as with it.
    #[test]
    fn one_minus_exp_neg_skip_is_bit_exact(x in 30.0_f64..800.0) {
        let plain = 1.0 - (-x).exp();
        prop_assert_eq!(friction_models::bristle::one_minus_exp_neg(x).to_bits(), plain.to_bits());
    }

    #[test]
    fn one_minus_exp_neg_is_accurate(lx in -15.0_f64..2.5) {
        let x = 10_f64.powf(lx);
        let reference = -(-x).exp_m1();
        let ours = friction_models::bristle::one_minus_exp_neg(x);
        prop_assert!((ours - reference).abs() <= 2e-13 * reference, "x = {x:e}");
    }
}

proptest! {
    #![proptest_config(seeded())]

    #[test]
    fn filtered_update_composes_and_is_bounded(v in -2.0_f64..2.0, f0 in -1.0_f64..1.0, a in 0.0_f64..0.1, b in 0.0_f64..0.1, ltau in -4.0_f64..0.0) {
        let f = FilteredParams { map: coulomb_viscous(0.1, 0.04), time_constant: 10_f64.powf(ltau) }.check().unwrap();
        let once = f.advance(v, f0, a + b);
        let twice = f.advance(v, f.advance(v, f0, a), b);
        prop_assert!((once - twice).abs() <= 1e-14 * (1.0 + f0.abs()));
        let target = f.steady_state(v);
        prop_assert!(once >= f0.min(target) && once <= f0.max(target));
    }

    #[test]
    fn regularised_maps_are_odd_and_below_the_map(lv in -6.0_f64..1.0, leps in -5.0_f64..-1.0, tanh in any::<bool>()) {
        let v = 10_f64.powf(lv);
        let map = stribeck(0.1, 0.15, 0.01, 0.04);
        let kind = if tanh { Regularisation::Tanh } else { Regularisation::Algebraic };
        let r = RegularisedParams { map, epsilon: 10_f64.powf(leps), kind }.check().unwrap();
        prop_assert_eq!(r.force(-v, 0.0), -r.force(v, 0.0));
        prop_assert!(r.force(v, 0.0) > 0.0);
        prop_assert!(r.force(v, 0.0) <= map.force(v, 0.0));
    }

    #[test]
    fn karnopp_stick_force_never_exceeds_breakaway(v in -1e-3_f64..1e-3, u in -5.0_f64..5.0) {
        let d = Directional::new(stribeck(0.1, 0.15, 0.01, 0.04), stribeck(0.08, 0.12, 0.02, 0.03));
        let k = KarnoppParams { map: d, stick_velocity: 2e-3 }.check().unwrap();
        let f = k.force_with_applied(v, 0.0, u);
        prop_assert!((-0.12..=0.15).contains(&f));
        if (-0.12..=0.15).contains(&u) {
            prop_assert_eq!(f, u);
        }
    }
}

#[test]
fn karnopp_mass_sticks_below_and_slides_above_breakaway() {
    use friction_models::golden::{UnitMassState, unit_mass_step};
    let k =
        KarnoppParams { map: stribeck(1.0, 1.5, 1e-3, 0.4), stick_velocity: 1e-4 }.check().unwrap();
    for (push, moves) in [(1.2, false), (-1.45, false), (2.0, true)] {
        let mut s = UnitMassState::default();
        for i in 0..10_000_u32 {
            s = unit_mass_step(&k, s, f64::from(i) * 1e-4, 1e-4, &|_, _, _| push).0;
        }
        assert_eq!(s.velocity != 0.0, moves, "push {push}: v = {}", s.velocity);
        if moves {
            // Sliding at 1 s under 2 N: v̇ = 2 − F ≥ 2 − 1.5 − 0.4 v, so v > 0.1 m/s.
            assert!(s.velocity > 0.1);
        } else {
            assert_eq!(s.position, 0.0);
        }
    }
}

/// `(1/dt)∫₀^dt F(v, z(t)) dt` by composite Simpson on the model's own exact update.
fn mean_force_by_quadrature<M: FrictionModel>(m: &M, v: f64, z0: f64, dt: f64) -> f64 {
    let n = 4000;
    let step = dt / f64::from(n);
    let f = |k: u32| m.force(v, m.advance(v, z0, f64::from(k) * step));
    let mut sum = f(0) + f(n);
    for k in 1..n {
        sum += if k % 2 == 1 { 4.0 } else { 2.0 } * f(k);
    }
    sum * step / 3.0 / dt
}

proptest! {
    #![proptest_config(seeded())]

    /// The mean force over a step is the average of the force along the exact held-velocity
    /// solution, and its state is `advance`'s, bit for bit: LuGre, asymmetric LuGre, Dahl and
    /// the filtered map (closed forms) and the trait's Simpson default (a wrapper that hides
    /// the override).
    #[test]
    fn mean_force_is_the_average_along_the_exact_solution(
        p in lugre_params(), lv in -4.0_f64..1.0, neg in any::<bool>(), start in -1.0_f64..1.0,
        relaxations in 0.01_f64..30.0,
    ) {
        let v = if neg { -10_f64.powf(lv) } else { 10_f64.powf(lv) };
        let m = p.check().unwrap();
        let z0 = start * p.stiction / p.sigma0;
        // A step of `relaxations` bristle time constants (the quadrature resolves it).
        let dt = relaxations * m.stribeck_curve(v) / (p.sigma0 * v.abs());
        let scale = p.stiction + (p.sigma1 + p.viscous) * v.abs();
        let check = |name: &str, (z, f): (f64, f64), z_adv: f64, reference: f64| {
            prop_assert_eq!(z.to_bits(), z_adv.to_bits(), "{}", name);
            prop_assert!((f - reference).abs() <= 1e-9 * scale, "{}: {} vs {}", name, f, reference);
            Ok(())
        };
        check("LuGre", m.advance_with_mean_force(v, z0, dt), m.advance(v, z0, dt), mean_force_by_quadrature(&m, v, z0, dt))?;
        // Each model over `relaxations` of its own time constants.
        let a = asym_params().check().unwrap();
        let da = relaxations * a.stribeck_curve(v) / (a.params().sigma0 * v.abs());
        let check_scaled = |name: &str, (z, f): (f64, f64), z_adv: f64, reference: f64, scale: f64| {
            prop_assert_eq!(z.to_bits(), z_adv.to_bits(), "{}", name);
            prop_assert!((f - reference).abs() <= 1e-9 * scale, "{}: {} vs {}", name, f, reference);
            Ok(())
        };
        check_scaled("asymmetric", a.advance_with_mean_force(v, 0.0, da), a.advance(v, 0.0, da), mean_force_by_quadrature(&a, v, 0.0, da), 1.0 + 10.0 * v.abs())?;
        let d = DahlParams { sigma0: p.sigma0, coulomb: p.coulomb, viscous: p.viscous }.check().unwrap();
        let dd = relaxations * p.coulomb / (p.sigma0 * v.abs());
        check("Dahl", d.advance_with_mean_force(v, z0, dd), d.advance(v, z0, dd), mean_force_by_quadrature(&d, v, z0, dd))?;
        let fl = FilteredParams { map: coulomb_viscous(0.1, 0.04), time_constant: 0.01 }.check().unwrap();
        let f0 = start * 0.2;
        let df = relaxations * 0.01;
        check_scaled("filtered", fl.advance_with_mean_force(v, f0, df), fl.advance(v, f0, df), mean_force_by_quadrature(&fl, v, f0, df), 1.0 + v.abs())?;
        // The default (Simpson on the half-step state) is exact for static maps and close for
        // a smooth relaxation resolved by the step.
        let hidden = Hidden(m);
        let (z, f) = hidden.advance_with_mean_force(v, z0, dt.min(0.5 * m.stribeck_curve(v) / (p.sigma0 * v.abs())));
        let dts = dt.min(0.5 * m.stribeck_curve(v) / (p.sigma0 * v.abs()));
        prop_assert!((z - m.advance(v, z0, dts)).abs() <= 1e-12 * p.stiction / p.sigma0 + 4.0 * f64::EPSILON * z.abs());
        prop_assert!((f - mean_force_by_quadrature(&m, v, z0, dts)).abs() <= 1e-4 * scale);
        let cv = coulomb_viscous(0.1, 0.04);
        prop_assert_eq!(cv.advance_with_mean_force(v, 0.3, dt), (0.3, cv.force(v, 0.3)));
    }
}

/// A model that only implements the required methods (the trait's defaults apply).
struct Hidden(LuGre);

impl FrictionModel for Hidden {
    fn force(&self, velocity: f64, state: f64) -> f64 {
        self.0.force(velocity, state)
    }
    fn state_derivative(&self, velocity: f64, state: f64) -> f64 {
        self.0.state_derivative(velocity, state)
    }
    fn advance(&self, velocity: f64, state: f64, dt: f64) -> f64 {
        self.0.advance(velocity, state, dt)
    }
    fn steady_state(&self, velocity: f64) -> f64 {
        self.0.steady_state(velocity)
    }
    fn is_dynamic(&self) -> bool {
        true
    }
}

/// Issue 26: parameters whose model output under- or overflows are refused by `check()`
/// (LuGre `σ0 = 5e-324` and Dahl `σ0 = 1e-310` passed and gave NaN/∞ before).
#[test]
fn parameters_that_under_or_overflow_are_refused() {
    let lugre = LuGreParams { sigma0: 5e-324, ..LuGreParams::canudas_1995() };
    assert!(matches!(
        lugre.check(),
        Err(friction_models::FrictionError::InvalidParameter { name: "sigma0", .. })
    ));
    let dahl = DahlParams { sigma0: 1e-310, coulomb: 0.1, viscous: 0.04 };
    assert!(matches!(
        dahl.check(),
        Err(friction_models::FrictionError::InvalidParameter { name: "sigma0", .. })
    ));
    assert!(DahlParams { sigma0: 1e200, coulomb: 0.1, viscous: 0.04 }.check().is_err());
    assert!(
        LuGreParams { stribeck_velocity: 1e-150, ..LuGreParams::canudas_1995() }.check().is_err()
    );
    // The limits themselves are accepted.
    assert!(
        DahlParams { sigma0: friction_models::MAX_MAGNITUDE, coulomb: 0.1, viscous: 0.0 }
            .check()
            .is_ok()
    );
}

proptest! {
    #![proptest_config(ProptestConfig {
        rng_seed: proptest::test_runner::RngSeed::Fixed(2026),
        ..ProptestConfig::with_cases(256)
    })]

    /// Any LuGre or Dahl set `check()` accepts gives a finite state and force for velocities
    /// up to 1e3 and steps up to 1 s, from rest and from the steady state.
    #[test]
    fn accepted_parameters_give_finite_outputs(
        ls0 in -120.0f64..120.0, ls1 in -120.0f64..120.0, lfc in -120.0f64..120.0,
        ratio in 1.0f64..10.0, lvs in -120.0f64..120.0, lf2 in -120.0f64..120.0,
        v in -1e3f64..1e3, ldt in -9.0f64..0.0,
    ) {
        let p = |l: f64| 10f64.powf(l);
        let dt = p(ldt);
        let lugre = LuGreParams {
            sigma0: p(ls0), sigma1: p(ls1), viscous: p(lf2), coulomb: p(lfc),
            stiction: p(lfc) * ratio, stribeck_velocity: p(lvs), micro_damping: MicroDamping::Constant,
        };
        if let Ok(m) = lugre.check() {
            for z0 in [0.0, m.steady_state(-v)] {
                let (z, f) = m.advance_with_force(v, z0, dt);
                prop_assert!(z.is_finite() && f.is_finite(), "{lugre:?} v={v} z0={z0}: {z} {f}");
            }
        }
        let dahl = DahlParams { sigma0: p(ls0), coulomb: p(lfc), viscous: p(lf2) };
        if let Ok(m) = dahl.check() {
            for z0 in [0.0, m.steady_state(-v)] {
                let (z, f) = m.advance_with_force(v, z0, dt);
                prop_assert!(z.is_finite() && f.is_finite(), "{dahl:?} v={v}: {z} {f}");
            }
        }
    }
}
