//! The plant state.

use nalgebra::Vector4;

/// State of the Furuta pendulum with friction.
///
/// `theta` is measured from upright (θ = π hangs down), `phi` is the arm angle, and
/// `friction_state` the friction model's internal state (the bristle deflection `z` of Dahl and
/// LuGre; 0 and unused for static maps).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct FurutaState {
    /// Pendulum angle θ from upright (rad).
    pub theta: f64,
    /// Pendulum angular velocity θ̇ (rad/s).
    pub theta_dot: f64,
    /// Arm angle φ (rad).
    pub phi: f64,
    /// Arm angular velocity φ̇ (rad/s).
    pub phi_dot: f64,
    /// Internal state of the friction model.
    pub friction_state: f64,
}

impl FurutaState {
    /// The mechanical state `(θ, θ̇, φ, φ̇)`.
    #[inline]
    pub fn mechanical(&self) -> Vector4<f64> {
        Vector4::new(self.theta, self.theta_dot, self.phi, self.phi_dot)
    }

    /// A state at rest with the pendulum at angle `theta` and friction state 0.
    pub fn at_rest(theta: f64) -> Self {
        Self { theta, ..Self::default() }
    }

    /// Whether every component is finite.
    #[inline]
    pub fn is_finite(&self) -> bool {
        self.theta.is_finite()
            && self.theta_dot.is_finite()
            && self.phi.is_finite()
            && self.phi_dot.is_finite()
            && self.friction_state.is_finite()
    }
}
