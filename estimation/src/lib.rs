//! Friction estimation and identification for the Furuta pendulum (thesis §5, SPEC §4).
//!
//! - [`FrictionEstimator`]: the friction torque from sampled `(θ, θ̇, φ, φ̇)` and the applied
//!   torque (SPEC §4.1), second-order accurate at the sample midpoint.
//! - [`Rls`]: recursive least squares generic over the regressor size, in Bierman's UD form
//!   (symmetric positive definite covariance by construction), with forgetting and a
//!   bounded-trace guard against covariance wind-up; [`RecursiveEstimator`] is the small
//!   trait all recursive identifiers implement.
//! - [`StaticIdentifier`]: `fc`, `fv` per direction and symmetric (SPEC §4.2).
//! - [`DahlIdentifier`]: the Dahl regression with the corrected recovery (SPEC §4.3);
//!   `fv = −δ'/α` by default (see [`dahl_id`] for why).
//! - [`LuGreIdentification`]: the staged LuGre identification on the simulated pendulum
//!   (SPEC §4.4), built from fits usable on user data: [`fit_stribeck`],
//!   [`fit_presliding_stiffness`], [`fit_lugre_dynamics`], each with a [`FitReport`] that says
//!   which parameters the data pin down (singular values of the relative-sensitivity
//!   Jacobian, standard errors).
//!
//! ```
//! use estimation::{FrictionEstimator, RecursiveEstimator, StaticIdentifier};
//! use friction_models::{CoulombViscousParams, FrictionModel};
//! use furuta_dynamics::{Furuta, FurutaParams, FurutaState};
//!
//! // The pendulum hanging down, the arm driven by a slow sinusoidal torque; friction
//! // fc = 0.1, fv = 0.04 to be identified from the measurements alone.
//! let friction = CoulombViscousParams { coulomb: 0.1, viscous: 0.04 }.check()?;
//! let plant = Furuta::new(FurutaParams::lund_2002(), friction);
//! let h = 1e-3;
//! let mut estimator = FrictionEstimator::new(*plant.params(), h)?;
//! let mut identifier = StaticIdentifier::new(0.01)?;
//! let mut x = FurutaState::at_rest(std::f64::consts::PI);
//! let mut u_prev = 0.0;
//! for k in 0..6000 {
//!     if let Some(f) = estimator.update(&x.mechanical(), u_prev) {
//!         identifier.update(&estimator.velocity(), f)?;
//!     }
//!     let u = 0.15 * (f64::from(k) * h * 2.0).sin();
//!     plant.step(&mut x, u, h, 4)?;
//!     u_prev = u;
//! }
//! let est = identifier.try_estimate()?.symmetric;
//! assert!((est.coulomb - 0.1).abs() < 5e-3, "{est:?}");
//! assert!((est.viscous - 0.04).abs() < 5e-3, "{est:?}");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Measured
//!
//! On noise-free closed-loop data of the thesis's scenarios (h = 1 ms, 20 s, tests
//! `tests/closed_loop.rs`): friction estimate within 1e-5 N·m of the truth; static map
//! (`sim-static` plant) within 0.6 % in both modes; Dahl (`σ0 = 2, fc = 0.1, fv = 0.04`)
//! within 0.7 %. Staged LuGre identification (`tests/lugre_identification.rs`): `fc, fs, vs,
//! σ2` within 3e-5 relative, `σ0` within 0.2 % (presliding slope) / 0.1 % (dynamic fit), `σ1`
//! within 0.2 %. Criterion `rls_update/4`: 22.1 ns per update (median on the idle 2-core
//! build machine, where wall time equals on-CPU time; target ≤ 50 ns); see README.
#![deny(missing_docs)]
#![cfg_attr(test, allow(clippy::unwrap_used, clippy::expect_used))]

pub mod axis_estimate;
pub mod axis_log;
pub mod dahl_id;
pub mod error;
#[cfg(feature = "furuta")]
pub mod friction_estimate;
pub mod identify;
#[cfg(feature = "furuta")]
pub mod lugre_id;
pub mod nls;
pub mod rls;
pub mod static_id;

/// The friction-models crate this one builds on, re-exported so that a user depending on
/// `estimation` alone names the same models.
pub use friction_models;
/// The plant crate the Furuta-specific parts build on (feature `furuta`), re-exported so that
/// a user depending on `estimation` alone names the same simulator.
#[cfg(feature = "furuta")]
pub use furuta_dynamics;
/// The linear-algebra crate of the public API (regressors, measurement vectors), re-exported
/// so that users name the same version (`estimation::nalgebra::Vector2`).
pub use nalgebra;

pub use axis_estimate::{AxisFrictionEstimator, EstimateFilter};
pub use axis_log::AxisLog;
pub use dahl_id::{
    DahlEstimate, DahlIdentification, DahlIdentifier, DahlRegression, DahlRegressionEstimate,
    ViscousRecovery,
};
pub use error::{EstimationError, Result};
#[cfg(feature = "furuta")]
pub use friction_estimate::{FrictionEstimator, NoEstimate};
pub use identify::{
    FitQuality, FrictionIdentification, FrictionModelKind, IdentifiedParameter, IdentifyOptions,
    Inertia, identify_friction, identify_friction_with,
};
#[cfg(feature = "furuta")]
pub use lugre_id::{IdentificationPlan, LuGreEstimate, LuGreIdentification, SpeedLoop};
pub use nls::{FitReport, StribeckFit, fit_lugre_dynamics, fit_presliding_stiffness, fit_stribeck};
pub use rls::{RecursiveEstimator, Rls, RlsParams};
pub use static_id::{CoulombViscousEstimate, StaticEstimate, StaticIdentifier};

/// The README's examples, compiled and run as doctests.
#[cfg(all(doctest, feature = "furuta"))]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
