//! The `furuta` command line (the binary in `src/bin/furuta.rs` only calls [`main_with_args`]).
//!
//! ```text
//! furuta list
//! furuta run ID… [--out DIR] [--no-figures]
//! furuta run --config FILE.toml [--out DIR]
//! furuta design --mode position|velocity [--omega0 W] [--sample H] [--json]
//! furuta sweep plan FILE | run FILE [--shard K/N] [--out DIR] | merge DIR… --out DIR
//! ```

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
        /// A user-defined scenario in TOML (see experiments/configs/example.toml).
        #[arg(long)]
        config: Option<PathBuf>,
        /// Output folder (default: target/furuta-run in the workspace).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Do not draw figures.
        #[arg(long)]
        no_figures: bool,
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

fn print_design(d: &DesignReport) {
    println!("S =");
    for row in &d.s {
        println!("  [{}]", row.iter().map(|x| format!("{x:>11.4}")).collect::<Vec<_>>().join(" "));
    }
    println!("L = [{}]", d.l.iter().map(|x| format!("{x:.5}")).collect::<Vec<_>>().join(", "));
    println!("poles:");
    for [re, im] in &d.poles {
        println!("  {re:>10.4} {im:+.4}i");
    }
}

/// Prints the J table of a set of results.
fn print_table(results: &[crate::result::ScenarioResult]) {
    println!("{:<26} {:>9} {:>12}  note", "scenario", "status", "J");
    for r in results {
        let s = &r.summary;
        let j = s.j.map_or_else(|| "-".to_owned(), |j| format!("{j:.4}"));
        let note = match (&s.reason, s.diverged_at) {
            (Some(reason), Some(t)) => format!("diverged at t = {t:.3} s: {reason}"),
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
        };
        println!("{:<26} {status:>9} {j:>12}  {note}", s.id);
    }
}

/// Runs the CLI on `args` (the first is the program name).
///
/// # Errors
/// Any error of the subcommand; usage errors are a [`clap::Error`] printed by the caller.
pub fn run_cli(cli: Cli) -> Result<()> {
    match cli.command {
        Command::List => {
            for spec in crate::registry::all() {
                println!("{:<26} {}", spec.id, spec.description);
            }
            Ok(())
        }
        Command::Design { mode, omega0, sample, json } => {
            let d = design_report(mode, omega0, sample)?;
            if json {
                let text = serde_json::to_string(&d).map_err(|e| ExperimentError::Serialise {
                    what: "design JSON",
                    reason: e.to_string(),
                })?;
                println!("{text}");
            } else {
                print_design(&d);
            }
            Ok(())
        }
        Command::Sweep { command } => crate::sweep::cli::run(command),
        Command::Run { ids, config, out, no_figures } => {
            let mut specs: Vec<ScenarioSpec> =
                ids.iter().map(|id| crate::registry::find(id)).collect::<Result<_>>()?;
            if let Some(path) = config {
                specs.push(crate::config::load(&path)?);
            }
            if specs.is_empty() {
                return Err(ExperimentError::InvalidParameter {
                    name: "ids",
                    value: 0.0,
                    reason: "give at least one scenario id or --config FILE",
                });
            }
            let out = out.unwrap_or_else(default_out_dir);
            let results = crate::runs::run_specs(&specs, false)?;
            crate::report::write_results(&out, &results, !no_figures)?;
            print_table(&results);
            println!("outputs in {}", out.display());
            Ok(())
        }
    }
}

/// Parses `args` and runs; returns the process exit code. Errors print one line on stderr.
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
        Ok(()) => 0,
        Err(e) => {
            eprintln!("error: {e}");
            1
        }
    }
}
