//! Parameter checks shared by the models' `check` methods.

use crate::error::{FrictionError, Result};

/// Largest magnitude a model parameter may have, and [`MIN_MAGNITUDE`] the smallest nonzero
/// one. The models multiply up to three parameters and states (`σ0 |v| z / g`, `σ0 z`,
/// `fs/σ0`); within `[1e-100, 1e100]` these stay finite and normal for any velocity up to
/// 1e100, while beyond it a valid-looking set gives NaN or ∞ (issue 26: LuGre `σ0 = 5e-324`
/// and Dahl `σ0 = 1e-310` passed and gave NaN through the bristle bound `fs/σ0 = ∞`).
pub const MAX_MAGNITUDE: f64 = 1e100;
/// Smallest nonzero magnitude of a model parameter (see [`MAX_MAGNITUDE`]).
pub const MIN_MAGNITUDE: f64 = 1e-100;

const OUT_OF_RANGE: &str =
    "must lie within 1e-100 … 1e100 in magnitude (beyond, the model's output under- or overflows)";

fn in_range(model: &'static str, name: &'static str, value: f64) -> Result<f64> {
    let m = value.abs();
    if m == 0.0 || (MIN_MAGNITUDE..=MAX_MAGNITUDE).contains(&m) {
        Ok(value)
    } else {
        Err(FrictionError::InvalidParameter { model, name, value, reason: OUT_OF_RANGE })
    }
}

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
        in_range(model, name, value)
    } else {
        Err(FrictionError::InvalidParameter { model, name, value, reason: "must be positive" })
    }
}

pub(crate) fn non_negative(model: &'static str, name: &'static str, value: f64) -> Result<f64> {
    finite(model, name, value)?;
    if value >= 0.0 {
        in_range(model, name, value)
    } else {
        Err(FrictionError::InvalidParameter { model, name, value, reason: "must be non-negative" })
    }
}
