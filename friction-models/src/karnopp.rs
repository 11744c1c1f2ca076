//! Karnopp's stick/slip treatment of a static map for simulation (Karnopp 1985; SPEC §2).

use crate::check::positive;
use crate::error::Result;
use crate::traits::{FrictionModel, StaticFriction};

/// Unchecked parameters of [`Karnopp`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct KarnoppParams<M> {
    /// The static map used while sliding.
    pub map: M,
    /// Half-width `dv` of the stick band `|v| < dv`, > 0.
    pub stick_velocity: f64,
}

impl<M: StaticFriction> KarnoppParams<M> {
    /// Validates `dv`.
    ///
    /// # Errors
    /// [`crate::FrictionError::InvalidParameter`] if `stick_velocity` is not positive and
    /// finite.
    pub fn check(self) -> Result<Karnopp<M>> {
        positive("Karnopp", "stick_velocity", self.stick_velocity)?;
        Ok(Karnopp { map: self.map, stick_velocity: self.stick_velocity })
    }
}

/// Karnopp's model: inside the stick band `|v| < dv` the friction cancels the applied force
/// up to the break-away force, `F = clamp(applied, −fs⁻, fs⁺)`, so a body at rest stays at rest;
/// outside it, `F` is the static map.
///
/// Only [`FrictionModel::force_with_applied`] applies the stick law; [`FrictionModel::force`],
/// which does not know the applied force, returns the static map.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Karnopp<M> {
    map: M,
    stick_velocity: f64,
}

impl<M> Karnopp<M> {
    /// The static map used while sliding.
    pub fn map(&self) -> &M {
        &self.map
    }
    /// The half-width `dv` of the stick band.
    pub fn stick_velocity(&self) -> f64 {
        self.stick_velocity
    }
}

impl<M: StaticFriction> FrictionModel for Karnopp<M> {
    #[inline]
    fn force(&self, velocity: f64, _state: f64) -> f64 {
        self.map.static_force(velocity)
    }
    #[inline]
    fn force_with_applied(&self, velocity: f64, _state: f64, applied: f64) -> f64 {
        if velocity.abs() < self.stick_velocity {
            let hold_positive = self.map.breakaway_force(1.0);
            let hold_negative = self.map.breakaway_force(-1.0);
            if applied > hold_positive {
                hold_positive
            } else if applied < -hold_negative {
                -hold_negative
            } else {
                applied
            }
        } else {
            self.map.static_force(velocity)
        }
    }
}
