//! Running many scenarios and writing their outputs: CSV per scenario, `summary.json`,
//! figures (the thesis's figures 3–19 re-drawn from our runs, and the four LuGre golden
//! experiments), and `report.md` with the J tables beside the thesis (SPEC §7).
//!
//! # Determinism
//!
//! Every scenario is a deterministic function of its spec (the sensor noise is seeded), and
//! parallel runs (rayon) collect results in registry order, so every output file has the same
//! bytes on every run — except `summary.json`, whose `wall_time_s` fields are measured times.
//! Compare summaries with [`ScenarioSummary::deterministic`], which zeroes them; `report.md`
//! contains no wall times.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use rayon::prelude::*;

use crate::error::{ExperimentError, Result};
use crate::output::{TimeSeries, ensure_dir, write_atomic};
use crate::plot::{Figure, LineStyle, Panel, Series};
use crate::result::{ScenarioResult, ScenarioSummary, Status, Summary};
use crate::spec::ScenarioSpec;

/// The workspace root: the parent of this crate's manifest folder.
pub fn workspace_root() -> PathBuf {
    let manifest = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    manifest.parent().map_or(manifest.clone(), Path::to_path_buf)
}

/// The default output folder of `cargo xtask run-all`: `target/run-all` in the workspace.
pub fn run_all_dir() -> PathBuf {
    workspace_root().join("target").join("run-all")
}

/// Runs `specs`, in parallel with rayon when `parallel`; results are in the order of `specs`
/// either way, and identical (the runs share nothing).
///
/// # Errors
/// The first scenario error, in `specs` order.
pub fn run_specs(specs: &[ScenarioSpec], parallel: bool) -> Result<Vec<ScenarioResult>> {
    run_specs_with_progress(specs, parallel, &|| {})
}

/// As [`run_specs`], calling `tick` after each scenario (for a progress bar).
///
/// # Errors
/// As [`run_specs`].
pub fn run_specs_with_progress(
    specs: &[ScenarioSpec],
    parallel: bool,
    tick: &(dyn Fn() + Sync),
) -> Result<Vec<ScenarioResult>> {
    let one = |s: &ScenarioSpec| {
        let r = crate::scenario::run(s);
        tick();
        r
    };
    if parallel { specs.par_iter().map(one).collect() } else { specs.iter().map(one).collect() }
}

fn col(ts: &TimeSeries, name: &str) -> Vec<f64> {
    ts.column(name).map(<[f64]>::to_vec).unwrap_or_default()
}

/// The time-response panel of one run: position mode shows the arm angle (solid) and the
/// pendulum angle (dashed), velocity mode the arm speed (solid) and its reference (dashed),
/// as the thesis's figures do.
pub fn response_panel(result: &ScenarioResult, title: &str) -> Panel {
    let ts = &result.trace;
    let t = col(ts, "t");
    let velocity = result.summary.id.ends_with("-vel");
    let (a, b, la, lb, y) = if velocity {
        (col(ts, "phi_dot"), col(ts, "reference"), "arm speed", "reference", "rad/s")
    } else {
        (col(ts, "phi"), col(ts, "theta"), "arm angle", "pendulum angle", "rad")
    };
    Panel {
        title: title.to_owned(),
        x_label: "t (s)".into(),
        y_label: y.into(),
        series: vec![
            Series { label: la.into(), x: t.clone(), y: a, style: LineStyle::Solid },
            Series { label: lb.into(), x: t, y: b, style: LineStyle::Dashed },
        ],
    }
}

fn friction_panel(ts: &TimeSeries, title: &str, columns: &[(&str, &str, LineStyle)]) -> Panel {
    let t = col(ts, "t");
    Panel {
        title: title.to_owned(),
        x_label: "t (s)".into(),
        y_label: "N·m".into(),
        series: columns
            .iter()
            .map(|(c, label, style)| Series {
                label: (*label).into(),
                x: t.clone(),
                y: col(ts, c),
                style: *style,
            })
            .collect(),
    }
}

/// A thesis figure: number, caption, and how to draw it from the results.
struct ThesisFigure {
    number: u32,
    caption: &'static str,
    stem: &'static str,
    kind: FigureKind,
}

enum FigureKind {
    /// Responses of `<stem>-pos` (left) and `<stem>-vel` (right).
    Responses,
    /// Plant friction of `<stem>-pos` and `<stem>-vel`.
    PlantFriction,
    /// The §4.1 friction estimate of `<stem>-pos` and `<stem>-vel`.
    EstimatedFriction,
    /// Observer output and estimated friction of `<stem>-pos`: a run with compensation
    /// inactive and the observer alongside (left), the evaluation run (right).
    ObserverVersusEstimate,
}

const THESIS_FIGURES: [ThesisFigure; 16] = [
    ThesisFigure {
        number: 3,
        caption: "Simulation without friction",
        stem: "sim-nofric",
        kind: FigureKind::Responses,
    },
    ThesisFigure {
        number: 4,
        caption: "Simulation with static friction",
        stem: "sim-static",
        kind: FigureKind::Responses,
    },
    ThesisFigure {
        number: 5,
        caption: "Static friction during the limit cycles",
        stem: "sim-static",
        kind: FigureKind::PlantFriction,
    },
    ThesisFigure {
        number: 6,
        caption: "Static friction compensated with the RLS-identified map",
        stem: "sim-static-rls",
        kind: FigureKind::Responses,
    },
    ThesisFigure {
        number: 7,
        caption: "Simulation with Dahl friction",
        stem: "sim-dahl",
        kind: FigureKind::Responses,
    },
    ThesisFigure {
        number: 8,
        caption: "Dahl friction during the limit cycles",
        stem: "sim-dahl",
        kind: FigureKind::PlantFriction,
    },
    ThesisFigure {
        number: 10,
        caption: "Dahl friction with observer compensation",
        stem: "sim-dahl-observer",
        kind: FigureKind::Responses,
    },
    ThesisFigure {
        number: 11,
        caption: "Dahl friction with PI compensation",
        stem: "sim-dahl-pi",
        kind: FigureKind::Responses,
    },
    ThesisFigure {
        number: 12,
        caption: "Dahl friction with friction feedback",
        stem: "sim-dahl-ffb",
        kind: FigureKind::Responses,
    },
    ThesisFigure {
        number: 13,
        caption: "Virtual lab without friction compensation",
        stem: "lab-none",
        kind: FigureKind::Responses,
    },
    ThesisFigure {
        number: 14,
        caption: "Estimated friction in the virtual lab",
        stem: "lab-none",
        kind: FigureKind::EstimatedFriction,
    },
    ThesisFigure {
        number: 15,
        caption: "Virtual lab with static friction compensation",
        stem: "lab-static",
        kind: FigureKind::Responses,
    },
    ThesisFigure {
        number: 16,
        caption: "Virtual lab with PI control",
        stem: "lab-pi",
        kind: FigureKind::Responses,
    },
    ThesisFigure {
        number: 17,
        caption: "Virtual lab with friction feedback",
        stem: "lab-ffb",
        kind: FigureKind::Responses,
    },
    ThesisFigure {
        number: 18,
        caption: "Virtual lab with Dahl observer compensation",
        stem: "lab-dahl-observer",
        kind: FigureKind::Responses,
    },
    ThesisFigure {
        number: 19,
        caption: "Dahl observer output and estimated friction, position mode",
        stem: "lab-dahl-observer",
        kind: FigureKind::ObserverVersusEstimate,
    },
];

fn find<'a>(results: &'a [ScenarioResult], id: &str) -> Option<&'a ScenarioResult> {
    results.iter().find(|r| r.summary.id == id)
}

fn thesis_figure(f: &ThesisFigure, results: &[ScenarioResult]) -> Option<Figure> {
    let pos = find(results, &format!("{}-pos", f.stem))?;
    let vel = find(results, &format!("{}-vel", f.stem))?;
    let panels = match f.kind {
        FigureKind::Responses => vec![
            response_panel(pos, &format!("{}: φ_ref = 0", pos.summary.id)),
            response_panel(vel, &format!("{}: φ̇_ref = sin(−πt/10)", vel.summary.id)),
        ],
        FigureKind::PlantFriction => vec![
            friction_panel(
                &pos.trace,
                &pos.summary.id,
                &[("friction", "plant friction", LineStyle::Solid)],
            ),
            friction_panel(
                &vel.trace,
                &vel.summary.id,
                &[("friction", "plant friction", LineStyle::Solid)],
            ),
        ],
        FigureKind::EstimatedFriction => vec![
            friction_panel(
                &pos.trace,
                &pos.summary.id,
                &[
                    ("friction_estimate", "estimated", LineStyle::Solid),
                    ("friction", "true", LineStyle::Dashed),
                ],
            ),
            friction_panel(
                &vel.trace,
                &vel.summary.id,
                &[
                    ("friction_estimate", "estimated", LineStyle::Solid),
                    ("friction", "true", LineStyle::Dashed),
                ],
            ),
        ],
        FigureKind::ObserverVersusEstimate => {
            // A third run: compensation off, the observer (identified parameters) alongside.
            let spec = crate::registry::find(&pos.summary.id).ok()?;
            let passive = crate::scenario::run_passive_observer(&spec).ok()?.trace;
            vec![
                friction_panel(
                    &passive,
                    "compensation inactive",
                    &[
                        ("observer_estimate", "observer", LineStyle::Solid),
                        ("friction_estimate", "estimated friction", LineStyle::Dashed),
                    ],
                ),
                friction_panel(
                    &pos.trace,
                    "compensation active",
                    &[
                        ("observer_estimate", "observer", LineStyle::Solid),
                        ("friction_estimate", "estimated friction", LineStyle::Dashed),
                    ],
                ),
            ]
        }
    };
    Some(Figure { title: format!("Figure {}: {}", f.number, f.caption), panels, columns: 2 })
}

/// Writes the CSVs, `summary.json` and (if `figures`) one response figure per scenario.
///
/// # Errors
/// I/O or plotting errors.
pub fn write_results(dir: &Path, results: &[ScenarioResult], figures: bool) -> Result<()> {
    ensure_dir(dir)?;
    for r in results {
        r.trace.write_csv(&dir.join(format!("{}.csv", r.summary.id)))?;
        if let Some(t) = &r.identification_trace {
            t.write_csv(&dir.join(format!("{}-identification.csv", r.summary.id)))?;
        }
        if figures {
            let fig = Figure {
                title: format!("{}: J = {}", r.summary.id, format_j(&r.summary)),
                panels: vec![
                    response_panel(r, "response"),
                    friction_panel(
                        &r.trace,
                        "friction",
                        &[
                            ("friction", "plant", LineStyle::Solid),
                            ("friction_estimate", "estimate (§4.1)", LineStyle::Dashed),
                        ],
                    ),
                ],
                columns: 2,
            };
            fig.write(dir, &r.summary.id)?;
        }
    }
    let summary = Summary { scenarios: results.iter().map(|r| r.summary.clone()).collect() };
    write_atomic(&dir.join("summary.json"), summary.to_json()?.as_bytes())
}

fn format_j(s: &ScenarioSummary) -> String {
    match (s.status, s.j) {
        (Status::Ok, Some(j)) => format!("{j:.4}"),
        _ => format!("diverged at {:.3} s", s.diverged_at.unwrap_or(f64::NAN)),
    }
}

/// Writes the LuGre golden experiments of SPEC §2.1 (CSV and figures) into `dir`; returns
/// the report section.
///
/// # Errors
/// I/O or plotting errors.
pub fn write_golden(dir: &Path) -> Result<String> {
    use friction_models::golden;
    let mut md = String::new();
    let err = |e: ExperimentError| e;
    // 1. Presliding.
    let p = golden::presliding();
    let mut ts = TimeSeries::new(
        &["t", "applied_force", "friction_force", "displacement", "velocity"],
        p.time.len(),
    );
    for i in 0..p.time.len() {
        ts.push(&[
            p.time[i],
            p.applied_force[i],
            p.friction_force[i],
            p.displacement[i],
            p.velocity[i],
        ])?;
    }
    ts.write_csv(&dir.join("golden-presliding.csv"))?;
    let micro: Vec<f64> = p.displacement.iter().map(|x| x * 1e6).collect();
    Figure {
        title: "LuGre golden 1: presliding displacement".into(),
        columns: 2,
        panels: vec![
            Panel {
                title: "force vs displacement".into(),
                x_label: "displacement (µm)".into(),
                y_label: "applied force (N)".into(),
                series: vec![Series {
                    label: String::new(),
                    x: micro.clone(),
                    y: p.applied_force.clone(),
                    style: LineStyle::Solid,
                }],
            },
            Panel {
                title: "displacement vs time".into(),
                x_label: "t (s)".into(),
                y_label: "µm".into(),
                series: vec![Series {
                    label: String::new(),
                    x: p.time.clone(),
                    y: micro,
                    style: LineStyle::Solid,
                }],
            },
        ],
    }
    .write(dir, "golden-presliding")
    .map_err(err)?;
    let max_disp = p.displacement.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let _ = writeln!(
        md,
        "- Presliding: force ramped to 1.425 N and back; peak displacement {:.3} µm (no gross sliding). ![](golden-presliding.png)",
        max_disp * 1e6
    );
    // 2. Frictional lag.
    let loops = golden::frictional_lag(&[1.0, 10.0, 25.0])?;
    let mut series = Vec::new();
    for l in &loops {
        let mut ts = TimeSeries::new(&["t", "velocity", "friction"], l.time.len());
        for i in 0..l.time.len() {
            ts.push(&[l.time[i], l.velocity[i], l.friction[i]])?;
        }
        ts.write_csv(&dir.join(format!("golden-lag-omega{}.csv", l.omega)))?;
        series.push(Series {
            label: format!("ω = {} rad/s", l.omega),
            x: l.velocity.iter().map(|v| v * 1e3).collect(),
            y: l.friction.clone(),
            style: LineStyle::Solid,
        });
    }
    Figure {
        title: "LuGre golden 2: frictional lag".into(),
        columns: 1,
        panels: vec![Panel {
            title: "friction vs velocity".into(),
            x_label: "velocity (mm/s)".into(),
            y_label: "friction (N)".into(),
            series,
        }],
    }
    .write(dir, "golden-lag")?;
    let areas: Vec<String> =
        loops.iter().map(|l| format!("ω = {}: {:.3e}", l.omega, l.loop_area)).collect();
    let _ = writeln!(
        md,
        "- Frictional lag: loop areas (N·m/s) {}. ![](golden-lag.png)",
        areas.join(", ")
    );
    // 3. Break-away.
    let rates = [0.5, 1.0, 2.0, 5.0, 10.0, 20.0];
    let runs = golden::breakaway(&rates);
    let mut ts = TimeSeries::new(&["rate", "breakaway_force"], runs.len());
    for b in &runs {
        ts.push(&[b.rate, b.breakaway_force.unwrap_or(f64::NAN)])?;
    }
    ts.write_csv(&dir.join("golden-breakaway.csv"))?;
    let pts: Vec<(f64, f64)> =
        runs.iter().filter_map(|b| b.breakaway_force.map(|f| (b.rate.log10(), f))).collect();
    Figure {
        title: "LuGre golden 3: break-away force vs force rate".into(),
        columns: 1,
        panels: vec![Panel {
            title: "break-away force".into(),
            x_label: "log10 rate (N/s)".into(),
            y_label: "N".into(),
            series: vec![Series {
                label: String::new(),
                x: pts.iter().map(|p| p.0).collect(),
                y: pts.iter().map(|p| p.1).collect(),
                style: LineStyle::Solid,
            }],
        }],
    }
    .write(dir, "golden-breakaway")?;
    let list: Vec<String> = runs
        .iter()
        .map(|b| {
            format!(
                "{} N/s → {}",
                b.rate,
                b.breakaway_force.map_or("-".into(), |f| format!("{f:.4} N"))
            )
        })
        .collect();
    let _ = writeln!(md, "- Break-away force: {}. ![](golden-breakaway.png)", list.join(", "));
    // 4. Stick-slip.
    let s = golden::stick_slip();
    let mut ts =
        TimeSeries::new(&["t", "position", "velocity", "friction", "spring_force"], s.time.len());
    for i in 0..s.time.len() {
        ts.push(&[s.time[i], s.position[i], s.velocity[i], s.friction[i], s.spring_force[i]])?;
    }
    ts.write_csv(&dir.join("golden-stick-slip.csv"))?;
    Figure {
        title: "LuGre golden 4: stick-slip".into(),
        columns: 2,
        panels: vec![
            Panel {
                title: "velocity".into(),
                x_label: "t (s)".into(),
                y_label: "m/s".into(),
                series: vec![Series {
                    label: String::new(),
                    x: s.time.clone(),
                    y: s.velocity.clone(),
                    style: LineStyle::Solid,
                }],
            },
            Panel {
                title: "forces".into(),
                x_label: "t (s)".into(),
                y_label: "N".into(),
                series: vec![
                    Series {
                        label: "friction".into(),
                        x: s.time.clone(),
                        y: s.friction.clone(),
                        style: LineStyle::Solid,
                    },
                    Series {
                        label: "spring".into(),
                        x: s.time.clone(),
                        y: s.spring_force.clone(),
                        style: LineStyle::Dashed,
                    },
                ],
            },
        ],
    }
    .write(dir, "golden-stick-slip")?;
    let _ = writeln!(
        md,
        "- Stick-slip: period {}. ![](golden-stick-slip.png)",
        s.period.map_or("not detected".into(), |p| format!("{p:.3} s"))
    );
    Ok(md)
}

fn thesis_lab_j(stem: &str) -> Option<f64> {
    crate::lab::THESIS_J.iter().find(|(s, _)| *s == stem).map(|(_, j)| *j)
}

/// The Markdown report: J tables beside the thesis, figures, golden experiments.
pub fn report_markdown(
    results: &[ScenarioResult],
    figures: &[(u32, String, String)],
    golden: &str,
) -> String {
    let mut md = String::new();
    let _ = writeln!(md, "# Friction compensation on the Furuta pendulum: reproduction report\n");
    let _ = writeln!(
        md,
        "Generated by `cargo xtask run-all`. J is the penalty of SPEC §6 over 20 s (evaluation run).\n"
    );
    let _ = writeln!(
        md,
        "## Simulation (SPEC §5.1)\n\nThe thesis prints no J for its simulations, so there is nothing to set beside these.\n"
    );
    let _ = writeln!(
        md,
        "| scenario | J (pos) | J (vel) | identified (pos) |\n| --- | --- | --- | --- |"
    );
    let stems: Vec<String> = results
        .iter()
        .filter_map(|r| r.summary.id.strip_suffix("-pos").map(str::to_owned))
        .collect();
    for stem in stems.iter().filter(|s| s.starts_with("sim-")) {
        row(&mut md, results, stem, &TableKind::Simulation);
    }
    let _ = writeln!(
        md,
        "\n## Virtual lab (SPEC §5.2)\n\nThe lab is calibrated on `lab-none-pos` only (see `experiments::lab`).\n"
    );
    let _ = writeln!(
        md,
        "| scenario | thesis J (pos) | J (pos) | J (vel) | identified (pos) |\n| --- | --- | --- | --- | --- |"
    );
    for stem in stems.iter().filter(|s| s.starts_with("lab-")) {
        row(&mut md, results, stem, &TableKind::Lab(thesis_lab_j(stem)));
    }
    let others: Vec<&ScenarioResult> = results
        .iter()
        .filter(|r| !r.summary.id.ends_with("-pos") && !r.summary.id.ends_with("-vel"))
        .collect();
    if !others.is_empty() {
        let _ = writeln!(md, "\n## Other scenarios\n\n| scenario | J |\n| --- | --- |");
        for r in others {
            let _ = writeln!(md, "| {} | {} |", r.summary.id, format_j(&r.summary));
        }
    }
    let _ = writeln!(md, "\n## Figures of the thesis, re-drawn from our runs\n");
    let _ = writeln!(
        md,
        "Figure 9 of the thesis is its Simulink block diagram, not data. Our loop, per sample k (see `experiments::sim`):\n"
    );
    let _ = writeln!(
        md,
        "```text\n  x(t_k) --> [sensors] --y_k--> [state feedback -L] --v_k--+--> [compensator] --u_k--> [actuator] --> [Furuta + friction] --> x(t_k+1)\n                 |                                      |          ^   ^\n                 +--> [friction estimator §4.1] --F̂_k----+----------+   |\n                 +--> [friction observer]        --F̂obs-----------------+\n```\n"
    );
    for (number, caption, file) in figures {
        let _ = writeln!(md, "### Figure {number}: {caption}\n\n![Figure {number}]({file})\n");
    }
    let _ = writeln!(md, "## LuGre golden experiments (SPEC §2.1)\n\n{golden}");
    md
}

/// Which J table a row belongs to.
enum TableKind {
    /// Simulation: no thesis column.
    Simulation,
    /// Lab: the thesis's J (position) if it reports one.
    Lab(Option<f64>),
}

fn row(md: &mut String, results: &[ScenarioResult], stem: &str, table: &TableKind) {
    let pos = find(results, &format!("{stem}-pos"));
    let vel = find(results, &format!("{stem}-vel"));
    let j = |r: Option<&ScenarioResult>| r.map_or("-".to_owned(), |r| format_j(&r.summary));
    let ident = pos
        .map(|r| {
            r.summary
                .identified
                .iter()
                .map(|(k, v)| format!("{k} = {v:.4}"))
                .collect::<Vec<_>>()
                .join(", ")
        })
        .unwrap_or_default();
    match table {
        TableKind::Simulation => {
            let _ = writeln!(md, "| {stem} | {} | {} | {ident} |", j(pos), j(vel));
        }
        TableKind::Lab(t) => {
            let t = t.map_or("-".to_owned(), |t| format!("{t:.3}"));
            let _ = writeln!(md, "| {stem} | {t} | {} | {} | {ident} |", j(pos), j(vel));
        }
    }
}

/// `cargo xtask run-all`: every registered scenario (in parallel unless `serial`), with a
/// progress bar, into `dir`: CSVs, `summary.json`, figures 3–19, golden figures, `report.md`;
/// then the `study-observer` study ([`crate::study`]) into `dir/study-observer/`, whose
/// section is appended to `report.md`.
///
/// # Errors
/// Scenario, I/O or plotting errors.
pub fn run_all(dir: &Path, serial: bool, progress: bool) -> Result<Vec<ScenarioResult>> {
    let specs = crate::registry::all();
    let bar = if progress {
        indicatif::ProgressBar::new(specs.len() as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} scenarios {elapsed}")
    {
        bar.set_style(style);
    }
    let results = run_specs_with_progress(&specs, !serial, &|| bar.inc(1))?;
    bar.finish_and_clear();
    write_results(dir, &results, false)?;
    let mut figures = Vec::new();
    for f in &THESIS_FIGURES {
        if let Some(fig) = thesis_figure(f, &results) {
            let stem = format!("fig{:02}", f.number);
            fig.write(dir, &stem)?;
            figures.push((f.number, f.caption.to_owned(), format!("{stem}.png")));
        }
    }
    let golden = write_golden(dir)?;
    // Issue 8: the observer study, in its own folder; its section closes the report.
    let (_, study) = crate::study::output::run_and_write(
        &dir.join("study-observer"),
        &crate::study::StudyDesign::full(),
        !serial,
        progress,
        "study-observer/",
    )?;
    let mut md = report_markdown(&results, &figures, &golden);
    md.push('\n');
    md.push_str(&study);
    write_atomic(&dir.join("report.md"), md.as_bytes())?;
    Ok(results)
}
