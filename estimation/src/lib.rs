//! Friction estimation and identification (thesis §5, SPEC §4).
#![deny(missing_docs)]
#![cfg_attr(test, allow(clippy::unwrap_used, clippy::expect_used))]

pub mod dahl_id;
pub mod error;
pub mod friction_estimate;
pub mod lugre_id;
pub mod nls;
pub mod rls;
pub mod static_id;

pub use dahl_id::{
    DahlEstimate, DahlIdentification, DahlIdentifier, DahlRegression, DahlRegressionEstimate,
    ViscousRecovery,
};
pub use error::{EstimationError, Result};
pub use friction_estimate::{FrictionEstimator, NoEstimate};
pub use lugre_id::{IdentificationPlan, LuGreEstimate, LuGreIdentification, SpeedLoop};
pub use nls::{FitReport, StribeckFit, fit_lugre_dynamics, fit_presliding_stiffness, fit_stribeck};
pub use rls::{RecursiveEstimator, Rls, RlsParams};
pub use static_id::{CoulombViscousEstimate, StaticEstimate, StaticIdentifier};
