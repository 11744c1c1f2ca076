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
    /// A sample of a log is unusable (non-finite, time not increasing).
    #[error("log sample {index} (0-based), column `{column}` = {value}: {reason}")]
    InvalidLog {
        /// The sample's index (0-based, the header not counted).
        index: usize,
        /// The column (`t`, `u`, `x`, `v`).
        column: &'static str,
        /// The offending value.
        value: f64,
        /// What is wrong.
        reason: &'static str,
    },
    /// The log's velocity column is not the derivative of its position column (a unit
    /// mistake such as degrees against radians, rpm against rad/s, or a wrong column).
    #[error(
        "the velocity column is not the derivative of the position column: ∫v dt = {scale:.4} × Δx          over the log (largest mismatch in the window starting at sample {index}); check the units          and the column mapping"
    )]
    VelocityNotDerivative {
        /// Least-squares scale of the integrated velocity against the position increments (1
        /// for a consistent log).
        scale: f64,
        /// First sample of the window with the largest mismatch.
        index: usize,
    },
    /// The data cannot determine what was asked (too few distinct velocity levels, no
    /// acceleration content for the inertia, ...).
    #[error("{what}: {reason}")]
    NotIdentifiable {
        /// What could not be identified.
        what: &'static str,
        /// Why, in the data's terms.
        reason: String,
    },
    /// A fit's design matrix is singular or too ill-conditioned to solve.
    #[error("{what}: singular design (condition number {condition:e}): {reason}")]
    SingularDesign {
        /// The fit.
        what: &'static str,
        /// Condition number of the (scaled) design.
        condition: f64,
        /// Which parameters cannot be separated.
        reason: &'static str,
    },
    /// An error of the plant simulation (feature `furuta`).
    #[cfg(feature = "furuta")]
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
