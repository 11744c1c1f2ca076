//! The documented sweep behind `registry::SIM_OBSERVER_GAIN` and `LAB_OBSERVER_GAIN`:
//! `J` of the `*-dahl-observer-pos` scenarios over a logarithmic grid of the Theorem 3.2 gain
//! `k` (`K = k v`, `v` the state-feedback output, rad/(s·N·m)). The registered constant must
//! be the grid point with the lowest `J`. Run with `-- --nocapture` to see the table.
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests may unwrap.

use experiments::registry;
use experiments::spec::{CompensatorSpec, DahlSource};

const GRID: [f64; 9] = [0.5, 1.5, 5.0, 15.0, 50.0, 150.0, 500.0, 1500.0, 15000.0];

fn sweep(id: &str) -> Vec<(f64, f64)> {
    let base = registry::find(id).unwrap();
    GRID.iter()
        .map(|&k| {
            let mut spec = base.clone();
            spec.compensator =
                CompensatorSpec::DahlObserver { parameters: DahlSource::Identified, k };
            let j = experiments::scenario::run(&spec).unwrap().summary.j.unwrap_or(f64::INFINITY);
            println!("{id}: k = {k:>8}: J = {j:.5}");
            (k, j)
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
    let s = sweep("sim-dahl-observer-pos");
    assert_eq!(argmin(&s), registry::SIM_OBSERVER_GAIN);
}

#[test]
fn lab_gain_is_the_sweep_minimum() {
    let s = sweep("lab-dahl-observer-pos");
    assert_eq!(argmin(&s), registry::LAB_OBSERVER_GAIN);
}
