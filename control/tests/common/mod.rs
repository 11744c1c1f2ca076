//! Shared test helpers: the lund-2002 linearisations of SPEC §1.2 and §1.4.
#![allow(dead_code)]

use nalgebra::{Matrix3, Matrix4, Vector3, Vector4};

/// Lumped lund-2002 parameters (SPEC §1.2): (Jp, Ja, γ, δ).
pub const JP: f64 = 0.003840221667;
/// Arm inertia.
pub const JA: f64 = 0.003544330092;
/// Coupling.
pub const GAMMA: f64 = 0.002578625;
/// Gravity term.
pub const DELTA: f64 = 0.10325025;

/// Position-mode linearisation (SPEC §1.4), x = (θ, θ̇, φ − φ0, φ̇), about arm speed `w0`.
pub fn position_model(w0: f64) -> (Matrix4<f64>, Vector4<f64>) {
    let d = JP * JA - GAMMA * GAMMA;
    let a = Matrix4::new(
        0.0,
        1.0,
        0.0,
        0.0,
        (JP * JA * w0 * w0 + JA * DELTA) / d,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        1.0,
        (-JP * GAMMA * w0 * w0 - GAMMA * DELTA) / d,
        0.0,
        0.0,
        0.0,
    );
    let b = Vector4::new(0.0, -GAMMA / d, 0.0, JP / d);
    (a, b)
}

/// Velocity-mode linearisation (SPEC §1.4), x = (θ, θ̇, φ̇ − φ̇0).
pub fn velocity_model(w0: f64) -> (Matrix3<f64>, Vector3<f64>) {
    let d = JP * JA - GAMMA * GAMMA;
    let a = Matrix3::new(
        0.0,
        1.0,
        0.0,
        (JP * JA * w0 * w0 + JA * DELTA) / d,
        0.0,
        0.0,
        (-JP * GAMMA * w0 * w0 - GAMMA * DELTA) / d,
        0.0,
        0.0,
    );
    let b = Vector3::new(0.0, -GAMMA / d, JP / d);
    (a, b)
}
