//! The nonlinear Furuta pendulum with arm friction (SPEC §1): parameters (with the Lund
//! `lund-2002` preset), the equations of motion, analytic linearisations, a sampled-data
//! simulator that is stable for stiff friction, an adaptive Dormand–Prince integrator for
//! cross-checks, and seeded sensor/actuator models for the virtual lab; beside it a single
//! rotary or linear axis `J a = u − F` with any friction model ([`axis`], stepped by the same
//! scheme) and its sensors ([`axis_sensors`]).
//!
//! Features: `noise` (default) — seeded Gaussian measurement noise in [`Sensors`] (pulls
//! `rand`, `rand_chacha`, `rand_distr`; without it the sensors quantise and offset only and a
//! non-zero noise level is [`DynamicsError::FeatureRequired`]); `serde` — `Serialize` /
//! `Deserialize` with unknown fields rejected on the parameter types, [`FurutaParams`]
//! through [`LumpedParams::check`].
//!
//! Input convention: `u` is the motor torque; the friction `F` of a
//! [`friction_models::FrictionModel`] acts against it, the arm sees `τ = u − F`.
//!
//! ```
//! use friction_models::DahlParams;
//! use furuta_dynamics::{Furuta, FurutaParams, FurutaState, SampledPlant};
//!
//! let dahl = DahlParams { sigma0: 2.0, coulomb: 0.1, viscous: 0.04 }.check()?;
//! let plant = Furuta::new(FurutaParams::lund_2002(), dahl);
//! let mut x = FurutaState::at_rest(0.1); // 0.1 rad from upright
//! for _ in 0..100 {
//!     plant.step_sample(&mut x, 0.0, 1e-3)?; // 1 ms samples, zero-order hold
//! }
//! assert!(x.theta > 0.1); // upright is unstable: the pendulum falls
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Numerical scheme and measured accuracy
//!
//! [`Furuta::step`] (module [`sim`]) splits each sample into sub-steps. A sub-step over which
//! the friction is smooth and non-stiff — a cheap test: the eigenvalue bound of the friction
//! loop's Jacobian times the sub-step is at most 0.5 at its start and end, and the arm
//! velocity keeps its sign — is classical RK4 on the full five-state ODE (fourth order,
//! verified by a convergence test; one friction evaluation per stage). Every other sub-step (stiff bristles, reversals, sticking,
//! Coulomb jumps, Karnopp's stick band) solves for the friction torque held over the sub-step
//! implicitly, integrates the mechanics by RK4 and advances the bristle with the friction
//! model's exact update: second order with smooth friction and stable for any bristle
//! stiffness (tested with `σ0 = 1e6` at `h = 10 ms`, one sub-step per sample). Both share
//! one `sin_cos` per sub-step.
//!
//! The default sub-step is chosen per plant by [`Furuta::new`] from a probe of the friction
//! model: [`NONSTIFF_MAX_SUBSTEP`] = 1 ms when the friction is smooth and non-stiff at that
//! sub-step (no friction, viscous, Dahl σ0 = 2: one sub-step per 1 ms sample), otherwise
//! [`DEFAULT_MAX_SUBSTEP`] = 0.25 ms (Coulomb maps, Karnopp, filtered maps, stiff LuGre:
//! 4 sub-steps per sample at `h = 1 ms`, 40 at `h = 10 ms`).
//!
//! Measured (closed loop under the SPEC §1.2 LQ gain from θ = 0.1; tests in
//! `tests/integrator.rs`, example `convergence_study`; **bold** = the default):
//!
//! | case | sub-steps per sample | relative error of `J` |
//! | --- | --- | --- |
//! | Dahl σ0 = 2, h = 1 ms, 20 s (SPEC §5.1 `sim-dahl`) | **1** / 4 | 2.5e-8 / 2.7e-9 |
//! | no friction, h = 1 ms, 5 s | **1** | 9.5e-11 |
//! | filtered static map, τ = 0.01 s, h = 1 ms, 20 s (`sim-static`) | **4** / 16 / 64 | 9.3e-5 / 1.6e-4 / 2.4e-5 |
//! | filtered static map, h = 1 ms, 5 s | **4** / 64 | 1.3e-4 / 9.6e-6 |
//! | LuGre σ0 = 1e5, h = 1 ms, 20 s | 1 / **4** / 16 | 1.5e-5 / 2.9e-5 / 3.5e-6 |
//! | LuGre σ0 = 1e5, h = 1 ms, 5 s transient | **4** / 16 / 64 | 1.0e-4 / 1.2e-5 / 8.7e-8 |
//! | LuGre σ0 = 1e5, h = 1 ms, 20 s stick-slip, vs DOPRI5 | 1 / 2 / **4** / 16 / 64 | 3.0e-5 / 1.1e-5 / 1.3e-5 / 2.3e-6 / 2.4e-9 |
//! | LuGre σ0 = 1e6, h = 1 ms, 20 s stick-slip, vs DOPRI5 | 1 / **4** | 1.8e-5 / 5.7e-6 |
//! | LuGre σ0 = 1e6, h = 10 ms, 20 s / 5 s | **40** | 1.7e-5 / 4.5e-5 |
//!
//! References: 400 sub-steps (20 s runs), 64, 256 or 400 (5 s runs, tests), or DOPRI5 at
//! rtol 1e-10 (stick-slip: a ±0.05 N·m disturbance switching every 0.5 s). **Very stiff
//! bristles need only one sub-step per 1 ms sample** (`with_max_substep(1e-3)`: LuGre
//! σ0 ≥ 1e5 within 1e-4 of DOPRI5 at a quarter of the cost); the default stays at 0.25 ms
//! because moderately stiff bristles need it (σ0 = 30 N·m/rad of the experiments' LuGre
//! track: 8e-4 at one sub-step, below 1e-5 at four). Arm reversals with a discontinuous map
//! inside the state update (`sim-static`) are resolved at first order, hence the slower
//! convergence there: **for `sim-static` use 64 sub-steps per 1 ms sample**
//! (`with_max_substep(1e-3 / 64.0)`; the filtered map is cheap). That closed loop is also
//! sensitive — DOPRI5 at rtol 1e-8 / 1e-10 / 1e-12 spreads its 5 s `J` by 1.4e-4 — so its
//! figures are not monotone in the sub-step.
//!
//! Against the adaptive Dormand–Prince 5(4) integrator ([`dopri`], rtol 1e-11) over 2 s of
//! 1 ms samples, the largest state deviation is 1.9e-10 without friction (1 sub-step),
//! 8.7e-6 / 7.9e-9 with Dahl σ0 = 2 (1 / 10 sub-steps), 3.3e-7 with a smooth Coulomb
//! `tanh(v/0.05)` law and 8.8e-7 with a soft LuGre (σ0 = 50), both 10 sub-steps.
//!
//! Speed, one 1 ms sample in the LQ loop with stick and slip, controller included
//! (`benches/step.rs`, criterion medians on the idle 2-core machine, where wall time equals
//! the on-CPU time that `examples/sample_cost.rs` reads from `/proc/thread-self/schedstat`):
//!
//! | plant | 1 sub-step | 4 sub-steps |
//! | --- | --- | --- |
//! | no friction | **75 ns** | 290 ns |
//! | Dahl σ0 = 2 | **90 ns** | 319 ns |
//! | LuGre σ0 = 1e5 | 206 ns | **792 ns** |
//!
//! The whole 20 s `sim-dahl` loop (`sim_dahl_20s/20000`) takes 1.66 ms. The 0.25 µs target is
//! met by Dahl at its default and by LuGre σ0 = 1e5 at one sub-step (accurate to 3e-5 … 7e-5
//! on `J`, see above). Earlier figures (machine at load 5–10) were 2–3× higher.

//! # Energy
//!
//! `E = ½Jp θ̇² + ½(Ja + Jp sin²θ) φ̇² + γ cos θ θ̇ φ̇ + δ cos θ`, `dE/dt = τ φ̇ − bp θ̇²`.
//! For Dahl and LuGre the storage function `E + σ0 z²/2` never increases (for LuGre when
//! `σ2 > σ1 (fs − fc)/fc` and `|z(0)| ≤ fs/σ0`): with `a = σ0|v|/g(v)`,
//! `d/dt(E + σ0 z²/2) = −σ0 a z² − σ1 v² + σ1 a z v − σ2 v² ≤ −σ0 a z² − (σ2 − σ1 (fs−fc)/fc) v²`,
//! using `|a z| ≤ |v| fs/fc` on the invariant set `|z| ≤ fs/σ0`.
#![deny(missing_docs)]

pub mod axis;
pub mod axis_sensors;
pub mod dopri;
pub mod error;
pub mod linear;
pub mod model;
pub mod params;
pub mod sensors;
pub mod sim;
pub mod state;

/// The friction-models crate this one builds on, re-exported so that a user depending on
/// `furuta-dynamics` alone names the same models (`furuta_dynamics::friction_models::DahlParams`).
pub use friction_models;
/// The linear-algebra crate of the public API (state vectors, linearisations), re-exported so
/// that users name the same version (`furuta_dynamics::nalgebra::Vector4`).
pub use nalgebra;

pub use axis::{Axis, AxisParams, AxisState};
pub use axis_sensors::{AxisMeasurement, AxisSensorParams, AxisSensors};
pub use dopri::{DoPriOptions, DoPriStats};
pub use error::DynamicsError;
pub use linear::{LinearModel, linearize_position, linearize_velocity};
pub use model::{DEFAULT_MAX_SUBSTEP, Furuta, NONSTIFF_MAX_SUBSTEP};
pub use params::{FurutaParams, LumpedParams, PhysicalParams, PointMassParams};
pub use sensors::{Actuator, ActuatorParams, Measurement, SensorParams, Sensors};
pub use sim::SampledPlant;
pub use state::FurutaState;

/// The README's examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
