//! One 20 s LuGre-track run (20 000 samples at h = 1 ms, LuGre plant): no compensation and the
//! Theorem 3.2 LuGre observer (its staged identification is cached after the first call, so
//! the figure is the evaluation run), and one study cell's observer run on the virtual lab
//! (2 000 samples at h = 10 ms). The study's budget (all of it within 3 minutes on 2 cores)
//! follows from these: ~500 runs of this size.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("lugre_track");
    g.sample_size(10);
    for id in ["sim-lugre-none-pos", "sim-lugre-observer32-pos"] {
        let spec = experiments::registry::find(id).unwrap();
        g.bench_function(format!("{id}/20000"), |b| {
            b.iter(|| black_box(experiments::scenario::run(black_box(&spec)).unwrap().summary.j));
        });
    }
    g.finish();
    let mut g = c.benchmark_group("study_cell");
    g.sample_size(10);
    let design = experiments::study::StudyDesign::full();
    let (sigma0, coulomb, viscous) = experiments::study::dahl_equivalent().unwrap();
    let spec = experiments::study::observer_spec(
        &design.baseline,
        0,
        20.0,
        (sigma0, coulomb, viscous),
        30.0,
    )
    .unwrap();
    g.bench_function("lab-dahl-observer/2000", |b| {
        b.iter(|| black_box(experiments::scenario::run(black_box(&spec)).unwrap().summary.j));
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
