//! The LuGre model (Canudas de Wit et al. 1995; thesis eq. 3–5 in standard form, SPEC §2).

use crate::check::{non_negative, positive};
use crate::error::{FrictionError, Result};
use crate::static_map::StribeckParams;
use crate::traits::FrictionModel;

/// How the micro-damping `σ1` depends on velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MicroDamping {
    /// Constant `σ1`.
    Constant,
    /// `σ1(v) = σ1 exp(−(v/vd)²)`: damping only near zero velocity, which makes the model
    /// dissipative for any `σ2 ≥ 0` (SPEC §2).
    VelocityDependent {
        /// The velocity scale `vd` (> 0).
        vd: f64,
    },
}

/// Unchecked LuGre parameters; [`LuGreParams::check`] turns them into a [`LuGre`] model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LuGreParams {
    /// Bristle stiffness `σ0`, > 0.
    pub sigma0: f64,
    /// Micro-damping `σ1`, ≥ 0.
    pub sigma1: f64,
    /// Viscous coefficient `σ2`, ≥ 0.
    pub sigma2: f64,
    /// Coulomb level `fc`, > 0.
    pub coulomb: f64,
    /// Stiction (break-away) level `fs ≥ fc`.
    pub stiction: f64,
    /// Stribeck velocity `vs`, > 0.
    pub stribeck_velocity: f64,
    /// Velocity dependence of `σ1`.
    pub micro_damping: MicroDamping,
}

impl LuGreParams {
    /// The parameters of Canudas de Wit, Olsson, Åström and Lischinsky (1995) used by the
    /// golden experiments of SPEC §2.1 (unit mass, SI units).
    pub fn canudas_1995() -> Self {
        Self {
            sigma0: 1e5,
            sigma1: 1e5_f64.sqrt(),
            sigma2: 0.4,
            coulomb: 1.0,
            stiction: 1.5,
            stribeck_velocity: 1e-3,
            micro_damping: MicroDamping::Constant,
        }
    }

    /// Validates the parameters. A set that violates the passivity condition is accepted; ask
    /// [`LuGre::is_dissipative`].
    ///
    /// # Errors
    /// [`FrictionError::InvalidParameter`] naming the first bad field.
    pub fn check(self) -> Result<LuGre> {
        const M: &str = "LuGre";
        positive(M, "sigma0", self.sigma0)?;
        non_negative(M, "sigma1", self.sigma1)?;
        non_negative(M, "sigma2", self.sigma2)?;
        let stribeck = StribeckParams {
            coulomb: self.coulomb,
            stiction: self.stiction,
            stribeck_velocity: self.stribeck_velocity,
            exponent: 2.0,
            viscous: 0.0,
        }
        .check()
        .map_err(|e| match e {
            FrictionError::InvalidParameter { name, value, reason, .. } => {
                FrictionError::InvalidParameter { model: M, name, value, reason }
            }
        })?;
        if let MicroDamping::VelocityDependent { vd } = self.micro_damping {
            positive(M, "vd", vd)?;
        }
        Ok(LuGre { p: self, stribeck })
    }
}

/// The LuGre model: `ż = v − σ0 |v| z / g(v)`, `F = σ0 z + σ1(v) ż + σ2 v`,
/// `g(v) = fc + (fs − fc) exp(−(v/vs)²)`.
///
/// The state is the bristle deflection `z`; with `|z(0)| ≤ fs/σ0` it stays in that bound.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LuGre {
    p: LuGreParams,
    stribeck: crate::static_map::Stribeck,
}

impl LuGre {
    /// The validated parameters.
    pub fn params(&self) -> &LuGreParams {
        &self.p
    }

    /// The Stribeck curve `g(v)` (without the viscous term).
    #[inline]
    pub fn stribeck_curve(&self, velocity: f64) -> f64 {
        self.stribeck.curve(velocity)
    }

    /// The micro-damping `σ1(v)`.
    #[inline]
    pub fn micro_damping(&self, velocity: f64) -> f64 {
        match self.p.micro_damping {
            MicroDamping::Constant => self.p.sigma1,
            MicroDamping::VelocityDependent { vd } => {
                let r = velocity / vd;
                self.p.sigma1 * (-r * r).exp()
            }
        }
    }

    /// Whether the passivity condition holds: always with velocity-dependent damping, else
    /// `σ2 > σ1 (fs − fc)/fc` (SPEC §2).
    pub fn is_dissipative(&self) -> bool {
        match self.p.micro_damping {
            MicroDamping::VelocityDependent { .. } => true,
            MicroDamping::Constant => {
                self.p.sigma2 > self.p.sigma1 * (self.p.stiction - self.p.coulomb) / self.p.coulomb
            }
        }
    }
}

impl FrictionModel for LuGre {
    #[inline]
    fn force(&self, velocity: f64, state: f64) -> f64 {
        let zdot = self.state_derivative(velocity, state);
        self.p.sigma0 * state + self.micro_damping(velocity) * zdot + self.p.sigma2 * velocity
    }

    #[inline]
    fn state_derivative(&self, velocity: f64, state: f64) -> f64 {
        velocity - self.p.sigma0 * velocity.abs() * state / self.stribeck_curve(velocity)
    }

    #[inline]
    fn advance(&self, velocity: f64, state: f64, dt: f64) -> f64 {
        crate::bristle::advance_exact(
            velocity,
            state,
            dt,
            self.p.sigma0,
            self.stribeck_curve(velocity),
        )
    }

    fn steady_state(&self, velocity: f64) -> f64 {
        crate::bristle::sgn(velocity) * self.stribeck_curve(velocity) / self.p.sigma0
    }

    fn is_dynamic(&self) -> bool {
        true
    }
}
