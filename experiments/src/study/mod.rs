//! `study-observer`: why did the Dahl observer trail friction feedback on the rig
//! (thesis §7.4: `J` = 1.055 against 0.512)? A designed experiment on the calibrated virtual
//! lab ([`crate::lab`]), beyond the thesis.
//!
//! # Cells are the lab's scenarios
//!
//! Every run of the study is a registered `lab-*` scenario (`lab-none`, `lab-ffb`,
//! `lab-dahl-observer`, `-pos` or `-vel`) with only its cell's factors changed
//! ([`wiring`]): the baseline cell on noise seed `s` *is* the registered scenario with seed
//! [`crate::lab::SEED`] + `s` (tested bit for bit against `scenario::run`, the code
//! `furuta run` uses). Everything derived — the Dahl plant, the observer's true parameters,
//! the noise levels, the encoder resolution, the torques removed — is read from the
//! registered scenario, i.e. from the calibrated family member.
//!
//! # Factors and levels
//!
//! | factor | levels | lab baseline | ideal level |
//! | --- | --- | --- | --- |
//! | sample period `h`, velocity quantum held | 1, 2, 5, 10, 20 ms | 10 ms | chosen on the selection seeds (smallest mean gap) |
//! | velocity noise | none, the member's, twice the member's | the member's | none |
//! | encoder resolution `N` (counts/rev at 10 ms) | 1024, 2048, 4096, 8192, 16384 | the member's 4096 | 16384 |
//! | plant friction | Dahl (the member's Dahl equivalent), LuGre (the member's) | LuGre | Dahl |
//! | observer parameters | identified (the thesis's RLS run), true × (1 + e), e = −30, 0, +30 % on `fc` and `σ0` | identified | e = 0 |
//! | observer gain | 3^j × the lab's, j = −2 … 2 | the lab's | chosen on the selection seeds (smallest mean `J_obs`, position mode) |
//! | non-friction torques | present, removed (cogging, constant disturbance torque, pendulum offset) | present | removed |
//!
//! *The sample period with the velocity measurement held fixed*: the lab differentiates
//! quantised encoder angles, so its velocity quantum is `2π/(N h)` — 0.15 rad/s at 10 ms with
//! 4096 counts, but 1.5 rad/s at 1 ms. A cell at `h` therefore has `N·h_lab/h` counts, which
//! keeps the velocity quantum of its resolution level; the white velocity noise keeps its
//! standard deviation per sample, the velocity filter its time constant, and the plant its
//! 1 ms sub-step. (The angle quantum `2π/N` is then finer at small `h`; the encoder factor
//! varies the velocity and the angle quantum together at 10 ms.)
//!
//! *Sensor quality* in the factorial is noise and quantisation together: the lab's, or no
//! velocity noise with 16384 counts.
//!
//! The observer gain: an identified observer uses `k = gain · k_lab`
//! ([`crate::registry::LAB_OBSERVER_GAIN`], the registered scenario's), as the thesis tuned `k`
//! on its identified model; an observer with given parameters uses the integral rate
//! `κ = σ̂0 k` = gain × `κ_lab`, where `κ_lab` = `k_lab` times the `σ̂0` of the baseline
//! identification on seed 0 (the true `σ0` ≈ 1315 N·m/rad is hundreds of times the
//! identified one, so the lab's `k` with it would be a far faster integrator, and the
//! parameter factor would measure that instead of the model error).
//!
//! # Design
//!
//! 1. On the *selection* seeds ([`StudyDesign::selection_seeds`]): the `h` sweep and the gain
//!    sweep at the baseline, position mode; the ideal `h` (smallest mean gap
//!    `J_obs − J_ffb`) and the ideal gain (smallest mean `J_obs`, which is the smallest gap:
//!    friction feedback does not depend on it) among the levels stable on every selection
//!    seed ([`Selection`]). Both are chosen on the metric the factorial analyses.
//! 2. On the *report* seeds: one factor at a time around the baseline, every level of every
//!    factor (the gain sweep in both modes), and the `2⁶⁻¹` half fraction (defining relation
//!    `I = ABCDEF`, resolution VI: main effects and two-factor interactions are aliased only
//!    with five- and four-factor ones) of the six factorial factors
//!    ([`Factor::FACTORIAL`]: `h`, sensors, plant, parameters, gain, torques) at their
//!    baseline and ideal levels: effects on the gap ([`analysis`]).
//!
//! Each number is a [`stats::Estimate`] over seeds (mean, standard error, 95 % t-interval),
//! gaps paired by seed; the factorial's tests carry Holm-adjusted p-values ([`stats::holm`]).
//!
//! # Run status
//!
//! [`RunStatus::Diverged`]: stopped by the divergence rule of SPEC §6 (or its
//! identification run was); [`RunStatus::IdentificationFailed`]: the identification gave
//! non-physical estimates, so there was no observer to run (a failed experiment, not an
//! unstable loop); [`RunStatus::Unstable`]: `J` above [`UNSTABLE_RATIO`] × no compensation's
//! in the same cell, seed and mode. All three are counted apart, marked in
//! `study-cells.csv` / `study.json` and kept out of every mean, choice and sentence.
//!
//! Runs are independent, executed with rayon and collected in job order, so the result is
//! the same, byte for byte, serial or parallel (tested). Identifications are shared between
//! the observer cells of one `(h, noise, N, plant, torques, mode, seed)`; the one-factor and
//! factorial cells on the report seeds are one set, so a factorial cell that is a one-factor
//! cell (the baseline; with the lab's gain chosen, each cell two factors from the baseline
//! with one of them the gain) and the plant keys they share run once; the factor-2 sweep's
//! cells at the lab's actuator gain and factor are the baseline cell's runs (a run cache local to the study).
//!
//! # Why these levels (the cost: 1353 runs with this lab's choices, at most 1385 —
//! [`run_count`]; 1401 before issue 25, 1801 in its first design)
//!
//! - Gain: the levels 3^−4 … 3^4 of the first design showed `J_obs` falling monotonically up
//!   to the lab's gain and the loop lost from × 3 on (× 9, 27, 81 lost on every seed): the
//!   five levels × 1/9 … × 9 keep both sides of the optimum and the loss boundary.
//! - Parameter error: −30, −15, 0, +15, +30 % gave the same `J_obs` within ±0.007 (every
//!   level's gap within one interval of the others): the ends and the truth keep that finding.
//! - Selection seeds 0–3: the choices they make were far apart on 8 seeds (gain: `J_obs`
//!   0.864 against 1.108 for the next level; h: gap 0.100 at 5 ms against 0.169 at 10 ms,
//!   where the baseline gap's spread between seeds, sd ≈ 0.026, gives a 4-seed mean an s.e.
//!   near 0.013). The report seeds, and every reported number, are unchanged.
//! - Factor 2: the actuator gains 0.5, the lab's and 1 (0.75 behaved as 1: the factor made
//!   the pendulum fall more often at both).
//!
//! # Outputs and cost
//!
//! `output::run_and_write` (called by `cargo xtask run-all`, or
//! `cargo run --release -p experiments --example study`) writes `target/run-all/study-observer/`:
//! `study-cells.csv`, `factor2.csv`, `study.json`, `study.md` (also appended to `report.md`)
//! and the figures. [`run_count`] gives the runs of a design; the cost of the full design is
//! stated in `study.md`'s header note and the experiments README.
//!
//! The numbers, and so the generated conclusions, follow the virtual lab's calibration and the
//! registry's gains: change those and re-run; nothing in the text is fixed by hand.
//!
//! # Modules
//!
//! [`cell`] (a cell and the factors' vocabulary) ← [`design`] (the levels) ← [`results`]
//! (run status, statistics over seeds, a cell's result, the selection rules) ← [`wiring`]
//! (a cell's scenario, from the registered one) ← [`factor2`] ← [`run`] (running the study,
//! counting its runs, [`StudyResults`]) ← [`analysis`] (effects, tests and the generated
//! sentences) ← `output` (files, figures, `study.md`; with the `plot` feature); [`stats`] is below them all;
//! [`ensemble`], [`sweep`] and [`cells`] use the study from the side (the calibrated
//! ensemble, the study as a sweep file, the study from a merged sweep).
//!
//! # As a sweep
//!
//! [`sweep`] writes the study's runs as a sweep file (`cargo xtask write-observer-sweep`), to
//! run on a cluster (issue 17); [`cells`] builds the same tables from a merged run of it
//! (`furuta study --cells DIR`) instead of running the designs here.

pub mod analysis;
pub mod cell;
pub mod cells;
pub mod design;
pub mod ensemble;
pub mod factor2;
#[cfg(feature = "plot")]
pub mod output;
pub mod results;
pub mod run;
pub mod stats;
pub mod sweep;
pub mod wiring;

pub use cell::{Cell, DahlModel, Factor, Method, Mode, ParameterError, PlantFriction};
pub use design::StudyDesign;
#[allow(deprecated)]
pub use results::{
    CellResult, CellStats, GainSelection, Outcome, RunStatus, Selection, UNSTABLE_RATIO, classify,
    paired,
};
pub(crate) use run::{StudyCache, assemble};
pub use run::{StudyResults, run_count, run_count_for, run_study};
pub use wiring::{
    cell_spec, cell_spec_in, dahl_equivalent, identify, observer_model, observer_spec,
    observer_spec_in,
};
