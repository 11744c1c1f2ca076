//! A minimal sampled closed loop of the thesis's simulation scenarios (SPEC §5.1), for the
//! integration tests: the plant of furuta-dynamics under state feedback, exact measurements.
#![allow(dead_code)]

use friction_models::FrictionModel;
use furuta_dynamics::{Furuta, FurutaParams, FurutaState};
use nalgebra::Vector4;

/// The thesis's position-mode LQ gain (SPEC §1.2), `u = −L x`.
pub const L_POSITION: [f64; 4] = [-2.6042, -0.44718, -0.26726, -0.18520];

/// One sample of a closed-loop run.
#[derive(Debug, Clone, Copy)]
pub struct Sample {
    /// Measurement `(θ, θ̇, φ, φ̇)` at `t_k`.
    pub y: Vector4<f64>,
    /// Torque applied over `[t_{k−1}, t_k)`.
    pub u_prev: f64,
    /// Mean of the true friction at `t_{k−1}` and `t_k` (the estimate's instant `t_{k−1/2}`,
    /// to second order).
    pub true_friction_mid: f64,
}

/// How the arm is commanded.
#[derive(Debug, Clone, Copy)]
pub enum Mode {
    /// Hold φ = 0: `u = −L x`.
    Position,
    /// Track `φ̇_ref(t) = sin(−π t/10)` with the position gain on `(θ, θ̇, φ̇ − φ̇_ref)` and the
    /// arm-angle gain dropped (a simple velocity-mode gain).
    Velocity,
}

/// Runs the closed loop from `θ = 0.1` for `horizon` seconds at period `h`
/// (10 plant sub-steps per sample).
pub fn run<F: FrictionModel>(friction: F, mode: Mode, h: f64, horizon: f64) -> Vec<Sample> {
    let plant = Furuta::new(FurutaParams::lund_2002(), friction);
    let mut x = FurutaState::at_rest(0.1);
    let n = (horizon / h).round() as usize;
    let mut out = Vec::with_capacity(n);
    let mut u_prev = 0.0;
    let mut f_prev = plant.friction().force(x.phi_dot, x.friction_state);
    for k in 0..n {
        let t = k as f64 * h;
        let f_now = plant.friction().force(x.phi_dot, x.friction_state);
        out.push(Sample {
            y: x.mechanical(),
            u_prev,
            true_friction_mid: f64::midpoint(f_prev, f_now),
        });
        let u = match mode {
            Mode::Position => {
                -(L_POSITION[0] * x.theta
                    + L_POSITION[1] * x.theta_dot
                    + L_POSITION[2] * x.phi
                    + L_POSITION[3] * x.phi_dot)
            }
            Mode::Velocity => {
                let r = (-std::f64::consts::PI * t / 10.0).sin();
                -(L_POSITION[0] * x.theta
                    + L_POSITION[1] * x.theta_dot
                    + L_POSITION[3] * (x.phi_dot - r))
            }
        };
        plant.step(&mut x, u, h, 10).unwrap();
        assert!(x.theta.abs() < 1.0, "pendulum fell at t = {t}");
        u_prev = u;
        f_prev = f_now;
    }
    out
}
