//! The crate's error type.

/// Errors of the friction-models crate.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FrictionError {
    /// A parameter is non-finite or outside its physical range.
    #[error("{model}: parameter `{name}` = {value} is invalid: {reason}")]
    InvalidParameter {
        /// The model whose parameter set was rejected.
        model: &'static str,
        /// The parameter's field name.
        name: &'static str,
        /// The rejected value.
        value: f64,
        /// Why it was rejected.
        reason: &'static str,
    },
}

/// Result alias of the crate.
pub type Result<T> = core::result::Result<T, FrictionError>;
