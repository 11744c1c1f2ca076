//! Declarative sweeps (issue 17): plan order, sharding, merge (byte-identical to the unsharded
//! run), refusals of overlaps, gaps and mismatched sweeps, resume, file errors with positions.
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests may unwrap.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

use experiments::ExperimentError;
use experiments::sweep::{RunOptions, Shard, Sweep, SweepError, merge::merge, run_shard};

fn sweeps_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps")
}

fn smoke() -> Sweep {
    Sweep::load(&sweeps_dir().join("smoke.toml")).unwrap()
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("furuta-sweep-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).unwrap();
    d
}

fn run(sweep: &Sweep, shard: &str, out: &Path) -> experiments::sweep::RunReport {
    run_shard(sweep, &RunOptions::new(shard.parse().unwrap(), out)).unwrap()
}

fn read(p: impl AsRef<Path>) -> Vec<u8> {
    let p = p.as_ref();
    fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn sweep_error(e: ExperimentError) -> SweepError {
    match e {
        ExperimentError::Sweep(s) => s,
        other => panic!("not a sweep error: {other}"),
    }
}

#[test]
fn cells_are_the_factorial_product_in_file_order_seed_innermost() {
    let s = smoke();
    assert_eq!(s.len(), 18);
    let c = s.cell(4).unwrap();
    assert_eq!(c.id, "smoke-cell0004");
    assert_eq!(s.key_fields(&c), ["4", "none", "0.01", "2004"]);
    let c = s.cell(18).unwrap();
    assert_eq!(s.key_fields(&c), ["18", "dahl-observer", "0.01", "2006"]);
    assert!(s.cell(0).is_none() && s.cell(19).is_none());
    let spec = s.cell_spec(&s.cell(8).unwrap()).unwrap();
    assert_eq!(spec.id, "smoke-cell0008");
    assert_eq!(spec.seed, 2005);
    assert_eq!(spec.sample_period, 0.005);
    assert_eq!(spec.horizon, 1.0);
    assert_eq!(spec.identification_horizon, 1.0);
    assert_eq!(
        s.columns(),
        ["cell", "method", "h", "seed", "status", "J", "samples", "identified.sigma0", "reason"]
    );
    let plan = String::from_utf8(s.plan_csv().unwrap()).unwrap();
    assert_eq!(plan.lines().count(), 19);
    assert_eq!(plan.lines().nth(1), Some("1,smoke-cell0001,none,0.005,2004"));
}

#[test]
fn every_sweep_file_in_the_repository_is_valid() {
    let mut n = 0;
    for entry in fs::read_dir(sweeps_dir()).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let s = Sweep::load(&path).unwrap();
            s.validate().unwrap();
            let expected = match s.name.as_str() {
                "smoke" => 18,
                "lab-methods" => 40,
                "observer-study" => 3 * 2 * 22 * 2 * 12,
                "observer-study-factor2" => 2 * 2 * 5 * 4,
                other => panic!("unexpected sweep {other}"),
            };
            assert_eq!(s.len(), expected, "{}", path.display());
            n += 1;
        }
    }
    assert!(n >= 4, "{n} sweep files");
    // The lab-methods sweep's first cell of each method is the registry scenario.
    let s = Sweep::load(&sweeps_dir().join("lab-methods.toml")).unwrap();
    for (i, id) in [(1, "lab-none-pos"), (17, "lab-pi-pos"), (33, "lab-dahl-observer-pos")] {
        let mut spec = s.cell_spec(&s.cell(i).unwrap()).unwrap();
        spec.id = id.to_owned();
        let mut registry = experiments::registry::find(id).unwrap();
        registry.description.clone_from(&spec.description);
        assert_eq!(spec, registry, "cell {i}");
    }
}

#[test]
fn three_shards_merge_to_the_unsharded_bytes() {
    let s = smoke();
    let root = tmp("merge");
    let full = root.join("full");
    let r = run(&s, "1/1", &full);
    assert!(r.complete);
    assert_eq!((r.ran, r.skipped, r.shard_cells), (18, 0, 18));
    let shards: Vec<PathBuf> = (1..=3).map(|k| root.join(format!("shard-{k}"))).collect();
    for (k, dir) in shards.iter().enumerate() {
        let r = run(&s, &format!("{}/3", k + 1), dir);
        assert_eq!(r.shard_cells, 6);
    }
    let text = String::from_utf8(read(shards[1].join("cells.csv"))).unwrap();
    let cells: Vec<&str> = text.lines().skip(1).map(|l| l.split(',').next().unwrap()).collect();
    assert_eq!(cells, ["2", "5", "8", "11", "14", "17"]);
    // Shards given in any order.
    let merged = root.join("merged");
    let order = [shards[2].clone(), shards[0].clone(), shards[1].clone()];
    let m = merge(&order, &merged).unwrap();
    assert_eq!((m.shards, m.cells), (3, 18));
    assert_eq!(read(merged.join("cells.csv")), read(full.join("cells.csv")));
    assert_eq!(read(merged.join("manifest.json")), read(full.join("manifest.json")));
    // The CSV: header, 18 rows, every run finished (ok, or diverged without a J: on the
    // calibrated lab rig a Dahl identification at 10 ms can be unusable), numbers round-trip.
    let text = String::from_utf8(read(full.join("cells.csv"))).unwrap();
    assert_eq!(text.lines().count(), 19);
    let mut ok = 0;
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        if f[4] == "diverged" {
            assert_eq!(f[5], "", "{line}");
            continue;
        }
        assert_eq!(f[4], "ok", "{line}");
        ok += 1;
        let j: f64 = f[5].parse().unwrap();
        assert!(j > 0.0 && j.is_finite());
        assert_eq!(j.to_string(), f[5]);
        assert_eq!(f[7].is_empty(), f[1] != "dahl-observer", "{line}");
    }
    assert!(ok >= 12, "{ok} of 18 cells ran to the horizon");
    fs::remove_dir_all(&root).unwrap();
}

#[test]
fn thread_count_does_not_change_the_bytes() {
    let s = smoke();
    let root = tmp("threads");
    for t in [1, 2] {
        let options = RunOptions {
            threads: Some(t),
            ..RunOptions::new(Shard::ALL, root.join(t.to_string()))
        };
        run_shard(&s, &options).unwrap();
    }
    assert_eq!(read(root.join("1/cells.csv")), read(root.join("2/cells.csv")));
    fs::remove_dir_all(&root).unwrap();
}

#[test]
fn merge_refuses_overlaps_gaps_and_other_sweeps() {
    let s = smoke();
    let root = tmp("refuse");
    let a = root.join("a");
    let b = root.join("b");
    run(&s, "1/2", &a);
    run(&s, "2/2", &b);
    let out = root.join("out");
    // Gap: one shard of two.
    match sweep_error(merge(std::slice::from_ref(&a), &out).unwrap_err()) {
        SweepError::Gap { missing, total, first_missing } => {
            assert_eq!((missing, total), (9, 18));
            assert_eq!(first_missing[..3], [2, 4, 6]);
        }
        other => panic!("{other}"),
    }
    // Overlap: a shard twice, and the whole sweep with a shard.
    let full = root.join("full");
    run(&s, "1/1", &full);
    match sweep_error(merge(&[a.clone(), b.clone(), full.clone()], &out).unwrap_err()) {
        SweepError::Overlap { cell, first, second } => {
            assert_eq!(cell, 1);
            assert_eq!((first, second), (a.clone(), full.clone()));
        }
        other => panic!("{other}"),
    }
    // Another sweep file (one seed fewer): refused by its hash.
    let text = fs::read_to_string(sweeps_dir().join("smoke.toml"))
        .unwrap()
        .replace("seeds = [2004, 2005, 2006]", "seeds = [2004, 2005]");
    let other_file = root.join("smoke.toml");
    fs::write(&other_file, text).unwrap();
    let other = Sweep::load(&other_file).unwrap();
    assert_ne!(other.hash(), s.hash());
    let c = root.join("c");
    run(&other, "2/2", &c);
    let e = sweep_error(merge(&[a.clone(), c.clone()], &out).unwrap_err());
    match &e {
        SweepError::Mismatch { field, dir, .. } => {
            assert_eq!(*field, "sweep_hash");
            assert_eq!(dir, &c);
        }
        other => panic!("{other}"),
    }
    assert!(e.to_string().contains("not of the same sweep"), "{e}");
    // A damaged shard: a row removed from cells.csv but still listed in the manifest.
    let csv = fs::read_to_string(b.join("cells.csv")).unwrap();
    let cut: String = csv.lines().take(3).flat_map(|l| [l, "\n"]).collect();
    fs::write(b.join("cells.csv"), cut).unwrap();
    let e = sweep_error(merge(&[a.clone(), b.clone()], &out).unwrap_err());
    assert!(matches!(e, SweepError::Output { .. }), "{e}");
    assert!(!out.exists(), "nothing written on refusal");
    // A rerun repairs it (resume from the CSV), then the merge succeeds.
    let r = run(&s, "2/2", &b);
    assert_eq!((r.skipped, r.ran), (2, 7));
    merge(&[a, b], &out).unwrap();
    assert_eq!(read(out.join("cells.csv")), read(full.join("cells.csv")));
    fs::remove_dir_all(&root).unwrap();
}

#[test]
fn an_interrupted_shard_resumes_and_a_changed_sweep_is_refused() {
    let s = smoke();
    let root = tmp("resume");
    let dir = root.join("shard");
    let options =
        RunOptions { max_cells: Some(4), ..RunOptions::new("1/2".parse().unwrap(), &dir) };
    let r = run_shard(&s, &options).unwrap();
    assert_eq!((r.ran, r.skipped, r.complete), (4, 0, false));
    let m = experiments::sweep::read_manifest(&dir).unwrap().unwrap();
    assert_eq!(m.done, [1, 3, 5, 7]);
    assert_eq!((m.shard.as_str(), m.shard_cells, m.total_cells), ("1/2", 9, 18));
    // Incomplete shards do not merge.
    let full_b = root.join("b");
    run(&s, "2/2", &full_b);
    let e = sweep_error(merge(&[dir.clone(), full_b.clone()], &root.join("m")).unwrap_err());
    assert!(matches!(e, SweepError::Gap { missing: 5, .. }), "{e}");
    // The rerun skips the four cells done.
    let r = run(&s, "1/2", &dir);
    assert_eq!((r.ran, r.skipped, r.complete), (5, 4, true));
    let again = run(&s, "1/2", &dir);
    assert_eq!((again.ran, again.skipped), (0, 9));
    let fresh = root.join("fresh");
    run(&s, "1/2", &fresh);
    assert_eq!(read(dir.join("cells.csv")), read(fresh.join("cells.csv")));
    assert_eq!(read(dir.join("manifest.json")), read(fresh.join("manifest.json")));
    // Another shard or another sweep file into the same folder is refused.
    let e = sweep_error(run_shard(&s, &RunOptions::new("2/2".parse().unwrap(), &dir)).unwrap_err());
    assert!(e.to_string().contains("holds shard 1/2"), "{e}");
    let text = fs::read_to_string(sweeps_dir().join("smoke.toml"))
        .unwrap()
        .replace("levels = [0.005, 0.01]", "levels = [0.005, 0.02]");
    let changed = root.join("smoke.toml");
    fs::write(&changed, text).unwrap();
    let changed = Sweep::load(&changed).unwrap();
    let e = sweep_error(
        run_shard(&changed, &RunOptions::new("1/2".parse().unwrap(), &dir)).unwrap_err(),
    );
    assert!(e.to_string().contains("the sweep file changed"), "{e}");
    // Comments and layout do not change the hash.
    let text = fs::read_to_string(sweeps_dir().join("smoke.toml")).unwrap();
    let relaid = format!("# a comment\n{}", text.replace("horizon = 1.0", "horizon   =   1.0 # s"));
    assert_eq!(Sweep::parse(&relaid, Path::new("smoke.toml")).unwrap().hash(), s.hash());
    fs::remove_dir_all(&root).unwrap();
}

fn parse_err(text: &str) -> String {
    Sweep::parse(text, Path::new("bad.toml")).unwrap_err().to_string()
}

const HEAD: &str =
    "[sweep]\nname = \"t\"\nhorizon = 1.0\n\n[template]\nscenario = \"lab-none-pos\"\n";

#[test]
fn file_errors_name_the_line_and_column() {
    let e = parse_err(&HEAD.replace("horizon", "horizn"));
    assert!(e.starts_with("bad.toml:3:1:") && e.contains("unknown field `horizn`"), "{e}");
    let e = parse_err(&format!(
        "{HEAD}\n[[factor]]\nname = \"h\"\npath = \"sample_period\"\nlevels = [0.01, -1.0]\n"
    ));
    assert!(e.starts_with("bad.toml:11:17:"), "{e}");
    assert!(e.contains("factor `h` level `-1`"), "{e}");
    let e = parse_err(&format!(
        "{HEAD}\n[[factor]]\nname = \"x\"\npath = \"sensors.nois_std\"\nlevels = [1.0]\n"
    ));
    assert!(e.starts_with("bad.toml:11:11:") && e.contains("unknown field `nois_std`"), "{e}");
    let e =
        parse_err(&format!("{HEAD}\n[[factor]]\nname = \"x\"\npath = \"seed\"\nlevels = [1]\n"));
    assert!(e.starts_with("bad.toml:10:8:") && e.contains("set by the sweep"), "{e}");
    let e = parse_err(&HEAD.replace("horizon = 1.0", "outputs = [\"J\", \"wall_time_s\"]"));
    assert!(e.starts_with("bad.toml:3:17:") && e.contains("unknown output"), "{e}");
    let e = parse_err(&HEAD.replace("lab-none-pos", "lab-nope"));
    assert!(e.starts_with("bad.toml:6:12:") && e.contains("unknown scenario id"), "{e}");
    let e = parse_err(&HEAD.replace("horizon = 1.0", "seeds = { first = 1, cont = 2 }"));
    assert!(e.starts_with("bad.toml:3:9:") && e.contains("cont"), "{e}");
    let e = parse_err(&format!(
        "{HEAD}\n[[factor]]\nname = \"h\"\npath = \"sample_period\"\nlevels = [0.01, 0.02]\n\
         labels = [\"a\"]\n"
    ));
    assert!(e.starts_with("bad.toml:12:10:") && e.contains("1 labels for 2 levels"), "{e}");
    let levels: Vec<String> = (1..=1000).map(|i| format!("{i}.0")).collect();
    let big = format!(
        "{}\n[[factor]]\nname = \"g\"\npath = \"actuator.gain\"\nlevels = [{}]\n",
        HEAD.replace("horizon = 1.0", "seeds = { first = 0, count = 101 }"),
        levels.join(", ")
    );
    let e = Sweep::parse(&big, Path::new("big.toml")).unwrap_err();
    assert!(matches!(sweep_error(e), SweepError::TooLarge { cells: 101_000, limit: 100_000, .. }));
}

#[test]
fn an_inline_template_works_like_a_config_file() {
    let config = fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("configs").join("example.toml"),
    )
    .unwrap();
    let table: toml::Table = toml::from_str(&config).unwrap();
    let mut text = String::from("[sweep]\nname = \"inline\"\nhorizon = 0.5\nseeds = [1, 2]\n\n");
    text.push_str(
        &toml::to_string(&toml::Table::from_iter([(
            "template".to_owned(),
            toml::Value::Table(table),
        )]))
        .unwrap(),
    );
    text.push_str(
        "\n[[factor]]\nname = \"theta0\"\npath = \"initial_theta\"\nlevels = [0.05, 0.1]\n",
    );
    let s = Sweep::parse(&text, Path::new("inline.toml")).unwrap();
    assert_eq!(s.len(), 4);
    let spec = s.cell_spec(&s.cell(3).unwrap()).unwrap();
    assert_eq!((spec.initial_theta, spec.seed, spec.horizon), (0.1, 1, 0.5));
    assert_eq!(spec.id, "inline-cell0003");
    // A registry template with top-level fields replaced whole.
    let text = "[sweep]\nname = \"o\"\n\n[template]\nscenario = \"lab-pi-pos\"\nhorizon = 3.0\n\
                actuator = { gain = 0.5 }\n";
    let s = Sweep::parse(text, Path::new("o.toml")).unwrap();
    let spec = s.cell_spec(&s.cell(1).unwrap()).unwrap();
    let lab = experiments::registry::find("lab-pi-pos").unwrap();
    assert_eq!((spec.horizon, spec.actuator.gain, spec.actuator.saturation), (3.0, 0.5, None));
    assert_eq!((spec.seed, spec.compensator), (lab.seed, lab.compensator));
    assert_eq!(s.columns(), ["cell", "seed", "status", "J", "reason"]);
}

/// A sweep whose second level makes the velocity-mode design fail at run time (it passes
/// every check at load: the design at t = 0 is fine).
const FAILING: &str = "[sweep]\nname = \"failing\"\nseeds = [1, 2]\nhorizon = 0.5\n\
                       outputs = [\"J\"]\n\n[template]\nscenario = \"sim-nofric-vel\"\n\n\
                       [[factor]]\nname = \"amplitude\"\npath = \"mode.amplitude\"\n\
                       levels = [0.5, 1e12]\n";

#[test]
fn a_failing_cell_is_recorded_as_failed_and_the_shard_goes_on() {
    let s = Sweep::parse(FAILING, Path::new("failing.toml")).unwrap();
    assert_eq!(s.columns(), ["cell", "amplitude", "seed", "J", "status", "reason"]);
    let dir = tmp("failing");
    let report = run(&s, "1/1", &dir);
    assert!(report.complete);
    assert_eq!((report.ran, report.failed), (4, 2));
    let rows = experiments::sweep::read_cells(&dir, &s.columns()).unwrap().unwrap();
    assert_eq!(rows.len(), 4);
    for (i, row) in &rows {
        if *i <= 2 {
            assert_eq!(row[4], "ok", "{row:?}");
            assert!(row[3].parse::<f64>().unwrap() > 0.0);
            assert_eq!(row[5], "");
        } else {
            assert_eq!(row[4], "failed", "{row:?}");
            assert_eq!(row[3], "");
            assert!(row[5].len() > 5, "{row:?}");
        }
    }
    // Failed cells are done: a rerun has nothing left to run.
    let again = run(&s, "1/1", &dir);
    assert_eq!((again.skipped, again.ran), (4, 0));
    // The CLI says so with exit code 3.
    let file = dir.join("failing.toml");
    fs::write(&file, FAILING).unwrap();
    let out = dir.join("cli");
    let args = ["sweep", "run", file.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"];
    let (code, stdout, err) = furuta(&args);
    assert_eq!(code, 3, "{err}");
    assert!(stdout.contains("4 run, 2 failed"), "{stdout}");
    assert_eq!(read(out.join("cells.csv")), read(dir.join("cells.csv")));
    fs::remove_dir_all(&dir).unwrap();
}

fn furuta(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_furuta")).args(args).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn the_cli_plans_runs_and_merges() {
    let file = sweeps_dir().join("smoke.toml");
    let file = file.to_str().unwrap();
    let (code, out, err) = furuta(&["sweep", "plan", file]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(out.lines().count(), 19);
    assert!(err.contains("= 18 cells; sha256:"), "{err}");
    let root = tmp("cli");
    let dirs: Vec<String> =
        (1..=2).map(|k| root.join(format!("s{k}")).to_str().unwrap().to_owned()).collect();
    for (k, d) in dirs.iter().enumerate() {
        let shard = format!("{}/2", k + 1);
        let (code, out, err) = furuta(&["sweep", "run", file, "--shard", &shard, "--out", d]);
        assert_eq!(code, 0, "{err}");
        assert!(out.contains("9 of 9 cells done"), "{out}");
        // Plain progress lines when stderr is not a terminal, ending with the time left.
        assert!(err.contains(&format!("shard {shard}: 9/9 cells")) && err.contains("ETA"), "{err}");
    }
    let merged = root.join("m");
    let mut args = vec!["sweep", "merge"];
    args.extend(dirs.iter().map(String::as_str));
    args.extend(["--out", merged.to_str().unwrap()]);
    let (code, out, err) = furuta(&args);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("merged 2 shard(s), 18 cells"), "{out}");
    let (code, _, err) = furuta(&["sweep", "run", file, "--shard", "3/2"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("1 ≤ K ≤ N"), "{err}");
    let (code, _, err) = furuta(&["sweep", "merge", &dirs[0], "--out", merged.to_str().unwrap()]);
    assert_eq!(code, 1);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("9 of 18 cells are in no shard"), "{err}");
    fs::remove_dir_all(&root).unwrap();
}

/// The generated observer-study sweep (of a reduced design) has the study's runs as its
/// cells, in order: every cell's scenario is the study's (`study::sweep::Job::spec`, built
/// by `study::cell_spec` / `study::observer_spec`), up to the id and the description.
#[test]
fn generated_observer_sweep_cells_are_the_studys_scenarios() {
    use experiments::spec::ScenarioSpec;
    use experiments::study::{self, Method, Mode, ParameterError, StudyDesign, sweep as ss};
    let design = StudyDesign::reduced(1.0);
    let rate = ss::lab_rate(&design).unwrap();
    let text = ss::observer_sweep_toml_with(&design, rate).unwrap();
    let s = Sweep::parse(&text, Path::new("observer-study.toml")).unwrap();
    let jobs = ss::jobs(&design);
    // The sweepable design: 1 h x 2 noise x 2 plants x (none, ffb, 2 parameters x 2 gains)
    // x 2 modes x seeds 0-2.
    assert_eq!((s.len(), jobs.len()), (144, 144));
    let strip = |mut a: ScenarioSpec| {
        a.id.clear();
        a.description.clear();
        a
    };
    for (cell, job) in s.cells().zip(&jobs) {
        assert_eq!(s.key_fields(&cell)[1..], job.key()[..], "cell {}", cell.index);
        let want = job.spec(design.horizon, rate).unwrap();
        assert_eq!(strip(s.cell_spec(&cell).unwrap()), strip(want), "cell {}", cell.index);
    }
    // Job::spec is the study's own run where the study's run is fixed in advance.
    let relative = jobs
        .iter()
        .find(|j| j.method == Method::Observer && j.cell.parameters != ParameterError::Identified)
        .unwrap();
    let model = study::observer_model(&relative.cell, None).unwrap().unwrap();
    let own =
        study::observer_spec_in(&relative.cell, relative.seed, 1.0, model, rate, relative.mode)
            .unwrap();
    assert_eq!(relative.spec(1.0, rate).unwrap(), own);
    let none = jobs.iter().find(|j| j.method == Method::None && j.mode == Mode::Velocity).unwrap();
    let own = study::cell_spec_in(&none.cell, Method::None, none.seed, 1.0, Mode::Velocity);
    assert_eq!(none.spec(1.0, rate).unwrap(), own.unwrap());
}

/// `experiments/sweeps/observer-study.toml` is the generated file of the full design.
#[test]
fn observer_study_sweep_file_is_the_generated_one() {
    let design = experiments::study::StudyDesign::full();
    let text = experiments::study::sweep::observer_sweep_toml(&design).unwrap();
    let file = fs::read_to_string(sweeps_dir().join("observer-study.toml")).unwrap();
    assert!(file == text, "observer-study.toml is stale: run `cargo xtask write-observer-sweep`");
}

/// The study's analysis of a merged sweep's `cells.csv` equals its analysis of the same
/// cells run in code (a reduced design, 1 s runs), and each `J` it reads is the run's.
#[test]
fn the_study_from_a_merged_sweep_equals_the_same_cells_run_in_code() {
    use experiments::study::analysis::{analyse, conclusions};
    use experiments::study::cells::{CellTable, check_sweep, results_from_cells};
    use experiments::study::{Method, Mode, ParameterError, StudyDesign, sweep as ss};
    let design = StudyDesign::reduced(1.0);
    let root = tmp("study-cells");
    let file = root.join("observer-study.toml");
    fs::write(&file, ss::observer_sweep_toml(&design).unwrap()).unwrap();
    let s = Sweep::load(&file).unwrap();
    check_sweep(&design, &s).unwrap();
    assert!(check_sweep(&StudyDesign::reduced(2.0), &s).is_err());
    let shards: Vec<PathBuf> = (1..=2).map(|k| root.join(format!("s{k}"))).collect();
    run(&s, "1/2", &shards[0]);
    // An incomplete folder is refused; half the cells lack runs the study needs.
    assert!(CellTable::read(&s, &shards[0]).is_err());
    let half = experiments::sweep::read_cells(&shards[0], &s.columns()).unwrap().unwrap();
    let half = CellTable::from_rows(&s, &half, &shards[0]).unwrap();
    let e = results_from_cells(&design, &half).unwrap_err().to_string();
    assert!(e.contains("no cell for the study's run"), "{e}");
    run(&s, "2/2", &shards[1]);
    let merged = root.join("merged");
    merge(&shards, &merged).unwrap();
    let from_csv = CellTable::read(&s, &merged).unwrap();
    let in_code = CellTable::run(&s, true).unwrap();
    let a = results_from_cells(&design, &from_csv).unwrap();
    let b = results_from_cells(&design, &in_code).unwrap();
    let json = |r| serde_json::to_string(r).unwrap();
    assert_eq!(json(&a), json(&b));
    assert_eq!(conclusions(&analyse(&a)), conclusions(&analyse(&b)));
    assert_eq!(a.one_factor.len(), design.sweepable().one_factor_cells().len());
    assert_eq!(a.factorial.len(), 32);
    assert!(a.one_factor.iter().any(|(_, r)| r.mean(Method::FrictionFeedback).is_some()));
    // A J read from the cells is the run's J.
    let rate = a.lab_integral_rate;
    let job = ss::jobs(&design)
        .into_iter()
        .find(|j| j.method == Method::Observer && j.cell.parameters != ParameterError::Identified)
        .unwrap();
    assert_eq!(job.mode, Mode::Position);
    let run_j = experiments::scenario::run(&job.spec(1.0, rate).unwrap()).unwrap().summary.j;
    assert_eq!(from_csv.j(&job).unwrap(), run_j);
    // The CLI writes the same results.
    let out = root.join("study");
    let (code, stdout, err) = furuta(&[
        "study",
        "--cells",
        merged.to_str().unwrap(),
        "--sweep",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--reduced",
        "1",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains(&conclusions(&analyse(&a))), "{stdout}");
    let doc: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(out.join("study.json")).unwrap()).unwrap();
    // (Both through the same text parse: serde_json's is not round-trip exact.)
    let same: serde_json::Value = serde_json::from_str(&json(&a)).unwrap();
    assert!(doc["results"] == same, "study.json differs from the library's results");
    assert!(out.join("study-cells.csv").exists());
    // Not the design's sweep: refused with one line.
    let (code, _, err) =
        furuta(&["study", "--cells", merged.to_str().unwrap(), "--sweep", file.to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(err.contains("is not the sweep of the study's design"), "{err}");
    fs::remove_dir_all(&root).unwrap();
}

/// Where the sweep's cells are the in-code study's runs (no compensation, friction feedback,
/// observers with given parameters, and the baseline identification), the study from the
/// cells has the in-code study's numbers; only identified observers differ (module docs of
/// `study::sweep`).
#[test]
fn the_study_from_cells_agrees_with_run_study_where_the_runs_are_the_same() {
    use experiments::study::cells::{CellTable, results_from_cells};
    use experiments::study::{Method, Mode, ParameterError, StudyDesign, run_study, sweep as ss};
    let design = StudyDesign::reduced(1.0);
    let text = ss::observer_sweep_toml(&design).unwrap();
    let s = Sweep::parse(&text, Path::new("observer-study.toml")).unwrap();
    let cells = results_from_cells(&design, &CellTable::run(&s, true).unwrap()).unwrap();
    // The sweep holds the design's sweepable part.
    let own = run_study(&design.sweepable(), true, &|| {}).unwrap();
    assert_eq!(cells.lab_sigma0, own.lab_sigma0);
    assert_eq!(cells.lab_integral_rate, own.lab_integral_rate);
    let mut compared = 0;
    let mut same = |a: &experiments::study::CellResult, b: &experiments::study::CellResult| {
        assert_eq!(a.cell, b.cell);
        for mode in [Mode::Position, Mode::Velocity] {
            for m in [Method::None, Method::FrictionFeedback, Method::Observer] {
                if m == Method::Observer && a.cell.parameters == ParameterError::Identified {
                    continue;
                }
                let (x, y) = (a.stats(m, mode), b.stats(m, mode));
                assert_eq!(x.map(|s| &s.j), y.map(|s| &s.j), "{:?} {m:?} {mode:?}", a.cell);
                compared += usize::from(x.is_some());
            }
        }
    };
    for ((fa, a), (fb, b)) in cells.one_factor.iter().zip(&own.one_factor) {
        assert_eq!(fa, fb);
        same(a, b);
    }
    for (a, b) in cells.selection.cells.iter().zip(&own.selection.cells) {
        same(a, b);
    }
    if cells.ideal == own.ideal {
        for ((ma, a), (mb, b)) in cells.factorial.iter().zip(&own.factorial) {
            assert_eq!(ma, mb);
            same(a, b);
        }
    }
    assert!(compared > 15, "{compared}");
}
