//! The crate's error type.

use friction_models::FrictionError;

/// Errors of the furuta-dynamics crate.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DynamicsError {
    /// A parameter is non-finite or outside its physical range.
    #[error("parameter `{name}` = {value} is invalid: {reason}")]
    InvalidParameter {
        /// The parameter's field name.
        name: &'static str,
        /// The rejected value.
        value: f64,
        /// Why it was rejected.
        reason: &'static str,
    },
    /// A parameter asks for something the crate was built without (e.g. random sensor noise
    /// without the `noise` feature).
    #[error("parameter `{name}` = {value} needs the crate feature `{feature}`")]
    FeatureRequired {
        /// The Cargo feature to enable.
        feature: &'static str,
        /// The parameter's field name.
        name: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// The inertia matrix would not be positive definite: `Jp·Ja ≤ γ²`.
    #[error(
        "inertia matrix not positive definite: jp·ja = {jp_ja} must exceed gamma² = {gamma_squared}"
    )]
    SingularInertia {
        /// The product `Jp·Ja`.
        jp_ja: f64,
        /// The square of the coupling `γ²`.
        gamma_squared: f64,
    },
    /// An integration step was asked with a bad step length or sub-step count.
    #[error("invalid step: h = {h}, substeps = {substeps} (need finite h > 0 and substeps ≥ 1)")]
    InvalidStep {
        /// The requested sample period.
        h: f64,
        /// The requested number of sub-steps.
        substeps: usize,
    },
    /// The simulation produced a non-finite value.
    #[error(
        "non-finite state at t = {time} s into the step: (θ, θ̇, φ, φ̇, z) = ({theta}, {theta_dot}, {phi}, {phi_dot}, {friction_state})"
    )]
    NonFinite {
        /// Time since the start of the integration call at which it was detected.
        time: f64,
        /// Pendulum angle.
        theta: f64,
        /// Pendulum angular velocity.
        theta_dot: f64,
        /// Arm angle.
        phi: f64,
        /// Arm angular velocity.
        phi_dot: f64,
        /// Friction model state.
        friction_state: f64,
    },
    /// The adaptive integrator could not meet its tolerance.
    #[error("adaptive integrator failed at t = {time}: step size {step} below the minimum")]
    StepSizeUnderflow {
        /// The time reached.
        time: f64,
        /// The rejected step size.
        step: f64,
    },
    /// The adaptive integrator used up its step budget.
    #[error("adaptive integrator exceeded {max_steps} steps at t = {time}")]
    TooManySteps {
        /// The time reached.
        time: f64,
        /// The step budget.
        max_steps: usize,
    },
    /// An error of the friction model below.
    #[error(transparent)]
    Friction(#[from] FrictionError),
}

/// Result alias of the crate.
pub type Result<T> = core::result::Result<T, DynamicsError>;

pub(crate) fn finite(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(DynamicsError::InvalidParameter { name, value, reason: "must be finite" })
    }
}

pub(crate) fn positive(name: &'static str, value: f64) -> Result<f64> {
    finite(name, value)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(DynamicsError::InvalidParameter { name, value, reason: "must be positive" })
    }
}

pub(crate) fn non_negative(name: &'static str, value: f64) -> Result<f64> {
    finite(name, value)?;
    if value >= 0.0 {
        Ok(value)
    } else {
        Err(DynamicsError::InvalidParameter { name, value, reason: "must be non-negative" })
    }
}
