//! Theorem 3.2 on the linearised Furuta pendulum (SPEC §1.4, `lund-2002`, position mode)
//! under its LQ design (SPEC §3.1) with the simulation's Dahl friction (SPEC §5.1).
//!
//! The CARE is solved by `control::lq::lqr_static`, whose `S` must be the one SPEC §1.2
//! prints (the design's Lyapunov matrix); then the compensated linear loop must have a
//! non-increasing `W = xᵀSx + (ρ/2) e²` and a converging state.
#![allow(clippy::unwrap_used)] // tests may unwrap

mod common;

use control::lq::lqr_static;
use friction_models::{DahlParams, FrictionModel};
use nalgebra::{Matrix4, SMatrix, Vector4};
use observers::{DahlObserverParams, FrictionObserver, Gain, ObserverInput, lq};

const JP: f64 = 0.003840221667;
const JA: f64 = 0.003544330092;
const GAMMA: f64 = 0.002578625;
const DELTA: f64 = 0.10325025;
const R: f64 = 70.0;

fn plant() -> (Matrix4<f64>, Vector4<f64>) {
    let d = JP * JA - GAMMA * GAMMA;
    let a = Matrix4::new(
        0.0,
        1.0,
        0.0,
        0.0, //
        JA * DELTA / d,
        0.0,
        0.0,
        0.0, //
        0.0,
        0.0,
        0.0,
        1.0, //
        -GAMMA * DELTA / d,
        0.0,
        0.0,
        0.0,
    );
    (a, Vector4::new(0.0, -GAMMA / d, 0.0, JP / d))
}

#[test]
fn theorem_3_2_on_the_linear_furuta_loop() {
    let (a, b) = plant();
    let q = Matrix4::from_diagonal(&Vector4::new(100.0, 1.0, 5.0, 0.1));
    let s = lqr_static(&a, &b, &q, R).unwrap().s;
    let residual = a.transpose() * s + s * a - s * b * b.transpose() * s / R + q;
    assert!(residual.norm() < 1e-8 * s.norm(), "CARE residual {}", residual.norm());
    let printed = SMatrix::<f64, 4, 4>::new(
        40.5946, 6.4988, 8.3659, 4.0333, //
        6.4988, 1.4414, 1.7638, 0.9111, //
        8.3659, 1.7638, 3.4648, 1.1505, //
        4.0333, 0.9111, 1.1505, 0.5883,
    );
    assert!((s - printed).abs().max() < 1e-4, "S = {s}");
    let l = b.transpose() * s / R;

    let friction = DahlParams { sigma0: 2.0, coulomb: 0.1, viscous: 0.04 };
    let dahl = friction.check().unwrap();
    let k = lq::control_gain_from_integral_rate(10.0, friction.sigma0).unwrap();
    let rho = lq::rho_for_control_gain(R, friction.sigma0, k).unwrap();
    let mut obs = DahlObserverParams { friction, gain: Gain::Control { k } }.check().unwrap();

    let h = 1e-3;
    let mut x = Vector4::new(0.1, 0.0, 0.0, 0.0);
    let mut z = 0.0;
    let storage = |x: &Vector4<f64>, z: f64, zhat: f64| {
        (x.transpose() * s * x)[(0, 0)] + 0.5 * rho * (z - zhat).powi(2)
    };
    let w0 = storage(&x, z, obs.state());
    let mut w_prev = w0;
    for _ in 0..20_000 {
        let v = -(l * x)[(0, 0)];
        let y = lq::passive_output(&s, &b, &x);
        assert!((y - lq::passive_output_from_control(R, v)).abs() < 1e-9 * (1.0 + y.abs()));
        let input = ObserverInput { velocity: x[3], control: v, passive_output: y, applied: 0.0 };
        let u = v + obs.estimate(&input);
        obs.update(&input, h).unwrap();
        let mut st = [x[0], x[1], x[2], x[3], z];
        st = (0..10).fold(st, |st, _| {
            common::rk4(st, h / 10.0, |p| {
                let xs = Vector4::new(p[0], p[1], p[2], p[3]);
                let tau = u - dahl.force(p[3], p[4]);
                let dx = a * xs + b * tau;
                [dx[0], dx[1], dx[2], dx[3], dahl.state_derivative(p[3], p[4])]
            })
        });
        x = Vector4::new(st[0], st[1], st[2], st[3]);
        z = st[4];
        let w = storage(&x, z, obs.state());
        assert!(w <= w_prev + 1e-4 * w0, "W rose {w_prev} -> {w}");
        w_prev = w;
    }
    assert!(x.norm() < 1e-3 * 0.1, "x(20 s) = {x}");
    assert!(w_prev < 1e-4 * w0);
}
