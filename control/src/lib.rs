//! Riccati equations on faer, LQ design, state-feedback controllers and friction
//! compensators for the Furuta-pendulum reproduction of "Friction Compensation by the use
//! of Friction Observer" (Lund 2004). Equation numbers refer to `docs/SPEC.md`.
//!
//! - [`riccati`]: reference CARE/DARE solvers on faer (`MatRef` in, `Mat` out), any number
//!   of states and inputs, O(n³): the scaled matrix-sign function (continuous) and structure-
//!   preserving doubling (discrete), refined by Newton–Kleinman / Hewer steps; generalised
//!   problems with descriptor `E` and cross term `S` ([`riccati::solve_care`],
//!   [`riccati::solve_dare`]); every answer is checked (relative residual ≤ 1e-10,
//!   asymptotically stable closed loop) or an error.
//! - [`lyapunov`]: Lyapunov, Stein and Sylvester equations for general coefficient
//!   matrices by Bartels–Stewart on a real Schur form, O(n³): [`lyapunov::lyap`]
//!   (`AX + XAᵀ + Q = 0`), [`lyapunov::dlyap`] (`AXAᵀ − X + Q = 0`), SciPy's conventions
//!   ([`lyapunov::solve_continuous_lyapunov`]: `AX + XAᵀ = Q`), [`lyapunov::solve_sylvester`],
//!   [`lyapunov::solve_stein`], and Gramians; checked (relative residual ≤ 1e-10), singular
//!   equations refused.
//! - [`lq`]: the nalgebra layer — [`lq::lqr`] / [`lq::dlqr`] for dynamic sizes and the
//!   allocation-light static single-input fast path [`lq::lqr_static`] /
//!   [`lq::dlqr_static`] (doubling on stack matrices, checked with the same residual and a
//!   Lyapunov stability certificate, falling back to the reference solver if a check fails),
//!   and the warm-started per-sample path [`lq::lqr_warm_static`] /
//!   [`lq::dlqr_warm_static`] (Newton–Kleinman / Hewer steps from the previous sample's `S`
//!   with an `N(N+1)/2`-unknown Lyapunov/Stein LU, the same check, the cold design as
//!   fallback).
//! - [`discretize`]: zero-order hold via the augmented matrix exponential (Padé [6/6] with
//!   scaling and squaring; a block-wise allocation-free variant for static sizes).
//! - [`weights`]: the thesis's LQ weights (SPEC §3.1).
//! - [`controller`]: the [`controller::Controller`] trait with fixed state feedback,
//!   per-sample velocity tracking (warm-started designs by default, with fallback
//!   statistics) and position/velocity mode switching.
//! - [`compensator`]: the [`compensator::Compensator`] trait with the compensators of
//!   SPEC §3.2 and the blocks they are made of.
//!
//! # Example
//!
//! The position-mode design of SPEC §1.2 (the thesis's printed Riccati solution):
//!
//! ```
//! use control::lq::lqr_static;
//! use control::weights::Weights;
//! use nalgebra::{Matrix4, Vector4};
//!
//! let (jp, ja, gamma, delta) = (0.003840221667, 0.003544330092, 0.002578625, 0.10325025);
//! let d = jp * ja - gamma * gamma;
//! let a = Matrix4::new(
//!     0.0, 1.0, 0.0, 0.0,
//!     ja * delta / d, 0.0, 0.0, 0.0,
//!     0.0, 0.0, 0.0, 1.0,
//!     -gamma * delta / d, 0.0, 0.0, 0.0,
//! );
//! let b = Vector4::new(0.0, -gamma / d, 0.0, jp / d);
//! let w = Weights::position();
//! let design = lqr_static(&a, &b, &w.q, w.r)?;
//! assert!((design.s[(0, 0)] - 40.5946).abs() < 1e-4);
//! assert!((design.gain[0] + 2.6042).abs() < 1e-4);
//! assert!(design.residual <= 1e-10);
//! # Ok::<(), control::ControlError>(())
//! ```
//!
//! # Performance
//!
//! Criterion estimates on the 2-core machine, `cargo bench -p control --bench riccati --bench
//! velocity -- --warm-up-time 1 --measurement-time 3`. "Earlier" is the idle machine (load
//! < 0.6; the † rows at load 8–13, after the O(n³) rewrite); "now" was measured on
//! 2026-12-15 07:42–07:46 UTC while other jobs' builds kept the load at 2.4–4.0, which
//! inflates criterion's estimates by up to 1.5–2× (it averages over preemptions: the same
//! `care/n=10` code measured 12.1 µs and 19.1 µs in two windows of that hour).
//!
//! | benchmark | what | earlier | now (load 2.4–4.0) |
//! | --- | --- | --- | --- |
//! | `care/4` | `lqr_static`, lund-2002 position model | 3.62 µs | 2.62 µs |
//! | `dare/4` | `dlqr_static`, same model at h = 10 ms | 3.24 µs | 1.95 µs |
//! | `care/10` | `lqr_static`, 10-state chain | 26.4 µs | 18.1 µs |
//! | `dare/10` | `dlqr_static`, 10-state chain | 32.1 µs | 27.7 µs |
//! | `care_reference/4` | `riccati::care` (faer API; now dispatched to the fixed-size path) | 166 µs† | 7.93 µs |
//! | `dare_reference/4` | `riccati::dare` (same) | 142 µs† | 10.9 µs |
//! | `care_reference/10` | `riccati::care` (same) | 450 µs† | 56.3 µs |
//! | `dare_reference/10` | `riccati::dare` (same) | 345 µs† | 60.6 µs |
//! | `velocity_design/3/cold_continuous` | `lqr_static`, velocity model at `φ̇_ref(3.7 s)` | 1.47 µs | 1.67 µs‡ |
//! | `velocity_design/3/warm_continuous` | `lqr_warm_static::<3, 6>` from the 1 ms earlier `S` (2 steps) | 0.705 µs | 0.922 µs‡ |
//! | `velocity_design/3/cold_discrete` | `dlqr_static`, same at h = 10 ms (ZOH precomputed) | 1.33 µs | 1.68 µs‡ |
//! | `velocity_design/3/warm_discrete` | `dlqr_warm_static::<3, 6>` from the 10 ms earlier `S` (2 steps) | 0.687 µs | 1.05 µs‡ |
//! | `velocity_run_20s/3/cold` | `VelocityTracking`, 20 s at h = 1 ms, cold designs | 30.0 ms | 33.3 ms‡ |
//! | `velocity_run_20s/3/warm` | the same run, warm-started designs (default, 1 step) | 10.04 ms | 17.8 ms‡ |
//!
//! † Re-measured after the O(n³) rewrite at load 8–13; the faer path then also estimated
//! the condition number and checked the residual on the original equation. `riccati::care`
//! / `dare` (and `solve_care` / `solve_dare`) now hand standard single-input problems with
//! n ≤ `FIXED_SIZE_MAX_STATES` = 10 to the fixed-size path and add the reference path's
//! diagnostics (see the crate README).
//! ‡ At load 3.6–3.9 (07:46 UTC). The warm-start code did not change, so these rows show
//! the load, not the code; at n = 3 the cold design's static doubling is one rank-one step
//! and then full ones. For comparison, the session's first measurement (06:55 UTC, load
//! 2–3, before these changes) gave `care/4` 5.52 µs, `dare/4` 4.86 µs, `care/10` 35.2 µs,
//! `dare/10` 43.4 µs, `care_reference/4` 72.9 µs, `care_reference/10` 256 µs,
//! `dare_reference/10` 205 µs.
//!
//! The reference solvers are O(n³) (see the crate README for figures up to n = 400
//! against SciPy).
//!
//! The 4-state designs meet the 10 µs target. Under load the same code measured 1.6–3x
//! slower. The controller warm-starts from the quadratic extrapolation in `φ̇0` of the last
//! three designs' `S`, and a step's predicted error is the next correction solved with its own
//! factorisation, so along the SPEC §5 sine every continuous sample takes one Newton–Kleinman
//! step (19 999 steps in 19 999 warm starts) and the discrete one 2001 Hewer steps in 1999,
//! with no fallback; this took the 20 s warm run from 19.4 ms to 16.1 ms (both under load
//! 3–4). From a plain previous `S` (the `warm_*` rows) two steps remain, 1.1 µs against
//! 0.9–1.0 µs before under the same load, because each step also predicts its error. The gain
//! differs from the cold design's by at most 2.0e-12 (continuous) / 2.3e-12 (discrete)
//! relative, as before (tested ≤ 1e-9 at every sample; `cargo run --release -p control
//! --example velocity_warm_start`, which also prints the steps per design).
#![deny(missing_docs)]

pub mod compensator;
pub mod controller;
pub mod discretize;
pub mod error;
pub mod lq;
pub mod lyapunov;
pub mod riccati;
pub mod weights;

/// The linear-algebra crate of the dense reference solvers ([`riccati`]: `MatRef` in, `Mat`
/// out), re-exported so that users name the same version (`control::faer::Mat`).
pub use faer;
/// The linear-algebra crate of the design layer ([`lq`], [`weights`], [`controller`]),
/// re-exported so that users name the same version (`control::nalgebra::Matrix4`).
pub use nalgebra;

pub use error::{ControlError, Equation, MatrixEquation, NoSolutionReason};

/// The README's examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
