//! Riccati benchmarks: the 4-state position model and a 10-state chain; and the scaling
//! group against SciPy (`benches/scipy_riccati.py` times the same problems):
//! `care/n=…`, `dare/n=…` on the scalable problems of `tests/common/riccati_problems.rs`
//! (fixed-size nalgebra path for n ≤ 10, `solve_care` / `solve_dare` on faer above), and
//! CAREX 20 (n = 421).
#![allow(clippy::unwrap_used, clippy::cast_precision_loss)]

#[path = "../tests/common/riccati_problems.rs"]
mod riccati_problems;

use control::lq::{dlqr_static, lqr_static};
use control::riccati::{
    RiccatiOptions, RiccatiProblem, care_with, dare_with, solve_care, solve_dare,
};
use control::thesis::Weights;
use criterion::{Criterion, criterion_group, criterion_main};
use faer::Mat;
use furuta_dynamics::{FurutaParams, linearize_position};
use nalgebra::{SMatrix, SVector};
use std::hint::black_box;
use std::time::Duration;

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
            care_with(black_box(a.as_ref()), b.as_ref(), q.as_ref(), r1.as_ref(), &opts).unwrap()
        });
    });
    let (a, b) = (faer_of(&ad4), faer_of(&bd4));
    c.bench_function("dare_reference/4", |bch| {
        bch.iter(|| {
            dare_with(black_box(a.as_ref()), b.as_ref(), q.as_ref(), r1.as_ref(), &opts).unwrap()
        });
    });
    let one = Mat::from_fn(1, 1, |_, _| 1.0);
    let (a, b, q) = (faer_of(&a10), faer_of(&b10), faer_of(&q10));
    c.bench_function("care_reference/10", |bch| {
        bch.iter(|| {
            care_with(black_box(a.as_ref()), b.as_ref(), q.as_ref(), one.as_ref(), &opts).unwrap()
        });
    });
    let (a, b) = (faer_of(&ad10), faer_of(&bd10));
    c.bench_function("dare_reference/10", |bch| {
        bch.iter(|| {
            dare_with(black_box(a.as_ref()), b.as_ref(), q.as_ref(), one.as_ref(), &opts).unwrap()
        });
    });
}

fn static_of<const N: usize>(m: &Mat<f64>) -> SMatrix<f64, N, N> {
    SMatrix::from_fn(|i, j| m[(i, j)])
}

fn fixed_size<const N: usize>(c: &mut Criterion) {
    let (a, b, q, _) = riccati_problems::scalable(N, false);
    let (sa, sb, sq) =
        (static_of::<N>(&a), SVector::<f64, N>::from_fn(|i, _| b[(i, 0)]), static_of::<N>(&q));
    c.bench_function(&format!("care/n={N}"), |bch| {
        bch.iter(|| lqr_static(black_box(&sa), &sb, &sq, 1.0).unwrap());
    });
    let (a, b, _, _) = riccati_problems::scalable(N, true);
    let (sa, sb) = (static_of::<N>(&a), SVector::<f64, N>::from_fn(|i, _| b[(i, 0)]));
    c.bench_function(&format!("dare/n={N}"), |bch| {
        bch.iter(|| dlqr_static(black_box(&sa), &sb, &sq, 1.0).unwrap());
    });
}

fn scaling(c: &mut Criterion) {
    fixed_size::<4>(c);
    fixed_size::<10>(c);
    let opts = RiccatiOptions::default();
    let sizes: Vec<usize> = std::env::var("RICCATI_BENCH_SIZES").map_or_else(
        |_| vec![4, 10, 50, 100, 200, 400],
        |s| s.split(',').filter_map(|x| x.trim().parse().ok()).collect(),
    );
    let mut group = c.benchmark_group("scaling");
    for &n in &sizes {
        if n >= 200 {
            group.sample_size(10).measurement_time(Duration::from_secs(10));
        } else {
            group.sample_size(20);
        }
        let (a, b, q, r) = riccati_problems::scalable(n, false);
        let p = RiccatiProblem::new(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref());
        group.bench_function(format!("care/n={n}"), |bch| {
            bch.iter(|| solve_care(black_box(&p), &opts).unwrap());
        });
        let (a, b, q, r) = riccati_problems::scalable(n, true);
        let p = RiccatiProblem::new(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref());
        group.bench_function(format!("dare/n={n}"), |bch| {
            bch.iter(|| solve_dare(black_box(&p), &opts).unwrap());
        });
    }
    if std::env::var("RICCATI_BENCH_CAREX20").is_ok_and(|v| v == "1") {
        let bm = riccati_problems::carex().pop().unwrap();
        group.sample_size(10).measurement_time(Duration::from_secs(10));
        let p = bm.problem();
        group.bench_function("care/carex20_n=421", |bch| {
            bch.iter(|| solve_care(black_box(&p), &opts).unwrap());
        });
    }
    group.finish();
}

criterion_group!(benches, bench, scaling);
criterion_main!(benches);
