//! `cargo xtask downstream-check`: each library crate used alone by a downstream crate.
//!
//! For every library crate a scratch package is generated in a scratch workspace: it depends
//! on that crate alone (by path) and on a *different* nalgebra version than the workspace's
//! (the one `cargo add nalgebra` picks today), and its `main` is the first Rust example of
//! the crate's README, which names the linear-algebra types through the crate's re-export
//! (`estimation::nalgebra::Vector2`). The packages are built and run; any failure is an error.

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

fn scratch_package(root: &Path, workspace: &Path, krate: &str) -> Result<String, String> {
    let readme = std::fs::read_to_string(workspace.join(krate).join("README.md"))
        .map_err(|e| format!("{krate}/README.md: {e}"))?;
    let mut code = first_rust_example(&readme)
        .ok_or_else(|| format!("{krate}/README.md has no ```rust example"))?;
    if !code.contains("fn main") {
        return Err(format!("{krate}/README.md: the first example has no fn main"));
    }
    // The user's own nalgebra, a different version, beside the crate's re-export.
    code.push_str(
        "\n/// The downstream crate's own linear algebra (another nalgebra version).\n\
         #[allow(dead_code)]\nfn own_nalgebra() -> f64 {\n    nalgebra::Vector2::new(3.0_f64, 4.0).norm()\n}\n",
    );
    let name = format!("downstream-{krate}");
    let dir = root.join(&name);
    std::fs::create_dir_all(dir.join("src")).map_err(|e| format!("{}: {e}", dir.display()))?;
    let manifest = format!(
        "[package]\nname = \"{name}\"\nversion = \"0.0.0\"\nedition = \"2024\"\npublish = false\n\n\
         [dependencies]\n{krate} = {{ path = {:?} }}\nnalgebra = \"{USER_NALGEBRA}\"\n",
        workspace.join(krate).display().to_string()
    );
    write(&dir.join("Cargo.toml"), &manifest)?;
    write(&dir.join("src").join("main.rs"), &code)?;
    Ok(name)
}

/// Writes a scratch file atomically (never through a planted link).
fn write(path: &Path, text: &str) -> Result<(), String> {
    experiments::output::write_atomic(path, text.as_bytes()).map_err(|e| e.to_string())
}

/// Generates the scratch workspace under `root`, builds and runs every package. `root` is an
/// output folder of ours ([`experiments::outdir::OwnedDir`]: checked, locked, absent, empty
/// or carrying our marker), so `--dir ~/project` cannot overwrite a user's `Cargo.toml`.
///
/// # Errors
/// A README without an example, a failed build or a failed run, with cargo's output; a
/// `root` that is not ours.
pub fn check(workspace: &Path, root: &Path) -> Result<Vec<String>, String> {
    let owned = experiments::outdir::OwnedDir::open(root).map_err(|e| e.to_string())?;
    let root = owned.path();
    let mut members = Vec::new();
    for krate in CRATES {
        members.push(scratch_package(root, workspace, krate)?);
    }
    let mut manifest = String::from("[workspace]\nresolver = \"3\"\nmembers = [");
    for m in &members {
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
    let mut tree: Vec<String> =
        run(&["tree", "-p", "downstream-estimation", "-e", "normal", "--prefix", "none"])
            .unwrap_or_default()
            .lines()
            .filter(|l| l.starts_with("nalgebra v"))
            .map(|l| l.split_whitespace().take(2).collect::<Vec<_>>().join(" "))
            .collect();
    tree.sort();
    tree.dedup();
    run(&["build", "--workspace"])?;
    let mut report = Vec::new();
    for m in &members {
        run(&["run", "-q", "-p", m])?;
        report.push(format!("{m}: built and ran"));
    }
    report.push(format!("nalgebra versions in downstream-estimation: {}", tree.join(", ")));
    Ok(report)
}

/// The workspace root (the parent of xtask's manifest folder).
pub fn workspace_root() -> PathBuf {
    let manifest = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    manifest.parent().map_or(manifest.clone(), Path::to_path_buf)
}
