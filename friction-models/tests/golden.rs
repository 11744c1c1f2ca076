//! The LuGre golden experiments (SPEC §2.1) behave as Canudas de Wit et al. (1995) show.

#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests may unwrap.

use friction_models::golden::{
    self, BreakawayConfig, PreslidingConfig, StickSlipConfig, UnitMassState, unit_mass_step,
};
use friction_models::{FrictionModel, LuGre};

fn value_at(time: &[f64], series: &[f64], t: f64) -> f64 {
    let i = time.iter().position(|&s| s >= t - 1e-9).unwrap();
    series[i]
}

#[test]
fn presliding_is_a_small_hysteretic_spring() {
    let config = PreslidingConfig::default();
    let p = golden::presliding();
    let max_x = p.displacement.iter().fold(0.0_f64, |a, &b| a.max(b.abs()));
    let max_v = p.velocity.iter().fold(0.0_f64, |a, &b| a.max(b.abs()));
    // Micrometre range, no gross sliding (velocity stays below vs = 1 mm/s).
    assert!(max_x > 1e-6 && max_x < 1e-4, "max |x| = {max_x:e}");
    assert!(max_v < 1e-3, "max |v| = {max_v:e}");
    // Spring-like: the displacement follows the force's sign.
    let t = config.ramp_time;
    assert!(value_at(&p.time, &p.displacement, t) > 0.0);
    assert!(value_at(&p.time, &p.displacement, 3.0 * t) < 0.0);
    // Hysteresis: at u = 0 the falling and the rising branches are far apart.
    let x_fall = value_at(&p.time, &p.displacement, 2.0 * t);
    let x_rise = value_at(&p.time, &p.displacement, 4.0 * t);
    let x_span =
        value_at(&p.time, &p.displacement, t) - value_at(&p.time, &p.displacement, 3.0 * t);
    assert!(x_fall - x_rise > 0.2 * x_span, "branches {x_fall:e} / {x_rise:e}, span {x_span:e}");
    // The loop from t to 5t (u: P → −P → P) has non-zero area ∮ u dx.
    let (mut area, mut prev) = (0.0, None);
    for ((&tk, &u), &x) in p.time.iter().zip(&p.applied_force).zip(&p.displacement) {
        if tk >= t && tk <= 5.0 * t {
            if let Some((u0, x0)) = prev {
                area += f64::midpoint(u, u0) * (x - x0);
            }
            prev = Some((u, x));
        }
    }
    assert!(area.abs() > 0.1 * config.peak_force * x_span, "loop area {area:e}");
}

#[test]
fn frictional_lag_loops_widen_with_frequency() {
    let loops = golden::frictional_lag(&[1.0, 10.0, 25.0]).unwrap();
    assert_eq!(loops.len(), 3);
    for l in &loops {
        assert!(l.loop_area > 0.0, "ω = {}: friction must lag", l.omega);
        assert_eq!(l.velocity.len(), l.friction.len());
        // The imposed velocity spans 0.5 .. 2.5 mm/s.
        let vmin = l.velocity.iter().copied().fold(f64::INFINITY, f64::min);
        assert!((vmin - 0.5e-3).abs() < 1e-6);
    }
    assert!(loops[0].loop_area < loops[1].loop_area && loops[1].loop_area < loops[2].loop_area);
    // At ω = 1 the loop is thin: close to the steady-state Stribeck curve.
    assert!(loops[2].loop_area > 5.0 * loops[0].loop_area);
}

#[test]
fn breakaway_force_falls_with_the_force_rate() {
    // Canudas de Wit et al. (1995) report that the break-away force decreases as the applied
    // force rises faster; the model reproduces that trend.
    let rates = [0.5, 2.0, 10.0, 50.0];
    let runs = golden::breakaway(&rates);
    let forces: Vec<f64> = runs.iter().map(|b| b.breakaway_force.unwrap()).collect();
    for w in forces.windows(2) {
        assert!(w[1] < w[0], "break-away forces {forces:?}");
    }
    // Slow ramps break away close to (below) the stiction level fs = 1.5 N, fast ones near fc.
    assert!(forces[0] > 1.4 && forces[0] < 1.5, "{forces:?}");
    assert!(forces[3] > 0.95 && forces[3] < 1.1, "{forces:?}");
    // And the mass really slides afterwards.
    for b in &runs {
        assert!(b.sliding_onset_force.is_some());
        assert!(b.velocity.last().unwrap() > &1e-2);
    }
}

#[test]
fn stick_slip_is_periodic_and_sticks() {
    let s = golden::stick_slip();
    let period = s.period.unwrap();
    assert!(s.slip_onsets.len() >= 5, "onsets {:?}", s.slip_onsets);
    let intervals: Vec<f64> = s.slip_onsets.windows(2).skip(1).map(|w| w[1] - w[0]).collect();
    for &i in &intervals {
        assert!((i - period).abs() < 1e-3 * period, "intervals {intervals:?}");
    }
    // The period is set by re-loading the spring from about 2fc − fs to fs at k·0.1 = 0.2 N/s
    // plus the slip: several seconds.
    assert!(period > 4.0 && period < 10.0, "period {period}");
    // Sticking: between slips the mass rests (|v| < 1 % of the puller speed) for over a second.
    let (t0, t1) = (s.slip_onsets[1], s.slip_onsets[2]);
    let stuck: usize = s
        .time
        .iter()
        .zip(&s.velocity)
        .filter(|&(&t, &v)| t > t0 && t < t1 && v.abs() < 1e-3)
        .count();
    let dt = s.time[1] - s.time[0];
    assert!(stuck as f64 * dt > 1.0, "stuck for {} s", stuck as f64 * dt);
    // The spring releases near the stiction level.
    let peak_spring = s.spring_force.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    assert!(peak_spring > 1.3 && peak_spring < 1.6, "peak spring force {peak_spring}");
}

#[test]
fn golden_results_are_converged_in_the_step() {
    let m = LuGre::canudas_1995();
    let coarse = StickSlipConfig { step: 2e-5, duration: 30.0, ..StickSlipConfig::default() };
    let fine = StickSlipConfig { step: 1e-5, ..coarse };
    let pc = golden::stick_slip_with(&m, &coarse).unwrap().period.unwrap();
    let pf = golden::stick_slip_with(&m, &fine).unwrap().period.unwrap();
    assert!((pc - pf).abs() < 1e-4 * pf, "period {pc} vs {pf}");

    let coarse = PreslidingConfig { step: 2e-5, ..PreslidingConfig::default() };
    let xc = golden::presliding_with(&m, &coarse).unwrap();
    let xf = golden::presliding();
    let last = |p: &golden::Presliding| *p.displacement.last().unwrap();
    assert!((last(&xc) - last(&xf)).abs() < 1e-4 * last(&xf).abs());

    let coarse = BreakawayConfig { step: 2e-5, ..BreakawayConfig::default() };
    let bc = golden::breakaway_with(&m, &[5.0], &coarse).unwrap();
    let bf = golden::breakaway(&[5.0]);
    let (fc, ff) = (bc[0].breakaway_force.unwrap(), bf[0].breakaway_force.unwrap());
    assert!((fc - ff).abs() < 1e-4 * ff, "{fc} vs {ff}");
}

#[test]
fn unit_mass_step_matches_fine_rk4() {
    // A fast force ramp (20 N/s for 0.1 s) drives the mass through presliding into sliding.
    let m = LuGre::canudas_1995();
    let applied = |t: f64, _x: f64, _v: f64| 20.0 * t;
    let (h, n) = (1e-5, 10_000_u32);
    let mut s = UnitMassState::default();
    for k in 0..n {
        s = unit_mass_step(&m, s, f64::from(k) * h, h, &applied).0;
    }
    // Reference: classical RK4 on (x, v, z) with a step 100× smaller (stable there).
    let rhs = |t: f64, y: [f64; 3]| {
        let [_, v, z] = y;
        [v, applied(t, y[0], v) - m.force(v, z), m.state_derivative(v, z)]
    };
    let hr = h / 100.0;
    let mut y = [0.0; 3];
    for k in 0..n * 100 {
        let t = f64::from(k) * hr;
        let add =
            |a: [f64; 3], b: [f64; 3], c: f64| [a[0] + c * b[0], a[1] + c * b[1], a[2] + c * b[2]];
        let k1 = rhs(t, y);
        let k2 = rhs(t + hr / 2.0, add(y, k1, hr / 2.0));
        let k3 = rhs(t + hr / 2.0, add(y, k2, hr / 2.0));
        let k4 = rhs(t + hr, add(y, k3, hr));
        for i in 0..3 {
            y[i] += hr / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
    assert!(y[1] > 0.01, "the mass must be sliding: v = {}", y[1]);
    assert!((s.position - y[0]).abs() < 1e-4 * y[0].abs(), "x {} vs {}", s.position, y[0]);
    assert!((s.velocity - y[1]).abs() < 1e-4 * y[1].abs(), "v {} vs {}", s.velocity, y[1]);
    assert!((s.bristle - y[2]).abs() < 1e-3 * y[2].abs(), "z {} vs {}", s.bristle, y[2]);
}

#[test]
fn invalid_configurations_are_errors() {
    let m = LuGre::canudas_1995();
    let bad = StickSlipConfig { step: 0.0, ..StickSlipConfig::default() };
    assert!(golden::stick_slip_with(&m, &bad).is_err());
    let bad = PreslidingConfig { record_every: 0, ..PreslidingConfig::default() };
    assert!(golden::presliding_with(&m, &bad).is_err());
    assert!(golden::breakaway_with(&m, &[-1.0], &BreakawayConfig::default()).is_err());
    assert!(golden::breakaway(&[f64::NAN])[0].breakaway_force.is_none());
}

/// Issue 15: `frictional_lag(&[0.0])` gave a NaN loop area; a frequency that is not positive
/// and finite is now a typed error naming it.
#[test]
fn frictional_lag_rejects_bad_frequencies() {
    for w in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(
            matches!(
                golden::frictional_lag(&[1.0, w]),
                Err(friction_models::FrictionError::InvalidParameter { name: "omega", .. })
            ),
            "omega = {w}"
        );
    }
    let loops = golden::frictional_lag(&[1.0]).unwrap();
    assert!(loops[0].loop_area.is_finite() && loops[0].loop_area > 0.0);
}
