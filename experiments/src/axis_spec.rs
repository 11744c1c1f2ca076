//! The single-axis plant of a [`crate::spec::ScenarioSpec`] as plain data (issue 27):
//! `[plant] kind = "axis"` with the inertia (rotary, kg·m²) or the mass (linear, kg), the
//! axis's own sensors and its initial position.
//!
//! ```toml
//! [plant]
//! kind = "axis"
//! mass = 1.0            # or inertia = 2e-4 for a rotary axis
//! [plant.sensors]
//! resolution = 1e-6     # encoder quantum (m); none: exact
//! noise_std = [0.0, 1e-4] # (position, velocity)
//! delay_samples = 1
//! ```
//!
//! The actuator is the scenario's `[actuator]` (gain, saturation), as for the pendulum.

use serde::{Deserialize, Serialize};

use crate::error::{ExperimentError, Result};

/// The sensors of an axis (encoder, noise, delay), all absent by default.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct AxisSensorSpec {
    /// Encoder quantum of the position (rad or m); none: exact.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub resolution: Option<f64>,
    /// Gaussian noise standard deviations on (position, velocity).
    #[serde(default)]
    pub noise_std: [f64; 2],
    /// Whole samples of measurement delay, `0 ..= 16`.
    #[serde(default)]
    pub delay_samples: u32,
}

/// A single rotary or linear axis `J a = u − F` ([`furuta_dynamics::axis`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct AxisSpec {
    /// Inertia of a rotary axis (kg·m²; `u` a torque). Give this or `mass`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inertia: Option<f64>,
    /// Mass of a linear axis (kg; `u` a force). Give this or `inertia`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass: Option<f64>,
    /// The axis's sensors.
    #[serde(default)]
    pub sensors: AxisSensorSpec,
    /// Position at `t = 0` (rad or m); the axis starts at rest.
    #[serde(default)]
    pub initial_position: f64,
}

impl AxisSpec {
    /// A linear axis of mass `m`.
    pub fn linear(mass: f64) -> Self {
        Self { mass: Some(mass), ..Self::default() }
    }

    /// A rotary axis of inertia `j`.
    pub fn rotary(inertia: f64) -> Self {
        Self { inertia: Some(inertia), ..Self::default() }
    }

    /// `J`: the inertia or the mass, whichever is given.
    ///
    /// # Errors
    /// [`ExperimentError::InvalidParameter`] naming `plant.inertia` or `plant.mass`: both or
    /// neither given, or the value not finite and positive.
    pub fn inertia(&self) -> Result<f64> {
        let bad =
            |name, value, reason| Err(ExperimentError::InvalidParameter { name, value, reason });
        match (self.inertia, self.mass) {
            (Some(_), Some(m)) => {
                bad("plant.mass", m, "an axis takes inertia (rotary) or mass (linear), not both")
            }
            (None, None) => bad(
                "plant.inertia",
                f64::NAN,
                "an axis needs its inertia (rotary, kg·m²) or its mass (linear, kg)",
            ),
            (Some(j), None) if !(j.is_finite() && j > 0.0) => {
                bad("plant.inertia", j, "must be finite and positive")
            }
            (None, Some(m)) if !(m.is_finite() && m > 0.0) => {
                bad("plant.mass", m, "must be finite and positive")
            }
            (Some(j), None) | (None, Some(j)) => Ok(j),
        }
    }

    /// Whether this is a linear axis (given by its mass).
    pub fn is_linear(&self) -> bool {
        self.mass.is_some()
    }
}
