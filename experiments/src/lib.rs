//! Work in progress.
#![deny(missing_docs)]
#![cfg_attr(test, allow(clippy::unwrap_used, clippy::expect_used))]

pub mod error;
pub mod metric;
pub mod output;
pub mod plot;

pub use error::{ExperimentError, Result};
