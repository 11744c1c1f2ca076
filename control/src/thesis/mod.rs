//! What belongs to the reproduced thesis ("Friction Compensation by the use of Friction
//! Observer", Lund 2004) rather than to a general control library: its LQ weights, its
//! velocity-tracking and mode-switching controllers of the Furuta pendulum, and its
//! friction feedback. Built on the general tools of this crate ([`crate::lq`],
//! [`crate::controller`], [`crate::compensator`]).
//!
//! - [`Weights`]: `Weights::position()` = diag(100, 1, 5, 0.1), R = 70;
//!   `Weights::velocity()` = diag(100, 1, 10), R = 60 (SPEC §3.1).
//! - [`VelocityTracking`]: velocity mode, the design recomputed every sample at
//!   `φ̇0 = φ̇_ref(t_k)`, warm-started by default (SPEC §1.4, §5).
//! - [`ModeSwitching`]: velocity tracking that parks in position mode while the reference
//!   is held at zero.
//! - [`FrictionFeedback`]: the friction estimate through a saturation and a low pass.

mod compensator;
mod controller;
mod weights;

pub use crate::thesis::compensator::FrictionFeedback;
pub use crate::thesis::controller::{Design, DesignStats, Mode, ModeSwitching, VelocityTracking};
pub use crate::thesis::weights::Weights;
