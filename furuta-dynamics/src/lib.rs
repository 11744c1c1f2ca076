//! The nonlinear Furuta pendulum with arm friction (SPEC §1): parameters (with the Lund
//! `lund-2002` preset), the equations of motion, analytic linearisations, a sampled-data
//! simulator that is stable for stiff friction, an adaptive Dormand–Prince integrator for
//! cross-checks, and seeded sensor/actuator models for the virtual lab.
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
//! | filtered static map, τ = 0.01 s, h = 1 ms, 20 s (`sim-static`) | **4** / 16 / 64 | 2.9e-6 / 1.1e-4 / 1.6e-5 |
//! | filtered static map, h = 1 ms, 5 s | **4** / 64 | 1.3e-4 / 8.4e-6 |
//! | LuGre σ0 = 1e5, h = 1 ms, 20 s | 1 / **4** | 3.5e-5 / 2.0e-5 |
//! | LuGre σ0 = 1e5, h = 1 ms, 5 s transient | **4** / 16 | 2.4e-4 / 2.2e-5 |
//! | LuGre σ0 = 1e6, h = 10 ms, 20 s / 5 s | **40** | 3.6e-6 / 8.6e-5 |
//!
//! References: 400 sub-steps (20 s runs), 64, 256 or 400 (5 s runs, tests). Arm reversals
//! with a discontinuous map inside the state update (`sim-static`) and sticking transients of
//! stiff bristles are resolved at first order, hence the slower convergence there: **for
//! `sim-static` use 64 sub-steps per 1 ms sample** (`with_max_substep(1e-3 / 64.0)`; the
//! filtered map is cheap). That closed loop is also sensitive — DOPRI5 at rtol 1e-8 / 1e-10 /
//! 1e-12 spreads its 5 s `J` by 1.4e-4, and its 5 s `J` still moves by 6.6e-5 between 1024
//! and 4096 sub-steps — so its figures are not monotone in the sub-step.
//!
//! Against the adaptive Dormand–Prince 5(4) integrator ([`dopri`], rtol 1e-11) over 2 s of
//! 1 ms samples, the largest state deviation is 1.9e-10 without friction (1 sub-step),
//! 8.7e-6 / 7.9e-9 with Dahl σ0 = 2 (1 / 10 sub-steps), 3.3e-7 with a smooth Coulomb
//! `tanh(v/0.05)` law and 8.8e-7 with a soft LuGre (σ0 = 50), both 10 sub-steps.
//!
//! Speed, one 1 ms sample in the LQ loop (`examples/sample_cost.rs`, 20 s runs, controller
//! included; on-CPU time from `/proc/thread-self/schedstat` and `valgrind --tool=callgrind`
//! instructions, which do not depend on the machine's load; before → after this scheme):
//!
//! | plant (default sub-steps) | on-CPU time | instructions |
//! | --- | --- | --- |
//! | no friction (4 → 1) | 558 → 135–150 ns | 3 681 → 937 |
//! | Dahl σ0 = 2 (4 → 1) | 1 210 → 155–175 ns | 6 776 → 1 094 |
//! | LuGre σ0 = 1e5 (4) | 1 806 → 1 680–1 910 ns | 9 607 → 8 059 |
//!
//! Criterion (`benches/step.rs`, wall time on a shared 2-core machine at load average 5–6, so
//! upper bounds; range over two runs, before → after): one 1 ms sample, no friction
//! 0.22–0.38 → 0.22–0.23 µs (1 sub-step), 1.09–1.36 → 0.74–0.79 µs (4); Dahl 0.65–0.69 →
//! 0.24–0.26 µs (1, now the default), 2.4–3.1 → 0.91–1.10 µs (4); LuGre σ0 = 1e5 1.15–1.40 →
//! 0.71 µs (1), 3.5–4.4 → 2.4–2.5 µs (4, the default). The whole 20 s `sim-dahl` loop
//! (`sim_dahl_20s/20000`, 20 000 samples, controller included) takes 4.2–5.0 ms wall time,
//! 3.1–3.5 ms on-CPU (the Dahl row above times 20 000).
//! The 0.25 µs target is met for Dahl (the `sim-dahl` loop) and no friction at their default
//! sub-steps; stiff LuGre remains about 2 µs per 1 ms sample (four implicit sub-steps of
//! about ten `exp` each).

//! # Energy
//!
//! `E = ½Jp θ̇² + ½(Ja + Jp sin²θ) φ̇² + γ cos θ θ̇ φ̇ + δ cos θ`, `dE/dt = τ φ̇ − bp θ̇²`.
//! For Dahl and LuGre the storage function `E + σ0 z²/2` never increases (for LuGre when
//! `σ2 > σ1 (fs − fc)/fc` and `|z(0)| ≤ fs/σ0`): with `a = σ0|v|/g(v)`,
//! `d/dt(E + σ0 z²/2) = −σ0 a z² − σ1 v² + σ1 a z v − σ2 v² ≤ −σ0 a z² − (σ2 − σ1 (fs−fc)/fc) v²`,
//! using `|a z| ≤ |v| fs/fc` on the invariant set `|z| ≤ fs/σ0`.
#![deny(missing_docs)]

pub mod dopri;
pub mod error;
pub mod linear;
pub mod model;
pub mod params;
pub mod sensors;
pub mod sim;
pub mod state;

pub use dopri::{DoPriOptions, DoPriStats};
pub use error::DynamicsError;
pub use linear::{LinearModel, linearize_position, linearize_velocity};
pub use model::{DEFAULT_MAX_SUBSTEP, Furuta, NONSTIFF_MAX_SUBSTEP};
pub use params::{FurutaParams, LumpedParams, PhysicalParams, PointMassParams};
pub use sensors::{Actuator, ActuatorParams, Measurement, SensorParams, Sensors};
pub use sim::SampledPlant;
pub use state::FurutaState;
