//! Sensor and actuator models of the virtual lab (SPEC §5.2).

use nalgebra::Vector4;
#[cfg(feature = "noise")]
use rand::SeedableRng;
#[cfg(feature = "noise")]
use rand_chacha::ChaCha8Rng;
#[cfg(feature = "noise")]
use rand_distr::{Distribution, StandardNormal};

#[cfg(not(feature = "noise"))]
use crate::error::DynamicsError;
use crate::error::{Result, finite, non_negative, positive};
use crate::state::FurutaState;

/// One measurement of the mechanical state.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct Measurement {
    /// Measured pendulum angle (rad).
    pub theta: f64,
    /// Measured pendulum angular velocity (rad/s).
    pub theta_dot: f64,
    /// Measured arm angle (rad).
    pub phi: f64,
    /// Measured arm angular velocity (rad/s).
    pub phi_dot: f64,
}

impl Measurement {
    /// `(θ, θ̇, φ, φ̇)` as a vector.
    pub fn as_vector(&self) -> Vector4<f64> {
        Vector4::new(self.theta, self.theta_dot, self.phi, self.phi_dot)
    }
}

/// Unchecked sensor parameters; [`SensorParams::check`] builds the [`Sensors`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct SensorParams {
    /// Encoder resolution: θ and φ are rounded to multiples of `2π / counts`. `None`: exact.
    pub encoder_counts_per_rev: Option<u32>,
    /// Standard deviations of additive Gaussian noise on `(θ, θ̇, φ, φ̇)`, each ≥ 0. A
    /// non-zero entry needs the crate feature `noise` (on by default).
    pub noise_std: [f64; 4],
    /// Bent pendulum: the measured angle is `θ + offset` (rad), so the controller's "upright"
    /// is off the true upright.
    pub pendulum_angle_offset: f64,
    /// Seed of the noise generator (ChaCha8; unused without the `noise` feature).
    pub seed: u64,
}

impl Default for SensorParams {
    /// [`SensorParams::ideal`]: exact measurements, so that specs can write
    /// `SensorParams { noise_std: [..], ..SensorParams::default() }` as fields grow.
    fn default() -> Self {
        Self::ideal()
    }
}

impl SensorParams {
    /// Exact measurements.
    pub fn ideal() -> Self {
        Self {
            encoder_counts_per_rev: None,
            noise_std: [0.0; 4],
            pendulum_angle_offset: 0.0,
            seed: 0,
        }
    }

    /// Validates the parameters.
    ///
    /// # Errors
    /// [`crate::DynamicsError::InvalidParameter`] for zero encoder counts, a negative or non-finite
    /// noise level, or a non-finite offset; [`crate::DynamicsError::FeatureRequired`] for a
    /// non-zero noise level when the crate is built without its `noise` feature.
    pub fn check(self) -> Result<Sensors> {
        const NAMES: [&str; 4] =
            ["noise_std[theta]", "noise_std[theta_dot]", "noise_std[phi]", "noise_std[phi_dot]"];
        let quantum = match self.encoder_counts_per_rev {
            None => None,
            Some(counts) => {
                let q = positive("encoder_counts_per_rev", f64::from(counts))?;
                Some(core::f64::consts::TAU / q)
            }
        };
        for (name, &s) in NAMES.iter().zip(self.noise_std.iter()) {
            non_negative(name, s)?;
            #[cfg(not(feature = "noise"))]
            if s != 0.0 {
                return Err(DynamicsError::FeatureRequired { feature: "noise", name, value: s });
            }
        }
        finite("pendulum_angle_offset", self.pendulum_angle_offset)?;
        Ok(Sensors {
            params: self,
            quantum,
            #[cfg(feature = "noise")]
            rng: ChaCha8Rng::seed_from_u64(self.seed),
        })
    }
}

/// Seeded sensors: `measure` = quantise(true angle + offset) + noise.
///
/// The noise needs the crate feature `noise` (default); without it the sensors quantise and
/// offset only, and [`SensorParams::check`] rejects a non-zero `noise_std`.
///
/// Order of effects: the offset is part of the physical reading (the encoder sees the bent
/// pendulum), then the encoder quantises angles, then the electronics add noise to all four
/// channels (velocities are not quantised: they come from an analog tachometer/filter).
#[derive(Debug, Clone)]
pub struct Sensors {
    params: SensorParams,
    quantum: Option<f64>,
    #[cfg(feature = "noise")]
    rng: ChaCha8Rng,
}

impl Sensors {
    /// Exact measurements: no quantisation, noise or offset.
    pub fn ideal() -> Self {
        Self {
            params: SensorParams::ideal(),
            quantum: None,
            #[cfg(feature = "noise")]
            rng: ChaCha8Rng::seed_from_u64(0),
        }
    }

    /// The parameters.
    pub fn params(&self) -> &SensorParams {
        &self.params
    }

    /// The encoder's angle quantum `2π / counts` (rad), if quantising.
    pub fn quantum(&self) -> Option<f64> {
        self.quantum
    }

    /// Measures the state, drawing fresh noise.
    pub fn measure(&mut self, state: &FurutaState) -> Measurement {
        let quantise = |x: f64| match self.quantum {
            Some(q) => (x / q).round() * q,
            None => x,
        };
        let theta = quantise(state.theta + self.params.pendulum_angle_offset);
        let phi = quantise(state.phi);
        #[cfg_attr(not(feature = "noise"), allow(unused_mut))]
        let mut out = [theta, state.theta_dot, phi, state.phi_dot];
        // Without the `noise` feature every level is 0 (checked), so there is nothing to add.
        #[cfg(feature = "noise")]
        for (x, &std) in out.iter_mut().zip(self.params.noise_std.iter()) {
            if std > 0.0 {
                let n: f64 = StandardNormal.sample(&mut self.rng);
                *x += std * n;
            }
        }
        let [theta, theta_dot, phi, phi_dot] = out;
        Measurement { theta, theta_dot, phi, phi_dot }
    }
}

impl Default for Sensors {
    fn default() -> Self {
        Self::ideal()
    }
}

/// Unchecked actuator parameters; [`ActuatorParams::check`] builds the [`Actuator`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct ActuatorParams {
    /// Torque delivered per unit command (the lab's unexplained factor, SPEC §5.2), finite.
    pub gain: f64,
    /// Command saturation `|u| ≤ saturation` applied before the gain; `None`: unlimited.
    pub saturation: Option<f64>,
}

impl Default for ActuatorParams {
    /// Unit gain, no saturation (the [`Actuator::ideal`] parameters).
    fn default() -> Self {
        Self { gain: 1.0, saturation: None }
    }
}

impl ActuatorParams {
    /// Validates the parameters.
    ///
    /// # Errors
    /// [`crate::DynamicsError::InvalidParameter`] for a non-finite gain or a non-positive saturation.
    pub fn check(self) -> Result<Actuator> {
        finite("gain", self.gain)?;
        if let Some(s) = self.saturation {
            positive("saturation", s)?;
        }
        Ok(Actuator { params: self })
    }
}

/// The motor amplifier: torque delivered `= gain · sat(u)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Actuator {
    params: ActuatorParams,
}

impl Actuator {
    /// Unit gain, no saturation.
    pub fn ideal() -> Self {
        Self { params: ActuatorParams { gain: 1.0, saturation: None } }
    }

    /// The parameters.
    pub fn params(&self) -> &ActuatorParams {
        &self.params
    }

    /// Torque delivered for the command `u`. A NaN command stays NaN (the simulator rejects
    /// it with an error rather than hiding it).
    pub fn apply(&self, u: f64) -> f64 {
        let clipped = match self.params.saturation {
            Some(s) => u.clamp(-s, s),
            None => u,
        };
        self.params.gain * clipped
    }
}

impl Default for Actuator {
    fn default() -> Self {
        Self::ideal()
    }
}
