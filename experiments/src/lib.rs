//! The experiments of the 2004 Lund thesis "Friction Compensation by the use of Friction
//! Observer" on the simulated Furuta pendulum: every scenario of SPEC §5 (simulation and a
//! virtual lab), the penalty `J` of SPEC §6, the outputs of SPEC §7, the `furuta` CLI and the
//! library behind `cargo xtask run-all`.
//!
//! # Module map
//!
//! The crate is built in layers; a module uses only modules of its own layer listed before it
//! and modules of the layers below (`python3 /work/shared/tools/module-cycles.py experiments`
//! finds no cycle). A change belongs to the lowest layer that can hold it.
//!
//! | layer | modules | may use |
//! | --- | --- | --- |
//! | 0 errors and plain output | [`error`] (with [`error::sweep`]), [`output`], [`outdir`], [`progress`] | nothing of the crate (the others: `error`) |
//! | 1 components | [`spec`] (with the rig's plain data [`spec::RigSpec`]), [`result`], [`metric`], [`sim`] (the loop), [`compensation`], [`observer`], [`modes`], [`trace`], [`lab`] (rig, sensors, the family's member → parts, the calibrated member) | layer 0 |
//! | 2 the pipeline | [`build`] → [`identify`] → [`design`] → [`scenario`] (run, evaluate) | layers 0–1, earlier stages |
//! | 3 applications | [`runs`] (run sets), [`lugre_track`], [`registry`] (the scenario tables), [`config`], [`calibration`] (the lab's calibration, evidence, margins), [`sweep`], [`study`] (`cell` ← `design` ← `results` ← `wiring` ← `factor2` ← `run` ← `analysis` ← `output`; with the ensemble and factor-2 studies), `plot`, `report` (with `report::figures`, the thesis figures, and `report::lab`, the lab over seeds and the static map's flag) | layers 0–2 and the applications before them |
//! | 4 the CLI | `cli` (with `cli::sweep`) | everything |
//!
//! The data flows one way through the pipeline:
//!
//! | stage | module | in → out |
//! | --- | --- | --- |
//! | describe | [`spec`] (with [`axis_spec`], [`lq_weights`]), [`registry`], [`lab`], [`lugre_track`], [`axis_registry`], [`config`] | → [`spec::ScenarioSpec`] (plain, serde-able data) |
//! | build | [`build`], [`axis_loop`] (a single axis) | spec → plant, friction, sensors, actuator, controller and metric ([`modes`]), the §4.1 estimate ([`estimate`]) |
//! | identify | [`identify`] | spec → [`identify::Identification`] (RLS runs of SPEC §4.2–4.3, staged LuGre of §4.4) |
//! | design | [`design`] | spec + identification → compensator ([`compensation`]) and observer ([`observer`]) |
//! | run, evaluate | [`scenario`], [`sim`], [`metric`] | → [`sim::RunOutcome`] → [`result::ScenarioSummary`] (`J`, `J_state`, `J_control`) |
//! | run sets | [`runs`] | specs → results, each identification once, in parallel |
//! | write | [`output`], [`axis_log`], `report`, `plot` (feature `plot`) | results → CSV (an axis run's `ID-log.csv` too), `summary.json`, figures, `report.md` |
//! | a user's log | [`axis_identify`] | CSV log of an axis → `estimation::identify_friction` → `[friction]` table (`furuta identify`) |
//!
//! Paths kept by re-exports after the layering moves: `sweep::SweepError` (defined in
//! [`error::sweep`]), `lab::RigSpec` and `lab::rig::RigSpec` (defined in [`spec::rig`]),
//! `calibration::apply` (defined in [`lab`]). The calibration moved from `lab::calibrate`,
//! `lab::evidence` and `lab::margin` to [`calibration`], [`calibration::evidence`] and
//! [`calibration::margin`].
//!
//! [`sim::ClosedLoop`] is the generic sampled-data loop (timing in its docs), built with
//! defaults (no compensation, no observer, ideal sensors) and generic over the plant
//! ([`sim::ArmPlant`], a `SampledPlant`), control's `Controller`, the compensator, the
//! observer, the sensors, the cost metric and a [`sim::Recorder`] hook. A single rotary or
//! linear axis (`[plant] kind = "axis"`, issue 27) runs in the same loop
//! ([`axis_loop`]), with every compensator and observer. [`study`] is the
//! `study-observer` designed experiment on the virtual lab.
//!
//! # Features
//!
//! | feature | what it adds | dependencies |
//! | --- | --- | --- |
//! | (none) | scenarios, the loop, identification, `summary.json` and CSV data | serde, toml, csv, serde_json |
//! | `plot` | figures (PNG/SVG with a bundled font), `report`, the study's write-up | plotters |
//! | `parallel` | run sets and the study on rayon's thread pool (same bytes as serial) | rayon |
//! | `cli` | the `furuta` binary, progress bars (implies `plot`, `parallel`) | clap, indicatif |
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

// Data and errors.
pub mod error;
pub mod output;
pub mod result;
pub mod spec;
// The single axis beside the pendulum (issue 27): its spec, weights, estimate and loop.
pub mod axis_log;
pub mod axis_loop;
pub mod axis_registry;
pub mod axis_spec;
pub mod estimate;
pub mod lq_weights;
// Components and the loop.
pub mod compensation;
pub mod metric;
pub mod modes;
pub mod observer;
pub mod sim;
pub mod trace;
// The pipeline: build → identify → design → run/evaluate (scenario) → write (report).
pub mod build;
pub mod design;
pub mod identify;
pub mod scenario;
// Scenario tables.
pub mod lab;
pub mod lugre_track;
pub mod registry;
// Runs, outputs and the CLI.
pub mod axis_identify;
pub mod calibration;
#[cfg(feature = "cli")]
pub mod cli;
pub mod config;
pub mod outdir;
#[cfg(feature = "plot")]
pub mod plot;
pub mod progress;
#[cfg(feature = "plot")]
pub mod report;
pub mod runs;
pub mod study;
pub mod sweep;

pub use error::{ExperimentError, Result};

// The README's examples are compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
