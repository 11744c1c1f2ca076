//! The friction estimate of SPEC §4.1 a closed loop carries: the pendulum's (through the
//! pendulum equation, estimation's `FrictionEstimator`) or a single axis's,
//! `F̂ = u − J â` ([`AxisFrictionEstimator`]).

use estimation::FrictionEstimator;
use furuta_dynamics::Measurement;

use crate::error::{ExperimentError, Result};

/// `F̂_k = u_{k−1} − J (v_k − v_{k−1})/h` for an axis `J a = u − F`.
///
/// Under zero-order hold the force over `[t_{k−1}, t_k)` is `u_{k−1}`, and the backward
/// difference of the velocity is exactly the mean acceleration over that sample, so `F̂_k` is
/// the mean friction over it: a second-order value of `F(t_{k−1/2})`, the friction at the
/// mean velocity [`AxisFrictionEstimator::velocity`] (as the pendulum's estimate, thesis
/// §5.1). Measurement noise on `v` enters amplified by `J/h`.
///
/// ```
/// use experiments::estimate::AxisFrictionEstimator;
///
/// let mut e = AxisFrictionEstimator::new(2.0, 1e-3)?;
/// assert_eq!(e.update(0.0, 0.0), None); // no history yet
/// // J = 2, u = 1.5 held, the velocity grew by 0.5e-3 in 1 ms: a = 0.5, F = 1.5 − 1 = 0.5.
/// let f = e.update(0.5e-3, 1.5).unwrap();
/// assert!((f - 0.5).abs() < 1e-12);
/// assert!((e.velocity() - 0.25e-3).abs() < 1e-15);
/// # Ok::<(), experiments::ExperimentError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisFrictionEstimator {
    inertia: f64,
    h: f64,
    previous: Option<f64>,
    mean_velocity: f64,
}

impl AxisFrictionEstimator {
    /// The estimator for inertia (or mass) `J` at sample period `h`.
    ///
    /// # Errors
    /// [`ExperimentError::InvalidParameter`] unless both are finite and positive.
    pub fn new(inertia: f64, h: f64) -> Result<Self> {
        for (name, value) in [("plant.inertia", inertia), ("sample_period", h)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(ExperimentError::InvalidParameter {
                    name,
                    value,
                    reason: "must be finite and positive",
                });
            }
        }
        Ok(Self { inertia, h, previous: None, mean_velocity: 0.0 })
    }

    /// Takes the measured velocity `v_k` and the command `u_{k−1}` held before it; `None` on
    /// the first sample.
    pub fn update(&mut self, velocity: f64, u_prev: f64) -> Option<f64> {
        let previous = self.previous.replace(velocity)?;
        self.mean_velocity = 0.5 * (previous + velocity);
        Some(u_prev - self.inertia * (velocity - previous) / self.h)
    }

    /// The velocity the last estimate belongs to, `(v_k + v_{k−1})/2`.
    pub fn velocity(&self) -> f64 {
        self.mean_velocity
    }
}

/// The §4.1 estimator of a loop: the pendulum's or an axis's.
#[derive(Debug, Clone)]
pub enum LoopEstimator {
    /// Through the pendulum equation.
    Pendulum(FrictionEstimator),
    /// `F̂ = u − J â` of a single axis (its position and velocity are the measurement's
    /// `phi` and `phi_dot`).
    Axis(AxisFrictionEstimator),
}

impl LoopEstimator {
    /// The estimate from the measurement `y_k` and the previous command.
    #[inline]
    pub fn update(&mut self, y: &Measurement, u_prev: f64) -> Option<f64> {
        match self {
            Self::Pendulum(e) => e.update(&y.as_vector(), u_prev),
            Self::Axis(e) => e.update(y.phi_dot, u_prev),
        }
    }

    /// The velocity the last estimate belongs to.
    #[inline]
    pub fn velocity(&self) -> f64 {
        match self {
            Self::Pendulum(e) => e.velocity(),
            Self::Axis(e) => e.velocity(),
        }
    }
}

impl From<FrictionEstimator> for LoopEstimator {
    fn from(e: FrictionEstimator) -> Self {
        Self::Pendulum(e)
    }
}

impl From<AxisFrictionEstimator> for LoopEstimator {
    fn from(e: AxisFrictionEstimator) -> Self {
        Self::Axis(e)
    }
}
