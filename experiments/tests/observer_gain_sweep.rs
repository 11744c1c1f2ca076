//! The documented sweep behind `registry::SIM_OBSERVER_GAIN` and `TODAY_LAB_OBSERVER_GAIN`:
//! `J` of the `*-dahl-observer-pos` and `*-dahl-observer-vel` scenarios over a logarithmic
//! grid of the Theorem 3.2 gain `k` (`K = k v`, `v` the state-feedback output,
//! rad/(s·N·m)). One `k` serves both modes, so the criterion is `J_pos + J_vel` (a diverged
//! run counts as infinite); the simulation's registered constant must be the grid point where
//! it is lowest, the lab's within the lab's noise band of it (see the test). Run with
//! `-- --nocapture` to see the table.
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests may unwrap.

use experiments::registry;
use experiments::spec::{CompensatorSpec, DahlSource};

const GRID: [f64; 9] = [0.5, 1.5, 5.0, 15.0, 50.0, 150.0, 500.0, 1500.0, 15000.0];

/// `J` of scenario `id` with gain `k`, averaged over `seeds` sensor-noise seeds from the
/// scenario's own.
fn j(id: &str, k: f64, seeds: u64) -> f64 {
    let mut spec = registry::find(id).unwrap();
    if id.starts_with("lab-") {
        // TODAY_LAB_OBSERVER_GAIN was swept on today's pre-family lab (the calibrated
        // member's gain is tuned by the calibration itself): the sweep runs on that member.
        let today = experiments::lab::spec_with_scale(
            "lab",
            "",
            CompensatorSpec::None,
            spec.mode,
            experiments::lab::FRICTION_SCALE,
        );
        spec.friction = today.friction;
        spec.sensors = today.sensors;
        spec.actuator = today.actuator;
        spec.rig = None;
        spec.substeps = today.substeps;
    }
    spec.compensator = CompensatorSpec::DahlObserver { parameters: DahlSource::Identified, k };
    let base = spec.seed;
    let total: f64 = (0..seeds)
        .map(|i| {
            spec.seed = base + i;
            experiments::scenario::run(&spec).unwrap().summary.j.unwrap_or(f64::INFINITY)
        })
        .sum();
    total / (seeds as f64)
}

fn sweep(stem: &str, seeds: u64) -> Vec<(f64, f64)> {
    GRID.iter()
        .map(|&k| {
            let (p, v) = (j(&format!("{stem}-pos"), k, seeds), j(&format!("{stem}-vel"), k, seeds));
            println!("{stem}: k = {k:>8}: J_pos = {p:.5}, J_vel = {v:.5}, sum = {:.5}", p + v);
            (k, p + v)
        })
        .collect()
}

fn argmin(v: &[(f64, f64)]) -> f64 {
    v.iter()
        .copied()
        .fold((f64::NAN, f64::INFINITY), |best, p| if p.1 < best.1 { p } else { best })
        .0
}

#[test]
fn simulation_gain_is_the_sweep_minimum() {
    // Noise-free and converged to 1e-8: the minimum is sharp.
    let s = sweep("sim-dahl-observer", 1);
    assert_eq!(argmin(&s), registry::SIM_OBSERVER_GAIN);
}

#[test]
fn lab_gain_is_in_the_sweep_minimum_band() {
    // The virtual lab's position-mode J is sensitive: stick-slip under sensor noise and
    // quantisation, so a change at rounding level (another seed, another integrator detail)
    // moves it by ≈ 2 % (see the experiments README). Its sweep is flat between k = 1.5 and
    // 15 within that band, and which grid point wins flips with such changes. So: averaged
    // over eight noise seeds, the registered gain is within 2 % of the best grid point,
    // weaker gains are clearly worse, and from k = 50 velocity mode is destabilised.
    let s = sweep("lab-dahl-observer", 8);
    let best = s.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    let at = |k: f64| s.iter().find(|p| p.0 == k).map_or(f64::NAN, |p| p.1);
    let registered = at(registry::TODAY_LAB_OBSERVER_GAIN);
    assert!(registered <= 1.02 * best, "J sum {registered} at the registered gain, best {best}");
    assert!(at(0.5) > 1.03 * best, "{s:?}");
    assert!(GRID.iter().filter(|&&k| k >= 50.0).all(|&k| at(k) > 10.0 * best), "{s:?}");
}
