//! One RLS update (`rls_update/N`, N parameters) and one friction-estimate sample.
#![allow(missing_docs, clippy::unwrap_used)]

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use estimation::{FrictionEstimator, RecursiveEstimator, Rls, RlsParams};
use furuta_dynamics::FurutaParams;
use nalgebra::{SVector, Vector4};

fn bench_rls<const N: usize>(c: &mut Criterion) {
    let mut rls: Rls<N> = RlsParams { forgetting: 0.999, ..Default::default() }.check().unwrap();
    // Regressors cycle through a fixed set so that the update does real work every time.
    let regressors: Vec<SVector<f64, N>> =
        (0..64).map(|k| SVector::from_fn(|i, _| ((k * (i + 3)) as f64 * 0.37).sin())).collect();
    let mut k = 0usize;
    c.bench_with_input(BenchmarkId::new("rls_update", N), &N, |b, _| {
        b.iter(|| {
            let phi = &regressors[k & 63];
            k = k.wrapping_add(1);
            rls.update(black_box(phi), black_box(0.5)).unwrap();
        });
    });
    black_box(rls.estimate());
}

fn bench_friction_estimate(c: &mut Criterion) {
    let mut est = FrictionEstimator::new(FurutaParams::lund_2002(), 1e-3).unwrap();
    let mut t = 0.0f64;
    c.bench_function("friction_estimate/1", |b| {
        b.iter(|| {
            t += 1e-3;
            let y = Vector4::new(0.05 * t.sin(), 0.05 * t.cos(), 0.1 * t.sin(), 0.1 * t.cos());
            black_box(est.update(black_box(&y), black_box(0.01)));
        });
    });
}

fn benches(c: &mut Criterion) {
    bench_rls::<2>(c);
    bench_rls::<4>(c);
    bench_rls::<8>(c);
    bench_friction_estimate(c);
}

criterion_group!(group, benches);
criterion_main!(group);
