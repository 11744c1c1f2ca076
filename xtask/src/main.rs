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
        /// Type-check the scratch crates (`cargo check`) instead of building and running them.
        #[arg(long)]
        check: bool,
        /// Only these crates, comma-separated (default: every library crate).
        #[arg(long)]
        crates: Option<String>,
        /// Also require that a copy of each example naming the user's nalgebra instead of the
        /// crate's re-export fails to compile (shows that the check sees a broken re-export).
        #[arg(long)]
        negative_control: bool,
    },
    /// Opt-in (needs root, slurm-wlm and munge): start a single-node Slurm on localhost, run
    /// a sweep as a job array plus its merge job, compare with the unsharded run, stop Slurm
    /// (slurm/check.sh).
    SlurmCheck {
        /// The sweep file (default: experiments/sweeps/smoke.toml).
        sweep: Option<PathBuf>,
        /// Number of shards (array tasks).
        #[arg(long, default_value_t = 3)]
        shards: usize,
    },
    /// Write the observer study's sweep file (its whole grid) from the study's design in code
    /// (experiments::study::sweep::observer_sweep_toml): run it after the lab's calibration or
    /// the registry change.
    WriteObserverSweep {
        /// Output file (default: experiments/sweeps/observer-study.toml).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Only compare the file with the generated text (exit 1 if it is stale).
        #[arg(long)]
        check: bool,
    },
    /// Calibrate the virtual-lab family against the thesis's §7 evidence and store the result
    /// (experiments/data/lab-calibration.json and experiments/src/lab/calibrated.rs).
    CalibrateLab {
        /// Evaluations of the search (default 1500, the stored result's budget).
        #[arg(long, default_value_t = 1500)]
        budget: usize,
        /// Output JSON, with its tables in Markdown beside it (same name, `.md`); default: the
        /// stored result (then calibrated.rs and the README section are rewritten too).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Only print the reduced-budget fingerprint.
        #[arg(long)]
        fingerprint: bool,
        /// Install a calibration already computed (a JSON written with `--out`) as the stored
        /// result instead of computing one.
        #[arg(long, conflicts_with_all = ["out", "fingerprint"])]
        from: Option<PathBuf>,
        /// Leave the five velocity-mode runs staying up (`velocity-upright`, figures 13–18)
        /// out of the cost (the stored calibration scores them).
        #[arg(long, conflicts_with_all = ["from", "fingerprint"])]
        without_velocity_upright: bool,
        /// Read the static map's and the observer's J as penalties over a window whose first
        /// share W (0 ..= 0.5) is their identification phase (the stored calibration: 0).
        #[arg(long, default_value_t = 0.0, conflicts_with_all = ["from", "fingerprint"])]
        identification_share: f64,
    },
}

fn workspace() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map_or_else(|| PathBuf::from("."), PathBuf::from)
}

/// Largest calibration file read by `--from` (bytes; the stored one is about 0.4 MB).
const MAX_CALIBRATION_BYTES: u64 = 64 << 20;

/// Checks a calibration before it is installed, as a config is checked before it runs: the
/// family's parameter names in order, every vector (the best and the ensemble's) finite and
/// within its parameter's bounds (integers integral), the observer gain finite and > 0, the
/// costs finite.
fn check_calibration(cal: &experiments::calibration::Calibration) -> Result<(), String> {
    use experiments::lab::family::{DIM, PARAMETERS};
    let names: Vec<&str> = PARAMETERS.iter().map(|p| p.name).collect();
    if cal.parameters.len() != DIM || cal.parameters.iter().zip(&names).any(|(a, b)| a != b) {
        return Err(format!(
            "`parameters` lists {} names ({}), the family has {DIM} ({})",
            cal.parameters.len(),
            cal.parameters.join(", "),
            names.join(", ")
        ));
    }
    let check_member = |what: &str, m: &experiments::lab::family::Member| -> Result<(), String> {
        for (x, p) in m.0.iter().zip(PARAMETERS.iter()) {
            let integral = !p.integer || x.fract() == 0.0;
            if !(x.is_finite() && (p.lower..=p.upper).contains(x) && integral) {
                return Err(format!(
                    "{what}: parameter `{}` = {x:e} is outside its bounds [{}, {}]{}",
                    p.name,
                    p.lower,
                    p.upper,
                    if p.integer { " or not an integer" } else { "" }
                ));
            }
        }
        Ok(())
    };
    check_member("best", &cal.best)?;
    for (i, (m, cost)) in cal.ensemble.iter().enumerate() {
        check_member(&format!("ensemble member {i}"), m)?;
        if !cost.is_finite() {
            return Err(format!("ensemble member {i}: cost {cost} is not finite"));
        }
    }
    if !(cal.observer_gain.is_finite() && cal.observer_gain > 0.0) {
        return Err(format!("observer_gain {:e} must be finite and > 0", cal.observer_gain));
    }
    if !cal.best_cost.is_finite() {
        return Err(format!("best_cost {} is not finite", cal.best_cost));
    }
    Ok(())
}

/// Reads and checks a calibration file for `--from` (read capped before parsing).
fn read_calibration(
    path: &std::path::Path,
) -> Result<experiments::calibration::Calibration, String> {
    use std::io::Read as _;
    let at = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .and_then(|f| f.take(MAX_CALIBRATION_BYTES + 1).read_to_end(&mut bytes))
        .map_err(|e| at(&e))?;
    if bytes.len() as u64 > MAX_CALIBRATION_BYTES {
        return Err(at(&format!("larger than {MAX_CALIBRATION_BYTES} bytes")));
    }
    let text = String::from_utf8(bytes).map_err(|e| at(&e))?;
    let cal = experiments::calibration::parse(&text).map_err(|e| at(&e))?;
    check_calibration(&cal).map_err(|e| at(&e))?;
    Ok(cal)
}

/// Writes `cal` as the stored calibration: the JSON, `calibrated.rs` and the README section.
fn install_calibration(cal: &experiments::calibration::Calibration) -> Result<(), String> {
    use experiments::calibration;
    if cal.settings.identification_share != 0.0 {
        return Err(format!(
            "this calibration reads the evidence with identification share {}; the stored \
             calibration keeps SPEC's reading (0)",
            cal.settings.identification_share
        ));
    }
    let root = workspace();
    let json = root.join("experiments/data/lab-calibration.json");
    let rust = root.join("experiments/src/lab/calibrated.rs");
    calibration::write(cal, &json, Some(&rust)).map_err(|e| e.to_string())?;
    let readme_path = root.join("experiments/README.md");
    let readme = std::fs::read_to_string(&readme_path).map_err(|e| e.to_string())?;
    let new = calibration::with_readme_section(&readme, cal)
        .ok_or("experiments/README.md has no lab-calibration markers")?;
    experiments::output::write_atomic(&readme_path, new.as_bytes()).map_err(|e| e.to_string())?;
    println!("installed as {} (+ calibrated.rs, README section)", json.display());
    Ok(())
}

fn calibrate_lab(
    budget: usize,
    out: Option<PathBuf>,
    fingerprint: bool,
    from: Option<PathBuf>,
    velocity_upright: bool,
    identification_share: f64,
) -> Result<(), String> {
    use experiments::calibration;
    let start = Instant::now();
    if let Some(path) = from {
        return install_calibration(&read_calibration(&path)?);
    }
    if fingerprint {
        let fp = calibration::reduced_fingerprint(true).map_err(|e| e.to_string())?;
        println!("reduced fingerprint {fp} in {:.1} s", start.elapsed().as_secs_f64());
        return Ok(());
    }
    let mut settings = calibration::Settings::full(budget);
    settings.velocity_upright_in_cost = velocity_upright;
    settings.identification_share = identification_share;
    if out.as_ref().is_some_and(|p| p.extension().is_some_and(|e| e == "md")) {
        return Err("--out names the JSON; its tables go beside it as .md".to_owned());
    }
    if identification_share != 0.0 && out.is_none() {
        return Err("--identification-share is another reading of the evidence: write it \
                    with --out, the stored calibration keeps SPEC's reading"
            .to_owned());
    }
    // `--out` writes two new files and replaces nothing: refused before hours of computing if
    // either is there already (a user's file, or a link), and written without clobbering.
    if let Some(p) = &out {
        for f in [p.clone(), p.with_extension("md")] {
            if f.symlink_metadata().is_ok() {
                return Err(format!(
                    "{} exists: --out writes new files only (remove it or name another)",
                    f.display()
                ));
            }
        }
    }
    let progress = |line: &str| eprintln!("[{:7.1} s] {line}", start.elapsed().as_secs_f64());
    let mut cal = calibration::calibrate(&settings, true, &progress).map_err(|e| e.to_string())?;
    progress("reduced-budget fingerprint");
    cal.fingerprint_reduced = calibration::reduced_fingerprint(true).map_err(|e| e.to_string())?;
    check_calibration(&cal)?;
    let json = if let Some(p) = out {
        let text = calibration::to_json(&cal).map_err(|e| e.to_string())?;
        experiments::output::write_new(&p, text.as_bytes()).map_err(|e| e.to_string())?;
        // Its tables beside it, as the README's generated section shows the stored one's.
        let md = p.with_extension("md");
        experiments::output::write_new(&md, calibration::markdown(&cal).as_bytes())
            .map_err(|e| e.to_string())?;
        p
    } else {
        install_calibration(&cal)?;
        workspace().join("experiments/data/lab-calibration.json")
    };
    println!(
        "{} evaluations in {:.1} s; best cost {:.3}; written to {}",
        cal.evaluations,
        start.elapsed().as_secs_f64(),
        cal.best_cost,
        json.display()
    );
    for m in &cal.report.j {
        println!(
            "  {:<18} thesis {:.3}  ours {:.3} ± {:.3}  ({:+.1} %)",
            m.method, m.thesis, m.mean, m.se, m.deviation_pct
        );
    }
    println!("  pairs in order: {}/10", cal.report.pairs_in_order);
    for i in &cal.report.evidence {
        println!(
            "  {:<18} {:>10.4} vs {:<8.4} margin {:+.3} {}",
            i.id,
            i.value,
            i.target,
            i.margin,
            if i.met { "met" } else { "MISSED" }
        );
    }
    println!("  observer drift {:.3}", cal.observer_drift);
    for h in &cal.held_out {
        println!(
            "  held out {:<18} predicted {:.3} ± {:.3} ({:+.1} %)",
            h.method, h.predicted, h.se, h.error_pct
        );
    }
    Ok(())
}

fn write_observer_sweep(out: Option<PathBuf>, check: bool) -> Result<(), String> {
    let path = out.unwrap_or_else(|| workspace().join("experiments/sweeps/observer-study.toml"));
    let design = experiments::study::StudyDesign::full();
    let text =
        experiments::study::sweep::observer_sweep_toml(&design).map_err(|e| e.to_string())?;
    if check {
        let file =
            std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        if file != text {
            return Err(format!(
                "{} is stale: run `cargo xtask write-observer-sweep`",
                path.display()
            ));
        }
        println!("{} is the generated file", path.display());
        return Ok(());
    }
    // Checked before it is written: the file must be a valid sweep of valid cells.
    let sweep = experiments::sweep::Sweep::parse(&text, &path).map_err(|e| e.to_string())?;
    experiments::output::write_atomic(&path, text.as_bytes()).map_err(|e| e.to_string())?;
    println!("{} cells ({}) written to {}", sweep.len(), sweep.hash(), path.display());
    Ok(())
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
        Command::DownstreamCheck { dir, check, crates, negative_control } => {
            let dir = dir.unwrap_or_else(|| {
                downstream::workspace_root().join("target").join("downstream-check")
            });
            let options =
                downstream::Options::select(crates.as_deref()).map(|crates| downstream::Options {
                    crates,
                    mode: if check {
                        downstream::Mode::Check
                    } else {
                        downstream::Mode::BuildAndRun
                    },
                    negative_control,
                });
            match options.and_then(|o| downstream::check(&downstream::workspace_root(), &dir, &o)) {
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
        Command::SlurmCheck { sweep, shards } => {
            let manifest = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
            let root = manifest.parent().map_or_else(|| manifest.clone(), PathBuf::from);
            let mut check = std::process::Command::new("bash");
            check.arg(root.join("slurm").join("check.sh"));
            check.arg(sweep.unwrap_or_else(|| root.join("experiments/sweeps/smoke.toml")));
            let status = check.arg(shards.to_string()).status();
            std::process::exit(status.map_or_else(
                |e| {
                    eprintln!("error: cannot run slurm/check.sh: {e}");
                    1
                },
                |s| s.code().unwrap_or(1),
            ));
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
        Command::WriteObserverSweep { out, check } => {
            if let Err(e) = write_observer_sweep(out, check) {
                eprintln!("error: {e}");
                std::process::exit(1);
            }
        }
        Command::CalibrateLab {
            budget,
            out,
            fingerprint,
            from,
            without_velocity_upright,
            identification_share,
        } => {
            let velocity_upright = !without_velocity_upright;
            if let Err(e) = calibrate_lab(
                budget,
                out,
                fingerprint,
                from,
                velocity_upright,
                identification_share,
            ) {
                eprintln!("error: {e}");
                std::process::exit(1);
            }
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)] // Tests may unwrap.
mod tests {
    use super::*;

    /// The `#[path = "..."]` files an `integration.rs` declares as modules.
    fn declared_modules(integration: &str) -> Vec<String> {
        integration
            .lines()
            .filter_map(|l| l.trim().strip_prefix("#[path = \"")?.strip_suffix("\"]"))
            .map(String::from)
            .collect()
    }

    /// Issue 29: a crate with `autotests = false` runs only the files its
    /// `tests/integration.rs` declares, so a new file of `tests/` would be silently skipped.
    #[test]
    fn every_test_file_is_in_its_crates_integration_binary() {
        let root = downstream::workspace_root();
        let mut consolidated = Vec::new();
        for entry in std::fs::read_dir(&root).unwrap() {
            let dir = entry.unwrap().path();
            let Ok(manifest) = std::fs::read_to_string(dir.join("Cargo.toml")) else {
                continue;
            };
            if !manifest.lines().any(|l| l.trim() == "autotests = false") {
                continue;
            }
            let tests = dir.join("tests");
            let integration = std::fs::read_to_string(tests.join("integration.rs"))
                .unwrap_or_else(|e| panic!("{}: autotests = false but {e}", dir.display()));
            assert!(
                manifest.contains("name = \"integration\"\npath = \"tests/integration.rs\""),
                "{}: no [[test]] for tests/integration.rs",
                dir.display()
            );
            let declared = declared_modules(&integration);
            let mut files: Vec<String> = std::fs::read_dir(&tests)
                .unwrap()
                .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .filter(|f| {
                    std::path::Path::new(f).extension().is_some_and(|e| e == "rs")
                        && f != "integration.rs"
                })
                .collect();
            files.sort();
            for f in &files {
                assert!(
                    declared.contains(f),
                    "{}/tests/{f} is not declared in tests/integration.rs (`#[path = \"{f}\"] \
                     mod ...;`): with autotests = false it would never run",
                    dir.display()
                );
            }
            for d in &declared {
                assert!(
                    files.contains(d),
                    "{}: integration.rs declares a missing {d}",
                    dir.display()
                );
            }
            consolidated.push(dir.file_name().unwrap().to_string_lossy().into_owned());
        }
        consolidated.sort();
        assert_eq!(
            consolidated,
            [
                "control",
                "estimation",
                "experiments",
                "friction-models",
                "furuta-dynamics",
                "observers"
            ]
        );
        // The parser sees what it must.
        assert_eq!(
            declared_modules("#[cfg(feature = \"cli\")]\n#[path = \"cli.rs\"]\nmod cli;\n"),
            ["cli.rs"]
        );
    }

    #[test]
    fn the_stored_calibration_passes_and_tampered_ones_are_refused() {
        use experiments::calibration as calibrate;
        let cal = calibrate::parse(calibrate::STORED).unwrap();
        check_calibration(&cal).unwrap();
        let mut bad = cal.clone();
        bad.best.0[0] = -1e300;
        assert!(check_calibration(&bad).unwrap_err().contains("outside its bounds"));
        let mut bad = cal.clone();
        bad.best.0[3] = f64::NAN;
        assert!(check_calibration(&bad).is_err());
        let mut bad = cal.clone();
        bad.observer_gain = -5.0;
        assert!(check_calibration(&bad).unwrap_err().contains("observer_gain"));
        let mut bad = cal.clone();
        bad.parameters.truncate(2);
        assert!(check_calibration(&bad).unwrap_err().contains("2 names"));
        let mut bad = cal.clone();
        if let Some((m, _)) = bad.ensemble.first_mut() {
            m.0[1] = 1e300;
            assert!(check_calibration(&bad).unwrap_err().contains("ensemble member 0"));
        }
        // Read capped and checked: a file that is not a calibration, or too large.
        let dir = std::env::temp_dir().join(format!("xtask-cal-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("cal.json");
        let stored = calibrate::STORED;
        let i = stored.find("\"best\": [").unwrap() + 9;
        let j = i + stored[i..].find(',').unwrap();
        std::fs::write(&f, format!("{} -1e300{}", &stored[..i], &stored[j..])).unwrap();
        assert!(read_calibration(&f).unwrap_err().contains("outside its bounds"));
        std::fs::write(&f, stored).unwrap();
        assert!(read_calibration(&f).is_ok());
        #[cfg(target_os = "linux")]
        assert!(
            read_calibration(std::path::Path::new("/dev/zero")).unwrap_err().contains("larger")
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}
