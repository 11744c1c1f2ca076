//! Smooth regularisation of a static map: `sgn(v)` replaced by a smooth sigmoid (SPEC §2).

use crate::check::positive;
use crate::error::Result;
use crate::traits::StaticFriction;

/// The smooth function that replaces `sgn(v)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub enum Regularisation {
    /// `tanh(v/ε)`.
    Tanh,
    /// `v / sqrt(v² + ε²)`: algebraic, cheaper than `tanh`, approaches ±1 more slowly.
    Algebraic,
}

impl Regularisation {
    /// The smooth sign of `velocity` with width `epsilon`; odd, in `(−1, 1)`, 0 at 0.
    #[inline]
    pub fn smooth_sign(self, velocity: f64, epsilon: f64) -> f64 {
        match self {
            Self::Tanh => (velocity / epsilon).tanh(),
            Self::Algebraic => velocity / velocity.hypot(epsilon),
        }
    }
}

/// Unchecked parameters of [`Regularised`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct RegularisedParams<M> {
    /// The static map whose `sgn(v)` is smoothed.
    pub map: M,
    /// Regularisation width `ε` (velocity units), > 0.
    pub epsilon: f64,
    /// Which smooth sign.
    pub kind: Regularisation,
}

impl<M: StaticFriction> RegularisedParams<M> {
    /// Validates `ε`.
    ///
    /// # Errors
    /// [`crate::FrictionError::InvalidParameter`] if `epsilon` is not positive and finite.
    pub fn check(self) -> Result<Regularised<M>> {
        positive("Regularised", "epsilon", self.epsilon)?;
        Ok(Regularised { map: self.map, epsilon: self.epsilon, kind: self.kind })
    }
}

/// `F = g(v) s(v/ε) + fv v` with `s` a smooth sign: a static map without the discontinuity at
/// `v = 0`, so that an ODE solver can step through velocity reversals. The price is that the
/// contact cannot stick: under a constant push below the break-away force it creeps with a
/// velocity of order `ε`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Regularised<M> {
    map: M,
    epsilon: f64,
    kind: Regularisation,
}

impl<M> Regularised<M> {
    /// The underlying static map.
    pub fn map(&self) -> &M {
        &self.map
    }
    /// The regularisation width `ε`.
    pub fn epsilon(&self) -> f64 {
        self.epsilon
    }
    /// The smooth sign in use.
    pub fn kind(&self) -> Regularisation {
        self.kind
    }
}

crate::traits::memoryless_friction_model!(Regularised<M> where M: StaticFriction);

impl<M: StaticFriction> StaticFriction for Regularised<M> {
    #[inline]
    fn static_force(&self, velocity: f64) -> f64 {
        self.map.level(velocity) * self.kind.smooth_sign(velocity, self.epsilon)
            + self.map.viscous_force(velocity)
    }
    fn level(&self, velocity: f64) -> f64 {
        self.map.level(velocity)
    }
    fn viscous_force(&self, velocity: f64) -> f64 {
        self.map.viscous_force(velocity)
    }
    fn breakaway_force(&self, direction: f64) -> f64 {
        self.map.breakaway_force(direction)
    }
}
