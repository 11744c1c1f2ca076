//! One observer `update`, and one sample (`estimate` + `update`), for each observer; names
//! carry the problem size (the number of observer states).
#![allow(clippy::unwrap_used)] // tests and benches may unwrap

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use friction_models::{DahlParams, LuGreParams};
use observers::{
    AdaptiveLuGreObserverParams, DahlObserverParams, DisturbanceObserverParams, FrictionObserver,
    Gain, LuGreObserverParams, ObserverInput,
};

/// Two inputs of alternating velocity sign, so that the branch predictor does not see a
/// constant.
fn inputs(speed: f64) -> [ObserverInput; 2] {
    [
        ObserverInput { velocity: speed, control: 0.05, passive_output: -0.1, applied: 0.1 },
        ObserverInput {
            velocity: -0.7 * speed,
            control: -0.04,
            passive_output: 0.08,
            applied: -0.1,
        },
    ]
}

fn sample<O: FrictionObserver>(c: &mut Criterion, name: &str, obs: &mut O, speed: f64) {
    let inputs = inputs(speed);
    let mut i = 0;
    c.bench_function(name, |b| {
        b.iter(|| {
            let input = black_box(&inputs[i & 1]);
            i += 1;
            let f = obs.estimate(input);
            obs.update(input, black_box(1e-3)).ok();
            f
        });
    });
}

/// `update` alone: the cost the task's target (≤ 40 ns) refers to.
fn update_only<O: FrictionObserver>(c: &mut Criterion, name: &str, obs: &mut O, speed: f64) {
    let inputs = inputs(speed);
    let mut i = 0;
    c.bench_function(name, |b| {
        b.iter(|| {
            let input = black_box(&inputs[i & 1]);
            i += 1;
            obs.update(input, black_box(1e-3)).ok();
        });
    });
}

fn observers(c: &mut Criterion) {
    let dahl = DahlParams { sigma0: 2.0, coulomb: 0.1, viscous: 0.04 };
    let lugre = LuGreParams::canudas_1995();
    let mut d =
        DahlObserverParams { friction: dahl, gain: Gain::Control { k: 15.0 } }.check().unwrap();
    update_only(c, "dahl_observer_update/1", &mut d, 0.3);
    sample(c, "dahl_observer_sample/1", &mut d, 0.3);
    let mut l =
        LuGreObserverParams { friction: lugre, gain: Gain::Control { k: 15.0 } }.check().unwrap();
    // Canudas 1995 parameters, vs = 1 mm/s: near the Stribeck velocity, and far above it,
    // where exp(−(v/vs)²) underflows (libm's slow path).
    update_only(c, "lugre_observer_update/1", &mut l, 2e-3);
    sample(c, "lugre_observer_sample/1", &mut l, 2e-3);
    sample(c, "lugre_observer_sample_underflow/1", &mut l, 0.3);
    let mut a = AdaptiveLuGreObserverParams {
        friction: lugre,
        rho: 1e3,
        adaptation_gain: 1.0,
        initial_level: 1.0,
        min_level: 0.1,
        max_level: 10.0,
    }
    .check()
    .unwrap();
    sample(c, "adaptive_lugre_observer_sample/1", &mut a, 2e-3);
    let mut dob = DisturbanceObserverParams { inertia: 3.5e-3, bandwidth: 200.0 }.check().unwrap();
    sample(c, "disturbance_observer_sample/2", &mut dob, 0.3);
}

criterion_group!(benches, observers);
criterion_main!(benches);
