//! What a calibration run does ([`Settings`]) and what one evaluation of the search gives
//! ([`Evaluated`]).

use serde::{Deserialize, Serialize};

use crate::calibration::evidence;
use crate::error::{ExperimentError, Result};
use crate::lab::family::Member;

/// Version of the stored calibration's format.
pub const FORMAT_VERSION: u32 = 5;
/// Without a consistent vector, the ensemble is the vectors with cost ≤ this × the best.
pub const NEAR_BEST: f64 = 2.0;
/// Largest budget (evaluations).
pub const MAX_BUDGET: usize = 100_000;

/// What a calibration run does.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    /// Seed of the scan's points.
    pub seed: u64,
    /// Evaluations of the search (scan + restarts); the held-out refinements add
    /// `holdout_budget` each.
    pub budget: usize,
    /// Nelder–Mead restarts.
    pub restarts: usize,
    /// Evaluations of each held-out refinement.
    pub holdout_budget: usize,
    /// Noise seeds (offsets from [`crate::lab::SEED`]) of the cost.
    pub seeds: Vec<u64>,
    /// Noise seeds of the report (disjoint from `seeds`).
    pub report_seeds: Vec<u64>,
    /// Horizon of every run (s).
    pub horizon: f64,
    /// Whether the cost also scores the five velocity-mode runs staying up
    /// (`velocity-upright`, figures 13–18); on for the stored calibration (off with
    /// `cargo xtask calibrate-lab --without-velocity-upright`) and for the reduced budget.
    #[serde(default)]
    pub velocity_upright_in_cost: bool,
    /// Share of the penalty window that the model-based methods spend in their
    /// identification phase (`evidence::with_identification_share`): 0 for the stored
    /// calibration (SPEC §5.2's reading), another reading with `cargo xtask calibrate-lab
    /// --identification-share W`.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub identification_share: f64,
    /// Noise seeds of the numerics check ([`numerics_check`](super::numerics_check); disjoint from `seeds` and
    /// `report_seeds`; empty: no check).
    pub numerics_seeds: Vec<u64>,
}

#[allow(clippy::trivially_copy_pass_by_ref)] // serde's `skip_serializing_if` passes a reference
fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

impl Settings {
    /// The stored calibration's settings with `budget` evaluations.
    pub fn full(budget: usize) -> Self {
        Self {
            seed: 2004,
            budget,
            restarts: 4,
            holdout_budget: 0,
            seeds: (0..4).collect(),
            report_seeds: (100..108).collect(),
            horizon: 20.0,
            velocity_upright_in_cost: true,
            identification_share: 0.0,
            numerics_seeds: (200..232).collect(),
        }
    }

    /// The reduced budget of the fingerprint test.
    pub fn reduced() -> Self {
        Self {
            seed: 2004,
            budget: 12,
            restarts: 2,
            holdout_budget: 2,
            seeds: vec![0, 1],
            report_seeds: vec![100],
            horizon: 2.0,
            velocity_upright_in_cost: true,
            identification_share: 0.0,
            numerics_seeds: vec![200],
        }
    }

    pub(super) fn check(&self) -> Result<()> {
        let bad = |name, value: f64, reason| {
            Err(ExperimentError::InvalidParameter { name, value, reason })
        };
        if self.budget < 2 * (self.restarts.max(1)) || self.budget > MAX_BUDGET {
            return bad("budget", self.budget as f64, "must be 2 × restarts ..= 100000");
        }
        if self.seeds.is_empty() || self.report_seeds.is_empty() {
            return bad("seeds", 0.0, "need calibration and report seeds");
        }
        if self.seeds.iter().any(|s| self.report_seeds.contains(s)) {
            return bad("report_seeds", 0.0, "must be disjoint from the calibration seeds");
        }
        if self
            .numerics_seeds
            .iter()
            .any(|s| self.seeds.contains(s) || self.report_seeds.contains(s))
        {
            return bad(
                "numerics_seeds",
                0.0,
                "must be disjoint from the calibration and report seeds",
            );
        }
        if !(self.horizon.is_finite() && self.horizon >= 1.0 && self.horizon <= 100.0) {
            return bad("horizon", self.horizon, "must be in 1 ..= 100 s");
        }
        let w = self.identification_share;
        if !(w.is_finite() && (0.0..=evidence::MAX_IDENTIFICATION_SHARE).contains(&w)) {
            return bad("identification_share", w, "must be in 0 ..= 0.5");
        }
        Ok(())
    }
}

/// One evaluated vector.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Evaluated {
    /// The member.
    pub member: Member,
    /// Its cost.
    pub cost: f64,
    /// Its cost without each `J` in turn (held-out costs).
    pub held_costs: [f64; 5],
    /// Whether it meets every item of the cost.
    pub consistent: bool,
    /// Its mean `J` per method (calibration seeds).
    pub j: [f64; 5],
    /// The observer gain tuned on the calibration seeds ([`OBSERVER_K_GRID`](super::OBSERVER_K_GRID)).
    pub observer_k: f64,
}
