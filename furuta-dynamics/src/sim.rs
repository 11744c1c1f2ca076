//! Sampled-data simulation: one zero-order-hold sample at a time, stable for stiff friction.
//!
//! # The scheme
//!
//! Each sample of period `h` is split into `n` sub-steps of length `Δ = h/n`; the input `u` is
//! held over the whole sample and no sub-step crosses a sample boundary. A sub-step is an
//! implicit–explicit splitting:
//!
//! 1. **Held friction torque, implicit.** The arm's acceleration is affine in the arm torque,
//!    `φ̈ = α + b τ` with `b = (M⁻¹)₂₂ = Jp / det M(θ) > 0` (evaluated at the sub-step start).
//!    The friction torque `F̄` held over the sub-step solves the scalar equation
//!    `v₁ = v₀ + Δ (α + b (u − F̄))`, `F̄ = F(v̄, z(ϑΔ))`, with `v̄ = (1−ϑ) v₀ + ϑ v₁` and the
//!    bristle `z(ϑΔ) = advance(v̄, z₀, ϑΔ)` (the model's exact update with `v̄` held).
//!    It is solved by a safeguarded secant method. For a discontinuous static map the equation
//!    may have no root; the solution is then set-valued (`v̄` sits at the discontinuity and
//!    `F̄` is whatever keeps it there), which gives true sticking of Coulomb friction. When
//!    only the state update jumps with `sgn(v̄)` (a filtered map, whose force is a continuous
//!    state) the same balance is used for one sub-step but the arm is not held: it reverses.
//! 2. **Mechanics, explicit.** Classical RK4 on `(θ, θ̇, φ, φ̇)` with `τ = u − F̄` held.
//! 3. **Bristle, exact.** `z₁ = advance(v̄, z₀, Δ)` with `v̄` from the RK4 end velocity.
//!
//! The blend `ϑ = ½ + ½ κ²/(1 + κ²)` uses the loop stiffness per sub-step
//! `κ = Δ b ∂F/∂v` (a finite-difference probe). For mild friction `κ = O(Δ)`, so `ϑ = ½ + O(Δ²)`
//! and the scheme is the (second-order) midpoint rule; for stiff friction (`σ0 Δ² b ≫ 1`
//! while sticking, or a Coulomb jump) `ϑ → 1` and it becomes implicit Euler, which is
//! L-stable: the bristle spring's fast oscillation is damped out instead of ringing, for any
//! `σ0` (tested with `σ0 = 1e6` at `h = 10 ms`). Frictionless, the scheme is RK4 (order 4);
//! with friction it is of order 2 (verified by a convergence test).
//!
//! For the Karnopp model the "applied" torque passed to
//! [`FrictionModel::force_with_applied`] is `(α + v₀/Δ)/b` with `α` evaluated at `τ = u`: the
//! friction torque that would bring the arm to rest at the end of the sub-step (motor torque,
//! the pendulum's reaction and the Coriolis terms as seen by the arm joint, plus the arm's
//! momentum). Inside the stick band Karnopp returns it clamped to the break-away torque, so a
//! sticking arm stops within one sub-step instead of creeping at the band velocity.

use friction_models::FrictionModel;

use crate::error::{DynamicsError, Result};
use crate::model::Furuta;
use crate::state::FurutaState;

/// A plant simulated one sample at a time with the input held (zero-order hold).
pub trait SampledPlant {
    /// The plant's state.
    type State;

    /// Advances `state` over one sample of period `h` with `input` held.
    ///
    /// # Errors
    /// An invalid `h`, a non-finite input, or a non-finite result.
    fn step_sample(&self, state: &mut Self::State, input: f64, h: f64) -> Result<()>;
}

impl<F: FrictionModel> SampledPlant for Furuta<F> {
    type State = FurutaState;

    /// [`Furuta::step`] with [`Furuta::substeps_for`]`(h)` sub-steps.
    fn step_sample(&self, state: &mut FurutaState, input: f64, h: f64) -> Result<()> {
        self.step(state, input, h, self.substeps_for(h))
    }
}

/// Probe increment of the arm velocity for the loop-stiffness estimate (rad/s).
const STIFFNESS_PROBE: f64 = 1e-7;
/// A converged bracket whose end residuals both exceed this many tolerances holds a jump.
const JUMP_RESIDUAL: f64 = 1e3;
/// Relative residual at which the held-force solve stops: far below the scheme's truncation
/// error, a few hundred roundings above the residual's own rounding level.
const RESIDUAL_TOLERANCE: f64 = 1e-13;
/// Iteration cap of the held-force solve.
const MAX_ITERATIONS: usize = 200;

impl<F: FrictionModel> Furuta<F> {
    /// Number of sub-steps [`SampledPlant::step_sample`] uses for a sample period `h`:
    /// `ceil(h / max_substep)`, at least 1.
    pub fn substeps_for(&self, h: f64) -> usize {
        let n = (h / self.max_substep).ceil();
        if n.is_finite() && n >= 1.0 { n as usize } else { 1 }
    }

    /// Advances `state` over one sample of period `h` with the motor torque `u` held, using
    /// `substeps` sub-steps of the scheme described in the [module docs](crate::sim).
    ///
    /// On error `state` is left unchanged.
    ///
    /// # Errors
    /// [`DynamicsError::InvalidStep`] for `h` not positive and finite or `substeps == 0`;
    /// [`DynamicsError::InvalidParameter`] for a non-finite `u`;
    /// [`DynamicsError::NonFinite`] naming the time into the sample and the state when the
    /// result is not finite.
    pub fn step(&self, state: &mut FurutaState, u: f64, h: f64, substeps: usize) -> Result<()> {
        if !(h.is_finite() && h > 0.0) || substeps == 0 {
            return Err(DynamicsError::InvalidStep { h, substeps });
        }
        if !u.is_finite() {
            return Err(DynamicsError::InvalidParameter {
                name: "u",
                value: u,
                reason: "input torque must be finite",
            });
        }
        let dt = h / substeps as f64;
        let mut x = *state;
        for k in 0..substeps {
            self.substep(&mut x, u, dt);
            if !x.is_finite() {
                return Err(DynamicsError::NonFinite {
                    time: (k + 1) as f64 * dt,
                    theta: x.theta,
                    theta_dot: x.theta_dot,
                    phi: x.phi,
                    phi_dot: x.phi_dot,
                    friction_state: x.friction_state,
                });
            }
        }
        *state = x;
        Ok(())
    }

    /// One sub-step of length `dt`.
    #[inline]
    fn substep(&self, x: &mut FurutaState, u: f64, dt: f64) {
        let (s, c) = x.theta.sin_cos();
        let start = self.accel_terms(s, c, x.theta_dot, x.phi_dot);
        let v0 = x.phi_dot;
        let z0 = x.friction_state;
        let (_, alpha) = start.accelerations(u);
        let b = start.phi_per_torque;
        // Karnopp's "applied" torque in discrete time: the friction torque that brings the
        // arm to rest at the end of the sub-step (the continuous-time `α/b`, which only holds
        // the acceleration at zero, would let the arm creep at its band velocity).
        let applied = (alpha + v0 / dt) / b;

        let (mut blend, slope, f_start) = self.probe(v0, z0, dt, b, applied);
        let mut solved = self.held_friction(v0, z0, dt, alpha, b, applied, blend, slope, f_start);
        // The probe sees the stiffness at the start velocity only. A sub-step whose arm
        // velocity reaches or crosses zero may end in sticking (a jump of a static map, or the
        // stiff bristle spring): re-solve it with the weight of the stiffness met there, so
        // that sticking is damped instead of ringing. Such sub-steps are rare events.
        let (met, met_slope) = if solved.jump {
            (1.0, f64::INFINITY)
        } else if solved.velocity * v0 <= 0.0 {
            let (w, s, _) = self.probe(solved.velocity, z0, dt, b, applied);
            (w, s)
        } else {
            (blend, slope)
        };
        if met > blend + 0.05 {
            blend = met;
            solved = self.held_friction(v0, z0, dt, alpha, b, applied, blend, met_slope, f_start);
        }
        let held = solved.force;

        // RK4 on the mechanical state with τ = u − F̄ held; the first stage reuses `start`.
        let tau = u - held;
        let (t0, p0, td0, pd0) = (x.theta, x.phi, x.theta_dot, x.phi_dot);
        let (a1t, a1p) = start.accelerations(tau);
        let (k1t, k1p, k1td, k1pd) = (td0, pd0, a1t, a1p);
        let h2 = 0.5 * dt;
        let (a2t, a2p) = self.accel_at(t0 + h2 * k1t, td0 + h2 * k1td, pd0 + h2 * k1pd, tau);
        let (k2t, k2p, k2td, k2pd) = (td0 + h2 * k1td, pd0 + h2 * k1pd, a2t, a2p);
        let (a3t, a3p) = self.accel_at(t0 + h2 * k2t, td0 + h2 * k2td, pd0 + h2 * k2pd, tau);
        let (k3t, k3p, k3td, k3pd) = (td0 + h2 * k2td, pd0 + h2 * k2pd, a3t, a3p);
        let (a4t, a4p) = self.accel_at(t0 + dt * k3t, td0 + dt * k3td, pd0 + dt * k3pd, tau);
        let (k4t, k4p, k4td, k4pd) = (td0 + dt * k3td, pd0 + dt * k3pd, a4t, a4p);
        let w = dt / 6.0;
        x.theta = t0 + w * (k1t + 2.0 * k2t + 2.0 * k3t + k4t);
        x.phi = p0 + w * (k1p + 2.0 * k2p + 2.0 * k3p + k4p);
        x.theta_dot = td0 + w * (k1td + 2.0 * k2td + 2.0 * k3td + k4td);
        x.phi_dot = pd0 + w * (k1pd + 2.0 * k2pd + 2.0 * k3pd + k4pd);

        let v_bar = (1.0 - blend) * v0 + blend * x.phi_dot;
        x.friction_state = self.friction.advance(v_bar, z0, dt);
    }

    #[inline]
    fn accel_at(&self, theta: f64, theta_dot: f64, phi_dot: f64, tau: f64) -> (f64, f64) {
        let (s, c) = theta.sin_cos();
        self.accel_terms(s, c, theta_dot, phi_dot).accelerations(tau)
    }

    /// The slope `∂F/∂v` over a sub-step (one-sided difference, which also sees a jump at
    /// `v = 0` from `v0 ∈ [−ε, 0]`) and the implicit weight `ϑ = ½ + ½ κ²/(1+κ²)`,
    /// `κ = Δ b ∂F/∂v` (see the module docs).
    #[inline]
    fn probe(&self, v0: f64, z0: f64, dt: f64, b: f64, applied: f64) -> (f64, f64, f64) {
        let eps = STIFFNESS_PROBE * (1.0 + v0.abs());
        let f = |v: f64| {
            let z = self.friction.advance(v, z0, dt);
            self.friction.force_with_applied(v, z, applied)
        };
        let at_v0 = f(v0);
        let mut slope = (f(v0 + eps) - at_v0) / eps;
        if v0 <= 0.0 && v0 + eps > 0.0 {
            // The probe straddles v = 0. A jump of the force itself (Coulomb, Karnopp) is
            // sticking, handled as infinite stiffness. A jump of the state update only (a
            // filtered map) is no stiffness: take the slope beside the origin instead.
            let instant = self.friction.force_with_applied(v0 + eps, z0, applied)
                - self.friction.force_with_applied(v0, z0, applied);
            if instant.abs() <= 0.5 * (slope * eps).abs() {
                slope = (f(v0 + 2.0 * eps) - f(v0 + eps)) / eps;
            }
        }
        (weight(dt * b * slope), slope, at_v0)
    }

    /// Solves the held-force equation of the module docs by a bracketed secant method.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn held_friction(
        &self,
        v0: f64,
        z0: f64,
        dt: f64,
        alpha: f64,
        b: f64,
        applied: f64,
        blend: f64,
        slope: f64,
        f_start: f64,
    ) -> Held {
        // alpha here is the arm acceleration with τ = u (friction-free).
        let force = |v1: f64| {
            let v_bar = (1.0 - blend) * v0 + blend * v1;
            let z = self.friction.advance(v_bar, z0, blend * dt);
            self.friction.force_with_applied(v_bar, z, applied)
        };
        let residual = |v1: f64, f: f64| v1 - v0 - dt * (alpha - b * f);
        let tol = 1e-13 * (1e-3 + v0.abs() + dt * alpha.abs());

        // `f_start` is the probe's force at `v0` over the full sub-step: only a first guess.
        // Newton-like start with the probed slope dF̄/dv₁ ≈ ϑ ∂F/∂v (clamped: a falling
        // Stribeck branch or a jump gives no useful linear model).
        let gain =
            1.0 + dt * b * blend * if slope.is_finite() { slope.clamp(0.0, 1e12) } else { 0.0 };
        let mut xa = v0 + dt * (alpha - b * f_start) / gain;
        let fa = force(xa);
        let mut ga = residual(xa, fa);
        if !ga.is_finite() {
            // Propagated so that `step` reports the non-finite state instead of hiding it.
            return Held { force: f64::NAN, velocity: f64::NAN, jump: false };
        }
        let noise = |x: f64, f: f64| {
            RESIDUAL_TOLERANCE * (v0.abs() + x.abs() + dt * (alpha.abs() + b * f.abs()))
        };
        if ga.abs() <= noise(xa, fa) {
            return Held { force: fa, velocity: xa, jump: false };
        }
        let mut xb = xa - ga / gain;
        let mut fb = force(xb);
        let mut gb = residual(xb, fb);
        if !gb.is_finite() {
            return Held { force: f64::NAN, velocity: f64::NAN, jump: false };
        }
        // Bracket [lo, hi] with residual(lo) < 0 < residual(hi) once known (the residual
        // increases with v1 for dissipative friction).
        // (v1, residual, force) at the bracket ends.
        let mut lo = (f64::NEG_INFINITY, 0.0, 0.0);
        let mut hi = (f64::INFINITY, 0.0, 0.0);
        let update =
            |x: f64, g: f64, f: f64, lo: &mut (f64, f64, f64), hi: &mut (f64, f64, f64)| {
                if g < 0.0 && x > lo.0 {
                    *lo = (x, g, f);
                } else if g > 0.0 && x < hi.0 {
                    *hi = (x, g, f);
                }
            };
        update(xa, ga, fa, &mut lo, &mut hi);
        update(xb, gb, fb, &mut lo, &mut hi);
        for _ in 0..MAX_ITERATIONS {
            let bracketed = lo.0.is_finite() && hi.0.is_finite();
            if gb.abs() <= noise(xb, fb) {
                return Held { force: fb, velocity: xb, jump: false };
            }
            let collapsed = bracketed && hi.0 - lo.0 <= tol;
            if collapsed || (xb - xa).abs() <= tol {
                // A residual that stays large on both sides of a vanishing bracket is a jump of
                // the held force: keep v1 at the jump and take the force that satisfies the
                // balance. If the friction force itself jumps there (Coulomb, Karnopp) this is
                // the set-valued resolution and the arm sticks (`jump`, re-solved implicitly).
                // If only the model's state update jumps (a filtered map: the force is a
                // continuous state) the arm merely reverses within the sub-step: no sticking.
                if bracketed && lo.1.abs().min(hi.1.abs()) > JUMP_RESIDUAL * tol {
                    let v1 = if collapsed { 0.5 * (lo.0 + hi.0) } else { xb };
                    let side = |x: f64| {
                        let v_bar = (1.0 - blend) * v0 + blend * x;
                        self.friction.force_with_applied(v_bar, z0, applied)
                    };
                    let instant = (side(hi.0) - side(lo.0)).abs();
                    let jump = instant > 0.5 * (hi.2 - lo.2).abs();
                    return Held { force: (alpha - (v1 - v0) / dt) / b, velocity: v1, jump };
                }
                return Held { force: fb, velocity: xb, jump: false };
            }
            let denom = gb - ga;
            let mut xn = if denom == 0.0 { f64::NAN } else { xb - gb * (xb - xa) / denom };
            if bracketed && !(xn > lo.0 && xn < hi.0) {
                xn = 0.5 * (lo.0 + hi.0);
            } else if !xn.is_finite() {
                // Unbracketed and degenerate: a plain fixed-point step.
                xn = xb - gb;
            }
            let fnew = force(xn);
            let gn = residual(xn, fnew);
            update(xn, gn, fnew, &mut lo, &mut hi);
            xa = xb;
            ga = gb;
            xb = xn;
            fb = fnew;
            gb = gn;
            if !gb.is_finite() {
                return Held { force: f64::NAN, velocity: f64::NAN, jump: false };
            }
        }
        Held { force: fb, velocity: xb, jump: false }
    }
}

/// Result of the held-force solve.
#[derive(Debug, Clone, Copy)]
struct Held {
    /// The friction torque `F̄` held over the sub-step.
    force: f64,
    /// The predicted end velocity `v₁`.
    velocity: f64,
    /// The solution sits on a jump of a discontinuous map (set-valued resolution).
    jump: bool,
}

/// Implicit weight `ϑ = ½ + ½ κ²/(1+κ²)` for the loop stiffness `κ` per sub-step.
#[inline]
fn weight(kappa: f64) -> f64 {
    let k2 = kappa * kappa;
    if k2.is_finite() { 0.5 + 0.5 * k2 / (1.0 + k2) } else { 1.0 }
}
