//! Sampled-data simulation: one zero-order-hold sample at a time, stable for stiff friction.
//!
//! # The scheme
//!
//! Each sample of period `h` is split into `n` sub-steps of length `Δ = h/n`; the input `u` is
//! held over the whole sample and no sub-step crosses a sample boundary. A sub-step over which
//! the friction is smooth and non-stiff is explicit RK4 on the full ODE (next section); any
//! other sub-step is an implicit–explicit splitting:
//!
//! 1. **Held friction torque, implicit.** The arm's acceleration is affine in the arm torque,
//!    `φ̈ = α + b τ` with `b = (M⁻¹)₂₂ = Jp / det M(θ) > 0` (evaluated at the sub-step start).
//!    The friction torque `F̄` held over the sub-step solves the scalar equation
//!    `v₁ = v₀ + Δ (α + b (u − F̄))` with `v̄ = (1−ϑ) v₀ + ϑ v₁` and, for a dynamic model,
//!    `F̄ = (1/Δ)∫₀^Δ F(v̄, z(t)) dt`, the mean force along the state's exact solution `z(t)`
//!    with `v̄` held ([`FrictionModel::advance_with_mean_force`]; a static law gives
//!    `F̄ = F(v̄)`). It is solved by a safeguarded secant method. For a discontinuous static
//!    map the equation may have no root; the solution is then set-valued (`v̄` sits at the
//!    discontinuity and `F̄` is whatever keeps it there), which gives true sticking of
//!    Coulomb friction. When only the state update jumps with `sgn(v̄)` (a filtered map,
//!    whose force is a continuous state) the same balance is used for one sub-step but the
//!    arm is not held: it reverses.
//!
//!    Why the mean and not the force at one instant: a stiff bristle relaxes to its steady
//!    state within the sub-step, so at any instant after that `ż = 0` and the damping term
//!    `σ1 ż` vanishes, while along the true solution `ż` follows `d z_ss(v(t))/dt ≠ 0` as the
//!    velocity changes (through the Stribeck region, into sticking). The mean keeps it as
//!    `σ1 (z(Δ) − z(0))/Δ`. Evaluating the force at `z(ϑΔ)` instead (an earlier version)
//!    left an error of ≈ 5e-4 on `J` for LuGre `σ0 = 1e5` that did not shrink from 1 to 16
//!    sub-steps per 1 ms sample; with the mean, one sub-step gives 3e-5 … 7e-5.
//! 2. **Mechanics, explicit.** Classical RK4 on `(θ, θ̇, φ, φ̇)` with `τ = u − F̄` held.
//! 3. **Bristle, exact.** `z₁ = advance(v̄, z₀, Δ)` with `v̄` from the RK4 end velocity.
//!
//! The blend `ϑ = ½ + ½ κ²/(1 + κ²)` uses the loop stiffness per sub-step
//! `κ = Δ b ∂F/∂v` (a finite-difference probe). For mild friction `κ = O(Δ)`, so `ϑ = ½ + O(Δ²)`
//! and the scheme is the (second-order) midpoint rule; for stiff friction (`σ0 Δ² b ≫ 1`
//! while sticking, or a Coulomb jump) `ϑ → 1` and it becomes implicit Euler, which is
//! L-stable: the bristle spring's fast oscillation is damped out instead of ringing, for any
//! `σ0` (tested with `σ0 = 1e6` at `h = 10 ms`). Frictionless, the splitting is RK4 (order 4);
//! with friction it is of order 2 (verified by a convergence test).
//!
//! # Explicit sub-steps for non-stiff friction
//!
//! When the friction is smooth and non-stiff over a sub-step, the splitting above is replaced
//! by classical RK4 on the full ODE `(θ, θ̇, φ, φ̇, z)` ([`FrictionModel::force_and_rate`]
//! at every stage): fourth order, one friction evaluation per stage (one Stribeck curve for
//! LuGre), no solve. The criterion, checked per sub-step:
//!
//! - the friction loop's Jacobian `[[−b ∂F/∂v, −b ∂F/∂z], [∂ż/∂v, ∂ż/∂z]]` at the sub-step's
//!   start and end (in closed form where the model gives it, [`FrictionModel::linearise`]:
//!   LuGre, asymmetric LuGre, Dahl; one-sided differences otherwise) has an eigenvalue bound
//!   `ρ` with `Δ ρ ≤ 0.5`
//!   (for Dahl this bounds the bristle relaxation rate `σ0|v|/fc`, the bristle spring
//!   `√(b σ0)` and the viscous rate `b fv`; at `Δ ρ = 0.5` RK4 is far inside its stability
//!   region and matches the fastest mode to `3e-4` per step);
//! - the arm velocity is not (nearly) zero at the start and keeps its sign at every stage and
//!   at the end: every model's non-smoothness — `sgn(v)`, `|v|`, Coulomb jumps, the
//!   filtered map's jumping state law — sits at `v = 0`, so reversals and sticking stay on
//!   the implicit path;
//! - the force does not depend on the applied torque at the start (Karnopp's stick band; a
//!   dynamic model ignores it by the trait's contract, so it is not evaluated);
//! - the result is finite.
//!
//! Otherwise the sub-step is (re)done implicitly from its start. The end probe is carried to
//! the next sub-step. To keep the test cheap on stiff plants: the state's own relaxation
//! `Δ |∂ż/∂z| ≤ 0.5` is checked first (2 of the difference probe's 3 evaluations, or the
//! closed form's one); a sub-step found stiff at its start keeps the rest of its sample
//! implicit without probing again; and a plant whose
//! friction fails the test at every state [`Furuta::new`] surveys (with the smallest `b`)
//! never probes at that sub-step. The implicit path's held force of a dynamic model is
//! [`FrictionModel::advance_with_mean_force`] (closed forms for LuGre, Dahl and the filtered
//! map, one Stribeck curve per evaluation; by its contract only static stick/slip laws use
//! the applied torque). In all sub-steps the four RK4 stages share one `sin_cos`: the stage
//! angles differ from the start by `Δθ̇/2` or `Δθ̇`, handled by the angle-addition formulas
//! with short Taylor polynomials (exact to rounding).
//!
//! [`Furuta::new`] picks the default sub-step from the same test: if it passes at
//! [`crate::NONSTIFF_MAX_SUBSTEP`] = 1 ms for probed states (arm speeds `10⁻³…10` rad/s
//! either way, bristle at rest and at its steady states, and across `v = 0`, with the
//! largest `b`), one sub-step per 1 ms sample; otherwise [`crate::DEFAULT_MAX_SUBSTEP`].
//!
//! For the Karnopp model the "applied" torque passed to
//! [`FrictionModel::force_with_applied`] is `(α + v₀/Δ)/b` with `α` evaluated at `τ = u`: the
//! friction torque that would bring the arm to rest at the end of the sub-step (motor torque,
//! the pendulum's reaction and the Coriolis terms as seen by the arm joint, plus the arm's
//! momentum). Inside the stick band Karnopp returns it clamped to the break-away torque, so a
//! sticking arm stops within one sub-step instead of creeping at the band velocity.

use friction_models::FrictionModel;

use crate::error::{DynamicsError, Result};
use crate::model::{AccelTerms, Furuta};
use crate::state::FurutaState;

/// A plant simulated one sample at a time with the input held (zero-order hold).
///
/// [`Furuta`] implements it; a user's plant (here a mass with viscous friction, advanced
/// exactly) implements it in a few lines, and code generic over `SampledPlant` runs it:
///
/// ```
/// use furuta_dynamics::{DynamicsError, SampledPlant};
///
/// /// `m v̇ = u − b v`, state `(x, v)`.
/// struct Cart {
///     mass: f64,
///     damping: f64,
/// }
///
/// impl SampledPlant for Cart {
///     type State = (f64, f64);
///     fn step_sample(&self, state: &mut (f64, f64), input: f64, h: f64) -> Result<(), DynamicsError> {
///         if !(h.is_finite() && h > 0.0) || !input.is_finite() {
///             return Err(DynamicsError::InvalidStep { h, substeps: 1 });
///         }
///         let a = self.damping / self.mass;
///         let v_ss = input / self.damping;
///         let decay = (-a * h).exp();
///         let (x, v) = *state;
///         *state = (x + v_ss * h + (v - v_ss) * (1.0 - decay) / a, v_ss + (v - v_ss) * decay);
///         Ok(())
///     }
/// }
///
/// fn run<P: SampledPlant>(plant: &P, state: &mut P::State, u: f64, n: usize) -> Result<(), DynamicsError> {
///     (0..n).try_for_each(|_| plant.step_sample(state, u, 1e-3))
/// }
///
/// let cart = Cart { mass: 2.0, damping: 0.5 };
/// let mut state = (0.0, 0.0);
/// run(&cart, &mut state, 1.0, 100_000)?; // 100 s, 25 time constants
/// assert!((state.1 - 2.0).abs() < 1e-9); // v → u/b
/// assert!(cart.step_sample(&mut state, 1.0, -1.0).is_err());
/// # Ok::<(), DynamicsError>(())
/// ```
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
/// Probe increment of the friction state, relative to `1 + |z|` (every model of
/// `friction-models` is affine in its state, so the difference is exact up to rounding).
const STATE_PROBE: f64 = 1e-6;
/// Largest `Δ ρ` (sub-step times the friction loop's spectral-radius bound) for which a
/// sub-step is taken explicitly: far inside RK4's stability region (|Δλ| < 2.78 on the real
/// axis, 2.83 on the imaginary one), where RK4's amplification matches `e^{Δλ}` to
/// `(Δρ)⁵/120 ≈ 3e-4` relative on the fastest mode (slower modes much better).
const FAST_STIFFNESS: f64 = 0.5;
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
        // What is known of the friction at the current state (carried between sub-steps).
        let mut carried = Probe::Unknown;
        for k in 0..substeps {
            carried = self.substep(&mut x, u, dt, carried);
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

    /// One sub-step of length `dt`: explicit when the friction is non-stiff and smooth over
    /// it, implicit otherwise (see the module docs). `carried` is what the previous sub-step
    /// of the sample learnt about the friction at `x`; returns the same for the new `x`.
    #[inline]
    fn substep(&self, x: &mut FurutaState, u: f64, dt: f64, carried: Probe) -> Probe {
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

        let mut learnt = Probe::Unknown;
        // At rest (or nearly) every model's non-smoothness at v = 0 is in reach: implicit.
        // A plant whose friction is stiff at every surveyed state does not probe.
        if v0.abs() > STIFFNESS_PROBE * (1.0 + v0.abs())
            && dt * self.stiffness_floor <= FAST_STIFFNESS
            && !matches!(carried, Probe::Stiff)
        {
            let at0 = match carried {
                Probe::Known(at0) => Some(at0),
                _ => local_if_soft(&self.friction, v0, z0, dt),
            };
            if let Some(at0) = at0.filter(|l| dt * l.stiffness(b) <= FAST_STIFFNESS) {
                // A force that depends on the applied torque (Karnopp's stick band) is a
                // set-valued law: implicit. Dynamic models ignore it by the trait's contract
                // (`at0.force` is their force at `(v0, z0)`), so they skip the evaluation.
                if self.friction.is_dynamic()
                    || self.friction.force_with_applied(v0, z0, applied) == at0.force
                {
                    if let Some((next, at1)) = self.explicit_substep(x, u, dt, s, c, &start, &at0) {
                        *x = next;
                        return Probe::Known(at1);
                    }
                }
            } else {
                learnt = Probe::Stiff;
            }
        }
        self.implicit_substep(x, u, dt, s, c, &start, alpha, applied);
        learnt
    }

    /// Classical RK4 on the full ODE `(θ, θ̇, φ, φ̇, z)` (force and state derivative of the
    /// friction model at every stage). `None` if the arm velocity reaches or crosses zero at a
    /// stage or at the end, if the friction is stiff at the end (the stiffness grows with
    /// `|v|` in the bristle models), or if the result is not finite: the caller then takes
    /// the implicit sub-step instead.
    #[allow(clippy::too_many_arguments, clippy::similar_names)]
    #[inline]
    fn explicit_substep(
        &self,
        x: &FurutaState,
        u: f64,
        dt: f64,
        s: f64,
        c: f64,
        start: &AccelTerms,
        at0: &Local,
    ) -> Option<(FurutaState, Local)> {
        let fr = &self.friction;
        let (t0, td0, p0, v0, z0) = (x.theta, x.theta_dot, x.phi, x.phi_dot, x.friction_state);
        let h2 = 0.5 * dt;
        let (a1t, a1p) = start.accelerations(u - at0.force);
        let g1 = at0.rate;

        let (td2, v2, z2) = (td0 + h2 * a1t, v0 + h2 * a1p, z0 + h2 * g1);
        let (s2, c2) = rotate(s, c, h2 * td0);
        let (f2, g2) = fr.force_and_rate(v2, z2);
        let (a2t, a2p) = self.accel_terms(s2, c2, td2, v2).accelerations(u - f2);

        let (td3, v3, z3) = (td0 + h2 * a2t, v0 + h2 * a2p, z0 + h2 * g2);
        let (s3, c3) = rotate(s, c, h2 * td2);
        let (f3, g3) = fr.force_and_rate(v3, z3);
        let (a3t, a3p) = self.accel_terms(s3, c3, td3, v3).accelerations(u - f3);

        let (td4, v4, z4) = (td0 + dt * a3t, v0 + dt * a3p, z0 + dt * g3);
        let (s4, c4) = rotate(s, c, dt * td3);
        let (f4, g4) = fr.force_and_rate(v4, z4);
        let (a4t, a4p) = self.accel_terms(s4, c4, td4, v4).accelerations(u - f4);

        let w = dt / 6.0;
        let next = FurutaState {
            theta: t0 + w * (td0 + 2.0 * td2 + 2.0 * td3 + td4),
            theta_dot: td0 + w * (a1t + 2.0 * a2t + 2.0 * a3t + a4t),
            phi: p0 + w * (v0 + 2.0 * v2 + 2.0 * v3 + v4),
            phi_dot: v0 + w * (a1p + 2.0 * a2p + 2.0 * a3p + a4p),
            friction_state: z0 + w * (g1 + 2.0 * g2 + 2.0 * g3 + g4),
        };
        let v1 = next.phi_dot;
        if !(v0 * v2 > 0.0 && v0 * v3 > 0.0 && v0 * v4 > 0.0 && v0 * v1 > 0.0) {
            return None;
        }
        let at1 = local_if_soft(&self.friction, v1, next.friction_state, dt)?;
        // `b` of the start: it changes by O(Δ θ̇) relative over a sub-step.
        let b = start.phi_per_torque;
        (dt * at1.stiffness(b) <= FAST_STIFFNESS && next.is_finite()).then_some((next, at1))
    }

    /// The implicit–explicit splitting sub-step of the module docs; `s`, `c`, `start`,
    /// `alpha` (the arm acceleration with `τ = u`) and `applied` are evaluated at `x`.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn implicit_substep(
        &self,
        x: &mut FurutaState,
        u: f64,
        dt: f64,
        s: f64,
        c: f64,
        start: &AccelTerms,
        alpha: f64,
        applied: f64,
    ) {
        let v0 = x.phi_dot;
        let z0 = x.friction_state;
        let b = start.phi_per_torque;
        let fr = &self.friction;
        let (solved, blend) = held_friction_settled(fr, v0, z0, dt, alpha, b, applied);
        let held = solved.force;

        // RK4 on the mechanical state with τ = u − F̄ held; the first stage reuses `start`.
        let tau = u - held;
        let (t0, p0, td0, pd0) = (x.theta, x.phi, x.theta_dot, x.phi_dot);
        let (a1t, a1p) = start.accelerations(tau);
        let (k1t, k1p, k1td, k1pd) = (td0, pd0, a1t, a1p);
        let h2 = 0.5 * dt;
        let (a2t, a2p) = self.accel_near(s, c, h2 * k1t, td0 + h2 * k1td, pd0 + h2 * k1pd, tau);
        let (k2t, k2p, k2td, k2pd) = (td0 + h2 * k1td, pd0 + h2 * k1pd, a2t, a2p);
        let (a3t, a3p) = self.accel_near(s, c, h2 * k2t, td0 + h2 * k2td, pd0 + h2 * k2pd, tau);
        let (k3t, k3p, k3td, k3pd) = (td0 + h2 * k2td, pd0 + h2 * k2pd, a3t, a3p);
        let (a4t, a4p) = self.accel_near(s, c, dt * k3t, td0 + dt * k3td, pd0 + dt * k3pd, tau);
        let (k4t, k4p, k4td, k4pd) = (td0 + dt * k3td, pd0 + dt * k3pd, a4t, a4p);
        let w = dt / 6.0;
        x.theta = t0 + w * (k1t + 2.0 * k2t + 2.0 * k3t + k4t);
        x.phi = p0 + w * (k1p + 2.0 * k2p + 2.0 * k3p + k4p);
        x.theta_dot = td0 + w * (k1td + 2.0 * k2td + 2.0 * k3td + k4td);
        x.phi_dot = pd0 + w * (k1pd + 2.0 * k2pd + 2.0 * k3pd + k4pd);

        let v_bar = (1.0 - blend) * v0 + blend * x.phi_dot;
        x.friction_state = self.friction.advance(v_bar, z0, dt);
    }

    /// Accelerations at the angle `θ0 + d` given `(sin θ0, cos θ0)`.
    #[inline]
    fn accel_near(
        &self,
        s: f64,
        c: f64,
        d: f64,
        theta_dot: f64,
        phi_dot: f64,
        tau: f64,
    ) -> (f64, f64) {
        let (s, c) = rotate(s, c, d);
        self.accel_terms(s, c, theta_dot, phi_dot).accelerations(tau)
    }
}

/// The friction force held over a sub-step of length `dt` with `v` held from `z0`: for a
/// dynamic model the mean of the force along the state's exact solution,
/// [`FrictionModel::advance_with_mean_force`] (by the
/// [`FrictionModel::force_with_applied`] contract dynamic models ignore `applied`); for a
/// static law `force_with_applied(v, z0, applied)`.
#[inline]
pub(crate) fn held_force<F: FrictionModel>(fr: &F, v: f64, z0: f64, dt: f64, applied: f64) -> f64 {
    if fr.is_dynamic() {
        fr.advance_with_mean_force(v, z0, dt).1
    } else {
        fr.force_with_applied(v, z0, applied)
    }
}

/// The held friction force of one sub-step, the pendulum's arm and the single axis alike:
/// [`probe`] the stiffness at the start velocity and solve ([`held_friction`]). The probe sees
/// the stiffness at the start velocity only; a sub-step whose velocity reaches or crosses zero
/// may end in sticking (a jump of a static map, or the stiff bristle spring), so it is re-solved
/// with the weight of the stiffness met there, and sticking is damped instead of ringing (such
/// sub-steps are rare events). Returns the solution and the implicit weight it used.
#[inline]
pub(crate) fn held_friction_settled<F: FrictionModel>(
    fr: &F,
    v0: f64,
    z0: f64,
    dt: f64,
    alpha: f64,
    b: f64,
    applied: f64,
) -> (Held, f64) {
    let (mut blend, slope, f_start) = probe(fr, v0, z0, dt, b, applied);
    let mut solved = held_friction(fr, v0, z0, dt, alpha, b, applied, blend, slope, f_start);
    let (met, met_slope) = if solved.jump {
        (1.0, f64::INFINITY)
    } else if solved.velocity * v0 <= 0.0 {
        let (w, s, _) = probe(fr, solved.velocity, z0, dt, b, applied);
        (w, s)
    } else {
        (blend, slope)
    };
    if met > blend + 0.05 {
        blend = met;
        solved = held_friction(fr, v0, z0, dt, alpha, b, applied, blend, met_slope, f_start);
    }
    (solved, blend)
}

/// The slope `∂F/∂v` over a sub-step (one-sided difference, which also sees a jump at
/// `v = 0` from `v0 ∈ [−ε, 0]`) and the implicit weight `ϑ = ½ + ½ κ²/(1+κ²)`,
/// `κ = Δ b ∂F/∂v` (see the module docs).
#[inline]
pub(crate) fn probe<F: FrictionModel>(
    fr: &F,
    v0: f64,
    z0: f64,
    dt: f64,
    b: f64,
    applied: f64,
) -> (f64, f64, f64) {
    let eps = STIFFNESS_PROBE * (1.0 + v0.abs());
    let f = |v: f64| held_force(fr, v, z0, dt, applied);
    let at_v0 = f(v0);
    // Kept for the slope beside the origin below (the same force, not evaluated twice).
    let at_eps = f(v0 + eps);
    let mut slope = (at_eps - at_v0) / eps;
    if v0 <= 0.0 && v0 + eps > 0.0 {
        // The probe straddles v = 0. A jump of the force itself (Coulomb, Karnopp) is
        // sticking, handled as infinite stiffness. A jump of the state update only (a
        // filtered map) is no stiffness: take the slope beside the origin instead.
        let instant =
            fr.force_with_applied(v0 + eps, z0, applied) - fr.force_with_applied(v0, z0, applied);
        if instant.abs() <= 0.5 * (slope * eps).abs() {
            slope = (f(v0 + 2.0 * eps) - at_eps) / eps;
        }
    }
    (weight(dt * b * slope), slope, at_v0)
}

/// Solves the held-force equation of the module docs by a bracketed secant method.
#[allow(clippy::too_many_arguments)]
#[inline]
pub(crate) fn held_friction<F: FrictionModel>(
    fr: &F,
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
        held_force(fr, v_bar, z0, dt, applied)
    };
    let residual = |v1: f64, f: f64| v1 - v0 - dt * (alpha - b * f);
    let tol = 1e-13 * (1e-3 + v0.abs() + dt * alpha.abs());

    // `f_start` is the probe's force at `v0` over the full sub-step: only a first guess.
    // Newton-like start with the probed slope dF̄/dv₁ ≈ ϑ ∂F/∂v (clamped: a falling
    // Stribeck branch or a jump gives no useful linear model).
    let gain = 1.0 + dt * b * blend * if slope.is_finite() { slope.clamp(0.0, 1e12) } else { 0.0 };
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
    let update = |x: f64, g: f64, f: f64, lo: &mut (f64, f64, f64), hi: &mut (f64, f64, f64)| {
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
                let v1 = if collapsed { f64::midpoint(lo.0, hi.0) } else { xb };
                let side = |x: f64| {
                    let v_bar = (1.0 - blend) * v0 + blend * x;
                    fr.force_with_applied(v_bar, z0, applied)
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
            xn = f64::midpoint(lo.0, hi.0);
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

/// Result of the held-force solve.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Held {
    /// The friction torque `F̄` held over the sub-step.
    pub(crate) force: f64,
    /// The predicted end velocity `v₁`.
    pub(crate) velocity: f64,
    /// The solution sits on a jump of a discontinuous map (set-valued resolution).
    pub(crate) jump: bool,
}

/// What a sub-step passes on about the friction at its end state.
#[derive(Debug, Clone, Copy)]
enum Probe {
    /// Nothing.
    Unknown,
    /// The linearisation there.
    Known(Local),
    /// The friction was stiff at this sub-step's start: the rest of the sample is taken
    /// implicitly without probing again (stiffness changes little within a sample; the next
    /// sample probes afresh). This keeps the probe's cost off stiff plants.
    Stiff,
}

/// The friction law linearised at one `(v, z)`: `F`, `ż = G` and their partial derivatives.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Local {
    force: f64,
    rate: f64,
    dfdv: f64,
    dfdz: f64,
    dgdv: f64,
    dgdz: f64,
}

impl Local {
    /// Bound `ρ ≥ |λ|` on the eigenvalues of the friction loop
    /// `d(v, z)/dt ≈ [[−b ∂F/∂v, −b ∂F/∂z], [∂G/∂v, ∂G/∂z]] (v, z)`, with `b` the arm's
    /// acceleration per torque: `ρ = |T|/2 + √|T²/4 − D|` (trace `T`, determinant `D`).
    /// NaN for a non-finite probe, which fails every `≤` test.
    #[inline]
    fn stiffness(&self, b: f64) -> f64 {
        let a11 = -b * self.dfdv;
        let a12 = -b * self.dfdz;
        let half_trace = f64::midpoint(a11, self.dgdz);
        let det = a11 * self.dgdz - a12 * self.dgdv;
        half_trace.abs() + (half_trace * half_trace - det).abs().sqrt()
    }
}

/// The friction force, state derivative and their Jacobian at `(v, z)`: in closed form if the
/// model gives it ([`FrictionModel::linearise`]: one Stribeck curve for LuGre), otherwise by
/// one-sided differences (the velocity probe points away from `v = 0`, so it stays on `v`'s
/// side of the sign-dependent laws).
#[inline]
fn local<F: FrictionModel>(fr: &F, v: f64, z: f64) -> Local {
    match fr.linearise(v, z) {
        ((force, rate), Some(jacobian)) => closed_form(force, rate, jacobian),
        ((force, rate), None) => {
            let (zp, force_zp, rate_zp) = state_probe(fr, v, z);
            local_rest(fr, v, z, force, rate, zp, force_zp, rate_zp)
        }
    }
}

/// [`local`], or `None` without the remaining evaluations when the state's own relaxation
/// `|∂G/∂z|` already fails the explicit test (`Δ |∂G/∂z| > 0.5`; a diagonal entry is not a
/// bound on the eigenvalues, so this is a cheap sufficient condition for stiffness only in
/// practice: it sends such sub-steps to the implicit path, which is always valid).
#[inline]
fn local_if_soft<F: FrictionModel>(fr: &F, v: f64, z: f64, dt: f64) -> Option<Local> {
    match fr.linearise(v, z) {
        ((force, rate), Some(jacobian)) => (dt * jacobian[1][1].abs() <= FAST_STIFFNESS)
            .then(|| closed_form(force, rate, jacobian)),
        ((force, rate), None) => {
            let (zp, force_zp, rate_zp) = state_probe(fr, v, z);
            let dgdz = (rate_zp - rate) / (zp - z);
            (dt * dgdz.abs() <= FAST_STIFFNESS)
                .then(|| local_rest(fr, v, z, force, rate, zp, force_zp, rate_zp))
        }
    }
}

#[inline]
fn closed_form(force: f64, rate: f64, [[dfdv, dfdz], [dgdv, dgdz]]: [[f64; 2]; 2]) -> Local {
    Local { force, rate, dfdv, dfdz, dgdv, dgdz }
}

/// The probed state `zp` and `(F, G)` there.
#[inline]
fn state_probe<F: FrictionModel>(fr: &F, v: f64, z: f64) -> (f64, f64, f64) {
    let zp = z + STATE_PROBE * (1.0 + z.abs());
    let (force_zp, rate_zp) = fr.force_and_rate(v, zp);
    (zp, force_zp, rate_zp)
}

/// The differences of [`local`] given `(F, G)` at `(v, z)` and at the state probe.
#[allow(clippy::too_many_arguments)]
#[inline]
fn local_rest<F: FrictionModel>(
    fr: &F,
    v: f64,
    z: f64,
    force: f64,
    rate: f64,
    zp: f64,
    force_zp: f64,
    rate_zp: f64,
) -> Local {
    let vp = v + (STIFFNESS_PROBE * (1.0 + v.abs())).copysign(v);
    let per_dv = 1.0 / (vp - v);
    let (force_vp, rate_vp) = fr.force_and_rate(vp, z);
    Local {
        force,
        rate,
        dfdv: (force_vp - force) * per_dv,
        dfdz: (force_zp - force) / (zp - z),
        dgdv: (rate_vp - rate) * per_dv,
        dgdz: (rate_zp - rate) / (zp - z),
    }
}

impl<F: FrictionModel> Furuta<F> {
    /// A pendulum with arm friction `friction` and no pendulum-joint damping.
    ///
    /// The default largest sub-step ([`Furuta::max_substep`]) is [`NONSTIFF_MAX_SUBSTEP`](crate::NONSTIFF_MAX_SUBSTEP) if
    /// the friction is smooth and non-stiff at that sub-step (probed here, see the
    /// [module docs](self)), [`DEFAULT_MAX_SUBSTEP`](crate::DEFAULT_MAX_SUBSTEP) otherwise.
    pub fn new(params: crate::params::FurutaParams, friction: F) -> Self {
        let survey = survey(&params, &friction);
        Self {
            params,
            friction,
            pendulum_damping: 0.0,
            max_substep: survey.max_substep,
            stiffness_floor: survey.stiffness_floor,
        }
    }
}

/// What [`Furuta::new`] learns about the friction model once (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct FrictionSurvey {
    /// The default largest sub-step: [`crate::NONSTIFF_MAX_SUBSTEP`] or
    /// [`crate::DEFAULT_MAX_SUBSTEP`].
    pub max_substep: f64,
    /// The smallest stiffness bound `ρ` over the probed states, with the smallest `b` over all
    /// pendulum angles. Sub-steps with `Δ · floor > 0.5` do not probe for the explicit path.
    pub stiffness_floor: f64,
}

/// Probes the friction model: the explicit sub-step's stiffness test at
/// [`crate::NONSTIFF_MAX_SUBSTEP`] with the largest `b` over all pendulum angles, at arm
/// velocities `±10⁻³ … ±10` rad/s with the state at `0` and at the model's steady states
/// `±steady_state(v)`, and by a centred difference across `v = 0` (`±10⁻⁹` rad/s, which sees
/// the jump of a Coulomb force or of a filtered map's state law).
pub(crate) fn survey<F: FrictionModel>(
    params: &crate::params::FurutaParams,
    friction: &F,
) -> FrictionSurvey {
    let (jp, ja, gamma) = (params.jp(), params.ja(), params.gamma());
    // b = Jp / det M(θ), det M = Jp (Ja + Jp s²) − γ² c²: largest at s = 0, smallest at c = 0.
    let b_max = jp / (jp * ja - gamma * gamma);
    let b_min = 1.0 / (ja + jp);
    let dt = crate::model::NONSTIFF_MAX_SUBSTEP;
    let passes = |l: &Local| dt * l.stiffness(b_max) <= FAST_STIFFNESS;
    let delta = 1e-9;
    let across = |f: &dyn Fn(f64) -> f64| (f(delta) - f(-delta)) / (2.0 * delta);
    let across_zero = Local {
        dfdv: across(&|v| friction.force(v, 0.0)),
        dgdv: across(&|v| friction.state_derivative(v, 0.0)),
        ..local(friction, delta, 0.0)
    };
    let mut smooth = passes(&across_zero);
    let mut floor = f64::INFINITY;
    for magnitude in [1e-3, 1e-2, 1e-1, 1.0, 10.0] {
        for v in [magnitude, -magnitude] {
            let zs = friction.steady_state(v);
            for z in [0.0, zs, -zs] {
                let l = local(friction, v, z);
                smooth &= passes(&l);
                // `min` would drop a NaN; a NaN probe gives no floor (0: always probe).
                let rho = l.stiffness(b_min);
                floor = if rho < floor {
                    rho
                } else if rho.is_nan() {
                    0.0
                } else {
                    floor
                };
            }
        }
    }
    FrictionSurvey {
        max_substep: if smooth { dt } else { crate::model::DEFAULT_MAX_SUBSTEP },
        stiffness_floor: floor,
    }
}

/// `(sin(θ0 + d), cos(θ0 + d))` from `(sin θ0, cos θ0)`: the angle-addition formulas with
/// Taylor polynomials of `sin d` (to `d⁹`) and `cos d` (to `d¹⁰`) for `|d| ≤ 0.1`, whose
/// truncation (`< 3e-18` relative) is below rounding; `sin_cos` beyond. An RK4 stage moves
/// the pendulum by `d = Δ θ̇ / 2` or `Δ θ̇`, far below 0.1 rad at the sub-steps used, so one
/// `sin_cos` per sub-step serves all four stages.
#[inline]
fn rotate(s: f64, c: f64, d: f64) -> (f64, f64) {
    // Taylor coefficients as products, not divisions (a division by a constant is not
    // folded into a multiplication, and these sit on the stages' dependency chain); the
    // coefficients' rounding is far below the result's.
    const S: [f64; 4] = [-1.0 / 6.0, 1.0 / 120.0, -1.0 / 5040.0, 1.0 / 362_880.0];
    const C: [f64; 5] = [-0.5, 1.0 / 24.0, -1.0 / 720.0, 1.0 / 40_320.0, -1.0 / 3_628_800.0];
    let (sd, cd) = if d.abs() <= 0.1 {
        // Estrin's scheme: shorter dependency chains than Horner's.
        let d2 = d * d;
        let d4 = d2 * d2;
        let sin_tail = (S[0] + d2 * S[1]) + d4 * (S[2] + d2 * S[3]);
        let cos_tail = (C[0] + d2 * C[1]) + d4 * ((C[2] + d2 * C[3]) + d4 * C[4]);
        (d + d * d2 * sin_tail, 1.0 + d2 * cos_tail)
    } else {
        d.sin_cos()
    };
    (s * cd + c * sd, c * cd - s * sd)
}

/// Implicit weight `ϑ = ½ + ½ κ²/(1+κ²)` for the loop stiffness `κ` per sub-step.
#[inline]
fn weight(kappa: f64) -> f64 {
    let k2 = kappa * kappa;
    if k2.is_finite() { 0.5 + 0.5 * k2 / (1.0 + k2) } else { 1.0 }
}

#[cfg(test)]
mod tests {
    use super::rotate;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        /// The angle addition agrees with `sin_cos` of the sum to a few ulps.
        #[test]
        fn rotate_matches_sin_cos(theta in -7.0f64..7.0, d in -0.3f64..0.3) {
            let (s, c) = theta.sin_cos();
            let (rs, rc) = rotate(s, c, d);
            let (es, ec) = (theta + d).sin_cos();
            // The sum θ + d itself is rounded: allow its ulp on top of a few of the result's.
            let tol = 4.0 * f64::EPSILON * (1.0 + theta.abs());
            prop_assert!((rs - es).abs() <= tol, "{rs} vs {es}");
            prop_assert!((rc - ec).abs() <= tol, "{rc} vs {ec}");
        }
    }
}
