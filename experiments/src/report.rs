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

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::error::{ExperimentError, Result};
use crate::output::{TimeSeries, ensure_dir, write_atomic};
use crate::plot::{Figure, LineStyle, Panel, Series};
use crate::result::{ScenarioResult, ScenarioSummary, Status, Summary};
use crate::spec::CompensatorSpec;

/// The workspace root: the parent of this crate's manifest folder.
pub fn workspace_root() -> PathBuf {
    let manifest = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    manifest.parent().map_or(manifest.clone(), Path::to_path_buf)
}

/// The default output folder of `cargo xtask run-all`: `target/run-all` in the workspace.
pub fn run_all_dir() -> PathBuf {
    workspace_root().join("target").join("run-all")
}

pub use crate::runs::{run_specs, run_specs_with_progress};

fn col(ts: &TimeSeries, name: &str) -> Vec<f64> {
    ts.column(name).map(<[f64]>::to_vec).unwrap_or_default()
}

/// The time-response panel of one run: position mode shows the arm angle (solid) and the
/// pendulum angle (dashed), velocity mode the arm speed (solid) and its reference (dashed),
/// as the thesis's figures do.
pub fn response_panel(result: &ScenarioResult, title: &str) -> Panel {
    let ts = &result.trace;
    let t = col(ts, "t");
    let velocity = result.summary.mode == crate::result::ModeKind::Velocity;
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

/// ` — diverged at t s (run stopped)` for a run the divergence rule stopped, else empty: a
/// figure of a diverged run says so instead of ending without a word.
fn diverged_note(r: &ScenarioResult) -> String {
    match (r.summary.status, r.summary.diverged_at) {
        (Status::Ok, _) => String::new(),
        (_, Some(t)) => format!(" — diverged at {t:.2} s (run stopped)"),
        _ => " — diverged (run stopped)".to_owned(),
    }
}

/// The §4.1 estimate against the true friction on one axis in one unit: the estimate is
/// computed from the commanded torque, so it is in commanded-torque units; the plant's
/// friction acts on the delivered torque (the actuator gain times the command), so it is
/// drawn divided by the scenario's actuator gain.
fn commanded_units_panel(r: &ScenarioResult) -> Panel {
    let gain = crate::registry::find(&r.summary.id).map_or(1.0, |s| s.actuator.gain);
    let ts = &r.trace;
    let t = col(ts, "t");
    let truth: Vec<f64> = col(ts, "friction").iter().map(|f| f / gain).collect();
    Panel {
        title: format!("{}{}", r.summary.id, diverged_note(r)),
        x_label: "t (s)".into(),
        y_label: "N·m of commanded torque".into(),
        series: vec![
            Series {
                label: "estimated (§4.1, from the command)".into(),
                x: t.clone(),
                y: col(ts, "friction_estimate"),
                style: LineStyle::Solid,
            },
            Series {
                label: format!("true friction / actuator gain {gain:.3}"),
                x: t,
                y: truth,
                style: LineStyle::Dashed,
            },
        ],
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
            response_panel(pos, &format!("{}: φ_ref = 0{}", pos.summary.id, diverged_note(pos))),
            response_panel(
                vel,
                &format!("{}: φ̇_ref = sin(−πt/10){}", vel.summary.id, diverged_note(vel)),
            ),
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
        FigureKind::EstimatedFriction => {
            vec![commanded_units_panel(pos), commanded_units_panel(vel)]
        }
        FigureKind::ObserverVersusEstimate => {
            // A third run: compensation off, the observer (identified parameters) alongside.
            let spec = crate::registry::find(&pos.summary.id).ok()?;
            let (_, passive) = crate::scenario::run_passive_observer(&spec).ok()?;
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

/// Writes the CSVs (those not streamed already), `summary.json` and (if `figures`) one
/// response figure per scenario that ran.
///
/// # Errors
/// I/O or plotting errors.
pub fn write_results(dir: &Path, results: &[ScenarioResult], figures: bool) -> Result<()> {
    ensure_dir(dir)?;
    crate::spec::check_ids(results.iter().map(|r| r.summary.id.as_str()))?;
    for r in results {
        // Streamed traces are in their files already; the series here are thinned copies.
        if r.files.trace.is_none() && !r.is_failed() {
            r.trace.write_csv(&dir.join(format!("{}.csv", r.summary.id)))?;
        }
        if let (Some(t), None) = (&r.identification_trace, &r.files.identification) {
            t.write_csv(&dir.join(format!("{}-identification.csv", r.summary.id)))?;
        }
        if figures && !r.is_failed() {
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
    format_j_to(s, 4)
}

fn format_j_to(s: &ScenarioSummary, digits: usize) -> String {
    match (s.status, s.j) {
        (Status::Ok, Some(j)) => format!("{j:.digits$}"),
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
    let max_speed = p.velocity.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let c = golden::PreslidingConfig::default();
    let _ = writeln!(
        md,
        "- Presliding: a unit mass at rest with the 1995 paper's LuGre friction; the applied \
         force follows the piecewise-linear profile 0 → {p} N → −{p} N → {p} N → 0, each ramp \
         between 0 and ±{p} N taking {r} s ({total} s in all, below fs = 1.5 N throughout), \
         integrated with steps of {step:e} s. Peak displacement {:.3} µm and peak speed \
         {:.2e} m/s: a spring-like hysteresis loop, no gross sliding. ![](golden-presliding.png)",
        max_disp * 1e6,
        max_speed,
        p = c.peak_force,
        r = c.ramp_time,
        total = 6.0 * c.ramp_time,
        step = c.step,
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

/// The lab's five methods over noise seeds (the calibrated member on the calibration's
/// report seeds, its observer gain `k`), beside the thesis: mean ± s.e., deviation, and the
/// sentences of [`comparison_sentences`] on the means, then the §7 procedure `checks`.
pub fn lab_seeds_markdown(
    rep: &crate::calibration::Report,
    checks: &[crate::calibration::ProcedureCheck],
    k: f64,
    seeds: usize,
) -> String {
    let mut md = String::new();
    let _ = writeln!(
        md,
        "**Over {seeds} noise seeds** (the calibration's report seeds, none of which it was chosen on; observer gain k = {k}, tuned by the calibration):\n\n{}",
        crate::calibration::j_table(&rep.j).trim_end()
    );
    let means: Vec<(&str, f64, f64)> =
        rep.j.iter().map(|m| (m.method.as_str(), m.thesis, m.mean)).collect();
    let _ = writeln!(md);
    for sentence in comparison_sentences(&means) {
        let _ = writeln!(md, "- Mean over the seeds: {sentence}");
    }
    let spread: Vec<String> = rep
        .j
        .iter()
        .filter(|m| m.mean.is_finite() && m.se.is_finite() && m.mean != 0.0)
        .map(|m| {
            #[allow(clippy::cast_precision_loss)] // A seed count.
            let sd = m.se * (seeds as f64).sqrt();
            format!("{} {:.0} %", m.method, 100.0 * sd / m.mean)
        })
        .collect();
    if !spread.is_empty() {
        let _ = writeln!(
            md,
            "- Spread of a single run: the standard deviation of one run's J between these seeds (s.e. × √{seeds}), relative to the mean: {}.",
            spread.join(", ")
        );
    }
    let missed: Vec<&str> = rep.evidence.iter().filter(|i| !i.met).map(|i| i.id.as_str()).collect();
    let _ = writeln!(
        md,
        "- §7 evidence items missed on these seeds: {} (the experiments README lists every item with its margin).",
        if missed.is_empty() { "none".to_owned() } else { missed.join(", ") }
    );
    for c in checks {
        let in_cost = rep.evidence.iter().any(|i| i.id == c.id && i.in_cost);
        let _ = writeln!(
            md,
            "- §7 check `{}` ({} the calibration's cost): {}: expected: {}; fell: {}; {}.",
            c.id,
            if in_cost { "also in" } else { "not in" },
            c.observation,
            crate::calibration::expectation_words(c.expectation),
            c.fell_text(),
            if c.met() { "met" } else { "missed" }
        );
    }
    md
}

/// The held-out predictions beside the fitted `J` (issue 25): every `J` of the table of means
/// was in the calibration's cost, so its agreement with the thesis is a fit; the held-out
/// column is the `J` of a member calibrated without that one number, a prediction.
pub fn held_out_markdown(
    rep: &crate::calibration::Report,
    held: &[crate::calibration::HeldOut],
) -> String {
    let mut md = String::from(
        "**Fitted and held-out** (the table above and the deviations below it are fit residuals: each J was in the calibration's cost; a held-out prediction is the J of the member calibrated without that number, on the report seeds):\n\n| method | thesis J | fitted J ± s.e. | deviation | held-out prediction ± s.e. | deviation |\n| --- | --- | --- | --- | --- | --- |\n",
    );
    for h in held {
        let fit = rep.j.iter().find(|m| m.method == h.method);
        let (f, fd) = fit.map_or(("-".to_owned(), "-".to_owned()), |m| {
            (
                format!("{:.3} ± {:.3}", m.mean, m.se),
                format!("{:+.1} %", 100.0 * (m.mean - m.thesis) / m.thesis),
            )
        });
        let _ = writeln!(
            md,
            "| {} | {} | {f} | {fd} | {:.3} ± {:.3} | {:+.1} % |",
            h.method, h.thesis, h.predicted, h.se, h.error_pct
        );
    }
    md
}

/// The flag on the static map's identified levels (issue 25): a Coulomb or viscous level
/// below 0 is not friction. The thesis's procedure fits them unconstrained by RLS, and the
/// lab keeps that procedure and its numbers; the report says which levels are negative and
/// why instead of constraining the fit (which would change the method the thesis ran).
pub fn static_map_flag(identified: &BTreeMap<String, f64>, scenario: &str) -> Option<String> {
    let negative: Vec<String> = identified
        .iter()
        .filter(|(k, v)| (k.starts_with("coulomb") || k.starts_with("viscous")) && **v < 0.0)
        .map(|(k, v)| format!("{k} = {v:.4}"))
        .collect();
    (!negative.is_empty()).then(|| {
        format!(
            "**Flag: non-physical static map.** `{scenario}` identified {} (negative Coulomb or viscous levels are not friction): on the lab the per-direction RLS fit absorbs the rig's constant torque and cogging, which a friction map cannot represent. The thesis's unconstrained procedure and its numbers are kept (constraining the fit would change the method being reproduced); read the static map's J as that of this fit, not of a friction model.",
            negative.join(", ")
        )
    })
}

/// The thesis's §6.3.3 observation, that friction feedback without the saturation and the
/// filter makes the simulated loop unstable, against our run of it: `raw` is `J` of
/// `sim-dahl-ffb-pos` with neither (`None`: it diverged), `with` the registered scenario's.
pub fn raw_ffb_sentence(raw: Option<f64>, with: Option<f64>) -> String {
    let w = with.map_or("diverged".to_owned(), |j| format!("J = {j:.3}"));
    match raw {
        None => format!(
            "Thesis §6.3.3: friction feedback without saturation and filter destabilises the simulated loop. Reproduced: `sim-dahl-ffb-pos` with neither diverges (with them: {w})."
        ),
        Some(j) => format!(
            "Thesis §6.3.3: friction feedback without saturation and filter destabilises the simulated loop. Not reproduced: `sim-dahl-ffb-pos` with neither (a 1 ns low-pass and a 10⁹ N·m limit, which act on nothing) stays stable in our simulation, J = {j:.3} (with them: {w}); the instability the thesis saw needs something our model of its simulation lacks."
        ),
    }
}

/// Runs `sim-dahl-ffb-pos` without saturation and filter for [`raw_ffb_sentence`].
///
/// # Errors
/// An unregistered scenario or a scenario error.
pub fn raw_ffb_run() -> Result<Option<f64>> {
    let mut spec = crate::registry::find("sim-dahl-ffb-pos")?;
    "sim-dahl-ffb-raw-pos".clone_into(&mut spec.id);
    spec.compensator =
        // The compensator needs a positive time constant and a finite limit: 1 ns and 10⁹ N·m
        // act on nothing (the filter passes every sample through, the limit is never met).
        CompensatorSpec::FrictionFeedback { time_constant: 1e-9, saturation: 1e9 };
    Ok(crate::scenario::run(&spec)?.summary.j)
}

/// The Markdown report: J tables beside the thesis, figures, golden experiments;
/// `lab_seeds` ([`lab_seeds_markdown`]) follows the single-seed lab table, `simulation_notes`
/// ([`raw_ffb_sentence`]) the simulation table.
pub fn report_markdown(
    results: &[ScenarioResult],
    figures: &[(u32, String, String)],
    golden: &str,
    lab_seeds: &str,
    simulation_notes: &str,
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
        "`J = J_state + J_control` (SPEC §6): the state part `(1/T) Σ h xᵀQx` and the control part `(1/T) Σ h R u²`. Where the control part dominates, a compensator that supplies the friction torque pays for it in `R u²` whatever it does to the state: this is why the perfect-knowledge oracle can lose to PI on `J` while holding the state closer.\n"
    );
    let _ = writeln!(
        md,
        "| scenario | J (pos) | J_state / J_control (pos) | J (vel) | J_state / J_control (vel) | identified (pos) |\n| --- | --- | --- | --- | --- | --- |"
    );
    let stems: Vec<String> = results
        .iter()
        .filter_map(|r| r.summary.id.strip_suffix("-pos").map(str::to_owned))
        .collect();
    for stem in stems.iter().filter(|s| s.starts_with("sim-")) {
        row(&mut md, results, stem, &TableKind::Simulation);
    }
    if !simulation_notes.is_empty() {
        let _ = writeln!(md, "\n{simulation_notes}");
    }
    let _ = writeln!(
        md,
        "\n## Virtual lab (SPEC §5.2)\n\nThe `lab-*` scenarios run the member of the lab's family of rig models calibrated against the thesis's §7 evidence (`experiments::lab`, `cargo xtask calibrate-lab`, stored in `experiments/data/lab-calibration.json`). It meets only part of that evidence: the sentences below the table say where it misses.\n"
    );
    let _ = writeln!(md, "{}", lab_assumptions());
    let _ = writeln!(
        md,
        "Single runs (noise seed {}), J to two decimals: one run of this stick-slip loop under quantised, noisy sensors is one draw, and its J moves with rounding-level changes of the numerics; the spread between noise seeds is stated under the table of means below, and only means over seeds are compared.\n",
        crate::lab::SEED
    );
    let _ = writeln!(
        md,
        "| scenario | thesis J (pos) | J (pos) | deviation (pos) | J_state / J_control (pos) | J (vel) | identified (pos) |\n| --- | --- | --- | --- | --- | --- | --- |"
    );
    for stem in stems.iter().filter(|s| s.starts_with("lab-")) {
        row(&mut md, results, stem, &TableKind::Lab(thesis_lab_j(stem)));
    }
    let _ = writeln!(md);
    for sentence in lab_comparison(results) {
        let _ = writeln!(md, "- {sentence}");
    }
    let _ = writeln!(md, "\n{lab_seeds}");
    let _ = writeln!(
        md,
        "\nThe lab's identified friction (figure 14, the `identified` column) is in units of the *commanded* torque: the §4.1 estimator and the RLS fit see the command `u`, not the torque the motor delivers (`{} u`, the actuator gain the estimator cannot know), so identified levels are the plant's divided by that gain.",
        crate::registry::find("lab-none-pos")
            .map_or(crate::lab::ACTUATOR_GAIN, |s| s.actuator.gain)
    );
    if let Some(flag) = find(results, "lab-static-pos")
        .and_then(|r| static_map_flag(&r.summary.identified, &r.summary.id))
    {
        let _ = writeln!(md, "\n{flag}");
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

fn split(r: Option<&ScenarioResult>, digits: usize) -> String {
    match r.map(|r| (r.summary.j_state, r.summary.j_control)) {
        Some((Some(x), Some(u))) => format!("{x:.digits$} / {u:.digits$}"),
        _ => "-".to_owned(),
    }
}

/// `ours − thesis` as `+0.012 (+1.0 %)`.
pub fn deviation(ours: f64, thesis: f64) -> String {
    deviation_to(ours, thesis, 3)
}

/// [`deviation`] to `digits` decimals (the percent to `digits − 2`).
pub fn deviation_to(ours: f64, thesis: f64, digits: usize) -> String {
    let d = ours - thesis;
    let pct_digits = digits.saturating_sub(2);
    format!("{d:+.digits$} ({:+.pct_digits$} %)", 100.0 * d / thesis)
}

fn row(md: &mut String, results: &[ScenarioResult], stem: &str, table: &TableKind) {
    let pos = find(results, &format!("{stem}-pos"));
    let vel = find(results, &format!("{stem}-vel"));
    let digits = match table {
        TableKind::Simulation => 4,
        TableKind::Lab(_) => SINGLE_RUN_DIGITS,
    };
    let j =
        |r: Option<&ScenarioResult>| r.map_or("-".to_owned(), |r| format_j_to(&r.summary, digits));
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
            let _ = writeln!(
                md,
                "| {stem} | {} | {} | {} | {} | {ident} |",
                j(pos),
                split(pos, digits),
                j(vel),
                split(vel, digits)
            );
        }
        TableKind::Lab(t) => {
            let dev = match (t, pos.and_then(|r| r.summary.j)) {
                (Some(t), Some(ours)) => deviation_to(ours, *t, digits),
                _ => "-".to_owned(),
            };
            let t = t.map_or("-".to_owned(), |t| format!("{t:.3}"));
            let _ = writeln!(
                md,
                "| {stem} | {t} | {} | {dev} | {} | {} | {ident} |",
                j(pos),
                split(pos, digits),
                j(vel)
            );
        }
    }
}

/// The lab's assumed parameters as a Markdown table (the effects [`crate::lab`] models).
fn lab_assumptions() -> String {
    let spec = crate::registry::find("lab-none-pos").ok();
    let mut md = String::from("| lab parameter | value |\n| --- | --- |\n");
    let mut row = |k: &str, v: String| {
        let _ = writeln!(md, "| {k} | {v} |");
    };
    if let Some(s) = spec {
        row("sample period h", format!("{} s, ZOH + DARE design", s.sample_period));
        row("state-feedback factor", format!("{}", s.design.factor));
        row("actuator gain", format!("{}", s.actuator.gain));
        row(
            "encoders",
            s.sensors
                .encoder_counts_per_rev
                .map_or_else(|| "exact angles".to_owned(), |c| format!("{c} counts/rev")),
        );
        row("sensor noise std (θ, θ̇, φ, φ̇)", format!("{:?}", s.sensors.noise_std));
        row(
            "bent pendulum (measured θ offset)",
            format!("{} rad", s.sensors.pendulum_angle_offset),
        );
        row(
            "plant friction",
            format!("`{}`", serde_json::to_string(&s.friction).unwrap_or_default()),
        );
        row("noise seed", format!("{}", s.seed));
        if let Some(rig) = &s.rig {
            row(
                "rig (calibrated member of the lab family, `experiments::lab`)",
                format!("`{}`", serde_json::to_string(rig).unwrap_or_default()),
            );
        }
    }
    md
}

/// One plain sentence per lab method comparing its position-mode `J` with the thesis's, and
/// one on the ordering of the methods (how many of the pairs are in the thesis's order, and
/// which are not).
pub fn lab_comparison(results: &[ScenarioResult]) -> Vec<String> {
    let ours: Vec<(&str, f64, f64)> = crate::lab::THESIS_J
        .iter()
        .filter_map(|(stem, t)| {
            find(results, &format!("{stem}-pos")).and_then(|r| r.summary.j).map(|j| (*stem, *t, j))
        })
        .collect();
    comparison_sentences_to(&ours, SINGLE_RUN_DIGITS)
}

/// Decimals of a single lab run's `J` in the report: its spread between noise seeds is a few
/// percent (stated in the report, from the report seeds).
pub const SINGLE_RUN_DIGITS: usize = 2;

/// The sentences of [`lab_comparison`] for `(stem, thesis J, our J)` triples, our `J` to
/// three decimals (means over seeds).
pub fn comparison_sentences(ours: &[(&str, f64, f64)]) -> Vec<String> {
    comparison_sentences_to(ours, 3)
}

/// [`comparison_sentences`] with our `J` to `digits` decimals and the deviation to
/// `digits − 2` decimals of a percent: a single noisy run (a few percent between seeds) gets
/// two decimals and whole percents, not four digits it does not have.
pub fn comparison_sentences_to(ours: &[(&str, f64, f64)], digits: usize) -> Vec<String> {
    let mut out = Vec::new();
    let pct_digits = digits.saturating_sub(2);
    for &(stem, t, j) in ours {
        let rel = (j - t) / t;
        let verdict = if rel.abs() <= 0.2 { "within" } else { "outside" };
        out.push(format!(
            "`{stem}-pos`: J = {j:.digits$} against the thesis's {t:.3}, {} by {:.pct_digits$} %, {verdict} a ±20 % band.",
            if j > t { "higher" } else { "lower" },
            100.0 * rel.abs()
        ));
    }
    let mut pairs = 0;
    let mut inverted = Vec::new();
    for (i, a) in ours.iter().enumerate() {
        for b in ours.iter().skip(i + 1) {
            pairs += 1;
            if (a.1 - b.1).signum() != (a.2 - b.2).signum() {
                inverted.push(format!("{} vs {}", a.0, b.0));
            }
        }
    }
    if pairs > 0 {
        let agree = pairs - inverted.len();
        out.push(if inverted.is_empty() {
            format!("All {pairs} pair(s) of methods are in the thesis's order.")
        } else {
            format!(
                "{agree} of the {pairs} pair(s) of methods are in the thesis's order; inverted: {}.",
                inverted.join(", ")
            )
        });
    }
    out
}

/// `cargo xtask run-all`: every registered scenario (in parallel unless `serial`), with a
/// progress bar, into `dir`: CSVs, `summary.json`, figures 3–19, golden figures, `report.md`;
/// then the `study-observer` study ([`crate::study`]) into `dir/study-observer/`, whose
/// section is appended to `report.md`.
///
/// # Errors
/// Scenario, I/O or plotting errors.
pub fn run_all(dir: &Path, serial: bool, progress: bool) -> Result<Vec<ScenarioResult>> {
    use crate::progress::{RunProgress, Show};
    // Checked and locked before anything runs; replaced as a whole at the end.
    let staged = crate::outdir::OutputDir::prepare(dir)?;
    let dir = staged.path();
    let specs = crate::registry::all();
    // Progress in samples (it moves inside the long runs) and scenarios; it changes no byte.
    let show = if progress { Show::OnTerminal } else { Show::Hidden };
    let bar = RunProgress::new(crate::runs::sample_total(&specs), specs.len() as u64, show);
    let sink = crate::identify::TraceSink::files(dir).counting(bar.counter());
    let results = crate::runs::run_specs_to(&specs, !serial, &|| bar.scenario_done(), &sink);
    bar.finish();
    let results = results?;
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
    // Issue 13: the lab over noise seeds, and the observer across the calibrated ensemble.
    let cal = crate::calibration::parse(crate::calibration::STORED)?;
    let settings = crate::calibration::Settings::full(0);
    let sim_amp = crate::calibration::sim_amplitude(settings.horizon)?;
    let lab_rep = crate::calibration::report(
        &crate::lab::calibrated(),
        crate::lab::calibrated::OBSERVER_GAIN,
        &settings,
        sim_amp,
        !serial,
    )?;
    let checks = crate::calibration::procedure_checks(
        &crate::lab::calibrated(),
        crate::lab::calibrated::OBSERVER_GAIN,
        &settings.report_seeds,
        settings.horizon,
        !serial,
    )?;
    let mut lab_seeds = lab_seeds_markdown(
        &lab_rep,
        &checks,
        crate::lab::calibrated::OBSERVER_GAIN,
        settings.report_seeds.len(),
    );
    lab_seeds.push('\n');
    lab_seeds.push_str(&held_out_markdown(&lab_rep, &cal.held_out));
    let with = find(&results, "sim-dahl-ffb-pos").and_then(|r| r.summary.j);
    let raw_ffb = raw_ffb_sentence(raw_ffb_run()?, with);
    let ensemble = crate::study::ensemble::run(&cal, &settings, !serial)?;
    let mut json = serde_json::to_string_pretty(&ensemble)
        .map_err(|e| ExperimentError::Serialise { what: "ensemble.json", reason: e.to_string() })?;
    json.push('\n');
    write_atomic(&dir.join("study-observer").join("ensemble.json"), json.as_bytes())?;
    let mut md = report_markdown(&results, &figures, &golden, &lab_seeds, &raw_ffb);
    md.push('\n');
    md.push_str(&study);
    md.push('\n');
    md.push_str(&crate::study::ensemble::markdown(&ensemble));
    write_atomic(&dir.join("report.md"), md.as_bytes())?;
    staged.commit()?;
    Ok(results)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calibration::{MethodJ, ProcedureCheck, Report};

    #[test]
    fn static_map_flag_names_exactly_the_negative_levels() {
        let m: BTreeMap<String, f64> = [
            ("coulomb_positive", -0.01),
            ("viscous_positive", 0.02),
            ("coulomb_negative", 0.03),
            ("viscous_negative", -0.004),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_owned(), v))
        .collect();
        let f = static_map_flag(&m, "lab-static-pos").unwrap();
        assert!(f.contains("coulomb_positive = -0.0100, viscous_negative = -0.0040"), "{f}");
        assert!(!f.contains("viscous_positive") && !f.contains("coulomb_negative ="), "{f}");
        let ok: BTreeMap<String, f64> = m.into_iter().map(|(k, v)| (k, v.abs())).collect();
        assert!(static_map_flag(&ok, "lab-static-pos").is_none());
    }

    #[test]
    fn raw_friction_feedback_sentence_follows_the_run() {
        let s = raw_ffb_sentence(Some(0.5612), Some(0.4));
        assert!(s.contains("Not reproduced") && s.contains("J = 0.561 (with them: J = 0.400)"));
        let s = raw_ffb_sentence(None, Some(0.4));
        assert!(s.contains("Reproduced: `sim-dahl-ffb-pos` with neither diverges"), "{s}");
        // The run itself is accepted by the compensator's checks.
        let r = raw_ffb_run();
        assert!(r.is_ok(), "{r:?}");
    }

    #[test]
    fn lab_seeds_markdown_states_the_single_run_spread_and_the_checks() {
        let row = |method: &str, mean: f64, se: f64| MethodJ {
            method: method.to_owned(),
            thesis: 1.0,
            mean,
            se,
            deviation: mean - 1.0,
            deviation_pct: 100.0 * (mean - 1.0),
        };
        let rep = Report {
            j: vec![row("lab-none", 1.0, 0.05), row("lab-static", 0.5, 0.1)],
            pairs_in_order: 1,
            evidence: Vec::new(),
        };
        let check = ProcedureCheck {
            id: "pi-ramp".into(),
            observation: "ramped".into(),
            expectation: crate::calibration::Expectation::Falls,
            fallen: 3,
            runs: 4,
            fallen_by_method: vec!["lab-pi-pos 3 of 4".into()],
        };
        let md = lab_seeds_markdown(&rep, &[check], 30.0, 4);
        // sd = se × √4: 0.1 of 1.0 and 0.2 of 0.5.
        assert!(md.contains("relative to the mean: lab-none 10 %, lab-static 40 %."), "{md}");
        assert!(
            md.contains(
                "`pi-ramp` (not in the calibration's cost): ramped: expected: falls in at least half the runs; fell: 3 of 4 (lab-pi-pos 3 of 4); met."
            ),
            "{md}"
        );
    }

    #[test]
    fn comparison_sentences_follow_the_numbers() {
        let s = comparison_sentences(&[("a", 1.0, 1.1), ("b", 0.5, 0.2)]);
        assert!(s[0].contains("higher by 10.0 %") && s[0].contains("within"), "{}", s[0]);
        assert!(s[1].contains("lower by 60.0 %") && s[1].contains("outside"), "{}", s[1]);
        assert!(s[2].starts_with("All 1 pair"), "{}", s[2]);
        // Swap our numbers: the pair is inverted and named.
        let s = comparison_sentences(&[("a", 1.0, 0.2), ("b", 0.5, 0.55)]);
        assert!(s[2].starts_with("0 of the 1 pair") && s[2].contains("a vs b"), "{}", s[2]);
        assert_eq!(deviation(1.267, 1.255), "+0.012 (+1.0 %)");
        assert_eq!(deviation(0.351, 0.934), "-0.583 (-62.4 %)");
        assert_eq!(deviation_to(1.3945, 1.255, 2), "+0.14 (+11 %)");
        let s = comparison_sentences_to(&[("a", 1.255, 1.3945)], 2);
        assert!(s[0].contains("J = 1.39 against the thesis's 1.255, higher by 11 %"), "{}", s[0]);
    }
}
