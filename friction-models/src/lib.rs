//! Friction models for motion control, after the thesis "Friction Compensation by the use of
//! Friction Observer" (Lund 2004) and the corrected specification docs/SPEC.md §2.
//!
//! Every model implements [`FrictionModel`]: the force `F(v, state)` (opposing motion; a plant
//! applies `u − F`), the state derivative, an update [`FrictionModel::advance`] over a step with
//! the velocity held that is exact or unconditionally stable, and the steady state. Parameters
//! are validated once, by `XxxParams::check`, into a model type; a non-finite or non-physical
//! value is a [`FrictionError::InvalidParameter`] naming the model, the field and the value.
//!
//! | model | type | state |
//! | --- | --- | --- |
//! | none | [`NoFriction`] | – |
//! | Coulomb, viscous, Coulomb + viscous `fc sgn(v) + fv v` | [`CoulombViscous`] | – |
//! | stiction + Stribeck `g(v) sgn(v) + fv v`, `g = fc + (fs − fc) e^{−|v/vs|^δ}` | [`Stribeck`] | – |
//! | smooth sign `tanh(v/ε)` or `v/√(v² + ε²)` instead of `sgn(v)` | [`Regularised<M>`] | – |
//! | Karnopp stick/slip (via [`FrictionModel::force_with_applied`]) | [`Karnopp<M>`] | – |
//! | parameters per direction of motion | [`Directional<M>`] | – |
//! | static map through `1/(τ s + 1)` (`sim-static`) | [`Filtered<M>`] | filtered force |
//! | Dahl (thesis eq. 1–2) | [`Dahl`] | bristle `z` |
//! | LuGre, constant or velocity-dependent `σ1` | [`LuGre`] | bristle `z` |
//! | LuGre with Stribeck curve and `σ2` per direction (virtual lab) | [`AsymmetricLuGre`] | bristle `z` |
//! | any of the above, chosen at run time, dispatched by `match` | [`AnyFriction`] | as wrapped |
//!
//! The discontinuity of `sgn` at `v = 0`: [`Regularised`] smooths it (an ODE solver can step
//! through reversals, but the body creeps instead of sticking), [`Karnopp`] sticks inside a
//! velocity band by cancelling the applied force up to the break-away force, and the dynamic
//! models (Dahl, LuGre, [`Filtered`]) have a continuous force by construction.
//!
//! Dahl and LuGre advance the bristle by the exact solution with the velocity held
//! ([`bristle::advance_exact`], SPEC §2), which stays in `|z| ≤ fs/σ0` for any step and any
//! stiffness. [`LuGre::is_dissipative`] reports a sufficient passivity condition (derived in
//! its docs); the Canudas 1995 set does not satisfy it, and the tests show a velocity signal
//! for which that set returns more energy than it stored.
//!
//! The module [`golden`] runs the four LuGre experiments of Canudas de Wit et al. (1995)
//! (SPEC §2.1) and returns their time series. With the defaults (`examples/golden_summary.rs`):
//! presliding under a 1.425 N force cycle peaks at 46.5 µm with no gross sliding; the
//! frictional-lag loop area `∮F dv` grows from 5.2e-6 (ω = 1) to 4.8e-5 (ω = 10) and 9.4e-5
//! N·m/s (ω = 25); the break-away force falls with the force rate, from 1.457 N at 0.5 N/s to
//! 1.007 N at 50 N/s (as the 1995 paper reports); stick-slip with `k = 2 N/m` pulled at
//! 0.1 m/s has a period of 6.363 s.
//!
//! ```
//! use friction_models::{
//!     AnyFriction, CoulombViscousParams, FilteredParams, FrictionModel, LuGre, LuGreParams,
//! };
//!
//! let lugre = LuGreParams::canudas_1995().check()?;
//! // Hold 1 mm/s for 10 ms: the exact update is stable although σ0 = 1e5.
//! let z = lugre.advance(1e-3, 0.0, 1e-2);
//! assert!(z.abs() <= 1.5 / 1e5);
//! assert!(lugre.force(1e-3, z) > 0.0);
//! // Settled, the force is the Stribeck curve plus viscous friction.
//! let (z, f) = lugre.advance_with_force(1e-3, z, 1.0);
//! assert_eq!(z, lugre.steady_state(1e-3));
//! assert!((f - (lugre.stribeck_curve(1e-3) + 0.4e-3)).abs() < 1e-12);
//!
//! // The `sim-static` plant friction, picked at run time.
//! let map = CoulombViscousParams { coulomb: 0.1, viscous: 0.04 }.check()?;
//! let plant: AnyFriction = FilteredParams { map, time_constant: 0.01 }.check()?.into();
//! let state = plant.advance(1.0, 0.0, 0.05); // five time constants at 1 rad/s
//! assert!((plant.force(1.0, state) - 0.14).abs() < 0.14 * 0.01);
//! # let _ = LuGre::canudas_1995();
//! # Ok::<(), friction_models::FrictionError>(())
//! ```
//!
//! # Performance
//!
//! `benches/lugre_step.rs` (criterion medians), one step = exact bristle update + force, on
//! the 2-vCPU build machine (Intel Xeon) while idle (load < 0.6; wall time equals
//! on-CPU time there): `lugre_step/1` 16.18 ns, `lugre_step_any/1` 16.5 ns,
//! `lugre_step_separately/1` 20.88 ns, `dahl_step/1` 6.34 ns. The 30 ns target for LuGre is
//! met; the step costs two `exp` (Stribeck curve and bristle relaxation) and two divisions.
//! Under a load of about 10 the same code measured about 6x slower in wall time and 2.4–2.8x
//! slower in on-CPU time (`examples/step_cost.rs`).
#![deny(missing_docs)]

pub mod any;
pub mod asymmetric;
pub mod bristle;
mod check;
pub use check::{MAX_MAGNITUDE, MIN_MAGNITUDE};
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
pub use traits::{BristleModel, FrictionModel, NoFriction, StaticFriction};

/// The README's example, compiled and run as a doctest.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
