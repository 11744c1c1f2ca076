//! What the runs of a cell give: each run's status ([`RunStatus`], [`classify`]), the
//! statistics over seeds per method ([`CellStats`]), a cell's result with its paired gap
//! ([`CellResult`]), and the choices made on the selection seeds ([`Selection`]).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::cell::{Cell, Method, Mode};
use super::stats::Estimate;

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
