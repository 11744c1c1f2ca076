//! What the study's numbers say: the gap `J_observer − J_ffb`, the share of it each factor
//! closes, main effects and interactions of the 2⁵ factorial, and the conclusions paragraph,
//! generated from these numbers (no sentence of it is written by hand for a given outcome).
//!
//! Definitions (all on the gap `G`, mean over seeds of the paired difference):
//!
//! - `G0` — the gap at the lab baseline (factorial mask 0);
//! - share closed by factor `f` alone — `(G0 − G(f ideal, others baseline)) / G0`;
//! - main effect of `f` — the mean, over the 16 pairs of factorial cells that differ only in
//!   `f`, of `G(f ideal) − G(f baseline)`; as a share of the gap, `−effect / G0`
//!   (positive: setting `f` to its ideal level closes the gap);
//! - interaction of `f`, `g` — half the mean over the 8 quadruples of
//!   `G(f, g ideal) − G(f ideal) − G(g ideal) + G(neither)`;
//! - pairs with a diverged cell are left out of every mean (and counted).

use std::collections::BTreeMap;
use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

use super::{Factor, Method, StudyResults};

/// A factor whose main effect closes at least this share of the baseline gap "explains" it.
pub const EXPLAINS_SHARE: f64 = 0.25;
/// An interaction at least this share of the gap is mentioned.
pub const INTERACTION_SHARE: f64 = 0.25;
/// A gap below this fraction of friction feedback's `J` counts as no gap.
pub const NO_GAP_FRACTION: f64 = 0.05;

/// One factor's effect on the gap.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FactorEffect {
    /// The factor.
    pub factor: Factor,
    /// Share of `G0` closed by setting this factor alone to its ideal level.
    pub alone_share: Option<f64>,
    /// Main effect on the gap (`G(ideal) − G(baseline)`, mean over pairs).
    pub main_effect: Option<f64>,
    /// `−main_effect / G0`.
    pub main_effect_share: Option<f64>,
    /// Pairs that entered the main effect (of 16).
    pub pairs: usize,
}

/// A two-factor interaction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Interaction {
    /// First factor.
    pub a: Factor,
    /// Second factor.
    pub b: Factor,
    /// The interaction effect on the gap.
    pub effect: f64,
    /// `effect / G0` (signed).
    pub share: f64,
}

/// The analysis of a study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Analysis {
    /// Mean `J` per method at the baseline.
    pub baseline_j: BTreeMap<Method, Option<f64>>,
    /// `G0`.
    pub baseline_gap: Option<f64>,
    /// The gap with every factor ideal.
    pub all_ideal_gap: Option<f64>,
    /// Per factor, in [`Factor::ALL`] order.
    pub effects: Vec<FactorEffect>,
    /// The largest interaction by magnitude.
    pub largest_interaction: Option<Interaction>,
    /// The best gain of the `k` sweep and the baseline's.
    pub best_gain: f64,
    /// The baseline's gain.
    pub baseline_gain: f64,
    /// Cells (of the factorial) with no gap because a run diverged.
    pub cells_without_gap: usize,
    /// One factor at a time: `(factor, level, gap)` for every moved level.
    pub one_factor_gaps: Vec<(Factor, String, Option<f64>)>,
    /// One factor at a time: `(factor, level, J_observer / J_none, J_ffb / J_none)`, the
    /// pattern to hold against the rig's (thesis: 1.055/1.255 = 0.84 and 0.512/1.255 = 0.41).
    pub one_factor_ratios: Vec<(Factor, String, Option<f64>, Option<f64>)>,
    /// The gain sweep at the baseline: `(gain multiple, mean J_observer)`, ascending.
    pub gain_sweep: Vec<(f64, Option<f64>)>,
}

/// The rig's `J_observer / J_none` and `J_ffb / J_none` (thesis §7.4, SPEC §5.2).
pub const RIG_RATIOS: (f64, f64) = (1.055 / 1.255, 0.512 / 1.255);

impl Analysis {
    /// Whether the baseline shows a gap worth attributing (observer behind friction feedback
    /// by more than [`NO_GAP_FRACTION`] of its `J`).
    pub fn has_gap(&self) -> bool {
        let ffb = self.baseline_j.get(&Method::FrictionFeedback).copied().flatten();
        match (self.baseline_gap, ffb) {
            (Some(g), Some(f)) => g > NO_GAP_FRACTION * f.abs(),
            _ => false,
        }
    }

    /// The one-factor level whose `(J_observer, J_ffb) / J_none` is closest to the rig's
    /// (Euclidean distance of the two ratios), with that distance.
    pub fn closest_to_rig(&self) -> Option<(Factor, String, f64, f64)> {
        self.one_factor_ratios
            .iter()
            .filter_map(|(f, l, o, b)| {
                let (o, b) = ((*o)?, (*b)?);
                let d = (o - RIG_RATIOS.0).hypot(b - RIG_RATIOS.1);
                Some((*f, l.clone(), o, d))
            })
            .min_by(|a, b| a.3.total_cmp(&b.3))
    }
}

/// A level's label in the generated text.
pub fn level_label(factor: Factor, c: &super::Cell) -> String {
    match factor {
        Factor::SamplePeriod => format!("h = {} ms", c.sample_period * 1e3),
        Factor::Noise => format!("noise × {}", c.noise),
        Factor::PlantFriction => format!("{} plant", c.plant.name()),
        Factor::ParameterError => format!("{} parameters", c.parameters.label()),
        Factor::Gain => format!("gain × {:.3}", c.gain),
    }
}

/// Main effects, alone-shares and the largest interaction from the factorial gaps by mask
/// (bit `i`: `Factor::ALL[i]` at its ideal level). Missing masks are diverged cells.
pub fn factorial_effects(gaps: &BTreeMap<u32, f64>) -> (Vec<FactorEffect>, Option<Interaction>) {
    let g0 = gaps.get(&0).copied();
    let share = |x: f64| g0.filter(|g| g.abs() > 0.0).map(|g| x / g);
    let effects = Factor::ALL
        .iter()
        .enumerate()
        .map(|(i, &factor)| {
            let bit = 1u32 << i;
            let diffs: Vec<f64> = (0..32u32)
                .filter(|m| m & bit == 0)
                .filter_map(|m| Some(gaps.get(&(m | bit))? - gaps.get(&m)?))
                .collect();
            let main_effect =
                (!diffs.is_empty()).then(|| diffs.iter().sum::<f64>() / diffs.len() as f64);
            let alone = gaps.get(&bit).and_then(|g| g0.map(|g0| g0 - g)).and_then(share);
            FactorEffect {
                factor,
                alone_share: alone,
                main_effect,
                main_effect_share: main_effect.and_then(|e| share(-e)),
                pairs: diffs.len(),
            }
        })
        .collect();
    let mut largest: Option<Interaction> = None;
    for i in 0..5 {
        for j in (i + 1)..5 {
            let (bi, bj) = (1u32 << i, 1u32 << j);
            let d: Vec<f64> = (0..32u32)
                .filter(|m| m & (bi | bj) == 0)
                .filter_map(|m| {
                    Some(
                        gaps.get(&(m | bi | bj))? - gaps.get(&(m | bi))? - gaps.get(&(m | bj))?
                            + gaps.get(&m)?,
                    )
                })
                .collect();
            if d.is_empty() {
                continue;
            }
            let effect = 0.5 * d.iter().sum::<f64>() / d.len() as f64;
            let Some(s) = share(effect) else { continue };
            if largest.is_none_or(|l| effect.abs() > l.effect.abs()) {
                largest =
                    Some(Interaction { a: Factor::ALL[i], b: Factor::ALL[j], effect, share: s });
            }
        }
    }
    (effects, largest)
}

/// Analyses a study's results.
pub fn analyse(results: &StudyResults) -> Analysis {
    let baseline = results
        .factorial
        .iter()
        .find(|(m, _)| *m == 0)
        .map(|(_, r)| r)
        .or_else(|| results.one_factor.iter().find(|(f, _)| f.is_none()).map(|(_, r)| r));
    let baseline_j = Method::ALL.iter().map(|&m| (m, baseline.and_then(|r| r.mean(m)))).collect();
    let gaps: BTreeMap<u32, f64> =
        results.factorial.iter().filter_map(|(m, r)| r.gap.map(|g| (*m, g))).collect();
    let (effects, largest_interaction) = factorial_effects(&gaps);
    Analysis {
        baseline_j,
        baseline_gap: baseline.and_then(|r| r.gap),
        all_ideal_gap: gaps.get(&31).copied(),
        effects,
        largest_interaction,
        best_gain: results.ideal.gain,
        baseline_gain: results.design.baseline.gain,
        cells_without_gap: results.factorial.len() - gaps.len(),
        one_factor_gaps: results
            .one_factor
            .iter()
            .filter_map(|(f, r)| f.map(|f| (f, level_label(f, &r.cell), r.gap)))
            .collect(),
        gain_sweep: {
            let mut g: Vec<(f64, Option<f64>)> = results
                .one_factor
                .iter()
                .filter(|(f, _)| matches!(f, None | Some(Factor::Gain)))
                .map(|(_, r)| (r.cell.gain, r.mean(Method::Observer)))
                .collect();
            g.sort_by(|a, b| a.0.total_cmp(&b.0));
            g
        },
        one_factor_ratios: results
            .one_factor
            .iter()
            .filter_map(|(f, r)| {
                let ratio = |m| Some(r.mean(m)? / r.mean(Method::None)?);
                f.map(|f| {
                    (
                        f,
                        level_label(f, &r.cell),
                        ratio(Method::Observer),
                        ratio(Method::FrictionFeedback),
                    )
                })
            })
            .collect(),
    }
}

fn pct(x: f64) -> String {
    format!("{:.0} %", 100.0 * x)
}

fn join_names(names: &[String]) -> String {
    match names.split_last() {
        None => String::new(),
        Some((last, [])) => last.clone(),
        Some((last, rest)) => format!("{} and {last}", rest.join(", ")),
    }
}

/// The conclusions paragraph, generated from the analysis.
pub fn conclusions(a: &Analysis) -> String {
    let mut s = String::new();
    let j = |m: Method| a.baseline_j.get(&m).copied().flatten();
    let (Some(g0), Some(j_obs), Some(j_ffb)) =
        (a.baseline_gap, j(Method::Observer), j(Method::FrictionFeedback))
    else {
        let _ = write!(
            s,
            "At the lab baseline the observer or friction feedback diverged, so the study cannot attribute a gap between them."
        );
        return s;
    };
    let _ = write!(
        s,
        "At the lab baseline the Dahl observer gives J = {j_obs:.3} and friction feedback J = {j_ffb:.3} (thesis: 1.055 and 0.512)"
    );
    if let Some(j0) = j(Method::None) {
        let _ = write!(s, ", no compensation J = {j0:.3}");
    }
    if g0 <= NO_GAP_FRACTION * j_ffb.abs() {
        no_gap(&mut s, a, g0, j_ffb);
        return s;
    }
    let _ = write!(
        s,
        ": the observer trails by {g0:.3}, {} of friction feedback's J.",
        pct(g0 / j_ffb)
    );
    let mut ranked: Vec<&FactorEffect> =
        a.effects.iter().filter(|e| e.main_effect_share.is_some()).collect();
    ranked.sort_by(|x, y| {
        y.main_effect_share.unwrap_or(0.0).total_cmp(&x.main_effect_share.unwrap_or(0.0))
    });
    let describe = |e: &FactorEffect| {
        let mut d =
            format!("{} (main effect {}", e.factor.name(), pct(e.main_effect_share.unwrap_or(0.0)));
        if let Some(al) = e.alone_share {
            let _ = write!(d, "; alone {}", pct(al));
        }
        d.push(')');
        d
    };
    let explaining: Vec<String> = ranked
        .iter()
        .filter(|e| e.main_effect_share.unwrap_or(0.0) >= EXPLAINS_SHARE)
        .map(|e| describe(e))
        .collect();
    let widening: Vec<String> = ranked
        .iter()
        .filter(|e| e.main_effect_share.unwrap_or(0.0) <= -EXPLAINS_SHARE)
        .map(|e| describe(e))
        .collect();
    let minor: Vec<String> = ranked
        .iter()
        .filter(|e| e.main_effect_share.unwrap_or(0.0).abs() < EXPLAINS_SHARE)
        .map(|e| e.factor.name().to_owned())
        .collect();
    if explaining.is_empty() {
        if let Some(top) = ranked.first() {
            let _ = write!(
                s,
                " No single factor explains the gap: the largest main effect, {}, closes {} of it.",
                top.factor.name(),
                pct(top.main_effect_share.unwrap_or(0.0))
            );
        }
    } else {
        let _ = write!(
            s,
            " Setting a factor from the lab's level to its ideal one, the gap is explained by {}, shares of the baseline gap.",
            join_names(&explaining)
        );
    }
    if !widening.is_empty() {
        let _ = write!(s, " At its ideal level {} widens the gap instead.", join_names(&widening));
    }
    if !minor.is_empty() {
        let _ = write!(
            s,
            " {} change it by less than {} each.",
            capitalise(&join_names(&minor)),
            pct(EXPLAINS_SHARE)
        );
    }
    if let Some(i) = a.largest_interaction.filter(|i| i.share.abs() >= INTERACTION_SHARE) {
        let _ = write!(
            s,
            " The largest interaction, between {} and {}, is {} of the gap: their effects do not simply add.",
            i.a.name(),
            i.b.name(),
            pct(i.share)
        );
    }
    if let Some(gi) = a.all_ideal_gap {
        let _ = write!(
            s,
            " With every factor at its ideal level the gap is {gi:+.3} ({} of it closed)",
            pct((g0 - gi) / g0)
        );
        if gi < 0.0 {
            let _ = write!(s, ": the observer then beats friction feedback.");
        } else {
            s.push('.');
        }
    }
    gain_sentence(&mut s, a);
    if a.cells_without_gap > 0 {
        let _ = write!(s, " {} factorial cells diverged and were left out.", a.cells_without_gap);
    }
    s
}

fn capitalise(s: &str) -> String {
    let mut c = s.chars();
    c.next().map_or_else(String::new, |f| f.to_uppercase().collect::<String>() + c.as_str())
}

fn gain_sentence(s: &mut String, a: &Analysis) {
    if a.best_gain == a.baseline_gain {
        let _ = write!(s, " The lab's observer gain is already the best of the gain sweep.");
    } else {
        let _ = write!(
            s,
            " The best observer gain of the sweep at the baseline is {:.3} times the lab's integral rate.",
            a.best_gain / a.baseline_gain
        );
    }
    // How close the best gain sits to the loop's stability edge: the next level up.
    let best = a.gain_sweep.iter().find(|(g, _)| *g == a.best_gain).and_then(|(_, j)| *j);
    let next = a.gain_sweep.iter().find(|(g, _)| *g > a.best_gain);
    if let (Some(jb), Some((g, jn))) = (best, next) {
        match jn {
            None => {
                let _ = write!(
                    s,
                    " One level up ({g:.3} ×) the loop diverges: the best gain sits next to the stability edge."
                );
            }
            Some(jn) if *jn > 10.0 * jb => {
                let _ = write!(
                    s,
                    " One level up ({g:.3} ×) J jumps to {jn:.3}: the best gain sits next to the stability edge."
                );
            }
            Some(_) => {}
        }
    }
}

/// The text when the virtual lab shows no gap at its baseline: what opens one, and the
/// factorial's effects in units of `J`.
fn no_gap(s: &mut String, a: &Analysis, g0: f64, j_ffb: f64) {
    if g0 < 0.0 {
        let _ = write!(
            s,
            ". The virtual lab does not reproduce the rig's gap: at the baseline the observer is ahead of friction feedback by {:.3}.",
            -g0
        );
    } else {
        let _ = write!(
            s,
            ". The virtual lab does not reproduce the rig's gap: at the baseline the observer trails friction feedback by only {g0:.3}, less than {} of its J.",
            pct(NO_GAP_FRACTION)
        );
    }
    let threshold = NO_GAP_FRACTION * j_ffb.abs();
    let trailing: Vec<String> = a
        .one_factor_gaps
        .iter()
        .filter_map(|(_, level, g)| {
            g.filter(|g| *g > threshold).map(|g| format!("{level} (gap {g:+.3})"))
        })
        .collect();
    let diverged: Vec<String> = a
        .one_factor_gaps
        .iter()
        .filter(|(_, _, g)| g.is_none())
        .map(|(_, level, _)| level.clone())
        .collect();
    if trailing.is_empty() {
        let _ = write!(
            s,
            " Moving one factor at a time, the observer falls behind friction feedback at no level of the sweep."
        );
    } else {
        let _ = write!(
            s,
            " Moving one factor at a time away from the baseline, the observer falls behind friction feedback, as on the rig, at {}.",
            join_names(&trailing)
        );
    }
    if !diverged.is_empty() {
        let _ = write!(s, " It diverges at {}.", join_names(&diverged));
    }
    let mut ranked: Vec<&FactorEffect> =
        a.effects.iter().filter(|e| e.main_effect.is_some()).collect();
    ranked.sort_by(|x, y| {
        y.main_effect.unwrap_or(0.0).abs().total_cmp(&x.main_effect.unwrap_or(0.0).abs())
    });
    if let Some(top) = ranked.first() {
        let list: Vec<String> = ranked
            .iter()
            .map(|e| format!("{} {:+.3}", e.factor.short(), e.main_effect.unwrap_or(0.0)))
            .collect();
        let _ = write!(
            s,
            " In the 2⁵ factorial, setting a factor from the lab's level to its ideal one changes the gap by (main effects, J units) {}; the largest is {}, which {} the gap at its ideal level.",
            list.join(", "),
            top.factor.name(),
            if top.main_effect.unwrap_or(0.0) > 0.0 { "widens" } else { "narrows" }
        );
    }
    if let Some(i) = a.largest_interaction {
        let _ = write!(
            s,
            " The largest interaction is between {} and {} ({:+.3}).",
            i.a.short(),
            i.b.short(),
            i.effect
        );
    }
    if let Some(gi) = a.all_ideal_gap {
        let _ = write!(s, " With every factor at its ideal level the gap is {gi:+.3}.");
    }
    if let Some((_, level, obs, _)) = a.closest_to_rig() {
        let _ = write!(
            s,
            " The level closest to the rig's pattern (observer at {:.2} and friction feedback at {:.2} of no compensation's J) is {level}, with the observer at {obs:.2}.",
            RIG_RATIOS.0, RIG_RATIOS.1
        );
    }
    gain_sentence(s, a);
    if a.cells_without_gap > 0 {
        let _ = write!(s, " {} factorial cells diverged and were left out.", a.cells_without_gap);
    }
}
