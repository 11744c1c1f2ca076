//! The Dahl model (thesis eq. 1–2, SPEC §2).

use crate::check::{non_negative, positive};
use crate::error::Result;
use crate::traits::FrictionModel;

/// Unchecked Dahl parameters; [`DahlParams::check`] turns them into a [`Dahl`] model.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct DahlParams {
    /// Bristle stiffness `σ0` (N/m, or N·m/rad for a rotary joint), > 0.
    pub sigma0: f64,
    /// Coulomb level `fc`, > 0.
    pub coulomb: f64,
    /// Viscous coefficient `fv`, ≥ 0.
    pub viscous: f64,
}

impl DahlParams {
    /// Validates the parameters.
    ///
    /// # Errors
    /// [`crate::FrictionError::InvalidParameter`] naming the first bad field.
    pub fn check(self) -> Result<Dahl> {
        positive("Dahl", "sigma0", self.sigma0)?;
        positive("Dahl", "coulomb", self.coulomb)?;
        non_negative("Dahl", "viscous", self.viscous)?;
        Ok(Dahl { p: self })
    }
}

/// The Dahl model `ż = v − (σ0/fc)|v| z`, `F = σ0 z + fv v` (thesis eq. 1–2).
///
/// The state is the bristle deflection `z`; with `|z(0)| ≤ fc/σ0` it stays in that bound.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dahl {
    p: DahlParams,
}

impl Dahl {
    /// The validated parameters.
    pub fn params(&self) -> &DahlParams {
        &self.p
    }
}

impl FrictionModel for Dahl {
    #[inline]
    fn force(&self, velocity: f64, state: f64) -> f64 {
        self.p.sigma0 * state + self.p.viscous * velocity
    }

    #[inline]
    fn state_derivative(&self, velocity: f64, state: f64) -> f64 {
        velocity - self.p.sigma0 / self.p.coulomb * velocity.abs() * state
    }

    fn advance(&self, velocity: f64, state: f64, dt: f64) -> f64 {
        crate::bristle::advance_exact(velocity, state, dt, self.p.sigma0, self.p.coulomb)
    }

    fn steady_state(&self, velocity: f64) -> f64 {
        crate::bristle::sgn(velocity) * self.p.coulomb / self.p.sigma0
    }

    /// Closed form: `F̄ = σ0 z̄ + fv v` with `z̄` the mean of the exact relaxation.
    #[inline]
    fn advance_with_mean_force(&self, velocity: f64, state: f64, dt: f64) -> (f64, f64) {
        let target = crate::bristle::sgn(velocity) * self.p.coulomb / self.p.sigma0;
        let x = self.p.sigma0 * velocity.abs() / self.p.coulomb * dt;
        let (next, mean) = crate::bristle::relax_with_mean(state, target, x);
        (next, self.p.sigma0 * mean + self.p.viscous * velocity)
    }

    /// Closed form: `∂F/∂v = fv`, `∂F/∂z = σ0`, `∂ż/∂v = 1 − σ0 sgn(v) z/fc`,
    /// `∂ż/∂z = −σ0|v|/fc` (`sgn 0` taken as 1).
    #[inline]
    fn linearise(&self, velocity: f64, state: f64) -> ((f64, f64), Option<[[f64; 2]; 2]>) {
        let k = self.p.sigma0 / self.p.coulomb;
        let side = if velocity < 0.0 { -1.0 } else { 1.0 };
        let jacobian =
            [[self.p.viscous, self.p.sigma0], [1.0 - k * side * state, -k * velocity.abs()]];
        ((self.force(velocity, state), self.state_derivative(velocity, state)), Some(jacobian))
    }

    fn is_dynamic(&self) -> bool {
        true
    }
}
