//! The thesis's factor 2 on the state feedback (§7: "for reasons not fully understood"):
//! every lab method (position mode) with the actuator gain {0.5, the lab's, 1} × the
//! feedback factor {1, 2}, on the report seeds, and what the numbers say about it.
//!
//! The thesis needed the factor "to keep the pendulum upright at all", so the first question
//! is whether the pendulum stays up: the share of runs that diverge (the pendulum falls,
//! SPEC §6) with and without the factor. `J` comes second, compared only between runs that
//! stayed up and stable, paired by seed, with 95 % intervals.
//!
//! Hypothesis tested: the rig's motor delivered less torque than the model assumed, and the
//! factor 2 restored the designed loop gain (actuator gain × factor ≈ 1). If so, without the
//! factor the pendulum falls (or `J` is worse) with a weak actuator and not with a correct one.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

use super::stats::Estimate;
use super::{CellStats, Method, Outcome, ParameterError, RunStatus, StudyDesign, paired};
use crate::error::Result;
use crate::spec::ScenarioSpec;

/// Actuator gains of the sweep besides the lab's own (see [`actuator_gains`]).
pub const ACTUATOR_GAINS: [f64; 2] = [0.5, 1.0];
/// Feedback factors of the sweep.
pub const FACTORS: [f64; 2] = [1.0, 2.0];
/// The lab methods, as registry stems, in the thesis's table order.
pub const METHODS: [&str; 5] = ["lab-none", "lab-static", "lab-pi", "lab-ffb", "lab-dahl-observer"];

/// The lab's actuator gain, as the registry's `lab-none-pos` describes it.
///
/// # Errors
/// `lab-none-pos` is not registered.
pub fn lab_actuator_gain() -> Result<f64> {
    Ok(crate::registry::find("lab-none-pos")?.actuator.gain)
}

/// The swept actuator gains: [`ACTUATOR_GAINS`] and the lab's, ascending.
///
/// # Errors
/// As [`lab_actuator_gain`].
pub fn actuator_gains() -> Result<Vec<f64>> {
    let mut g: Vec<f64> = ACTUATOR_GAINS.to_vec();
    let lab = lab_actuator_gain()?;
    if !g.contains(&lab) {
        g.push(lab);
    }
    g.sort_by(f64::total_cmp);
    Ok(g)
}

/// One (actuator gain, factor, method) cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Factor2Cell {
    /// Actuator gain.
    pub actuator_gain: f64,
    /// Feedback factor.
    pub factor: f64,
    /// Method stem.
    pub method: String,
    /// `J` over the seeds (stability against `lab-none` at the same gain, factor and seed).
    pub stats: CellStats,
}

/// The sweep's results.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Factor2Results {
    /// The lab's actuator gain.
    pub lab_gain: f64,
    /// The swept actuator gains, ascending.
    pub gains: Vec<f64>,
    /// Every cell, gains outer, factors, then methods.
    pub cells: Vec<Factor2Cell>,
}

impl Factor2Results {
    /// A cell.
    pub fn cell(&self, gain: f64, factor: f64, method: &str) -> Option<&Factor2Cell> {
        self.cells
            .iter()
            .find(|c| c.actuator_gain == gain && c.factor == factor && c.method == method)
    }

    /// Mean `J` of a cell over its stable seeds.
    pub fn mean(&self, gain: f64, factor: f64, method: &str) -> Option<f64> {
        self.cell(gain, factor, method).and_then(|c| c.stats.mean())
    }

    /// `(diverged, runs)` of one method at one gain and factor.
    pub fn falls_of(&self, gain: f64, factor: f64, method: &str) -> (usize, usize) {
        self.cell(gain, factor, method).map_or((0, 0), |c| (c.stats.diverged, c.stats.j.len()))
    }

    /// The methods that fell at least once at one gain and factor, as `"m d of n"`.
    pub fn fallen_methods(&self, gain: f64, factor: f64) -> Vec<String> {
        METHODS
            .iter()
            .filter_map(|m| {
                let (d, n) = self.falls_of(gain, factor, m);
                (d > 0).then(|| format!("{m} {d} of {n}"))
            })
            .collect()
    }

    /// `(diverged, runs)` over every method at one gain and factor.
    pub fn falls(&self, gain: f64, factor: f64) -> (usize, usize) {
        self.cells
            .iter()
            .filter(|c| c.actuator_gain == gain && c.factor == factor)
            .fold((0, 0), |(d, n), c| (d + c.stats.diverged, n + c.stats.j.len()))
    }
}

/// The sweep's cells and their runs (cells outer, then the report seeds).
type Jobs = (Vec<(f64, f64, &'static str)>, Vec<ScenarioSpec>);

fn jobs(design: &StudyDesign, gains: &[f64]) -> Result<Jobs> {
    let mut keys = Vec::new();
    let mut jobs = Vec::new();
    for &g in gains {
        for &f in &FACTORS {
            for m in METHODS {
                keys.push((g, f, m));
                for &s in &design.report_seeds {
                    let mut spec = crate::registry::find(&format!("{m}-pos"))?;
                    spec.id = format!("factor2-{m}-g{g}-f{f}-s{s}");
                    spec.actuator.gain = g;
                    spec.design.factor = f;
                    spec.seed = crate::lab::SEED + s;
                    spec.horizon = design.horizon;
                    spec.identification_horizon = design.horizon;
                    jobs.push(spec);
                }
            }
        }
    }
    Ok((keys, jobs))
}

/// The hashes of the study's baseline-cell runs (position mode, report seeds) that the
/// sweep's cells at the lab's actuator gain and factor repeat: no compensation, friction
/// feedback and, if its parameters are identified, the observer.
fn baseline_hashes(design: &StudyDesign) -> Result<Vec<[u8; 32]>> {
    let mut out = Vec::new();
    for m in Method::ALL {
        if m == Method::Observer && design.baseline.parameters != ParameterError::Identified {
            continue;
        }
        for &s in &design.report_seeds {
            let spec = super::wiring::cell_spec(&design.baseline, m, s, design.horizon)?;
            out.push(crate::runs::spec_hash(&spec)?);
        }
    }
    Ok(out)
}

/// Runs of the sweep: every (gain, factor, method) cell on every report seed, less those
/// that are the study's baseline-cell runs (computed once).
pub fn run_count(design: &StudyDesign) -> u64 {
    let count = || -> Result<u64> {
        let (_, specs) = jobs(design, &actuator_gains()?)?;
        let base = baseline_hashes(design)?;
        let mut n = 0;
        for s in &specs {
            if !base.contains(&crate::runs::spec_hash(s)?) {
                n += 1;
            }
        }
        Ok(n)
    };
    count().unwrap_or_else(|_| {
        let gains = actuator_gains().map_or(ACTUATOR_GAINS.len() + 1, |g| g.len());
        (gains * FACTORS.len() * METHODS.len() * design.report_seeds.len()) as u64
    })
}

/// Runs the sweep with the design's report seeds and horizon, each run through `cache`
/// (where the study's baseline cell left its runs).
///
/// # Errors
/// A scenario error.
pub(crate) fn run(
    design: &StudyDesign,
    parallel: bool,
    tick: &(dyn Fn() + Sync),
    cache: &super::StudyCache,
) -> Result<Factor2Results> {
    let gains = actuator_gains()?;
    let seeds = &design.report_seeds;
    let (keys, jobs) = jobs(design, &gains)?;
    let j = crate::runs::map_ordered(&jobs, parallel, |spec| {
        let out = cache.get_or_compute(spec, || {
            let r = crate::scenario::run(spec).map(|r| Outcome::run(r.summary.j));
            tick();
            r
        })?;
        Ok(out.j)
    })?;
    let n = seeds.len().max(1);
    let runs: Vec<Vec<Option<f64>>> = j.chunks(n).map(<[_]>::to_vec).collect();
    let mut cells = Vec::with_capacity(keys.len());
    for (i, (g, f, m)) in keys.iter().enumerate() {
        // `lab-none` is the first method of each (gain, factor) block.
        let none_index = i - i % METHODS.len();
        let none = runs.get(none_index).cloned().unwrap_or_default();
        let own = runs.get(i).cloned().unwrap_or_default();
        let reference: &[Option<f64>] = if *m == METHODS[0] { &[] } else { &none };
        cells.push(Factor2Cell {
            actuator_gain: *g,
            factor: *f,
            method: (*m).to_owned(),
            stats: CellStats::from_runs(seeds.clone(), own, reference),
        });
    }
    Ok(Factor2Results { lab_gain: lab_actuator_gain()?, gains, cells })
}

/// What the factor 2 does at one actuator gain.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GainVerdict {
    /// The actuator gain.
    pub actuator_gain: f64,
    /// `(diverged, runs)` without the factor (factor 1).
    pub falls_without: (usize, usize),
    /// `(diverged, runs)` with the factor 2.
    pub falls_with: (usize, usize),
    /// Methods whose `J` the factor lowers significantly (paired, stable seeds).
    pub lowers: Vec<String>,
    /// Methods whose `J` the factor raises significantly.
    pub raises: Vec<String>,
    /// Methods with no significant difference (or too few stable pairs).
    pub unclear: Vec<String>,
}

impl GainVerdict {
    /// The factor keeps the pendulum up where it otherwise falls: more falls without it.
    pub fn factor_keeps_it_up(&self) -> bool {
        self.falls_without.0 > self.falls_with.0
    }
}

/// Per actuator gain: falls with and without the factor, and the paired `J` differences
/// `J(factor 2) − J(factor 1)` per method with their 95 % intervals.
pub fn verdicts(r: &Factor2Results) -> Vec<GainVerdict> {
    r.gains
        .iter()
        .map(|&g| {
            let (mut lowers, mut raises, mut unclear) = (Vec::new(), Vec::new(), Vec::new());
            for m in METHODS {
                let d = match (r.cell(g, FACTORS[1], m), r.cell(g, FACTORS[0], m)) {
                    (Some(a), Some(b)) => Estimate::of(&paired(&a.stats, &b.stats)),
                    _ => None,
                };
                match d {
                    Some(d) if d.negative() => lowers.push(m.to_owned()),
                    Some(d) if d.positive() => raises.push(m.to_owned()),
                    _ => unclear.push(m.to_owned()),
                }
            }
            GainVerdict {
                actuator_gain: g,
                falls_without: r.falls(g, FACTORS[0]),
                falls_with: r.falls(g, FACTORS[1]),
                lowers,
                raises,
                unclear,
            }
        })
        .collect()
}

/// Method pairs ordered as in the thesis's lab table (`J` pos: ffb < PI < static < observer
/// < none) at one (gain, factor), as `(agreeing, comparable)`: pairs with a method that has
/// no stable mean are not comparable and left out.
pub fn thesis_order_agreement(r: &Factor2Results, gain: f64, factor: f64) -> (usize, usize) {
    let thesis: BTreeMap<&str, f64> = crate::lab::THESIS_J.iter().copied().collect();
    let (mut agree, mut comparable) = (0, 0);
    for (i, a) in METHODS.iter().enumerate() {
        for b in &METHODS[i + 1..] {
            let (Some(ta), Some(tb)) = (thesis.get(a), thesis.get(b)) else { continue };
            let stable_mean = |m: &str| {
                r.cell(gain, factor, m)
                    .filter(|c| c.stats.all_stable())
                    .and_then(|c| c.stats.mean())
            };
            let (Some(ja), Some(jb)) = (stable_mean(a), stable_mean(b)) else { continue };
            comparable += 1;
            if (ta < tb) == (ja < jb) {
                agree += 1;
            }
        }
    }
    (agree, comparable)
}

fn list(names: &[String]) -> String {
    match names.split_last() {
        None => "no method".to_owned(),
        Some((last, [])) => last.clone(),
        Some((last, rest)) => format!("{} and {last}", rest.join(", ")),
    }
}

/// The generated conclusions of the sweep: first whether the pendulum stays up, then `J`.
pub fn conclusions(r: &Factor2Results) -> String {
    let v = verdicts(r);
    let mut s = String::new();
    for g in &v {
        let (d1, n1) = g.falls_without;
        let (d2, n2) = g.falls_with;
        let lab = if g.actuator_gain == r.lab_gain { " (the lab's)" } else { "" };
        let upright = if d1 == 0 && d2 == 0 {
            "the pendulum stays up with and without the factor 2".to_owned()
        } else if d1 > d2 {
            format!(
                "the factor 2 keeps the pendulum up: it falls in {d1} of {n1} runs without it ({}) and {d2} of {n2} with it",
                list(&r.fallen_methods(g.actuator_gain, FACTORS[0]))
            )
        } else if d2 > d1 {
            format!(
                "the factor 2 makes the pendulum fall more often: {d2} of {n2} runs with it ({}), {d1} of {n1} without",
                list(&r.fallen_methods(g.actuator_gain, FACTORS[1]))
            )
        } else {
            format!("the pendulum falls in {d1} of {n1} runs with and without the factor 2")
        };
        let _ = write!(
            s,
            "With actuator gain {}{lab} {upright}; among the runs that stay up and stable, the factor 2 lowers J significantly (paired, 95 %) for {}, raises it for {}, and makes no significant difference for {}. ",
            gain_text(g.actuator_gain),
            list(&g.lowers),
            list(&g.raises),
            list(&g.unclear),
        );
    }
    let at = |x: f64| v.iter().find(|g| g.actuator_gain == x);
    let lab = at(r.lab_gain);
    let nominal = r.gains.last().and_then(|&g| at(g));
    // The thesis needed the factor for the state feedback itself (§7, before any
    // compensation), so the verdict is about no compensation, the bare state feedback.
    let bare = METHODS[0];
    let bare_needs = |g: f64| {
        let (without, with) = (r.falls_of(g, FACTORS[0], bare), r.falls_of(g, FACTORS[1], bare));
        without.0 > with.0
    };
    let verdict = match (lab, nominal) {
        (Some(l), Some(n))
            if bare_needs(l.actuator_gain)
                && !bare_needs(n.actuator_gain)
                && !n.factor_keeps_it_up() =>
        {
            let (d, k) = r.falls_of(l.actuator_gain, FACTORS[0], bare);
            format!(
                "So, as in the thesis, the bare state feedback ({bare}) needs the factor 2 to keep the pendulum upright with the lab's actuator gain {} (without it, it falls in {d} of {k} runs) and not with a correct actuator (gain {}): an actuator delivering less than the design torque reproduces the thesis's need for it.",
                gain_text(l.actuator_gain),
                gain_text(n.actuator_gain)
            )
        }
        (Some(l), _) if l.factor_keeps_it_up() && !bare_needs(l.actuator_gain) => {
            let (d, k) = r.falls_of(l.actuator_gain, FACTORS[0], bare);
            format!(
                "The virtual lab reproduces the thesis's need for the factor 2 only in part: with the lab's actuator gain {} the bare state feedback ({bare}) stays up without it in {} of {k} runs, as do all methods but those that fall ({}); the thesis needed the factor for the state feedback itself.",
                gain_text(l.actuator_gain),
                k - d,
                list(&r.fallen_methods(l.actuator_gain, FACTORS[0]))
            )
        }
        (Some(l), Some(n)) if l.factor_keeps_it_up() => format!(
            "The factor 2 keeps the pendulum up with the lab's actuator gain {} and also with gain {}: the need for it does not single out an actuator gain mismatch.",
            gain_text(l.actuator_gain),
            gain_text(n.actuator_gain)
        ),
        (Some(l), _) => {
            let (d, n) = l.falls_without;
            format!(
                "The virtual lab does not reproduce the thesis's need for the factor 2 to keep the pendulum upright: with the lab's actuator gain {} the pendulum falls in {d} of {n} runs without it. Whatever the factor does here, it does to J, not to whether the pendulum stays up.",
                gain_text(l.actuator_gain)
            )
        }
        _ => "The lab's actuator gain was not swept.".to_owned(),
    };
    s.push_str(&verdict);
    let mut best: Option<(usize, usize, f64, f64)> = None;
    for &g in &r.gains {
        for &f in &FACTORS {
            let (a, c) = thesis_order_agreement(r, g, f);
            if c > 0 && best.is_none_or(|b| a * b.1 > b.0 * c) {
                best = Some((a, c, g, f));
            }
        }
    }
    if let Some((a, c, g, f)) = best {
        let g = gain_text(g);
        let _ = write!(
            s,
            " The thesis's ranking of the five methods is matched best (by mean J on the report seeds) with actuator gain {g} and factor {f}: {a} of {c} comparable method pairs in the thesis's order."
        );
    }
    s
}

/// A run status count for tables: `"d/n"` diverged.
pub fn fallen(stats: &CellStats) -> String {
    format!(
        "{}/{}",
        stats.status.iter().filter(|s| **s == RunStatus::Diverged).count(),
        stats.status.len()
    )
}

/// An actuator gain for the report's sentences: three decimals, trailing zeros dropped
/// (the lab's calibrated gain has sixteen digits).
fn gain_text(x: f64) -> String {
    let t = format!("{x:.3}");
    t.trim_end_matches('0').trim_end_matches('.').to_owned()
}
