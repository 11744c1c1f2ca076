//! The crate's error type.

use friction_models::FrictionError;

/// Errors of the observers crate.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ObserverError {
    /// An observer parameter (gain, bandwidth, adaptation bound, ...) is invalid.
    #[error("{observer}: parameter `{name}` = {value} is invalid: {reason}")]
    InvalidParameter {
        /// The observer whose parameter set was rejected.
        observer: &'static str,
        /// The parameter's field name.
        name: &'static str,
        /// The rejected value.
        value: f64,
        /// Why it was rejected.
        reason: &'static str,
    },
    /// The sample period given to an update is negative or not finite.
    #[error("sample period h = {value} is invalid: must be finite and non-negative")]
    InvalidSamplePeriod {
        /// The rejected sample period.
        value: f64,
    },
    /// A signal given to an update is not finite; the observer state was left unchanged.
    #[error("observer input `{name}` = {value} is not finite")]
    NonFiniteInput {
        /// The input field.
        name: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// An observer state is not finite: set to NaN/∞, or an update whose finite but huge
    /// inputs overflowed it. The state was left unchanged.
    #[error("{observer}: state {value} is not finite")]
    NonFiniteState {
        /// The observer.
        observer: &'static str,
        /// The rejected state.
        value: f64,
    },
    /// The friction model parameters were rejected.
    #[error(transparent)]
    Friction(#[from] FrictionError),
}

/// Result alias of the crate.
pub type Result<T> = core::result::Result<T, ObserverError>;

pub(crate) fn positive(observer: &'static str, name: &'static str, value: f64) -> Result<f64> {
    if !value.is_finite() {
        return Err(ObserverError::InvalidParameter {
            observer,
            name,
            value,
            reason: "must be finite",
        });
    }
    if value > 0.0 {
        Ok(value)
    } else {
        Err(ObserverError::InvalidParameter { observer, name, value, reason: "must be positive" })
    }
}

pub(crate) fn finite(observer: &'static str, name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(ObserverError::InvalidParameter { observer, name, value, reason: "must be finite" })
    }
}
