//! The adaptive LuGre observer recovers the friction level θ on exact data with persistent
//! excitation: a mass tracking a sinusoid under PD + feedforward + compensation, the plant's
//! friction `θ (σ0 z + σ1 ż) + σ2 v` with the observer's nominal σ's.
#![allow(clippy::unwrap_used)] // tests and benches may unwrap

mod common;

use common::MassLuGre;
use friction_models::{LuGreParams, MicroDamping};
use observers::{AdaptiveLuGreObserverParams, FrictionObserver, ObserverInput};
use proptest::prelude::*;

const M: f64 = 1.0;
const KP: f64 = 25.0;
const KD: f64 = 10.0;
const LAMBDA: f64 = 2.0;
const H: f64 = 1e-3;

fn friction(sigma0: f64, sigma1: f64) -> LuGreParams {
    LuGreParams {
        sigma0,
        sigma1,
        viscous: 0.5,
        coulomb: 1.0,
        stiction: 1.3,
        stribeck_velocity: 0.05,
        micro_damping: MicroDamping::Constant,
    }
}

/// Runs the tracking loop; returns (θ̂ at the end, max |θ̂ − θ| over the last 20 %).
fn run(theta: f64, theta0: f64, sigma0: f64, sigma1: f64, gamma: f64, seconds: f64) -> (f64, f64) {
    let friction = friction(sigma0, sigma1);
    let plant = MassLuGre { mass: M, model: friction.check().unwrap(), level: theta };
    let mut obs = AdaptiveLuGreObserverParams {
        friction,
        rho: sigma0 * sigma0 / (M * 100.0),
        adaptation_gain: gamma,
        initial_level: theta0,
        min_level: 0.1,
        max_level: 10.0,
    }
    .check()
    .unwrap();
    let mut s = [0.0, 0.0, 0.0];
    let n = (seconds / H).round() as usize;
    let mut tail: f64 = 0.0;
    for k in 0..n {
        let t = k as f64 * H;
        // Two frequencies: the velocity keeps reversing and the level is excited throughout.
        let (xr, vr, ar) = (
            0.5 * t.sin() + 0.2 * (3.0 * t).sin(),
            0.5 * t.cos() + 0.6 * (3.0 * t).cos(),
            -0.5 * t.sin() - 1.8 * (3.0 * t).sin(),
        );
        let (e, de) = (s[0] - xr, s[1] - vr);
        let input = ObserverInput {
            velocity: s[1],
            control: M * ar - KP * e - KD * de,
            passive_output: de + LAMBDA * e,
            applied: 0.0,
        };
        let u = input.control + obs.estimate(&input);
        obs.update(&input, H).unwrap();
        s = plant.step(s, u, H, 10);
        if k * 5 >= n * 4 {
            tail = tail.max((obs.level() - theta).abs());
        }
    }
    (obs.level(), tail)
}

proptest! {
    #![proptest_config(common::seeded(12))]

    #[test]
    fn level_converges_with_persistent_excitation(
        theta in 0.5..2.0f64, theta0 in 0.5..2.0f64, ls0 in 2.0..3.0f64, sigma1 in 0.0..1.0f64,
    ) {
        let (end, tail) = run(theta, theta0, 10f64.powf(ls0), sigma1, 5.0, 40.0);
        prop_assert!(tail <= 0.03 * theta, "θ = {theta}, θ̂(T) = {end}, tail error {tail}");
    }
}

/// Without excitation (the reference at rest, the mass at rest) the level does not move.
#[test]
fn level_holds_without_excitation() {
    let friction = friction(1e3, 0.5);
    let mut obs = AdaptiveLuGreObserverParams {
        friction,
        rho: 1e4,
        adaptation_gain: 5.0,
        initial_level: 1.7,
        min_level: 0.1,
        max_level: 10.0,
    }
    .check()
    .unwrap();
    for _ in 0..1000 {
        obs.update(&ObserverInput::default(), H).unwrap();
    }
    assert_eq!(obs.level(), 1.7);
    obs.reset();
    assert_eq!(obs.level(), 1.7);
}
