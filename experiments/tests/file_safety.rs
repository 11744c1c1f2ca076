//! Issue 26: no command deletes, overwrites or writes through what it did not create, and no
//! sweep result silently differs from its plan. Foreign folders (a user's `results.old-2024/`,
//! a folder with their `summary.json` beside `thesis.tex`, their `cells.csv`, their
//! `DIR.lock`), symbolic links, a held lock, tampered shards, broken pipes, unbounded numbers
//! and reads, misleading messages.
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests may unwrap.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use experiments::ExperimentError;
use experiments::sweep::merge::merge;
use experiments::sweep::{RunOptions, Sweep, run_shard};

/// Four cells of 0.2 s each (a few hundred milliseconds in all).
const TINY: &str = r#"[sweep]
name = "tiny"
seeds = [1, 2]
horizon = 0.2
identification_horizon = 0.2
outputs = ["status", "J"]

[template]
scenario = "sim-nofric-pos"

[[factor]]
name = "h"
path = "sample_period"
levels = [0.005, 0.01]
"#;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("furuta-safety-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).unwrap();
    fs::canonicalize(d).unwrap()
}

fn tiny(root: &Path) -> (PathBuf, Sweep) {
    let file = root.join("tiny.toml");
    fs::write(&file, TINY).unwrap();
    let sweep = Sweep::load(&file).unwrap();
    (file, sweep)
}

fn run(
    sweep: &Sweep,
    shard: &str,
    out: &Path,
) -> experiments::Result<experiments::sweep::RunReport> {
    run_shard(sweep, &RunOptions::new(shard.parse().unwrap(), out))
}

fn copy_dir(from: &Path, to: &Path) {
    let _ = fs::remove_dir_all(to);
    fs::create_dir_all(to).unwrap();
    for e in fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        fs::copy(e.path(), to.join(e.file_name())).unwrap();
    }
}

fn furuta_in(dir: &Path, args: &[&str]) -> (i32, String, String) {
    let out =
        Command::new(env!("CARGO_BIN_EXE_furuta")).current_dir(dir).args(args).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Rewrites a shard's manifest so its checksum is that of its (edited) `cells.csv`.
fn reseal(dir: &Path) {
    let cells = fs::read(dir.join("cells.csv")).unwrap();
    let path = dir.join("manifest.json");
    let mut m: serde_json::Value = serde_json::from_slice(&fs::read(&path).unwrap()).unwrap();
    m["cells_sha256"] = experiments::sweep::output::sha256_hex(&cells).into();
    fs::write(&path, format!("{}\n", serde_json::to_string_pretty(&m).unwrap())).unwrap();
}

fn edit(path: &Path, from: &str, to: &str) {
    let text = fs::read_to_string(path).unwrap();
    assert!(text.contains(from), "{from} not in {}", path.display());
    fs::write(path, text.replacen(from, to, 1)).unwrap();
}

/// An edit of a shard's copy, whether its checksum is redone, the words of the refusal.
type Case = (fn(&Path), bool, &'static str);

#[test]
fn tampered_shards_are_refused_and_true_ones_merge_to_the_unsharded_bytes() {
    let root = tmp("tamper");
    let (_, sweep) = tiny(&root);
    let full = root.join("full");
    run(&sweep, "1/1", &full).unwrap();
    let (s1, s2) = (root.join("s1"), root.join("s2"));
    run(&sweep, "1/2", &s1).unwrap();
    run(&sweep, "2/2", &s2).unwrap();
    let bad = root.join("bad");
    // (edit of the copy of shard 1, reseal the checksum?, expected words of the refusal)
    let cases: [Case; 6] = [
        (|d| edit(&d.join("cells.csv"), "\n1,0.005,1,", "\n1,0.0050,1,"), false, "checksum"),
        (|d| edit(&d.join("cells.csv"), "\n1,0.005,1,", "\n1,0.0050,1,"), true, "not the plan's"),
        (|d| edit(&d.join("cells.csv"), "\n1,0.005,1,", "\n1,0.005,7,"), true, "not the plan's"),
        (|d| edit(&d.join("cells.csv"), "\n1,0.005,1,ok", "\n1,0.005,1,banana"), true, "banana"),
        (|d| edit(&d.join("cells.csv"), "\n1,0.005,1,", "\n01,0.005,1,"), true, "canonical"),
        (|d| edit(&d.join("manifest.json"), "0.005", "0.006"), false, "hashes to"),
    ];
    for (i, (tamper, seal, words)) in cases.into_iter().enumerate() {
        copy_dir(&s1, &bad);
        tamper(&bad);
        if seal {
            reseal(&bad);
        }
        let out = root.join(format!("merged-{i}"));
        let e = merge(&[bad.clone(), s2.clone()], &out).unwrap_err().to_string();
        assert!(e.contains(words), "case {i}: {e}");
        assert!(!out.exists(), "case {i}: a refused merge created its output");
    }
    let merged = root.join("merged");
    let report = merge(&[s2.clone(), s1.clone()], &merged).unwrap();
    assert_eq!((report.cells, report.failed), (4, 0));
    for f in ["cells.csv", "manifest.json"] {
        assert_eq!(fs::read(merged.join(f)).unwrap(), fs::read(full.join(f)).unwrap(), "{f}");
    }
    let _ = fs::remove_dir_all(&root);
}

#[test]
fn foreign_folders_links_and_held_locks_are_never_written() {
    let root = tmp("foreign");
    let (_, sweep) = tiny(&root);
    let (s1, s2) = (root.join("s1"), root.join("s2"));
    run(&sweep, "1/2", &s1).unwrap();
    run(&sweep, "2/2", &s2).unwrap();
    // A user's folder with their own cells.csv and manifest.json.
    let theirs = root.join("theirs");
    fs::create_dir(&theirs).unwrap();
    fs::write(theirs.join("cells.csv"), b"mine").unwrap();
    fs::write(theirs.join("manifest.json"), b"mine").unwrap();
    assert!(merge(&[s1.clone(), s2.clone()], &theirs).is_err());
    assert!(run(&sweep, "1/1", &theirs).is_err());
    assert_eq!(fs::read(theirs.join("cells.csv")).unwrap(), b"mine");
    assert_eq!(fs::read(theirs.join("manifest.json")).unwrap(), b"mine");
    // A second shard into the first one's folder, and any run into a locked folder.
    let e = run(&sweep, "2/2", &s1).unwrap_err().to_string();
    assert!(e.contains("holds shard 1/2"), "{e}");
    let held = experiments::outdir::OwnedDir::open(&s2).unwrap();
    assert!(matches!(run(&sweep, "2/2", &s2), Err(ExperimentError::OutputLocked { .. })));
    assert!(matches!(
        merge(&[s1.clone(), s2.clone()], &s2),
        Err(ExperimentError::OutputLocked { .. })
    ));
    drop(held);
    assert!(run(&sweep, "2/2", &s2).unwrap().complete);
    // A user's DIR.lock is neither taken over nor removed.
    let locked = root.join("locked");
    fs::write(root.join("locked.lock"), b"do not touch").unwrap();
    assert!(run(&sweep, "1/1", &locked).is_err());
    assert_eq!(fs::read(root.join("locked.lock")).unwrap(), b"do not touch");
    #[cfg(unix)]
    {
        // A symbolic link as --out, and a planted link where a temporary or output goes.
        let real = root.join("real");
        fs::create_dir(&real).unwrap();
        let link = root.join("link");
        std::os::unix::fs::symlink(&real, &link).unwrap();
        assert!(run(&sweep, "1/1", &link).is_err());
        assert!(merge(&[s1.clone(), s2.clone()], &link).is_err());
        assert!(fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
        assert_eq!(fs::read_dir(&real).unwrap().count(), 0);
        let victim = root.join("victim.txt");
        fs::write(&victim, b"precious").unwrap();
        let merged = root.join("merged");
        merge(&[s1.clone(), s2.clone()], &merged).unwrap();
        fs::remove_file(merged.join("cells.csv")).unwrap();
        std::os::unix::fs::symlink(&victim, merged.join("cells.csv")).unwrap();
        merge(&[s1.clone(), s2.clone()], &merged).unwrap();
        assert_eq!(fs::read(&victim).unwrap(), b"precious");
        assert!(!fs::symlink_metadata(merged.join("cells.csv")).unwrap().file_type().is_symlink());
    }
    let _ = fs::remove_dir_all(&root);
}

#[test]
fn sweep_files_refuse_reserved_columns_and_huge_plans_at_once() {
    let parse = |text: &str| Sweep::parse(text, Path::new("s.toml")).map(|_| ()).unwrap_err();
    for name in ["status", "reason", "id", "J", "cell", "seed"] {
        let text = TINY.replace("name = \"h\"", &format!("name = \"{name}\""));
        let e = parse(&text).to_string();
        assert!(e.contains("not a column of cells.csv"), "{name}: {e}");
    }
    let start = Instant::now();
    let many = vec!["1"; 200_000].join(", ");
    let e = parse(&TINY.replace("[0.005, 0.01]", &format!("[{many}]")));
    assert!(e.to_string().contains("more than the limit"), "{e}");
    let seeds = vec!["1"; 300_000].join(",");
    let e = parse(&TINY.replace("seeds = [1, 2]", &format!("seeds = [{seeds}]")));
    assert!(e.to_string().contains("more than the limit"), "{e}");
    let e = parse(&TINY.replace("seeds = [1, 2]", "seeds = { first = 0, count = 1000000 }"));
    assert!(e.to_string().contains("limit"), "{e}");
    assert!(start.elapsed().as_secs_f64() < 5.0, "{:?}", start.elapsed());
    // An unknown template key is placed at its own line, not at `[template]`.
    let text = TINY.replace(
        "scenario = \"sim-nofric-pos\"\n",
        "scenario = \"sim-nofric-pos\"\nfrobnicate = 1\n",
    );
    let line = text.lines().position(|l| l.starts_with("frobnicate")).unwrap() + 1;
    let e = Sweep::parse(&text, Path::new("s.toml")).and_then(|s| s.validate()).unwrap_err();
    assert!(e.to_string().starts_with(&format!("s.toml:{line}:1:")), "{e}");
}

#[test]
fn the_cli_checks_its_numbers_out_and_inputs_before_computing() {
    let root = tmp("cli");
    let (file, _) = tiny(&root);
    let file = file.to_str().unwrap();
    let out = root.join("o");
    let out = out.to_str().unwrap();
    for (flag, value, words) in
        [("--checkpoint-secs", "1e20", "checkpoint-secs"), ("--threads", "20000", "threads")]
    {
        let (code, _, err) = furuta_in(&root, &["sweep", "run", file, "--out", out, flag, value]);
        assert_eq!(code, 1, "{err}");
        assert!(err.contains(words) && !err.contains("panicked"), "{err}");
    }
    // Reads are capped: /dev/zero fails at once.
    #[cfg(target_os = "linux")]
    for args in [&["run", "--config", "/dev/zero"][..], &["sweep", "plan", "/dev/zero"]] {
        let start = Instant::now();
        let (code, _, err) = furuta_in(&root, args);
        assert_eq!(code, 1, "{err}");
        assert!(err.contains("larger than 1048576 bytes"), "{err}");
        assert!(start.elapsed().as_secs_f64() < 5.0);
    }
    // A position that is unknown is not printed as 0:0.
    let big = root.join("big50.toml");
    fs::write(&big, "#".repeat(1_100_000)).unwrap();
    let (code, _, err) = furuta_in(&root, &["run", "--config", big.to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(err.contains("big50.toml: file larger") && !err.contains(":0:0"), "{err}");
    // No ids is a usage error, not "parameter `ids` = 0".
    let (code, _, err) = furuta_in(&root, &["run"]);
    assert_eq!(code, 2, "{err}");
    assert!(!err.contains("= 0"), "{err}");
    // `.`, `a/missing/..` and the working directory's parent fail before the 20 s run.
    for bad in [".", "a/missing/..", ".."] {
        let start = Instant::now();
        let (code, _, err) = furuta_in(&root, &["run", "lab-dahl-observer-pos", "--out", bad]);
        assert_eq!(code, 1, "{bad}: {err}");
        assert!(start.elapsed().as_secs_f64() < 5.0, "{bad}");
    }
    // An id whose files would be another scenario's.
    let cfg = root.join("c.toml");
    let spec = experiments::registry::find("sim-nofric-pos").unwrap();
    let text = experiments::config::to_toml(&spec).unwrap();
    fs::write(
        &cfg,
        text.replacen("id = \"sim-nofric-pos\"", "id = \"sim-nofric-pos-identification\"", 1),
    )
    .unwrap();
    let (code, _, err) =
        furuta_in(&root, &["run", "sim-nofric-pos", "--config", cfg.to_str().unwrap()]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("-identification"), "{err}");
    let _ = fs::remove_dir_all(&root);
}

#[test]
fn run_keeps_a_users_look_alike_folders() {
    let root = tmp("lookalike");
    let results = root.join("results");
    let old = root.join("results.old-2024");
    fs::create_dir(&old).unwrap();
    fs::write(old.join("notes.txt"), b"keep").unwrap();
    let staging = root.join("results.staging-1");
    fs::create_dir(&staging).unwrap();
    for _ in 0..2 {
        let (code, _, err) = furuta_in(
            &root,
            &["run", "sim-nofric-pos", "--no-figures", "--out", results.to_str().unwrap()],
        );
        assert_eq!(code, 0, "{err}");
    }
    assert!(old.join("notes.txt").exists() && staging.exists());
    // The default folder is the working directory's, not a path baked in at build time.
    let (code, stdout, err) = furuta_in(&root, &["run", "sim-nofric-pos", "--no-figures"]);
    assert_eq!(code, 0, "{err}");
    assert!(root.join("target/furuta-run/sim-nofric-pos.csv").exists(), "{stdout}");
    // A folder holding a summary.json beside the user's thesis is not ours.
    let thesis = root.join("thesis");
    fs::create_dir_all(thesis.join("src")).unwrap();
    fs::write(thesis.join("summary.json"), b"{}").unwrap();
    fs::write(thesis.join("thesis.tex"), b"precious").unwrap();
    let (code, _, err) =
        furuta_in(&root, &["run", "sim-nofric-pos", "--out", thesis.to_str().unwrap()]);
    assert_eq!(code, 1, "{err}");
    assert!(thesis.join("thesis.tex").exists() && thesis.join("src").exists());
    #[cfg(unix)]
    {
        let link = root.join("link");
        std::os::unix::fs::symlink(&results, &link).unwrap();
        let (code, _, err) =
            furuta_in(&root, &["run", "sim-nofric-pos", "--out", link.to_str().unwrap()]);
        assert_eq!(code, 1, "{err}");
        assert!(err.contains("symbolic link"), "{err}");
        assert!(fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
    }
    let _ = fs::remove_dir_all(&root);
}

/// Every subcommand ends quietly when its reader has gone (a pipe into `true`): exit 0 (or
/// the conventional 141), never a panic.
#[cfg(unix)]
#[test]
fn every_subcommand_ends_quietly_on_a_closed_pipe() {
    let root = tmp("pipe");
    let (file, sweep) = tiny(&root);
    let (s1, s2) = (root.join("s1"), root.join("s2"));
    run(&sweep, "1/2", &s1).unwrap();
    run(&sweep, "2/2", &s2).unwrap();
    let bin = env!("CARGO_BIN_EXE_furuta");
    let f = file.to_str().unwrap();
    let full = root.join("full");
    let merged = root.join("m");
    let cases: [Vec<&str>; 6] = [
        vec!["sweep", "plan", f],
        vec!["sweep", "run", f, "--quiet", "--out", full.to_str().unwrap()],
        vec![
            "sweep",
            "merge",
            s1.to_str().unwrap(),
            s2.to_str().unwrap(),
            "--out",
            merged.to_str().unwrap(),
        ],
        vec!["list"],
        vec!["design", "--mode", "position"],
        vec!["spec", "sim-nofric-pos"],
    ];
    for args in cases {
        // The reader exits before the command writes (it sleeps first), so every write of
        // the command's standard output meets a closed pipe.
        let out = Command::new("bash")
            .arg("-c")
            .arg(r#"set -o pipefail; (sleep 0.3; exec "$@") | true"#)
            .arg("bash")
            .arg(bin)
            .args(&args)
            .output()
            .unwrap();
        let code = out.status.code().unwrap_or(-1);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(code == 0 || code == 141, "{args:?}: exit {code}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
    let _ = fs::remove_dir_all(&root);
}
