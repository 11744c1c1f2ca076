//! What the study's numbers say, on the report seeds: the gap `J_observer − J_ffb` per cell
//! with its 95 % interval, the effects of the `2⁶⁻¹` factorial with Holm-adjusted p-values,
//! effects read within their interactions, the hypotheses (non-friction torques, encoder
//! resolution) with intervals, the observer's best cell and every cell where it leads, the
//! choices made on the selection seeds, and the conclusions paragraph generated from these
//! numbers.
//!
//! Definitions (`G_s(c)`: the gap of cell `c` on report seed `s`, both runs stable):
//!
//! - gap of a cell — the [`Estimate`] of `G_s(c)` over the seeds (paired by seed);
//! - change of a one-factor level — `G_s(level) − G_s(baseline)`, over seeds;
//! - main effect of factor `f` on seed `s` — the mean of `G_s` over the factorial cells
//!   with `f` ideal minus the mean over those with `f` at the lab's level (16 and 16 of the
//!   half fraction's 32); its estimate is over seeds (paired);
//! - interaction of `f`, `g` on seed `s` — the mean of `G_s` over the cells where `f` and
//!   `g` are both ideal or both the lab's, minus the mean over the others: half of
//!   `G(f, g ideal) − G(f ideal) − G(g ideal) + G(neither)`, so the effect of `f` is
//!   `main ± interaction` at `g` ideal / the lab's;
//! - an effect *within* `g` — the same contrast of `f` over the 16 cells at one level of `g`;
//! - cells with an unstable, diverged or unidentified run on a seed are left out of that
//!   seed's contrasts (counted);
//! - *significant*: a single estimate, when its 95 % t-interval excludes 0; a factorial test,
//!   when its Holm-adjusted p-value over every main effect and two-factor interaction is
//!   below 0.05 ([`super::stats::holm`]).
//!
//! Every sentence of [`conclusions`] quotes the numbers its words are computed from.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::stats::{Estimate, holm};
use super::{
    Cell, CellResult, CellStats, Factor, Method, Mode, ParameterError, RunStatus, StudyResults,
    paired,
};

/// The rig's friction-feedback `J` (thesis §7.4).
pub const RIG_FFB: f64 = 0.512;
/// The rig's gap `J_obs − J_ffb` (1.055 − 0.512).
pub const RIG_GAP: f64 = 1.055 - 0.512;
/// Family-wise error rate of the factorial's tests.
pub const ALPHA: f64 = 0.05;
/// An interaction at least this fraction of a main effect's size is "comparable": the main
/// effect is then read within the interacting factor's levels.
pub const COMPARABLE: f64 = 0.5;

/// One factor's effect on the gap in the factorial.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FactorEffect {
    /// The factor.
    pub factor: Factor,
    /// Main effect on the gap (ideal − lab), over seeds.
    pub main_effect: Option<Estimate>,
    /// Two-sided t-test p-value of the main effect.
    pub p: Option<f64>,
    /// Holm-adjusted over every factorial test.
    pub p_holm: Option<f64>,
    /// Cell-seeds that entered the contrasts (of 32 per seed).
    pub cells: usize,
}

impl FactorEffect {
    /// Significant after Holm's correction.
    pub fn significant(&self) -> bool {
        self.p_holm.is_some_and(|p| p < ALPHA)
    }
}

/// A two-factor interaction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Interaction {
    /// First factor.
    pub a: Factor,
    /// Second factor.
    pub b: Factor,
    /// The interaction effect on the gap, over seeds.
    pub effect: Estimate,
    /// Two-sided t-test p-value.
    pub p: Option<f64>,
    /// Holm-adjusted over every factorial test.
    pub p_holm: Option<f64>,
}

impl Interaction {
    /// Significant after Holm's correction.
    pub fn significant(&self) -> bool {
        self.p_holm.is_some_and(|p| p < ALPHA)
    }
}

/// A main effect read within the levels of the factor it interacts with most.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Within {
    /// The factor whose effect is read.
    pub factor: Factor,
    /// The interacting factor.
    pub other: Factor,
    /// The effect of `factor` with `other` at the lab's level.
    pub at_lab: Option<Estimate>,
    /// The effect of `factor` with `other` ideal.
    pub at_ideal: Option<Estimate>,
}

/// A one-factor level: its gap, its change from the baseline and its lost runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LevelGap {
    /// The factor moved.
    pub factor: Factor,
    /// The level, in words.
    pub level: String,
    /// The gap over the seeds where both runs were stable.
    pub gap: Option<Estimate>,
    /// `G(level) − G(baseline)`, paired by seed.
    pub change: Option<Estimate>,
    /// Observer runs that were unstable or diverged.
    pub observer_lost: usize,
    /// Observer runs whose identification failed (non-physical estimates).
    pub identification_failed: usize,
    /// Observer runs.
    pub runs: usize,
}

/// One gain level on the report seeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GainLevel {
    /// Multiple of the lab's gain.
    pub gain: f64,
    /// Observer `J`, position mode (stable seeds).
    pub position: Option<Estimate>,
    /// Observer `J`, velocity mode (stable seeds).
    pub velocity: Option<Estimate>,
    /// Observer runs not stable, position mode.
    pub lost_position: usize,
    /// The same, velocity mode.
    pub lost_velocity: usize,
    /// Seeds.
    pub runs: usize,
}

/// The choices made on the selection seeds and their evaluation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GainReport {
    /// The lab's gain multiple.
    pub baseline_gain: f64,
    /// The gain chosen on the selection seeds.
    pub best_gain: f64,
    /// The gain selection: `(gain, mean observer J_pos, every run stable)`.
    pub selection: Vec<(f64, Option<f64>, bool)>,
    /// The sample period chosen on the selection seeds.
    pub best_sample_period: f64,
    /// The `h` selection: `(h, mean gap, every run stable)`.
    pub sample_period_selection: Vec<(f64, Option<f64>, bool)>,
    /// The sweep on the report seeds, ascending gain.
    pub report: Vec<GainLevel>,
    /// Friction feedback at the baseline, position and velocity mode (report seeds).
    pub ffb: (Option<Estimate>, Option<Estimate>),
}

impl GainReport {
    /// The report-seed level of a gain.
    pub fn level(&self, gain: f64) -> Option<&GainLevel> {
        self.report.iter().find(|l| l.gain == gain)
    }
}

/// True against identified observer parameters at the baseline (report seeds).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ParameterComparison {
    /// Observer `J` with the identified parameters.
    pub identified: Option<Estimate>,
    /// Observer `J` with the true (Dahl-equivalent) parameters, `e = 0`.
    pub truth: Option<Estimate>,
    /// `J(true) − J(identified)`, paired by seed.
    pub difference: Option<Estimate>,
}

/// A cell named in the text: where it is, its gap and both methods' `J`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NamedCell {
    /// `one-factor` or `factorial`.
    pub section: String,
    /// The cell in words.
    pub label: String,
    /// The gap.
    pub gap: Estimate,
    /// Observer `J`.
    pub observer: Option<Estimate>,
    /// Friction-feedback `J`.
    pub ffb: Option<Estimate>,
}

/// The analysis of a study (report seeds).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Analysis {
    /// Report seeds.
    pub seeds: usize,
    /// `J` per method at the baseline.
    pub baseline_j: BTreeMap<Method, Option<Estimate>>,
    /// The gap at the baseline.
    pub baseline_gap: Option<Estimate>,
    /// The gap with every factor ideal.
    pub all_ideal_gap: Option<Estimate>,
    /// Per factorial factor, in [`Factor::FACTORIAL`] order.
    pub effects: Vec<FactorEffect>,
    /// Every two-factor interaction.
    pub interactions: Vec<Interaction>,
    /// The largest interaction by magnitude.
    pub largest_interaction: Option<Interaction>,
    /// Main effects with an interaction at least [`COMPARABLE`] × their size (one of the two
    /// significant after Holm's correction), read within it.
    pub within: Vec<Within>,
    /// The choices on the selection seeds.
    pub gain: GainReport,
    /// True against identified parameters.
    pub parameters: ParameterComparison,
    /// One factor at a time, every moved level.
    pub one_factor_gaps: Vec<LevelGap>,
    /// Factorial cell-seeds left out (an observer or friction-feedback run not stable).
    pub excluded_factorial_runs: usize,
    /// Of those, observer runs whose identification failed.
    pub factorial_identification_failed: usize,
    /// The largest `J / J_none` of a stable run and the smallest of an unstable one, over
    /// every run of the report seeds: the gap [`super::UNSTABLE_RATIO`] sits in.
    pub ratio_gap: (Option<f64>, Option<f64>),
    /// The cell with the smallest mean gap among those whose runs were all stable.
    pub best_cell: Option<NamedCell>,
    /// Every cell (one-factor or factorial) with a negative mean gap, ascending.
    pub wins: Vec<NamedCell>,
    /// No compensation's `J` at noise × 0 (the seeds still differ: the encoders' count
    /// phase is seeded).
    pub noise_free_none: Option<Estimate>,
}

/// A level's label in the generated text.
pub fn level_label(factor: Factor, c: &Cell) -> String {
    match factor {
        Factor::SamplePeriod => format!("h = {} ms", c.sample_period * 1e3),
        Factor::Noise => format!("noise × {}", c.noise),
        Factor::EncoderCounts | Factor::Sensors => {
            format!("{} counts, noise × {}", c.encoder_counts, c.noise)
        }
        Factor::PlantFriction => format!("{} plant", c.plant.name()),
        Factor::ParameterError => format!("{} parameters", c.parameters.label()),
        Factor::Gain => format!("gain × {}", gain_text(c.gain)),
        Factor::Torques => if c.torques { "torques present" } else { "torques removed" }.to_owned(),
    }
}

/// A cell in words.
pub fn describe_cell(c: &Cell) -> String {
    format!(
        "h = {} ms, noise × {}, {} counts, {} plant, {} parameters, gain × {}, torques {}",
        c.sample_period * 1e3,
        c.noise,
        c.encoder_counts,
        c.plant.name(),
        c.parameters.label(),
        gain_text(c.gain),
        if c.torques { "present" } else { "removed" }
    )
}

/// A gain multiple in words: `27`, `0.333`.
pub fn gain_text(g: f64) -> String {
    if (g - g.round()).abs() < 1e-9 { format!("{}", g.round()) } else { format!("{g:.3}") }
}

fn contrast(
    gaps: &BTreeMap<u32, f64>,
    filter: impl Fn(u32) -> bool,
    plus: impl Fn(u32) -> bool,
) -> Option<f64> {
    let (mut a, mut b) = (Vec::new(), Vec::new());
    for (&m, &g) in gaps {
        if filter(m) {
            if plus(m) { a.push(g) } else { b.push(g) }
        }
    }
    let mean = |v: &[f64]| (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64);
    Some(mean(&a)? - mean(&b)?)
}

/// Main effects, interactions (with p-values, Holm-adjusted over all of them together) and
/// the effects within comparable interactions, from per-seed factorial gaps by mask (bit `i`:
/// [`Factor::FACTORIAL`]`[i]` ideal); a missing mask is an excluded cell on that seed.
pub fn factorial_effects(
    per_seed: &[BTreeMap<u32, f64>],
) -> (Vec<FactorEffect>, Vec<Interaction>, Vec<Within>) {
    let k = Factor::FACTORIAL.len();
    let cells: usize = per_seed.iter().map(BTreeMap::len).sum();
    let main: Vec<Option<Estimate>> = (0..k)
        .map(|i| {
            let bit = 1u32 << i;
            let per: Vec<f64> =
                per_seed.iter().filter_map(|g| contrast(g, |_| true, |m| m & bit != 0)).collect();
            Estimate::of(&per)
        })
        .collect();
    let mut pairs = Vec::new();
    for i in 0..k {
        for j in (i + 1)..k {
            let (bi, bj) = (1u32 << i, 1u32 << j);
            let same = |m: u32| (m & bi != 0) == (m & bj != 0);
            let per: Vec<f64> =
                per_seed.iter().filter_map(|g| contrast(g, |_| true, same)).collect();
            if let Some(e) = Estimate::of(&per) {
                pairs.push((i, j, e));
            }
        }
    }
    let raw: Vec<Option<f64>> = main
        .iter()
        .map(|e| e.and_then(|e| e.p_value()))
        .chain(pairs.iter().map(|(_, _, e)| e.p_value()))
        .collect();
    let adj = holm(&raw);
    let effects: Vec<FactorEffect> = (0..k)
        .map(|i| FactorEffect {
            factor: Factor::FACTORIAL[i],
            main_effect: main[i],
            p: raw[i],
            p_holm: adj[i],
            cells,
        })
        .collect();
    let interactions: Vec<Interaction> = pairs
        .iter()
        .enumerate()
        .map(|(n, (i, j, e))| Interaction {
            a: Factor::FACTORIAL[*i],
            b: Factor::FACTORIAL[*j],
            effect: *e,
            p: raw[k + n],
            p_holm: adj[k + n],
        })
        .collect();
    let mut within = Vec::new();
    for (i, e) in effects.iter().enumerate() {
        let Some(me) = e.main_effect else { continue };
        let partner = pairs
            .iter()
            .filter(|(a, b, _)| *a == i || *b == i)
            .max_by(|x, y| x.2.mean.abs().total_cmp(&y.2.mean.abs()));
        let Some((a, b, ie)) = partner else { continue };
        // Only where one of the two is a finding (Holm): two rounding-level or noise-level
        // numbers are not "comparable effects".
        let n_ie = pairs.iter().position(|(x, y, _)| (x, y) == (a, b)).unwrap_or(0);
        let finding = |p: Option<f64>| p.is_some_and(|p| p < ALPHA);
        if ie.mean.abs() < COMPARABLE * me.mean.abs()
            || !(finding(adj[i]) || finding(adj[k + n_ie]))
        {
            continue;
        }
        let other = if *a == i { *b } else { *a };
        let (bit, ob) = (1u32 << i, 1u32 << other);
        let at = |ideal: bool| {
            let per: Vec<f64> = per_seed
                .iter()
                .filter_map(|g| contrast(g, |m| (m & ob != 0) == ideal, |m| m & bit != 0))
                .collect();
            Estimate::of(&per)
        };
        within.push(Within {
            factor: e.factor,
            other: Factor::FACTORIAL[other],
            at_lab: at(false),
            at_ideal: at(true),
        });
    }
    (effects, interactions, within)
}

fn per_seed_gaps(results: &StudyResults) -> Vec<BTreeMap<u32, f64>> {
    let n = results.design.report_seeds.len();
    (0..n)
        .map(|s| {
            results
                .factorial
                .iter()
                .filter_map(|(m, r)| {
                    let o = r.methods.get(&Method::Observer)?.stable(s)?;
                    let f = r.methods.get(&Method::FrictionFeedback)?.stable(s)?;
                    Some((*m, o - f))
                })
                .collect()
        })
        .collect()
}

fn lost(r: &CellResult, m: Method, mode: Mode) -> usize {
    r.stats(m, mode).map_or(0, |s| s.diverged + s.unstable)
}

fn failed(r: &CellResult, mode: Mode) -> usize {
    r.stats(Method::Observer, mode).map_or(0, |s| s.identification_failed)
}

fn ratio_gap(results: &StudyResults) -> (Option<f64>, Option<f64>) {
    let (mut stable, mut unstable): (Option<f64>, Option<f64>) = (None, None);
    let cells =
        results.one_factor.iter().map(|(_, r)| r).chain(results.factorial.iter().map(|(_, r)| r));
    for r in cells {
        for map in [&r.methods, &r.velocity] {
            let Some(none) = map.get(&Method::None) else { continue };
            for m in [Method::Observer, Method::FrictionFeedback] {
                let Some(st) = map.get(&m) else { continue };
                for (i, status) in st.status.iter().enumerate() {
                    let (Some(Some(j)), Some(Some(n))) = (st.j.get(i), none.j.get(i)) else {
                        continue;
                    };
                    let ratio = j / n;
                    match status {
                        RunStatus::Stable => stable = Some(stable.map_or(ratio, |x| x.max(ratio))),
                        RunStatus::Unstable => {
                            unstable = Some(unstable.map_or(ratio, |x| x.min(ratio)));
                        }
                        RunStatus::Diverged | RunStatus::IdentificationFailed => {}
                    }
                }
            }
        }
    }
    (stable, unstable)
}

fn obs(r: Option<&CellResult>) -> Option<&CellStats> {
    r.and_then(|r| r.methods.get(&Method::Observer))
}

fn named(section: &str, r: &CellResult) -> Option<NamedCell> {
    let est = |m: Method| r.methods.get(&m).and_then(|s| s.estimate);
    Some(NamedCell {
        section: section.to_owned(),
        label: describe_cell(&r.cell),
        gap: r.gap?,
        observer: est(Method::Observer),
        ffb: est(Method::FrictionFeedback),
    })
}

fn best_and_wins(results: &StudyResults) -> (Option<NamedCell>, Vec<NamedCell>) {
    let all: Vec<(&str, &CellResult)> = results
        .one_factor
        .iter()
        .map(|(_, r)| ("one-factor", r))
        .chain(results.factorial.iter().map(|(_, r)| ("factorial", r)))
        .collect();
    let mut seen: Vec<Cell> = Vec::new();
    let mut best: Option<NamedCell> = None;
    let mut wins = Vec::new();
    for (section, r) in all {
        // A factorial cell that repeats a one-factor cell is the same design point: name it once.
        if seen.contains(&r.cell) {
            continue;
        }
        seen.push(r.cell);
        let Some(c) = named(section, r) else { continue };
        if r.both_stable() && best.as_ref().is_none_or(|b| c.gap.mean < b.gap.mean) {
            best = Some(c.clone());
        }
        if c.gap.mean < 0.0 {
            wins.push(c);
        }
    }
    wins.sort_by(|a, b| a.gap.mean.total_cmp(&b.gap.mean));
    (best, wins)
}

/// Analyses a study's results.
pub fn analyse(results: &StudyResults) -> Analysis {
    let base = results.one_factor.iter().find(|(f, _)| f.is_none()).map(|(_, r)| r);
    let est = |r: Option<&CellResult>, m: Method, mode: Mode| {
        r.and_then(|r| r.stats(m, mode)).and_then(|s| s.estimate)
    };
    let baseline_j = Method::ALL.iter().map(|&m| (m, est(base, m, Mode::Position))).collect();
    let per_seed = per_seed_gaps(results);
    let (effects, interactions, within) = factorial_effects(&per_seed);
    let largest_interaction = interactions
        .iter()
        .copied()
        .max_by(|a, b| a.effect.mean.abs().total_cmp(&b.effect.mean.abs()));
    let all = (1u32 << Factor::FACTORIAL.len()) - 1;
    let all_ideal_gap = results.factorial.iter().find(|(m, _)| *m == all).and_then(|(_, r)| r.gap);
    let n = results.design.report_seeds.len();
    let excluded_factorial_runs =
        results.factorial.len() * n - per_seed.iter().map(BTreeMap::len).sum::<usize>();
    let factorial_identification_failed =
        results.factorial.iter().map(|(_, r)| failed(r, Mode::Position)).sum();
    let mut report: Vec<GainLevel> = results
        .one_factor
        .iter()
        .filter(|(f, _)| matches!(f, None | Some(Factor::Gain)))
        .map(|(_, r)| {
            let lost_in = |mode| lost(r, Method::Observer, mode) + failed(r, mode);
            GainLevel {
                gain: r.cell.gain,
                position: est(Some(r), Method::Observer, Mode::Position),
                velocity: est(Some(r), Method::Observer, Mode::Velocity),
                lost_position: lost_in(Mode::Position),
                lost_velocity: lost_in(Mode::Velocity),
                runs: r.stats(Method::Observer, Mode::Position).map_or(0, |s| s.j.len()),
            }
        })
        .collect();
    report.sort_by(|a, b| a.gain.total_cmp(&b.gain));
    let b = results.design.baseline;
    let sel = &results.selection.cells;
    let mut selection: Vec<(f64, Option<f64>, bool)> = sel
        .iter()
        .filter(|r| results.design.in_gain_sweep(&r.cell))
        .map(|r| {
            let p = r.stats(Method::Observer, Mode::Position);
            (r.cell.gain, p.and_then(CellStats::mean), p.is_some_and(CellStats::all_stable))
        })
        .collect();
    selection.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut sample_period_selection: Vec<(f64, Option<f64>, bool)> = sel
        .iter()
        .filter(|r| Cell { sample_period: b.sample_period, ..r.cell } == b)
        .map(|r| (r.cell.sample_period, r.gap.map(|g| g.mean), r.both_stable()))
        .collect();
    sample_period_selection.sort_by(|a, b| a.0.total_cmp(&b.0));
    let gain = GainReport {
        baseline_gain: b.gain,
        best_gain: results.selection.best_gain,
        selection,
        best_sample_period: results.selection.best_sample_period,
        sample_period_selection,
        report,
        ffb: (
            est(base, Method::FrictionFeedback, Mode::Position),
            est(base, Method::FrictionFeedback, Mode::Velocity),
        ),
    };
    let truth_cell = results
        .one_factor
        .iter()
        .find(|(f, r)| {
            *f == Some(Factor::ParameterError)
                && r.cell.parameters == ParameterError::Relative { error: 0.0 }
        })
        .map(|(_, r)| r);
    let parameters = ParameterComparison {
        identified: est(base, Method::Observer, Mode::Position),
        truth: est(truth_cell, Method::Observer, Mode::Position),
        difference: match (obs(truth_cell), obs(base)) {
            (Some(t), Some(i)) => Estimate::of(&paired(t, i)),
            _ => None,
        },
    };
    let base_gaps: Vec<Option<f64>> = (0..n)
        .map(|s| {
            let r = base?;
            Some(
                r.methods.get(&Method::Observer)?.stable(s)?
                    - r.methods.get(&Method::FrictionFeedback)?.stable(s)?,
            )
        })
        .collect();
    let change = |r: &CellResult| {
        let d: Vec<f64> = (0..n)
            .filter_map(|s| {
                let g = r.methods.get(&Method::Observer)?.stable(s)?
                    - r.methods.get(&Method::FrictionFeedback)?.stable(s)?;
                Some(g - base_gaps.get(s).copied().flatten()?)
            })
            .collect();
        Estimate::of(&d)
    };
    let (best_cell, wins) = best_and_wins(results);
    let noise_free_none = results
        .one_factor
        .iter()
        .find(|(f, r)| *f == Some(Factor::Noise) && r.cell.noise == 0.0)
        .and_then(|(_, r)| r.methods.get(&Method::None))
        .and_then(|s| s.estimate);
    Analysis {
        seeds: n,
        baseline_j,
        baseline_gap: base.and_then(|r| r.gap),
        all_ideal_gap,
        effects,
        interactions,
        largest_interaction,
        within,
        gain,
        parameters,
        one_factor_gaps: results
            .one_factor
            .iter()
            .filter_map(|(f, r)| {
                f.map(|f| LevelGap {
                    factor: f,
                    level: level_label(f, &r.cell),
                    gap: r.gap,
                    change: change(r),
                    observer_lost: lost(r, Method::Observer, Mode::Position),
                    identification_failed: failed(r, Mode::Position),
                    runs: r.methods.get(&Method::Observer).map_or(0, |s| s.j.len()),
                })
            })
            .collect(),
        excluded_factorial_runs,
        factorial_identification_failed,
        ratio_gap: ratio_gap(results),
        best_cell,
        wins,
        noise_free_none,
    }
}

mod sentences;
pub use sentences::{
    all_ideal_sentence, baseline_sentence, conclusions, effects_sentence, gain_sentence,
    hypotheses_sentence, interaction_sentence, one_factor_sentence, p_text, parameter_sentence,
    scope_sentence, wins_sentence,
};
