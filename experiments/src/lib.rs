//! The experiments of the 2004 Lund thesis "Friction Compensation by the use of Friction
//! Observer" on the simulated Furuta pendulum: every scenario of SPEC §5 (simulation and a
//! virtual lab), the penalty `J` of SPEC §6, the outputs of SPEC §7, the `furuta` CLI and the
//! library behind `cargo xtask run-all`.
//!
//! - [`spec::ScenarioSpec`] describes a run completely (plant, friction, mode, design,
//!   compensator, sensors, actuator, horizon, seed); [`registry`] builds the thesis's ids
//!   from it, [`config`] reads user scenarios from TOML.
//! - [`scenario::run`] composes the components of the other crates (furuta-dynamics plant,
//!   control designs and compensators, estimation's §4.1 estimator and RLS identifiers,
//!   observers' Dahl observer) and runs the thesis's two-run procedure for identified
//!   scenarios.
//! - [`sim::ClosedLoop`] is the generic sampled-data loop (timing in its docs);
//!   [`metric`] the `J` accumulator and the divergence rule.
//! - [`lab`] documents and builds the virtual lab, calibrated on `lab-none-pos` only.
//! - [`report`] runs scenario sets (in parallel, deterministically) and writes CSV,
//!   `summary.json`, figures ([`plot`], bundled font) and `report.md`.
//! - Beyond the thesis (issue 8): [`lugre_track`], the `sim-lugre-*` scenarios (LuGre plant,
//!   staged LuGre identification, LuGre observer with the Theorem 3.1/3.2 gains, disturbance
//!   and adaptive observers); [`study`], the `study-observer` designed experiment on the
//!   virtual lab (why the observer trailed friction feedback on the rig; the factor 2) with
//!   conclusions generated from its numbers.
//!
//! ```
//! use experiments::{registry, scenario};
//!
//! let mut spec = registry::find("sim-dahl-pos")?;
//! spec.horizon = 2.0; // a short run
//! let result = scenario::run(&spec)?;
//! let j = result.summary.j.expect("the pendulum stays up");
//! assert!(j > 0.0 && j.is_finite());
//! assert_eq!(result.summary.samples, 2000); // h = 1 ms
//! # Ok::<(), experiments::ExperimentError>(())
//! ```
//!
//! # Measured cost
//!
//! One 20 s run (20 000 samples): on-CPU time from `examples/run_cost.rs` (independent of
//! the machine's load) and criterion wall time
//! (`cargo bench -p experiments -- --warm-up-time 1 --measurement-time 2`, shared 2-core
//! machine at load ≈ 7):
//!
//! | run | on-CPU | criterion | target |
//! | --- | --- | --- | --- |
//! | `closed_loop/sim-dahl-pos/20000` | 4.95 ms (247 ns/sample) | 10.0 ms | ≤ 5 ms |
//! | `closed_loop/sim-dahl-vel/20000` | 21.7 ms (1.08 µs/sample; one warm Newton step per sample) | 46 ms | ≤ 20 ms |
//!
//! The plant step is about 165 ns of a Dahl sample; the velocity run adds control's
//! warm-started per-sample redesign. The 28 thesis scenarios take 0.77 s on-CPU serially.
#![deny(missing_docs)]
#![cfg_attr(test, allow(clippy::unwrap_used, clippy::expect_used))]

pub mod cli;
pub mod compensation;
pub mod config;
pub mod error;
pub mod lab;
pub mod lugre_track;
pub mod metric;
pub mod modes;
pub mod output;
pub mod plot;
pub mod registry;
pub mod report;
pub mod result;
pub mod scenario;
pub mod sim;
pub mod spec;
pub mod study;

pub use error::{ExperimentError, Result};
