//! `cargo xtask downstream-check`: each library crate used alone by a downstream crate.
//!
//! For every library crate a scratch package is generated in a scratch workspace: it depends
//! on that crate alone (by path) and on a *different* nalgebra version than the workspace's
//! (the one `cargo add nalgebra` picks today), and its `main` is the first Rust example of
//! the crate's README, which names the linear-algebra types through the crate's re-export
//! (`estimation::nalgebra::Vector2`). The packages are built and run; any failure is an error.
//!
//! `--check` type-checks instead (`cargo check`: what a clash of nalgebra versions breaks is
//! the compile, which the check sees; the README examples themselves run as doctests), and
//! `--crates` picks a subset: the test suite runs `--check --crates furuta-dynamics
//! --negative-control` (seconds, not minutes). The negative control is a copy of each chosen
//! example with the crate's re-export (`furuta_dynamics::nalgebra::`) replaced by the user's
//! own `nalgebra::`: it must fail to compile (mismatched types), which shows that the check
//! would catch a re-export that no longer matches the crate's own nalgebra.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The library crates and the features a downstream user would start with (none).
pub const CRATES: [&str; 5] =
    ["friction-models", "furuta-dynamics", "estimation", "observers", "control"];

/// The nalgebra version the scratch crates depend on directly (not the workspace's).
pub const USER_NALGEBRA: &str = "0.35";

/// The first ```rust block of a README, hidden-line markers (`# `) removed.
pub fn first_rust_example(readme: &str) -> Option<String> {
    let mut lines = readme.lines();
    lines.by_ref().find(|l| l.trim_start().starts_with("```rust"))?;
    let mut code = String::new();
    for line in lines {
        if line.trim_start().starts_with("```") {
            return Some(code);
        }
        let line = line.strip_prefix("# ").unwrap_or(if line == "#" { "" } else { line });
        code.push_str(line);
        code.push('\n');
    }
    None
}

/// How far the check goes with each scratch package.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// `cargo build` and `cargo run` of every package (the full check).
    BuildAndRun,
    /// `cargo check` only: the type-check where a clash of nalgebra versions shows.
    Check,
}

/// What [`check`] does.
#[derive(Debug, Clone)]
pub struct Options {
    /// The crates to check (a subset of [`CRATES`], in that order).
    pub crates: Vec<String>,
    /// Build and run, or type-check only.
    pub mode: Mode,
    /// Also generate, for each chosen crate whose example names the crate's nalgebra
    /// re-export, a copy that names the user's nalgebra instead, and require that it fails.
    pub negative_control: bool,
}

impl Options {
    /// Every crate, built and run, no negative control: the full check.
    pub fn full() -> Self {
        Self {
            crates: CRATES.iter().map(|c| (*c).to_string()).collect(),
            mode: Mode::BuildAndRun,
            negative_control: false,
        }
    }

    /// Parses `--crates a,b` (empty: every crate); an unknown crate is an error.
    ///
    /// # Errors
    /// A name that is not one of [`CRATES`].
    pub fn select(list: Option<&str>) -> Result<Vec<String>, String> {
        let Some(list) = list else {
            return Ok(Self::full().crates);
        };
        let wanted: Vec<&str> = list.split(',').map(str::trim).filter(|c| !c.is_empty()).collect();
        if let Some(bad) = wanted.iter().find(|w| !CRATES.contains(w)) {
            return Err(format!("unknown crate {bad:?} (one of {})", CRATES.join(", ")));
        }
        if wanted.is_empty() {
            return Err("--crates names no crate".into());
        }
        Ok(CRATES.iter().filter(|c| wanted.contains(c)).map(|c| (*c).to_string()).collect())
    }
}

/// The README example of `krate`, with a `fn main`.
fn readme_example(workspace: &Path, krate: &str) -> Result<String, String> {
    let readme = std::fs::read_to_string(workspace.join(krate).join("README.md"))
        .map_err(|e| format!("{krate}/README.md: {e}"))?;
    let code = first_rust_example(&readme)
        .ok_or_else(|| format!("{krate}/README.md has no ```rust example"))?;
    if !code.contains("fn main") {
        return Err(format!("{krate}/README.md: the first example has no fn main"));
    }
    Ok(code)
}

/// The example with the crate's nalgebra re-export replaced by the user's own nalgebra, or
/// `None` if the example does not name the re-export.
pub fn without_reexport(code: &str, krate: &str) -> Option<String> {
    let reexport = format!("{}::nalgebra::", krate.replace('-', "_"));
    code.contains(&reexport).then(|| code.replace(&reexport, "nalgebra::"))
}

fn scratch_package(
    root: &Path,
    workspace: &Path,
    krate: &str,
    name: &str,
    mut code: String,
) -> Result<(), String> {
    // The user's own nalgebra, a different version, beside the crate's re-export.
    code.push_str(
        "\n/// The downstream crate's own linear algebra (another nalgebra version).\n\
         #[allow(dead_code)]\nfn own_nalgebra() -> f64 {\n    nalgebra::Vector2::new(3.0_f64, 4.0).norm()\n}\n",
    );
    let dir = root.join(name);
    std::fs::create_dir_all(dir.join("src")).map_err(|e| format!("{}: {e}", dir.display()))?;
    let manifest = format!(
        "[package]\nname = \"{name}\"\nversion = \"0.0.0\"\nedition = \"2024\"\npublish = false\n\n\
         [dependencies]\n{krate} = {{ path = {:?} }}\nnalgebra = \"{USER_NALGEBRA}\"\n",
        workspace.join(krate).display().to_string()
    );
    write(&dir.join("Cargo.toml"), &manifest)?;
    write(&dir.join("src").join("main.rs"), &code)
}

/// Writes a scratch file atomically (never through a planted link).
fn write(path: &Path, text: &str) -> Result<(), String> {
    experiments::output::write_atomic(path, text.as_bytes()).map_err(|e| e.to_string())
}

/// Generates the scratch workspace under `root`, builds and runs (or checks) every chosen
/// package. `root` is an output folder of ours ([`experiments::outdir::OwnedDir`]: checked,
/// locked, absent, empty or carrying our marker), so `--dir ~/project` cannot overwrite a
/// user's `Cargo.toml`.
///
/// # Errors
/// A README without an example, a failed build, check or run, with cargo's output; a
/// negative control that compiles (or fails for another reason than mismatched types); a
/// `root` that is not ours.
pub fn check(workspace: &Path, root: &Path, options: &Options) -> Result<Vec<String>, String> {
    let owned = experiments::outdir::OwnedDir::open(root).map_err(|e| e.to_string())?;
    let root = owned.path();
    let mut members = Vec::new();
    let mut controls = Vec::new();
    for krate in &options.crates {
        let code = readme_example(workspace, krate)?;
        if options.negative_control
            && let Some(broken) = without_reexport(&code, krate)
        {
            let name = format!("downstream-{krate}-broken");
            scratch_package(root, workspace, krate, &name, broken)?;
            controls.push(name);
        }
        let name = format!("downstream-{krate}");
        scratch_package(root, workspace, krate, &name, code)?;
        members.push(name);
    }
    if options.negative_control && controls.is_empty() {
        return Err("--negative-control: no chosen crate's example names its nalgebra re-export \
                    (furuta-dynamics, estimation and control do)"
            .into());
    }
    let mut manifest = String::from("[workspace]\nresolver = \"3\"\nmembers = [");
    for m in members.iter().chain(&controls) {
        let _ = write!(manifest, "\"{m}\", ");
    }
    manifest.push_str("]\n");
    write(&root.join("Cargo.toml"), &manifest)?;
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let run = |args: &[&str]| -> Result<String, String> {
        let out = Command::new(&cargo)
            .args(args)
            .current_dir(root)
            .env("CARGO_TARGET_DIR", root.join("target"))
            .env_remove("RUSTFLAGS")
            .output()
            .map_err(|e| format!("cannot run cargo: {e}"))?;
        let text = format!(
            "{}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
        if out.status.success() {
            Ok(text)
        } else {
            Err(format!("cargo {}:\n{text}", args.join(" ")))
        }
    };
    let mut packages: Vec<&str> = Vec::new();
    for m in &members {
        packages.extend(["-p", m]);
    }
    let verb = match options.mode {
        Mode::BuildAndRun => "build",
        Mode::Check => "check",
    };
    run(&[&[verb], packages.as_slice()].concat())?;
    let mut report = Vec::new();
    for m in &members {
        if options.mode == Mode::BuildAndRun {
            run(&["run", "-q", "-p", m])?;
            report.push(format!("{m}: built and ran"));
        } else {
            report.push(format!("{m}: checked"));
        }
    }
    for m in &members {
        let mut tree: Vec<String> = run(&["tree", "-p", m, "-e", "normal", "--prefix", "none"])
            .unwrap_or_default()
            .lines()
            .filter(|l| l.starts_with("nalgebra v"))
            .map(|l| l.split_whitespace().take(2).collect::<Vec<_>>().join(" "))
            .collect();
        tree.sort();
        tree.dedup();
        report.push(format!("nalgebra versions in {m}: {}", tree.join(", ")));
    }
    for c in &controls {
        match run(&["check", "-p", c]) {
            Ok(_) => {
                return Err(format!(
                    "negative control {c} compiled: the user's nalgebra and the crate's are \
                     the same types, so this check could not see a broken re-export"
                ));
            }
            // E0308: mismatched types (the user's nalgebra type where the crate's is meant).
            Err(text) if text.contains("E0308") => {
                report.push(format!("{c}: rejected as it must be (mismatched nalgebra types)"));
            }
            Err(text) => return Err(format!("negative control {c} failed otherwise:\n{text}")),
        }
    }
    Ok(report)
}

/// The workspace root (the parent of xtask's manifest folder).
pub fn workspace_root() -> PathBuf {
    let manifest = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    manifest.parent().map_or(manifest.clone(), Path::to_path_buf)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // Tests may unwrap.
mod tests {
    use super::*;

    #[test]
    fn the_negative_control_names_the_users_nalgebra() {
        let code = "use furuta_dynamics::nalgebra::Vector4;\nlet q: furuta_dynamics::nalgebra::Vector4<f64>;\n";
        assert_eq!(
            without_reexport(code, "furuta-dynamics").unwrap(),
            "use nalgebra::Vector4;\nlet q: nalgebra::Vector4<f64>;\n"
        );
        assert_eq!(without_reexport("use friction_models::LuGreParams;", "friction-models"), None);
    }

    #[test]
    fn crates_are_selected_in_their_order_and_unknown_ones_refused() {
        assert_eq!(Options::select(None).unwrap(), CRATES.to_vec());
        assert_eq!(
            Options::select(Some("control, friction-models")).unwrap(),
            ["friction-models", "control"]
        );
        assert!(Options::select(Some("nalgebra")).unwrap_err().contains("unknown crate"));
        assert!(Options::select(Some(",")).is_err());
    }
}
