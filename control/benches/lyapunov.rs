//! Lyapunov / Stein benchmarks of `control::lyapunov` (Bartels–Stewart on nalgebra's real
//! Schur form): `lyap/n=…` (`AX + XAᵀ + Q = 0`), `dlyap/n=…` (`AXAᵀ − X + Q = 0`) and
//! `sylvester/n=…` (`AX + XB = C`, B of the same order), and `schur/n=…` (nalgebra's
//! real Schur form of A alone, the dominant cost), on dense pseudo-random `A` with
//! unstable modes (entries uniform in [−1, 1], an LCG), `Q = I`. `LYAPUNOV_BENCH_SIZES`
//! (comma-separated) overrides the sizes 4, 50, 200.
#![allow(clippy::unwrap_used, clippy::cast_precision_loss)]

use control::lyapunov::{LyapunovOptions, dlyap_with, lyap_with, solve_sylvester};
use criterion::{Criterion, criterion_group, criterion_main};
use faer::Mat;
use std::hint::black_box;
use std::time::Duration;

fn pseudo_random(n: usize, seed: u64) -> Mat<f64> {
    let mut state = seed;
    Mat::from_fn(n, n, |_, _| {
        state =
            state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    })
}

fn sizes() -> Vec<usize> {
    std::env::var("LYAPUNOV_BENCH_SIZES").ok().map_or_else(
        || vec![4, 50, 200],
        |s| s.split(',').filter_map(|t| t.trim().parse().ok()).collect(),
    )
}

fn bench(c: &mut Criterion) {
    let opts = LyapunovOptions::default();
    let mut group = c.benchmark_group("lyapunov");
    group.sample_size(10).measurement_time(Duration::from_secs(3));
    for n in sizes() {
        let a = pseudo_random(n, 7 + n as u64);
        let b = pseudo_random(n, 1000 + n as u64);
        let q = Mat::<f64>::identity(n, n);
        // The discrete problem: A scaled so that most, not all, modes are inside the disc.
        let ad = &a * faer::Scale(1.5 / (n as f64).sqrt());
        let x = lyap_with(a.as_ref(), q.as_ref(), &opts).unwrap();
        let xd = dlyap_with(ad.as_ref(), q.as_ref(), &opts).unwrap();
        let xs = solve_sylvester(a.as_ref(), b.as_ref(), q.as_ref(), &opts).unwrap();
        eprintln!(
            "n = {n}: residual lyap {:.1e}, dlyap {:.1e}, sylvester {:.1e}; gap {:.1e} / {:.1e}",
            x.residual, xd.residual, xs.residual, x.eigenvalue_gap, xd.eigenvalue_gap
        );
        group.bench_function(format!("lyap/n={n}"), |bch| {
            bch.iter(|| lyap_with(black_box(a.as_ref()), q.as_ref(), &opts).unwrap());
        });
        group.bench_function(format!("dlyap/n={n}"), |bch| {
            bch.iter(|| dlyap_with(black_box(ad.as_ref()), q.as_ref(), &opts).unwrap());
        });
        // For scale: nalgebra's real Schur form of A alone (the Lyapunov solvers need one,
        // the Sylvester solver two).
        let a_na = nalgebra::DMatrix::from_fn(n, n, |i, j| a[(i, j)]);
        group.bench_function(format!("schur/n={n}"), |bch| {
            bch.iter(|| {
                nalgebra::Schur::try_new(black_box(a_na.clone()), f64::EPSILON, 0).unwrap()
            });
        });
        group.bench_function(format!("sylvester/n={n}"), |bch| {
            bch.iter(|| {
                solve_sylvester(black_box(a.as_ref()), b.as_ref(), q.as_ref(), &opts).unwrap()
            });
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
