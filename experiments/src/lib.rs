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
//! One 20 s run (20 000 samples) on the 2-core machine while idle (load < 0.6): criterion
//! medians (`cargo bench -p experiments --bench closed_loop -- --warm-up-time 1
//! --measurement-time 3`) and on-CPU time from `examples/run_cost.rs`, which agree there:
//!
//! | run | criterion | on-CPU | target |
//! | --- | --- | --- | --- |
//! | `closed_loop/sim-dahl-pos/20000` | 2.74 ms | 2.76 ms (138 ns/sample) | ≤ 5 ms: met |
//! | `closed_loop/sim-dahl-vel/20000` | 13.5 ms | 13.39 ms (670 ns/sample; one warm Newton step per sample) | ≤ 20 ms: met |
//!
//! The plant step (furuta-dynamics' `sample_1ms_dahl/1`, 90 ns) is most of a Dahl sample; the
//! velocity run adds control's warm-started per-sample redesign. The 28 thesis scenarios take
//! 1.16 s serially (on-CPU), most of it the six `sim-static*` runs at their 64 plant
//! sub-steps per sample ([`registry::SIM_STATIC_SUBSTEPS`]; 0.50 s at the 4 they used to
//! run with). Under a load of about 7 the same code measured 1.5–1.8x slower on-CPU and
//! 3.4–3.7x slower in criterion wall time.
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
pub mod sweep;

pub use error::{ExperimentError, Result};
