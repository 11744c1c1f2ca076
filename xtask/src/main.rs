//! Workspace automation. `cargo xtask run-all` reproduces the whole study into
//! `target/run-all/` (the work is done by `experiments::report::run_all`; this binary only
//! parses arguments).

use std::path::PathBuf;
use std::time::Instant;

use clap::{Parser, Subcommand};

mod downstream;

#[derive(Debug, Parser)]
#[command(name = "xtask", about = "Workspace automation")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run every scenario, write CSVs, summary.json, the thesis's figures and report.md.
    RunAll {
        /// Output folder (default: target/run-all in the workspace).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Run the scenarios one after another instead of in parallel.
        #[arg(long)]
        serial: bool,
    },
    /// Build and run a scratch crate against each library crate alone, with another
    /// nalgebra version than the workspace's (the crates' re-exports must make that work).
    DownstreamCheck {
        /// Scratch folder (default: target/downstream-check in the workspace).
        #[arg(long)]
        dir: Option<PathBuf>,
    },
}

fn main() {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let code = i32::from(e.use_stderr()) * 2;
            let _ = e.print();
            std::process::exit(code);
        }
    };
    match cli.command {
        Command::DownstreamCheck { dir } => {
            let dir = dir.unwrap_or_else(|| {
                downstream::workspace_root().join("target").join("downstream-check")
            });
            match downstream::check(&downstream::workspace_root(), &dir) {
                Ok(lines) => {
                    for l in lines {
                        println!("{l}");
                    }
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    std::process::exit(1);
                }
            }
        }
        Command::RunAll { out, serial } => {
            let dir = out.unwrap_or_else(experiments::report::run_all_dir);
            let start = Instant::now();
            match experiments::report::run_all(&dir, serial, true) {
                Ok(results) => {
                    let diverged = results.iter().filter(|r| r.summary.j.is_none()).count();
                    println!(
                        "{} scenarios ({diverged} diverged) in {:.1} s; outputs in {}",
                        results.len(),
                        start.elapsed().as_secs_f64(),
                        dir.display()
                    );
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    std::process::exit(1);
                }
            }
        }
    }
}
