//! The adaptive LuGre observer: bristle state and friction level together, beyond the
//! thesis (structure of Canudas de Wit & Lischinsky 1997).
//!
//! Friction with an unknown level `θ > 0` scaling the dynamic part:
//! `F = θ (σ0 z + σ1 ż) + σ2 v`, `ż = v − σ0|v| z/g(v)`. The observer
//!
//! ```text
//! dẑ/dt = v − σ0|v| ẑ/g(v) + K,        K = −(σ0/ρ)(1 − σ1|v|/g(v)) y
//! ĥ     = σ0 ẑ + σ1 dẑ/dt
//! F̂     = θ̂ ĥ + σ2 v
//! dθ̂/dt = −γ y ĥ                       (projected onto [θ_min, θ_max])
//! ```
//!
//! Derivation. With `e = z − ẑ`, `θ̃ = θ − θ̂`: `F̃ = F − F̂ = θ(h(z) − ĥ) + θ̃ ĥ`, and
//! `h(z) − ĥ = (σ0 − σ1 a) e − σ1 K`, `a = σ0|v|/g`. Take the composite storage
//! `W = V + (θρ/2) e² + θ̃²/(2γ)` — the unknown `θ > 0` weights the error energy so that
//! it drops out of `K`. Along the loop (`V̇ ≤ y w`, `w = −F̃`):
//!
//! ```text
//! Ẇ ≤ −θ(σ0 − σ1a) y e + θσ1 y K − y θ̃ ĥ − θρ a e² − θρ e K − θ̃ (dθ̂/dt)/γ
//! ```
//!
//! `K` as above cancels the `e y` term, `dθ̂/dt = −γ y ĥ` cancels the `θ̃` term, leaving
//! `Ẇ ≤ −θρ a e² − θσ1 (σ0/ρ)(1 − σ1|v|/g) y² ≤ 0` for `|v| ≤ g/σ1`. Projection onto an
//! interval containing `θ` only makes `θ̃²` smaller, so it keeps `Ẇ ≤ 0`; it also keeps
//! `θ̂ > 0` and finite under any input. `θ̂ → θ` needs persistent excitation of `ĥ`
//! (e.g. a periodic velocity reference); `tests/adaptive.rs` tests this on exact data.
//!
//! Discretisation: `ẑ` by the exact solution with `v` and `K` held (as [`crate::LuGreObserver`]);
//! `θ̂` by one explicit step with `y` and `ĥ` held, then the projection.

use friction_models::bristle::advance_exact_with_correction;
use friction_models::{LuGre, LuGreParams};

use crate::error::{ObserverError, Result, finite, positive};
use crate::lugre::lugre_terms;
use crate::traits::{FrictionObserver, ObserverInput};

const NAME: &str = "AdaptiveLuGreObserver";

/// Unchecked parameters of an [`AdaptiveLuGreObserver`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct AdaptiveLuGreObserverParams {
    /// The nominal friction model (`θ = 1`).
    pub friction: LuGreParams,
    /// The storage weight `ρ > 0` of the bristle-error energy (as in [`crate::Gain::PassiveOutput`]).
    pub rho: f64,
    /// The adaptation gain `γ > 0`, in 1/(storage unit) — the rate of `θ̂` per unit `y ĥ`.
    pub adaptation_gain: f64,
    /// The initial level estimate `θ̂(0)`, within the bounds.
    pub initial_level: f64,
    /// The lower projection bound `θ_min > 0`.
    pub min_level: f64,
    /// The upper projection bound `θ_max > θ_min`.
    pub max_level: f64,
}

impl AdaptiveLuGreObserverParams {
    /// Validates the parameters.
    ///
    /// # Errors
    /// [`ObserverError::Friction`] for a bad friction parameter,
    /// [`ObserverError::InvalidParameter`] naming the first bad observer field.
    pub fn check(self) -> Result<AdaptiveLuGreObserver> {
        let model = self.friction.check()?;
        positive(NAME, "rho", self.rho)?;
        positive(NAME, "adaptation_gain", self.adaptation_gain)?;
        positive(NAME, "min_level", self.min_level)?;
        finite(NAME, "max_level", self.max_level)?;
        finite(NAME, "initial_level", self.initial_level)?;
        if self.max_level <= self.min_level {
            return Err(ObserverError::InvalidParameter {
                observer: NAME,
                name: "max_level",
                value: self.max_level,
                reason: "must exceed min_level",
            });
        }
        if !(self.min_level..=self.max_level).contains(&self.initial_level) {
            return Err(ObserverError::InvalidParameter {
                observer: NAME,
                name: "initial_level",
                value: self.initial_level,
                reason: "must lie within [min_level, max_level]",
            });
        }
        Ok(AdaptiveLuGreObserver { p: self, model, z: 0.0, level: self.initial_level })
    }
}

/// The adaptive LuGre observer of the module docs.
///
/// Reads [`ObserverInput::velocity`] and [`ObserverInput::passive_output`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveLuGreObserver {
    p: AdaptiveLuGreObserverParams,
    model: LuGre,
    z: f64,
    level: f64,
}

impl AdaptiveLuGreObserver {
    /// The validated parameters.
    pub fn params(&self) -> &AdaptiveLuGreObserverParams {
        &self.p
    }

    /// The friction-level estimate `θ̂`.
    pub fn level(&self) -> f64 {
        self.level
    }

    /// Sets the bristle estimate `ẑ`.
    ///
    /// # Errors
    /// [`crate::ObserverError::NonFiniteState`] for a non-finite `z`; the state is left
    /// unchanged.
    pub fn set_state(&mut self, z: f64) -> Result<()> {
        if !z.is_finite() {
            return Err(crate::ObserverError::NonFiniteState { observer: NAME, value: z });
        }
        self.z = z;
        Ok(())
    }

    /// `(K, ĥ, g(v))` for this input.
    #[inline]
    fn correction_and_dynamic_part(&self, input: &ObserverInput) -> (f64, f64, f64) {
        let sigma0 = self.model.params().sigma0;
        let v = input.velocity;
        let t = lugre_terms(&self.model, v);
        let k = -(sigma0 / self.p.rho) * t.factor * input.passive_output;
        let zdot = v - t.rate * self.z + k;
        (k, sigma0 * self.z + t.sigma1 * zdot, t.g)
    }
}

impl FrictionObserver for AdaptiveLuGreObserver {
    #[inline]
    fn estimate(&self, input: &ObserverInput) -> f64 {
        let (_, dynamic, _) = self.correction_and_dynamic_part(input);
        self.level * dynamic + self.model.params().viscous * input.velocity
    }

    fn update(&mut self, input: &ObserverInput, h: f64) -> Result<()> {
        input.check(h)?;
        let (k, dynamic, g) = self.correction_and_dynamic_part(input);
        let step = -self.p.adaptation_gain * input.passive_output * dynamic * h;
        // A non-finite step (overflow of huge inputs) saturates at the bound it points to.
        let next = if step.is_nan() { self.level } else { self.level + step };
        let sigma0 = self.model.params().sigma0;
        let z = advance_exact_with_correction(input.velocity, self.z, h, sigma0, g, k);
        if !z.is_finite() {
            return Err(crate::ObserverError::NonFiniteState { observer: NAME, value: z });
        }
        self.level = next.clamp(self.p.min_level, self.p.max_level);
        self.z = z;
        Ok(())
    }

    fn reset(&mut self) {
        self.z = 0.0;
        self.level = self.p.initial_level;
    }

    fn state(&self) -> f64 {
        self.z
    }
}
