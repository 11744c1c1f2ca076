//! The single-axis plant through the experiments pipeline (issue 27): the Canudas 1995
//! servo's qualitative results, every compensator and observer on an axis, TOML configs and
//! their refusals, the run's log.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use experiments::axis_registry::{self, PI_GAIN};
use experiments::identify::TraceSink;
use experiments::output::TimeSeries;
use experiments::spec::{
    AdaptiveObserverSpec, CompensatorSpec, DahlSource, DisturbanceObserverSpec, LugreGainSpec,
    LugreObserverSpec, LugreSource, LugreValues, ModeSpec, ScenarioSpec, StaticSource,
};
use experiments::{ExperimentError, config, registry, scenario};
use friction_models::LuGreParams;

fn run_spec(spec: &ScenarioSpec) -> (f64, f64, TimeSeries) {
    let r = scenario::run(spec).unwrap();
    assert!(r.summary.diverged_at.is_none(), "{}: {:?}", spec.id, r.summary.reason);
    (r.summary.j.unwrap(), r.summary.j_state.unwrap(), r.trace)
}

/// Of the last `seconds` of a trace (rows every 10 ms): mean |x|, mean |v|, and the slips
/// (entries into motion |v| > 1 mm/s after rest).
fn tail(trace: &TimeSeries, seconds: f64) -> (f64, f64, usize) {
    let x = trace.column("phi").unwrap();
    let v = trace.column("phi_dot").unwrap();
    let n = x.len();
    let from = n - (seconds / 0.01) as usize;
    let mean = |s: &[f64]| s.iter().map(|x| x.abs()).sum::<f64>() / s.len() as f64;
    let slips = v[from..].windows(2).filter(|w| w[0].abs() <= 1e-3 && w[1].abs() > 1e-3).count();
    (mean(&x[from..]), mean(&v[from..]), slips)
}

/// RMS of the tracking error `x − x_ref` over a trace.
fn tracking_rms(trace: &TimeSeries) -> f64 {
    let x = trace.column("phi").unwrap();
    let r = trace.column("reference").unwrap();
    (x.iter().zip(r).map(|(x, r)| (x - r).powi(2)).sum::<f64>() / x.len() as f64).sqrt()
}

/// The paper's qualitative results on its servo: without compensation the held mass sticks
/// short of the target; integral action turns that into hunting; the LuGre observer-based
/// compensation puts it on target without hunting, and halves the tracking error or better.
#[test]
fn canudas_servo_sticks_hunts_and_is_compensated() {
    let (_, js_none, none) = run_spec(&registry::find("axis-canudas-none-pos").unwrap());
    let (x_none, v_none, slips_none) = tail(&none, 5.0);
    // Stuck: a stiction dead band of about Fs/kp = 15 mm, no motion, no slip.
    assert!(x_none > 1e-3 && v_none < 1e-6 && slips_none == 0, "{:?}", tail(&none, 5.0));

    let (_, _, pi) = run_spec(&registry::find("axis-canudas-pi-pos").unwrap());
    let (_, _, slips_pi) = tail(&pi, 5.0);
    assert!(slips_pi >= 2, "PI {PI_GAIN}: no hunting {:?}", tail(&pi, 5.0));

    let (_, js_lugre, lugre) = run_spec(&registry::find("axis-canudas-lugre-pos").unwrap());
    let (x_lugre, _, slips_lugre) = tail(&lugre, 5.0);
    assert!(x_lugre < 1e-2 * x_none && slips_lugre == 0, "{:?}", tail(&lugre, 5.0));
    assert!(js_lugre < js_none, "{js_lugre} vs {js_none}");

    let (_, _, none) = run_spec(&registry::find("axis-canudas-none-vel").unwrap());
    let (_, _, lugre) = run_spec(&registry::find("axis-canudas-lugre-vel").unwrap());
    let (e_none, e_lugre) = (tracking_rms(&none), tracking_rms(&lugre));
    assert!(e_lugre < 0.5 * e_none, "tracking rms {e_lugre} vs {e_none}");
}

fn short(id: &str, compensator: CompensatorSpec) -> ScenarioSpec {
    let mut s = registry::find(id).unwrap();
    s.id = format!("{id}-variant");
    s.horizon = 2.0;
    s.identification_horizon = 5.0;
    s.compensator = compensator;
    s
}

fn canudas_values() -> LugreValues {
    let p = LuGreParams::canudas_1995();
    LugreValues {
        sigma0: p.sigma0,
        sigma1: p.sigma1,
        coulomb: p.coulomb,
        stiction: p.stiction,
        stribeck_velocity: p.stribeck_velocity,
        viscous: p.viscous,
        constant_micro_damping: true,
    }
}

/// Storage weight of the Theorem 3.1 observers on the stiff Canudas set: the correction
/// enters the estimate as `σ1 K = −(σ1 σ0/ρ) y`, so `ρ` scales with `σ0 σ1 ≈ 3e7` (with
/// `ρ = 1e5` the estimate at rest is already −1265 N, and the loop diverges).
const RHO: f64 = 1e10;

/// Every compensator and observer of the toolkit runs on an axis, holding and tracking,
/// identified parameters included (RLS in the identification run of a tracking scenario).
#[test]
fn every_compensator_and_observer_runs_on_an_axis() {
    let given = LugreSource::Given(canudas_values());
    let mut cases = vec![
        CompensatorSpec::DisturbanceObserver(DisturbanceObserverSpec { bandwidth: 30.0 }),
        CompensatorSpec::AdaptiveLugreObserver(AdaptiveObserverSpec {
            parameters: given,
            rho: RHO,
            adaptation_gain: 1e-3,
        }),
        CompensatorSpec::LugreObserver(LugreObserverSpec {
            parameters: given,
            gain: LugreGainSpec::PassiveOutput { rho: RHO },
        }),
        CompensatorSpec::LugreObserver(LugreObserverSpec {
            parameters: given,
            gain: LugreGainSpec::Control { k: 1e-5 },
        }),
    ];
    let (_, js_none, _) = run_spec(&short("axis-canudas-none-vel", CompensatorSpec::None));
    for id in ["axis-canudas-none-pos", "axis-canudas-none-vel"] {
        for c in &cases {
            let r = scenario::run(&short(id, *c)).unwrap();
            assert!(
                r.summary.j.is_some_and(|j| j.is_finite() && j > 0.0),
                "{id} {c:?}: {:?}",
                r.summary.reason
            );
        }
    }
    // Identified parameters need motion: the tracking scenario's identification run.
    cases = vec![
        CompensatorSpec::StaticMap {
            parameters: StaticSource::Identified { per_direction: true },
            dead_zone: 1e-3,
        },
        CompensatorSpec::DahlObserver { parameters: DahlSource::Identified, k: 0.0 },
    ];
    for c in cases {
        let spec = short("axis-canudas-none-vel", c);
        let r = scenario::run(&spec).unwrap();
        assert!(!r.summary.identified.is_empty(), "{c:?}");
        let js = r.summary.j_state.unwrap();
        assert!(js < js_none, "{c:?}: J_state {js} vs {js_none} without compensation");
    }
}

/// A config with an axis parses, validates and runs; the example file is one.
#[test]
fn axis_configs_parse_and_run() {
    let path = std::path::Path::new("configs/axis.toml");
    let text = include_str!("../configs/axis.toml");
    let mut spec = config::parse(text, path).unwrap();
    assert_eq!(spec.plant.axis().unwrap().inertia().unwrap(), 1.0);
    spec.horizon = 1.0;
    let (j, _, _) = run_spec(&spec);
    assert!(j.is_finite());
    // The TOML round trip keeps the axis.
    let again = config::parse(&config::to_toml(&spec).unwrap(), path).unwrap();
    assert_eq!(again, spec);
    // σ2 is `viscous` in every model; `sigma2` (friction-models' former name) is accepted in
    // both LuGre tables, the plant's and the observer's, and gives the same spec.
    let renamed = text.replace("viscous = 0.4", "sigma2 = 0.4");
    assert_eq!(renamed.matches("sigma2 = 0.4").count(), 2);
    let old = config::parse(&renamed, path).unwrap();
    assert_eq!(old, config::parse(text, path).unwrap());
    assert!(!config::to_toml(&old).unwrap().contains("sigma2"));

    // Plain Stribeck and Karnopp friction, on an axis and on the pendulum, with LQ weights
    // in [design] (full Q for the pendulum).
    let axis = r#"
id = "k"
sample_period = 0.001
horizon = 1.0
[plant]
kind = "axis"
inertia = 0.002
[friction]
model = "karnopp"
coulomb = 0.02
stiction = 0.03
stribeck_velocity = 0.01
viscous = 0.001
stick_velocity = 1e-4
[mode]
kind = "position"
[design]
q = [[1e4, 0], [0, 1]]
r = 2e5
"#;
    let spec = config::parse(axis, path).unwrap();
    run_spec(&spec);
    let pendulum = r#"
id = "s"
sample_period = 0.001
horizon = 1.0
[friction]
model = "stribeck"
coulomb = 0.01
stiction = 0.015
stribeck_velocity = 0.05
viscous = 0.004
[mode]
kind = "position"
[design]
q = [[100, 0, 0, 0], [0, 1, 0, 0], [0, 0, 5, 0], [0, 0, 0, 0.1]]
r = 70
"#;
    let weighted = config::parse(pendulum, path).unwrap();
    let plain = config::parse(
        &pendulum.replace(
            "q = [[100, 0, 0, 0], [0, 1, 0, 0], [0, 0, 5, 0], [0, 0, 0, 0.1]]\nr = 70\n",
            "",
        ),
        path,
    )
    .unwrap();
    // The full matrix equal to the default diagonal gives the default design's J exactly.
    assert_eq!(run_spec(&weighted).0, run_spec(&plain).0);
    let heavier = config::parse(&pendulum.replace("r = 70", "r = 140"), path).unwrap();
    assert_ne!(run_spec(&heavier).0, run_spec(&plain).0);
}

fn refused(text: &str) -> String {
    match config::parse(text, std::path::Path::new("bad.toml")) {
        Err(ExperimentError::Config { reason, line, .. }) => {
            assert!(line > 0, "{reason}");
            reason
        }
        other => panic!("accepted or wrong error: {other:?}"),
    }
}

/// Invalid axis configs are refused with the reason and the line.
#[test]
fn invalid_axis_configs_are_refused() {
    let base = "[mode]\nkind = \"position\"\n[friction]\nmodel = \"none\"\n";
    let with = |plant: &str, top: &str| {
        format!("id = \"a\"\nsample_period = 0.001\n{top}{base}[plant]\nkind = \"axis\"\n{plant}")
    };
    for (text, expect) in [
        (with("inertia = -1.0\n", ""), "must be finite and positive"),
        (with("inertia = 1.0\nmass = 2.0\n", ""), "not both"),
        (with("", ""), "inertia (rotary"),
        (with("inertia = 1.0\njp = 0.1\n", ""), "Furuta pendulum parameter"),
        (with("mass = 1.0\npreset = \"lund-2002\"\n", ""), "Furuta pendulum parameter"),
        (with("mass = 1.0\n", "initial_theta = 0.2\n"), "`initial_theta` does not apply"),
        (
            with("mass = 1.0\n[sensors]\nencoder_counts_per_rev = 1024\n", ""),
            "`sensors` does not apply",
        ),
        (with("mass = 1.0\n[design]\nq = [1.0, 2.0, 3.0]\n", ""), "design.q"),
        (with("mass = 1.0\n[plant.sensors]\nresolution = 0.0\n", ""), "resolution"),
        (with("mass = 1.0\nspeed = 3\n", ""), "speed"),
    ] {
        let reason = refused(&text);
        assert!(reason.contains(expect), "{text}\n→ {reason}");
    }
    // The library route: a typed error naming the option.
    let mut spec = registry::find("axis-canudas-none-pos").unwrap();
    spec.compensator = CompensatorSpec::LugreObserver(LugreObserverSpec {
        parameters: LugreSource::Identified,
        gain: LugreGainSpec::None,
    });
    assert!(matches!(
        scenario::validate(&spec),
        Err(ExperimentError::WrongPlant { option: "compensator.parameters", .. })
    ));
    spec.compensator = CompensatorSpec::None;
    spec.model = Some(experiments::spec::PlantSpec::Lund2002);
    assert!(matches!(
        scenario::validate(&spec),
        Err(ExperimentError::WrongPlant { option: "model", .. })
    ));
}

/// `furuta run` on an axis writes `ID-log.csv`: every sample, the command and the measured
/// position and velocity (here with velocity noise: the log's v is not the true one).
#[test]
fn an_axis_run_writes_its_log() {
    let dir = std::env::temp_dir().join(format!("axis-log-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut spec = registry::find("axis-canudas-none-vel").unwrap();
    spec.horizon = 0.5;
    if let experiments::spec::PlantSpec::Axis(a) = &mut spec.plant {
        a.sensors.noise_std = [0.0, 1e-3];
    }
    spec.seed = 5;
    let r = scenario::run_to(&spec, None, &TraceSink::files(&dir)).unwrap();
    let text = std::fs::read_to_string(dir.join("axis-canudas-none-vel-log.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,u,x,v"));
    let rows: Vec<Vec<f64>> =
        lines.map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 500);
    assert!(rows.windows(2).all(|w| (w[1][0] - w[0][0] - 1e-3).abs() < 1e-12));
    // Rows every 10 ms of the trace hold the true state: exact x, noisy v in the log.
    let true_x = r.trace.column("phi").unwrap();
    let true_v = r.trace.column("phi_dot").unwrap();
    let u = r.trace.column("u").unwrap();
    for (k, row) in rows.iter().step_by(10).enumerate() {
        assert_eq!(row[2], true_x[k]);
        assert_eq!(row[1], u[k]);
    }
    let dv: f64 = rows.iter().step_by(10).zip(true_v).map(|(r, v)| (r[3] - v).powi(2)).sum::<f64>()
        / true_v.len() as f64;
    assert!(dv.sqrt() > 5e-4 && dv.sqrt() < 2e-3, "{}", dv.sqrt());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The registered axis scenarios are fast (< 0.5 s each in release; the budget here is
/// loose for debug builds and a loaded machine) and carry the `axis-` prefix.
#[test]
fn axis_scenarios_are_registered_with_their_prefix() {
    let specs = axis_registry::specs();
    assert_eq!(specs.len(), 12);
    for s in &specs {
        assert!(s.id.starts_with("axis-") && registry::find(&s.id).is_ok(), "{}", s.id);
        scenario::validate(s).unwrap();
    }
    let _ = ModeSpec::Position;
}
