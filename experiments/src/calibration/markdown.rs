//! The calibration in Markdown: the experiments README's generated section
//! ([`with_readme_section`]) and the tables the report quotes.

use std::fmt::Write as _;

use crate::calibration::checks::Expectation;
use crate::calibration::numerics::NUMERICS_FINE_SUBSTEPS;
use crate::calibration::report::{Calibration, MethodJ};
use crate::calibration::settings::NEAR_BEST;
use crate::lab::family::{Member, PARAMETERS};

/// The numerics check's paragraph of [`markdown`].
fn numerics_markdown(cal: &Calibration) -> String {
    let Some(last) = cal.numerics.last() else {
        return "\nNo numerics check was made (no numerics seeds).\n".to_owned();
    };
    let mut s = String::new();
    let _ = write!(
        s,
        "\nNumerics check (the five position-mode methods on {} seeds at {} and {} plant \
         sub-steps per sample): ",
        last.seeds.len(),
        crate::lab::SUBSTEPS,
        NUMERICS_FINE_SUBSTEPS
    );
    let rejected: Vec<String> = cal
        .numerics
        .iter()
        .filter(|c| !c.passed())
        .map(|c| format!("cost {:.3} ({})", c.cost, c.failures()))
        .collect();
    if last.passed() {
        let _ = write!(s, "the best member (cost {:.3}) passed", last.cost);
        if !rejected.is_empty() {
            let _ =
                write!(s, "; rejected before it, with their near copies: {}", rejected.join(", "));
        }
        s.push_str(
            ". The ensemble leaves rejected members and their near copies out; the profiles are \
             over every evaluated member.\n",
        );
    } else {
        let _ = writeln!(
            s,
            "**no candidate passed** ({}); the best member is the lowest-cost one.",
            rejected.join(", ")
        );
    }
    s
}

/// Markers around the generated calibration section of the experiments README.
pub const README_MARKERS: (&str, &str) =
    ("<!-- lab-calibration:begin (cargo xtask calibrate-lab) -->", "<!-- lab-calibration:end -->");

fn sig(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let digits = (3 - x.abs().log10().floor() as i32).clamp(0, 8) as usize;
    let s = format!("{x:.digits$}");
    if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_owned() } else { s }
}

/// The Markdown table of `rows`: each method's `J` beside the thesis's, mean ± s.e. and the
/// deviation, absolute and in %.
pub fn j_table(rows: &[MethodJ]) -> String {
    let mut s = String::from(
        "| method | thesis J | ours J (mean ± s.e.) | deviation | deviation % |\n\
         | --- | --- | --- | --- | --- |\n",
    );
    for m in rows {
        let _ = writeln!(
            s,
            "| {} | {} | {:.3} ± {:.3} | {:+.3} | {:+.1} % |",
            m.method, m.thesis, m.mean, m.se, m.deviation, m.deviation_pct
        );
    }
    s
}

/// Ratio of the best cost in a fifth of a parameter's range to the overall best above which
/// that fifth is excluded ([`profile_classes`]).
pub const PINNED: f64 = 2.0;

/// The parameters whose every other fifth of the range (by the profile) costs at least
/// [`PINNED`] × the best cost, and the others.
pub fn profile_classes(cal: &Calibration) -> (Vec<String>, Vec<String>) {
    let (mut pinned, mut loose) = (Vec::new(), Vec::new());
    for sp in &cal.spreads {
        let bins: Vec<f64> = sp.profile.iter().flatten().copied().collect();
        let at = (0..bins.len()).min_by(|&a, &b| bins[a].total_cmp(&bins[b]));
        let best = at.map_or(f64::INFINITY, |i| bins[i]);
        let rest_min = (0..bins.len())
            .filter(|&i| Some(i) != at)
            .map(|i| bins[i])
            .fold(f64::INFINITY, f64::min);
        let name = format!("`{}`", sp.name);
        if best.is_finite() && rest_min >= PINNED * best {
            pinned.push(name);
        } else {
            loose.push(name);
        }
    }
    (pinned, loose)
}

/// How a check's [`Expectation`] reads in the generated tables.
#[must_use]
pub fn expectation_words(e: Expectation) -> &'static str {
    match e {
        Expectation::Falls => "falls in at least half the runs",
        Expectation::StaysUp => "stays up in every run",
    }
}

/// The ensemble's distinct vectors, lowest cost first (a vector evaluated by two stages of
/// the search is in the ensemble twice, with the same cost).
#[must_use]
pub fn distinct_ensemble(ensemble: &[(Member, f64)]) -> Vec<(Member, f64)> {
    let mut sorted = ensemble.to_vec();
    sorted.sort_by(|a, b| a.1.total_cmp(&b.1));
    sorted.dedup_by(|a, b| a.0 == b.0);
    sorted
}

/// The calibration's tables in Markdown (the family with its calibrated values and spreads,
/// the report-seed `J` beside the thesis's, the evidence, the held-out predictions): the
/// generated section of the experiments README, so that no number there is copied by hand.
pub fn markdown(cal: &Calibration) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Family version {}, {} evaluations (seed {}, budget {}, {} restarts), {} calibration \
         seeds, {} report seeds, horizon {} s.\n",
        cal.family_version,
        cal.evaluations,
        cal.settings.seed,
        cal.settings.budget,
        cal.settings.restarts,
        cal.settings.seeds.len(),
        cal.settings.report_seeds.len(),
        cal.settings.horizon
    );
    if cal.settings.identification_share > 0.0 {
        let _ = writeln!(
            s,
            "The static map's and the observer's J are read as penalties over a window whose \
             first {:.0} % is their identification phase (`identification_share` {}).\n",
            100.0 * cal.settings.identification_share,
            cal.settings.identification_share
        );
    }
    s.push_str(
        "| parameter | bounds | calibrated | ensemble min … max (sd of unit coordinate) | profile: best cost per fifth of the range | justification |\n\
         | --- | --- | --- | --- | --- | --- |\n",
    );
    for (p, sp) in PARAMETERS.iter().zip(&cal.spreads) {
        let _ = writeln!(
            s,
            "| `{}` | {} … {}{} | {} | {} … {} ({:.2}) | {} | {} |",
            p.name,
            sig(p.lower),
            sig(p.upper),
            if p.log { " (log)" } else { "" },
            sig(sp.best),
            sig(sp.min),
            sig(sp.max),
            sp.relative_sd,
            sp.profile
                .iter()
                .map(|c| c.map_or_else(|| "–".to_owned(), |c| format!("{c:.0}")))
                .collect::<Vec<_>>()
                .join(" · "),
            p.justification
        );
    }
    let (pinned, loose) = profile_classes(cal);
    let _ = writeln!(
        s,
        "\nBy the profiles, pinned (every other fifth of the range costs at least {PINNED} × the best): {}; not pinned: {}.",
        if pinned.is_empty() { "none".to_owned() } else { pinned.join(", ") },
        if loose.is_empty() { "none".to_owned() } else { loose.join(", ") }
    );
    s.push_str(&numerics_markdown(cal));
    let _ = writeln!(
        s,
        "\nThe best member on the {} report seeds (not those it was chosen on):\n",
        cal.settings.report_seeds.len()
    );
    s.push_str(&j_table(&cal.report.j));
    let _ = writeln!(s, "\npairs in the thesis's order: {}/10\n", cal.report.pairs_in_order);
    s.push_str(
        "| evidence | statistic | target | margin | met |\n| --- | --- | --- | --- | --- |\n",
    );
    for i in &cal.report.evidence {
        let _ = writeln!(
            s,
            "| `{}` | {} | {} | {:+.3} | {} |",
            i.id,
            sig(i.value),
            sig(i.target),
            i.margin,
            if i.met { "met" } else { "**missed**" }
        );
    }
    let _ = writeln!(
        s,
        "\nobserver drift (compensation off; met when ≥ 0.5): {:.3}\n",
        cal.observer_drift
    );
    if !cal.checks.is_empty() {
        s.push_str(
            "| §7 check | in the cost | observation | expected | fell | met |\n| --- | --- | --- | --- | --- | --- |\n",
        );
        for c in &cal.checks {
            let in_cost = cal.report.evidence.iter().any(|i| i.id == c.id && i.in_cost);
            let _ = writeln!(
                s,
                "| `{}` | {} | {} | {} | {} | {} |",
                c.id,
                if in_cost { "yes" } else { "no" },
                c.observation,
                expectation_words(c.expectation),
                c.fell_text(),
                if c.met() { "met" } else { "**missed**" }
            );
        }
        s.push('\n');
    }
    if !cal.branches.is_empty() {
        s.push_str(
            "| velocity source | best cost (calibration seeds) | report seeds: J none · static · PI · ffb · observer, mean ± s.e. (deviation from the thesis) | pairs | evidence missed |\n| --- | --- | --- | --- | --- |\n",
        );
        for b in &cal.branches {
            let js: Vec<String> = b
                .report
                .j
                .iter()
                .map(|m| {
                    if m.mean.is_finite() {
                        format!("{:.3} ± {:.3} ({:+.0} %)", m.mean, m.se, m.deviation_pct)
                    } else {
                        "no stable run".to_owned()
                    }
                })
                .collect();
            let missed: Vec<String> = b
                .report
                .evidence
                .iter()
                .filter(|i| !i.met)
                .map(|i| format!("`{}`", i.id))
                .collect();
            let _ = writeln!(
                s,
                "| {} | {:.1} | {} | {}/10 | {} |",
                if b.analog_velocity >= 0.5 { "analog signals" } else { "encoder differences" },
                b.cost,
                js.join(" · "),
                b.report.pairs_in_order,
                if missed.is_empty() { "none".to_owned() } else { missed.join(", ") }
            );
        }
        s.push('\n');
    }
    s.push_str(
        "| held-out method | thesis J | predicted (mean ± s.e.) | error % |\n| --- | --- | --- | --- |\n",
    );
    for h in &cal.held_out {
        let _ = writeln!(
            s,
            "| {} | {} | {:.3} ± {:.3} | {:+.1} % |",
            h.method, h.thesis, h.predicted, h.se, h.error_pct
        );
    }
    let _ = writeln!(
        s,
        "\nbest cost {:.3}; ensemble {} evaluated vectors, {} distinct ({})",
        cal.best_cost,
        cal.ensemble.len(),
        distinct_ensemble(&cal.ensemble).len(),
        if cal.ensemble_consistent {
            "every evaluated vector that meets every item of the cost".to_owned()
        } else {
            format!("none meets every item: the near-best, cost ≤ {NEAR_BEST} × best")
        }
    );
    s
}

/// `readme` with its generated calibration section (between [`README_MARKERS`]) replaced by
/// [`markdown`] of `cal`; `None` if the markers are missing.
pub fn with_readme_section(readme: &str, cal: &Calibration) -> Option<String> {
    let (begin, end) = README_MARKERS;
    let a = readme.find(begin)? + begin.len();
    let b = a + readme[a..].find(end)?;
    Some(format!("{}\n{}{}", &readme[..a], markdown(cal), &readme[b..]))
}
