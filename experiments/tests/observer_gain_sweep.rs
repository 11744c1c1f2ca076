//! The documented sweep behind `registry::SIM_OBSERVER_GAIN` and `LAB_OBSERVER_GAIN`:
//! `J` of the `*-dahl-observer-pos` and `*-dahl-observer-vel` scenarios over a logarithmic
//! grid of the Theorem 3.2 gain `k` (`K = k v`, `v` the state-feedback output,
//! rad/(s·N·m)). One `k` serves both modes, so the criterion is `J_pos + J_vel` (a diverged
//! run counts as infinite); the registered constant must be the grid point where it is
//! lowest. Run with `-- --nocapture` to see the table.
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests may unwrap.

use experiments::registry;
use experiments::spec::{CompensatorSpec, DahlSource};

const GRID: [f64; 9] = [0.5, 1.5, 5.0, 15.0, 50.0, 150.0, 500.0, 1500.0, 15000.0];

fn j(id: &str, k: f64) -> f64 {
    let mut spec = registry::find(id).unwrap();
    spec.compensator = CompensatorSpec::DahlObserver { parameters: DahlSource::Identified, k };
    experiments::scenario::run(&spec).unwrap().summary.j.unwrap_or(f64::INFINITY)
}

fn sweep(stem: &str) -> Vec<(f64, f64)> {
    GRID.iter()
        .map(|&k| {
            let (p, v) = (j(&format!("{stem}-pos"), k), j(&format!("{stem}-vel"), k));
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
    let s = sweep("sim-dahl-observer");
    assert_eq!(argmin(&s), registry::SIM_OBSERVER_GAIN);
}

#[test]
fn lab_gain_is_the_sweep_minimum() {
    let s = sweep("lab-dahl-observer");
    assert_eq!(argmin(&s), registry::LAB_OBSERVER_GAIN);
}
