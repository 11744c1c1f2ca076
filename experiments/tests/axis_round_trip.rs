//! Issue 27's round trip, through the README's own commands: simulate a rotary axis with
//! known LuGre friction and sensor noise and write its log (`furuta run`), identify LuGre
//! from the log (`furuta identify`), run the axis compensated by a LuGre observer with the
//! identified parameters (`furuta run`). The parameters come back within stated tolerances
//! and the compensated J is close to the one with the true parameters.
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests may unwrap.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

const README: &str = include_str!("../../README.md");
const SECTION: &str = "## Your own axis, from a log to a compensated loop";

fn furuta_in(dir: &Path, args: &[&str]) -> (i32, String, String) {
    let out =
        Command::new(env!("CARGO_BIN_EXE_furuta")).current_dir(dir).args(args).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The `furuta …` command lines of the README's guide, in order.
fn guide_commands() -> Vec<Vec<String>> {
    let start = README.find(SECTION).expect("README has the guide");
    let body = &README[start + SECTION.len()..];
    let body = &body[..body.find("\n## ").unwrap_or(body.len())];
    body.lines()
        .map(str::trim)
        .filter_map(|l| l.strip_prefix("furuta "))
        .map(|l| l.split_whitespace().map(str::to_owned).collect())
        .collect()
}

/// `(id, J, J_state)` of each scenario of a run.
fn summary_j(path: &Path) -> Vec<(String, f64, f64)> {
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    summary["scenarios"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| {
            assert_eq!(s["status"], "ok", "{s}");
            let j = |k: &str| s[k].as_f64().unwrap();
            (s["id"].as_str().unwrap().to_owned(), j("J"), j("J_state"))
        })
        .collect()
}

/// The `[compensator.parameters]` values of `config` set to `values` (`key = value` lines).
fn paste(config: &str, values: &[(String, f64)]) -> String {
    let start = config.find("[compensator.parameters]").unwrap();
    let mut out = config[..start].to_owned();
    for line in config[start..].lines() {
        let key = line.split('=').next().unwrap().trim();
        if let Some((k, v)) = values.iter().find(|(k, _)| k == key) {
            writeln!(out, "{k} = {v:e}").unwrap();
        } else {
            out.push_str(line);
            out.push('\n');
        }
    }
    out
}

#[test]
fn log_to_identified_parameters_to_compensated_loop() {
    let dir: PathBuf =
        std::env::temp_dir().join(format!("furuta-axis-round-trip-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let configs = dir.join("experiments/configs");
    std::fs::create_dir_all(&configs).unwrap();
    for name in ["axis-identification.toml", "axis-compensated.toml"] {
        std::fs::copy(Path::new("configs").join(name), configs.join(name)).unwrap();
    }
    let commands = guide_commands();
    assert_eq!(commands.len(), 3, "{commands:?}");
    let run = |args: &[String]| {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let (code, out, err) = furuta_in(&dir, &args);
        assert_eq!(code, 0, "furuta {args:?}: {err}");
        out
    };
    // 1. The log.
    run(&commands[0]);
    // 2. The identification.
    let table = run(&commands[1]);
    eprintln!("{table}");
    let values: Vec<(String, f64)> = table
        .lines()
        .filter(|l| !l.starts_with('#') && l.contains('=') && !l.starts_with("model"))
        .map(|l| {
            let (k, v) = l.split_once('=').unwrap();
            let v = v.split('#').next().unwrap().trim().parse::<f64>().unwrap();
            (k.trim().to_owned(), v)
        })
        .collect();
    // A parameter the log does not pin down is a comment, not a number; the guide says to
    // supply it — here σ1 = 0 (no micro-damping), the conservative choice.
    let mut values = values;
    for name in ["sigma0", "sigma1", "coulomb", "stiction", "stribeck_velocity", "viscous"] {
        if !values.iter().any(|(k, _)| k == name) {
            assert!(table.contains(&format!("# {name} = ?  # not identified")), "{table}");
            assert_eq!(name, "sigma1", "only sigma1 may be left out:\n{table}");
            values.push((name.to_owned(), 0.0));
        }
    }
    let get = |k: &str| values.iter().find(|(n, _)| n == k).unwrap().1;
    // Tolerances (the log: one 63 s period of a ±1 rad/s speed sinusoid, 1e-3 rad/s noise,
    // 1e-5 rad encoder). Measured: fc −1.1 %, fv +6.6 %, σ0 −8 %, but fs −17 % and vs +48 %:
    // the sweep passes the low speeds while the bristle still lags, so the mean friction
    // there lies below the steady-state curve (the staircase of estimation's tests, which
    // dwells at each speed, gets fs within 7 %).
    let rel = |k: &str, truth: f64| (get(k) / truth - 1.0).abs();
    assert!(rel("coulomb", 0.1) < 0.05, "{table}");
    assert!(rel("viscous", 0.02) < 0.15, "{table}");
    assert!(rel("sigma0", 50.0) < 0.2, "{table}");
    assert!(rel("stiction", 0.15) < 0.25, "{table}");
    assert!(rel("stribeck_velocity", 0.1) < 0.75, "{table}");
    // 3. The compensated loop, with the identified values pasted in as the guide says, beside
    // the same loop with the true values and without compensation.
    let compensated = configs.join("axis-compensated.toml");
    let truth_config = std::fs::read_to_string(&compensated).unwrap();
    std::fs::write(&compensated, paste(&truth_config, &values)).unwrap();
    run(&commands[2]);
    let out_dir = commands[2].iter().skip_while(|a| *a != "--out").nth(1).unwrap();
    let identified = summary_j(&dir.join(out_dir).join("summary.json"))[0].clone();
    std::fs::write(
        configs.join("truth.toml"),
        truth_config.replace("id = \"my-axis-compensated\"", "id = \"my-axis-truth\""),
    )
    .unwrap();
    std::fs::write(
        configs.join("none.toml"),
        truth_config
            .replace("id = \"my-axis-compensated\"", "id = \"my-axis-none\"")
            .split("[compensator]")
            .next()
            .unwrap(),
    )
    .unwrap();
    let args = [
        "run",
        "--config",
        "experiments/configs/truth.toml",
        "--config",
        "experiments/configs/none.toml",
        "--out",
        "reference",
        "--no-figures",
    ];
    let (code, _, err) = furuta_in(&dir, &args);
    assert_eq!(code, 0, "{err}");
    let reference = summary_j(&dir.join("reference/summary.json"));
    let (truth, none) = (&reference[0], &reference[1]);
    eprintln!("(J, J_state): identified {identified:?}, true parameters {truth:?}, none {none:?}");
    // J is dominated by the control effort friction demands (R = 1/J² weighs u/J), the same
    // for every compensator; the tracking part J_state is what compensation changes.
    assert!((identified.1 / truth.1 - 1.0).abs() < 0.05, "{identified:?} vs {truth:?}");
    assert!((identified.2 / truth.2 - 1.0).abs() < 0.5, "{identified:?} vs {truth:?}");
    assert!(identified.2 < 0.5 * none.2, "{identified:?} vs {none:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}
