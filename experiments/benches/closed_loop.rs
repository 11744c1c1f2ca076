//! One 20 s closed-loop run (20 000 samples at h = 1 ms) of `sim-dahl-pos` and of
//! `sim-dahl-vel` (velocity design recomputed every sample), as `experiments::scenario::run`
//! does it (build, simulate, record the trace). Targets: ≤ 5 ms and ≤ 20 ms.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("closed_loop");
    g.sample_size(10);
    for id in ["sim-dahl-pos", "sim-dahl-vel"] {
        let spec = experiments::registry::find(id).unwrap();
        g.bench_function(format!("{id}/20000"), |b| {
            b.iter(|| black_box(experiments::scenario::run(black_box(&spec)).unwrap().summary.j));
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
