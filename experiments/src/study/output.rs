//! The study's files: `study-cells.csv` (every cell and method, `J` per seed),
//! `factor2.csv`, `study.json` (design, results, analysis, conclusions), the figures (PNG and
//! SVG) and `study.md` (the report section, also returned for `report.md`).
//!
//! Every file is a deterministic function of the results (no wall times), so a parallel and a
//! serial study write the same bytes.

use std::fmt::Write as _;
use std::path::Path;

use super::analysis::{Analysis, analyse, conclusions, describe_cell, p_text};
use super::factor2::{self, Factor2Results};
use super::stats::Estimate;
use super::{
    Cell, CellResult, CellStats, Factor, Method, Mode, ParameterError, RunStatus, StudyDesign,
    StudyResults,
};
use crate::error::{ExperimentError, Result};
use crate::output::{ensure_dir, write_atomic};
use crate::plot::{Figure, LineStyle, Panel, Series};

fn num(x: Option<f64>) -> String {
    x.map_or_else(String::new, |v| format!("{v}"))
}

fn cell_columns(c: &Cell) -> String {
    format!(
        "{},{},{},{},{},{},{},{}",
        c.sample_period,
        c.noise,
        c.encoder_counts,
        super::wiring::counts_at(c),
        c.plant.name(),
        c.parameters.label().replace(' ', ""),
        c.gain,
        if c.torques { "present" } else { "removed" }
    )
}

fn status_name(s: RunStatus) -> &'static str {
    match s {
        RunStatus::Stable => "stable",
        RunStatus::Unstable => "unstable",
        RunStatus::Diverged => "diverged",
        RunStatus::IdentificationFailed => "identification-failed",
    }
}

fn stats_columns(st: &CellStats) -> String {
    let e = st.estimate;
    format!(
        "{},{},{},{},{},{},{},{}",
        e.map_or(0, |e| e.n),
        num(e.map(|e| e.mean)),
        num(e.and_then(|e| e.se)),
        num(e.and_then(|e| e.lo)),
        num(e.and_then(|e| e.hi)),
        st.unstable,
        st.diverged,
        st.identification_failed
    )
}

fn seed_columns(st: &CellStats, seeds: usize) -> String {
    let mut s = String::new();
    for i in 0..seeds {
        let _ = write!(
            s,
            ",{},{}",
            num(st.j.get(i).copied().flatten()),
            st.status.get(i).map_or("", |x| status_name(*x))
        );
    }
    s
}

/// `study-cells.csv`: one row per cell, mode and method; `n, mean, se, ci_lo, ci_hi` over
/// the stable seeds, the gap's estimate, and `J` and status per seed.
pub fn cells_csv(results: &StudyResults) -> String {
    let seeds = results.design.report_seeds.len().max(results.design.selection_seeds.len());
    let mut s = String::from(
        "section,factor,mask,seed_set,mode,sample_period,noise,encoder_counts_at_10ms,encoder_counts,plant,parameters,gain_multiple,torques,method,n,mean,se,ci_lo,ci_hi,unstable,diverged,identification_failed,gap_mean,gap_se,gap_ci_lo,gap_ci_hi",
    );
    for i in 0..seeds {
        let _ = write!(s, ",J_{i},status_{i}");
    }
    s.push('\n');
    let mut rows = |section: &str, factor: &str, mask: &str, set: &str, r: &CellResult| {
        for mode in [Mode::Position, Mode::Velocity] {
            let (map, gap) = match mode {
                Mode::Position => (&r.methods, r.gap),
                Mode::Velocity => (&r.velocity, r.velocity_gap),
            };
            for (m, st) in map {
                let _ = writeln!(
                    s,
                    "{section},{factor},{mask},{set},{},{},{},{},{},{},{},{}{}",
                    mode.suffix(),
                    cell_columns(&r.cell),
                    m.name(),
                    stats_columns(st),
                    num(gap.map(|g| g.mean)),
                    num(gap.and_then(|g| g.se)),
                    num(gap.and_then(|g| g.lo)),
                    num(gap.and_then(|g| g.hi)),
                    seed_columns(st, seeds)
                );
            }
        }
    };
    for r in &results.selection.cells {
        let f = if results.design.in_gain_sweep(&r.cell) { "k" } else { "h" };
        rows("selection", f, "", "selection", r);
    }
    for (f, r) in &results.one_factor {
        rows("one-factor", f.map_or("baseline", Factor::short), "", "report", r);
    }
    for (mask, r) in &results.factorial {
        rows("factorial", "", &format!("{mask}"), "report", r);
    }
    s
}

/// `factor2.csv`.
pub fn factor2_csv(r: &Factor2Results, seeds: usize) -> String {
    let mut s = String::from(
        "actuator_gain,factor,method,n,mean,se,ci_lo,ci_hi,unstable,diverged,identification_failed",
    );
    for i in 0..seeds {
        let _ = write!(s, ",J_{i},status_{i}");
    }
    s.push('\n');
    for c in &r.cells {
        let _ = writeln!(
            s,
            "{},{},{},{}{}",
            c.actuator_gain,
            c.factor,
            c.method,
            stats_columns(&c.stats),
            seed_columns(&c.stats, seeds)
        );
    }
    s
}

/// The JSON document of the study.
#[derive(Debug, serde::Serialize)]
struct StudyJson<'a> {
    id: &'static str,
    results: &'a StudyResults,
    analysis: &'a Analysis,
    conclusions: &'a str,
    factor2_conclusions: &'a str,
}

fn one_factor_points(
    results: &StudyResults,
    factor: Factor,
    x: impl Fn(&Cell) -> Option<f64>,
) -> Vec<(f64, &CellResult)> {
    let mut pts: Vec<(f64, &CellResult)> = results
        .one_factor
        .iter()
        .filter(|(f, _)| f.is_none() || *f == Some(factor))
        .filter_map(|(_, r)| x(&r.cell).map(|x| (x, r)))
        .collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    pts
}

fn method_label(m: Method) -> &'static str {
    match m {
        Method::None => "no compensation",
        Method::FrictionFeedback => "friction feedback",
        Method::Observer => "Dahl observer",
    }
}

/// A line of means over the stable seeds with 95 % error bars, and the levels where a run
/// left the stability region as off-scale markers (those levels have no mean on the line).
fn mean_series(
    label: &str,
    xs: &[f64],
    stats: &[Option<&CellStats>],
    style: LineStyle,
    off_scale: &mut Vec<f64>,
) -> Vec<Series> {
    let est: Vec<Option<Estimate>> =
        stats.iter().map(|s| s.filter(|s| s.all_stable()).and_then(|s| s.estimate)).collect();
    for (x, s) in xs.iter().zip(stats) {
        if s.is_some_and(|s| !s.all_stable()) && !off_scale.contains(x) {
            off_scale.push(*x);
        }
    }
    let y: Vec<f64> = est.iter().map(|e| e.map_or(f64::NAN, |e| e.mean)).collect();
    let lo: Vec<f64> = est.iter().map(|e| e.and_then(|e| e.lo).unwrap_or(f64::NAN)).collect();
    let hi: Vec<f64> = est.iter().map(|e| e.and_then(|e| e.hi).unwrap_or(f64::NAN)).collect();
    vec![Series::line(label, xs.to_vec(), y, style), Series::error_bars(xs, &lo, &hi)]
}

fn method_series(pts: &[(f64, &CellResult)], methods: &[Method], mode: Mode) -> Vec<Series> {
    let xs: Vec<f64> = pts.iter().map(|(x, _)| *x).collect();
    let mut off = Vec::new();
    let mut out: Vec<Series> = methods
        .iter()
        .flat_map(|&m| {
            let stats: Vec<Option<&CellStats>> =
                pts.iter().map(|(_, r)| r.stats(m, mode)).collect();
            mean_series(method_label(m), &xs, &stats, LineStyle::Solid, &mut off)
        })
        .collect();
    if !off.is_empty() {
        off.sort_by(f64::total_cmp);
        out.push(Series::line(
            "left the stability region (off scale)",
            off.clone(),
            vec![f64::NAN; off.len()],
            LineStyle::OffScale,
        ));
    }
    out
}

const Y_LABEL: &str = "J (mean ± 95 % CI, report seeds)";

/// The figures: `J` against the sample period, the gain (both modes) and the parameter
/// error, and the factor-2 sweep; every point a mean over the stable report seeds with its
/// 95 % interval, levels with an unstable or diverged run marked at the top edge.
pub fn figures(results: &StudyResults) -> Vec<(&'static str, Figure)> {
    let all = [Method::None, Method::FrictionFeedback, Method::Observer];
    let panel = |title: &str, x_label: &str, series: Vec<Series>| Panel {
        title: title.to_owned(),
        x_label: x_label.to_owned(),
        y_label: Y_LABEL.to_owned(),
        series,
    };
    let h = one_factor_points(results, Factor::SamplePeriod, |c| Some(c.sample_period * 1e3));
    let k = one_factor_points(results, Factor::Gain, |c| {
        Some((c.gain * crate::registry::LAB_OBSERVER_GAIN).log10())
    });
    let n = one_factor_points(results, Factor::EncoderCounts, |c| {
        Some(f64::from(c.encoder_counts).log2())
    });
    let e = one_factor_points(results, Factor::ParameterError, |c| match c.parameters {
        ParameterError::Identified => None,
        ParameterError::Relative { error } => Some(100.0 * error),
    });
    // Every study figure draws the methods in the order none, friction feedback, observer,
    // so each method has the same colour in every figure (the palette follows series order).
    let mut e_series = Vec::new();
    let base = results.one_factor.iter().find(|(f, _)| f.is_none()).map(|(_, r)| r);
    let xs: Vec<f64> = e.iter().map(|(x, _)| *x).collect();
    let constant = |m: Method, label: &str, out: &mut Vec<Series>| {
        let est = base.and_then(|b| b.methods.get(&m)).and_then(|s| s.estimate);
        let y = est.map_or(f64::NAN, |e| e.mean);
        out.push(Series::line(label, xs.clone(), vec![y; xs.len()], LineStyle::Dashed));
        let lo = est.and_then(|e| e.lo).unwrap_or(f64::NAN);
        let hi = est.and_then(|e| e.hi).unwrap_or(f64::NAN);
        out.push(Series::error_bars(&xs, &vec![lo; xs.len()], &vec![hi; xs.len()]));
    };
    constant(Method::None, "no compensation (lab baseline)", &mut e_series);
    constant(Method::FrictionFeedback, "friction feedback (lab baseline)", &mut e_series);
    let mut true_series = method_series(&e, &[Method::Observer], Mode::Position);
    if let Some(first) = true_series.first_mut() {
        "Dahl observer, true × (1 + e)".clone_into(&mut first.label);
    }
    e_series.extend(true_series);
    constant(Method::Observer, "Dahl observer, identified (lab baseline)", &mut e_series);
    let f2 = &results.factor2;
    let f2_panels = factor2::FACTORS
        .iter()
        .map(|&f| {
            let mut off = Vec::new();
            // none, ffb, observer first: the colours of the other study figures.
            let order = ["lab-none", "lab-ffb", "lab-dahl-observer", "lab-static", "lab-pi"];
            let mut series: Vec<Series> = order
                .iter()
                .filter(|m| factor2::METHODS.contains(m))
                .flat_map(|m| {
                    let stats: Vec<Option<&CellStats>> =
                        f2.gains.iter().map(|&g| f2.cell(g, f, m).map(|c| &c.stats)).collect();
                    let style = if *m == "lab-dahl-observer" {
                        LineStyle::Dashed
                    } else {
                        LineStyle::Solid
                    };
                    mean_series(m, &f2.gains, &stats, style, &mut off)
                })
                .collect();
            if !off.is_empty() {
                off.sort_by(f64::total_cmp);
                series.push(Series::line(
                    "a run fell or left the stability region",
                    off.clone(),
                    vec![f64::NAN; off.len()],
                    LineStyle::OffScale,
                ));
            }
            Panel {
                title: format!("state feedback × {f}"),
                x_label: "actuator gain".to_owned(),
                y_label: Y_LABEL.to_owned(),
                series,
            }
        })
        .collect();
    vec![
        (
            "j-vs-sample-period",
            Figure {
                title: "study-observer: J against the sample period".into(),
                panels: vec![panel(
                    "lab baseline, h swept (velocity quantum held: N·h = const)",
                    "sample period h (ms)",
                    method_series(&h, &all, Mode::Position),
                )],
                columns: 1,
            },
        ),
        (
            "j-vs-gain",
            Figure {
                title: "study-observer: J against the observer gain".into(),
                panels: vec![
                    panel(
                        "position mode, lab baseline, gain swept",
                        "log10 of the observer gain k (identified model)",
                        method_series(&k, &all, Mode::Position),
                    ),
                    panel(
                        "velocity mode, lab baseline, gain swept",
                        "log10 of the observer gain k (identified model)",
                        method_series(&k, &all, Mode::Velocity),
                    ),
                ],
                columns: 2,
            },
        ),
        (
            "j-vs-encoder-counts",
            Figure {
                title: "study-observer: J against the encoder resolution".into(),
                panels: vec![panel(
                    "lab baseline, h = 10 ms, counts swept",
                    "log2 of the encoder counts per revolution",
                    method_series(&n, &all, Mode::Position),
                )],
                columns: 1,
            },
        ),
        (
            "j-vs-parameter-error",
            Figure {
                title: "study-observer: J against the parameter error".into(),
                panels: vec![panel(
                    "lab baseline; true fc, σ0 × (1 + e)",
                    "parameter error e (%)",
                    e_series,
                )],
                columns: 1,
            },
        ),
        (
            "factor2",
            Figure {
                title: "Actuator gain × feedback factor (lab, position mode)".into(),
                panels: f2_panels,
                columns: 2,
            },
        ),
    ]
}

fn fmt_stats(r: &CellResult, m: Method) -> String {
    r.methods.get(&m).map_or_else(
        || "-".to_owned(),
        |s| {
            let mut lost = Vec::new();
            if s.unstable > 0 {
                lost.push(format!("{} unstable", s.unstable));
            }
            if s.diverged > 0 {
                lost.push(format!("{} diverged", s.diverged));
            }
            if s.identification_failed > 0 {
                lost.push(format!("{} identification failed", s.identification_failed));
            }
            let lost =
                if lost.is_empty() { String::new() } else { format!(" ({})", lost.join(", ")) };
            s.estimate
                .map_or_else(|| format!("none stable{lost}"), |e| format!("{}{lost}", e.mean_se(3)))
        },
    )
}

/// The caveat on the cells without velocity noise, from their numbers: the seed also sets
/// the encoders' count phase, so those cells still differ between seeds.
pub fn noise_free_caveat(analysis: &Analysis) -> Option<String> {
    let e = analysis.noise_free_none?;
    let sd = e.sd?;
    Some(if sd > 0.0 {
        format!(
            "Without velocity noise (noise × 0) the seeds still differ — the seed also sets the encoders' count phase — so those cells have intervals like any other: no compensation gives J = {} there (standard deviation between seeds {sd:.3}).\n",
            e.mean_se(3)
        )
    } else {
        format!(
            "Without velocity noise (noise × 0) every seed ran the same (no compensation: J = {:.3} on each of {} seeds), so those intervals have zero width and say nothing about the lab's rounding-level sensitivity.\n",
            e.mean, e.n
        )
    })
}

/// The study's Markdown section (figure links relative to `link_prefix`).
pub fn markdown(results: &StudyResults, analysis: &Analysis, link_prefix: &str) -> String {
    let d: &StudyDesign = &results.design;
    let seeds = |v: &[u64]| match (v.first(), v.last()) {
        (Some(a), Some(b)) if v.len() > 1 => format!("{a}–{b}"),
        (Some(a), _) => format!("{a}"),
        _ => String::new(),
    };
    let mut md = String::new();
    let _ = writeln!(
        md,
        "## study-observer: the observer against friction feedback on the virtual lab\n"
    );
    let _ = writeln!(
        md,
        "Designed experiment on the calibrated virtual lab (`experiments::study`): every cell is a registered `lab-*` scenario with only the cell's factors changed (the baseline cell is `lab-none-pos`, `lab-ffb-pos` and `lab-dahl-observer-pos` themselves, per noise seed). One factor at a time around the lab baseline ({}), then the 2⁶⁻¹ half fraction (I = ABCDEF, resolution VI) of the six factors h, sensors, plant, parameters, gain and torques at their baseline and ideal levels ({}); {} s runs, position mode (the gain sweep also in velocity mode); {} runs in all (identifications included; a run two sections ask for, such as the baseline cell's in the factor-2 sweep, is run once). Gap = J(Dahl observer) − J(friction feedback), paired by seed. The sample period is varied with the velocity quantum 2π/(N h) held (N·h fixed, plant sub-step 1 ms). An identified observer uses k = gain × {} (the lab's k); one with given parameters k = gain × κ_lab/σ̂0, κ_lab = {:.2} 1/s (lab k × the baseline identification's σ̂0 = {:.3}).\n",
        describe_cell(&d.baseline),
        describe_cell(&results.ideal),
        d.horizon,
        super::run_count_for(d, results.ideal.sample_period, results.ideal.gain),
        crate::registry::LAB_OBSERVER_GAIN,
        results.lab_integral_rate,
        results.lab_sigma0
    );
    let _ = writeln!(
        md,
        "Seeds: the ideal gain and h are chosen on the selection seeds {} ({} seeds) on the analysed metric (position mode: smallest observer J, smallest gap); every number below is on the report seeds {} ({} seeds): mean ± standard error, or mean ± half-width of the 95 % t-interval where marked \"95 %\". A single estimate is \"significant\" when its 95 % interval excludes 0; the factorial's 21 tests are Holm-adjusted (family-wise α = {}). A run is unstable when its J exceeds {} × no compensation's J (same cell, seed and mode); diverged when the divergence rule stopped it; identification failed when the identification gave non-physical estimates (no observer to run). All three are counted apart and left out of every mean, ranking and sentence (largest stable ratio seen: {}, smallest unstable: {}).\n",
        seeds(&d.selection_seeds),
        d.selection_seeds.len(),
        seeds(&d.report_seeds),
        d.report_seeds.len(),
        super::analysis::ALPHA,
        super::UNSTABLE_RATIO,
        analysis.ratio_gap.0.map_or("-".to_owned(), |x| format!("{x:.2}")),
        analysis.ratio_gap.1.map_or("-".to_owned(), |x| format!("{x:.1}")),
    );
    if let Some(c) = noise_free_caveat(analysis) {
        let _ = writeln!(md, "{c}");
    }
    let _ =
        writeln!(md, "### Conclusions (generated from the numbers)\n\n{}\n", conclusions(analysis));
    let _ = writeln!(
        md,
        "### Effect of each factor on the gap (2⁶⁻¹ factorial, report seeds)\n\nMain effect = mean gap over the 16 cells with the factor ideal − mean over the 16 with it at the lab's level, per seed, then over seeds; negative moves the gap in the observer's favour. p: two-sided t-test over seeds; Holm: adjusted over the 21 tests.\n\n| factor | main effect (J), 95 % | p | Holm p | significant (Holm) |\n| --- | --- | --- | --- | --- |"
    );
    let txt = |e: Option<Estimate>| e.map_or("-".to_owned(), |e| e.text(3, true));
    let pt = |p: Option<f64>| p.map_or("-".to_owned(), p_text);
    for e in &analysis.effects {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} |",
            e.factor.name(),
            txt(e.main_effect),
            pt(e.p),
            pt(e.p_holm),
            if e.significant() { "yes" } else { "no" }
        );
    }
    if !analysis.interactions.is_empty() {
        let _ = writeln!(
            md,
            "\n| interaction | effect (J), 95 % | p | Holm p | significant (Holm) |\n| --- | --- | --- | --- | --- |"
        );
        for i in &analysis.interactions {
            let _ = writeln!(
                md,
                "| {} × {} | {} | {} | {} | {} |",
                i.a.short(),
                i.b.short(),
                i.effect.text(3, true),
                pt(i.p),
                pt(i.p_holm),
                if i.significant() { "yes" } else { "no" }
            );
        }
    }
    if !analysis.within.is_empty() {
        let _ = writeln!(
            md,
            "\nMain effects with an interaction at least {} × their size, read within the interacting factor:\n\n| factor | within | effect at its lab level, 95 % | effect with it ideal, 95 % |\n| --- | --- | --- | --- |",
            super::analysis::COMPARABLE
        );
        for w in &analysis.within {
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} |",
                w.factor.short(),
                w.other.short(),
                txt(w.at_lab),
                txt(w.at_ideal)
            );
        }
    }
    let _ = writeln!(
        md,
        "\n### Choices on the selection seeds\n\n| h (ms) | selection mean gap (all stable?) |\n| --- | --- |"
    );
    for (h, g, ok) in &analysis.gain.sample_period_selection {
        let _ = writeln!(
            md,
            "| {}{} | {} ({}) |",
            h * 1e3,
            if *h == analysis.gain.best_sample_period { " (chosen)" } else { "" },
            g.map_or("-".to_owned(), |g| format!("{g:+.3}")),
            if *ok { "yes" } else { "no" }
        );
    }
    let _ = writeln!(
        md,
        "\n| gain × | selection J_pos (all stable?) | report J_pos | report J_vel | lost pos / vel |\n| --- | --- | --- | --- | --- |"
    );
    let fmt = |e: Option<Estimate>| e.map_or("-".to_owned(), |e| e.mean_se(3));
    for l in &analysis.gain.report {
        let sel = analysis.gain.selection.iter().find(|s| s.0 == l.gain);
        let sel = sel.map_or("-".to_owned(), |(_, p, ok)| {
            format!(
                "{} ({})",
                p.map_or("-".to_owned(), |p| format!("{p:.3}")),
                if *ok { "yes" } else { "no" }
            )
        });
        let _ = writeln!(
            md,
            "| {}{} | {} | {} | {} | {}/{} , {}/{} |",
            super::analysis::gain_text(l.gain),
            if l.gain == analysis.gain.best_gain { " (chosen)" } else { "" },
            sel,
            fmt(l.position),
            fmt(l.velocity),
            l.lost_position,
            l.runs,
            l.lost_velocity,
            l.runs
        );
    }
    let _ = writeln!(
        md,
        "\n### One factor at a time (J mean ± standard error over the stable report seeds)\n\n| factor | cell | none | friction feedback | Dahl observer | gap, 95 % | change from baseline, 95 % |\n| --- | --- | --- | --- | --- | --- | --- |"
    );
    for (f, r) in &results.one_factor {
        let change = f.and_then(|f| {
            let label = super::analysis::level_label(f, &r.cell);
            analysis.one_factor_gaps.iter().find(|l| l.factor == f && l.level == label)
        });
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} |",
            f.map_or("baseline", Factor::short),
            describe_cell(&r.cell),
            fmt_stats(r, Method::None),
            fmt_stats(r, Method::FrictionFeedback),
            fmt_stats(r, Method::Observer),
            txt(r.gap),
            change.map_or("-".to_owned(), |l| txt(l.change))
        );
    }
    if !analysis.wins.is_empty() {
        let _ = writeln!(
            md,
            "\n### Cells where the observer's mean J is below friction feedback's\n\n| cell | section | gap, 95 % | Dahl observer | friction feedback |\n| --- | --- | --- | --- | --- |"
        );
        for w in &analysis.wins {
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} |",
                w.label,
                w.section,
                w.gap.text(3, true),
                fmt(w.observer),
                fmt(w.ffb)
            );
        }
    }
    for (stem, _) in figures(results).iter().take(4) {
        let _ = writeln!(md, "\n![{stem}]({link_prefix}{stem}.png)");
    }
    let _ = writeln!(
        md,
        "\n### The factor 2 on the state feedback\n\n{}\n",
        factor2::conclusions(&results.factor2)
    );
    let _ = writeln!(
        md,
        "J mean ± standard error over the stable report seeds; where a run was lost, n is the number of seeds the mean is over and \"fell d/n\" counts the runs stopped by the divergence rule.\n\n| actuator gain | factor | {} |\n| --- | --- |{}",
        factor2::METHODS.join(" | "),
        " --- |".repeat(factor2::METHODS.len())
    );
    for &g in &results.factor2.gains {
        for &f in &factor2::FACTORS {
            let cells: Vec<String> = factor2::METHODS
                .iter()
                .map(|m| {
                    results.factor2.cell(g, f, m).map_or("-".to_owned(), |c| {
                        let mean = c.stats.estimate.map_or("-".to_owned(), |e| e.mean_se(3));
                        if c.stats.lost() == 0 {
                            mean
                        } else {
                            format!(
                                "{mean} (n = {}; fell {}, unstable {})",
                                c.stats.estimate.map_or(0, |e| e.n),
                                factor2::fallen(&c.stats),
                                c.stats.unstable
                            )
                        }
                    })
                })
                .collect();
            let lab = if g == results.factor2.lab_gain { " (lab)" } else { "" };
            let _ = writeln!(md, "| {g}{lab} | {f} | {} |", cells.join(" | "));
        }
    }
    let _ = writeln!(md, "\n![factor2]({link_prefix}factor2.png)\n");
    let _ = writeln!(
        md,
        "Files: `study-cells.csv` (every cell, mode and method: n, mean, se, 95 % interval, J and status per seed), `factor2.csv`, `study.json`.\n"
    );
    md
}

/// Writes every study file into `dir` and returns the Markdown section with links relative
/// to `link_prefix`.
///
/// # Errors
/// I/O, serialisation or plotting errors.
pub fn write_study(dir: &Path, results: &StudyResults, link_prefix: &str) -> Result<String> {
    ensure_dir(dir)?;
    let analysis = analyse(results);
    write_atomic(&dir.join("study-cells.csv"), cells_csv(results).as_bytes())?;
    write_atomic(
        &dir.join("factor2.csv"),
        factor2_csv(&results.factor2, results.design.report_seeds.len()).as_bytes(),
    )?;
    let text = conclusions(&analysis);
    let f2 = factor2::conclusions(&results.factor2);
    let doc = StudyJson {
        id: "study-observer",
        results,
        analysis: &analysis,
        conclusions: &text,
        factor2_conclusions: &f2,
    };
    let mut json = serde_json::to_string_pretty(&doc)
        .map_err(|e| ExperimentError::Serialise { what: "study.json", reason: e.to_string() })?;
    json.push('\n');
    write_atomic(&dir.join("study.json"), json.as_bytes())?;
    for (stem, fig) in figures(results) {
        fig.write(dir, stem)?;
    }
    write_atomic(&dir.join("study.md"), markdown(results, &analysis, "").as_bytes())?;
    Ok(markdown(results, &analysis, link_prefix))
}

/// Writes the study's tables built from a sweep's cells ([`super::cells`]) into `dir`:
/// `study-cells.csv` and `study.json` (design, results, analysis, conclusions; the
/// factor-2 sweep is not part of these cells and is left empty); returns the conclusions.
///
/// # Errors
/// I/O or serialisation errors.
pub fn write_from_cells(dir: &Path, results: &StudyResults) -> Result<String> {
    ensure_dir(dir)?;
    let analysis = analyse(results);
    write_atomic(&dir.join("study-cells.csv"), cells_csv(results).as_bytes())?;
    let text = conclusions(&analysis);
    let doc = StudyJson {
        id: "study-observer",
        results,
        analysis: &analysis,
        conclusions: &text,
        factor2_conclusions: "",
    };
    let mut json = serde_json::to_string_pretty(&doc)
        .map_err(|e| ExperimentError::Serialise { what: "study.json", reason: e.to_string() })?;
    json.push('\n');
    write_atomic(&dir.join("study.json"), json.as_bytes())?;
    Ok(text)
}

/// Runs the study with a progress bar (hidden unless `progress`) and writes it into `dir`;
/// returns the results and the Markdown section (links relative to `link_prefix`).
///
/// # Errors
/// As [`super::run_study`] and [`write_study`].
pub fn run_and_write(
    dir: &Path,
    design: &StudyDesign,
    parallel: bool,
    progress: bool,
    link_prefix: &str,
) -> Result<(StudyResults, String)> {
    let bar = crate::progress::Progress::new(super::run_count(design), "study runs", progress);
    let results = super::run_study(design, parallel, &|| bar.inc())?;
    bar.finish();
    let md = write_study(dir, &results, link_prefix)?;
    Ok((results, md))
}
