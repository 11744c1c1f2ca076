//! Analytic linearisations about the upright position (SPEC §1.4).

use nalgebra::{SMatrix, SVector};

use crate::params::FurutaParams;

/// A continuous-time linear model `ẋ = A x + B u`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearModel<const N: usize> {
    /// State matrix `A`.
    pub a: SMatrix<f64, N, N>,
    /// Input vector `B` (the input is the arm torque `τ`).
    pub b: SVector<f64, N>,
}

/// The two gravity/centrifugal gains of SPEC §1.4: `(θ̈/θ, φ̈/θ)` and `(θ̈/u, φ̈/u)`.
fn gains(p: &FurutaParams, phi_dot0: f64) -> (f64, f64, f64, f64) {
    let d = p.determinant_upright();
    let w2 = phi_dot0 * phi_dot0;
    let theta_theta = (p.jp() * p.ja() * w2 + p.ja() * p.delta()) / d;
    let phi_theta = (-p.jp() * p.gamma() * w2 - p.gamma() * p.delta()) / d;
    let theta_u = -p.gamma() / d;
    let phi_u = p.jp() / d;
    (theta_theta, phi_theta, theta_u, phi_u)
}

/// Position-mode linearisation, state `x = (θ, θ̇, φ − φ0, φ̇)`, about `θ = 0` and the arm
/// speed `phi_dot0` (SPEC §1.4, `D = Jp Ja − γ²`):
/// `θ̈ = ((Jp Ja φ̇0² + Ja δ) θ − γ u)/D`, `φ̈ = ((−Jp γ φ̇0² − γ δ) θ + Jp u)/D`.
///
/// For `phi_dot0 ≠ 0` the model describes deviations from the steadily rotating upright
/// pendulum; the arm-angle row is then a drifting reference `φ0 + φ̇0 t`.
pub fn linearize_position(params: &FurutaParams, phi_dot0: f64) -> LinearModel<4> {
    let (tt, pt, tu, pu) = gains(params, phi_dot0);
    #[rustfmt::skip]
    let a = SMatrix::<f64, 4, 4>::new(
        0.0, 1.0, 0.0, 0.0,
        tt,  0.0, 0.0, 0.0,
        0.0, 0.0, 0.0, 1.0,
        pt,  0.0, 0.0, 0.0,
    );
    LinearModel { a, b: SVector::<f64, 4>::new(0.0, tu, 0.0, pu) }
}

/// Velocity-mode linearisation, state `x = (θ, θ̇, φ̇ − φ̇0)` (SPEC §1.4): the rows of
/// [`linearize_position`] without the arm angle.
pub fn linearize_velocity(params: &FurutaParams, phi_dot0: f64) -> LinearModel<3> {
    let (tt, pt, tu, pu) = gains(params, phi_dot0);
    #[rustfmt::skip]
    let a = SMatrix::<f64, 3, 3>::new(
        0.0, 1.0, 0.0,
        tt,  0.0, 0.0,
        pt,  0.0, 0.0,
    );
    LinearModel { a, b: SVector::<f64, 3>::new(0.0, tu, pu) }
}
