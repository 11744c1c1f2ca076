//! Seeded sensors of a single axis ([`crate::axis`]): an encoder (position quantum), additive
//! Gaussian noise on position and velocity, and a transport delay of whole samples.
//!
//! Order of effects: the encoder quantises the true position, the electronics add noise to
//! both channels (the velocity comes from an analog tachometer or filter, not quantised),
//! and the reading reaches the controller `delay_samples` samples later. Before the delay
//! line has filled, the first reading is repeated (the controller sees the rig at rest).
//! The actuator of an axis is the pendulum's [`crate::Actuator`] (gain, saturation).
//!
//! ```
//! use furuta_dynamics::axis::AxisState;
//! use furuta_dynamics::axis_sensors::AxisSensorParams;
//!
//! let mut s = AxisSensorParams { resolution: Some(1e-3), delay_samples: 1, ..AxisSensorParams::ideal() }
//!     .check()?;
//! let first = s.measure(&AxisState { position: 0.01234, velocity: 0.5, friction_state: 0.0 });
//! assert!((first.position - 0.012).abs() < 1e-12); // quantised to 1 mm
//! let second = s.measure(&AxisState { position: 0.02, velocity: 0.5, friction_state: 0.0 });
//! assert_eq!(second, first); // one sample late
//! # Ok::<(), furuta_dynamics::DynamicsError>(())
//! ```

#[cfg(feature = "noise")]
use rand::SeedableRng;
#[cfg(feature = "noise")]
use rand_chacha::ChaCha8Rng;
#[cfg(feature = "noise")]
use rand_distr::{Distribution, StandardNormal};

use crate::axis::AxisState;
#[cfg(not(feature = "noise"))]
use crate::error::DynamicsError;
use crate::error::{Result, non_negative, positive};

/// Largest measurement delay (samples).
pub const MAX_DELAY_SAMPLES: u32 = 16;

/// One measurement of an axis.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct AxisMeasurement {
    /// Measured position (rad or m).
    pub position: f64,
    /// Measured velocity (rad/s or m/s).
    pub velocity: f64,
}

/// Unchecked axis sensor parameters; [`AxisSensorParams::check`] builds [`AxisSensors`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct AxisSensorParams {
    /// Encoder quantum: the position is rounded to multiples of it (rad or m). `None`: exact.
    pub resolution: Option<f64>,
    /// Standard deviations of additive Gaussian noise on `(x, v)`, each ≥ 0 (non-zero needs
    /// the crate feature `noise`).
    pub noise_std: [f64; 2],
    /// Transport delay of the readings (whole samples), `0 ..= MAX_DELAY_SAMPLES`.
    pub delay_samples: u32,
    /// Seed of the noise generator (ChaCha8).
    pub seed: u64,
}

impl Default for AxisSensorParams {
    fn default() -> Self {
        Self::ideal()
    }
}

impl AxisSensorParams {
    /// Exact, immediate measurements.
    pub fn ideal() -> Self {
        Self { resolution: None, noise_std: [0.0; 2], delay_samples: 0, seed: 0 }
    }

    /// Validates the parameters.
    ///
    /// # Errors
    /// [`crate::DynamicsError::InvalidParameter`] for a non-positive resolution, a negative
    /// or non-finite noise level or a delay above [`MAX_DELAY_SAMPLES`];
    /// [`crate::DynamicsError::FeatureRequired`] for noise without the `noise` feature.
    pub fn check(self) -> Result<AxisSensors> {
        if let Some(q) = self.resolution {
            positive("resolution", q)?;
        }
        for (name, &s) in ["noise_std[position]", "noise_std[velocity]"].iter().zip(&self.noise_std)
        {
            non_negative(name, s)?;
            #[cfg(not(feature = "noise"))]
            if s != 0.0 {
                return Err(DynamicsError::FeatureRequired { feature: "noise", name, value: s });
            }
        }
        if self.delay_samples > MAX_DELAY_SAMPLES {
            return Err(crate::DynamicsError::InvalidParameter {
                name: "delay_samples",
                value: f64::from(self.delay_samples),
                reason: "must be at most 16",
            });
        }
        Ok(AxisSensors {
            params: self,
            line: [AxisMeasurement::default(); MAX_DELAY_SAMPLES as usize + 1],
            taken: 0,
            #[cfg(feature = "noise")]
            rng: ChaCha8Rng::seed_from_u64(self.seed),
        })
    }
}

/// Seeded axis sensors (see the [module docs](self)); no allocation per reading.
#[derive(Debug, Clone)]
pub struct AxisSensors {
    params: AxisSensorParams,
    /// Ring buffer of the last `delay_samples + 1` readings.
    line: [AxisMeasurement; MAX_DELAY_SAMPLES as usize + 1],
    /// Readings taken so far.
    taken: u64,
    #[cfg(feature = "noise")]
    rng: ChaCha8Rng,
}

impl AxisSensors {
    /// Exact, immediate measurements.
    pub fn ideal() -> Self {
        Self {
            params: AxisSensorParams::ideal(),
            line: [AxisMeasurement::default(); MAX_DELAY_SAMPLES as usize + 1],
            taken: 0,
            #[cfg(feature = "noise")]
            rng: ChaCha8Rng::seed_from_u64(0),
        }
    }

    /// The parameters.
    pub fn params(&self) -> &AxisSensorParams {
        &self.params
    }

    /// Reads the state (fresh noise) and returns the reading of `delay_samples` samples ago.
    pub fn measure(&mut self, state: &AxisState) -> AxisMeasurement {
        let position = match self.params.resolution {
            Some(q) => (state.position / q).round() * q,
            None => state.position,
        };
        #[cfg_attr(not(feature = "noise"), allow(unused_mut))]
        let mut out = [position, state.velocity];
        #[cfg(feature = "noise")]
        for (x, &std) in out.iter_mut().zip(&self.params.noise_std) {
            if std > 0.0 {
                let n: f64 = StandardNormal.sample(&mut self.rng);
                *x += std * n;
            }
        }
        let reading = AxisMeasurement { position: out[0], velocity: out[1] };
        let len = self.line.len() as u64;
        let d = u64::from(self.params.delay_samples);
        self.line[(self.taken % len) as usize] = reading;
        let from = self.taken.saturating_sub(d);
        self.taken += 1;
        self.line[(from % len) as usize]
    }
}

impl Default for AxisSensors {
    fn default() -> Self {
        Self::ideal()
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    #[test]
    fn checks_and_delays() {
        assert!(
            AxisSensorParams { resolution: Some(0.0), ..AxisSensorParams::ideal() }
                .check()
                .is_err()
        );
        assert!(
            AxisSensorParams { noise_std: [-1.0, 0.0], ..AxisSensorParams::ideal() }
                .check()
                .is_err()
        );
        assert!(
            AxisSensorParams { delay_samples: 17, ..AxisSensorParams::ideal() }.check().is_err()
        );
        let mut s =
            AxisSensorParams { delay_samples: 3, ..AxisSensorParams::ideal() }.check().unwrap();
        let read: Vec<f64> = (0..8)
            .map(|k| {
                s.measure(&AxisState { position: f64::from(k), velocity: 0.0, friction_state: 0.0 })
                    .position
            })
            .collect();
        assert_eq!(read, [0.0, 0.0, 0.0, 0.0, 1.0, 2.0, 3.0, 4.0]);
    }

    #[cfg(feature = "noise")]
    #[test]
    fn noise_is_seeded_with_its_level() {
        let p = AxisSensorParams { noise_std: [0.0, 0.1], seed: 7, ..AxisSensorParams::ideal() };
        let x = AxisState::at_rest(0.5);
        let (mut a, mut b) = (p.check().unwrap(), p.check().unwrap());
        let va: Vec<f64> = (0..4000).map(|_| a.measure(&x).velocity).collect();
        let vb: Vec<f64> = (0..4000).map(|_| b.measure(&x).velocity).collect();
        assert_eq!(va, vb);
        let var = va.iter().map(|v| v * v).sum::<f64>() / va.len() as f64;
        // Sample variance of 4000 draws: within 10 % of 0.01 (5 standard errors).
        assert!((var / 0.01 - 1.0).abs() < 0.12, "{var}");
        assert!((0..10).all(|_| a.measure(&x).position == 0.5));
    }
}
