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
//! | [`DahlObserver`] | thesis eq. 12–13 | velocity, and `y` or `v` per [`Gain`] |
//! | [`LuGreObserver`] | thesis eq. 10–11 | velocity, and `y` or `v` per [`Gain`] |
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
//! One `estimate` + `update` (criterion, `benches/update.rs`, this machine): see the crate
//! README for the measured figures.
#![deny(missing_docs)]

pub mod adaptive;
pub mod dahl;
pub mod disturbance;
pub mod error;
pub mod gain;
pub mod lq;
pub mod lugre;
pub mod traits;

pub use adaptive::{AdaptiveLuGreObserver, AdaptiveLuGreObserverParams};
pub use dahl::{DahlObserver, DahlObserverParams};
pub use disturbance::{DisturbanceObserver, DisturbanceObserverParams};
pub use error::ObserverError;
pub use gain::Gain;
pub use lugre::{LuGreObserver, LuGreObserverParams};
pub use traits::{FrictionObserver, ObserverInput};
