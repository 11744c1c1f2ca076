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
//! | observer parameters | identified (the thesis's RLS run), true × (1 + e), e = −30 … +30 % on `fc` and `σ0` | identified | e = 0 |
//! | observer gain | 3^j × the lab's, j = −4 … 4 | the lab's | chosen on the selection seeds (smallest mean `J_obs`, position mode) |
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
//! the observer cells of one `(h, noise, N, plant, torques, mode, seed)`.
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
//! # As a sweep
//!
//! [`sweep`] writes the study's runs as a sweep file (`cargo xtask write-observer-sweep`), to
//! run on a cluster (issue 17); [`cells`] builds the same tables from a merged run of it
//! (`furuta study --cells DIR`) instead of running the designs here.

pub mod analysis;
pub mod cells;
pub mod ensemble;
pub mod factor2;
#[cfg(feature = "plot")]
pub mod output;
pub mod stats;
pub mod sweep;
pub mod wiring;

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::error::{ExperimentError, Result};
use crate::identify::Identification;
use crate::spec::ScenarioSpec;
use stats::Estimate;
pub use wiring::{
    cell_spec, cell_spec_in, dahl_equivalent, identify, observer_model, observer_spec,
    observer_spec_in,
};

/// The plant friction of a cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PlantFriction {
    /// The Dahl model closest to the member's friction ([`dahl_equivalent`]).
    Dahl,
    /// The member's asymmetric LuGre friction with Stribeck effect.
    Lugre,
}

impl PlantFriction {
    /// Short name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Dahl => "dahl",
            Self::Lugre => "lugre",
        }
    }
}

/// Where the observer's parameters come from in a cell.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum ParameterError {
    /// The thesis's procedure: an identification run (RLS, SPEC §4.3) in the cell's
    /// conditions, then the evaluation run with the frozen estimates.
    Identified,
    /// The true (Dahl-equivalent) parameters with `fc` and `σ0` scaled by `1 + e`.
    Relative {
        /// `e` (−0.3 … 0.3).
        error: f64,
    },
}

impl ParameterError {
    /// Label for tables: `identified` or `+15 %`.
    pub fn label(self) -> String {
        match self {
            Self::Identified => "identified".to_owned(),
            Self::Relative { error } => format!("{:+.0} %", error * 100.0),
        }
    }
}

/// One cell of the study: a level of every factor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Cell {
    /// Sample period (s).
    pub sample_period: f64,
    /// Velocity-noise level, a multiple of the member's standard deviations.
    pub noise: f64,
    /// Encoder resolution: counts per revolution at the lab's 10 ms (at `h` the encoders have
    /// `N·h_lab/h`, [`wiring::counts_at`]).
    pub encoder_counts: u32,
    /// Plant friction.
    pub plant: PlantFriction,
    /// Observer parameters.
    pub parameters: ParameterError,
    /// Observer gain: a multiple of the lab's `k` (identified) or integral rate (given).
    pub gain: f64,
    /// Whether the rig's non-friction torques (cogging, constant disturbance torque,
    /// pendulum offset) are present.
    pub torques: bool,
}

/// `(h, noise, N, plant, torques)`: what the observer-independent runs and the
/// identification depend on.
type PlantKey = (u64, u64, u32, PlantFriction, bool);

impl Cell {
    fn same(&self, other: &Self) -> bool {
        self == other
    }

    /// The key of the runs that do not depend on the observer (none, friction feedback).
    fn plant_key(&self) -> PlantKey {
        (
            self.sample_period.to_bits(),
            self.noise.to_bits(),
            self.encoder_counts,
            self.plant,
            self.torques,
        )
    }
}

/// The compared methods.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// No compensation (`lab-none`).
    None,
    /// Friction feedback (`lab-ffb`).
    FrictionFeedback,
    /// The Dahl observer (`lab-dahl-observer`) with the cell's parameters and gain.
    Observer,
}

impl Method {
    /// All methods, in table order.
    pub const ALL: [Method; 3] = [Method::None, Method::FrictionFeedback, Method::Observer];

    /// Short name.
    pub fn name(self) -> &'static str {
        match self {
            Self::None => "none",
            Self::FrictionFeedback => "ffb",
            Self::Observer => "observer",
        }
    }
}

/// The factors: those moved one at a time ([`Factor::ONE_AT_A_TIME`]) and those of the
/// factorial ([`Factor::FACTORIAL`], where [`Factor::Sensors`] moves noise and resolution
/// together).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Factor {
    /// Sample period, the velocity quantum held.
    SamplePeriod,
    /// Velocity noise.
    Noise,
    /// Encoder resolution.
    EncoderCounts,
    /// Sensor quality: velocity noise and encoder resolution together (factorial).
    Sensors,
    /// Plant friction model.
    PlantFriction,
    /// Observer parameter error.
    ParameterError,
    /// Observer gain.
    Gain,
    /// The rig's non-friction torques.
    Torques,
}

impl Factor {
    /// The factors moved one at a time.
    pub const ONE_AT_A_TIME: [Factor; 7] = [
        Factor::SamplePeriod,
        Factor::Noise,
        Factor::EncoderCounts,
        Factor::PlantFriction,
        Factor::ParameterError,
        Factor::Gain,
        Factor::Torques,
    ];

    /// The factorial's factors: bit `i` of a mask is `FACTORIAL[i]` at its ideal level.
    pub const FACTORIAL: [Factor; 6] = [
        Factor::SamplePeriod,
        Factor::Sensors,
        Factor::PlantFriction,
        Factor::ParameterError,
        Factor::Gain,
        Factor::Torques,
    ];

    /// The name used in the generated text.
    pub fn name(self) -> &'static str {
        match self {
            Self::SamplePeriod => "the sample period (velocity quantum held)",
            Self::Noise => "the velocity noise",
            Self::EncoderCounts => "the encoder resolution",
            Self::Sensors => "the sensor quality (velocity noise and encoder resolution)",
            Self::PlantFriction => "the friction model mismatch (LuGre plant, Dahl observer)",
            Self::ParameterError => "the observer's parameter error",
            Self::Gain => "the observer gain",
            Self::Torques => "the non-friction torques (cogging, constant torque, pendulum offset)",
        }
    }

    /// Short column name.
    pub fn short(self) -> &'static str {
        match self {
            Self::SamplePeriod => "h",
            Self::Noise => "noise",
            Self::EncoderCounts => "counts",
            Self::Sensors => "sensors",
            Self::PlantFriction => "plant",
            Self::ParameterError => "parameters",
            Self::Gain => "k",
            Self::Torques => "torques",
        }
    }
}

/// The study's levels and settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudyDesign {
    /// Sample-period levels (s).
    pub sample_periods: Vec<f64>,
    /// Noise levels (multiples of the member's).
    pub noise_levels: Vec<f64>,
    /// Encoder-resolution levels (counts per revolution at 10 ms).
    pub encoder_counts: Vec<u32>,
    /// Plant levels.
    pub plants: Vec<PlantFriction>,
    /// Observer-parameter levels.
    pub parameter_errors: Vec<ParameterError>,
    /// Observer-gain levels (multiples of the lab's).
    pub gains: Vec<f64>,
    /// Whether to move the non-friction torques (the level "removed").
    pub torques: bool,
    /// The lab baseline: the registered scenarios.
    pub baseline: Cell,
    /// Ideal levels of the sensors, plant, parameters and torques (the ideal `h` and gain are
    /// chosen on the selection seeds; the values here are what is used if no level is
    /// stable there).
    pub ideal: Cell,
    /// Noise seeds (indices added to [`crate::lab::SEED`]) on which the ideal `h` and gain
    /// are chosen; no reported number uses them.
    pub selection_seeds: Vec<u64>,
    /// Noise seeds on which every reported number is computed; disjoint from the selection
    /// seeds.
    pub report_seeds: Vec<u64>,
    /// Horizon of every run (s).
    pub horizon: f64,
    /// Run the factorial after the one-factor-at-a-time sweeps.
    pub factorial: bool,
}

impl StudyDesign {
    /// The study of the module docs: every level, selection seeds 0–7, report seeds 8–15,
    /// 20 s; the baseline's resolution is the calibrated member's.
    pub fn full() -> Self {
        let member = crate::lab::calibrated();
        let counts = member.0[crate::lab::family::ENCODER_COUNTS_INDEX].round() as u32;
        let baseline = Cell {
            sample_period: crate::lab::SAMPLE_PERIOD,
            noise: 1.0,
            encoder_counts: counts,
            plant: PlantFriction::Lugre,
            parameters: ParameterError::Identified,
            gain: 1.0,
            torques: true,
        };
        let resolution = crate::lab::family::PARAMETERS[crate::lab::family::ENCODER_COUNTS_INDEX];
        let finest = resolution.upper as u32;
        Self {
            sample_periods: vec![1e-3, 2e-3, 5e-3, 1e-2, 2e-2],
            noise_levels: vec![0.0, 1.0, 2.0],
            encoder_counts: vec![1024, 2048, 4096, 8192, finest],
            plants: vec![PlantFriction::Dahl, PlantFriction::Lugre],
            parameter_errors: std::iter::once(ParameterError::Identified)
                .chain(
                    [-0.3, -0.15, 0.0, 0.15, 0.3].map(|error| ParameterError::Relative { error }),
                )
                .collect(),
            gains: (-4..=4).map(|j| 3f64.powi(j)).collect(),
            torques: true,
            baseline,
            ideal: Cell {
                noise: 0.0,
                encoder_counts: finest,
                plant: PlantFriction::Dahl,
                parameters: ParameterError::Relative { error: 0.0 },
                torques: false,
                ..baseline
            },
            selection_seeds: (0..8).collect(),
            report_seeds: (8..16).collect(),
            horizon: 20.0,
            factorial: true,
        }
    }

    /// A reduced study for the test suite: two levels per factor, one selection seed, two
    /// report seeds, a short horizon.
    pub fn reduced(horizon: f64) -> Self {
        let full = Self::full();
        Self {
            sample_periods: vec![5e-3, 1e-2],
            noise_levels: vec![0.0, 1.0],
            encoder_counts: vec![full.baseline.encoder_counts, full.ideal.encoder_counts],
            plants: vec![PlantFriction::Dahl, PlantFriction::Lugre],
            parameter_errors: vec![
                ParameterError::Identified,
                ParameterError::Relative { error: 0.0 },
            ],
            gains: vec![1.0 / 3.0, 1.0],
            selection_seeds: vec![0],
            report_seeds: vec![1, 2],
            horizon,
            factorial: true,
            ..full
        }
    }

    /// This design restricted to what the study's sweep file can express ([`sweep`]): a
    /// sweep is a full factorial of independent fields, while the study's `h` factor moves
    /// the sample period and the encoder counts together and the torques factor three fields
    /// of two tables, whose products would far exceed a sweep's size limit. The sweepable
    /// design keeps the lab's `h`, resolution and torques (their factorial factors then have
    /// one level) and every other level.
    #[must_use]
    pub fn sweepable(&self) -> Self {
        let b = self.baseline;
        Self {
            sample_periods: vec![b.sample_period],
            encoder_counts: vec![b.encoder_counts],
            torques: false,
            ideal: Cell {
                sample_period: b.sample_period,
                encoder_counts: b.encoder_counts,
                torques: b.torques,
                ..self.ideal
            },
            ..self.clone()
        }
    }

    fn check(&self) -> Result<()> {
        let bad =
            |name, value, reason| Err(ExperimentError::InvalidParameter { name, value, reason });
        if self.selection_seeds.is_empty() || self.report_seeds.is_empty() {
            return bad("study.seeds", 0.0, "at least one selection and one report seed");
        }
        if let Some(s) = self.selection_seeds.iter().find(|s| self.report_seeds.contains(s)) {
            return bad("study.report_seeds", *s as f64, "must not be a selection seed");
        }
        if !(self.horizon.is_finite() && self.horizon > 0.0) {
            return bad("study.horizon", self.horizon, "must be finite and positive");
        }
        for &h in self.sample_periods.iter().chain([&self.baseline.sample_period]) {
            if !(h.is_finite() && h > 0.0) {
                return bad("study.sample_periods", h, "must be finite and positive");
            }
        }
        for &n in self.noise_levels.iter().chain([&self.baseline.noise, &self.ideal.noise]) {
            if !(n.is_finite() && n >= 0.0) {
                return bad("study.noise_levels", n, "must be finite and non-negative");
            }
        }
        for &c in self.encoder_counts.iter().chain([&self.ideal.encoder_counts]) {
            if c == 0 {
                return bad("study.encoder_counts", 0.0, "must be at least one count");
            }
        }
        for &k in &self.gains {
            if !(k.is_finite() && k > 0.0) {
                return bad("study.gains", k, "must be finite and positive");
            }
        }
        for p in &self.parameter_errors {
            if let ParameterError::Relative { error } = p {
                if !(error.is_finite() && *error > -1.0) {
                    return bad(
                        "study.parameter_errors",
                        *error,
                        "must be finite and above −100 %",
                    );
                }
            }
        }
        Ok(())
    }

    /// The one-factor-at-a-time cells: the baseline with one factor moved to each of its
    /// levels, tagged with the factor (the baseline itself is tagged `None`).
    pub fn one_factor_cells(&self) -> Vec<(Option<Factor>, Cell)> {
        let b = self.baseline;
        let mut out = vec![(None, b)];
        let mut push = |f: Factor, c: Cell| {
            if !c.same(&b) {
                out.push((Some(f), c));
            }
        };
        for &h in &self.sample_periods {
            push(Factor::SamplePeriod, Cell { sample_period: h, ..b });
        }
        for &n in &self.noise_levels {
            push(Factor::Noise, Cell { noise: n, ..b });
        }
        for &c in &self.encoder_counts {
            push(Factor::EncoderCounts, Cell { encoder_counts: c, ..b });
        }
        for &p in &self.plants {
            push(Factor::PlantFriction, Cell { plant: p, ..b });
        }
        for &p in &self.parameter_errors {
            push(Factor::ParameterError, Cell { parameters: p, ..b });
        }
        for &k in &self.gains {
            push(Factor::Gain, Cell { gain: k, ..b });
        }
        if self.torques {
            push(Factor::Torques, Cell { torques: false, ..b });
        }
        out
    }

    /// The selection cells: the baseline, then the `h` sweep and the gain sweep around it.
    pub fn selection_cells(&self) -> Vec<Cell> {
        self.one_factor_cells()
            .into_iter()
            .filter(|(f, _)| matches!(f, None | Some(Factor::SamplePeriod | Factor::Gain)))
            .map(|(_, c)| c)
            .collect()
    }

    /// The gain sweep's cells: the baseline with every gain level (the baseline first).
    pub fn gain_cells(&self) -> Vec<Cell> {
        self.one_factor_cells()
            .into_iter()
            .filter(|(f, _)| matches!(f, None | Some(Factor::Gain)))
            .map(|(_, c)| c)
            .collect()
    }

    /// Whether a one-factor cell belongs to the gain sweep (run in velocity mode too).
    pub fn in_gain_sweep(&self, c: &Cell) -> bool {
        let b = self.baseline;
        Cell { gain: b.gain, ..*c }.same(&b)
    }

    /// The masks of the half fraction `2⁶⁻¹` with `I = ABCDEF`: the 32 masks with an even
    /// number of factors at their ideal level.
    pub fn factorial_masks() -> Vec<u32> {
        (0..64u32).filter(|m| m.count_ones() % 2 == 0).collect()
    }

    /// The factorial cells with `ideal` (its `h` and gain chosen on the selection seeds),
    /// by mask (bit `i`: [`Factor::FACTORIAL`]`[i]` ideal).
    pub fn factorial_cells(&self, ideal: &Cell) -> Vec<(u32, Cell)> {
        let b = self.baseline;
        Self::factorial_masks()
            .into_iter()
            .map(|mask| {
                let pick = |i: u32| mask & (1 << i) != 0;
                let (noise, encoder_counts) = if pick(1) {
                    (ideal.noise, ideal.encoder_counts)
                } else {
                    (b.noise, b.encoder_counts)
                };
                (
                    mask,
                    Cell {
                        sample_period: if pick(0) { ideal.sample_period } else { b.sample_period },
                        noise,
                        encoder_counts,
                        plant: if pick(2) { ideal.plant } else { b.plant },
                        parameters: if pick(3) { ideal.parameters } else { b.parameters },
                        gain: if pick(4) { ideal.gain } else { b.gain },
                        torques: if pick(5) { ideal.torques } else { b.torques },
                    },
                )
            })
            .collect()
    }
}

/// A Dahl model `(σ0, fc, fv)`.
pub type DahlModel = (f64, f64, f64);

/// Position or velocity mode of a study run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mode {
    /// Hold φ = 0 (`-pos`, the thesis's lab table).
    Position,
    /// Track φ̇_ref (`-vel`).
    Velocity,
}

impl Mode {
    /// Registry suffix.
    pub fn suffix(self) -> &'static str {
        match self {
            Self::Position => "pos",
            Self::Velocity => "vel",
        }
    }
}

/// A run's `J` above this multiple of the no-compensation `J` of the same cell, seed and
/// mode counts as having left the stability region ([`RunStatus::Unstable`]).
///
/// Why 10: a compensator that keeps the loop stable does not make `J` worse than no
/// compensation by much (the thesis's table spans 0.41–0.84 of it), while a destabilised
/// observer loop — a growing arm oscillation the pendulum survives, so the divergence rule of
/// SPEC §6 does not stop the run — gives hundreds of times it. The threshold sits in that
/// empty range; `study.md` prints the largest ratio of a stable run and the smallest of an
/// unstable one, so a recalibrated lab that closes the range shows it.
pub const UNSTABLE_RATIO: f64 = 10.0;

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RunStatus {
    /// Stayed in the stability region: its `J` enters means and rankings.
    Stable,
    /// Did not diverge, but `J` > [`UNSTABLE_RATIO`] × no compensation's `J` (same cell,
    /// seed, mode): left out of means, rankings and sentences.
    Unstable,
    /// Stopped by the divergence rule (SPEC §6; the pendulum fell), or its identification
    /// run was.
    Diverged,
    /// The identification run ended but its estimates were not physical (e.g. `σ̂0 ≤ 0`):
    /// there was no observer to run. A failed experiment, not an unstable loop.
    IdentificationFailed,
}

/// The status of a run with `J` = `j` (`None`: diverged) against no compensation's `J` of
/// the same cell, seed and mode (`None`: it diverged, or this is no compensation itself).
pub fn classify(j: Option<f64>, j_none: Option<f64>) -> RunStatus {
    match (j, j_none) {
        (None, _) => RunStatus::Diverged,
        // A non-finite J counts as unstable.
        (Some(j), Some(n)) if j.is_nan() || j > UNSTABLE_RATIO * n => RunStatus::Unstable,
        (Some(_), _) => RunStatus::Stable,
    }
}

/// What one run gave: its `J` (`None`: diverged or not run), and whether it could not run
/// because its identification failed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome {
    /// `J`, `None` if the run diverged or did not run.
    pub j: Option<f64>,
    /// The identification gave non-physical estimates (the run did not happen).
    pub identification_failed: bool,
}

impl Outcome {
    /// A run that gave `j`.
    pub fn run(j: Option<f64>) -> Self {
        Self { j, identification_failed: false }
    }
}

/// `J` over the seeds of a cell, method and mode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CellStats {
    /// The seed indices.
    pub seeds: Vec<u64>,
    /// `J` per seed (`None`: diverged or not run).
    #[serde(rename = "J")]
    pub j: Vec<Option<f64>>,
    /// Status per seed.
    pub status: Vec<RunStatus>,
    /// Mean, standard error, 95 % interval over the stable seeds.
    pub estimate: Option<Estimate>,
    /// Seeds that diverged.
    pub diverged: usize,
    /// Seeds that left the stability region without diverging.
    pub unstable: usize,
    /// Seeds whose identification gave non-physical estimates.
    pub identification_failed: usize,
}

impl CellStats {
    /// Statistics of per-seed values `j` with their no-compensation references `none`
    /// (`None` entries or a short `none`: no reference).
    pub fn from_runs(seeds: Vec<u64>, j: Vec<Option<f64>>, none: &[Option<f64>]) -> Self {
        let outcomes: Vec<Outcome> = j.into_iter().map(Outcome::run).collect();
        Self::from_outcomes(seeds, &outcomes, none)
    }

    /// As [`CellStats::from_runs`], with failed identifications marked.
    pub fn from_outcomes(seeds: Vec<u64>, outcomes: &[Outcome], none: &[Option<f64>]) -> Self {
        let j: Vec<Option<f64>> = outcomes.iter().map(|o| o.j).collect();
        let status: Vec<RunStatus> = outcomes
            .iter()
            .enumerate()
            .map(|(i, o)| {
                if o.identification_failed {
                    RunStatus::IdentificationFailed
                } else {
                    classify(o.j, none.get(i).copied().flatten())
                }
            })
            .collect();
        let ok: Vec<f64> = j
            .iter()
            .zip(&status)
            .filter(|(_, s)| **s == RunStatus::Stable)
            .filter_map(|(x, _)| *x)
            .collect();
        let count = |w: RunStatus| status.iter().filter(|s| **s == w).count();
        Self {
            seeds,
            estimate: Estimate::of(&ok),
            j,
            diverged: count(RunStatus::Diverged),
            unstable: count(RunStatus::Unstable),
            identification_failed: count(RunStatus::IdentificationFailed),
            status,
        }
    }

    /// Mean over the stable seeds.
    pub fn mean(&self) -> Option<f64> {
        self.estimate.map(|e| e.mean)
    }

    /// `J` of seed position `i` if that run was stable.
    pub fn stable(&self, i: usize) -> Option<f64> {
        match self.status.get(i) {
            Some(RunStatus::Stable) => self.j.get(i).copied().flatten(),
            _ => None,
        }
    }

    /// Every seed stable.
    pub fn all_stable(&self) -> bool {
        self.lost() == 0
    }

    /// Seeds that are not stable (diverged, unstable or failed identification).
    pub fn lost(&self) -> usize {
        self.diverged + self.unstable + self.identification_failed
    }
}

/// The paired per-seed difference `a − b` over the seeds where both runs were stable.
pub fn paired(a: &CellStats, b: &CellStats) -> Vec<f64> {
    (0..a.j.len().min(b.j.len())).filter_map(|i| Some(a.stable(i)? - b.stable(i)?)).collect()
}

/// The results of one cell: every method's statistics and the paired gap, per mode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CellResult {
    /// The cell.
    pub cell: Cell,
    /// Per method, position mode.
    pub methods: BTreeMap<Method, CellStats>,
    /// Per method, velocity mode (empty where the study did not run it).
    pub velocity: BTreeMap<Method, CellStats>,
    /// Position mode: `J_observer − J_ffb` paired by seed over the seeds where both were
    /// stable (`None` if none was).
    pub gap: Option<Estimate>,
    /// The same in velocity mode.
    pub velocity_gap: Option<Estimate>,
}

fn gap_of(m: &BTreeMap<Method, CellStats>) -> Option<Estimate> {
    let (o, f) = (m.get(&Method::Observer)?, m.get(&Method::FrictionFeedback)?);
    Estimate::of(&paired(o, f))
}

impl CellResult {
    /// A cell's result from per-method runs (position mode; velocity mode may be empty).
    pub fn new(
        cell: Cell,
        methods: BTreeMap<Method, CellStats>,
        velocity: BTreeMap<Method, CellStats>,
    ) -> Self {
        let gap = gap_of(&methods);
        let velocity_gap = gap_of(&velocity);
        Self { cell, methods, velocity, gap, velocity_gap }
    }

    /// Mean `J` of a method (position mode, stable seeds).
    pub fn mean(&self, m: Method) -> Option<f64> {
        self.methods.get(&m).and_then(CellStats::mean)
    }

    /// The statistics of a method in a mode.
    pub fn stats(&self, m: Method, mode: Mode) -> Option<&CellStats> {
        match mode {
            Mode::Position => self.methods.get(&m),
            Mode::Velocity => self.velocity.get(&m),
        }
    }

    /// Whether the observer and friction feedback were stable on every seed (position mode).
    pub fn both_stable(&self) -> bool {
        [Method::Observer, Method::FrictionFeedback]
            .iter()
            .all(|m| self.methods.get(m).is_some_and(CellStats::all_stable))
    }
}

/// The choices made on the selection seeds, on the analysed metric (position mode).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Selection {
    /// The baseline, the `h` sweep and the gain sweep on the selection seeds, position mode.
    pub cells: Vec<CellResult>,
    /// The chosen gain multiple: the smallest mean observer `J` (which orders the levels as
    /// the gap does) among the levels stable on every selection seed (the baseline's if none
    /// was).
    pub best_gain: f64,
    /// The chosen sample period: the smallest mean gap `J_obs − J_ffb` among the `h` levels
    /// whose observer and friction-feedback runs were stable on every selection seed.
    pub best_sample_period: f64,
}

/// The old name of [`Selection`].
#[deprecated(note = "renamed Selection: it chooses the sample period too")]
pub type GainSelection = Selection;

impl Selection {
    /// The gain rule of [`Selection::best_gain`] on the gain sweep's `cells`.
    pub fn choose(cells: &[CellResult], fallback: f64) -> f64 {
        cells
            .iter()
            .filter_map(|r| {
                let p = r.stats(Method::Observer, Mode::Position)?;
                p.all_stable().then_some((r.cell.gain, p.mean()?))
            })
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map_or(fallback, |(k, _)| k)
    }

    /// The `h` rule of [`Selection::best_sample_period`] on the `h` sweep's `cells`.
    pub fn choose_sample_period(cells: &[CellResult], fallback: f64) -> f64 {
        cells
            .iter()
            .filter(|r| r.both_stable())
            .filter_map(|r| Some((r.cell.sample_period, r.gap?.mean)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map_or(fallback, |(h, _)| h)
    }
}

/// The whole study's results. Everything but [`StudyResults::selection`] is on the report
/// seeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudyResults {
    /// The design that was run.
    pub design: StudyDesign,
    /// `σ̂0` of the baseline identification (seed 0).
    pub lab_sigma0: f64,
    /// The lab's integral rate `κ_lab = k_lab σ̂0` (1/s) of the observers with given
    /// parameters.
    pub lab_integral_rate: f64,
    /// The choices on the selection seeds.
    pub selection: Selection,
    /// One-factor-at-a-time cells (`factor` `None`: the baseline), report seeds; the gain
    /// sweep's cells (and the baseline) also in velocity mode.
    pub one_factor: Vec<(Option<Factor>, CellResult)>,
    /// The ideal cell used by the factorial (its `h` and gain chosen on the selection seeds).
    pub ideal: Cell,
    /// Factorial cells by mask (bit `i`: `Factor::FACTORIAL[i]` ideal); empty if not run.
    pub factorial: Vec<(u32, CellResult)>,
    /// The actuator-gain × feedback-factor sweep, report seeds.
    pub factor2: factor2::Factor2Results,
}

pub(crate) fn run_jobs(
    jobs: &[Option<ScenarioSpec>],
    parallel: bool,
    tick: &(dyn Fn() + Sync),
) -> Result<Vec<Option<f64>>> {
    let one = |j: &Option<ScenarioSpec>| {
        let Some(spec) = j else { return Ok(None) };
        let r = crate::scenario::run(spec).map(|r| r.summary.j);
        tick();
        r
    };
    crate::runs::map_ordered(jobs, parallel, one)
}

fn unique_plant_keys(cells: &[Cell]) -> Vec<(PlantKey, Cell)> {
    let mut out: Vec<(PlantKey, Cell)> = Vec::new();
    for c in cells {
        if !out.iter().any(|(k, _)| *k == c.plant_key()) {
            out.push((c.plant_key(), *c));
        }
    }
    out
}

fn identified_keys(cells: &[Cell]) -> Vec<(PlantKey, Cell)> {
    let with: Vec<Cell> =
        cells.iter().filter(|c| c.parameters == ParameterError::Identified).copied().collect();
    unique_plant_keys(&with)
}

/// Which cells run in velocity mode as well.
type VelocityFilter<'a> = &'a dyn Fn(&Cell) -> bool;

/// One evaluation run: its scenario and, for an identified observer, the index of its
/// identification.
struct Job {
    spec: ScenarioSpec,
    identification: Option<usize>,
}

/// Runs `cells` on `seeds` (every method; position mode, and velocity mode for the cells
/// `velocity` selects), sharing the observer-independent runs, and the identification of
/// the identified observers of one plant key, mode and seed (the identification run is the
/// scenario without compensation, so it does not depend on the gain: each run is the
/// registered procedure, `scenario::run`, exactly). Jobs are in a fixed order and collected
/// in that order.
fn run_cells(
    design: &StudyDesign,
    cells: &[Cell],
    seeds: &[u64],
    velocity: VelocityFilter<'_>,
    lab_rate: f64,
    parallel: bool,
    tick: &(dyn Fn() + Sync),
) -> Result<Vec<CellResult>> {
    let n = seeds.len();
    let h = design.horizon;
    let vel_cells: Vec<Cell> = cells.iter().filter(|c| velocity(c)).copied().collect();
    let modes = [(Mode::Position, cells), (Mode::Velocity, vel_cells.as_slice())];
    // Identifications: per mode, identified plant key and seed.
    let mut id_specs = Vec::new();
    let mut id_index: Vec<(Mode, PlantKey)> = Vec::new();
    for (mode, list) in modes {
        for (k, c) in identified_keys(list) {
            id_index.push((mode, k));
            for &s in seeds {
                id_specs.push(wiring::cell_spec_in(&c, Method::Observer, s, h, mode)?);
            }
        }
    }
    let idents: Vec<Option<Identification>> = crate::runs::map_ordered(&id_specs, parallel, |s| {
        let r = crate::identify::identify(s);
        tick();
        r
    })?;
    let plant_pos = unique_plant_keys(cells);
    let plant_vel = unique_plant_keys(&vel_cells);
    // Job layout: [observer pos per cell][observer vel per velocity cell]
    // [none, ffb pos per plant key][none, ffb vel per velocity plant key], each × seeds.
    let mut jobs = Vec::new();
    for (mode, list) in modes {
        for c in list {
            let ki = id_index.iter().position(|k| *k == (mode, c.plant_key()));
            for (si, &s) in seeds.iter().enumerate() {
                let spec = wiring::run_spec(c, Method::Observer, s, h, mode, lab_rate)?;
                let identification = match c.parameters {
                    ParameterError::Identified => ki.map(|i| i * n + si),
                    ParameterError::Relative { .. } => None,
                };
                jobs.push(Job { spec, identification });
            }
        }
    }
    let plants = [(Mode::Position, &plant_pos), (Mode::Velocity, &plant_vel)];
    for (mode, list) in plants {
        for (_, c) in list {
            for m in [Method::None, Method::FrictionFeedback] {
                for &s in seeds {
                    let spec = wiring::cell_spec_in(c, m, s, h, mode)?;
                    jobs.push(Job { spec, identification: None });
                }
            }
        }
    }
    let outcomes = crate::runs::map_ordered(&jobs, parallel, |job| {
        let out = match job.identification {
            None => Outcome::run(crate::scenario::run(&job.spec)?.summary.j),
            Some(i) => match idents.get(i).cloned().flatten() {
                Some(id) if wiring::identification_failed(&id) => {
                    Outcome { j: None, identification_failed: true }
                }
                id => Outcome::run(crate::scenario::run_identified(&job.spec, id)?.summary.j),
            },
        };
        tick();
        Ok(out)
    })?;
    let slice =
        |start: usize| outcomes.get(start..start + n).map(<[_]>::to_vec).unwrap_or_default();
    let js = |o: Vec<Outcome>| o.into_iter().map(|o| o.j).collect::<Vec<_>>();
    let obs_vel = cells.len() * n;
    let plant_pos_start = obs_vel + vel_cells.len() * n;
    let plant_vel_start = plant_pos_start + plant_pos.len() * 2 * n;
    let group = |c: &Cell, obs: usize, plant: &[(PlantKey, Cell)], start: usize| {
        let pi = plant.iter().position(|(k, _)| *k == c.plant_key()).unwrap_or(0);
        let none = js(slice(start + pi * 2 * n));
        let ffb = slice(start + (pi * 2 + 1) * n);
        let mut m = BTreeMap::new();
        m.insert(Method::Observer, CellStats::from_outcomes(seeds.to_vec(), &slice(obs), &none));
        m.insert(Method::FrictionFeedback, CellStats::from_outcomes(seeds.to_vec(), &ffb, &none));
        m.insert(Method::None, CellStats::from_runs(seeds.to_vec(), none, &[]));
        m
    };
    let mut out = Vec::with_capacity(cells.len());
    let mut vi = 0;
    for (ci, c) in cells.iter().enumerate() {
        let pos = group(c, ci * n, &plant_pos, plant_pos_start);
        let vel = if velocity(c) {
            let v = group(c, obs_vel + vi * n, &plant_vel, plant_vel_start);
            vi += 1;
            v
        } else {
            BTreeMap::new()
        };
        out.push(CellResult::new(*c, pos, vel));
    }
    Ok(out)
}

fn count_cells(cells: &[Cell], seeds: usize, velocity: VelocityFilter<'_>) -> u64 {
    let vel: Vec<Cell> = cells.iter().filter(|c| velocity(c)).copied().collect();
    let ident = identified_keys(cells).len() + identified_keys(&vel).len();
    let plant = unique_plant_keys(cells).len() + unique_plant_keys(&vel).len();
    ((ident + cells.len() + vel.len() + 2 * plant) * seeds) as u64
}

/// Number of runs of the whole study (for the progress bar and the cost note).
pub fn run_count(design: &StudyDesign) -> u64 {
    let report = design.report_seeds.len();
    let gain_sweep = |c: &Cell| design.in_gain_sweep(c);
    let one: Vec<Cell> = design.one_factor_cells().into_iter().map(|(_, c)| c).collect();
    // The ideal `h` is chosen while the study runs: count with one that is not the baseline's
    // (an upper bound).
    let b = design.baseline.sample_period;
    let h = design.sample_periods.iter().copied().find(|h| *h != b).unwrap_or(b);
    let ideal = Cell { sample_period: h, ..design.ideal };
    let fact: Vec<Cell> = if design.factorial {
        design.factorial_cells(&ideal).into_iter().map(|(_, c)| c).collect()
    } else {
        Vec::new()
    };
    1 + count_cells(&design.selection_cells(), design.selection_seeds.len(), &|_| false)
        + count_cells(&one, report, &gain_sweep)
        + count_cells(&fact, report, &|_| false)
        + factor2::run_count(design)
}

/// Runs the study: the lab's integral rate from the baseline identification; the `h` and
/// gain sweeps on the selection seeds and the choice of the ideal `h` and gain; then on the
/// report seeds the one-factor sweeps, the factorial and the feedback-factor sweep. `tick`
/// is called after every run.
///
/// # Errors
/// An invalid design, or a scenario error (not a divergence: diverged runs are results).
pub fn run_study(
    design: &StudyDesign,
    parallel: bool,
    tick: &(dyn Fn() + Sync),
) -> Result<StudyResults> {
    design.check()?;
    let baseline_id = identify(&cell_spec(&design.baseline, Method::Observer, 0, design.horizon)?)?;
    tick();
    let lab_sigma0 = baseline_id.map_or(dahl_equivalent()?.0, |m| m.0);
    let lab_rate = crate::registry::LAB_OBSERVER_GAIN * lab_sigma0;
    let mut results = assemble(design, lab_sigma0, &mut |cells, seeds, in_gain| {
        run_cells(design, cells, seeds, in_gain, lab_rate, parallel, tick)
    })?;
    results.factor2 = factor2::run(design, parallel, tick)?;
    Ok(results)
}

/// Where [`assemble`] gets the results of `cells` on `seeds` (`in_gain_sweep` marks the
/// cells also run in velocity mode).
pub(crate) type CellSource<'a> =
    dyn FnMut(&[Cell], &[u64], &dyn Fn(&Cell) -> bool) -> Result<Vec<CellResult>> + 'a;

/// The study's steps on cell results from `cells(cells, seeds, in_gain_sweep)` — run here
/// ([`run_study`]) or read from a merged sweep ([`cells::results_from_cells`]): the choices
/// on the selection seeds (position mode), the one-factor cells and the factorial on the
/// report seeds. The factor-2 part is left empty.
///
/// # Errors
/// Those of `cells`.
pub(crate) fn assemble(
    design: &StudyDesign,
    lab_sigma0: f64,
    cells: &mut CellSource<'_>,
) -> Result<StudyResults> {
    let sel = cells(&design.selection_cells(), &design.selection_seeds, &|_| false)?;
    let b = design.baseline;
    let gains: Vec<CellResult> =
        sel.iter().filter(|r| design.in_gain_sweep(&r.cell)).cloned().collect();
    let hs: Vec<CellResult> = sel
        .iter()
        .filter(|r| Cell { sample_period: b.sample_period, ..r.cell }.same(&b))
        .cloned()
        .collect();
    let best_gain = Selection::choose(&gains, b.gain);
    let best_sample_period = Selection::choose_sample_period(&hs, design.ideal.sample_period);
    let tagged = design.one_factor_cells();
    let one: Vec<Cell> = tagged.iter().map(|(_, c)| *c).collect();
    let results = cells(&one, &design.report_seeds, &|c| design.in_gain_sweep(c))?;
    let one_factor: Vec<(Option<Factor>, CellResult)> =
        tagged.iter().map(|(f, _)| *f).zip(results).collect();
    let ideal = Cell { gain: best_gain, sample_period: best_sample_period, ..design.ideal };
    let factorial = if design.factorial {
        let fc = design.factorial_cells(&ideal);
        let fcells: Vec<Cell> = fc.iter().map(|(_, c)| *c).collect();
        let r = cells(&fcells, &design.report_seeds, &|_| false)?;
        fc.iter().map(|(m, _)| *m).zip(r).collect()
    } else {
        Vec::new()
    };
    Ok(StudyResults {
        design: design.clone(),
        lab_sigma0,
        lab_integral_rate: crate::registry::LAB_OBSERVER_GAIN * lab_sigma0,
        selection: Selection { cells: sel, best_gain, best_sample_period },
        one_factor,
        ideal,
        factorial,
        factor2: factor2::Factor2Results::default(),
    })
}
