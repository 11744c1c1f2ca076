//! The result of one scenario and the `summary.json` of SPEC §7.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::error::{ExperimentError, Result};
use crate::output::TimeSeries;

/// `ok` or `diverged` (SPEC §7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// The run reached its horizon; `J` is set.
    Ok,
    /// The pendulum fell or a state stopped being finite; `J` is null.
    Diverged,
}

/// One scenario's entry in `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScenarioSummary {
    /// Scenario id.
    pub id: String,
    /// `ok` or `diverged`.
    pub status: Status,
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
    /// Why it diverged, else null.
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
    /// A copy with the wall time zeroed, for byte-for-byte comparisons.
    #[must_use]
    pub fn deterministic(&self) -> Self {
        Self { wall_time_s: 0.0, ..self.clone() }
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
