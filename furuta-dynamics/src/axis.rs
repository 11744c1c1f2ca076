//! A single rotary or linear axis with friction, `J a = u − F(v, z)`: a DC motor with its
//! load, a belt or screw drive, a linear stage (issue 27: a user's own rig beside the
//! pendulum).
//!
//! `J` is the inertia (kg·m², rotary, `u` a torque in N·m) or the mass (kg, linear, `u` a
//! force in N); the state is the position `x`, the velocity `v = ẋ` and the friction model's
//! internal state `z` (a bristle deflection, a filtered force). Any
//! [`FrictionModel`] of `friction-models` (Coulomb, viscous, Stribeck, Karnopp, Dahl, LuGre,
//! ...) is the axis friction.
//!
//! Why here and not in a crate of its own: this crate holds the [`SampledPlant`] trait the
//! closed loops are generic over, the [`crate::Actuator`], the seeded sensor machinery and
//! the stiff-friction scheme the axis shares with the pendulum (one held-force solver for
//! both); a separate crate would have to depend on all of it or copy it.
//!
//! # The scheme
//!
//! [`Axis::step`] uses the pendulum's implicit–explicit splitting ([`crate::sim`]) on the
//! axis's mechanics: each sample of period `h` is split into `n` sub-steps `Δ = h/n`; in
//! each, the friction force `F̄` held over the sub-step solves `v₁ = v₀ + Δ (u − F̄)/J` with
//! `F̄` the model's mean force at the blended velocity `v̄ = (1−ϑ) v₀ + ϑ v₁`
//! ([`FrictionModel::advance_with_mean_force`] for a dynamic model, so a stiff bristle
//! keeps its damping term), the weight `ϑ` going from ½ (midpoint, second order) for mild
//! friction to 1 (implicit Euler, L-stable) for stiff friction or a Coulomb jump. A force
//! that jumps at `v = 0` with no root of that equation is resolved set-valued: the axis
//! sticks. With `F̄` held the mechanics are integrated exactly
//! (`x₁ = x₀ + Δ v₀ + Δ² a/2`), and the bristle is advanced by the model's exact update at
//! `v̄`. Karnopp's "applied" force is `u + J v₀/Δ`, the friction that brings the axis to rest
//! at the end of the sub-step.
//!
//! Consequences, each tested: without friction the step is the exact zero-order-hold
//! solution of the double integrator; viscous friction `b v` gives the exponential decay
//! `v(t) = v₀ e^{−b t/J}` to second order in `Δ`; the LuGre set of Canudas de Wit et al.
//! (1995), `σ0 = 1e5`, steps stably at one sub-step per 1 ms sample; with passive friction
//! and `u = 0` the kinetic energy `½ J v²` never increases (plus `σ0 z²/2` for Dahl).
//!
//! ```
//! use friction_models::LuGreParams;
//! use furuta_dynamics::axis::{Axis, AxisParams, AxisState};
//! use furuta_dynamics::SampledPlant;
//!
//! // The servo of Canudas de Wit et al. (1995): m = 1 kg with their LuGre set.
//! let lugre = LuGreParams::canudas_1995().check()?;
//! let axis = Axis::new(AxisParams { inertia: 1.0 }.check()?, lugre);
//! let mut x = AxisState::at_rest(0.0);
//! // 0.8 N is below the Coulomb level fc = 1 N: presliding only (the bristles settle at
//! // 0.8/σ0 = 8 µm, the mass at 21 µm after the step's transient) and the mass is at rest.
//! // (A step above fc breaks away although fs = 1.5 N: LuGre's break-away force falls with
//! // the rate of the force's rise, as the 1995 paper reports.)
//! for _ in 0..1000 {
//!     axis.step_sample(&mut x, 0.8, 1e-3)?;
//! }
//! assert!(x.position > 0.0 && x.position < 3e-5 && x.velocity.abs() < 1e-12);
//! // 2 N breaks it away: the mass slides.
//! for _ in 0..1000 {
//!     axis.step_sample(&mut x, 2.0, 1e-3)?;
//! }
//! assert!(x.velocity > 0.1);
//! # Ok::<(), furuta_dynamics::DynamicsError>(())
//! ```

use friction_models::FrictionModel;

use crate::error::{DynamicsError, Result, positive};
use crate::model::DEFAULT_MAX_SUBSTEP;
use crate::sim::{SampledPlant, held_friction_settled};

/// Unchecked axis parameters; [`AxisParams::check`] validates them.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct AxisParams {
    /// Inertia `J` (kg·m², rotary) or mass (kg, linear), finite and positive.
    pub inertia: f64,
}

impl AxisParams {
    /// Validates the parameters.
    ///
    /// # Errors
    /// [`DynamicsError::InvalidParameter`] for a non-finite or non-positive inertia.
    pub fn check(self) -> Result<Self> {
        positive("inertia", self.inertia)?;
        Ok(self)
    }
}

/// The state of an axis.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct AxisState {
    /// Position `x` (rad or m).
    pub position: f64,
    /// Velocity `v = ẋ` (rad/s or m/s).
    pub velocity: f64,
    /// The friction model's internal state (0 for static models).
    pub friction_state: f64,
}

impl AxisState {
    /// At rest at `position`, the friction state relaxed (0).
    pub fn at_rest(position: f64) -> Self {
        Self { position, velocity: 0.0, friction_state: 0.0 }
    }

    /// Whether every component is finite.
    pub fn is_finite(&self) -> bool {
        self.position.is_finite() && self.velocity.is_finite() && self.friction_state.is_finite()
    }
}

/// A single axis `J a = u − F(v, z)` with friction model `F` ([module docs](self)).
#[derive(Debug, Clone, PartialEq)]
pub struct Axis<F> {
    params: AxisParams,
    friction: F,
    max_substep: f64,
}

impl<F: FrictionModel> Axis<F> {
    /// An axis with checked parameters and its friction; the largest sub-step is
    /// [`DEFAULT_MAX_SUBSTEP`] (0.25 ms, four sub-steps per 1 ms sample).
    pub fn new(params: AxisParams, friction: F) -> Self {
        Self { params, friction, max_substep: DEFAULT_MAX_SUBSTEP }
    }

    /// With a different largest sub-step (s).
    ///
    /// # Errors
    /// [`DynamicsError::InvalidParameter`] for a non-positive or non-finite value.
    pub fn with_max_substep(mut self, max_substep: f64) -> Result<Self> {
        self.max_substep = positive("max_substep", max_substep)?;
        Ok(self)
    }

    /// The parameters.
    pub fn params(&self) -> &AxisParams {
        &self.params
    }
    /// The friction model.
    pub fn friction(&self) -> &F {
        &self.friction
    }
    /// The largest sub-step of [`SampledPlant::step_sample`].
    pub fn max_substep(&self) -> f64 {
        self.max_substep
    }

    /// Number of sub-steps [`SampledPlant::step_sample`] uses for a sample period `h`:
    /// `ceil(h / max_substep)`, at least 1.
    pub fn substeps_for(&self, h: f64) -> usize {
        let n = (h / self.max_substep).ceil();
        if n.is_finite() && n >= 1.0 { n as usize } else { 1 }
    }

    /// The friction force at `state`.
    pub fn friction_force(&self, state: &AxisState) -> f64 {
        self.friction.force(state.velocity, state.friction_state)
    }

    /// The kinetic energy `½ J v²`.
    pub fn kinetic_energy(&self, state: &AxisState) -> f64 {
        0.5 * self.params.inertia * state.velocity * state.velocity
    }

    /// Advances `state` over one sample of period `h` with the force `u` held, in `substeps`
    /// sub-steps of the scheme of the [module docs](self). On error `state` is unchanged.
    ///
    /// # Errors
    /// [`DynamicsError::InvalidStep`] for `h` not positive and finite or `substeps == 0`;
    /// [`DynamicsError::InvalidParameter`] for a non-finite `u`;
    /// [`DynamicsError::NonFinite`] when the result is not finite (the pendulum fields of
    /// that error are 0, `phi`/`phi_dot` hold the axis position and velocity).
    pub fn step(&self, state: &mut AxisState, u: f64, h: f64, substeps: usize) -> Result<()> {
        if !(h.is_finite() && h > 0.0) || substeps == 0 {
            return Err(DynamicsError::InvalidStep { h, substeps });
        }
        if !u.is_finite() {
            return Err(DynamicsError::InvalidParameter {
                name: "u",
                value: u,
                reason: "input force must be finite",
            });
        }
        let dt = h / substeps as f64;
        let mut x = *state;
        for k in 0..substeps {
            self.substep(&mut x, u, dt);
            if !x.is_finite() {
                return Err(DynamicsError::NonFinite {
                    time: (k + 1) as f64 * dt,
                    theta: 0.0,
                    theta_dot: 0.0,
                    phi: x.position,
                    phi_dot: x.velocity,
                    friction_state: x.friction_state,
                });
            }
        }
        *state = x;
        Ok(())
    }

    /// One sub-step: the held friction force (implicit), exact mechanics, exact state update.
    #[inline]
    fn substep(&self, x: &mut AxisState, u: f64, dt: f64) {
        let fr = &self.friction;
        let (v0, z0) = (x.velocity, x.friction_state);
        let b = 1.0 / self.params.inertia;
        let alpha = u * b;
        // Karnopp: the friction force that brings the axis to rest at the sub-step's end.
        let applied = u + self.params.inertia * v0 / dt;
        // The pendulum's held-force step with its re-solve at a sign change.
        let (solved, blend) = held_friction_settled(fr, v0, z0, dt, alpha, b, applied);
        let a = (u - solved.force) * b;
        let v1 = v0 + dt * a;
        x.position += dt * v0 + 0.5 * dt * dt * a;
        x.velocity = v1;
        let v_bar = (1.0 - blend) * v0 + blend * v1;
        x.friction_state = fr.advance(v_bar, z0, dt);
    }
}

impl<F: FrictionModel> SampledPlant for Axis<F> {
    type State = AxisState;

    /// [`Axis::step`] with [`Axis::substeps_for`]`(h)` sub-steps.
    fn step_sample(&self, state: &mut AxisState, input: f64, h: f64) -> Result<()> {
        self.step(state, input, h, self.substeps_for(h))
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use friction_models::{
        CoulombViscousParams, DahlParams, KarnoppParams, LuGreParams, MicroDamping, NoFriction,
        StribeckParams,
    };
    use proptest::prelude::*;

    fn axis<F: FrictionModel>(inertia: f64, f: F) -> Axis<F> {
        Axis::new(AxisParams { inertia }.check().unwrap(), f)
    }

    #[test]
    fn rejects_bad_parameters_and_steps() {
        for j in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(AxisParams { inertia: j }.check().is_err(), "{j}");
        }
        let a = axis(1.0, NoFriction);
        let mut x = AxisState::at_rest(0.0);
        assert!(matches!(a.step(&mut x, 0.0, 0.0, 1), Err(DynamicsError::InvalidStep { .. })));
        assert!(matches!(a.step(&mut x, 0.0, 1e-3, 0), Err(DynamicsError::InvalidStep { .. })));
        assert!(a.step(&mut x, f64::NAN, 1e-3, 1).is_err());
        assert_eq!(x, AxisState::at_rest(0.0));
        assert!(a.clone().with_max_substep(-1.0).is_err());
    }

    /// Frictionless: the exact zero-order-hold double integrator, any sub-steps.
    #[test]
    fn frictionless_is_the_exact_double_integrator() {
        let j = 2.5;
        let a = axis(j, NoFriction);
        let (x0, v0, u, h) = (0.3, -0.7, 1.9, 1e-3);
        let mut x = AxisState { position: x0, velocity: v0, friction_state: 0.0 };
        for _ in 0..1000 {
            a.step_sample(&mut x, u, h).unwrap();
        }
        let t = 1.0;
        let acc = u / j;
        assert!((x.velocity - (v0 + acc * t)).abs() < 1e-12, "{}", x.velocity);
        let xe = x0 + v0 * t + 0.5 * acc * t * t;
        assert!((x.position - xe).abs() < 1e-12, "{} vs {xe}", x.position);
    }

    /// Viscous only: `v(t) = v0 e^{−b t/J}`, `x(t) = x0 + v0 J/b (1 − e^{−b t/J})`, to second
    /// order in the sub-step.
    #[test]
    fn viscous_decay_is_exponential_to_second_order() {
        let (j, b) = (0.5, 2.0);
        let visc = CoulombViscousParams { coulomb: 0.0, viscous: b }.check().unwrap();
        let error = |n: usize| {
            let a = axis(j, visc);
            let mut x = AxisState { position: 0.0, velocity: 1.0, friction_state: 0.0 };
            for _ in 0..500 {
                a.step(&mut x, 0.0, 1e-3, n).unwrap();
            }
            let t = 0.5;
            let ve = (-b * t / j).exp();
            let xe = j / b * (1.0 - ve);
            ((x.velocity - ve).abs(), (x.position - xe).abs())
        };
        let (ev1, ex1) = error(1);
        let (ev2, ex2) = error(2);
        assert!(ev1 < 1e-5 && ex1 < 1e-5, "{ev1} {ex1}");
        // Halving the sub-step divides the error by about 4 (second order).
        assert!(ev1 / ev2 > 3.5 && ev1 / ev2 < 4.5, "{}", ev1 / ev2);
        assert!(ex1 / ex2 > 3.5 && ex1 / ex2 < 4.5, "{}", ex1 / ex2);
    }

    /// Coulomb friction below the applied force: the axis sticks exactly; above it, it slides
    /// with the acceleration `(u − fc)/J`.
    #[test]
    fn coulomb_sticks_below_and_slides_above_its_level() {
        let c = CoulombViscousParams { coulomb: 1.0, viscous: 0.0 }.check().unwrap();
        let a = axis(1.0, c);
        let mut x = AxisState::at_rest(0.0);
        for _ in 0..100 {
            a.step_sample(&mut x, 0.9, 1e-3).unwrap();
        }
        assert!(x.velocity.abs() < 1e-12 && x.position.abs() < 1e-12, "{x:?}");
        for _ in 0..1000 {
            a.step_sample(&mut x, 1.5, 1e-3).unwrap();
        }
        assert!((x.velocity - 0.5).abs() < 1e-3, "{}", x.velocity);
        // Released, it stops after v/(fc/J) = 0.5 s and stays.
        for _ in 0..1000 {
            a.step_sample(&mut x, 0.0, 1e-3).unwrap();
        }
        assert!(x.velocity.abs() < 1e-9, "{}", x.velocity);
    }

    /// The LuGre set of Canudas 1995 (σ0 = 1e5) is stable at one sub-step per 10 ms sample and
    /// agrees with a fine reference at the default.
    #[test]
    fn stiff_lugre_is_stable_and_converges() {
        let lugre = LuGreParams::canudas_1995().check().unwrap();
        let run = |n: usize, h: f64| {
            let a = axis(1.0, lugre);
            let mut x = AxisState::at_rest(0.0);
            let samples = (2.0 / h).round() as usize;
            for k in 0..samples {
                let t = k as f64 * h;
                a.step(&mut x, 1.8 * (2.0 * t).sin(), h, n).unwrap();
            }
            x
        };
        let coarse = run(1, 1e-2);
        assert!(coarse.is_finite() && coarse.friction_state.abs() <= 1.5 / 1e5 + 1e-12);
        let default = run(4, 1e-3);
        let fine = run(64, 1e-3);
        assert!((default.position - fine.position).abs() < 1e-3 * fine.position.abs().max(1e-3));
    }

    fn models() -> impl Strategy<Value = (usize, f64)> {
        (0usize..6, 0.05f64..3.0)
    }

    fn energy_check<F: FrictionModel>(f: F, sigma0: f64, v0: f64, j: f64) -> (f64, f64) {
        let a = axis(j, f);
        let mut x = AxisState { position: 0.0, velocity: v0, friction_state: 0.0 };
        let energy = |x: &AxisState| a.kinetic_energy(x) + 0.5 * sigma0 * x.friction_state.powi(2);
        let mut worst = 0.0f64;
        let mut e_prev = energy(&x);
        for _ in 0..400 {
            a.step_sample(&mut x, 0.0, 1e-3).unwrap();
            let e = energy(&x);
            worst = worst.max(e - e_prev);
            e_prev = e;
        }
        (worst, energy(&AxisState { position: 0.0, velocity: v0, friction_state: 0.0 }))
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]

        /// Passive friction, no input: the energy never increases (kinetic, plus the bristle's
        /// `σ0 z²/2` for Dahl and a dissipative LuGre set).
        #[test]
        fn passive_friction_dissipates_energy((which, scale) in models(), v0 in -2.0f64..2.0, j in 0.1f64..5.0) {
            let (worst, e0) = match which {
                0 => energy_check(CoulombViscousParams { coulomb: 0.3 * scale, viscous: 0.2 * scale }.check().unwrap(), 0.0, v0, j),
                1 => energy_check(StribeckParams { coulomb: 0.3 * scale, stiction: 0.5 * scale, stribeck_velocity: 0.05, exponent: 2.0, viscous: 0.1 * scale }.check().unwrap(), 0.0, v0, j),
                2 => energy_check(KarnoppParams { map: StribeckParams { coulomb: 0.3 * scale, stiction: 0.4 * scale, stribeck_velocity: 0.02, exponent: 2.0, viscous: 0.1 }.check().unwrap(), stick_velocity: 1e-3 }.check().unwrap(), 0.0, v0, j),
                3 => energy_check(DahlParams { sigma0: 50.0 * scale, coulomb: 0.3 * scale, viscous: 0.1 }.check().unwrap(), 50.0 * scale, v0, j),
                4 => {
                    // σ2 > σ1 (fs − fc)/fc: dissipative (friction-models' LuGre docs).
                    let p = LuGreParams { sigma0: 1e4 * scale, sigma1: 10.0, viscous: 10.0, coulomb: 0.3, stiction: 0.45, stribeck_velocity: 0.01, micro_damping: MicroDamping::Constant };
                    energy_check(p.check().unwrap(), 1e4 * scale, v0, j)
                }
                _ => energy_check(NoFriction, 0.0, v0, j),
            };
            // Rounding of the energy itself allows a few ulps of growth.
            prop_assert!(worst <= 1e-12 * (1.0 + e0), "energy grew by {worst} (model {which})");
        }
    }
}
