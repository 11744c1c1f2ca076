//! A static map seen through a first-order low pass (the thesis's `sim-static` plant, SPEC §5.1).

use crate::check::positive;
use crate::error::Result;
use crate::traits::{FrictionModel, StaticFriction};

/// Unchecked parameters of [`Filtered`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct FilteredParams<M> {
    /// The static map `M(v)` that is filtered.
    pub map: M,
    /// Time constant `τ` of the low pass `1/(τ s + 1)` (s), > 0.
    pub time_constant: f64,
}

impl<M: StaticFriction> FilteredParams<M> {
    /// Validates `τ`.
    ///
    /// # Errors
    /// [`crate::FrictionError::InvalidParameter`] if `time_constant` is not positive and finite.
    pub fn check(self) -> Result<Filtered<M>> {
        positive("Filtered", "time_constant", self.time_constant)?;
        Ok(Filtered { map: self.map, time_constant: self.time_constant })
    }
}

/// `τ Ḟ = M(v) − F`: the friction force lags the static map. The state is the filtered force
/// `F` itself, so [`FrictionModel::force`] returns the state.
///
/// With `M = fc sgn(v) + fv v` and `τ = 0.01 s` this is the plant friction of the `sim-static`
/// scenarios (thesis §6, `fc sgn(φ̇) + fv φ̇` through `1/(0.01 s + 1)`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Filtered<M> {
    map: M,
    time_constant: f64,
}

impl<M> Filtered<M> {
    /// The filtered static map.
    pub fn map(&self) -> &M {
        &self.map
    }
    /// The time constant `τ`.
    pub fn time_constant(&self) -> f64 {
        self.time_constant
    }
}

impl<M: StaticFriction> FrictionModel for Filtered<M> {
    #[inline]
    fn force(&self, _velocity: f64, state: f64) -> f64 {
        state
    }
    #[inline]
    fn state_derivative(&self, velocity: f64, state: f64) -> f64 {
        (self.map.static_force(velocity) - state) / self.time_constant
    }
    /// Exact solution with `v` held: `F(dt) = M(v) + (F(0) − M(v)) e^{−dt/τ}`.
    #[inline]
    fn advance(&self, velocity: f64, state: f64, dt: f64) -> f64 {
        crate::bristle::relax(state, self.map.static_force(velocity), dt / self.time_constant)
    }
    fn steady_state(&self, velocity: f64) -> f64 {
        self.map.static_force(velocity)
    }
    /// Closed form: the force is the state, so `F̄` is the mean of its exact relaxation.
    #[inline]
    fn advance_with_mean_force(&self, velocity: f64, state: f64, dt: f64) -> (f64, f64) {
        let target = self.map.static_force(velocity);
        crate::bristle::relax_with_mean(state, target, dt / self.time_constant)
    }

    fn is_dynamic(&self) -> bool {
        true
    }
}
