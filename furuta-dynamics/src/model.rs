//! The nonlinear equations of motion (SPEC §1.3).

use friction_models::FrictionModel;
use nalgebra::{Matrix2, Vector2, Vector5};

use crate::error::{Result, non_negative};
use crate::params::FurutaParams;
use crate::state::FurutaState;

/// The Furuta pendulum driven by a motor torque on the arm, with friction `F` in the arm joint
/// and optional viscous damping in the pendulum joint.
///
/// Input convention (SPEC §1): the motor torque is `u`; friction acts against it, so the arm
/// sees `τ = u − F`.
#[derive(Debug, Clone, PartialEq)]
pub struct Furuta<F: FrictionModel> {
    pub(crate) params: FurutaParams,
    pub(crate) friction: F,
    pub(crate) pendulum_damping: f64,
    pub(crate) max_substep: f64,
    /// See [`crate::sim::FrictionSurvey::stiffness_floor`].
    pub(crate) stiffness_floor: f64,
}

/// Largest sub-step [`crate::SampledPlant::step_sample`] uses by default (s) when the friction
/// is stiff or discontinuous (Coulomb jumps, filtered maps, stiff bristles). See the crate docs
/// for the convergence study behind it.
pub const DEFAULT_MAX_SUBSTEP: f64 = 2.5e-4;

/// Largest sub-step [`crate::SampledPlant::step_sample`] uses by default (s) when the friction
/// is smooth and non-stiff at this sub-step (no friction, viscous, Dahl with a soft bristle),
/// as decided by [`Furuta::new`] from a probe of the friction model (the rule is in the
/// [module docs](crate::sim)). One sub-step per 1 ms sample.
pub const NONSTIFF_MAX_SUBSTEP: f64 = 1e-3;

impl<F: FrictionModel> Furuta<F> {
    // `Furuta::new` is in `crate::sim`: its default sub-step is the simulator's stiffness
    // rule (the survey), which builds on this module, not the other way round.

    /// Adds viscous damping `bp ≥ 0` (N·m·s/rad) in the pendulum joint: torque `−bp θ̇`.
    ///
    /// # Errors
    /// [`crate::DynamicsError::InvalidParameter`] for a negative or non-finite `bp`.
    pub fn with_pendulum_damping(mut self, bp: f64) -> Result<Self> {
        self.pendulum_damping = non_negative("pendulum_damping", bp)?;
        Ok(self)
    }

    /// Sets the largest sub-step of [`crate::SampledPlant::step_sample`], replacing the
    /// per-plant default of [`Furuta::new`]: a sample of period `h` is split into
    /// `ceil(h / max_substep)` sub-steps.
    ///
    /// # Errors
    /// [`crate::DynamicsError::InvalidParameter`] unless `max_substep` is positive and finite.
    pub fn with_max_substep(mut self, max_substep: f64) -> Result<Self> {
        self.max_substep = crate::error::positive("max_substep", max_substep)?;
        Ok(self)
    }

    /// The lumped parameters.
    pub fn params(&self) -> &FurutaParams {
        &self.params
    }
    /// The arm-joint friction model.
    pub fn friction(&self) -> &F {
        &self.friction
    }
    /// The pendulum-joint viscous damping `bp`.
    pub fn pendulum_damping(&self) -> f64 {
        self.pendulum_damping
    }
    /// The largest sub-step used by [`crate::SampledPlant::step_sample`]: the per-plant default
    /// of [`Furuta::new`] unless set by [`Furuta::with_max_substep`].
    pub fn max_substep(&self) -> f64 {
        self.max_substep
    }

    /// Inertia matrix `M(θ) = [[Jp, γ c], [γ c, Ja + Jp s²]]` (SPEC §1.3).
    pub fn mass_matrix(&self, theta: f64) -> Matrix2<f64> {
        let p = &self.params;
        let (s, c) = theta.sin_cos();
        Matrix2::new(p.jp(), p.gamma() * c, p.gamma() * c, p.ja() + p.jp() * s * s)
    }

    /// Coriolis matrix in Christoffel form (so `Ṁ − 2C` is skew, SPEC §1.3):
    /// `C = [[0, −Jp s c φ̇], [Jp s c φ̇ − γ s θ̇, Jp s c θ̇]]`.
    pub fn coriolis(&self, state: &FurutaState) -> Matrix2<f64> {
        let p = &self.params;
        let (s, c) = state.theta.sin_cos();
        let jsc = p.jp() * s * c;
        Matrix2::new(
            0.0,
            -jsc * state.phi_dot,
            jsc * state.phi_dot - p.gamma() * s * state.theta_dot,
            jsc * state.theta_dot,
        )
    }

    /// Gravity vector `∂V/∂q = (−δ sin θ, 0)` with `V = δ cos θ`.
    pub fn gravity(&self, theta: f64) -> Vector2<f64> {
        Vector2::new(-self.params.delta() * theta.sin(), 0.0)
    }

    /// Accelerations `(θ̈, φ̈)` for the arm torque `tau` (after friction), solving
    /// `M(θ) q̈ = (−bp θ̇, τ) − C(q, q̇) q̇ − G(θ)` explicitly.
    #[inline]
    pub fn accelerations(&self, state: &FurutaState, tau: f64) -> (f64, f64) {
        let (s, c) = state.theta.sin_cos();
        let a = self.accel_terms(s, c, state.theta_dot, state.phi_dot);
        a.accelerations(tau)
    }

    /// Kinetic plus potential energy
    /// `E = ½Jp θ̇² + ½(Ja + Jp s²) φ̇² + γ c θ̇ φ̇ + δ c` (SPEC §1.3). Along solutions
    /// `dE/dt = τ φ̇ − bp θ̇²`.
    pub fn energy(&self, state: &FurutaState) -> f64 {
        let p = &self.params;
        let (s, c) = state.theta.sin_cos();
        let (td, pd) = (state.theta_dot, state.phi_dot);
        0.5 * p.jp() * td * td
            + 0.5 * pd * pd * (p.ja() + p.jp() * s * s)
            + p.gamma() * c * td * pd
            + p.delta() * c
    }

    /// Right-hand side of the full ODE `(θ̇, θ̈, φ̇, φ̈, ż)` with the friction force
    /// `F = friction.force(φ̇, z)` and `ż = friction.state_derivative(φ̇, z)`.
    ///
    /// This is the plain (stiff for large `σ0`) formulation, for use with a general ODE
    /// integrator such as [`crate::dopri::integrate`]; [`Furuta::step`] is the stable scheme.
    pub fn derivative(&self, state: &FurutaState, u: f64) -> Vector5<f64> {
        let v = state.phi_dot;
        let z = state.friction_state;
        let friction = self.friction.force(v, z);
        let (tdd, pdd) = self.accelerations(state, u - friction);
        Vector5::new(state.theta_dot, tdd, state.phi_dot, pdd, self.friction.state_derivative(v, z))
    }

    /// The position-independent parts of the equations of motion at one configuration.
    #[inline]
    pub(crate) fn accel_terms(&self, s: f64, c: f64, theta_dot: f64, phi_dot: f64) -> AccelTerms {
        let p = &self.params;
        let jp = p.jp();
        let gc = p.gamma() * c;
        let m22 = p.ja() + jp * s * s;
        let det = jp * m22 - gc * gc;
        let inv = 1.0 / det;
        let jsc = jp * s * c;
        // Right-hand sides without the arm torque (SPEC §1.3 moved to the right).
        let r1 = jsc * phi_dot * phi_dot + p.delta() * s - self.pendulum_damping * theta_dot;
        let r2 = -2.0 * jsc * theta_dot * phi_dot + p.gamma() * s * theta_dot * theta_dot;
        AccelTerms {
            theta_free: (m22 * r1 - gc * r2) * inv,
            phi_free: (jp * r2 - gc * r1) * inv,
            theta_per_torque: -gc * inv,
            phi_per_torque: jp * inv,
        }
    }
}

/// `q̈ = q̈_free + q̈_per_torque · τ`: the accelerations are affine in the arm torque.
#[derive(Debug, Clone, Copy)]
pub(crate) struct AccelTerms {
    pub theta_free: f64,
    pub phi_free: f64,
    pub theta_per_torque: f64,
    /// `(M⁻¹)₂₂ = Jp / det M > 0`: the arm's acceleration per unit torque.
    pub phi_per_torque: f64,
}

impl AccelTerms {
    #[inline]
    pub fn accelerations(&self, tau: f64) -> (f64, f64) {
        (self.theta_free + self.theta_per_torque * tau, self.phi_free + self.phi_per_torque * tau)
    }
}
