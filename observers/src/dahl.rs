//! The Dahl friction observer (thesis eq. 12–13, SPEC §3.3): [`crate::BristleObserver`] for
//! the Dahl model.

use friction_models::{Dahl, DahlParams};

use crate::bristle::BristleObserver;
use crate::error::Result;
use crate::gain::Gain;

/// Unchecked parameters of a [`DahlObserver`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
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
        BristleObserver::named(model, self.gain, "DahlObserver")
    }
}

/// The Dahl observer `dẑ/dt = v − (σ0/fc)|v| ẑ + K`, `F̂ = σ0 ẑ + fv v` (thesis eq. 12–13;
/// the printed eq. 12 drops the absolute value, SPEC §3.3 restores it).
///
/// The [`BristleObserver`] of the Dahl model (`g = fc`, `σ1 = 0`): reads
/// [`crate::ObserverInput::velocity`] and, depending on the [`Gain`], `passive_output` or
/// `control`; the update is the exact solution over the sample with `v` and `K` held,
/// stable for any `h` and `σ0`.
pub type DahlObserver = BristleObserver<Dahl>;
