//! One 20 s closed-loop run (20 000 samples at h = 1 ms) of `sim-dahl-pos` and of
//! `sim-dahl-vel` (velocity design recomputed every sample), as `experiments::scenario::run`
//! does it (build, simulate, record the trace). Targets: ≤ 5 ms and ≤ 20 ms.
//!
//! The calibrated lab: one 20 s run of `lab-none-pos` (2000 samples of 10 ms, through
//! `scenario::run`) at [`experiments::lab::SUBSTEPS`] plant sub-steps per sample and at the
//! plant's default of 40, side by side (issue 12, item 6: the lab's sample 2× cheaper); the
//! rig's sample alone, with its floor, is the `lab_sample` bench.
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
    for substeps in [40, experiments::lab::SUBSTEPS] {
        let mut spec = experiments::registry::find("lab-none-pos").unwrap();
        spec.substeps = Some(substeps);
        g.bench_function(format!("lab-none-pos/substeps={substeps}"), |b| {
            b.iter(|| black_box(experiments::scenario::run(black_box(&spec)).unwrap().summary.j));
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
