//! Per-sample velocity-mode design (SPEC §5): cold against warm-started, one design and a
//! whole 20 s run of `VelocityTracking` at h = 1 ms.
#![allow(clippy::unwrap_used)]

use control::Controller;
use control::discretize::zoh_static;
use control::lq::{dlqr_static, dlqr_warm_static, lqr_static, lqr_warm_static};
use control::riccati::RiccatiOptions;
use control::thesis::Weights;
use control::thesis::{Design, VelocityTracking};
use criterion::{Criterion, criterion_group, criterion_main};
use furuta_dynamics::{FurutaParams, linearize_velocity};
use nalgebra::{Matrix3, Vector3};
use std::hint::black_box;

fn velocity_model(w0: f64) -> (Matrix3<f64>, Vector3<f64>) {
    let m = linearize_velocity(&FurutaParams::lund_2002(), w0);
    (m.a, m.b)
}

fn sine(t: f64) -> f64 {
    (-std::f64::consts::PI * t / 10.0).sin()
}

fn bench(c: &mut Criterion) {
    let w = Weights::velocity();
    let options = RiccatiOptions::default();
    let t = 3.7;

    // Continuous design at t, warm-started from the design one 1 ms sample earlier.
    let (a, b) = velocity_model(sine(t));
    let previous =
        lqr_static(&velocity_model(sine(t - 1e-3)).0, &velocity_model(sine(t - 1e-3)).1, &w.q, w.r)
            .unwrap()
            .s;
    // Discrete design at h = 10 ms (the lab), from one 10 ms sample earlier.
    let h = 1e-2;
    let (ad, bd) = zoh_static(&a, &b, h).unwrap();
    let (ap, bp) = velocity_model(sine(t - h));
    let (adp, bdp) = zoh_static(&ap, &bp, h).unwrap();
    let dprevious = dlqr_static(&adp, &bdp, &w.q, w.r).unwrap().s;

    let mut group = c.benchmark_group("velocity_design/3");
    group.bench_function("cold_continuous", |bch| {
        bch.iter(|| lqr_static(black_box(&a), &b, &w.q, w.r).unwrap());
    });
    group.bench_function("warm_continuous", |bch| {
        bch.iter(|| {
            lqr_warm_static::<3, 6>(black_box(&a), &b, &w.q, w.r, &previous, &options).unwrap()
        });
    });
    group.bench_function("cold_discrete", |bch| {
        bch.iter(|| dlqr_static(black_box(&ad), &bd, &w.q, w.r).unwrap());
    });
    group.bench_function("warm_discrete", |bch| {
        bch.iter(|| {
            dlqr_warm_static::<3, 6>(black_box(&ad), &bd, &w.q, w.r, &dprevious, &options).unwrap()
        });
    });
    group.finish();

    // A whole 20 s run at h = 1 ms: linearisation, design and control law per sample.
    let mut group = c.benchmark_group("velocity_run_20s/3");
    group.sample_size(10);
    for (name, warm) in [("cold", false), ("warm", true)] {
        group.bench_function(name, |bch| {
            bch.iter(|| {
                let mut ctl = VelocityTracking::new(sine, velocity_model, Design::Continuous)
                    .unwrap()
                    .with_warm_start(warm);
                let mut acc = 0.0;
                for k in 0..20_000 {
                    let t = f64::from(k) * 1e-3;
                    acc += ctl.control(t, &Vector3::new(0.01, 0.0, sine(t))).unwrap();
                }
                black_box(acc)
            });
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
