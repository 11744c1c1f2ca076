//! `furuta identify`: a CSV log of a simulated axis with known LuGre friction in, the
//! `[friction]` table a scenario config accepts out; bad logs get their line.
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests may unwrap.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

use friction_models::{FrictionModel, LuGreParams, MicroDamping};

const J: f64 = 0.01;
const H: f64 = 1e-3;

fn furuta(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_furuta")).args(args).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("furuta-identify-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn truth() -> LuGreParams {
    LuGreParams {
        sigma0: 50.0,
        sigma1: 0.3,
        viscous: 0.02,
        coulomb: 0.1,
        stiction: 0.15,
        stribeck_velocity: 0.1,
        micro_damping: MicroDamping::Constant,
    }
}

/// Rows `(time, torque, angle, speed)` of an axis `J a = u − F` under a PI speed loop through
/// a staircase of speeds in both directions, then open-loop torque below break-away.
fn rows() -> Vec<[f64; 4]> {
    let f = truth().check().unwrap();
    let speeds = [0.02, 0.035, 0.05, 0.075, 0.1, 0.15, 0.25, 0.4, 0.7, 1.0, 1.5, 2.0];
    let mut reference: Vec<Option<f64>> = Vec::new();
    for s in
        speeds.iter().chain(speeds.iter()).enumerate().map(|(i, s)| if i < 12 { *s } else { -s })
    {
        reference.extend(std::iter::repeat_n(Some(s), 800));
    }
    reference.extend(std::iter::repeat_n(Some(0.0), 500));
    reference.extend(std::iter::repeat_n(None, 2000));
    let (mut x, mut v, mut z, mut integral) = (0.0, 0.0, 0.0, 0.0);
    let mut out = Vec::new();
    let mut open = None;
    for (k, r) in reference.iter().enumerate() {
        let t = k as f64 * H;
        let u = if let Some(r) = r {
            integral += H * (r - v);
            (r - v) + 20.0 * integral
        } else {
            let t0 = *open.get_or_insert(t);
            0.075 * (2.0 * std::f64::consts::PI * 3.0 * (t - t0)).sin()
        };
        out.push([t, u, x, v]);
        for _ in 0..50 {
            let dt = H / 50.0;
            let (z1, force) = f.advance_with_mean_force(v, z, dt);
            z = z1;
            let v1 = v + dt * (u - force) / J;
            x += 0.5 * (v + v1) * dt;
            v = v1;
        }
    }
    out
}

fn write_csv(path: &Path, header: &str, rows: &[[f64; 4]], edit: impl Fn(usize, &mut [String; 4])) {
    let mut text = String::from(header);
    text.push('\n');
    for (i, r) in rows.iter().enumerate() {
        let mut cells = r.map(|x| format!("{x:e}"));
        edit(i, &mut cells);
        writeln!(text, "{}", cells.join(",")).unwrap();
    }
    std::fs::write(path, text).unwrap();
}

/// The `[friction]` table identified from a log, put into a registered LuGre scenario's
/// config, parses into exactly the identified values.
#[test]
fn identified_table_is_a_config_table() {
    let dir = tmp("ok");
    let log = dir.join("log.csv");
    write_csv(&log, "time,torque,angle,speed", &rows(), |_, _| {});
    let out = dir.join("friction.toml");
    let j = J.to_string();
    let (code, stdout, stderr) = furuta(&[
        "identify",
        log.to_str().unwrap(),
        "--model",
        "lugre",
        "--inertia",
        &j,
        "--columns",
        "t=time,u=torque,x=angle,v=speed",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    let table = std::fs::read_to_string(&out).unwrap();
    assert!(stdout.starts_with(&table), "{stdout}");
    assert!(table.contains("# fit: rms residual"), "{table}");
    // Into a registered scenario: its [friction] table replaced by ours.
    let spec = experiments::registry::all()
        .into_iter()
        .find(|s| matches!(s.friction, experiments::spec::FrictionSpec::Lugre { .. }))
        .unwrap();
    let text = experiments::config::to_toml(&spec).unwrap();
    let start = text.find("[friction]").unwrap();
    let end = text[start + 1..].find("\n[").map_or(text.len(), |e| start + 1 + e + 1);
    let config = format!("{}{}{}", &text[..start], table, &text[end..]);
    let parsed = experiments::config::parse(&config, Path::new("identified.toml"))
        .unwrap_or_else(|e| panic!("{e}\n{config}"));
    let experiments::spec::FrictionSpec::Lugre { sigma0, coulomb, stiction, viscous, .. } =
        parsed.friction
    else {
        panic!("{:?}", parsed.friction)
    };
    let t = truth();
    assert!((sigma0 / t.sigma0 - 1.0).abs() < 0.15, "{table}");
    assert!((coulomb / t.coulomb - 1.0).abs() < 0.03, "{table}");
    // fs comes out about 7 % low: the mean friction over the loop's velocity spread on the
    // steep low-speed part of the curve lies below the curve (measured −6.5 %).
    assert!((stiction / t.stiction - 1.0).abs() < 0.1, "{table}");
    assert!((viscous - t.viscous).abs() < 3e-3, "{table}");
    // --out never overwrites.
    let (code, _, stderr) = furuta(&[
        "identify",
        log.to_str().unwrap(),
        "--model",
        "stribeck",
        "--inertia",
        &j,
        "--columns",
        "t=time,u=torque,x=angle,v=speed",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{stderr}");
    assert_eq!(std::fs::read_to_string(&out).unwrap(), table);
}

/// Each bad log is one error line naming the file and the line of the problem.
#[test]
fn bad_logs_name_their_line() {
    let dir = tmp("bad");
    let rows: Vec<[f64; 4]> = rows().into_iter().take(4000).collect();
    let run = |name: &str, header: &str, edit: &dyn Fn(usize, &mut [String; 4]), extra: &[&str]| {
        let log = dir.join(name);
        write_csv(&log, header, &rows, edit);
        let mut args = vec![
            "identify",
            log.to_str().unwrap(),
            "--model",
            "coulomb-viscous",
            "--inertia",
            "0.01",
        ];
        args.extend_from_slice(extra);
        let (code, _, err) = furuta(&args);
        assert_eq!(code, 1, "{name}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        err
    };
    // Missing column: the header is line 1.
    let err = run("missing.csv", "time,u,x,v", &|_, _| {}, &[]);
    assert!(err.contains("missing.csv:1:0:") && err.contains("no column `t`"), "{err}");
    let err = run("unmapped.csv", "t,u,x,v", &|_, _| {}, &["--columns", "u=torque"]);
    assert!(err.contains("no column `torque`"), "{err}");
    let err = run("unknown.csv", "t,u,x,v", &|_, _| {}, &["--columns", "w=speed"]);
    assert!(err.contains("unknown signal `w`"), "{err}");
    // Row 100 (file line 102): not a number, NaN, repeated time.
    let err = run(
        "text.csv",
        "t,u,x,v",
        &|i, c| {
            if i == 100 {
                c[1] = "0.1.2".into();
            }
        },
        &[],
    );
    assert!(err.contains("text.csv:102:2:") && err.contains("not a number"), "{err}");
    let err = run(
        "nan.csv",
        "t,u,x,v",
        &|i, c| {
            if i == 100 {
                c[3] = "NaN".into();
            }
        },
        &[],
    );
    assert!(err.contains("nan.csv:102:4:") && err.contains("not a finite"), "{err}");
    let err = run(
        "repeat.csv",
        "t,u,x,v",
        &|i, c| {
            if i == 100 {
                c[0] = format!("{:e}", 99.0 * H);
            }
        },
        &[],
    );
    assert!(err.contains("repeat.csv:102:1:") && err.contains("repeats"), "{err}");
    // Time that goes back, an infinite command, a row with a missing field.
    let err = run(
        "back.csv",
        "t,u,x,v",
        &|i, c| {
            if i == 100 {
                c[0] = format!("{:e}", 50.0 * H);
            }
        },
        &[],
    );
    assert!(err.contains("back.csv:102:1:") && err.contains("goes back"), "{err}");
    let err = run(
        "inf.csv",
        "t,u,x,v",
        &|i, c| {
            if i == 100 {
                c[1] = "inf".into();
            }
        },
        &[],
    );
    assert!(err.contains("inf.csv:102:2:") && err.contains("not a finite"), "{err}");
    let ragged = dir.join("ragged.csv");
    write_csv(&ragged, "t,u,x,v", &rows, |_, _| {});
    let text = std::fs::read_to_string(&ragged).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    lines[101] = lines[101].rsplit_once(',').unwrap().0.to_owned();
    std::fs::write(&ragged, lines.join("\n") + "\n").unwrap();
    let (code, _, err) = furuta(&["identify", ragged.to_str().unwrap(), "--model", "dahl"]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("ragged.csv:102:") && err.contains("unreadable row"), "{err}");
    // A header without rows.
    let empty = dir.join("empty.csv");
    std::fs::write(&empty, "t,u,x,v\n").unwrap();
    let (code, _, err) = furuta(&["identify", empty.to_str().unwrap(), "--model", "dahl"]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("empty.csv:") && err.contains("need at least"), "{err}");
    // A velocity in degrees per second: not the derivative of the angle.
    let err = run(
        "deg.csv",
        "t,u,x,v",
        &|_, c| c[3] = format!("{:e}", c[3].parse::<f64>().unwrap().to_degrees()),
        &[],
    );
    assert!(err.contains("deg.csv:") && err.contains("not the derivative"), "{err}");
    // Too short.
    let short = dir.join("short.csv");
    write_csv(&short, "t,u,x,v", &rows[..5], |_, _| {});
    let (code, _, err) = furuta(&["identify", short.to_str().unwrap(), "--model", "dahl"]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("short.csv:6:") && err.contains("need at least"), "{err}");
}
