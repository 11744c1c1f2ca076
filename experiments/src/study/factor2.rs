//! The thesis's factor 2 on the state feedback (§7: "for reasons not fully understood"):
//! every lab method (position mode) with the actuator gain {0.5, 0.75, 1} × the feedback
//! factor {1, 2}, and what the numbers say about it.
//!
//! Hypothesis tested: the rig's motor delivered less torque than the model assumed, and the
//! factor 2 restored the designed loop gain (actuator gain × factor ≈ 1). If so, the factor
//! lowers `J` when the actuator is weak (gain 0.5) and raises it when the actuator is right
//! (gain 1). The verdict in [`conclusions`] is computed from which way the factor moves `J`
//! at each actuator gain, for the majority of the methods.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

use super::{CellStats, StudyDesign};
use crate::error::Result;

/// Actuator gains of the sweep.
pub const ACTUATOR_GAINS: [f64; 3] = [0.5, 0.75, 1.0];
/// Feedback factors of the sweep.
pub const FACTORS: [f64; 2] = [1.0, 2.0];
/// The lab methods, as registry stems, in the thesis's table order.
pub const METHODS: [&str; 5] = ["lab-none", "lab-static", "lab-pi", "lab-ffb", "lab-dahl-observer"];

/// One (actuator gain, factor, method) cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Factor2Cell {
    /// Actuator gain.
    pub actuator_gain: f64,
    /// Feedback factor.
    pub factor: f64,
    /// Method stem.
    pub method: String,
    /// `J` over the seeds.
    pub stats: CellStats,
}

/// The sweep's results.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Factor2Results {
    /// Every cell, gains outer, factors, then methods.
    pub cells: Vec<Factor2Cell>,
}

impl Factor2Results {
    /// Mean `J` of a cell.
    pub fn mean(&self, gain: f64, factor: f64, method: &str) -> Option<f64> {
        self.cells
            .iter()
            .find(|c| c.actuator_gain == gain && c.factor == factor && c.method == method)
            .and_then(|c| c.stats.mean)
    }
}

/// Runs of the sweep (for the progress bar).
pub fn run_count(design: &StudyDesign) -> u64 {
    (ACTUATOR_GAINS.len() * FACTORS.len() * METHODS.len()) as u64 * design.seeds
}

/// Runs the sweep with the design's seeds and horizon.
///
/// # Errors
/// A scenario error.
pub fn run(
    design: &StudyDesign,
    parallel: bool,
    tick: &(dyn Fn() + Sync),
) -> Result<Factor2Results> {
    let mut keys = Vec::new();
    let mut jobs = Vec::new();
    for &g in &ACTUATOR_GAINS {
        for &f in &FACTORS {
            for m in METHODS {
                keys.push((g, f, m));
                for s in 0..design.seeds {
                    let mut spec = crate::registry::find(&format!("{m}-pos"))?;
                    spec.id = format!("factor2-{m}-g{g}-f{f}-s{s}");
                    spec.actuator.gain = g;
                    spec.design.factor = f;
                    spec.seed = crate::lab::SEED + s;
                    spec.horizon = design.horizon;
                    spec.identification_horizon = design.horizon;
                    jobs.push(Some(spec));
                }
            }
        }
    }
    let j = super::run_jobs(&jobs, parallel, tick)?;
    let seeds = design.seeds as usize;
    let cells = keys
        .into_iter()
        .zip(j.chunks(seeds.max(1)))
        .map(|((g, f, m), runs)| Factor2Cell {
            actuator_gain: g,
            factor: f,
            method: m.to_owned(),
            stats: CellStats::from_runs(runs.to_vec()),
        })
        .collect();
    Ok(Factor2Results { cells })
}

/// How the factor 2 moves `J` at one actuator gain.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FactorVerdict {
    /// `J` lower with the factor for most methods.
    Helps,
    /// `J` higher with the factor for most methods.
    Hurts,
    /// No majority (or too many diverged runs).
    Mixed,
}

/// Per actuator gain: how many methods the factor 2 helps, hurts, and the verdict.
pub fn verdicts(r: &Factor2Results) -> BTreeMap<String, (usize, usize, FactorVerdict)> {
    let mut out = BTreeMap::new();
    for &g in &ACTUATOR_GAINS {
        let (mut helps, mut hurts) = (0, 0);
        for m in METHODS {
            // A diverged run counts as the worst outcome.
            let j1 = r.mean(g, FACTORS[0], m).unwrap_or(f64::INFINITY);
            let j2 = r.mean(g, FACTORS[1], m).unwrap_or(f64::INFINITY);
            if j2 < j1 {
                helps += 1;
            } else if j2 > j1 {
                hurts += 1;
            }
        }
        let half = METHODS.len() / 2;
        let v = if helps > half {
            FactorVerdict::Helps
        } else if hurts > half {
            FactorVerdict::Hurts
        } else {
            FactorVerdict::Mixed
        };
        out.insert(format!("{g}"), (helps, hurts, v));
    }
    out
}

/// Method pairs ordered as in the thesis's lab table (`J` pos: ffb < PI < static < observer
/// < none), out of 10, at one (gain, factor).
pub fn thesis_order_agreement(r: &Factor2Results, gain: f64, factor: f64) -> usize {
    let thesis: BTreeMap<&str, f64> = crate::lab::THESIS_J.iter().copied().collect();
    let mut agree = 0;
    for (i, a) in METHODS.iter().enumerate() {
        for b in &METHODS[i + 1..] {
            let (Some(ta), Some(tb)) = (thesis.get(a), thesis.get(b)) else { continue };
            let ja = r.mean(gain, factor, a).unwrap_or(f64::INFINITY);
            let jb = r.mean(gain, factor, b).unwrap_or(f64::INFINITY);
            if (ta < tb) == (ja < jb) {
                agree += 1;
            }
        }
    }
    agree
}

/// The generated conclusions of the sweep.
pub fn conclusions(r: &Factor2Results) -> String {
    let v = verdicts(r);
    let mut s = String::new();
    let word = |x: FactorVerdict| match x {
        FactorVerdict::Helps => "lowers",
        FactorVerdict::Hurts => "raises",
        FactorVerdict::Mixed => "does not consistently move",
    };
    for &g in &ACTUATOR_GAINS {
        if let Some((helps, hurts, verdict)) = v.get(&format!("{g}")) {
            let none =
                |f| r.mean(g, f, "lab-none").map_or("diverged".to_owned(), |j| format!("{j:.3}"));
            let _ = write!(
                s,
                "With actuator gain {g} the factor 2 {} J (lower for {helps}, higher for {hurts} of {} methods; no compensation {} → {}). ",
                word(*verdict),
                METHODS.len(),
                none(FACTORS[0]),
                none(FACTORS[1]),
            );
        }
    }
    let at = |g: f64| v.get(&format!("{g}")).map(|x| x.2);
    let weak = at(ACTUATOR_GAINS[0]);
    let nominal = at(ACTUATOR_GAINS[2]);
    let verdict = match (weak, nominal) {
        (Some(FactorVerdict::Helps), Some(FactorVerdict::Hurts)) => {
            "So the factor 2 is what a weak actuator needs and harms a correct one: an actuator delivering about half the design torque explains it."
        }
        (Some(FactorVerdict::Helps), Some(FactorVerdict::Helps)) => {
            "The factor 2 helps even with a correct actuator: a higher loop gain is simply better for this penalty, so an actuator gain mismatch is not needed to explain it (it does not single it out)."
        }
        (Some(FactorVerdict::Hurts), _) => {
            "The factor 2 hurts even with a weak actuator: an actuator gain mismatch does not explain it."
        }
        _ => {
            "The numbers do not single out an actuator gain mismatch as the reason for the factor 2."
        }
    };
    s.push_str(verdict);
    let mut best = (0usize, ACTUATOR_GAINS[0], FACTORS[0]);
    for &g in &ACTUATOR_GAINS {
        for &f in &FACTORS {
            let a = thesis_order_agreement(r, g, f);
            if a > best.0 {
                best = (a, g, f);
            }
        }
    }
    let _ = write!(
        s,
        " The thesis's ranking of the five methods is matched best with actuator gain {} and factor {} ({} of 10 method pairs in the thesis's order).",
        best.1, best.2, best.0
    );
    s
}
