//! The virtual lab's sensors: [`LabSensors`], a [`MeasurementModel`] with
//!
//! - incremental encoders on θ and φ whose zero lies at a seeded, random fraction of a count
//!   (where the count boundaries fall relative to upright and to the arm's zero differs from
//!   one mounting, and one run, to the next: this is the run-to-run randomness of a lab with
//!   encoders);
//! - the bent pendulum's offset on θ;
//! - gear play (backlash) `b` between the arm and the φ encoder on the motor shaft: the
//!   encoder angle follows the arm only once the play is taken up (a dead band of width `b`);
//! - velocities from the backward difference of the quantised angles `(y_k − y_{k−1})/h`,
//!   as a 2004 rig without tachometers computes them; or, with `differentiate = false`, the
//!   true velocities, as analog velocity signals (tachometers or analog differentiating
//!   filters) deliver them; either through a first-order filter `τ_f` (backward Euler on
//!   the samples; `τ_f = 0` passes them unchanged, as today's lab);
//! - white Gaussian noise of the sensor spec on the four channels (electrical noise).

use furuta_dynamics::{FurutaState, Measurement, SensorParams};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::error::{ExperimentError, Result};
use crate::sim::MeasurementModel;
use crate::spec::RigSpec;

/// The lab's sensors (see the [module docs](self)).
#[derive(Debug, Clone)]
pub struct LabSensors {
    params: SensorParams,
    quantum: Option<f64>,
    phase: [f64; 2],
    h: f64,
    differentiate: bool,
    alpha: f64,
    backlash: f64,
    /// Encoder angle of the arm side of the gear (rad), after the play.
    geared_phi: f64,
    /// Previous quantised (θ, φ) and filtered velocities; `None` before the first sample.
    previous: Option<([f64; 2], [f64; 2])>,
    rng: ChaCha8Rng,
}

impl LabSensors {
    /// Sensors of `params` (quantisation, offset, noise, seed) with the rig's velocity and
    /// backlash settings, at sample period `h`.
    ///
    /// # Errors
    /// Invalid sensor parameters or rig fields, or a non-positive `h`.
    pub fn new(params: SensorParams, rig: &RigSpec, h: f64) -> Result<Self> {
        rig.check()?;
        let checked = params.check()?;
        if !(h.is_finite() && h > 0.0) {
            return Err(ExperimentError::InvalidParameter {
                name: "sample_period",
                value: h,
                reason: "must be finite and positive",
            });
        }
        let mut rng = ChaCha8Rng::seed_from_u64(params.seed);
        let quantum = checked.quantum();
        let phase = match quantum {
            Some(q) => [rng.random::<f64>() * q, rng.random::<f64>() * q],
            None => [0.0, 0.0],
        };
        Ok(Self {
            params,
            quantum,
            phase,
            h,
            differentiate: rig.differentiate,
            alpha: h / (rig.velocity_filter + h),
            backlash: rig.backlash,
            geared_phi: f64::NAN,
            previous: None,
            rng,
        })
    }

    fn quantise(&self, x: f64, i: usize) -> f64 {
        match self.quantum {
            Some(q) => ((x + self.phase[i]) / q).round() * q - self.phase[i],
            None => x,
        }
    }
}

impl MeasurementModel for LabSensors {
    fn measure(&mut self, x: &FurutaState) -> Measurement {
        let half = 0.5 * self.backlash;
        if self.geared_phi.is_nan() {
            self.geared_phi = x.phi;
        } else if x.phi - self.geared_phi > half {
            self.geared_phi = x.phi - half;
        } else if self.geared_phi - x.phi > half {
            self.geared_phi = x.phi + half;
        }
        let theta = self.quantise(x.theta + self.params.pendulum_angle_offset, 0);
        let phi = self.quantise(self.geared_phi, 1);
        // An analog filter starts settled on the first velocity; a difference has none.
        let settled = if self.differentiate { [0.0; 2] } else { [x.theta_dot, x.phi_dot] };
        let (prev, filtered) = self.previous.unwrap_or(([theta, phi], settled));
        let raw = if self.differentiate {
            [(theta - prev[0]) / self.h, (phi - prev[1]) / self.h]
        } else {
            [x.theta_dot, x.phi_dot]
        };
        let v = if self.differentiate || self.alpha < 1.0 {
            [
                filtered[0] + self.alpha * (raw[0] - filtered[0]),
                filtered[1] + self.alpha * (raw[1] - filtered[1]),
            ]
        } else {
            raw
        };
        self.previous = Some(([theta, phi], v));
        let (theta_dot, phi_dot) = (v[0], v[1]);
        let mut out = [theta, theta_dot, phi, phi_dot];
        for (y, &std) in out.iter_mut().zip(self.params.noise_std.iter()) {
            if std > 0.0 {
                let n: f64 = StandardNormal.sample(&mut self.rng);
                *y += std * n;
            }
        }
        let [theta, theta_dot, phi, phi_dot] = out;
        Measurement { theta, theta_dot, phi, phi_dot }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sensors(differentiate: bool, velocity_filter: f64) -> LabSensors {
        let params = SensorParams {
            encoder_counts_per_rev: Some(4096),
            noise_std: [0.0; 4],
            pendulum_angle_offset: 0.0,
            seed: 1,
        };
        let rig = RigSpec { differentiate, velocity_filter, ..RigSpec::default() };
        LabSensors::new(params, &rig, 0.01).unwrap()
    }

    fn state(t: f64) -> FurutaState {
        // θ = 0.1 sin t, φ = 0.5 t: a smooth motion with known velocities.
        FurutaState {
            theta: 0.1 * t.sin(),
            theta_dot: 0.1 * t.cos(),
            phi: 0.5 * t,
            phi_dot: 0.5,
            ..FurutaState::at_rest(0.0)
        }
    }

    #[test]
    fn analog_velocities_are_the_true_ones_without_a_filter() {
        let mut s = sensors(false, 0.0);
        for k in 0..50 {
            let x = state(0.01 * f64::from(k));
            let m = s.measure(&x);
            assert_eq!((m.theta_dot, m.phi_dot), (x.theta_dot, x.phi_dot));
        }
    }

    #[test]
    fn filtered_analog_velocities_lag_and_settle_on_a_constant_velocity() {
        // τ = 0.05 s at h = 0.01 s: α = 1/6 per sample; a step from rest to 0.5 rad/s.
        let mut s = sensors(false, 0.05);
        let rest = FurutaState::at_rest(0.0);
        assert_eq!(s.measure(&rest).phi_dot, 0.0);
        let moving = |k: f64| FurutaState { phi: 0.005 * k, phi_dot: 0.5, ..rest };
        let first = s.measure(&moving(1.0)).phi_dot;
        assert!((first - 0.5 / 6.0).abs() < 1e-12, "{first}");
        let mut last = first;
        for k in 2..200 {
            last = s.measure(&moving(f64::from(k))).phi_dot;
        }
        assert!((last - 0.5).abs() < 1e-9, "{last}");
    }

    #[test]
    fn differentiated_velocities_are_backward_differences_of_whole_counts() {
        let q = std::f64::consts::TAU / 4096.0;
        let mut s = sensors(true, 0.0);
        let mut prev = s.measure(&state(0.0));
        for k in 1..100 {
            let m = s.measure(&state(0.01 * f64::from(k)));
            let counts = (m.phi - prev.phi) / q;
            assert!((counts - counts.round()).abs() < 1e-6, "{counts}");
            assert!((m.phi_dot - (m.phi - prev.phi) / 0.01).abs() < 1e-9);
            prev = m;
        }
    }
}
