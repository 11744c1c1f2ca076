//! The LuGre friction observer (thesis eq. 10–11, SPEC §3.3).

use friction_models::bristle::advance_exact_with_correction;
use friction_models::{LuGre, LuGreParams};

use crate::error::Result;
use crate::gain::Gain;
use crate::traits::{FrictionObserver, ObserverInput};

/// Unchecked parameters of a [`LuGreObserver`].
#[derive(Debug, Clone, Copy, PartialEq)]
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
        let gain = self.gain.check("LuGreObserver")?;
        Ok(LuGreObserver { model, gain, z: 0.0 })
    }
}

/// The LuGre observer `dẑ/dt = v − σ0|v| ẑ/g(v) + K`,
/// `F̂ = σ0 ẑ + σ1(v) dẑ/dt + σ2 v` (thesis eq. 10–11 in the notation of SPEC §2).
///
/// `dẑ/dt` in `F̂` includes `K`, as in the thesis. Reads [`ObserverInput::velocity`] and,
/// depending on the [`Gain`], `passive_output` or `control`. The update is the exact
/// solution over the sample with `v`, `g(v)` and `K` held.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LuGreObserver {
    model: LuGre,
    gain: Gain,
    z: f64,
}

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

impl LuGreObserver {
    /// The friction model the observer copies.
    pub fn model(&self) -> &LuGre {
        &self.model
    }

    /// The correction term.
    pub fn gain(&self) -> Gain {
        self.gain
    }

    /// Sets the bristle estimate `ẑ`.
    pub fn set_state(&mut self, z: f64) {
        self.z = z;
    }

    /// The correction term `K` for this input.
    #[inline]
    pub fn correction(&self, input: &ObserverInput) -> f64 {
        let t = lugre_terms(&self.model, input.velocity);
        self.gain.correction(input, self.model.params().sigma0, t.factor)
    }
}

impl FrictionObserver for LuGreObserver {
    #[inline]
    fn estimate(&self, input: &ObserverInput) -> f64 {
        let p = self.model.params();
        let v = input.velocity;
        let t = lugre_terms(&self.model, v);
        let k = self.gain.correction(input, p.sigma0, t.factor);
        let zdot = v - t.rate * self.z + k;
        p.sigma0 * self.z + t.sigma1 * zdot + p.sigma2 * v
    }

    #[inline]
    fn update(&mut self, input: &ObserverInput, h: f64) -> Result<()> {
        input.check(h)?;
        let p = self.model.params();
        let t = lugre_terms(&self.model, input.velocity);
        let k = self.gain.correction(input, p.sigma0, t.factor);
        self.z = advance_exact_with_correction(input.velocity, self.z, h, p.sigma0, t.g, k);
        Ok(())
    }

    fn reset(&mut self) {
        self.z = 0.0;
    }

    fn state(&self) -> f64 {
        self.z
    }
}
