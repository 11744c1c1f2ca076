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
use super::{Cell, CellResult, Factor, Method, ParameterError, StudyDesign, StudyResults};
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

/// `study-cells.csv`: one row per cell and method.
pub fn cells_csv(results: &StudyResults) -> String {
    let seeds = results.design.seeds;
    let mut s = String::from(
        "section,factor,mask,sample_period,noise,plant,parameters,gain_multiple,method,mean,std,diverged,gap",
    );
    for i in 0..seeds {
        let _ = write!(s, ",J_seed{i}");
    }
    s.push('\n');
    let mut rows = |section: &str, factor: &str, mask: &str, r: &CellResult| {
        for (m, st) in &r.methods {
            let _ = write!(
                s,
                "{section},{factor},{mask},{},{},{},{},{},{}",
                cell_columns(&r.cell),
                m.name(),
                num(st.mean),
                num(st.std),
                st.diverged,
                num(r.gap)
            );
            for j in &st.j {
                let _ = write!(s, ",{}", num(*j));
            }
            s.push('\n');
        }
    };
    for (f, r) in &results.one_factor {
        rows("one-factor", f.map_or("baseline", Factor::short), "", r);
    }
    for (mask, r) in &results.factorial {
        rows("factorial", "", &format!("{mask}"), r);
    }
    s
}

/// `factor2.csv`.
pub fn factor2_csv(r: &Factor2Results, seeds: u64) -> String {
    let mut s = String::from("actuator_gain,factor,method,mean,std,diverged");
    for i in 0..seeds {
        let _ = write!(s, ",J_seed{i}");
    }
    s.push('\n');
    for c in &r.cells {
        let _ = write!(
            s,
            "{},{},{},{},{},{}",
            c.actuator_gain,
            c.factor,
            c.method,
            num(c.stats.mean),
            num(c.stats.std),
            c.stats.diverged
        );
        for j in &c.stats.j {
            let _ = write!(s, ",{}", num(*j));
        }
        s.push('\n');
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

fn method_series(pts: &[(f64, &CellResult)], methods: &[Method]) -> Vec<Series> {
    methods
        .iter()
        .map(|&m| Series {
            label: match m {
                Method::None => "no compensation".to_owned(),
                Method::FrictionFeedback => "friction feedback".to_owned(),
                Method::Observer => "Dahl observer".to_owned(),
            },
            x: pts.iter().map(|(x, _)| *x).collect(),
            y: pts.iter().map(|(_, r)| r.mean(m).unwrap_or(f64::NAN)).collect(),
            style: LineStyle::Solid,
        })
        .collect()
}

/// The figures: `J` against the sample period, the gain and the parameter error, and the
/// factor-2 sweep.
pub fn figures(results: &StudyResults) -> Vec<(&'static str, Figure)> {
    let all = [Method::None, Method::FrictionFeedback, Method::Observer];
    let panel = |title: &str, x_label: &str, series: Vec<Series>| Panel {
        title: title.to_owned(),
        x_label: x_label.to_owned(),
        y_label: "J (mean over seeds)".to_owned(),
        series,
    };
    let h = one_factor_points(results, Factor::SamplePeriod, |c| Some(c.sample_period * 1e3));
    let rate = results.lab_integral_rate;
    let k = one_factor_points(results, Factor::Gain, |c| Some((c.gain * rate).log10()));
    let e = one_factor_points(results, Factor::ParameterError, |c| match c.parameters {
        ParameterError::Identified => None,
        ParameterError::Relative { error } => Some(100.0 * error),
    });
    let mut e_series = method_series(&e, &[Method::Observer]);
    if let Some((_, base)) = results.one_factor.iter().find(|(f, _)| f.is_none()) {
        let xs: Vec<f64> = e.iter().map(|(x, _)| *x).collect();
        for (m, label) in [
            (Method::Observer, "Dahl observer, identified"),
            (Method::FrictionFeedback, "friction feedback"),
        ] {
            let y = base.mean(m).unwrap_or(f64::NAN);
            e_series.push(Series {
                label: label.to_owned(),
                x: xs.clone(),
                y: vec![y; xs.len()],
                style: LineStyle::Dashed,
            });
        }
    }
    let f2 = &results.factor2;
    let f2_panels = factor2::FACTORS
        .iter()
        .map(|&f| Panel {
            title: format!("state feedback × {f}"),
            x_label: "actuator gain".to_owned(),
            y_label: "J (mean over seeds)".to_owned(),
            series: factor2::METHODS
                .iter()
                .map(|m| Series {
                    label: (*m).to_owned(),
                    x: factor2::ACTUATOR_GAINS.to_vec(),
                    y: factor2::ACTUATOR_GAINS
                        .iter()
                        .map(|&g| f2.mean(g, f, m).unwrap_or(f64::NAN))
                        .collect(),
                    style: if *m == "lab-dahl-observer" {
                        LineStyle::Dashed
                    } else {
                        LineStyle::Solid
                    },
                })
                .collect(),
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
                    method_series(&h, &all),
                )],
                columns: 1,
            },
        ),
        (
            "j-vs-gain",
            Figure {
                title: "study-observer: J against the observer gain".into(),
                panels: vec![panel(
                    "lab baseline, gain swept",
                    "log10 of the integral rate σ0 k of the observer's model (1/s)",
                    method_series(&k, &all),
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
        |s| match (s.mean, s.std) {
            (Some(mean), Some(std)) if s.diverged == 0 => format!("{mean:.3} ± {std:.3}"),
            (Some(mean), Some(std)) => format!("{mean:.3} ± {std:.3} ({} diverged)", s.diverged),
            _ => "diverged".to_owned(),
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
    let mut md = String::new();
    let _ = writeln!(md, "## study-observer: why did the observer fail on the rig?\n");
    let _ = writeln!(
        md,
        "Designed experiment on the virtual lab (`experiments::study`): one factor at a time around the lab baseline ({}), then the 2⁵ factorial of every factor at its baseline and its ideal level ({}); {} seeds per cell, {} s runs, position mode. Gap = J(Dahl observer) − J(friction feedback), paired by seed. The gain is the observer's integral rate σ̂0 k as a multiple of the lab's, κ_lab = {:.2} 1/s (lab k = {} × identified σ̂0 = {:.3}); each run uses k = κ/σ̂0 with its own model.\n",
        describe_cell(&d.baseline),
        describe_cell(&results.ideal),
        d.seeds,
        d.horizon,
        results.lab_integral_rate,
        crate::registry::LAB_OBSERVER_GAIN,
        results.lab_sigma0
    );
    let _ =
        writeln!(md, "### Conclusions (generated from the numbers)\n\n{}\n", conclusions(analysis));
    // Shares of the gap only mean something when there is a gap at the baseline.
    let has_gap = analysis.has_gap();
    let _ = writeln!(
        md,
        "### Effect of each factor on the gap (2⁵ factorial)\n\n| factor | main effect (J) | share of the gap: main effect | share: alone | pairs |\n| --- | --- | --- | --- | --- |"
    );
    for e in &analysis.effects {
        let p = |x: Option<f64>| {
            x.filter(|_| has_gap).map_or("-".to_owned(), |v| format!("{:.0} %", 100.0 * v))
        };
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} |",
            e.factor.name(),
            e.main_effect.map_or("-".to_owned(), |v| format!("{v:+.3}")),
            p(e.main_effect_share),
            p(e.alone_share),
            e.pairs
        );
    }
    if let Some(i) = analysis.largest_interaction {
        let _ = writeln!(
            md,
            "\nLargest two-factor interaction: {} × {}, {:+.3} (J).",
            i.a.name(),
            i.b.name(),
            i.effect
        );
    }
    let _ = writeln!(
        md,
        "\n### One factor at a time (J mean ± spread over seeds)\n\n| factor | cell | none | friction feedback | Dahl observer | gap |\n| --- | --- | --- | --- | --- | --- |"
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
            r.gap.map_or("-".to_owned(), |g| format!("{g:+.3}"))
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
        "| actuator gain | factor | {} |\n| --- | --- |{}",
        factor2::METHODS.join(" | "),
        " --- |".repeat(factor2::METHODS.len())
    );
    for &g in &factor2::ACTUATOR_GAINS {
        for &f in &factor2::FACTORS {
            let cells: Vec<String> = factor2::METHODS
                .iter()
                .map(|m| {
                    results
                        .factor2
                        .mean(g, f, m)
                        .map_or("diverged".to_owned(), |j| format!("{j:.3}"))
                })
                .collect();
            let _ = writeln!(md, "| {g} | {f} | {} |", cells.join(" | "));
        }
    }
    let _ = writeln!(md, "\n![factor2]({link_prefix}factor2.png)\n");
    let _ = writeln!(
        md,
        "Files: `study-cells.csv` (every cell, J per seed), `factor2.csv`, `study.json`.\n"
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
        factor2_csv(&results.factor2, results.design.seeds).as_bytes(),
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
