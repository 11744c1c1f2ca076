//! Linear-quadratic control on faer and nalgebra: Riccati, Lyapunov and Sylvester
//! equations, LQ design, zero-order hold, sampled controllers and friction compensators.
//! Built for (and beyond) the 2004 Lund thesis "Friction Compensation by the use of Friction
//! Observer"; equation numbers refer to `docs/SPEC.md`.
//!
//! # The functions, as python-control and MATLAB name them
//!
//! | python-control / MATLAB | here | returns |
//! | --- | --- | --- |
//! | `K, S, E = lqr(A, B, Q, R[, N])` | [`lqr`], [`lq::lqr_cross`] | [`Lqr`] `{ k, s, e, .. }` |
//! | `K, S, E = dlqr(A, B, Q, R[, N])` | [`dlqr`], [`lq::dlqr_cross`] | [`Lqr`] |
//! | `X, L, G = care(A, B, Q, R, S, E)` (MATLAB `icare`) | [`care`]; [`riccati::solve_care`] with `S`, `E` | [`RiccatiSolution`] `{ x, l, g, .. }` |
//! | `X, L, G = dare(A, B, Q, R, S, E)` (MATLAB `idare`) | [`dare`]; [`riccati::solve_dare`] | [`RiccatiSolution`] |
//! | `X = lyap(A, Q)`, `X = dlyap(A, Q)` | [`lyap`], [`dlyap`] (and Sylvester, Stein, Gramians in [`lyapunov`]) | [`lyapunov::LyapunovSolution`] `{ x, .. }` |
//! | `lyap(A, Q, None, E)`, `dlyap(A, Q, None, E)` | [`lyapunov::lyap_descriptor`], [`lyapunov::dlyap_descriptor`] | [`lyapunov::LyapunovSolution`] |
//! | `c2d(sys, h, 'zoh')` | [`c2d`] on `(A, B)` | `(A_d, B_d)` |
//! | `c2d(sys, h, method)`, SciPy `cont2discrete` (`zoh`, `foh`, `impulse`, `bilinear`/`tustin`, `euler`, `backward_diff`, `gbt`) | [`discretize::c2d_state_space`] with [`discretize::Discretisation`] | [`discretize::DiscreteStateSpace`] `{ a, b, c, d }` |
//!
//! Matrices go in through [`AsMatRef`]: faer `Mat`/`MatRef`, nalgebra `DMatrix`/`SMatrix`
//! or an `f64` (a scalar `R` for one input), borrowed without copying; they come out as
//! faer [`faer::Mat`] ([`matrix::to_nalgebra`] converts). Every function has a `_with`
//! form taking its options. Results keep python-control's names and
//! `into_tuple()` gives its order; every design answers [`ClosedLoopPoles`]. Every answer
//! is checked (relative residual ≤ 1e-10, a stable closed loop) or a typed
//! [`ControlError`], never a panic or a silent NaN.
//!
//! # Modules
//!
//! General tools, lowest layer first: [`matrix`] (the input trait), [`error`],
//! [`lyapunov`] (Bartels–Stewart on a real Schur form), [`riccati`] (matrix sign function /
//! structure-preserving doubling with Newton refinement and exact line search; descriptor
//! and cross term; the maximal solution on request), [`lq`] (LQ design, and the
//! allocation-light fixed-size path `lqr_static` / `lqr_warm_static` on stack matrices for
//! per-sample designs), [`discretize`] (`expm`, ZOH and
//! SciPy's other `cont2discrete` methods), [`controller`] (the [`Controller`]
//! trait, state feedback), [`compensator`] (the [`Compensator`] trait, PI, static maps,
//! low pass, saturation, dead zone). The thesis's own weights, controllers and friction
//! feedback are in [`thesis`]. Benchmarks and their log: `control/benches/README.md`.
//!
//! # Example
//!
//! ```
//! use control::faer::mat;
//! use control::{ClosedLoopPoles, Lqr, dlqr, lqr};
//!
//! // A double integrator with Q = I and a scalar R (python-control: `lqr(A, B, Q, 1)`).
//! let a = mat![[0.0, 1.0], [0.0, 0.0]];
//! let b = mat![[0.0], [1.0]];
//! let q = mat![[1.0, 0.0], [0.0, 1.0]];
//! let design = lqr(&a, &b, &q, 1.0)?;
//! assert!((design.k[(0, 1)] - 3f64.sqrt()).abs() < 1e-12);
//! assert!(design.closed_loop_poles()?.iter().all(|p| p.re < 0.0));
//!
//! // The same plant sampled at h = 0.1 s, designed in discrete time; (K, S, E) as a tuple.
//! let (ad, bd) = control::c2d(&a, &b, 0.1)?;
//! let (k, s, e) = dlqr(&ad, &bd, &q, 1.0)?.into_tuple();
//! assert_eq!((k.nrows(), k.ncols(), s.nrows()), (1, 2, 2));
//! assert!(e.iter().all(|p| p.norm() < 1.0));
//! # let _: Lqr = lqr(&a, &b, &q, 1.0)?;
//! # Ok::<(), control::ControlError>(())
//! ```
#![deny(missing_docs)]

mod check;
pub mod compensator;
pub mod controller;
pub mod discretize;
pub mod error;
pub mod lq;
pub mod lyapunov;
pub mod matrix;
pub mod riccati;
mod stack;
pub mod thesis;

/// The thesis's LQ weights, now [`thesis::Weights`]; kept at this path for existing code.
#[doc(hidden)]
pub mod weights {
    pub use crate::thesis::Weights;
}

/// The linear-algebra crate of the dynamic-size API (`Mat` out, [`AsMatRef`] in),
/// re-exported so that users name the same version (`control::faer::Mat`).
pub use faer;
/// The linear-algebra crate of the fixed-size path ([`lq::lqr_static`], [`controller`]),
/// re-exported so that users name the same version (`control::nalgebra::Matrix4`).
pub use nalgebra;

pub use compensator::Compensator;
pub use controller::Controller;
pub use discretize::c2d;
pub use error::{ControlError, Equation, MatrixEquation, NoSolutionReason};
pub use lq::{ClosedLoopPoles, Lqr, dlqr, lqr};
pub use lyapunov::{dlyap, lyap};
pub use matrix::AsMatRef;
pub use riccati::{RiccatiSolution, care, dare};

/// The README's examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
