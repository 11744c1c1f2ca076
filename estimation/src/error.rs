//! The crate's error type.

/// Errors of the estimation crate.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum EstimationError {
    /// A parameter is non-finite or outside its valid range.
    #[error("parameter `{name}` = {value} is invalid: {reason}")]
    InvalidParameter {
        /// The parameter's field name.
        name: &'static str,
        /// The rejected value.
        value: f64,
        /// Why it was rejected.
        reason: &'static str,
    },
    /// A measurement, regressor entry or target value is NaN or infinite.
    #[error("non-finite data: `{what}` = {value}")]
    NonFiniteData {
        /// Which datum was non-finite.
        what: &'static str,
        /// The value (NaN or ±∞).
        value: f64,
    },
    /// An update would have left the estimator in a non-finite or indefinite state; the
    /// estimator was left unchanged.
    #[error("numerical breakdown in {what}")]
    NumericalBreakdown {
        /// Where it happened.
        what: &'static str,
    },
    /// Too few usable samples for the requested estimate.
    #[error("{what}: {got} usable samples, need at least {needed}")]
    InsufficientData {
        /// The estimate that could not be formed.
        what: &'static str,
        /// Samples needed.
        needed: usize,
        /// Samples available.
        got: usize,
    },
    /// Two data slices that must have the same length do not.
    #[error("{what}: lengths differ ({left} vs {right})")]
    LengthMismatch {
        /// Which data.
        what: &'static str,
        /// Length of the first slice.
        left: usize,
        /// Length of the second slice.
        right: usize,
    },
    /// A recovered physical parameter is not physical (e.g. a negative stiffness), so the data
    /// do not support the model.
    #[error("recovered `{name}` = {value} is not physical: {reason}")]
    Unphysical {
        /// The parameter.
        name: &'static str,
        /// Its recovered value.
        value: f64,
        /// Why it is rejected.
        reason: &'static str,
    },
    /// A nonlinear least-squares fit did not converge.
    #[error("{what}: Levenberg–Marquardt did not converge ({reason})")]
    FitFailed {
        /// The fit.
        what: &'static str,
        /// The solver's termination reason.
        reason: &'static str,
    },
    /// An identification experiment did not behave as planned (e.g. the speed loop did not
    /// reach its reference).
    #[error("experiment `{experiment}` failed at t = {time} s: {reason}")]
    ExperimentFailed {
        /// The experiment.
        experiment: &'static str,
        /// Simulated time of the failure.
        time: f64,
        /// What went wrong.
        reason: &'static str,
    },
    /// An error of the plant simulation.
    #[error(transparent)]
    Dynamics(#[from] furuta_dynamics::DynamicsError),
    /// An error of the friction models.
    #[error(transparent)]
    Friction(#[from] friction_models::FrictionError),
}

/// Result alias of the crate.
pub type Result<T> = core::result::Result<T, EstimationError>;

/// `Ok(value)` if finite, else [`EstimationError::NonFiniteData`].
pub(crate) fn finite_data(what: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() { Ok(value) } else { Err(EstimationError::NonFiniteData { what, value }) }
}

/// `Ok(value)` if finite and `> 0`, else [`EstimationError::InvalidParameter`].
pub(crate) fn positive(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(EstimationError::InvalidParameter {
            name,
            value,
            reason: "must be positive and finite",
        })
    }
}
