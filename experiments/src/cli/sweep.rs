//! `furuta sweep plan | run | merge` (the subcommand of [`crate::cli`]).

use std::path::PathBuf;
use std::time::Duration;

use clap::Subcommand;

use crate::cli::Outcome;
use crate::error::{ExperimentError, Result};
use crate::sweep::{RunOptions, Shard, Sweep};

/// `furuta sweep …`.
#[derive(Debug, Subcommand)]
pub enum SweepCommand {
    /// Print the cells of a sweep file as CSV (`cell,id,<factors…>,seed`) after checking
    /// every cell's scenario; a summary line goes to stderr.
    Plan {
        /// The sweep file (TOML; see experiments/sweeps/).
        file: PathBuf,
    },
    /// Run shard K/N (cells K, K+N, …) into DIR/cells.csv and DIR/manifest.json, skipping
    /// the cells already in DIR (resume). Progress and time left go to stderr.
    Run {
        /// The sweep file.
        file: PathBuf,
        /// Which cells: K/N, 1-based.
        #[arg(long, default_value = "1/1")]
        shard: Shard,
        /// Output folder (default: target/sweeps/NAME, or target/sweeps/NAME/shard-K-of-N).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Stop after running this many cells (a rerun resumes).
        #[arg(long)]
        max_cells: Option<usize>,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Seconds between checkpoints of cells.csv and the manifest.
        #[arg(long, default_value_t = 2.0)]
        checkpoint_secs: f64,
        /// No progress on stderr.
        #[arg(long)]
        quiet: bool,
    },
    /// Join shard folders into one (refuses overlapping, missing or mismatched shards).
    Merge {
        /// The shard folders.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// The merged folder.
        #[arg(long)]
        out: PathBuf,
    },
}

/// Runs a `furuta sweep` subcommand; [`Outcome::SomeFailed`] when a shard ran cells whose
/// run failed (their rows say `failed` and why; exit code 3).
///
/// # Errors
/// Any error of the sweep module.
pub fn run(command: SweepCommand) -> Result<Outcome> {
    match command {
        SweepCommand::Plan { file } => {
            let sweep = Sweep::load(&file)?;
            sweep.validate()?;
            let levels: Vec<String> =
                sweep.factors.iter().map(|f| f.levels.len().to_string()).collect();
            eprintln!(
                "sweep {}: {} factor(s) [{}] x {} seed(s) = {} cells; {}",
                sweep.name,
                sweep.factors.len(),
                levels.join(" x "),
                sweep.seeds.len(),
                sweep.len(),
                sweep.hash()
            );
            let csv = sweep.plan_csv()?;
            print!("{}", String::from_utf8_lossy(&csv));
            Ok(Outcome::Done)
        }
        SweepCommand::Run { file, shard, out, max_cells, threads, checkpoint_secs, quiet } => {
            let sweep = Sweep::load(&file)?;
            if !(checkpoint_secs.is_finite() && checkpoint_secs >= 0.0) {
                return Err(ExperimentError::InvalidParameter {
                    name: "checkpoint-secs",
                    value: checkpoint_secs,
                    reason: "must be finite and non-negative",
                });
            }
            let out = out.unwrap_or_else(|| {
                let base = PathBuf::from("target").join("sweeps").join(&sweep.name);
                if shard == Shard::ALL {
                    base
                } else {
                    base.join(format!("shard-{}-of-{}", shard.index, shard.count))
                }
            });
            let options = RunOptions {
                max_cells,
                threads,
                checkpoint_every: Duration::from_secs_f64(checkpoint_secs),
                progress: !quiet,
                ..RunOptions::new(shard, out.clone())
            };
            let report = crate::sweep::run_shard(&sweep, &options)?;
            println!(
                "sweep {} shard {shard}: {} of {} cells done ({} skipped, {} run, {} failed) in \
                 {:.1} s{}; outputs in {}",
                sweep.name,
                report.skipped + report.ran,
                report.shard_cells,
                report.skipped,
                report.ran,
                report.failed,
                report.elapsed_s,
                if report.complete { "" } else { " (incomplete: rerun to resume)" },
                out.display()
            );
            Ok(if report.failed > 0 { Outcome::SomeFailed } else { Outcome::Done })
        }
        SweepCommand::Merge { dirs, out } => {
            let report = crate::sweep::merge::merge(&dirs, &out)?;
            println!(
                "merged {} shard(s), {} cells, into {}",
                report.shards,
                report.cells,
                out.display()
            );
            Ok(Outcome::Done)
        }
    }
}
