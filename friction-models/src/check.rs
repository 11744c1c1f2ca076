//! Parameter checks shared by the models' `check` methods.

use crate::error::{FrictionError, Result};

pub(crate) fn finite(model: &'static str, name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(FrictionError::InvalidParameter { model, name, value, reason: "must be finite" })
    }
}

pub(crate) fn positive(model: &'static str, name: &'static str, value: f64) -> Result<f64> {
    finite(model, name, value)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(FrictionError::InvalidParameter { model, name, value, reason: "must be positive" })
    }
}

pub(crate) fn non_negative(model: &'static str, name: &'static str, value: f64) -> Result<f64> {
    finite(model, name, value)?;
    if value >= 0.0 {
        Ok(value)
    } else {
        Err(FrictionError::InvalidParameter { model, name, value, reason: "must be non-negative" })
    }
}
