//! Theorem 3.1 on a passive test system: a unit-scale mass with LuGre friction under a PD law.
//!
//! `m ẍ = u − F`, `u = −kp x − kd ẋ + F̂`. With the storage
//! `V = ½ m ẋ² + ½ kp x² + λ m x ẋ` (`λ² m < kp`) the friction-free loop is passive from the
//! input disturbance `w = F̂ − F` to `y = ẋ + λ x`, with strict dissipation for
//! `kp (kd − λ m) > λ kd²/4`. The observer with `K = −(σ0/ρ)(1 − σ1|v|/g) y` makes
//! `W = V + (ρ/2)(z − ẑ)²` non-increasing, and since `y = 0` at rest forces `x = 0` the
//! storage goes to zero. With the velocity alone as output (`λ = 0`) rest points with
//! `kp x = −σ0 e` are equilibria, and `W` stalls (the last test).
#![allow(clippy::unwrap_used)] // tests and benches may unwrap

mod common;

use common::MassLuGre;
use friction_models::{LuGreParams, MicroDamping};
use observers::{FrictionObserver, Gain, LuGreObserver, LuGreObserverParams, ObserverInput};
use proptest::prelude::*;

const M: f64 = 1.0;
const KP: f64 = 4.0;
const KD: f64 = 4.0;
const H: f64 = 1e-3;
const SUBSTEPS: usize = 10;

struct Run {
    /// `W` at every sample.
    storage: Vec<f64>,
}

fn storage(s: &[f64; 3], zhat: f64, lambda: f64, rho: f64) -> f64 {
    let [x, v, z] = *s;
    0.5 * M * v * v + 0.5 * KP * x * x + lambda * M * x * v + 0.5 * rho * (z - zhat).powi(2)
}

fn run(
    friction: LuGreParams,
    rho: f64,
    lambda: f64,
    s0: [f64; 3],
    zhat0: f64,
    seconds: f64,
) -> Run {
    let plant = MassLuGre { mass: M, model: friction.check().unwrap(), level: 1.0 };
    let mut obs: LuGreObserver =
        LuGreObserverParams { friction, gain: Gain::PassiveOutput { rho } }.check().unwrap();
    obs.set_state(zhat0).unwrap();
    let mut s = s0;
    let n = (seconds / H).round() as usize;
    let mut out = Run { storage: Vec::with_capacity(n + 1) };
    for _ in 0..n {
        out.storage.push(storage(&s, obs.state(), lambda, rho));
        let [x, v, _] = s;
        let input = ObserverInput {
            velocity: v,
            control: -KP * x - KD * v,
            passive_output: v + lambda * x,
            ..ObserverInput::default()
        };
        let u = input.control + obs.estimate(&input);
        obs.update(&input, H).unwrap();
        s = plant.step(s, u, H, SUBSTEPS);
    }
    out.storage.push(storage(&s, obs.state(), lambda, rho));
    out
}

fn friction() -> impl Strategy<Value = LuGreParams> {
    // σ1 ≤ 1 and speeds below 1 keep 1 − σ1|v|/g > 0; σ2 > σ1(fs − fc)/fc: dissipative.
    (2.0..3.5f64, 0.0..1.0f64, 0.5..2.0f64, 1.0..1.5f64, -2.0..-1.0f64).prop_map(
        |(ls0, s1, fc, ratio, lvs)| LuGreParams {
            sigma0: 10f64.powf(ls0),
            sigma1: s1,
            viscous: s1 * (ratio - 1.0) + 0.1,
            coulomb: fc,
            stiction: fc * ratio,
            stribeck_velocity: 10f64.powf(lvs),
            micro_damping: MicroDamping::Constant,
        },
    )
}

proptest! {
    #![proptest_config(common::seeded(24))]

    #[test]
    fn theorem_3_1_storage_decreases_to_zero(
        friction in friction(),
        // The observer-loop frequency ωc = σ0/√(ρ m); resolved by the 1 ms sample.
        wc in 2.0..40.0f64,
        x0 in -0.5..0.5f64, v0 in -0.5..0.5f64,
        z0 in -1.0..1.0f64, zhat0 in -1.0..1.0f64,
    ) {
        let rho = friction.sigma0.powi(2) / (M * wc * wc);
        let scale = friction.stiction / friction.sigma0;
        let s0 = [x0, v0, z0 * scale];
        let r = run(friction, rho, 0.5, s0, zhat0 * scale, 25.0);
        let w0 = r.storage[0];
        prop_assume!(w0 > 1e-6);
        // Non-increasing up to the sampled-data error of the 1 ms loop, O((ωc h)²) per sample.
        let tol = 2.0 * (wc * H).powi(2) * w0;
        for pair in r.storage.windows(2) {
            prop_assert!(pair[1] <= pair[0] + tol, "W rose {} -> {}", pair[0], pair[1]);
        }
        let w_end = *r.storage.last().unwrap();
        prop_assert!(w_end <= 1e-4 * w0, "W(T)/W(0) = {}", w_end / w0);
    }
}

/// Without the correction (`K = 0`) the cross term `−σ0 y e` of `Ẇ` is not cancelled: an
/// estimate that over-compensates pushes the mass away and `W` rises above its start. With
/// the correction, the same start gives a non-increasing `W`.
#[test]
fn correction_makes_storage_monotone_where_model_copy_is_not() {
    let friction = LuGreParams {
        sigma0: 1e3,
        sigma1: 0.5,
        viscous: 0.4,
        coulomb: 1.0,
        stiction: 1.5,
        stribeck_velocity: 0.01,
        micro_damping: MicroDamping::Constant,
    };
    let rho = friction.sigma0.powi(2) / (M * 10.0 * 10.0);
    let s0 = [0.3, 0.0, 0.0];
    let zhat0 = 1e-2;
    let with_gain = run(friction, rho, 0.5, s0, zhat0, 5.0);
    let rises =
        |r: &Run| r.storage.windows(2).map(|p| p[1] - p[0]).fold(0.0f64, f64::max) / r.storage[0];
    // Same loop, model copy: run by hand with K = 0.
    let plant = MassLuGre { mass: M, model: friction.check().unwrap(), level: 1.0 };
    let mut copy = LuGreObserverParams { friction, gain: Gain::None }.check().unwrap();
    copy.set_state(zhat0).unwrap();
    let mut s = s0;
    let mut w = vec![storage(&s, copy.state(), 0.5, rho)];
    for _ in 0..5000 {
        let input = ObserverInput {
            velocity: s[1],
            control: -KP * s[0] - KD * s[1],
            ..ObserverInput::default()
        };
        let u = input.control + copy.estimate(&input);
        copy.update(&input, H).unwrap();
        s = plant.step(s, u, H, SUBSTEPS);
        w.push(storage(&s, copy.state(), 0.5, rho));
    }
    let without = Run { storage: w };
    assert!(rises(&with_gain) < 1e-5, "with gain: {}", rises(&with_gain));
    assert!(rises(&without) > 5e-4, "model copy: {}", rises(&without));
}

/// With the velocity alone as passive output, a mass at rest whose observer error balances
/// the spring (`kp x = −σ0 e`) stays there: Theorem 3.1's `V → 0` needs detectability.
#[test]
fn velocity_only_output_stalls_at_a_rest_point() {
    let friction = LuGreParams {
        sigma0: 1e3,
        sigma1: 0.5,
        viscous: 0.4,
        coulomb: 1.0,
        stiction: 1.5,
        stribeck_velocity: 0.01,
        micro_damping: MicroDamping::Constant,
    };
    let rho = 1e4;
    let x0 = 0.2;
    let zhat0 = KP * x0 / friction.sigma0;
    let stalled = run(friction, rho, 0.0, [x0, 0.0, 0.0], zhat0, 5.0);
    let w0 = stalled.storage[0];
    let w_end = *stalled.storage.last().unwrap();
    assert!(w0 > 0.05);
    assert!((w_end - w0).abs() <= 1e-9 * w0, "W moved: {w0} -> {w_end}");
    // The same start with y = ẋ + λx converges.
    let converging = run(friction, rho, 0.5, [x0, 0.0, 0.0], zhat0, 25.0);
    assert!(*converging.storage.last().unwrap() <= 1e-4 * converging.storage[0]);
}
