//! The conclusions paragraph of the study, one sentence at a time: each quotes the numbers
//! of the [`Analysis`] its words are computed from (tested against synthetic tables).

use std::fmt::Write as _;

use super::{ALPHA, Analysis, FactorEffect, LevelGap, RIG_FFB, RIG_GAP, gain_text};
use crate::study::UNSTABLE_RATIO;
use crate::study::stats::Estimate;
use crate::study::{Factor, Method};

fn join_names(names: &[String]) -> String {
    match names.split_last() {
        None => String::new(),
        Some((last, [])) => last.clone(),
        Some((last, rest)) => format!("{} and {last}", rest.join(", ")),
    }
}

fn capitalise(s: &str) -> String {
    let mut c = s.chars();
    c.next().map_or_else(String::new, |f| f.to_uppercase().collect::<String>() + c.as_str())
}

/// A p-value in words: `p = 0.012` or `p < 0.001`.
pub fn p_text(p: f64) -> String {
    if p < 0.001 { "p < 0.001".to_owned() } else { format!("p = {p:.3}") }
}

/// The baseline sentence: `J` per method and the gap, its words from the gap's interval.
pub fn baseline_sentence(a: &Analysis) -> String {
    let mut s = String::new();
    let j = |m: Method| a.baseline_j.get(&m).copied().flatten();
    let (Some(o), Some(f)) = (j(Method::Observer), j(Method::FrictionFeedback)) else {
        return "At the lab baseline the observer or friction feedback left the stability region on every report seed, so no gap can be estimated.".to_owned();
    };
    let _ = write!(
        s,
        "At the lab baseline (the registered lab scenarios), on the {} report seeds, the Dahl observer gives J = {} and friction feedback J = {} (mean ± standard error; thesis: 1.055 and 0.512, deviations {:+.1} % and {:+.1} %)",
        a.seeds,
        o.mean_se(3),
        f.mean_se(3),
        100.0 * (o.mean - 1.055) / 1.055,
        100.0 * (f.mean - 0.512) / 0.512
    );
    if let Some(n) = j(Method::None) {
        let _ = write!(s, ", no compensation J = {}", n.mean_se(3));
    }
    match a.baseline_gap {
        None => s.push_str("; no seed has both runs stable, so no gap can be estimated."),
        Some(g) if g.positive() => {
            let _ = write!(
                s,
                ": the observer trails friction feedback (the interval excludes 0): gap J_obs − J_ffb = {}, {:.0} % of friction feedback's J (rig: +0.543, {:.0} %).",
                g.text(3, true),
                100.0 * g.mean / f.mean,
                100.0 * RIG_GAP / RIG_FFB
            );
        }
        Some(g) if g.negative() => {
            let _ = write!(
                s,
                ": the observer is ahead of friction feedback, unlike the rig: gap J_obs − J_ffb = {}.",
                g.text(3, true)
            );
        }
        Some(g) => {
            let _ = write!(
                s,
                ": at the baseline the observer does not lose: gap J_obs − J_ffb = {}, an interval that includes 0 (the rig's gap was +0.543).",
                g.text(3, true)
            );
        }
    }
    s
}

fn tests_count(a: &Analysis) -> usize {
    a.effects.iter().filter(|e| e.p.is_some()).count()
        + a.interactions.iter().filter(|i| i.p.is_some()).count()
}

/// The main-effect sentences: the effects significant after Holm's correction with their
/// direction, the others named as not significant.
pub fn effects_sentence(a: &Analysis) -> String {
    let mut s = String::new();
    let with: Vec<&FactorEffect> = a.effects.iter().filter(|e| e.main_effect.is_some()).collect();
    if with.is_empty() {
        return s;
    }
    let m = tests_count(a);
    let mut sig: Vec<(&FactorEffect, Estimate)> = with
        .iter()
        .filter(|e| e.significant())
        .filter_map(|e| e.main_effect.map(|m| (*e, m)))
        .collect();
    sig.sort_by(|x, y| y.1.mean.abs().total_cmp(&x.1.mean.abs()));
    let not: Vec<String> =
        with.iter().filter(|e| !e.significant()).map(|e| e.factor.name().to_owned()).collect();
    if sig.is_empty() {
        let _ = write!(
            s,
            "In the 2⁶⁻¹ factorial no main effect on the gap is significant after Holm's correction over its {m} tests (6 main effects, 15 two-factor interactions; family-wise α = {ALPHA})."
        );
        return s;
    }
    let parts: Vec<String> = sig
        .iter()
        .map(|(e, me)| {
            let side = if me.mean < 0.0 { "the observer's" } else { "friction feedback's" };
            format!(
                "{} moves it in {side} favour ({}, Holm-adjusted {})",
                e.factor.name(),
                me.text(3, true),
                p_text(e.p_holm.unwrap_or(1.0))
            )
        })
        .collect();
    let _ = write!(
        s,
        "In the 2⁶⁻¹ factorial, after Holm's correction over its {m} tests (6 main effects, 15 two-factor interactions; family-wise α = {ALPHA}), setting a factor from the lab's level to its ideal one changes the gap significantly for {} factor(s): {}.",
        sig.len(),
        parts.join("; ")
    );
    if !not.is_empty() {
        let _ = write!(
            s,
            " {} {} no significant main effect after the correction.",
            capitalise(&join_names(&not)),
            if not.len() == 1 { "has" } else { "have" }
        );
    }
    s
}

/// The interaction sentences: the largest interaction, and each main effect that an
/// interaction of comparable size (≥ [`super::COMPARABLE`] × it) qualifies, read within the
/// interacting factor's levels.
pub fn interaction_sentence(a: &Analysis) -> String {
    let Some(i) = a.largest_interaction else { return String::new() };
    let mut s = format!(
        "The largest two-factor interaction, {} × {}, is {} ({} after Holm's correction).",
        i.a.short(),
        i.b.short(),
        i.effect.text(3, true),
        if i.significant() { "significant" } else { "not significant" }
    );
    let txt = |e: Option<Estimate>| e.map_or("no estimate".to_owned(), |e| e.text(3, true));
    for w in &a.within {
        let me = a.effects.iter().find(|e| e.factor == w.factor).and_then(|e| e.main_effect);
        let Some(me) = me else { continue };
        let _ = write!(
            s,
            " The main effect of {} ({}) has an interaction with {} of comparable size, so it is read within {}'s levels: {} with {} at the lab's level, {} with it ideal.",
            w.factor.short(),
            me.text(3, true),
            w.other.short(),
            w.other.short(),
            txt(w.at_lab),
            w.other.short(),
            txt(w.at_ideal)
        );
    }
    s
}

/// The all-ideal sentence.
pub fn all_ideal_sentence(a: &Analysis) -> String {
    let Some(g) = a.all_ideal_gap else { return String::new() };
    let words = if g.negative() {
        "the observer is then ahead of friction feedback"
    } else if g.positive() {
        "the observer still trails friction feedback"
    } else {
        "no significant difference between the observer and friction feedback"
    };
    format!("With every factor at its ideal level the gap is {}: {words}.", g.text(3, true))
}

fn level_gap(a: &Analysis, factor: Factor) -> Vec<&LevelGap> {
    a.one_factor_gaps.iter().filter(|l| l.factor == factor).collect()
}

/// The hypothesis sentences: removing the non-friction torques, and the encoder resolution,
/// each as the change of the gap from the baseline with its interval, and the torques' main
/// effect in the factorial.
pub fn hypotheses_sentence(a: &Analysis) -> String {
    let mut s = String::new();
    let txt = |e: Option<Estimate>| e.map_or("no estimate".to_owned(), |e| e.text(3, true));
    if let Some(t) = level_gap(a, Factor::Torques).first() {
        let words = match t.change {
            Some(c) if c.negative() => "in the observer's favour (the interval excludes 0)",
            Some(c) if c.positive() => "in friction feedback's favour (the interval excludes 0)",
            Some(_) => "by an amount whose interval includes 0",
            None => "by an amount that cannot be estimated",
        };
        let _ = write!(
            s,
            "Hypothesis: friction feedback compensates every torque on the arm, the Dahl observer only friction. Removing the rig's non-friction torques (cogging, the constant torque and the pendulum offset) moves the gap {words}: change {}, gap then {}.",
            txt(t.change),
            txt(t.gap)
        );
        if let Some(e) = a.effects.iter().find(|e| e.factor == Factor::Torques) {
            if let Some(me) = e.main_effect {
                let _ = write!(
                    s,
                    " In the factorial its main effect is {} (Holm-adjusted {}).",
                    me.text(3, true),
                    p_text(e.p_holm.unwrap_or(1.0))
                );
            }
        }
    }
    let counts = level_gap(a, Factor::EncoderCounts);
    if !counts.is_empty() {
        let parts: Vec<String> =
            counts.iter().map(|l| format!("{}: gap {}", l.level, txt(l.gap))).collect();
        let _ = write!(
            s,
            " Encoder resolution at 10 ms (the lab: the baseline's gap): {}.",
            parts.join("; ")
        );
    }
    s
}

/// The best-cell sentence: the observer's best cell and every cell where it leads.
pub fn wins_sentence(a: &Analysis) -> String {
    let mut s = String::new();
    if let Some(b) = &a.best_cell {
        let _ = write!(
            s,
            "The observer's best cell (smallest mean gap with every run stable) is {} ({}): gap {}.",
            b.label,
            b.section,
            b.gap.text(3, true)
        );
    }
    if a.wins.is_empty() {
        s.push_str(" In no cell is the observer's mean J below friction feedback's.");
    } else {
        let sig = a.wins.iter().filter(|w| w.gap.negative()).count();
        let list: Vec<String> = a
            .wins
            .iter()
            .map(|w| {
                format!(
                    "{} [{}]: {}{}",
                    w.label,
                    w.section,
                    w.gap.text(3, true),
                    if w.gap.negative() { ", interval excludes 0" } else { "" }
                )
            })
            .collect();
        let _ = write!(
            s,
            " The observer's mean J is below friction feedback's in {} cell(s), {sig} of them with an interval that excludes 0 (single 95 % intervals, not corrected for the number of cells): {}.",
            a.wins.len(),
            list.join("; ")
        );
    }
    s
}

/// The choices sentence: how the ideal `h` and gain were chosen and what they give.
pub fn gain_sentence(a: &Analysis) -> String {
    let g = &a.gain;
    let mut s = String::new();
    let _ = write!(
        s,
        "The ideal gain and sample period were chosen on the selection seeds (disjoint from the report seeds) on the analysed metric, position mode: the gain × {} (smallest observer J among levels stable on every selection seed{}) and h = {} ms (smallest mean gap among levels stable on every selection seed).",
        gain_text(g.best_gain),
        if g.best_gain == g.baseline_gain { "; the lab's own" } else { "" },
        g.best_sample_period * 1e3
    );
    let fmt = |e: Option<Estimate>| e.map_or("no stable run".to_owned(), |e| e.mean_se(3));
    if let (Some(best), Some(lab)) = (g.level(g.best_gain), g.level(g.baseline_gain)) {
        let _ = write!(
            s,
            " On the report seeds the chosen gain gives J_pos = {} and J_vel = {}, the lab's J_pos = {} and J_vel = {} (friction feedback: {} and {}).",
            fmt(best.position),
            fmt(best.velocity),
            fmt(lab.position),
            fmt(lab.velocity),
            fmt(g.ffb.0),
            fmt(g.ffb.1)
        );
    }
    let lost: Vec<String> = g
        .report
        .iter()
        .filter(|l| l.lost_position + l.lost_velocity > 0)
        .map(|l| {
            format!(
                "× {} ({} of {} seeds in position mode, {} of {} in velocity mode)",
                gain_text(l.gain),
                l.lost_position,
                l.runs,
                l.lost_velocity,
                l.runs
            )
        })
        .collect();
    if !lost.is_empty() {
        let _ = write!(
            s,
            " The observer was lost (diverged, J above {} times no compensation's, or no identification) at gain {}; those runs are left out of means, rankings and the choice.",
            UNSTABLE_RATIO,
            join_names(&lost)
        );
    }
    s
}

/// The parameter sentence: true against identified parameters, paired by seed.
pub fn parameter_sentence(a: &Analysis) -> String {
    let p = &a.parameters;
    let (Some(t), Some(i), Some(d)) = (p.truth, p.identified, p.difference) else {
        return String::new();
    };
    let words = if d.positive() {
        "the true parameters make the observer worse than the identified ones, so the identification error does not explain a loss"
    } else if d.negative() {
        "the true parameters make the observer better than the identified ones: the identification error costs it J"
    } else {
        "no significant difference between true and identified parameters"
    };
    format!(
        "With the true (Dahl-equivalent) parameters the observer gives J = {}, with the identified ones J = {}; paired difference true − identified = {}: {words}.",
        t.mean_se(3),
        i.mean_se(3),
        d.text(3, true)
    )
}

/// The one-factor sentence: levels where the observer trails or leads significantly, levels
/// where its loop was lost, and failed identifications counted apart.
pub fn one_factor_sentence(a: &Analysis) -> String {
    let mut s = String::new();
    let stable: Vec<&LevelGap> = a
        .one_factor_gaps
        .iter()
        .filter(|l| l.observer_lost + l.identification_failed == 0)
        .collect();
    let pick = |f: &dyn Fn(&Estimate) -> bool| -> Vec<String> {
        stable
            .iter()
            .filter_map(|l| {
                l.gap.filter(|g| f(g)).map(|g| format!("{} ({})", l.level, g.text(3, true)))
            })
            .collect()
    };
    let trails = pick(&Estimate::positive);
    let ahead = pick(&Estimate::negative);
    if trails.is_empty() {
        s.push_str("Moving one factor at a time, the observer trails friction feedback significantly at no level where every run is stable");
    } else {
        let _ = write!(
            s,
            "Moving one factor at a time, the observer trails friction feedback significantly at {}",
            join_names(&trails)
        );
    }
    if ahead.is_empty() {
        s.push('.');
    } else {
        let _ = write!(s, "; it is significantly ahead at {}.", join_names(&ahead));
    }
    let lost: Vec<String> = a
        .one_factor_gaps
        .iter()
        .filter(|l| l.observer_lost > 0)
        .map(|l| format!("{} ({} of {} seeds)", l.level, l.observer_lost, l.runs))
        .collect();
    if !lost.is_empty() {
        let _ = write!(
            s,
            " At {} the observer's loop left the stability region (diverged or unstable); those seeds are left out.",
            join_names(&lost)
        );
    }
    let failed: Vec<String> = a
        .one_factor_gaps
        .iter()
        .filter(|l| l.identification_failed > 0)
        .map(|l| format!("{} ({} of {} seeds)", l.level, l.identification_failed, l.runs))
        .collect();
    if !failed.is_empty() {
        let _ = write!(
            s,
            " At {} the identification gave non-physical estimates, so there was no observer to run: failed identifications, not loop instability, also left out.",
            join_names(&failed)
        );
    }
    s
}

/// The scope sentence: what the answer is conditional on.
pub fn scope_sentence(a: &Analysis) -> String {
    let gaps: Vec<f64> =
        level_gap(a, Factor::EncoderCounts).iter().filter_map(|l| l.gap.map(|g| g.mean)).collect();
    let range = match (gaps.iter().copied().reduce(f64::min), gaps.iter().copied().reduce(f64::max))
    {
        (Some(lo), Some(hi)) => {
            format!(" (over the encoder levels the mean gap spans {lo:+.3} … {hi:+.3})")
        }
        _ => String::new(),
    };
    format!(
        "These answers are conditional on this lab: one calibrated member of the family, whose encoder resolution the thesis does not give and whose non-friction torques the calibration inferred. The encoder and torque sensitivity above{range} and the spread of the observer across the calibrated ensemble (the report's ensemble section) are structural uncertainty that the seed intervals do not contain."
    )
}

/// The conclusions paragraph, generated from the analysis: every sentence quotes the
/// numbers (with intervals) its words are computed from.
pub fn conclusions(a: &Analysis) -> String {
    let mut parts = vec![baseline_sentence(a)];
    parts.push(hypotheses_sentence(a));
    parts.push(effects_sentence(a));
    parts.push(interaction_sentence(a));
    parts.push(all_ideal_sentence(a));
    parts.push(wins_sentence(a));
    parts.push(parameter_sentence(a));
    parts.push(gain_sentence(a));
    parts.push(one_factor_sentence(a));
    if a.excluded_factorial_runs > 0 {
        parts.push(format!(
            "{} factorial cell-seeds (an observer or friction-feedback run not stable; {} of them failed identifications) are left out of the contrasts, which are then over unequal numbers of cells.",
            a.excluded_factorial_runs, a.factorial_identification_failed
        ));
    }
    parts.push(scope_sentence(a));
    parts.retain(|p| !p.is_empty());
    parts.join(" ")
}
