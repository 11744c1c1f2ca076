//! Hostile configs (issue 15): random mutations of the example config and of every registered
//! scenario's TOML. Each mutated file is either refused with a typed error or accepted, and
//! an accepted one runs (over a few samples) to a result — ok, diverged or failed — with
//! nothing written outside the output folder. No case may panic.
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests may unwrap.

use std::path::{Path, PathBuf};

use experiments::identify::{IdentificationKind, needed};
use proptest::prelude::*;
use proptest::test_runner::{Config, FileFailurePersistence, RngAlgorithm, RngSeed, TestRunner};

fn bases() -> Vec<String> {
    let mut out: Vec<String> = experiments::registry::all()
        .iter()
        .map(|s| experiments::config::to_toml(s).unwrap())
        .collect();
    out.push(
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/configs/example.toml"))
            .unwrap(),
    );
    // One base with a controller model apart from the plant, so its fields are mutated too.
    let mut with_model = experiments::registry::find("lab-ffb-pos").unwrap();
    with_model.model = Some(experiments::spec::PlantSpec::Lumped(
        furuta_dynamics::FurutaParams::lund_2002().lumped(),
    ));
    out.push(experiments::config::to_toml(&with_model).unwrap());
    out
}

const HOSTILE_NUMBERS: [&str; 12] = [
    "0",
    "-1",
    "1e308",
    "-1e308",
    "nan",
    "inf",
    "-inf",
    "1e-300",
    "4294967296",
    "-0.0",
    "1e12",
    "3",
];
const HOSTILE_STRINGS: [&str; 8] =
    ["\"../../escaped\"", "\"/tmp/abs\"", "\"\"", "\"none\"", "\"x\"", "\"lugre\"", "1", "[]"];

#[derive(Debug, Clone)]
enum Mutation {
    /// Replace the value of line `line % n` by a hostile number or string.
    Value { line: usize, with: usize, string: bool },
    /// Delete a line.
    Delete { line: usize },
    /// Duplicate a line.
    Duplicate { line: usize },
    /// Insert an unknown key after a line.
    Insert { line: usize },
    /// Cut the text at a byte.
    Truncate { at: usize },
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        4 => (any::<usize>(), 0..HOSTILE_NUMBERS.len(), any::<bool>())
            .prop_map(|(line, with, string)| Mutation::Value { line, with, string }),
        1 => any::<usize>().prop_map(|line| Mutation::Delete { line }),
        1 => any::<usize>().prop_map(|line| Mutation::Duplicate { line }),
        1 => any::<usize>().prop_map(|line| Mutation::Insert { line }),
        1 => any::<usize>().prop_map(|at| Mutation::Truncate { at }),
    ]
}

fn apply(text: &str, mutations: &[Mutation]) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    for m in mutations {
        let n = lines.len().max(1);
        match *m {
            Mutation::Value { line, with, string } => {
                if let Some(l) = lines.get_mut(line % n) {
                    if let Some((key, _)) = l.split_once('=') {
                        let v = if string {
                            HOSTILE_STRINGS[with % HOSTILE_STRINGS.len()]
                        } else {
                            HOSTILE_NUMBERS[with]
                        };
                        *l = format!("{key}= {v}");
                    }
                }
            }
            Mutation::Delete { line } => {
                if !lines.is_empty() {
                    lines.remove(line % n);
                }
            }
            Mutation::Duplicate { line } => {
                if let Some(l) = lines.get(line % n).cloned() {
                    lines.insert(line % n, l);
                }
            }
            Mutation::Insert { line } => lines.insert(line % n, "frobnicate = 1".into()),
            Mutation::Truncate { at } => {
                let joined = lines.join("\n");
                let mut cut = at % (joined.len() + 1);
                while !joined.is_char_boundary(cut) {
                    cut -= 1;
                }
                lines = joined[..cut].lines().map(str::to_owned).collect();
            }
        }
    }
    lines.join("\n")
}

fn listing(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).collect();
    v.sort();
    v
}

#[test]
fn mutated_configs_are_refused_or_run_never_panic() {
    let bases = bases();
    let root = std::env::temp_dir().join(format!("furuta-fuzz-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(&root).unwrap();
    let before = listing(&root);
    let mut runner = TestRunner::new(Config {
        cases: 3000,
        rng_algorithm: RngAlgorithm::ChaCha,
        rng_seed: RngSeed::Fixed(2004),
        failure_persistence: Some(Box::new(FileFailurePersistence::Off)),
        ..Config::default()
    });
    let (accepted, ran) = (std::cell::Cell::new(0usize), std::cell::Cell::new(0usize));
    let strategy = (0..bases.len(), prop::collection::vec(mutation(), 1..4));
    runner
        .run(&strategy, |(b, mutations)| {
            let text = apply(&bases[b], &mutations);
            let parsed = std::panic::catch_unwind(|| {
                experiments::config::parse(&text, Path::new("fuzz.toml"))
            });
            let Ok(parsed) = parsed else {
                return Err(TestCaseError::fail(format!("parse panicked on:\n{text}")));
            };
            let Ok(mut spec) = parsed else { return Ok(()) };
            accepted.set(accepted.get() + 1);
            // Run the accepted ones over a few samples (the staged LuGre identification has
            // its own, fixed experiments: parse and validation only for those). The first 200
            // (was 400: each run writes and syncs its files, the suite's time was that I/O).
            if needed(&spec) == Some(IdentificationKind::LuGre) || ran.get() >= 200 {
                return Ok(());
            }
            spec.horizon = 5.0 * spec.sample_period;
            spec.identification_horizon = spec.horizon;
            let out = root.join("out");
            let result = std::panic::catch_unwind(|| {
                let staged = experiments::outdir::OutputDir::prepare(&out)?;
                let r = experiments::runs::run_specs_into(
                    std::slice::from_ref(&spec),
                    false,
                    &|| {},
                    staged.path(),
                )?;
                staged.commit()?;
                Ok::<_, experiments::ExperimentError>(r)
            });
            ran.set(ran.get() + 1);
            match result {
                Err(_) => Err(TestCaseError::fail(format!("run panicked on:\n{text}"))),
                Ok(Err(e)) => Err(TestCaseError::fail(format!("run set error {e} on:\n{text}"))),
                Ok(Ok(r)) => {
                    prop_assert_eq!(r.len(), 1);
                    for f in listing(&out) {
                        prop_assert!(f.starts_with(&out));
                    }
                    Ok(())
                }
            }
        })
        .unwrap();
    // Only the output folder appeared beside the nothing that was there.
    let after: Vec<PathBuf> = listing(&root).into_iter().filter(|p| !before.contains(p)).collect();
    assert!(after.iter().all(|p| p.ends_with("out")), "{after:?}");
    eprintln!("{} accepted, {} ran", accepted.get(), ran.get());
    assert!(
        accepted.get() > 100 && ran.get() > 100,
        "{} accepted, {} ran",
        accepted.get(),
        ran.get()
    );
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn streamed_traces_have_the_in_memory_bytes() {
    let spec = experiments::registry::find("sim-static-rls-pos").unwrap();
    let memory = experiments::scenario::run(&spec).unwrap();
    let dir = std::env::temp_dir().join(format!("furuta-stream-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let streamed =
        experiments::runs::run_specs_into(std::slice::from_ref(&spec), false, &|| {}, &dir)
            .unwrap();
    assert_eq!(
        std::fs::read(dir.join("sim-static-rls-pos.csv")).unwrap(),
        memory.trace.to_csv().unwrap()
    );
    assert_eq!(
        std::fs::read(dir.join("sim-static-rls-pos-identification.csv")).unwrap(),
        memory.identification_trace.unwrap().to_csv().unwrap()
    );
    // 2001 rows: below the thinning threshold (compared as CSV: the trace holds NaN).
    assert!(streamed[0].trace.to_csv().unwrap() == memory.trace.to_csv().unwrap());
    assert_eq!(streamed[0].summary.deterministic(), memory.summary.deterministic());
    let _ = std::fs::remove_dir_all(&dir);
}

/// The memory bound is measured in a process of its own: this test binary holds every
/// integration test of the crate (issue 29), and the process's peak RSS would count what the
/// tests running beside it allocate.
#[test]
fn long_runs_stream_with_bounded_memory() {
    let name = "config_fuzz::long_run_in_its_own_process";
    let out = std::process::Command::new(std::env::current_exe().unwrap())
        .args([name, "--exact", "--ignored", "--test-threads=1", "--nocapture"])
        .output()
        .unwrap();
    let text =
        format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "{text}");
    // It ran (a filter matching nothing passes too).
    assert!(text.contains("test result: ok. 1 passed"), "{text}");
}

#[test]
#[ignore = "run alone in a child process by long_runs_stream_with_bounded_memory"]
fn long_run_in_its_own_process() {
    // A 10 000 s run: 1e6 trace rows (13 columns, 104 MB as f64) streamed to CSV; the thinned
    // copy in memory stays small: RSS grows by less than half of what the rows would take.
    // (Was 2e6 rows and 100 MiB: the same ratio at half the bytes written and synced.)
    let mut spec = experiments::registry::find("sim-nofric-pos").unwrap();
    spec.id = "long".into();
    spec.sample_period = 0.01;
    spec.horizon = 10_000.0;
    spec.substeps = Some(1);
    let dir = std::env::temp_dir().join(format!("furuta-long-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let before = rss_kib();
    let r = experiments::runs::run_specs_into(std::slice::from_ref(&spec), false, &|| {}, &dir)
        .unwrap();
    let peak = peak_rss_kib();
    assert!(r[0].trace.len() <= 2 * experiments::trace::FIGURE_ROWS, "{}", r[0].trace.len());
    let bytes = std::fs::metadata(dir.join("long.csv")).unwrap().len();
    assert!(bytes > 1_000_000 * 50, "{bytes}");
    // The in-memory library path refuses the same run before allocating.
    assert!(experiments::scenario::run(&spec).is_err());
    if let (Some(before), Some(peak)) = (before, peak) {
        assert!(peak.saturating_sub(before) < 50 * 1024, "RSS grew {} KiB", peak - before);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

fn status_kib(field: &str) -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with(field))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

fn rss_kib() -> Option<u64> {
    status_kib("VmRSS:")
}

fn peak_rss_kib() -> Option<u64> {
    status_kib("VmHWM:")
}

/// Sweep files (issue 26): mutations of every sweep file in the repository are refused with
/// a typed error or accepted, never a panic; an accepted one's cells all build or are
/// refused by `validate`.
#[test]
fn mutated_sweep_files_are_refused_or_valid_never_panic() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps");
    let bases: Vec<String> = ["smoke.toml", "lab-methods.toml"]
        .iter()
        .map(|f| std::fs::read_to_string(dir.join(f)).unwrap())
        .collect();
    let mut runner = TestRunner::new(Config {
        cases: 400,
        rng_algorithm: RngAlgorithm::ChaCha,
        rng_seed: RngSeed::Fixed(2026),
        failure_persistence: Some(Box::new(FileFailurePersistence::Off)),
        ..Config::default()
    });
    let accepted = std::cell::Cell::new(0usize);
    runner
        .run(&(0..bases.len(), prop::collection::vec(mutation(), 1..4)), |(b, mutations)| {
            let text = apply(&bases[b], &mutations);
            let parsed = std::panic::catch_unwind(|| {
                experiments::sweep::Sweep::parse(&text, Path::new("fuzz.toml"))
                    .and_then(|s| s.validate().map(|()| s.len()))
            });
            let Ok(parsed) = parsed else {
                return Err(TestCaseError::fail(format!("sweep parse panicked on:\n{text}")));
            };
            if let Ok(n) = parsed {
                prop_assert!((1..=experiments::sweep::MAX_CELLS).contains(&n));
                accepted.set(accepted.get() + 1);
            }
            Ok(())
        })
        .unwrap();
    assert!(accepted.get() > 20, "{} accepted", accepted.get());
}

/// Merges (issue 26): a shard whose `cells.csv` is edited (a key or status field replaced by
/// a hostile value, a row deleted or repeated), with or without its manifest's checksum
/// redone, is refused, or the merge is byte for byte the unsharded run. (A result value
/// edited and resealed cannot be told from a computed one without rerunning the cell; the
/// checksum refuses it unless it is redone.)
#[test]
fn merges_of_edited_shards_are_refused_or_exact() {
    use experiments::sweep::{RunOptions, Sweep, merge::merge, run_shard};
    let root = std::env::temp_dir().join(format!("furuta-fuzz-merge-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(&root).unwrap();
    let file = root.join("tiny.toml");
    std::fs::write(
        &file,
        "[sweep]\nname = \"tiny\"\nseeds = [1, 2]\nhorizon = 0.2\nidentification_horizon = 0.2\n\
         [template]\nscenario = \"sim-nofric-pos\"\n[[factor]]\nname = \"h\"\n\
         path = \"sample_period\"\nlevels = [0.005, 0.01]\n",
    )
    .unwrap();
    let sweep = Sweep::load(&file).unwrap();
    let full = root.join("full");
    run_shard(&sweep, &RunOptions::new("1/1".parse().unwrap(), &full)).unwrap();
    let shards: Vec<PathBuf> = (1..=2).map(|k| root.join(format!("s{k}"))).collect();
    for (k, d) in shards.iter().enumerate() {
        run_shard(&sweep, &RunOptions::new(format!("{}/2", k + 1).parse().unwrap(), d)).unwrap();
    }
    let expected = std::fs::read(full.join("cells.csv")).unwrap();
    let original = std::fs::read_to_string(shards[0].join("cells.csv")).unwrap();
    let manifest = std::fs::read_to_string(shards[0].join("manifest.json")).unwrap();
    let fields = ["", "01", "+1", "7", "0.0050", "banana", "ok", "failed", "1e309", "\"a,b\""];
    let strategy = (any::<usize>(), any::<usize>(), 0..fields.len(), 0..3u8, any::<bool>());
    let mut runner = TestRunner::new(Config {
        cases: 150,
        rng_algorithm: RngAlgorithm::ChaCha,
        rng_seed: RngSeed::Fixed(26),
        failure_persistence: Some(Box::new(FileFailurePersistence::Off)),
        ..Config::default()
    });
    let (refused, exact) = (std::cell::Cell::new(0usize), std::cell::Cell::new(0usize));
    let bad = root.join("bad");
    let out = root.join("merged");
    runner
        .run(&strategy, |(row, col, with, op, reseal)| {
            let mut lines: Vec<String> = original.lines().map(str::to_owned).collect();
            let r = 1 + row % (lines.len() - 1);
            match op {
                0 => {
                    let mut cells: Vec<String> = lines[r].split(',').map(str::to_owned).collect();
                    // cell, h, seed, status
                    let c = col % 4;
                    cells[c] = fields[with].to_owned();
                    lines[r] = cells.join(",");
                }
                1 => {
                    lines.remove(r);
                }
                _ => {
                    let l = lines[r].clone();
                    lines.insert(r, l);
                }
            }
            let cells = format!("{}\n", lines.join("\n"));
            let _ = std::fs::remove_dir_all(&bad);
            std::fs::create_dir_all(&bad).unwrap();
            std::fs::write(bad.join("cells.csv"), &cells).unwrap();
            let mut m: serde_json::Value = serde_json::from_str(&manifest).unwrap();
            if reseal {
                m["cells_sha256"] = experiments::sweep::output::sha256_hex(cells.as_bytes()).into();
            }
            std::fs::write(
                bad.join("manifest.json"),
                format!("{}\n", serde_json::to_string_pretty(&m).unwrap()),
            )
            .unwrap();
            let _ = std::fs::remove_dir_all(&out);
            if merge(&[bad.clone(), shards[1].clone()], &out).is_ok() {
                prop_assert_eq!(std::fs::read(out.join("cells.csv")).unwrap(), expected.clone());
                exact.set(exact.get() + 1);
            } else {
                refused.set(refused.get() + 1);
            }
            Ok(())
        })
        .unwrap();
    eprintln!("{} refused, {} exact", refused.get(), exact.get());
    assert!(refused.get() > 100, "{} refused", refused.get());
    let _ = std::fs::remove_dir_all(&root);
}
