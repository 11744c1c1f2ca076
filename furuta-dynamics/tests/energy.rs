//! Dissipation with friction: the storage function never increases.
#![allow(clippy::unwrap_used, clippy::expect_used)]
mod common;

use common::SmoothCoulomb;
use friction_models::{DahlParams, FrictionModel, LuGreParams, MicroDamping};
use furuta_dynamics::{Furuta, FurutaParams, FurutaState};
use proptest::prelude::*;

/// Storage `E + σ0 z²/2` (see the crate docs) must not increase, sample by sample, up to
/// the integration error.
fn assert_storage_decreases<F: FrictionModel>(
    p: &Furuta<F>,
    x0: FurutaState,
    sigma0: f64,
) -> Result<(), TestCaseError> {
    let storage = |x: &FurutaState| p.energy(x) + 0.5 * sigma0 * x.friction_state.powi(2);
    let mut x = x0;
    let mut v = storage(&x);
    let scale = 1.0 + v.abs();
    for k in 0..500 {
        p.step(&mut x, 0.0, 2e-3, 8).map_err(|e| TestCaseError::fail(e.to_string()))?;
        let w = storage(&x);
        prop_assert!(w <= v + 1e-9 * scale, "storage rose at sample {}: {} -> {}", k, v, w);
        v = w;
    }
    Ok(())
}

fn state(theta: f64, td: f64, pd: f64) -> FurutaState {
    FurutaState { theta, theta_dot: td, phi: 0.0, phi_dot: pd, friction_state: 0.0 }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    #[test]
    fn dahl_dissipates(theta in -3.2f64..3.2, td in -3.0f64..3.0, pd in -3.0f64..3.0,
                       sigma0 in 0.5f64..1e3, fc in 0.01f64..0.2, fv in 0.0f64..0.05) {
        let dahl = DahlParams { sigma0, coulomb: fc, viscous: fv }.check().unwrap();
        let p = Furuta::new(FurutaParams::lund_2002(), dahl);
        assert_storage_decreases(&p, state(theta, td, pd), sigma0)?;
    }

    #[test]
    fn passive_lugre_dissipates(theta in -3.2f64..3.2, td in -3.0f64..3.0, pd in -3.0f64..3.0,
                                sigma0 in 1.0f64..1e4, s1 in 0.0f64..1.0, fc in 0.01f64..0.2,
                                ratio in 1.0f64..2.0, vs in 0.01f64..0.5, margin in 0.0f64..0.05) {
        let sigma1 = s1 * sigma0.sqrt() * 0.01;
        let stiction = ratio * fc;
        let viscous = sigma1 * (stiction - fc) / fc + margin + 1e-6;
        let lugre = LuGreParams { sigma0, sigma1, viscous, coulomb: fc, stiction,
            stribeck_velocity: vs, micro_damping: MicroDamping::Constant }.check().unwrap();
        prop_assert!(lugre.is_dissipative());
        let p = Furuta::new(FurutaParams::lund_2002(), lugre);
        assert_storage_decreases(&p, state(theta, td, pd), sigma0)?;
    }

    #[test]
    fn smooth_coulomb_viscous_dissipates(theta in -3.2f64..3.2, td in -3.0f64..3.0,
                                         pd in -3.0f64..3.0, fc in 0.0f64..0.2,
                                         fv in 0.0f64..0.05, eps in 0.01f64..0.2) {
        let p = Furuta::new(FurutaParams::lund_2002(), SmoothCoulomb { fc, fv, eps });
        assert_storage_decreases(&p, state(theta, td, pd), 0.0)?;
    }
}
