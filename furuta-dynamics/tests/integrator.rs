//! Accuracy, order and stability of the sampled-data simulator.
#![allow(clippy::unwrap_used, clippy::expect_used)]
mod common;

use common::{L_POS, SmoothCoulomb, closed_loop, cost};
use friction_models::{DahlParams, FrictionModel, LuGreParams, MicroDamping, NoFriction};
use furuta_dynamics::{
    DoPriOptions, DynamicsError, Furuta, FurutaParams, FurutaState, SampledPlant,
};

fn dahl_sim() -> Furuta<friction_models::Dahl> {
    let dahl = DahlParams { sigma0: 2.0, coulomb: 0.1, viscous: 0.04 }.check().unwrap();
    Furuta::new(FurutaParams::lund_2002(), dahl)
}

fn stiff_lugre(sigma0: f64) -> Furuta<friction_models::LuGre> {
    let lugre = LuGreParams {
        sigma0,
        sigma1: 0.1 * sigma0.sqrt(),
        viscous: 0.04,
        coulomb: 0.05,
        stiction: 0.07,
        stribeck_velocity: 0.05,
        micro_damping: MicroDamping::Constant,
    }
    .check()
    .unwrap();
    Furuta::new(FurutaParams::lund_2002(), lugre)
}

fn state_error(a: &FurutaState, b: &FurutaState) -> f64 {
    (a.mechanical() - b.mechanical()).norm()
}

#[test]
fn second_order_convergence_with_dahl() {
    let p = dahl_sim();
    let h = 1e-2;
    let reference = closed_loop(&p, h, 256, 2.0);
    let errors: Vec<f64> = [1, 2, 4, 8]
        .iter()
        .map(|&n| state_error(&closed_loop(&p, h, n, 2.0), &reference))
        .collect();
    eprintln!("Dahl convergence errors {errors:?}");
    for w in errors.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!(order > 1.7, "observed order {order} from {errors:?}");
    }
}

#[test]
fn fourth_order_without_friction() {
    let p = Furuta::new(FurutaParams::lund_2002(), NoFriction);
    let h = 2e-2;
    let reference = closed_loop(&p, h, 64, 2.0);
    let e1 = state_error(&closed_loop(&p, h, 1, 2.0), &reference);
    let e2 = state_error(&closed_loop(&p, h, 2, 2.0), &reference);
    let order = (e1 / e2).log2();
    assert!(order > 3.5, "order {order} ({e1:e}, {e2:e})");
}

/// Sample-by-sample comparison with the adaptive Dormand–Prince integrator.
fn compare_with_adaptive<F: FrictionModel>(p: &Furuta<F>, h: f64, substeps: usize) -> f64 {
    let opts = DoPriOptions { rtol: 1e-11, atol: 1e-13, ..DoPriOptions::default() };
    let mut fixed = FurutaState::at_rest(0.1);
    let mut adaptive = fixed;
    let mut worst: f64 = 0.0;
    for _ in 0..(2.0 / h) as usize {
        // Same control law on each trajectory's own state; J-style closed loop.
        let u = |x: &FurutaState| {
            let m = x.mechanical();
            -(0..4).map(|i| L_POS[i] * m[i]).sum::<f64>()
        };
        let uf = u(&fixed);
        let ua = u(&adaptive);
        p.step(&mut fixed, uf, h, substeps).unwrap();
        p.step_adaptive(&mut adaptive, ua, h, &opts).unwrap();
        worst = worst.max(state_error(&fixed, &adaptive));
    }
    worst
}

#[test]
fn fixed_step_agrees_with_adaptive() {
    let frictionless = Furuta::new(FurutaParams::lund_2002(), NoFriction);
    let e0 = compare_with_adaptive(&frictionless, 1e-3, 1);
    let e_dahl = compare_with_adaptive(&dahl_sim(), 1e-3, 1);
    let e_dahl10 = compare_with_adaptive(&dahl_sim(), 1e-3, 10);
    let smooth =
        Furuta::new(FurutaParams::lund_2002(), SmoothCoulomb { fc: 0.1, fv: 0.04, eps: 0.05 });
    let e_smooth = compare_with_adaptive(&smooth, 1e-3, 10);
    let soft_lugre = stiff_lugre(50.0);
    let e_lugre = compare_with_adaptive(&soft_lugre, 1e-3, 10);
    eprintln!(
        "max state deviation vs DOPRI5 over 2 s: none {e0:e}, Dahl {e_dahl:e} (1 sub-step), \
         {e_dahl10:e} (10), smooth {e_smooth:e}, LuGre(σ0=50) {e_lugre:e}"
    );
    assert!(e0 < 1e-9);
    assert!(e_dahl < 1e-3);
    // Second order: ten times smaller sub-steps, about a hundred times smaller error.
    assert!(e_dahl10 < e_dahl / 50.0);
    assert!(e_smooth < 1e-4);
    assert!(e_lugre < 1e-5);
}

#[test]
fn cost_converged_at_default_substeps() {
    // SPEC §5.1: J converged to 1e-4 relative at h = 1 ms; lab h = 10 ms with stiff LuGre.
    let check = |name: &str, j_default: f64, j_fine: f64, bound: f64| {
        let rel = (j_default - j_fine).abs() / j_fine;
        eprintln!("{name}: J default {j_default}, fine {j_fine}, rel {rel:e}");
        assert!(rel < bound, "{name}: {rel:e}");
    };
    let p = dahl_sim();
    let h = 1e-3;
    // Smooth and non-stiff: one (explicit RK4) sub-step per sample.
    assert_eq!(p.substeps_for(h), 1);
    check("Dahl h=1ms", cost(&p, h, p.substeps_for(h), 5.0), cost(&p, h, 64, 5.0), 1e-4);
    let none = Furuta::new(FurutaParams::lund_2002(), NoFriction);
    assert_eq!(none.substeps_for(h), 1);
    check("frictionless h=1ms", cost(&none, h, 1, 5.0), cost(&none, h, 64, 5.0), 1e-4);
    // sim-static: the static map through the low pass 1/(0.01 s + 1) (a plant state).
    let map =
        friction_models::CoulombViscousParams { coulomb: 0.1, viscous: 0.04 }.check().unwrap();
    let filtered = friction_models::FilteredParams { map, time_constant: 0.01 }.check().unwrap();
    let fs = Furuta::new(FurutaParams::lund_2002(), filtered);
    // The filtered map's state law jumps at v = 0: the stiff default.
    assert_eq!(fs.substeps_for(h), 4);
    let seq: Vec<f64> = [4, 16, 64, 256].iter().map(|&n| cost(&fs, h, n, 5.0)).collect();
    eprintln!("filtered static map J for 4, 16, 64, 256 sub-steps: {seq:?}");
    // This closed loop is sensitive: DOPRI5 at rtol 1e-8 / 1e-10 / 1e-12 spreads J by 1.4e-4
    // relative. Reversals of the arm are resolved at first order, so J converges slowly at
    // coarse sub-steps: the default is within 5e-4, 64 sub-steps within 1e-5 of 256.
    check("filtered static map h=1ms, default", seq[0], seq[3], 5e-4);
    check("filtered static map h=1ms, 64 sub-steps", seq[2], seq[3], 1e-5);
    let lugre = stiff_lugre(1e5);
    // Stick-slip with stiff bristles converges more slowly at coarse sub-steps (the sticking
    // transients are resolved at first order); it does converge.
    let seq: Vec<f64> = [4, 16, 64, 256].iter().map(|&n| cost(&lugre, h, n, 5.0)).collect();
    eprintln!("LuGre J for 4, 16, 64, 256 sub-steps: {seq:?}");
    let d: Vec<f64> = seq.windows(2).map(|w| (w[1] - w[0]).abs()).collect();
    assert!(d[2] < d[0] / 10.0, "{d:?}");
    assert_eq!(lugre.substeps_for(h), 4);
    check("LuGre σ0=1e5 h=1ms", seq[0], seq[3], 2.5e-4);
    let lab = stiff_lugre(1e6);
    let h = 1e-2;
    assert_eq!(lab.substeps_for(h), 40);
    check(
        "LuGre σ0=1e6 h=10ms",
        cost(&lab, h, lab.substeps_for(h), 5.0),
        cost(&lab, h, 400, 5.0),
        1e-4,
    );
}

/// `J` of SPEC §6 over `horizon` under the SPEC §1.2 gain, with a ±0.05 N·m torque
/// disturbance switching every 0.5 s (the arm sticks and slips), `step` advancing one sample.
fn disturbed_cost(h: f64, horizon: f64, mut step: impl FnMut(&mut FurutaState, f64)) -> f64 {
    let q = [100.0, 1.0, 5.0, 0.1];
    let mut x = FurutaState::at_rest(0.1);
    let mut j = 0.0;
    for k in 0..(horizon / h).round() as usize {
        let m = x.mechanical();
        let u = -(0..4).map(|i| L_POS[i] * m[i]).sum::<f64>();
        j += h * ((0..4).map(|i| q[i] * m[i] * m[i]).sum::<f64>() + 70.0 * u * u);
        let d = if (k as f64 * h / 0.5) as usize % 2 == 0 { 0.05 } else { -0.05 };
        step(&mut x, u + d);
    }
    j / horizon
}

#[test]
fn stiff_lugre_agrees_with_adaptive() {
    // The benchmark's case: LuGre σ0 = 1e5, 1 ms samples, stick-slip, against DOPRI5 at
    // rtol 1e-10. With the mean force held over each sub-step one sub-step per sample already
    // meets SPEC §5.1's 1e-4 on J (the end-point force missed σ1 ż and left ≈ 5e-4 from 1 to
    // 16 sub-steps). The sticking transients (the bristle spring against the arm, ≈ 3900 rad/s)
    // are damped, not resolved, at coarse sub-steps; 64 resolve them.
    let p = stiff_lugre(1e5);
    let h = 1e-3;
    assert_eq!(p.substeps_for(h), 4);
    let opts =
        DoPriOptions { rtol: 1e-10, atol: 1e-13, max_steps: 10_000_000, ..DoPriOptions::default() };
    let horizon = 3.0;
    let reference = disturbed_cost(h, horizon, |x, u| {
        p.step_adaptive(x, u, h, &opts).unwrap();
    });
    let rel = |n: usize| {
        let j = disturbed_cost(h, horizon, |x, u| p.step(x, u, h, n).unwrap());
        (j - reference).abs() / reference
    };
    let errors: Vec<f64> = [1, 4, 64].iter().map(|&n| rel(n)).collect();
    eprintln!(
        "LuGre σ0=1e5 stick-slip, {horizon} s: J vs DOPRI5 for 1, 4, 64 sub-steps: {errors:?}"
    );
    assert!(errors[0] < 1e-4, "{errors:?}");
    assert!(errors[1] < 3e-4, "{errors:?}");
    assert!(errors[2] < 1e-6, "{errors:?}");
}

#[test]
fn stable_for_very_stiff_bristles() {
    for &(h, n) in &[(1e-2, 1), (1e-2, 10), (1e-3, 1)] {
        let p = stiff_lugre(1e6);
        let zmax = p.friction().params().stiction / 1e6;
        let mut x = FurutaState::at_rest(0.1);
        for k in 0..(5.0 / h) as usize {
            let m = x.mechanical();
            let u = -(0..4).map(|i| L_POS[i] * m[i]).sum::<f64>();
            // A disturbance burst drives the arm through stick and slip.
            let d = if (k as f64 * h) % 2.0 < 0.5 { 0.1 } else { 0.0 };
            p.step(&mut x, u + d, h, n).unwrap();
            assert!(x.friction_state.abs() <= zmax * (1.0 + 1e-9), "z = {}", x.friction_state);
            assert!(x.theta.abs() < 0.5, "fell at step {k}: {x:?}");
        }
    }
}

#[test]
fn coulomb_sticks_exactly() {
    // A discontinuous Coulomb map: the set-valued resolution holds the arm still when the
    // applied torque is below fc, instead of chattering.
    let cv = friction_models::CoulombViscousParams { coulomb: 0.1, viscous: 0.0 }.check().unwrap();
    let p = Furuta::new(FurutaParams::lund_2002(), cv);
    let mut x =
        FurutaState { theta: core::f64::consts::PI, phi_dot: 0.2, ..FurutaState::default() };
    let mut phi_at_1s = 0.0;
    let mut max_speed: f64 = 0.0;
    for k in 0..2000 {
        p.step_sample(&mut x, 0.05, 1e-3).unwrap();
        if k == 999 {
            phi_at_1s = x.phi;
        }
        if k >= 1000 {
            max_speed = max_speed.max(x.phi_dot.abs());
        }
    }
    eprintln!("max arm speed in the last second {max_speed:e}, creep {:e}", x.phi - phi_at_1s);
    assert!(max_speed < 1e-5);
    // The pendulum keeps swinging, the arm is held (up to the O(Δ²) mismatch between the
    // affine prediction and the RK4 mechanics).
    assert!(x.theta_dot.abs() > 1e-3);
    assert!(x.phi_dot.abs() < 1e-6, "arm still moving: {x:?}");
    assert!((x.phi - phi_at_1s).abs() < 1e-5, "arm crept: {x:?}");
}

#[test]
fn karnopp_sticks_and_breaks_away() {
    let map =
        friction_models::CoulombViscousParams { coulomb: 0.1, viscous: 0.01 }.check().unwrap();
    let karnopp = friction_models::KarnoppParams { map, stick_velocity: 1e-3 }.check().unwrap();
    let p = Furuta::new(FurutaParams::lund_2002(), karnopp);
    let hanging =
        FurutaState { theta: core::f64::consts::PI, phi_dot: 0.2, ..FurutaState::default() };
    // Below the break-away torque the arm stops and stays.
    let mut x = hanging;
    let mut max_speed: f64 = 0.0;
    for k in 0..2000 {
        p.step_sample(&mut x, 0.05, 1e-3).unwrap();
        if k >= 1000 {
            max_speed = max_speed.max(x.phi_dot.abs());
        }
    }
    eprintln!("Karnopp: max arm speed while stuck {max_speed:e}");
    assert!(max_speed < 1e-6, "{max_speed:e}");
    // Above it the arm slides: u − fc − fv φ̇ accelerates it in the direction of u.
    let mut x = FurutaState { phi_dot: 0.0, ..hanging };
    for _ in 0..200 {
        p.step_sample(&mut x, 0.15, 1e-3).unwrap();
    }
    assert!(x.phi_dot > 1.0, "{x:?}");
}

#[test]
fn errors_are_reported_and_state_kept() {
    let p = dahl_sim();
    let mut x = FurutaState::at_rest(0.1);
    let before = x;
    assert!(matches!(p.step(&mut x, 0.0, 0.0, 1), Err(DynamicsError::InvalidStep { .. })));
    assert!(matches!(p.step(&mut x, 0.0, 1e-3, 0), Err(DynamicsError::InvalidStep { .. })));
    assert!(matches!(
        p.step(&mut x, f64::NAN, 1e-3, 1),
        Err(DynamicsError::InvalidParameter { name: "u", .. })
    ));
    assert_eq!(x, before);

    let b = Furuta::new(FurutaParams::lund_2002(), Broken);
    let mut x = FurutaState { phi_dot: 2.0, ..FurutaState::default() };
    let e = b.step(&mut x, 0.0, 1e-3, 2).unwrap_err();
    match e {
        DynamicsError::NonFinite { time, phi_dot, .. } => {
            assert!(time > 0.0 && time <= 1e-3);
            assert!(!phi_dot.is_finite());
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(x.phi_dot, 2.0);
}

/// Friction that breaks down above 1 rad/s.
struct Broken;
impl FrictionModel for Broken {
    fn force(&self, v: f64, _z: f64) -> f64 {
        if v.abs() > 1.0 { f64::NAN } else { 0.0 }
    }
    fn state_derivative(&self, _v: f64, _z: f64) -> f64 {
        0.0
    }
    fn advance(&self, _v: f64, z: f64, _dt: f64) -> f64 {
        z
    }
    fn steady_state(&self, _v: f64) -> f64 {
        0.0
    }
    fn is_dynamic(&self) -> bool {
        false
    }
}

#[test]
fn default_substeps_follow_the_friction() {
    let params = FurutaParams::lund_2002();
    let h = 1e-3;
    // Smooth and non-stiff at 1 ms: one sub-step per 1 ms sample, ten per 10 ms.
    assert_eq!(dahl_sim().substeps_for(h), 1);
    assert_eq!(dahl_sim().substeps_for(1e-2), 10);
    assert_eq!(Furuta::new(params, NoFriction).substeps_for(h), 1);
    let viscous =
        friction_models::CoulombViscousParams { coulomb: 0.0, viscous: 0.04 }.check().unwrap();
    assert_eq!(Furuta::new(params, viscous).substeps_for(h), 1);
    // A Coulomb jump, Karnopp, a stiff bristle, a steep smooth sign: 0.25 ms sub-steps.
    let cv = friction_models::CoulombViscousParams { coulomb: 0.1, viscous: 0.04 }.check().unwrap();
    assert_eq!(Furuta::new(params, cv).substeps_for(h), 4);
    let karnopp = friction_models::KarnoppParams { map: cv, stick_velocity: 1e-3 }.check().unwrap();
    assert_eq!(Furuta::new(params, karnopp).substeps_for(h), 4);
    let steep = Furuta::new(params, SmoothCoulomb { fc: 0.1, fv: 0.04, eps: 1e-3 });
    assert_eq!(steep.substeps_for(h), 4);
    assert_eq!(stiff_lugre(1e5).substeps_for(h), 4);
    // A stiffer Dahl bristle (spring √(b σ0) ≈ 740 rad/s) is not taken at 1 ms either.
    let stiff_dahl = DahlParams { sigma0: 1e3, coulomb: 0.1, viscous: 0.04 }.check().unwrap();
    assert_eq!(Furuta::new(params, stiff_dahl).substeps_for(h), 4);
    // An explicit choice wins.
    assert_eq!(dahl_sim().with_max_substep(1e-4).unwrap().substeps_for(h), 10);
}

#[test]
fn fourth_order_with_smooth_friction_between_reversals() {
    // The arm driven one way throughout (u > fc, terminal speed ≈ 1 rad/s): every sub-step is
    // explicit RK4 on the full five-state ODE, so the Dahl plant converges at fourth order.
    let p = dahl_sim();
    let run = |n: usize| {
        let mut x = FurutaState {
            theta: core::f64::consts::PI + 0.3,
            phi_dot: 0.5,
            ..FurutaState::default()
        };
        for _ in 0..50 {
            p.step(&mut x, 0.14, 1e-2, n).unwrap();
            assert!(x.phi_dot > 0.1, "{x:?}");
        }
        x
    };
    let error = |n: usize| {
        let (x, r) = (run(n), run(64));
        state_error(&x, &r) + (x.friction_state - r.friction_state).abs()
    };
    let errors: Vec<f64> = [2, 4, 8].iter().map(|&n| error(n)).collect();
    eprintln!("Dahl without reversals: errors {errors:?}");
    for w in errors.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!(order > 3.5 && order < 4.5, "observed order {order} from {errors:?}");
    }
}
