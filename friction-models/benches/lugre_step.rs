//! One friction step: the exact bristle update over `dt` followed by the force; and the
//! evaluations an integrator stage and a stiffness probe make (force and state derivative,
//! with the Jacobian), fused and separately.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use friction_models::{AnyFriction, Dahl, DahlParams, FrictionModel, LuGre};

fn step<M: FrictionModel>(model: &M, velocity: f64, state: f64, dt: f64) -> (f64, f64) {
    model.advance_with_force(velocity, state, dt)
}

fn step_separately<M: FrictionModel>(model: &M, velocity: f64, state: f64, dt: f64) -> (f64, f64) {
    let z = model.advance(velocity, state, dt);
    (z, model.force(velocity, z))
}

fn bench(c: &mut Criterion) {
    let lugre = LuGre::canudas_1995();
    let dahl: Dahl = DahlParams { sigma0: 2.0, coulomb: 0.1, viscous: 0.04 }
        .check()
        .unwrap_or_else(|e| panic!("{e}"));
    let any = AnyFriction::from(lugre);
    let dt = 1e-4;
    c.bench_function("lugre_step/1", |b| {
        b.iter(|| step(&lugre, black_box(1.2e-3), black_box(1.1e-5), dt));
    });
    c.bench_function("lugre_step_separately/1", |b| {
        b.iter(|| step_separately(&lugre, black_box(1.2e-3), black_box(1.1e-5), dt));
    });
    c.bench_function("lugre_step_any/1", |b| {
        b.iter(|| step(&any, black_box(1.2e-3), black_box(1.1e-5), dt));
    });
    // A velocity in the Stribeck region, so that the curve's `exp` is evaluated.
    let (v, z) = (black_box(1.2e-3), black_box(1.1e-5));
    c.bench_function("lugre_force_and_rate/1", |b| {
        b.iter(|| lugre.force_and_rate(black_box(v), black_box(z)));
    });
    c.bench_function("lugre_force_then_rate/1", |b| {
        b.iter(|| (lugre.force(black_box(v), black_box(z)), lugre.state_derivative(v, z)));
    });
    c.bench_function("lugre_linearise/1", |b| {
        b.iter(|| lugre.linearise(black_box(v), black_box(z)));
    });
    c.bench_function("dahl_step/1", |b| {
        b.iter(|| step(&dahl, black_box(0.3), black_box(0.01), dt));
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
