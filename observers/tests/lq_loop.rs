//! Theorem 3.2 in a linear LQ loop with Dahl friction: an arm inertia `J φ̈ = u − F` under
//! the continuous LQ design (closed form, `tests/common`), compensated with the Dahl
//! observer `K = k v`, `v = −L x` the state-feedback output. `W = xᵀSx + (ρ/2) e²` with
//! `ρ = 2Rσ0/k` must not increase, and the state must converge to zero.
#![allow(clippy::unwrap_used)] // tests and benches may unwrap

mod common;

use common::{InertiaDahl, double_integrator_lq};
use control::lq::lqr_static;
use friction_models::{DahlParams, LuGreParams};
use nalgebra::{Matrix2, Vector2};
use observers::{
    DahlObserverParams, FrictionObserver, Gain, LuGreObserverParams, ObserverInput, lq,
};
use proptest::prelude::*;

const H: f64 = 1e-3;
const SUBSTEPS: usize = 10;

proptest! {
    #![proptest_config(common::seeded(32))]

    #[test]
    fn theorem_3_2_state_converges(
        // Weights for which the closed loop's fast pole `b l2` is resolved by the 1 ms sample.
        (inertia, q1, q2, r) in (2e-3..1e-2f64, 1.0..10.0f64, 0.1..1.0f64, 10.0..100.0f64),
        (ls0, fc, fv) in (0.0..2.0f64, 0.05..0.3f64, 0.0..0.05f64),
        // σ0 k, the sticking-phase integral rate (1/s).
        rate in 1.0..50.0f64,
        phi0 in -1.0..1.0f64, dphi0 in -1.0..1.0f64,
        z0 in -1.0..1.0f64, zhat0 in -1.0..1.0f64,
    ) {
        let friction = DahlParams { sigma0: 10f64.powf(ls0), coulomb: fc, viscous: fv };
        let (s, b, l) = double_integrator_lq(1.0 / inertia, q1, q2, r);
        // The closed form is the CARE solution control's solver finds.
        let design = lqr_static(
            &Matrix2::new(0.0, 1.0, 0.0, 0.0), &b, &Matrix2::new(q1, 0.0, 0.0, q2), r,
        ).unwrap();
        prop_assert!((design.s - s).norm() <= 1e-9 * s.norm());
        let k = lq::control_gain_from_integral_rate(rate, friction.sigma0).unwrap();
        let rho = lq::rho_for_control_gain(r, friction.sigma0, k).unwrap();
        let plant = InertiaDahl { inertia, model: friction.check().unwrap() };
        let mut obs = DahlObserverParams { friction, gain: Gain::Control { k } }.check().unwrap();
        let zs = fc / friction.sigma0;
        obs.set_state(zhat0 * zs).unwrap();
        let mut st = [phi0, dphi0, z0 * zs];
        let storage = |st: &[f64; 3], zhat: f64| {
            let x = Vector2::new(st[0], st[1]);
            (x.transpose() * s * x)[(0, 0)] + 0.5 * rho * (st[2] - zhat).powi(2)
        };
        let w0 = storage(&st, obs.state());
        prop_assume!(w0 > 1e-6);
        // The sampled loop follows the continuous theorem up to O((ω h)²) per sample, ω the
        // fastest rate of the loop.
        let fastest = (l[1] / inertia).max(rate);
        prop_assume!(fastest * H <= 0.2);
        let tol = 2.0 * (fastest * H).powi(2) * w0;
        let x0 = (phi0 * phi0 + dphi0 * dphi0).sqrt() + zhat0.abs() * zs;
        let mut w_prev = w0;
        for _ in 0..20_000 {
            let x = Vector2::new(st[0], st[1]);
            let v = -l.dot(&x);
            let y = lq::passive_output(&s, &b, &x);
            prop_assert!((y - lq::passive_output_from_control(r, v)).abs() <= 1e-9 * (y.abs() + 1.0));
            let input = ObserverInput { velocity: st[1], control: v, passive_output: y, applied: 0.0 };
            let u = v + obs.estimate(&input);
            obs.update(&input, H).unwrap();
            st = plant.step(st, u, H, SUBSTEPS);
            let w = storage(&st, obs.state());
            prop_assert!(w <= w_prev + tol, "W rose {w_prev} -> {w}");
            w_prev = w;
        }
        let x_end = (st[0] * st[0] + st[1] * st[1]).sqrt();
        prop_assert!(x_end <= 1e-3 * x0.max(zs), "|x(T)| = {x_end}, |x0| = {x0}");
        prop_assert!(w_prev <= 1e-4 * w0);
    }

    /// For an LQ loop Theorems 3.1 and 3.2 give the same observer: `K = −(σ0/ρ) y` with
    /// `y = 2BᵀSx` equals `K = k v` with `k = 2Rσ0/ρ`.
    #[test]
    fn theorems_coincide_for_lq(
        (inertia, q1, q2, r) in (1e-3..1e-2f64, 1.0..100.0f64, 0.1..10.0f64, 1.0..100.0f64),
        ls0 in -1.0..3.0f64, lrho in -2.0..3.0f64,
        phi in -1.0..1.0f64, dphi in -1.0..1.0f64, zhat in -1.0..1.0f64,
    ) {
        let friction = DahlParams { sigma0: 10f64.powf(ls0), coulomb: 0.1, viscous: 0.04 };
        let rho = 10f64.powf(lrho);
        let k = lq::control_gain(r, friction.sigma0, rho).unwrap();
        let (s, b, l) = double_integrator_lq(1.0 / inertia, q1, q2, r);
        let x = Vector2::new(phi, dphi);
        let input = ObserverInput {
            velocity: dphi,
            control: -l.dot(&x),
            passive_output: lq::passive_output(&s, &b, &x),
            applied: 0.0,
        };
        let mut a = DahlObserverParams { friction, gain: Gain::PassiveOutput { rho } }.check().unwrap();
        let mut c = DahlObserverParams { friction, gain: Gain::Control { k } }.check().unwrap();
        a.set_state(zhat * 0.05).unwrap();
        c.set_state(zhat * 0.05).unwrap();
        let (ka, kc) = (a.correction(&input), c.correction(&input));
        prop_assert!((ka - kc).abs() <= 1e-9 * (ka.abs() + 1e-12));
        a.update(&input, H).unwrap();
        c.update(&input, H).unwrap();
        prop_assert!((a.state() - c.state()).abs() <= 1e-9 * (a.state().abs() + 1e-12));

        // LuGre: both carry the factor 1 − σ1|v|/g, so they coincide as well.
        let lugre = LuGreParams { sigma0: friction.sigma0, ..LuGreParams::canudas_1995() };
        let mut a = LuGreObserverParams { friction: lugre, gain: Gain::PassiveOutput { rho } }.check().unwrap();
        let mut c = LuGreObserverParams { friction: lugre, gain: Gain::Control { k } }.check().unwrap();
        a.set_state(zhat * 1e-3).unwrap();
        c.set_state(zhat * 1e-3).unwrap();
        let (ka, kc) = (a.correction(&input), c.correction(&input));
        prop_assert!((ka - kc).abs() <= 1e-9 * (ka.abs() + 1e-12));
        let (fa, fc) = (a.estimate(&input), c.estimate(&input));
        prop_assert!((fa - fc).abs() <= 1e-9 * (fa.abs() + 1e-12));
        a.update(&input, H).unwrap();
        c.update(&input, H).unwrap();
        prop_assert!((a.state() - c.state()).abs() <= 1e-9 * (a.state().abs() + 1e-12));
    }
}

/// Scalar DARE (closed form): the discrete passive output equals `−2 R v`.
#[test]
fn discrete_passive_output_is_minus_two_r_v() {
    use nalgebra::{Matrix1, Vector1};
    let (a, b, q, r) = (1.05_f64, 0.2_f64, 3.0_f64, 0.7_f64);
    // S = a²S − a²b²S²/(R + b²S) + Q  ⇔  b² S² + (R − a²R − b²Q) S − QR = 0.
    let (qa, qb, qc) = (b * b, r - a * a * r - b * b * q, -q * r);
    let s = (-qb + (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa);
    let residual = a * a * s - a * a * b * b * s * s / (r + b * b * s) + q - s;
    assert!(residual.abs() < 1e-12);
    let l = b * s * a / (r + b * b * s);
    let x = 0.37;
    let y = lq::passive_output_discrete(
        &Matrix1::new(s),
        &Matrix1::new(a),
        &Vector1::new(b),
        &Vector1::new(l),
        &Vector1::new(x),
    );
    assert!((y - lq::passive_output_from_control(r, -l * x)).abs() < 1e-12);
}
