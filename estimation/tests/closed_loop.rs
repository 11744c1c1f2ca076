//! Friction estimate, static and Dahl identification on simulated closed-loop data of the
//! thesis's scenarios (SPEC §5.1: h = 1 ms, x0 = (0.1, 0, 0, 0), fc = 0.1, fv = 0.04, σ0 = 2),
//! in position mode (the limit cycle under the thesis's LQ gain) and velocity tracking of
//! `φ̇_ref = sin(−πt/10)`.

#![cfg(feature = "furuta")]
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::{Mode, Sample, run};
use estimation::{
    DahlIdentifier, FrictionEstimator, RecursiveEstimator, StaticIdentifier, ViscousRecovery,
};
use friction_models::{CoulombViscousParams, DahlParams, FilteredParams, FrictionModel};
use furuta_dynamics::FurutaParams;
use nalgebra::Vector4;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

const H: f64 = 1e-3;
const HORIZON: f64 = 20.0;

fn dahl() -> impl FrictionModel {
    DahlParams { sigma0: 2.0, coulomb: 0.1, viscous: 0.04 }.check().unwrap()
}

/// The `sim-static` plant friction: `fc sgn(φ̇) + fv φ̇` through `1/(0.01 s + 1)`.
fn filtered_static() -> impl FrictionModel {
    FilteredParams {
        map: CoulombViscousParams { coulomb: 0.1, viscous: 0.04 }.check().unwrap(),
        time_constant: 0.01,
    }
    .check()
    .unwrap()
}

/// Feeds the samples through the friction estimator, calling `sink(φ̇, F̂, true F)`.
fn estimate(data: &[Sample], mut sink: impl FnMut(f64, f64, f64)) {
    let mut est = FrictionEstimator::new(FurutaParams::lund_2002(), H).unwrap();
    for s in data {
        if let Some(f) = est.update(&s.y, s.u_prev) {
            sink(est.velocity(), f, s.true_friction_mid);
        }
    }
}

fn rel(got: f64, want: f64) -> f64 {
    (got / want - 1.0).abs()
}

#[test]
fn friction_estimate_matches_the_true_friction() {
    for mode in [Mode::Position, Mode::Velocity] {
        let data = run(dahl(), mode, H, 5.0);
        let mut max_err: f64 = 0.0;
        let mut count = 0;
        estimate(&data, |_, f, truth| {
            max_err = max_err.max((f - truth).abs());
            count += 1;
        });
        assert_eq!(count, data.len() - 1);
        eprintln!("friction estimate {mode:?}: max error {max_err:.2e}");
        // Second-order discretisation error of the estimate plus the plant integrator's own
        // error: measured 1e-5 … 7e-5 N·m (below 1e-3 of fc).
        assert!(max_err < 2e-4, "{mode:?}: max error {max_err}");
    }
}

#[test]
fn static_identification_within_two_percent() {
    for mode in [Mode::Position, Mode::Velocity] {
        let data = run(filtered_static(), mode, H, HORIZON);
        let mut id = StaticIdentifier::new(0.01).unwrap();
        estimate(&data, |v, f, _| id.update(&v, f).unwrap());
        let e = id.try_estimate().unwrap();
        eprintln!("static {mode:?}: {e:?}");
        for (name, d) in [("pos", e.positive), ("neg", e.negative), ("sym", e.symmetric)] {
            assert!(rel(d.coulomb, 0.1) < 0.02, "{mode:?} {name}: {d:?}");
            assert!(rel(d.viscous, 0.04) < 0.02, "{mode:?} {name}: {d:?}");
            assert!(d.samples > 5000, "{mode:?} {name}: {d:?}");
        }
    }
}

#[test]
fn dahl_identification_within_five_percent() {
    for mode in [Mode::Position, Mode::Velocity] {
        let data = run(dahl(), mode, H, HORIZON);
        let mut id = DahlIdentifier::new(H, false).unwrap();
        let mut direct =
            DahlIdentifier::new(H, false).unwrap().with_viscous_recovery(ViscousRecovery::Direct);
        estimate(&data, |v, f, _| {
            id.update(&v, f).unwrap();
            direct.update(&v, f).unwrap();
        });
        let e = id.try_estimate().unwrap().symmetric;
        eprintln!("Dahl {mode:?}: {e:?}");
        assert!(rel(e.sigma0, 2.0) < 0.05, "{mode:?}: {e:?}");
        assert!(rel(e.coulomb, 0.1) < 0.05, "{mode:?}: {e:?}");
        assert!(rel(e.viscous, 0.04) < 0.05, "{mode:?}: {e:?}");
        // The documented conditioning argument, checked: fv = −δ'/α beats fv = β, which is
        // biased by about σ0 h/2 = 0.001 (2.5 %).
        let d = direct.try_estimate().unwrap().symmetric;
        eprintln!("Dahl {mode:?}, fv = beta: {d:?}");
        assert!(rel(e.viscous, 0.04) < rel(d.viscous, 0.04), "{e:?} vs {d:?}");
    }
}

/// Adds seeded Gaussian noise to the measurements.
fn noisy(data: &[Sample], std: [f64; 4], seed: u64) -> Vec<Sample> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let normals: Vec<Normal<f64>> = std.iter().map(|&s| Normal::new(0.0, s).unwrap()).collect();
    data.iter()
        .map(|s| {
            let n = Vector4::from_fn(|i, _| normals[i].sample(&mut rng));
            Sample { y: s.y + n, ..*s }
        })
        .collect()
}

/// Noise of a good encoder setup: 1e-4 rad on the angles, 1e-3 rad/s on the velocities.
const NOISE: [f64; 4] = [1e-4, 1e-3, 1e-4, 1e-3];

#[test]
fn static_identification_with_measurement_noise() {
    let data = noisy(&run(filtered_static(), Mode::Velocity, H, HORIZON), NOISE, 11);
    let mut id = StaticIdentifier::new(0.01).unwrap();
    let mut residual = 0.0;
    let mut n = 0.0;
    estimate(&data, |v, f, truth| {
        id.update(&v, f).unwrap();
        residual += (f - truth) * (f - truth);
        n += 1.0;
    });
    let e = id.try_estimate().unwrap();
    let rms = (residual / n).sqrt();
    eprintln!("static, noisy: F̂ rms error {rms:.3e}; {e:?}");
    // F̂ noise ≈ (Jp Ja − γ²)/(γ h) · √2 · 1e-3 ≈ 3.8e-3 N·m, zero mean: the LS fit averages it.
    assert!(rms > 1e-3 && rms < 1e-2);
    assert!(rel(e.symmetric.coulomb, 0.1) < 0.02, "{e:?}");
    assert!(rel(e.symmetric.viscous, 0.04) < 0.05, "{e:?}");
}

#[test]
fn dahl_identification_with_measurement_noise() {
    let data = noisy(&run(dahl(), Mode::Velocity, H, HORIZON), NOISE, 12);
    // At the full rate the stiffness is lost: ΔF over 1 ms (≈ σ0 h φ̇ ≈ 2e-3 φ̇) drowns in the
    // estimate's noise (≈ 4e-3 N·m), and noise in the regressor F_{t−1} biases LS (the
    // inconsistency the thesis warns about in §5.3). Coulomb and viscous levels survive.
    let mut id = DahlIdentifier::new(H, false).unwrap();
    estimate(&data, |v, f, _| id.update(&v, f).unwrap());
    let raw = id.try_estimate().unwrap().symmetric;
    eprintln!("Dahl, noisy, h = 1 ms: {raw:?}");
    assert!(rel(raw.coulomb, 0.1) < 0.1 && rel(raw.viscous, 0.04) < 0.1, "{raw:?}");
    assert!(raw.sigma0 > 4.0, "stiffness bias expected at the full rate: {raw:?}");
    // The remedy: pre-filter the estimate (T = 5 ms) and identify at 10 ms (every 10th
    // sample), which raises ΔF tenfold against the noise.
    let dec = 10;
    let mut est =
        FrictionEstimator::new(FurutaParams::lund_2002(), H).unwrap().with_prefilter(5e-3).unwrap();
    let mut id = DahlIdentifier::new(H * f64::from(dec), false).unwrap();
    for (k, s) in (0..).zip(&data) {
        if let Some(f) = est.update(&s.y, s.u_prev)
            && k % dec == 0
        {
            id.update(&est.velocity(), f).unwrap();
        }
    }
    let e = id.try_estimate().unwrap().symmetric;
    eprintln!("Dahl, noisy, prefiltered, h = 10 ms: {e:?}");
    assert!(rel(e.sigma0, 2.0) < 0.1, "{e:?}");
    assert!(rel(e.coulomb, 0.1) < 0.05, "{e:?}");
    assert!(rel(e.viscous, 0.04) < 0.05, "{e:?}");
}
