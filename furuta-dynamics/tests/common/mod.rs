//! Helpers shared by the integration tests.
#![allow(dead_code, missing_docs)]

use friction_models::FrictionModel;
use furuta_dynamics::{Furuta, FurutaState};

/// LQ gain of SPEC §1.2 (position mode, lund-2002), `u = −L x`.
pub const L_POS: [f64; 4] = [-2.6042, -0.44718, -0.26726, -0.18520];

/// Smooth Coulomb + viscous friction `fc tanh(v/ε) + fv v`, a smooth stand-in for the
/// discontinuous map.
#[derive(Debug, Clone, Copy)]
pub struct SmoothCoulomb {
    pub fc: f64,
    pub fv: f64,
    pub eps: f64,
}

impl FrictionModel for SmoothCoulomb {
    fn force(&self, v: f64, _z: f64) -> f64 {
        self.fc * (v / self.eps).tanh() + self.fv * v
    }
    fn state_derivative(&self, _v: f64, _z: f64) -> f64 {
        0.0
    }
    fn advance(&self, _v: f64, z: f64, _dt: f64) -> f64 {
        z
    }
    fn steady_state(&self, _v: f64) -> f64 {
        0.0
    }
    fn is_dynamic(&self) -> bool {
        false
    }
}

/// Position-mode cost `J` of SPEC §6 under `u = −L x` with `substeps` per sample.
pub fn cost<F: FrictionModel>(plant: &Furuta<F>, h: f64, substeps: usize, horizon: f64) -> f64 {
    let q = [100.0, 1.0, 5.0, 0.1];
    let r = 70.0;
    let n = (horizon / h).round() as usize;
    let mut x = FurutaState::at_rest(0.1);
    let mut j = 0.0;
    for _ in 0..n {
        let m = x.mechanical();
        let u = -(0..4).map(|i| L_POS[i] * m[i]).sum::<f64>();
        j += h * ((0..4).map(|i| q[i] * m[i] * m[i]).sum::<f64>() + r * u * u);
        plant.step(&mut x, u, h, substeps).unwrap();
    }
    j / horizon
}

/// Closed-loop trajectory end state under `u = −L x`.
pub fn closed_loop<F: FrictionModel>(
    plant: &Furuta<F>,
    h: f64,
    substeps: usize,
    horizon: f64,
) -> FurutaState {
    let n = (horizon / h).round() as usize;
    let mut x = FurutaState::at_rest(0.1);
    for _ in 0..n {
        let m = x.mechanical();
        let u = -(0..4).map(|i| L_POS[i] * m[i]).sum::<f64>();
        plant.step(&mut x, u, h, substeps).unwrap();
    }
    x
}
