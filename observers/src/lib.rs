//! Friction observers for friction compensation (thesis §3, SPEC §3.3): the Dahl and LuGre
//! observers with the correction terms of Theorems 3.1 and 3.2, and, for comparison, a
//! model-free disturbance observer and an adaptive LuGre observer that also estimates the
//! friction level.
//!
//! Every observer implements [`FrictionObserver`]: `estimate` gives `F̂_k` for the control
//! `u_k = v_k + F̂_k`, `update` advances the state over the sample with the inputs held (the
//! sample timing is documented on the trait). The dynamic-model observers advance the
//! bristle estimate by the exact solution with the correction held, so they are stable for
//! any sample period and any stiffness.
//!
//! Which signals enter the correction for an LQ-controlled plant such as the Furuta pendulum
//! — the passive output `y = 2BᵀSx = −2Rv` and the state-feedback output `v` — and what the
//! gain `k` means in physical units is derived in [`lq`].
//!
//! | observer | model | reads |
//! | --- | --- | --- |
//! | [`BristleObserver<M>`] | any [`friction_models::BristleModel`] `M` | velocity, and `y` or `v` per [`Gain`] |
//! | [`DahlObserver`] = `BristleObserver<Dahl>` | thesis eq. 12–13 | velocity, and `y` or `v` per [`Gain`] |
//! | [`LuGreObserver`] = `BristleObserver<LuGre>` | thesis eq. 10–11 | velocity, and `y` or `v` per [`Gain`] |
//! | [`DisturbanceObserver`] | `J ω̇ = u − d` | velocity, applied torque |
//! | [`AdaptiveLuGreObserver`] | `F = θ(σ0z + σ1ż) + σ2v` | velocity, `y` |
//!
//! ```
//! use friction_models::DahlParams;
//! use observers::{DahlObserverParams, FrictionObserver, Gain, ObserverInput};
//!
//! let friction = DahlParams { sigma0: 2.0, coulomb: 0.1, viscous: 0.04 };
//! let mut observer = DahlObserverParams { friction, gain: Gain::Control { k: 15.0 } }.check()?;
//! let h = 1e-3;
//! // The arm turns at 0.5 rad/s and the state feedback asks for no torque: the observer,
//! // started at ẑ = 0, settles on the sliding friction fc + fv v.
//! let input = ObserverInput { velocity: 0.5, control: 0.0, ..ObserverInput::default() };
//! for _ in 0..2000 {
//!     let f_hat = observer.estimate(&input); // used in u_k = v_k + F̂_k
//!     assert!(f_hat.is_finite());
//!     observer.update(&input, h)?;
//! }
//! assert!((observer.estimate(&input) - (0.1 + 0.04 * 0.5)).abs() < 1e-6);
//! # Ok::<(), observers::ObserverError>(())
//! ```
//!
//! # Performance
//!
//! Criterion medians, `benches/update.rs`, `cargo bench -p observers --bench update --
//! --warm-up-time 1 --measurement-time 3`, on the 2-core build machine while idle (load < 0.6;
//! wall time equals on-CPU time there):
//!
//! | benchmark | time per call |
//! | --- | --- |
//! | `dahl_observer_update/1` | 10.8 ns |
//! | `dahl_observer_sample/1` (estimate + update) | 13.9 ns |
//! | `lugre_observer_update/1` (Canudas 1995, `v ≈ vs`) | 18.85 ns |
//! | `lugre_observer_sample/1` | 28.0 ns |
//! | `lugre_observer_sample_underflow/1` (`v = 300 vs`) | 24.0 ns |
//! | `adaptive_lugre_observer_sample/1` | 30.9 ns |
//! | `disturbance_observer_sample/2` | 15.3 ns |
//!
//! The LuGre observer update meets its 40 ns target. Under a load of about 8 the same code
//! measured 4–10x slower in wall time (the benchmark got 42–49 % of a core).
//!
//! The LuGre update costs two transcendental calls (the Stribeck `exp` and the exact update's
//! `exp_m1`) against one for Dahl. Far above the Stribeck velocity `exp(−(v/vs)²)` underflows
//! (libm's slow path); on the idle machine that sample is nonetheless not slower than the
//! normal one (24.0 against 28.0 ns; under load it had measured 251 against 148 ns).
//! `friction_models`'s Stribeck curve could skip the `exp` there.
#![deny(missing_docs)]

pub mod adaptive;
pub mod bristle;
pub mod dahl;
pub mod disturbance;
pub mod error;
pub mod gain;
pub mod lq;
pub mod lugre;
pub mod traits;

/// The friction-models crate this one builds on, re-exported so that a user depending on
/// `observers` alone names the same models (`observers::friction_models::DahlParams`).
pub use friction_models;
/// The linear-algebra crate of the public API ([`lq`]), re-exported so that users name the
/// same version (`observers::nalgebra::Vector4`).
pub use nalgebra;

pub use adaptive::{AdaptiveLuGreObserver, AdaptiveLuGreObserverParams};
pub use bristle::BristleObserver;
pub use dahl::{DahlObserver, DahlObserverParams};
pub use disturbance::{DisturbanceObserver, DisturbanceObserverParams};
pub use error::ObserverError;
pub use gain::Gain;
pub use lugre::{LuGreObserver, LuGreObserverParams};
pub use traits::{FrictionObserver, ObserverInput};

/// The README's examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
