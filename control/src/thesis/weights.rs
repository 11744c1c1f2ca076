//! The thesis's LQ weights (SPEC §3.1).

use nalgebra::{SMatrix, SVector};

/// LQ weights `J = ∫ xᵀQx + r u²` for an `N`-state, single-input design.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct Weights<const N: usize> {
    /// State weight `Q` (symmetric positive semidefinite).
    pub q: SMatrix<f64, N, N>,
    /// Input weight `r > 0`.
    pub r: f64,
}

impl<const N: usize> Weights<N> {
    /// Diagonal state weight.
    pub fn diagonal(q: [f64; N], r: f64) -> Self {
        Self { q: SMatrix::from_diagonal(&SVector::from(q)), r }
    }
}

impl Weights<4> {
    /// Position mode, x = (θ, θ̇, φ, φ̇): `Q = diag(100, 1, 5, 0.1)`, `R = 70`.
    pub fn position() -> Self {
        Self::diagonal([100.0, 1.0, 5.0, 0.1], 70.0)
    }
}

impl Weights<3> {
    /// Velocity mode, x = (θ, θ̇, φ̇ − φ̇_ref): `Q = diag(100, 1, 10)`, `R = 60`.
    pub fn velocity() -> Self {
        Self::diagonal([100.0, 1.0, 10.0], 60.0)
    }
}
