//! Work in progress.
#![deny(missing_docs)]
#![cfg_attr(test, allow(clippy::unwrap_used, clippy::expect_used))]

pub mod cli;
pub mod compensation;
pub mod config;
pub mod error;
pub mod lab;
pub mod lugre_track;
pub mod metric;
pub mod modes;
pub mod output;
pub mod plot;
pub mod registry;
pub mod report;
pub mod result;
pub mod scenario;
pub mod sim;
pub mod spec;
pub mod study;

pub use error::{ExperimentError, Result};
