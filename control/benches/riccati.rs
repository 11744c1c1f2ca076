//! Riccati benchmarks: the 4-state position model and a 10-state chain.
#![allow(clippy::unwrap_used)]

use control::lq::{dlqr_static, lqr_static};
use control::riccati::{RiccatiOptions, care, dare};
use control::weights::Weights;
use criterion::{Criterion, criterion_group, criterion_main};
use faer::Mat;
use furuta_dynamics::{FurutaParams, linearize_position};
use nalgebra::{SMatrix, SVector};
use std::hint::black_box;

/// A 10-state chain of coupled unstable/stable modes with one input at the end.
fn chain10() -> (SMatrix<f64, 10, 10>, SVector<f64, 10>, SMatrix<f64, 10, 10>) {
    let a = SMatrix::<f64, 10, 10>::from_fn(|i, j| {
        if j == i + 1 {
            1.0
        } else if i == j {
            0.1 * (i as f64 - 4.5) / 4.5
        } else if i == j + 1 {
            -0.2
        } else {
            0.0
        }
    });
    let b = SVector::<f64, 10>::from_fn(|i, _| if i == 9 { 1.0 } else { 0.1 });
    (a, b, SMatrix::identity())
}

fn faer_of<const N: usize, const M: usize>(m: &SMatrix<f64, N, M>) -> Mat<f64> {
    Mat::from_fn(N, M, |i, j| m[(i, j)])
}

fn bench(c: &mut Criterion) {
    let p = linearize_position(&FurutaParams::lund_2002(), 0.0);
    let w = Weights::position();
    let (ad4, bd4) = control::discretize::zoh_static(&p.a, &p.b, 0.01).unwrap();
    let (a10, b10, q10) = chain10();
    let (ad10, bd10) = control::discretize::zoh_static(&a10, &b10, 0.1).unwrap();
    let opts = RiccatiOptions::default();
    let r1 = Mat::from_fn(1, 1, |_, _| w.r);

    c.bench_function("care/4", |bch| {
        bch.iter(|| lqr_static(black_box(&p.a), &p.b, &w.q, w.r).unwrap());
    });
    c.bench_function("dare/4", |bch| {
        bch.iter(|| dlqr_static(black_box(&ad4), &bd4, &w.q, w.r).unwrap());
    });
    c.bench_function("care/10", |bch| {
        bch.iter(|| lqr_static(black_box(&a10), &b10, &q10, 1.0).unwrap());
    });
    c.bench_function("dare/10", |bch| {
        bch.iter(|| dlqr_static(black_box(&ad10), &bd10, &q10, 1.0).unwrap());
    });

    let (a, b, q) = (faer_of(&p.a), faer_of(&p.b), faer_of(&w.q));
    c.bench_function("care_reference/4", |bch| {
        bch.iter(|| {
            care(black_box(a.as_ref()), b.as_ref(), q.as_ref(), r1.as_ref(), &opts).unwrap()
        });
    });
    let (a, b) = (faer_of(&ad4), faer_of(&bd4));
    c.bench_function("dare_reference/4", |bch| {
        bch.iter(|| {
            dare(black_box(a.as_ref()), b.as_ref(), q.as_ref(), r1.as_ref(), &opts).unwrap()
        });
    });
    let one = Mat::from_fn(1, 1, |_, _| 1.0);
    let (a, b, q) = (faer_of(&a10), faer_of(&b10), faer_of(&q10));
    c.bench_function("care_reference/10", |bch| {
        bch.iter(|| {
            care(black_box(a.as_ref()), b.as_ref(), q.as_ref(), one.as_ref(), &opts).unwrap()
        });
    });
    let (a, b) = (faer_of(&ad10), faer_of(&bd10));
    c.bench_function("dare_reference/10", |bch| {
        bch.iter(|| {
            dare(black_box(a.as_ref()), b.as_ref(), q.as_ref(), one.as_ref(), &opts).unwrap()
        });
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
