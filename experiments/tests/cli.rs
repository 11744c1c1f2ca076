//! The `furuta` binary: error paths, design output, config parsing and round trips.
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests may unwrap.

use std::path::{Path, PathBuf};
use std::process::Command;

fn furuta(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_furuta")).args(args).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("furuta-cli-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn list_prints_every_id() {
    let (code, out, _) = furuta(&["list"]);
    assert_eq!(code, 0);
    for id in experiments::registry::ids() {
        assert!(out.contains(&id), "{id}");
    }
}

#[test]
fn unknown_id_fails_with_one_line() {
    let (code, out, err) =
        furuta(&["run", "sim-nope-pos", "--out", tmp("unknown").to_str().unwrap()]);
    assert_eq!(code, 1);
    assert_eq!(out, "");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("unknown scenario id `sim-nope-pos`"), "{err}");
}

#[test]
fn bad_flag_is_a_usage_error() {
    let (code, _, err) = furuta(&["run", "--frobnicate"]);
    assert_eq!(code, 2);
    assert!(err.contains("--frobnicate"), "{err}");
    let (code, _, _) = furuta(&["design", "--mode", "sideways"]);
    assert_eq!(code, 2);
    let (code, _, err) = furuta(&["design", "--mode", "position", "--sample", "-1"]);
    assert_eq!(code, 1, "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
}

#[test]
fn design_json_reproduces_the_thesis_riccati_solution() {
    let (code, out, err) = furuta(&["design", "--mode", "position", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    let s = v["S"].as_array().unwrap();
    assert!((s[0][0].as_f64().unwrap() - 40.5946).abs() < 1e-3);
    assert!((s[3][3].as_f64().unwrap() - 0.5883).abs() < 1e-3);
    let l = v["L"].as_array().unwrap();
    assert!((l[0].as_f64().unwrap() + 2.6042).abs() < 1e-3);
    let poles = v["poles"].as_array().unwrap();
    assert_eq!(poles.len(), 4);
    assert!(poles.iter().all(|p| p[0].as_f64().unwrap() < 0.0));
    // Discrete design: poles inside the unit circle.
    let (code, out, _) =
        furuta(&["design", "--mode=velocity", "--omega0=0.5", "--sample", "0.01", "--json"]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    for p in v["poles"].as_array().unwrap() {
        let (re, im) = (p[0].as_f64().unwrap(), p[1].as_f64().unwrap());
        assert!(re.hypot(im) < 1.0);
    }
}

fn write_config(dir: &Path, text: &str) -> PathBuf {
    let p = dir.join("c.toml");
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn bad_configs_name_file_line_and_reason() {
    let dir = tmp("bad");
    let example =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/configs/example.toml"))
            .unwrap();
    // Unknown key on line 9.
    let unknown = example.replacen("seed = 7", "seed = 7\nsede = 8", 1);
    let line = unknown.lines().position(|l| l.starts_with("sede")).unwrap() + 1;
    let p = write_config(&dir, &unknown);
    let (code, _, err) =
        furuta(&["run", "--config", p.to_str().unwrap(), "--out", dir.to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(err.contains(&format!("c.toml:{line}:")), "{err}");
    assert!(err.contains("sede"), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    // A bad value: negative stiffness, rejected by the friction model, located by key.
    let negative = example.replacen("sigma0 = 2.0", "sigma0 = -2.0", 1);
    let line = negative.lines().position(|l| l.starts_with("sigma0")).unwrap() + 1;
    let p = write_config(&dir, &negative);
    let (code, _, err) = furuta(&["run", "--config", p.to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(err.contains(&format!("c.toml:{line}:")) && err.contains("sigma0"), "{err}");
    // Wrong type.
    let p = write_config(&dir, &example.replacen("horizon = 10.0", "horizon = \"long\"", 1));
    let (code, _, err) = furuta(&["run", "--config", p.to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(err.contains("c.toml:"), "{err}");
    // Missing file.
    let (code, _, err) = furuta(&["run", "--config", "/nonexistent/x.toml"]);
    assert_eq!(code, 1);
    assert!(err.contains("/nonexistent/x.toml"), "{err}");
}

#[test]
fn config_run_writes_outputs() {
    let dir = tmp("run");
    let example =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/configs/example.toml"))
            .unwrap();
    let short = example.replacen("horizon = 10.0", "horizon = 1.0", 1);
    let p = write_config(&dir, &short);
    let (code, out, err) = furuta(&[
        "run",
        "--config",
        p.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
        "--no-figures",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("my-dahl-pi-pos"));
    let csv = std::fs::read_to_string(dir.join("my-dahl-pi-pos.csv")).unwrap();
    assert!(csv.starts_with("t,theta,theta_dot,phi,phi_dot"));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["scenarios"][0]["status"], "ok");
    assert!(summary["scenarios"][0]["J"].as_f64().unwrap() > 0.0);
}

#[test]
fn every_registered_scenario_round_trips_through_toml() {
    for spec in experiments::registry::all() {
        let text = experiments::config::to_toml(&spec).unwrap();
        let back = experiments::config::parse(&text, Path::new("roundtrip.toml")).unwrap();
        assert_eq!(back, spec, "{}", spec.id);
    }
}
