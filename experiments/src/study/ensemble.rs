//! The observer on the calibrated lab's ensemble (issue 13): does the Dahl observer lose to
//! friction feedback in every member of the family that the calibration found near its best,
//! or only in the best one?
//!
//! Members: up to [`MEMBERS`] of the stored calibration's ensemble, at evenly spaced ranks of
//! cost (so that they span it rather than repeat the best). For each, the observer gain is
//! tuned on the calibration seeds ([`calibrate::tune_observer`], as the calibration tuned
//! it), then all five lab methods run on the report seeds with that gain. The gap
//! `J_observer − J_ffb` is paired by seed; "loses" means its 95 % interval lies above 0.
//!
//! The ensemble is the near-best set of a local search (the Nelder–Mead restarts around the
//! best start points), not a sample of every family member consistent with the evidence:
//! the answer holds for that set.

use std::fmt::Write as _;

use serde::Serialize;

use super::stats::Estimate;
use crate::calibration::evidence::pairs_in_order;
use crate::calibration::{self as calibrate, Calibration, ObserverGain, Settings};
use crate::error::Result;
use crate::lab::THESIS_J;

/// Largest number of ensemble members run.
pub const MEMBERS: usize = 8;

/// One ensemble member's result on the report seeds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MemberResult {
    /// Its rank by calibration cost within the ensemble (0: the best).
    pub rank: usize,
    /// Its calibration cost.
    pub cost: f64,
    /// Its observer gain, tuned on the calibration seeds.
    pub observer_k: f64,
    /// `J` per method (the [`THESIS_J`] order) over the report seeds.
    pub j: Vec<Option<Estimate>>,
    /// The paired gap `J_observer − J_ffb` over the report seeds.
    pub gap: Option<Estimate>,
    /// Pairs of the five methods in the thesis's order (of 10), by mean `J`.
    pub pairs_in_order: usize,
}

/// The ensemble study.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EnsembleStudy {
    /// Distinct parameter vectors of the stored ensemble (it may hold a vector twice, evaluated
    /// by two stages of the search).
    pub ensemble_size: usize,
    /// Whether the ensemble is the set meeting every item (else the near-best set).
    pub ensemble_consistent: bool,
    /// The report seeds.
    pub seeds: Vec<u64>,
    /// The members run, best first.
    pub members: Vec<MemberResult>,
}

/// Evenly spaced ranks `0 …` of `len` sorted members, at most `n`, distinct.
pub fn spread_ranks(len: usize, n: usize) -> Vec<usize> {
    if len == 0 || n == 0 {
        return Vec::new();
    }
    let n = n.min(len);
    let mut out: Vec<usize> =
        (0..n).map(|i| if n == 1 { 0 } else { i * (len - 1) / (n - 1) }).collect();
    out.dedup();
    out
}

/// Runs the ensemble study on `cal` with `settings`' seeds and horizon.
///
/// # Errors
/// As [`calibrate::run_member`].
pub fn run(cal: &Calibration, settings: &Settings, parallel: bool) -> Result<EnsembleStudy> {
    run_in(cal, settings, parallel, &calibrate::LabRuns::new())
}

/// [`run`] through `runs`: a member's run already in `runs` (the calibrated report's, for
/// the member of the same vector) is not made again (the same bytes).
///
/// # Errors
/// As [`calibrate::run_member`].
pub fn run_in(
    cal: &Calibration,
    settings: &Settings,
    parallel: bool,
    cache: &calibrate::LabRuns,
) -> Result<EnsembleStudy> {
    let sorted = calibrate::distinct_ensemble(&cal.ensemble);
    let mut members = Vec::new();
    for rank in spread_ranks(sorted.len(), MEMBERS) {
        let (member, cost) = sorted[rank];
        let k = calibrate::tune_observer_in(
            &member,
            &settings.seeds,
            settings.horizon,
            parallel,
            cache,
        )?;
        let (runs, _) = calibrate::run_member_methods_in(
            &member,
            &settings.report_seeds,
            settings.horizon,
            parallel,
            ObserverGain::Fixed(k),
            cache,
        )?;
        let per_method =
            |i: usize| -> Vec<f64> { runs.iter().map(|r| r.j[i].unwrap_or(f64::NAN)).collect() };
        let j: Vec<Option<Estimate>> = (0..5).map(|i| Estimate::of(&per_method(i))).collect();
        let (obs, ffb) = (per_method(4), per_method(3));
        let gaps: Vec<f64> = obs.iter().zip(&ffb).map(|(o, f)| o - f).collect();
        let means: Vec<f64> = j.iter().map(|e| e.map_or(f64::NAN, |e| e.mean)).collect();
        members.push(MemberResult {
            rank,
            cost,
            observer_k: k,
            j,
            gap: Estimate::of(&gaps),
            pairs_in_order: pairs_in_order(&means),
        });
    }
    Ok(EnsembleStudy {
        ensemble_size: sorted.len(),
        ensemble_consistent: cal.ensemble_consistent,
        seeds: settings.report_seeds.clone(),
        members,
    })
}

/// The generated conclusion: in how many members the observer loses (significantly), wins
/// (significantly) or ties.
pub fn conclusion(e: &EnsembleStudy) -> String {
    let n = e.members.len();
    let loses = e.members.iter().filter(|m| m.gap.is_some_and(|g| g.positive())).count();
    let wins = e.members.iter().filter(|m| m.gap.is_some_and(|g| g.negative())).count();
    let undecided = n - loses - wins;
    let set = if e.ensemble_consistent {
        "members consistent with every item of the evidence"
    } else {
        "near-best members (none meets every item of the evidence)"
    };
    let verdict = if n == 0 {
        "There is no ensemble member to run.".to_owned()
    } else if loses == n {
        format!(
            "The Dahl observer loses to friction feedback in all {n} {set} run, each with a 95 % interval of the paired gap above 0."
        )
    } else {
        format!(
            "The Dahl observer loses to friction feedback in {loses} of the {n} {set} run (95 % interval of the paired gap above 0), wins in {wins} and is not distinguishable in {undecided}."
        )
    };
    format!(
        "{verdict} The members are {n} of the {} distinct vectors in the calibration's ensemble, at evenly spaced ranks of cost; the ensemble comes from a local search, so this answers the question for that set, not for every rig the evidence admits.",
        e.ensemble_size
    )
}

/// The Markdown section.
pub fn markdown(e: &EnsembleStudy) -> String {
    let mut s = String::from("### The observer across the calibrated lab's ensemble\n\n");
    let _ = writeln!(
        s,
        "Each member's observer gain tuned on the calibration seeds, then every method on the {} report seeds (mean ± s.e., and in brackets the deviation from the thesis's J); gap = `J_observer − J_ffb` paired by seed, 95 % interval.\n",
        e.seeds.len()
    );
    s.push_str("| rank | cost | k | ");
    for (stem, t) in THESIS_J {
        let _ = write!(s, "{} (thesis {t}) | ", stem.trim_start_matches("lab-"));
    }
    s.push_str("gap observer − ffb | pairs in order |\n|");
    for _ in 0..(THESIS_J.len() + 5) {
        s.push_str(" --- |");
    }
    s.push('\n');
    for m in &e.members {
        let _ = write!(s, "| {} | {:.1} | {} | ", m.rank, m.cost, m.observer_k);
        for (j, (_, thesis)) in m.j.iter().zip(THESIS_J) {
            let cell = j.map_or_else(
                || "diverged".to_owned(),
                |j| format!("{} ({:+.1} %)", j.mean_se(3), 100.0 * (j.mean - thesis) / thesis),
            );
            let _ = write!(s, "{cell} | ");
        }
        let _ = writeln!(
            s,
            "{} | {}/10 |",
            m.gap.map_or_else(|| "—".to_owned(), |g| g.text(3, true)),
            m.pairs_in_order
        );
    }
    let _ = writeln!(s, "\n{}", conclusion(e));
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn member(gap: &[f64]) -> MemberResult {
        MemberResult {
            rank: 0,
            cost: 1.0,
            observer_k: 1.5,
            j: vec![None; 5],
            gap: Estimate::of(gap),
            pairs_in_order: 10,
        }
    }

    fn study(gaps: &[&[f64]]) -> EnsembleStudy {
        EnsembleStudy {
            ensemble_size: 20,
            ensemble_consistent: false,
            seeds: vec![1, 2, 3],
            members: gaps.iter().map(|g| member(g)).collect(),
        }
    }

    #[test]
    fn ranks_span_the_ensemble() {
        assert_eq!(spread_ranks(100, 8), [0, 14, 28, 42, 56, 70, 84, 99]);
        assert_eq!(spread_ranks(3, 8), [0, 1, 2]);
        assert_eq!(spread_ranks(1, 8), [0]);
        assert!(spread_ranks(0, 8).is_empty());
    }

    #[test]
    fn the_conclusion_counts_what_the_intervals_say() {
        let all = study(&[&[0.3, 0.31, 0.29], &[0.2, 0.21, 0.19]]);
        assert!(
            conclusion(&all).starts_with("The Dahl observer loses to friction feedback in all 2")
        );
        let mixed = study(&[&[0.3, 0.31, 0.29], &[-0.3, -0.31, -0.29], &[0.3, -0.3, 0.01]]);
        let c = conclusion(&mixed);
        assert!(
            c.contains("in 1 of the 3") && c.contains("wins in 1") && c.contains("in 1."),
            "{c}"
        );
    }

    #[test]
    fn pairs_follow_the_thesis_order() {
        let thesis: Vec<f64> = THESIS_J.iter().map(|t| t.1).collect();
        assert_eq!(pairs_in_order(&thesis), 10);
        let reversed: Vec<f64> = thesis.iter().map(|t| -t).collect();
        assert_eq!(pairs_in_order(&reversed), 0);
    }
}
