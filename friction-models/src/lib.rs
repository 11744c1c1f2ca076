//! Friction models for motion control: static maps (Coulomb, viscous, Stribeck), and the
//! dynamic Dahl and LuGre models with a bristle update that is stable for any step.
//!
//! Every model implements [`FrictionModel`]. Parameters are validated once, by `check`, into
//! a model type; invalid values are a [`FrictionError`] naming the field.
//!
//! ```
//! use friction_models::{FrictionModel, LuGreParams};
//!
//! let lugre = LuGreParams::canudas_1995().check()?;
//! // Hold 1 mm/s for 10 ms: the exact update is stable although σ0 = 1e5.
//! let z = lugre.advance(1e-3, 0.0, 1e-2);
//! assert!(z.abs() <= 1.5 / 1e5);
//! let f = lugre.force(1e-3, z);
//! assert!(f > 0.0);
//! # Ok::<(), friction_models::FrictionError>(())
//! ```
#![deny(missing_docs)]

pub mod any;
pub mod asymmetric;
pub mod bristle;
mod check;
pub mod dahl;
pub mod directional;
pub mod error;
pub mod filtered;
pub mod golden;
pub mod karnopp;
pub mod lugre;
pub mod regularised;
pub mod static_map;
pub mod traits;

pub use any::AnyFriction;
pub use asymmetric::{AsymmetricLuGre, AsymmetricLuGreParams};
pub use dahl::{Dahl, DahlParams};
pub use directional::Directional;
pub use error::FrictionError;
pub use filtered::{Filtered, FilteredParams};
pub use karnopp::{Karnopp, KarnoppParams};
pub use lugre::{LuGre, LuGreParams, MicroDamping};
pub use regularised::{Regularisation, Regularised, RegularisedParams};
pub use static_map::{CoulombViscous, CoulombViscousParams, Stribeck, StribeckParams};
pub use traits::{FrictionModel, NoFriction, StaticFriction};
