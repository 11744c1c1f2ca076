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

mod figures;
pub mod lab;

pub use figures::response_panel;
use figures::{THESIS_FIGURES, find, friction_panel, thesis_figure};
pub use lab::{
    held_out_markdown, lab_seeds_markdown, raw_ffb_run, raw_ffb_sentence, static_map_flag,
    static_map_seeds_markdown, static_maps, static_maps_csv, static_maps_in,
};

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
    // Checked and locked before anything runs; replaced as a whole at the end.
    let staged = crate::outdir::OutputDir::prepare(dir)?;
    let dir = staged.path();
    let parallel = !serial;
    // The sections are independent (each a deterministic function of the code, writing its
    // own files), so they run side by side in the one rayon pool: no core idles on one
    // section's tail. The bytes do not depend on it (tested, serial against parallel).
    let (scenarios, (study, lab)) = both(
        parallel,
        || scenarios_section(dir, parallel, progress),
        || {
            both(
                parallel,
                // Issue 8: the observer study, in its own folder; its section closes the
                // report.
                || {
                    crate::study::output::run_and_write(
                        &dir.join("study-observer"),
                        &crate::study::StudyDesign::full(),
                        parallel,
                        progress,
                        "study-observer/",
                    )
                },
                || lab_section(dir, parallel),
            )
        },
    );
    let (results, figures, golden) = scenarios?;
    let (_, study) = study?;
    let (lab_seeds, ensemble) = lab?;
    let with = find(&results, "sim-dahl-ffb-pos").and_then(|r| r.summary.j);
    let raw_ffb = raw_ffb_sentence(raw_ffb_run()?, with);
    let mut md = report_markdown(&results, &figures, &golden, &lab_seeds, &raw_ffb);
    md.push('\n');
    md.push_str(&study);
    md.push('\n');
    md.push_str(&crate::study::ensemble::markdown(&ensemble));
    write_atomic(&dir.join("report.md"), md.as_bytes())?;
    staged.commit()?;
    Ok(results)
}

/// `a` and `b`, side by side in the rayon pool when `parallel` (and the feature is on).
fn both<A: Send, B: Send>(
    parallel: bool,
    a: impl FnOnce() -> A + Send,
    b: impl FnOnce() -> B + Send,
) -> (A, B) {
    #[cfg(feature = "parallel")]
    if parallel {
        return rayon::join(a, b);
    }
    let _ = parallel;
    (a(), b())
}

/// What the scenario section gives the report: the results, the thesis figures drawn
/// (number, caption, file) and the golden experiments' Markdown.
type Scenarios = (Vec<ScenarioResult>, Vec<(u32, String, String)>, String);

/// Every registered scenario into `dir` with a progress bar (CSVs, `summary.json`, figures
/// 3–19), then the golden experiments.
fn scenarios_section(dir: &Path, parallel: bool, progress: bool) -> Result<Scenarios> {
    use crate::progress::{RunProgress, Show};
    let specs = crate::registry::all();
    // Progress in samples (it moves inside the long runs) and scenarios; it changes no byte.
    let show = if progress { Show::OnTerminal } else { Show::Hidden };
    let bar = RunProgress::new(crate::runs::sample_total(&specs), specs.len() as u64, show);
    let sink = crate::identify::TraceSink::files(dir).counting(bar.counter());
    let results = crate::runs::run_specs_to(&specs, parallel, &|| bar.scenario_done(), &sink);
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
    Ok((results, figures, golden))
}

/// Issue 13: the lab over the calibration's report seeds (its J beside the thesis, the §7
/// checks, the held-out predictions, the static map's levels over the seeds, written to
/// `lab-static-map.csv`), and the observer across the calibrated ensemble
/// (`study-observer/ensemble.json`).
fn lab_section(
    dir: &Path,
    parallel: bool,
) -> Result<(String, crate::study::ensemble::EnsembleStudy)> {
    let cal = crate::calibration::parse(crate::calibration::STORED)?;
    let settings = crate::calibration::Settings::full(0);
    let member = crate::lab::calibrated();
    let k = crate::lab::calibrated::OBSERVER_GAIN;
    let seeds = &settings.report_seeds;
    // The sections' runs by spec: each distinct run of the section made once.
    let runs = crate::calibration::LabRuns::new();
    let ((lab_rep, checks), (maps, ensemble)) = both(
        parallel,
        || {
            both(
                parallel,
                || -> Result<_> {
                    let sim_amp = crate::calibration::sim_amplitude(settings.horizon)?;
                    crate::calibration::report_in(&member, k, &settings, sim_amp, parallel, &runs)
                },
                || {
                    crate::calibration::procedure_checks_in(
                        &member,
                        k,
                        seeds,
                        settings.horizon,
                        parallel,
                        &runs,
                    )
                },
            )
        },
        || {
            both(
                parallel,
                || static_maps_in(&member, seeds, settings.horizon, parallel, Some(&runs)),
                || crate::study::ensemble::run_in(&cal, &settings, parallel, &runs),
            )
        },
    );
    let (lab_rep, checks, maps, ensemble) = (lab_rep?, checks?, maps?, ensemble?);
    let mut lab_seeds = lab_seeds_markdown(&lab_rep, &checks, k, seeds.len());
    lab_seeds.push('\n');
    lab_seeds.push_str(&held_out_markdown(&lab_rep, &cal.held_out));
    lab_seeds.push('\n');
    let only: Vec<BTreeMap<String, f64>> = maps.iter().map(|(_, m)| m.clone()).collect();
    lab_seeds.push_str(&static_map_seeds_markdown(&only, seeds.len()));
    write_atomic(&dir.join("lab-static-map.csv"), static_maps_csv(&maps).as_bytes())?;
    let mut json = serde_json::to_string_pretty(&ensemble)
        .map_err(|e| ExperimentError::Serialise { what: "ensemble.json", reason: e.to_string() })?;
    json.push('\n');
    let study_dir = dir.join("study-observer");
    ensure_dir(&study_dir)?;
    write_atomic(&study_dir.join("ensemble.json"), json.as_bytes())?;
    Ok((lab_seeds, ensemble))
}

#[cfg(test)]
mod tests {
    use super::*;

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
