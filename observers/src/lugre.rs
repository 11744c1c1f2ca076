//! The LuGre friction observer (thesis eq. 10–11, SPEC §3.3): [`crate::BristleObserver`] for
//! the LuGre model.

use friction_models::{LuGre, LuGreParams};

use crate::bristle::BristleObserver;
use crate::error::Result;
use crate::gain::Gain;

/// Unchecked parameters of a [`LuGreObserver`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct LuGreObserverParams {
    /// The friction model the observer copies.
    pub friction: LuGreParams,
    /// The correction term.
    pub gain: Gain,
}

impl LuGreObserverParams {
    /// Validates the friction parameters and the gain.
    ///
    /// # Errors
    /// [`crate::ObserverError::Friction`] for a bad friction parameter,
    /// [`crate::ObserverError::InvalidParameter`] for a bad gain.
    pub fn check(self) -> Result<LuGreObserver> {
        let model = self.friction.check()?;
        BristleObserver::named(model, self.gain, "LuGreObserver")
    }
}

/// The LuGre observer `dẑ/dt = v − σ0|v| ẑ/g(v) + K`,
/// `F̂ = σ0 ẑ + σ1(v) dẑ/dt + σ2 v` (thesis eq. 10–11 in the notation of SPEC §2).
///
/// The [`BristleObserver`] of the LuGre model. `dẑ/dt` in `F̂` includes `K`, as in the
/// thesis. Reads [`crate::ObserverInput::velocity`] and, depending on the [`Gain`],
/// `passive_output` or `control`. The update is the exact solution over the sample with `v`,
/// `g(v)` and `K` held.
pub type LuGreObserver = BristleObserver<LuGre>;

/// `σ0|v|/g(v)`, `1 − σ1(v)|v|/g(v)` and `σ1(v)` at one velocity.
#[derive(Clone, Copy)]
pub(crate) struct LuGreTerms {
    pub(crate) rate: f64,
    pub(crate) factor: f64,
    pub(crate) sigma1: f64,
    pub(crate) g: f64,
}

#[inline]
pub(crate) fn lugre_terms(model: &LuGre, velocity: f64) -> LuGreTerms {
    let g = model.stribeck_curve(velocity);
    let sigma1 = model.micro_damping(velocity);
    let speed_over_g = velocity.abs() / g;
    LuGreTerms {
        rate: model.params().sigma0 * speed_over_g,
        factor: 1.0 - sigma1 * speed_over_g,
        sigma1,
        g,
    }
}
