//! Small plants shared by the convergence tests.
#![allow(dead_code)]

use friction_models::{Dahl, FrictionModel, LuGre};
use nalgebra::{Matrix2, Vector2};

/// One classical RK4 step of `ẋ = f(x)` over `dt`.
pub fn rk4<const N: usize>(x: [f64; N], dt: f64, f: impl Fn(&[f64; N]) -> [f64; N]) -> [f64; N] {
    let add = |a: &[f64; N], b: &[f64; N], s: f64| {
        let mut out = *a;
        for i in 0..N {
            out[i] += s * b[i];
        }
        out
    };
    let k1 = f(&x);
    let k2 = f(&add(&x, &k1, dt / 2.0));
    let k3 = f(&add(&x, &k2, dt / 2.0));
    let k4 = f(&add(&x, &k3, dt));
    let mut out = x;
    for i in 0..N {
        out[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    out
}

/// A mass `m ẍ = u − F` with LuGre friction scaled by `level`:
/// `F = level (σ0 z + σ1(v) ż) + σ2 v`. State `[x, v, z]`.
pub struct MassLuGre {
    pub mass: f64,
    pub model: LuGre,
    pub level: f64,
}

impl MassLuGre {
    pub fn friction(&self, v: f64, z: f64) -> f64 {
        let p = self.model.params();
        let zdot = self.model.state_derivative(v, z);
        self.level * (p.sigma0 * z + self.model.micro_damping(v) * zdot) + p.viscous * v
    }

    pub fn rhs(&self, s: &[f64; 3], u: f64) -> [f64; 3] {
        let [_, v, z] = *s;
        [v, (u - self.friction(v, z)) / self.mass, self.model.state_derivative(v, z)]
    }

    /// `n` RK4 sub-steps over `h` with `u` held.
    pub fn step(&self, s: [f64; 3], u: f64, h: f64, n: usize) -> [f64; 3] {
        let dt = h / n as f64;
        let mut s = s;
        for _ in 0..n {
            s = rk4(s, dt, |x| self.rhs(x, u));
        }
        s
    }
}

/// A double integrator `J φ̈ = u − F` with Dahl friction. State `[φ, φ̇, z]`.
pub struct InertiaDahl {
    pub inertia: f64,
    pub model: Dahl,
}

impl InertiaDahl {
    pub fn rhs(&self, s: &[f64; 3], u: f64) -> [f64; 3] {
        let [_, v, z] = *s;
        [v, (u - self.model.force(v, z)) / self.inertia, self.model.state_derivative(v, z)]
    }

    pub fn step(&self, s: [f64; 3], u: f64, h: f64, n: usize) -> [f64; 3] {
        let dt = h / n as f64;
        let mut s = s;
        for _ in 0..n {
            s = rk4(s, dt, |x| self.rhs(x, u));
        }
        s
    }
}

/// Closed-form continuous LQ design of the double integrator `ẋ = [[0,1],[0,0]]x + [0; b]u`
/// with `Q = diag(q1, q2)`, `R = r`: returns `(S, B, L)`.
///
/// CARE entry by entry: (1,1) `q1 = b² s2²/r`, (1,2) `s1 = b² s2 s3/r`,
/// (2,2) `2 s2 + q2 = b² s3²/r`.
pub fn double_integrator_lq(
    b: f64,
    q1: f64,
    q2: f64,
    r: f64,
) -> (Matrix2<f64>, Vector2<f64>, Vector2<f64>) {
    let s2 = (q1 * r).sqrt() / b;
    let s3 = (r * (2.0 * s2 + q2)).sqrt() / b;
    let s1 = b * b * s2 * s3 / r;
    let s = Matrix2::new(s1, s2, s2, s3);
    let bv = Vector2::new(0.0, b);
    let l = bv.transpose() * s / r;
    (s, bv, l.transpose())
}

/// The proptest configuration of every property test: `cases` cases from a fixed seed, so a
/// run is reproducible (CONTRIBUTING: randomness is seeded).
pub fn seeded(cases: u32) -> proptest::test_runner::Config {
    proptest::test_runner::Config {
        cases,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x2004_0601),
        ..proptest::test_runner::Config::default()
    }
}
