//! The friction estimate of SPEC §4.1 a closed loop carries: the pendulum's (through the
//! pendulum equation, estimation's [`FrictionEstimator`]) or a single axis's,
//! `F̂ = u − J â` (estimation's [`AxisFrictionEstimator`], sampled at the loop's period). Both
//! are the library's; this module only picks one per plant.

use estimation::{AxisFrictionEstimator, FrictionEstimator};
use furuta_dynamics::Measurement;

use crate::error::{ExperimentError, Result};

/// The §4.1 estimator of a loop: the pendulum's or an axis's.
#[derive(Debug, Clone)]
pub enum LoopEstimator {
    /// Through the pendulum equation.
    Pendulum(FrictionEstimator),
    /// `F̂ = u − J â` of a single axis (its position and velocity are the measurement's
    /// `phi` and `phi_dot`), one estimate per sample period `h`.
    Axis {
        /// The estimator (no filter: a loop's compensator filters what it needs).
        estimator: AxisFrictionEstimator,
        /// The loop's sample period.
        h: f64,
    },
}

impl LoopEstimator {
    /// The single-axis estimator for inertia (or mass) `J` sampled every `h`.
    ///
    /// ```
    /// use experiments::estimate::LoopEstimator;
    /// use furuta_dynamics::Measurement;
    ///
    /// let mut e = LoopEstimator::axis(2.0, 1e-3)?;
    /// let at = |v| Measurement { theta: 0.0, theta_dot: 0.0, phi: 0.0, phi_dot: v };
    /// assert_eq!(e.update(&at(0.0), 0.0), None); // no history yet
    /// // J = 2, u = 1.5 held, the velocity grew by 0.5e-3 in 1 ms: a = 0.5, F = 1.5 − 1 = 0.5.
    /// let f = e.update(&at(0.5e-3), 1.5).unwrap();
    /// assert!((f - 0.5).abs() < 1e-12);
    /// assert!((e.velocity() - 0.25e-3).abs() < 1e-15);
    /// # Ok::<(), experiments::ExperimentError>(())
    /// ```
    ///
    /// # Errors
    /// [`ExperimentError::InvalidParameter`] unless `h` is finite and positive,
    /// [`ExperimentError::Estimation`] unless `J` is.
    pub fn axis(inertia: f64, h: f64) -> Result<Self> {
        if !(h.is_finite() && h > 0.0) {
            return Err(ExperimentError::InvalidParameter {
                name: "sample_period",
                value: h,
                reason: "must be finite and positive",
            });
        }
        Ok(Self::Axis { estimator: AxisFrictionEstimator::new(inertia)?, h })
    }

    /// The estimate from the measurement `y_k` and the previous command; `None` on the first
    /// sample and, after restarting the history, on non-finite data (as the pendulum's).
    #[inline]
    pub fn update(&mut self, y: &Measurement, u_prev: f64) -> Option<f64> {
        match self {
            Self::Pendulum(e) => e.update(&y.as_vector(), u_prev),
            Self::Axis { estimator, h } => {
                let estimate = estimator.update_after(*h, y.phi_dot, u_prev);
                estimate.unwrap_or_else(|_| {
                    estimator.restart();
                    None
                })
            }
        }
    }

    /// The velocity the last estimate belongs to.
    #[inline]
    pub fn velocity(&self) -> f64 {
        match self {
            Self::Pendulum(e) => e.velocity(),
            Self::Axis { estimator, .. } => estimator.velocity(),
        }
    }
}

impl From<FrictionEstimator> for LoopEstimator {
    fn from(e: FrictionEstimator) -> Self {
        Self::Pendulum(e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig {
            rng_seed: proptest::test_runner::RngSeed::Fixed(27),
            ..ProptestConfig::with_cases(64)
        })]

        /// The axis loop's estimate is bit for bit the loop's former own implementation
        /// (`F̂_k = u_{k−1} − J (v_k − v_{k−1})/h` at the velocity `(v_k + v_{k−1})/2`), so
        /// the axis scenarios' outputs do not change with the library's estimator.
        #[test]
        fn axis_estimate_is_the_former_loop_formula_bit_for_bit(
            j in 1e-4f64..30.0, h in 1e-4f64..0.02,
            samples in prop::collection::vec((-5.0f64..5.0, -20.0f64..20.0), 2..40),
        ) {
            let mut e = LoopEstimator::axis(j, h).unwrap();
            let at = |v| Measurement { theta: 0.0, theta_dot: 0.0, phi: 0.0, phi_dot: v };
            let mut previous: Option<f64> = None;
            for &(v, u) in &samples {
                let got = e.update(&at(v), u);
                let want = previous.map(|p| u - j * (v - p) / h);
                prop_assert_eq!(got.map(f64::to_bits), want.map(f64::to_bits));
                if let Some(p) = previous {
                    prop_assert_eq!(e.velocity().to_bits(), (0.5 * (p + v)).to_bits());
                }
                previous = Some(v);
            }
        }
    }

    #[test]
    fn bad_periods_and_data_are_refused() {
        assert!(LoopEstimator::axis(1.0, 0.0).is_err());
        assert!(LoopEstimator::axis(0.0, 1e-3).is_err());
        let mut e = LoopEstimator::axis(1.0, 1e-3).unwrap();
        let at = |v| Measurement { theta: 0.0, theta_dot: 0.0, phi: 0.0, phi_dot: v };
        assert_eq!(e.update(&at(0.0), 0.0), None);
        // Non-finite data: no estimate, and the history restarts (as the pendulum's).
        assert_eq!(e.update(&at(f64::NAN), 0.0), None);
        assert_eq!(e.update(&at(1.0), 0.0), None);
        assert!(e.update(&at(1.0), 0.5).is_some_and(|f| f == 0.5));
    }
}
