//! Riccati equations on faer, LQ design, state-feedback controllers and friction compensators.
#![deny(missing_docs)]

pub mod error;
pub mod riccati;

pub use error::{ControlError, Equation, NoSolutionReason};
pub mod compensator;
pub mod controller;
pub mod discretize;
pub mod lq;
pub mod weights;
