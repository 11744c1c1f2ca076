//! The study's files: `study-cells.csv` (every cell and method, `J` per seed),
//! `factor2.csv`, `study.json` (design, results, analysis, conclusions), the figures (PNG and
//! SVG) and `study.md` (the report section, also returned for `report.md`).
//!
//! Every file is a deterministic function of the results (no wall times), so a parallel and a
//! serial study write the same bytes.

use std::fmt::Write as _;
use std::path::Path;

use super::analysis::{Analysis, analyse, conclusions};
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
        "{},{},{},{},{}",
        c.sample_period,
        c.noise,
        c.plant.name(),
        c.parameters.label().replace(' ', ""),
        c.gain
    )
}

fn status_name(s: RunStatus) -> &'static str {
    match s {
        RunStatus::Stable => "stable",
        RunStatus::Unstable => "unstable",
        RunStatus::Diverged => "diverged",
    }
}

fn stats_columns(st: &CellStats) -> String {
    let e = st.estimate;
    format!(
        "{},{},{},{},{},{},{}",
        e.map_or(0, |e| e.n),
        num(e.map(|e| e.mean)),
        num(e.and_then(|e| e.se)),
        num(e.and_then(|e| e.lo)),
        num(e.and_then(|e| e.hi)),
        st.unstable,
        st.diverged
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
        "section,factor,mask,seed_set,mode,sample_period,noise,plant,parameters,gain_multiple,method,n,mean,se,ci_lo,ci_hi,unstable,diverged,gap_mean,gap_se,gap_ci_lo,gap_ci_hi",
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
        rows("gain-selection", "k", "", "selection", r);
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
    let mut s = String::from("actuator_gain,factor,method,n,mean,se,ci_lo,ci_hi,unstable,diverged");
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
    let rate = results.lab_integral_rate;
    let k = one_factor_points(results, Factor::Gain, |c| Some((c.gain * rate).log10()));
    let e = one_factor_points(results, Factor::ParameterError, |c| match c.parameters {
        ParameterError::Identified => None,
        ParameterError::Relative { error } => Some(100.0 * error),
    });
    let mut e_series = method_series(&e, &[Method::Observer], Mode::Position);
    if let Some(first) = e_series.first_mut() {
        "Dahl observer, true × (1 + e)".clone_into(&mut first.label);
    }
    if let Some((_, base)) = results.one_factor.iter().find(|(f, _)| f.is_none()) {
        let xs: Vec<f64> = e.iter().map(|(x, _)| *x).collect();
        for (m, label) in [
            (Method::Observer, "Dahl observer, identified"),
            (Method::FrictionFeedback, "friction feedback"),
        ] {
            let est = base.methods.get(&m).and_then(|s| s.estimate);
            let y = est.map_or(f64::NAN, |e| e.mean);
            e_series.push(Series::line(label, xs.clone(), vec![y; xs.len()], LineStyle::Dashed));
            let lo = est.and_then(|e| e.lo).unwrap_or(f64::NAN);
            let hi = est.and_then(|e| e.hi).unwrap_or(f64::NAN);
            e_series.push(Series::error_bars(&xs, &vec![lo; xs.len()], &vec![hi; xs.len()]));
        }
    }
    let f2 = &results.factor2;
    let f2_panels = factor2::FACTORS
        .iter()
        .map(|&f| {
            let mut off = Vec::new();
            let mut series: Vec<Series> = factor2::METHODS
                .iter()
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
                    "lab baseline, h swept",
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
                        "log10 of the integral rate σ0 k (1/s)",
                        method_series(&k, &all, Mode::Position),
                    ),
                    panel(
                        "velocity mode, lab baseline, gain swept",
                        "log10 of the integral rate σ0 k (1/s)",
                        method_series(&k, &all, Mode::Velocity),
                    ),
                ],
                columns: 2,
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
            let lost = match (s.unstable, s.diverged) {
                (0, 0) => String::new(),
                (u, 0) => format!(" ({u} unstable)"),
                (0, d) => format!(" ({d} diverged)"),
                (u, d) => format!(" ({u} unstable, {d} diverged)"),
            };
            s.estimate
                .map_or_else(|| format!("none stable{lost}"), |e| format!("{}{lost}", e.mean_se(3)))
        },
    )
}

fn describe_cell(c: &Cell) -> String {
    format!(
        "h = {} ms, noise × {}, {} plant, {} parameters, gain × {:.3}",
        c.sample_period * 1e3,
        c.noise,
        c.plant.name(),
        c.parameters.label(),
        c.gain
    )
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
        "Designed experiment on the virtual lab (`experiments::study`): one factor at a time around the lab baseline ({}), then the 2⁵ factorial of every factor at its baseline and its ideal level ({}); {} s runs, position mode (the gain sweep also in velocity mode). Gap = J(Dahl observer) − J(friction feedback), paired by seed. The gain is the observer's integral rate σ̂0 k as a multiple of the lab's, κ_lab = {:.2} 1/s (lab k = {} × identified σ̂0 = {:.3}); each run uses k = κ/σ̂0 with its own model.\n",
        describe_cell(&d.baseline),
        describe_cell(&results.ideal),
        d.horizon,
        results.lab_integral_rate,
        crate::registry::LAB_OBSERVER_GAIN,
        results.lab_sigma0
    );
    let _ = writeln!(
        md,
        "Seeds: the ideal gain is chosen on the selection seeds {} ({} seeds; smallest observer J_pos + J_vel among levels stable in every run); every number below is on the report seeds {} ({} seeds): mean ± standard error, or mean ± half-width of the 95 % t-interval where marked \"95 %\"; \"significant\" means the 95 % interval excludes 0. A run is unstable when it diverged or its J exceeds {} × no compensation's J (same cell, seed and mode); unstable runs are left out of every mean, ranking and sentence (largest stable ratio seen: {}, smallest unstable: {}).\n",
        seeds(&d.selection_seeds),
        d.selection_seeds.len(),
        seeds(&d.report_seeds),
        d.report_seeds.len(),
        super::UNSTABLE_RATIO,
        analysis.ratio_gap.0.map_or("-".to_owned(), |x| format!("{x:.2}")),
        analysis.ratio_gap.1.map_or("-".to_owned(), |x| format!("{x:.1}")),
    );
    if d.noise_levels.contains(&0.0) {
        let _ = writeln!(
            md,
            "The seed drives only the velocity noise: in cells with noise × 0 every seed runs the same, so their intervals have zero width and say nothing about the lab's rounding-level sensitivity (a few percent of J: the lab section states each method's spread between seeds); read differences there against that, not against the interval.\n"
        );
    }
    let _ =
        writeln!(md, "### Conclusions (generated from the numbers)\n\n{}\n", conclusions(analysis));
    let _ = writeln!(
        md,
        "### Effect of each factor on the gap (2⁵ factorial, report seeds)\n\nMain effect = mean over the 16 pairs of G(ideal) − G(baseline), per seed, then over seeds; negative moves the gap in the observer's favour.\n\n| factor | main effect (J), 95 % | significant | alone (J), 95 % | pairs |\n| --- | --- | --- | --- | --- |"
    );
    let txt = |e: Option<Estimate>| e.map_or("-".to_owned(), |e| e.text(3, true));
    for e in &analysis.effects {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} |",
            e.factor.name(),
            txt(e.main_effect),
            if e.main_effect.is_some_and(|m| m.significant()) { "yes" } else { "no" },
            txt(e.alone),
            e.pairs
        );
    }
    if !analysis.interactions.is_empty() {
        let _ =
            writeln!(md, "\n| interaction | effect (J), 95 % | significant |\n| --- | --- | --- |");
        for i in &analysis.interactions {
            let _ = writeln!(
                md,
                "| {} × {} | {} | {} |",
                i.a.short(),
                i.b.short(),
                i.effect.text(3, true),
                if i.effect.significant() { "yes" } else { "no" }
            );
        }
    }
    let _ = writeln!(
        md,
        "\n### Gain choice\n\n| gain × | selection J_pos + J_vel (all stable?) | report J_pos | report J_vel | unstable pos / vel |\n| --- | --- | --- | --- | --- |"
    );
    let fmt = |e: Option<Estimate>| e.map_or("-".to_owned(), |e| e.mean_se(3));
    for l in &analysis.gain.report {
        let sel = analysis.gain.selection.iter().find(|s| s.0 == l.gain);
        let sel = sel.map_or("-".to_owned(), |(_, p, v, ok)| match (p, v) {
            (Some(p), Some(v)) => format!("{:.3} ({})", p + v, if *ok { "yes" } else { "no" }),
            _ => format!("- ({})", if *ok { "yes" } else { "no" }),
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
        "\n### One factor at a time (J mean ± standard error over the stable report seeds)\n\n| factor | cell | none | friction feedback | Dahl observer | gap, 95 % |\n| --- | --- | --- | --- | --- | --- |"
    );
    for (f, r) in &results.one_factor {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} |",
            f.map_or("baseline", Factor::short),
            describe_cell(&r.cell),
            fmt_stats(r, Method::None),
            fmt_stats(r, Method::FrictionFeedback),
            fmt_stats(r, Method::Observer),
            txt(r.gap)
        );
    }
    for (stem, _) in figures(results).iter().take(3) {
        let _ = writeln!(md, "\n![{stem}]({link_prefix}{stem}.png)");
    }
    let _ = writeln!(
        md,
        "\n### The factor 2 on the state feedback\n\n{}\n",
        factor2::conclusions(&results.factor2)
    );
    let _ = writeln!(
        md,
        "J mean ± standard error over the stable report seeds; \"fell d/n\": runs stopped by the divergence rule.\n\n| actuator gain | factor | {} |\n| --- | --- |{}",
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
                        if c.stats.diverged + c.stats.unstable == 0 {
                            mean
                        } else {
                            format!(
                                "{mean} (fell {}, unstable {})",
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
