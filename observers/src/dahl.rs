//! The Dahl friction observer (thesis eq. 12–13, SPEC §3.3).

use friction_models::bristle::advance_exact_with_correction;
use friction_models::{Dahl, DahlParams};

use crate::error::Result;
use crate::gain::Gain;
use crate::traits::{FrictionObserver, ObserverInput};

/// Unchecked parameters of a [`DahlObserver`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DahlObserverParams {
    /// The friction model the observer copies (exact or identified parameters).
    pub friction: DahlParams,
    /// The correction term.
    pub gain: Gain,
}

impl DahlObserverParams {
    /// Validates the friction parameters and the gain.
    ///
    /// # Errors
    /// [`crate::ObserverError::Friction`] for a bad friction parameter,
    /// [`crate::ObserverError::InvalidParameter`] for a bad gain.
    pub fn check(self) -> Result<DahlObserver> {
        let model = self.friction.check()?;
        let gain = self.gain.check("DahlObserver")?;
        Ok(DahlObserver { model, gain, z: 0.0 })
    }
}

/// The Dahl observer `dẑ/dt = v − (σ0/fc)|v| ẑ + K`, `F̂ = σ0 ẑ + fv v` (thesis eq. 12–13;
/// the printed eq. 12 drops the absolute value, SPEC §3.3 restores it).
///
/// Reads [`ObserverInput::velocity`] and, depending on the [`Gain`], `passive_output` or
/// `control`. The update is the exact solution over the sample with `v` and `K` held
/// ([`advance_exact_with_correction`]), stable for any `h` and `σ0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DahlObserver {
    model: Dahl,
    gain: Gain,
    z: f64,
}

impl DahlObserver {
    /// The friction model the observer copies.
    pub fn model(&self) -> &Dahl {
        &self.model
    }

    /// The correction term.
    pub fn gain(&self) -> Gain {
        self.gain
    }

    /// Sets the bristle estimate `ẑ` (e.g. to start from a known deflection).
    pub fn set_state(&mut self, z: f64) {
        self.z = z;
    }

    /// The correction term `K` for this input.
    #[inline]
    pub fn correction(&self, input: &ObserverInput) -> f64 {
        self.gain.correction(input, self.model.params().sigma0, 1.0)
    }
}

impl FrictionObserver for DahlObserver {
    #[inline]
    fn estimate(&self, input: &ObserverInput) -> f64 {
        let p = self.model.params();
        p.sigma0 * self.z + p.viscous * input.velocity
    }

    #[inline]
    fn update(&mut self, input: &ObserverInput, h: f64) -> Result<()> {
        input.check(h)?;
        let p = self.model.params();
        let k = self.correction(input);
        self.z = advance_exact_with_correction(input.velocity, self.z, h, p.sigma0, p.coulomb, k);
        Ok(())
    }

    fn reset(&mut self) {
        self.z = 0.0;
    }

    fn state(&self) -> f64 {
        self.z
    }
}
