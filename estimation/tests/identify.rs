//! `identify_friction` on logs of a simulated single axis `J a = u − F` with known friction:
//! the parameters come back within stated tolerances, and logs that cannot identify a model
//! are refused or flagged.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use estimation::{AxisLog, EstimationError, FrictionModelKind, Inertia, identify_friction};
use friction_models::{FrictionModel, LuGre, LuGreParams, MicroDamping};
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

const J: f64 = 0.01;
const H: f64 = 1e-3;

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

struct Log {
    t: Vec<f64>,
    u: Vec<f64>,
    x: Vec<f64>,
    v: Vec<f64>,
}

impl Log {
    fn axis(&self) -> AxisLog<'_> {
        AxisLog { t: &self.t, u: &self.u, x: Some(&self.x), v: Some(&self.v) }
    }
}

/// The experiment a user would run: a PI speed loop through a staircase of speeds in both
/// directions (`speeds`), back to rest, then (if `presliding`) open-loop torque sinusoids
/// below break-away. Plant stepped 50 times per sample with the exact bristle update;
/// velocity measured with noise of standard deviation `noise` (seeded).
fn experiment(f: &LuGre, speeds: &[f64], presliding: bool, noise: f64, seed: u64) -> Log {
    let mut reference = Vec::new();
    for &s in speeds.iter().chain(speeds.iter().map(|s| -s).collect::<Vec<_>>().iter()) {
        reference.extend(std::iter::repeat_n(Some(s), 1000));
    }
    reference.extend(std::iter::repeat_n(Some(0.0), 500));
    if presliding {
        reference.extend(std::iter::repeat_n(None, 3000));
    }
    run(f, &reference, noise, seed)
}

/// The axis under the PI speed loop following `reference` (`None`: open-loop torque
/// sinusoid at half the stiction level, 3 Hz).
fn run(f: &LuGre, reference: &[Option<f64>], noise: f64, seed: u64) -> Log {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let normal = Normal::new(0.0, noise.max(f64::MIN_POSITIVE)).unwrap();
    let (mut x, mut v, mut z) = (0.0, 0.0, 0.0);
    let mut log = Log { t: vec![], u: vec![], x: vec![], v: vec![] };
    let mut integral = 0.0;
    let mut open_start = None;
    for (k, r) in reference.iter().enumerate() {
        let t = k as f64 * H;
        let vm = v + if noise > 0.0 { normal.sample(&mut rng) } else { 0.0 };
        let u = if let Some(r) = r {
            let e = r - vm;
            integral += H * e;
            1.0 * e + 20.0 * integral
        } else {
            let t0 = *open_start.get_or_insert(t);
            0.5 * f.params().stiction * (2.0 * std::f64::consts::PI * 3.0 * (t - t0)).sin()
        };
        log.t.push(t);
        log.u.push(u);
        log.x.push(x);
        log.v.push(vm);
        let n = 50;
        let dt = H / f64::from(n);
        for _ in 0..n {
            let (z1, force) = f.advance_with_mean_force(v, z, dt);
            z = z1;
            let v1 = v + dt * (u - force) / J;
            x += 0.5 * (v + v1) * dt;
            v = v1;
        }
    }
    log
}

fn speeds() -> Vec<f64> {
    vec![0.02, 0.035, 0.05, 0.075, 0.1, 0.15, 0.25, 0.4, 0.7, 1.0, 1.5, 2.0]
}

fn rel(a: f64, b: f64) -> f64 {
    (a / b - 1.0).abs()
}

#[test]
fn lugre_parameters_come_back_from_a_noisy_log() {
    let f = truth().check().unwrap();
    let log = experiment(&f, &speeds(), true, 1e-3, 7);
    let id = identify_friction(&log.axis(), Inertia::Known(J), FrictionModelKind::LuGre).unwrap();
    let p = id.lugre().unwrap_or_else(|e| panic!("{e}\n{}", id.to_toml()));
    let t = truth();
    assert!(rel(p.coulomb, t.coulomb) < 0.03, "{}", id.to_toml());
    // The loop's jitter (it feeds back the noisy velocity) spreads the velocity within each
    // low-speed block, and the mean friction over a spread on the steep part of the curve
    // falls below the curve: fs comes out about 7 % low at 1e-3 rad/s noise.
    assert!(rel(p.stiction, t.stiction) < 0.1, "{}", id.to_toml());
    assert!(rel(p.stribeck_velocity, t.stribeck_velocity) < 0.25, "{}", id.to_toml());
    assert!((p.viscous - t.viscous).abs() < 3e-3, "{}", id.to_toml());
    assert!(rel(p.sigma0, t.sigma0) < 0.15, "{}", id.to_toml());
    assert!(rel(p.sigma1, t.sigma1) < 0.5, "{}", id.to_toml());
    assert!(id.fit.r_squared > 0.5, "{:?}", id.fit);
    // The standard errors count the noise, not that bias: coulomb and sigma0 lie within four
    // of theirs (plus 2 %) of the truth.
    for (name, truth) in [("coulomb", t.coulomb), ("sigma0", t.sigma0)] {
        let q = id.parameter(name).unwrap();
        assert!((q.value.unwrap() - truth).abs() < 4.0 * q.std_error + 0.02 * truth, "{q:?}");
    }
}

#[test]
fn no_presliding_content_leaves_sigma0_unidentified() {
    // Only gross sliding, the speed swept slowly between 0.02 and 1.02 rad/s in one
    // direction (the start, from rest, cut off): the bristle stays at its steady state.
    let f = truth().check().unwrap();
    let reference: Vec<Option<f64>> =
        (0..22_000).map(|k| Some(0.52 - 0.5 * (f64::from(k) * H * 0.6).cos())).collect();
    let mut log = run(&f, &reference, 1e-3, 8);
    let cut = 2000;
    for c in [&mut log.t, &mut log.u, &mut log.x, &mut log.v] {
        c.drain(..cut);
    }
    let id = identify_friction(&log.axis(), Inertia::Known(J), FrictionModelKind::LuGre).unwrap();
    let s0 = id.parameter("sigma0").unwrap();
    assert_eq!(s0.value, None, "{}", id.to_toml());
    assert!(s0.not_identified.as_deref().unwrap().contains("presliding"), "{s0:?}");
    assert!(id.to_toml().contains("# sigma0 = ?  # not identified"), "{}", id.to_toml());
    assert!(!id.is_complete());
}

#[test]
fn stribeck_and_coulomb_viscous_fits_recover_the_static_curve() {
    let f = truth().check().unwrap();
    let log = experiment(&f, &speeds(), false, 1e-3, 9);
    let id =
        identify_friction(&log.axis(), Inertia::Known(J), FrictionModelKind::Stribeck).unwrap();
    assert!(rel(id.value("coulomb").unwrap(), 0.1) < 0.03, "{}", id.to_toml());
    assert!(rel(id.value("stiction").unwrap(), 0.15) < 0.05, "{}", id.to_toml());
    // Positions only (the velocity is differentiated from them).
    let axis = AxisLog { v: None, ..log.axis() };
    let id =
        identify_friction(&axis, Inertia::Known(J), FrictionModelKind::CoulombViscous).unwrap();
    for dir in ["positive", "negative"] {
        // A Coulomb–viscous line through a Stribeck curve: fc between fc and fs.
        let fc = id.value(&format!("{dir}.coulomb")).unwrap();
        assert!(fc > 0.095 && fc < 0.15, "{}", id.to_toml());
    }
}

#[test]
fn the_inertia_is_identified_when_the_log_accelerates() {
    let f = truth().check().unwrap();
    let log = experiment(&f, &speeds(), false, 1e-4, 10);
    let id =
        identify_friction(&log.axis(), Inertia::Identify, FrictionModelKind::Stribeck).unwrap();
    assert!(id.inertia_identified);
    let j = id.inertia.value.unwrap();
    assert!(rel(j, J) < 0.1, "{j} {}", id.to_toml());
    assert!(id.to_toml().contains("# inertia identified"));
}

#[test]
fn two_velocity_levels_are_refused_for_a_stribeck_curve() {
    let f = truth().check().unwrap();
    let log = experiment(&f, &[0.5, 1.0], false, 0.0, 11);
    let e =
        identify_friction(&log.axis(), Inertia::Known(J), FrictionModelKind::Stribeck).unwrap_err();
    assert!(matches!(e, EstimationError::NotIdentifiable { .. }), "{e}");
    assert!(e.to_string().contains("distinct steady speed levels"), "{e}");
}

#[test]
fn a_velocity_in_degrees_is_named_as_a_unit_mistake() {
    let f = truth().check().unwrap();
    let mut log = experiment(&f, &speeds()[..4], false, 0.0, 12);
    for v in &mut log.v {
        *v = v.to_degrees();
    }
    let e = identify_friction(&log.axis(), Inertia::Known(J), FrictionModelKind::Dahl).unwrap_err();
    assert!(matches!(e, EstimationError::VelocityNotDerivative { .. }), "{e}");
}

/// The axis J = 0.01 of `identify_friction`'s example with directional friction
/// (fc± = 0.12/0.08, fv± = 0.05/0.03), driven by a slow sinusoid 0.4 sin(2t), stuck while
/// |u| ≤ fc, simulated 20 steps per 1 ms sample; velocity logged exactly.
fn directional_log() -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let (mut t, mut u, mut v) = (vec![], vec![], vec![]);
    let mut w: f64 = 0.0;
    for k in 0..20_000 {
        let tk = f64::from(k) * H;
        let uk = 0.4 * (2.0 * tk).sin();
        t.push(tk);
        u.push(uk);
        v.push(w);
        for _ in 0..20 {
            let (fc, fv) =
                if w > 0.0 || (w == 0.0 && uk > 0.0) { (0.12, 0.05) } else { (0.08, 0.03) };
            let f = if w.abs() < 1e-9 && uk.abs() <= fc { uk } else { fc * w.signum() + fv * w };
            let next = w + H / 20.0 * (uk - f) / J;
            w = if next * w < 0.0 { 0.0 } else { next };
        }
    }
    (t, u, v)
}

#[test]
fn the_symmetric_coulomb_viscous_fit_of_directional_friction_is_the_mean_of_the_directions() {
    let (t, u, v) = directional_log();
    let log = AxisLog { t: &t, u: &u, x: None, v: Some(&v) };
    for inertia in [Inertia::Known(J), Inertia::Identify] {
        let id = identify_friction(&log, inertia, FrictionModelKind::CoulombViscous).unwrap();
        let table = id.to_toml();
        // Exact data: each direction's line is recovered, and the symmetric parameters are
        // their means (a symmetric line alone gave fc = 0.243, fv = 0.011 on this log).
        for (name, want) in [
            ("positive.coulomb", 0.12),
            ("negative.coulomb", 0.08),
            ("positive.viscous", 0.05),
            ("negative.viscous", 0.03),
            ("coulomb", 0.10),
            ("viscous", 0.04),
        ] {
            let got = id.value(name).unwrap();
            assert!(rel(got, want) < 1e-3, "{name} = {got}, want {want}\n{table}");
        }
        assert!(rel(id.inertia.value.unwrap(), J) < 1e-3, "{table}");
    }
    // One direction only (the positive half-waves): the symmetric line, fc = fc⁺.
    let keep: Vec<usize> = (0..t.len()).filter(|&k| v[k] >= 0.0).collect();
    let pick = |s: &[f64]| keep.iter().map(|&k| s[k]).collect::<Vec<_>>();
    let (t1, u1, v1) = (pick(&t), pick(&u), pick(&v));
    let log = AxisLog { t: &t1, u: &u1, x: None, v: Some(&v1) };
    let id = identify_friction(&log, Inertia::Known(J), FrictionModelKind::CoulombViscous).unwrap();
    assert!(rel(id.value("coulomb").unwrap(), 0.12) < 1e-3, "{}", id.to_toml());
    assert!(id.value("negative.coulomb").is_none(), "{}", id.to_toml());
}
