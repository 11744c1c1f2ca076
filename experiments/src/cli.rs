//! The `furuta` command line (the binary in `src/bin/furuta.rs` only calls [`main_with_args`]).
//!
//! ```text
//! furuta list
//! furuta run ID… [--config FILE.toml]… [--out DIR] [--no-figures] [--progress]
//! furuta spec ID                                  # the scenario as TOML for --config
//! furuta design --mode position|velocity [--omega0 W] [--sample H] [--json]
//! furuta sweep plan FILE | run FILE [--shard K/N] [--out DIR] | merge DIR… --out DIR
//! furuta study --cells DIR [--sweep FILE] [--out DIR]  # the study from a merged sweep
//! furuta identify LOG.csv --model coulomb-viscous|stribeck|dahl|lugre [--columns t=time,u=torque,x=angle] [--inertia J] [--out FILE]
//! ```
//!
//! Exit codes: 0 success; 1 an error (one line on stderr: a config's `file:line:column:
//! reason`, an unwritable output folder, …); 2 a usage error; 3 the run finished and wrote
//! its outputs, but at least one scenario has status `failed` (its reason is in
//! `summary.json` and the table), or a sweep shard ran cells that failed (status `failed`
//! and the reason in their `cells.csv` rows). A closed standard output (`furuta list | head -1`) ends the
//! command quietly with 0; any other write error of standard output is an error (exit 1).

use std::path::PathBuf;

use clap::{Parser, Subcommand, ValueEnum};
use furuta_dynamics::{FurutaParams, linearize_position, linearize_velocity};

use crate::error::{ExperimentError, Result};
use crate::modes::{POSITION_Q, POSITION_R, VELOCITY_Q, VELOCITY_R};
use crate::spec::ScenarioSpec;

/// The `furuta` command line.
#[derive(Debug, Parser)]
#[command(
    name = "furuta",
    version,
    about = "Friction compensation on the Furuta pendulum (Lund 2004 thesis)"
)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// List the registered scenario ids.
    List,
    /// Run scenarios: prints a J table, writes CSV, summary.json and figures.
    Run {
        /// Scenario ids (see `furuta list`).
        ids: Vec<String>,
        /// User-defined scenarios in TOML (see experiments/configs/example.toml); repeatable.
        #[arg(long)]
        config: Vec<PathBuf>,
        /// Output folder (default: target/furuta-run in the workspace).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Do not draw figures.
        #[arg(long)]
        no_figures: bool,
        /// Progress on stderr even when it is not a terminal: a line every 5 s and one at the
        /// end (samples done / total, scenarios done, time left). On a terminal the bar is
        /// shown anyway.
        #[arg(long)]
        progress: bool,
    },
    /// Print a registered scenario as the TOML that `furuta run --config` accepts.
    Spec {
        /// Scenario id (see `furuta list`).
        id: String,
    },
    /// Print the LQ design of a mode: Riccati solution S, gain L (u = −Lx) and poles.
    Design {
        /// Position or velocity mode.
        #[arg(long, value_enum)]
        mode: DesignMode,
        /// Operating arm speed φ̇0 of the linearisation (rad/s).
        #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
        omega0: f64,
        /// Sample period: ZOH + DARE instead of the CARE.
        #[arg(long, allow_negative_numbers = true)]
        sample: Option<f64>,
        /// Print one JSON object {"S", "L", "poles"}.
        #[arg(long)]
        json: bool,
    },
    /// The observer study's tables and conclusions from a merged run of its sweep
    /// (`cargo xtask write-observer-sweep` writes the sweep file): writes study-cells.csv and
    /// study.json, prints the conclusions.
    Study {
        /// The merged (or unsharded) sweep output folder (cells.csv, manifest.json).
        #[arg(long)]
        cells: PathBuf,
        /// The sweep file the cells were run from (default:
        /// experiments/sweeps/observer-study.toml in the workspace).
        #[arg(long)]
        sweep: Option<PathBuf>,
        /// Output folder (default: target/study-from-cells in the workspace).
        #[arg(long)]
        out: Option<PathBuf>,
        /// The design is the reduced one with this horizon (s) instead of the full study.
        #[arg(long)]
        reduced: Option<f64>,
    },
    /// Identify a friction model from a CSV log of your own axis; prints (or writes with
    /// --out) the `[friction]` table a scenario config accepts, with standard errors and the
    /// fit quality as comments (see experiments/src/axis_identify.rs).
    Identify(crate::axis_identify::IdentifyArgs),
    /// Declarative sweeps: plan, run a shard (resumable), merge shards.
    Sweep {
        /// What to do with the sweep.
        #[command(subcommand)]
        command: crate::sweep::cli::SweepCommand,
    },
}

/// The mode of `furuta design`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum DesignMode {
    /// State (θ, θ̇, φ, φ̇), Q = diag(100, 1, 5, 0.1), R = 70.
    Position,
    /// State (θ, θ̇, φ̇ − φ̇0), Q = diag(100, 1, 10), R = 60.
    Velocity,
}

/// The default output folder of `furuta run`: `target/furuta-run` in the workspace.
pub fn default_out_dir() -> PathBuf {
    crate::report::workspace_root().join("target").join("furuta-run")
}

/// An LQ design as printed by `furuta design --json`.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct DesignReport {
    /// Riccati solution, by rows.
    #[serde(rename = "S")]
    pub s: Vec<Vec<f64>>,
    /// Gain of `u = −Lx`.
    #[serde(rename = "L")]
    pub l: Vec<f64>,
    /// Closed-loop poles as `[re, im]` (continuous: s-plane; discrete: z-plane).
    pub poles: Vec<[f64; 2]>,
}

fn to_report<const N: usize>(d: &control::lq::LqDesignN<N>) -> Result<DesignReport> {
    Ok(DesignReport {
        s: d.s.row_iter().map(|r| r.iter().copied().collect()).collect(),
        l: d.gain.iter().copied().collect(),
        poles: d.closed_loop_poles()?.iter().map(|p| [p.re, p.im]).collect(),
    })
}

/// CARE design, or ZOH at `sample` then DARE.
fn design_lq<const N: usize>(
    a: &nalgebra::SMatrix<f64, N, N>,
    b: &nalgebra::SVector<f64, N>,
    q: &[f64; N],
    r: f64,
    sample: Option<f64>,
) -> Result<DesignReport> {
    let q = nalgebra::SMatrix::<f64, N, N>::from_diagonal(&nalgebra::SVector::from_column_slice(q));
    let d = match sample {
        None => control::lq::lqr_static(a, b, &q, r)?,
        Some(h) => {
            let (ad, bd) = control::discretize::zoh_static::<N, 1>(
                a,
                &nalgebra::SMatrix::<f64, N, 1>::from(*b),
                h,
            )?;
            control::lq::dlqr_static(&ad, &nalgebra::SVector::<f64, N>::from(bd), &q, r)?
        }
    };
    to_report(&d)
}

/// The design of `furuta design`.
///
/// # Errors
/// A bad sample period or operating point, or a failed Riccati solve.
pub fn design_report(mode: DesignMode, omega0: f64, sample: Option<f64>) -> Result<DesignReport> {
    if !omega0.is_finite() {
        return Err(ExperimentError::InvalidParameter {
            name: "omega0",
            value: omega0,
            reason: "must be finite",
        });
    }
    let params = FurutaParams::lund_2002();
    match mode {
        DesignMode::Position => {
            let lin = linearize_position(&params, omega0);
            design_lq(&lin.a, &lin.b, &POSITION_Q, POSITION_R, sample)
        }
        DesignMode::Velocity => {
            let lin = linearize_velocity(&params, omega0);
            design_lq(&lin.a, &lin.b, &VELOCITY_Q, VELOCITY_R, sample)
        }
    }
}

/// Standard output that reports write errors instead of panicking (`println!` panics on a
/// closed pipe).
struct Out<W: std::io::Write> {
    w: W,
}

impl<W: std::io::Write> Out<W> {
    fn line(&mut self, text: std::fmt::Arguments<'_>) -> Result<()> {
        self.w.write_fmt(text).and_then(|()| self.w.write_all(b"\n")).map_err(stdout_error)
    }
    fn flush(&mut self) -> Result<()> {
        self.w.flush().map_err(stdout_error)
    }
}

fn stdout_error(source: std::io::Error) -> ExperimentError {
    ExperimentError::Io { path: PathBuf::from("<stdout>"), source }
}

fn print_design<W: std::io::Write>(out: &mut Out<W>, d: &DesignReport) -> Result<()> {
    out.line(format_args!("S ="))?;
    for row in &d.s {
        let cells = row.iter().map(|x| format!("{x:>11.4}")).collect::<Vec<_>>().join(" ");
        out.line(format_args!("  [{cells}]"))?;
    }
    let l = d.l.iter().map(|x| format!("{x:.5}")).collect::<Vec<_>>().join(", ");
    out.line(format_args!("L = [{l}]"))?;
    out.line(format_args!("poles:"))?;
    for [re, im] in &d.poles {
        out.line(format_args!("  {re:>10.4} {im:+.4}i"))?;
    }
    Ok(())
}

/// Prints the J table of a set of results.
fn print_table<W: std::io::Write>(
    out: &mut Out<W>,
    results: &[crate::result::ScenarioResult],
) -> Result<()> {
    out.line(format_args!("{:<26} {:>9} {:>12}  note", "scenario", "status", "J"))?;
    for r in results {
        let s = &r.summary;
        let j = s.j.map_or_else(|| "-".to_owned(), |j| format!("{j:.4}"));
        let note = match (&s.reason, s.diverged_at) {
            (Some(reason), Some(t)) => format!("diverged at t = {t:.3} s: {reason}"),
            (Some(reason), None) => reason.clone(),
            _ if !s.identified.is_empty() => s
                .identified
                .iter()
                .map(|(k, v)| format!("{k} = {v:.4}"))
                .collect::<Vec<_>>()
                .join(", "),
            _ => String::new(),
        };
        let status = match s.status {
            crate::result::Status::Ok => "ok",
            crate::result::Status::Diverged => "diverged",
            crate::result::Status::Failed => "failed",
        };
        out.line(format_args!("{:<26} {status:>9} {j:>12}  {note}", s.id))?;
    }
    Ok(())
}

/// Runs `specs` into `dir` with progress in samples on stderr (a bar on a terminal; lines
/// when `always` and stderr is not one).
fn run_with_progress(
    specs: &[ScenarioSpec],
    dir: &std::path::Path,
    always: bool,
) -> Result<Vec<crate::result::ScenarioResult>> {
    use crate::progress::{RunProgress, Show};
    let show = if always { Show::Always } else { Show::OnTerminal };
    let progress = RunProgress::new(crate::runs::sample_total(specs), specs.len() as u64, show);
    let sink = crate::identify::TraceSink::files(dir).counting(progress.counter());
    let results = crate::runs::run_specs_to(specs, false, &|| progress.scenario_done(), &sink);
    progress.finish();
    results
}

/// `furuta study`: checks that `sweep` is the design's, reads the cells in `cells`, writes
/// the study's tables into `out`; returns the conclusions.
fn study_from_cells(
    cells: &std::path::Path,
    sweep: &std::path::Path,
    out: &std::path::Path,
    reduced: Option<f64>,
) -> Result<String> {
    use crate::study::{StudyDesign, cells as from};
    let design = reduced.map_or_else(StudyDesign::full, StudyDesign::reduced);
    let sweep = crate::sweep::Sweep::load(sweep)?;
    from::check_sweep(&design, &sweep)?;
    let table = from::CellTable::read(&sweep, cells)?;
    let results = from::results_from_cells(&design, &table)?;
    crate::study::output::write_from_cells(out, &results)
}

/// What a successful command reports to [`main_with_args`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Everything ran.
    Done,
    /// The outputs were written, but some scenarios have status `failed` (exit code 3).
    SomeFailed,
}

/// Runs a parsed command line, writing to standard output.
///
/// # Errors
/// Any error of the subcommand, and write errors of standard output.
pub fn run_cli(cli: Cli) -> Result<Outcome> {
    let stdout = std::io::stdout();
    run_cli_to(cli, &mut stdout.lock())
}

/// [`run_cli`] writing to `w`.
///
/// # Errors
/// As [`run_cli`].
pub fn run_cli_to<W: std::io::Write>(cli: Cli, w: W) -> Result<Outcome> {
    let mut out = Out { w };
    let outcome = match cli.command {
        Command::List => {
            for spec in crate::registry::all() {
                out.line(format_args!("{:<26} {}", spec.id, spec.description))?;
            }
            Outcome::Done
        }
        Command::Spec { id } => {
            let spec = crate::registry::find(&id)?;
            let text = crate::config::to_toml(&spec)?;
            out.line(format_args!("{}", text.trim_end()))?;
            Outcome::Done
        }
        Command::Design { mode, omega0, sample, json } => {
            let d = design_report(mode, omega0, sample)?;
            if json {
                let text = serde_json::to_string(&d).map_err(|e| ExperimentError::Serialise {
                    what: "design JSON",
                    reason: e.to_string(),
                })?;
                out.line(format_args!("{text}"))?;
            } else {
                print_design(&mut out, &d)?;
            }
            Outcome::Done
        }
        Command::Sweep { command } => crate::sweep::cli::run(command)?,
        Command::Identify(args) => {
            out.line(format_args!("{}", crate::axis_identify::run_identify(&args)?.trim_end()))?;
            Outcome::Done
        }
        Command::Study { cells, sweep, out: dir, reduced } => {
            let dir = dir.unwrap_or_else(|| {
                crate::report::workspace_root().join("target").join("study-from-cells")
            });
            let sweep = sweep.unwrap_or_else(|| {
                crate::report::workspace_root().join("experiments/sweeps/observer-study.toml")
            });
            let text = study_from_cells(&cells, &sweep, &dir, reduced)?;
            out.line(format_args!("{}", text.trim_end()))?;
            out.line(format_args!("outputs in {}", dir.display()))?;
            Outcome::Done
        }
        Command::Run { ids, config, out: dir, no_figures, progress } => {
            let mut specs: Vec<ScenarioSpec> =
                ids.iter().map(|id| crate::registry::find(id)).collect::<Result<_>>()?;
            for path in &config {
                specs.push(crate::config::load(path)?);
            }
            if specs.is_empty() {
                return Err(ExperimentError::InvalidParameter {
                    name: "ids",
                    value: 0.0,
                    reason: "give at least one scenario id or --config FILE",
                });
            }
            crate::spec::check_ids(specs.iter().map(|s| s.id.as_str()))?;
            // The folder is checked and locked before anything is computed.
            let staged = crate::outdir::OutputDir::prepare(&dir.unwrap_or_else(default_out_dir))?;
            let results = run_with_progress(&specs, staged.path(), progress)?;
            crate::report::write_results(staged.path(), &results, !no_figures)?;
            let target = staged.commit()?;
            print_table(&mut out, &results)?;
            out.line(format_args!("outputs in {}", target.display()))?;
            if results.iter().any(crate::result::ScenarioResult::is_failed) {
                Outcome::SomeFailed
            } else {
                Outcome::Done
            }
        }
    };
    out.flush()?;
    Ok(outcome)
}

/// Parses `args` and runs; returns the process exit code (see the module docs). Errors
/// print one line on stderr.
pub fn main_with_args<I, T>(args: I) -> i32
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    let cli = match Cli::try_parse_from(args) {
        Ok(cli) => cli,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return code;
        }
    };
    match run_cli(cli) {
        Ok(Outcome::Done) => 0,
        Ok(Outcome::SomeFailed) => 3,
        Err(ExperimentError::Io { path, source })
            if path.as_os_str() == "<stdout>"
                && source.kind() == std::io::ErrorKind::BrokenPipe =>
        {
            0
        }
        Err(e) => {
            use std::io::Write as _;
            let _ = writeln!(std::io::stderr(), "error: {e}");
            1
        }
    }
}
