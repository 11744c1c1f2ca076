//! The result of one scenario and the `summary.json` of SPEC §7.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::error::{ExperimentError, Result};
use crate::output::TimeSeries;

/// `ok`, `diverged` (SPEC §7) or `failed`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// The run reached its horizon; `J` is set.
    Ok,
    /// The pendulum fell or a state stopped being finite; `J` is null.
    Diverged,
    /// The scenario could not be run (a failed design or identification, an invalid
    /// parameter); `reason` says why, `J` is null. The other scenarios of the run still run.
    Failed,
}

/// Position or velocity mode, as the summary records it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ModeKind {
    /// Position mode (`-pos`).
    Position,
    /// Velocity tracking (`-vel`).
    Velocity,
}

impl ModeKind {
    /// The mode of a spec.
    pub fn of(mode: &crate::spec::ModeSpec) -> Self {
        match mode {
            crate::spec::ModeSpec::Position => Self::Position,
            crate::spec::ModeSpec::Velocity { .. } => Self::Velocity,
        }
    }
}

/// One scenario's entry in `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScenarioSummary {
    /// Scenario id.
    pub id: String,
    /// `ok`, `diverged` or `failed`.
    pub status: Status,
    /// Position or velocity mode.
    pub mode: ModeKind,
    /// `J` of SPEC §6 of the evaluation run, null when diverged.
    #[serde(rename = "J")]
    pub j: Option<f64>,
    /// The state part of `J`, `(1/T) Σ h xᵀQx` (`J = J_state + J_control`), null when
    /// diverged.
    #[serde(rename = "J_state")]
    pub j_state: Option<f64>,
    /// The control part of `J`, `(1/T) Σ h R u²`, null when diverged.
    #[serde(rename = "J_control")]
    pub j_control: Option<f64>,
    /// Time at which a diverged run was stopped (s), else null.
    pub diverged_at: Option<f64>,
    /// Why it diverged or failed, else null.
    pub reason: Option<String>,
    /// Parameters identified in the identification run (name → value), empty if none.
    pub identified: BTreeMap<String, f64>,
    /// Seed of the sensor noise.
    pub seed: u64,
    /// Sample period (s).
    pub sample_period: f64,
    /// Horizon (s).
    pub horizon: f64,
    /// Samples simulated in the evaluation run.
    pub samples: usize,
    /// Wall-clock time of the scenario (both runs), s. The only field that is not a
    /// deterministic function of the scenario: [`ScenarioSummary::deterministic`] zeroes it.
    pub wall_time_s: f64,
}

impl ScenarioSummary {
    /// The entry of a scenario that could not be run, with the error as its reason.
    pub fn failed(spec: &crate::spec::ScenarioSpec, error: &crate::ExperimentError) -> Self {
        Self {
            id: spec.id.clone(),
            status: Status::Failed,
            mode: ModeKind::of(&spec.mode),
            j: None,
            j_state: None,
            j_control: None,
            diverged_at: None,
            reason: Some(error.to_string()),
            identified: BTreeMap::new(),
            seed: spec.seed,
            sample_period: spec.sample_period,
            horizon: spec.horizon,
            samples: 0,
            wall_time_s: 0.0,
        }
    }

    /// A copy with the wall time zeroed, for byte-for-byte comparisons.
    #[must_use]
    pub fn deterministic(&self) -> Self {
        Self { wall_time_s: 0.0, ..self.clone() }
    }
}

impl ScenarioResult {
    /// The result of a scenario that could not be run: its summary entry, no traces.
    pub fn failed(spec: &crate::spec::ScenarioSpec, error: &crate::ExperimentError) -> Self {
        Self {
            summary: ScenarioSummary::failed(spec, error),
            trace: TimeSeries::default(),
            identification_trace: None,
            files: TraceFiles::default(),
        }
    }

    /// Whether the scenario failed (it has no traces).
    pub fn is_failed(&self) -> bool {
        self.summary.status == Status::Failed
    }
}

/// A scenario's full result: the summary entry and the recorded traces.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioResult {
    /// The summary entry.
    pub summary: ScenarioSummary,
    /// The evaluation run's trace.
    pub trace: TimeSeries,
    /// The identification run's trace, for identified scenarios.
    pub identification_trace: Option<TimeSeries>,
    /// The CSV files the traces were streamed to (evaluation, identification), if they were;
    /// the series above are then thinned copies for figures.
    pub files: TraceFiles,
}

/// The CSV files of a scenario's streamed traces.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct TraceFiles {
    /// The evaluation run's `ID.csv`.
    pub trace: Option<std::path::PathBuf>,
    /// The identification run's `ID-identification.csv`.
    pub identification: Option<std::path::PathBuf>,
}

/// `summary.json`: `{"scenarios": [...]}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// One entry per scenario, in registry order.
    pub scenarios: Vec<ScenarioSummary>,
}

impl Summary {
    /// Pretty JSON text with a trailing newline.
    ///
    /// # Errors
    /// [`ExperimentError::Serialise`] (never for finite data; non-finite numbers become null).
    pub fn to_json(&self) -> Result<String> {
        let mut s = serde_json::to_string_pretty(self).map_err(|e| ExperimentError::Serialise {
            what: "summary.json",
            reason: e.to_string(),
        })?;
        s.push('\n');
        Ok(s)
    }
}
