//! The friction torque estimated from sampled measurements (thesis §5.1, SPEC §4.1).
//!
//! Friction is not measured. With the model of SPEC §1.3 (plus optional viscous damping `bp`
//! in the pendulum joint) the pendulum equation
//!
//! ```text
//! Jp θ̈ + γ c φ̈ − Jp s c φ̇² − δ s + bp θ̇ = 0
//! ```
//!
//! gives the arm acceleration `φ̈ = (δ s + Jp s c φ̇² − Jp θ̈ − bp θ̇)/(γ c)` from `θ̈`, the arm
//! equation then gives the torque the arm actually received,
//!
//! ```text
//! τ = γ c θ̈ + (Ja + Jp s²) φ̈ + 2 Jp s c θ̇ φ̇ − γ s θ̇²,
//! ```
//!
//! and the friction estimate is `F̂ = u − τ`: the single-axis estimate `F̂ = u − J â` of
//! [`crate::axis_estimate`] with `J â` replaced by the torque received through the
//! pendulum's coupling, passed through the same [`EstimateFilter`].
//!
//! # Numerical differentiation and timing
//!
//! `θ̈` is the backward difference `(θ̇_k − θ̇_{k−1})/h`. Under zero-order hold the torque
//! over that sample is `u_{k−1}`, which is the `u_prev` argument. The backward difference is
//! exactly the mean of `θ̈` over `[t_{k−1}, t_k]`, i.e. a central difference at the midpoint
//! `t_{k−1/2}`; the other terms are therefore evaluated at the midpoint too (means of the two
//! samples), which makes the estimate a second-order accurate value of `F(t_{k−1/2})`. So the
//! estimate lags the latest sample by `h/2`, and [`FrictionEstimator::velocity`] returns the
//! arm velocity at the same instant, which is what a friction model must be fitted against.
//! (Evaluating the other terms at `t_k` instead would make the estimate first-order only.)
//!
//! # The division by `γ cos θ`
//!
//! `φ̈` is recovered through the pendulum, so the estimate degrades as `cos θ → 0` (pendulum
//! horizontal, where the arm no longer accelerates the pendulum). Samples with
//! `|cos θ| < MIN_COS` (0.05) give no estimate. Near upright or hanging, `|cos θ| ≈ 1`.
//! Measurement noise on `θ̇` is amplified by `Jp (Ja + Jp s²)/(γ c h)` minus the direct `γ c/h`
//! term, i.e. roughly `(Jp Ja − γ²)/(γ h)` ≈ 2.7e-3/h N·m per rad/s for the Lund pendulum:
//! noisy data need the pre-filter (first-order low pass `1/(T s + 1)`, discretised exactly for
//! a held input), which adds a lag of about `T`.

use furuta_dynamics::FurutaParams;
use nalgebra::Vector4;

use crate::axis_estimate::EstimateFilter;
use crate::error::{EstimationError, Result, finite_data};

/// Samples with `|cos θ|` below this give no estimate (see the module docs).
pub const MIN_COS: f64 = 0.05;

/// Why a sample gave no estimate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NoEstimate {
    /// The first sample (or the first after a restart): no history to differentiate.
    Warmup,
    /// `|cos θ| < MIN_COS`: the pendulum cannot reveal the arm acceleration.
    PendulumHorizontal,
}

/// Friction estimate from sampled measurements of `(θ, θ̇, φ, φ̇)` and the applied torque.
///
/// ```
/// use estimation::FrictionEstimator;
/// use furuta_dynamics::FurutaParams;
/// use nalgebra::Vector4;
///
/// let mut est = FrictionEstimator::new(FurutaParams::lund_2002(), 1e-3)?;
/// // The pendulum resting hanging down, arm at rest: no friction.
/// let y = Vector4::new(std::f64::consts::PI, 0.0, 0.0, 0.0);
/// assert_eq!(est.update(&y, 0.0), None); // first sample: no history yet
/// let f = est.update(&y, 0.0).unwrap();
/// assert!(f.abs() < 1e-12);
/// # Ok::<(), estimation::EstimationError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct FrictionEstimator {
    jp: f64,
    ja: f64,
    gamma: f64,
    delta: f64,
    pendulum_damping: f64,
    h: f64,
    /// Saturation and pre-filter (none by default).
    filter: EstimateFilter,
    previous: Option<Vector4<f64>>,
    velocity: f64,
}

impl FrictionEstimator {
    /// An estimator for the pendulum `params` sampled every `h`, without pre-filter.
    ///
    /// # Errors
    /// [`EstimationError::InvalidParameter`] unless `h` is positive and finite.
    pub fn new(params: FurutaParams, h: f64) -> Result<Self> {
        crate::error::positive("h", h)?;
        Ok(Self {
            jp: params.jp(),
            ja: params.ja(),
            gamma: params.gamma(),
            delta: params.delta(),
            pendulum_damping: 0.0,
            h,
            filter: EstimateFilter::new(),
            previous: None,
            velocity: 0.0,
        })
    }

    /// Adds the first-order low-pass pre-filter `1/(T s + 1)` on the estimate.
    ///
    /// # Errors
    /// [`EstimationError::InvalidParameter`] unless `time_constant` is positive and finite.
    pub fn with_prefilter(mut self, time_constant: f64) -> Result<Self> {
        self.filter = self.filter.with_low_pass(time_constant)?;
        Ok(self)
    }

    /// Clips the raw estimate to `[−limit, limit]` before the pre-filter (the thesis's
    /// "saturation followed by a low pass filter", §6–7).
    ///
    /// # Errors
    /// [`EstimationError::InvalidParameter`] unless `limit` is positive and finite.
    pub fn with_saturation(mut self, limit: f64) -> Result<Self> {
        self.filter = self.filter.with_saturation(limit)?;
        Ok(self)
    }

    /// Accounts for viscous damping `bp` in the pendulum joint (0 by default, as in SPEC §1.3).
    ///
    /// # Errors
    /// [`EstimationError::InvalidParameter`] for a negative or non-finite `bp`.
    pub fn with_pendulum_damping(mut self, bp: f64) -> Result<Self> {
        if !(bp.is_finite() && bp >= 0.0) {
            return Err(EstimationError::InvalidParameter {
                name: "pendulum_damping",
                value: bp,
                reason: "must be finite and non-negative",
            });
        }
        self.pendulum_damping = bp;
        Ok(self)
    }

    /// Processes the measurement `y = (θ, θ̇, φ, φ̇)` at `t_k` and the torque `u_prev` applied
    /// over `[t_{k−1}, t_k)`; returns `F̂(t_{k−1/2})`, or `None` while there is no history or
    /// the sample is unusable (see [`FrictionEstimator::try_update`] for the reason). A
    /// non-finite sample also gives `None` and restarts the history.
    pub fn update(&mut self, y: &Vector4<f64>, u_prev: f64) -> Option<f64> {
        match self.try_update(y, u_prev) {
            Ok(Ok(f)) => Some(f),
            Ok(Err(_)) => None,
            Err(_) => {
                self.restart();
                None
            }
        }
    }

    /// As [`FrictionEstimator::update`], with the reasons.
    ///
    /// # Errors
    /// [`EstimationError::NonFiniteData`] for a non-finite measurement or torque (the
    /// estimator is unchanged).
    pub fn try_update(
        &mut self,
        y: &Vector4<f64>,
        u_prev: f64,
    ) -> Result<core::result::Result<f64, NoEstimate>> {
        for &x in y.iter() {
            finite_data("measurement", x)?;
        }
        finite_data("u_prev", u_prev)?;
        let Some(prev) = self.previous.replace(*y) else {
            return Ok(Err(NoEstimate::Warmup));
        };
        let mid = (prev + y) * 0.5;
        let (theta, theta_dot, phi_dot) = (mid[0], mid[1], mid[3]);
        let theta_ddot = (y[1] - prev[1]) / self.h;
        let (s, c) = theta.sin_cos();
        if c.abs() < MIN_COS {
            return Ok(Err(NoEstimate::PendulumHorizontal));
        }
        let jsc = self.jp * s * c;
        let phi_ddot = (self.delta * s + jsc * phi_dot * phi_dot
            - self.jp * theta_ddot
            - self.pendulum_damping * theta_dot)
            / (self.gamma * c);
        let tau = self.gamma * c * theta_ddot
            + (self.ja + self.jp * s * s) * phi_ddot
            + 2.0 * jsc * theta_dot * phi_dot
            - self.gamma * s * theta_dot * theta_dot;
        let raw = u_prev - tau;
        let kept = self.filter.state();
        let f = self.filter.apply(raw, self.h);
        if !(raw.is_finite() && f.is_finite()) {
            self.previous = Some(prev);
            self.filter.set_state(kept);
            return Err(EstimationError::NumericalBreakdown { what: "friction estimate" });
        }
        self.velocity = phi_dot;
        Ok(Ok(f))
    }

    /// The arm velocity at the instant of the latest estimate (`t_{k−1/2}`).
    pub fn velocity(&self) -> f64 {
        self.velocity
    }

    /// The lag of the estimate behind the latest sample: `h/2`, plus `T` with a pre-filter.
    pub fn lag(&self) -> f64 {
        0.5 * self.h + self.filter.lag()
    }

    /// The sample period.
    pub fn sample_period(&self) -> f64 {
        self.h
    }

    /// Forgets the history (e.g. after a gap in the data); the filter restarts too.
    pub fn restart(&mut self) {
        self.previous = None;
        self.filter.reset();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use friction_models::{DahlParams, FrictionModel};
    use furuta_dynamics::{Furuta, FurutaState};
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig {
            rng_seed: proptest::test_runner::RngSeed::Fixed(2004),
            ..ProptestConfig::with_cases(64)
        })]

        /// From any state near upright or hanging and any held torques, the estimate equals
        /// the true friction at the sample midpoint to the discretisation error.
        #[test]
        fn estimate_matches_true_friction(
            hanging in any::<bool>(),
            theta in -0.4f64..0.4, theta_dot in -2.0f64..2.0, phi_dot in -2.0f64..2.0,
            z in -0.05f64..0.05, u0 in -0.3f64..0.3, u1 in -0.3f64..0.3,
        ) {
            let h = 1e-3;
            let dahl = DahlParams { sigma0: 2.0, coulomb: 0.1, viscous: 0.04 }.check().unwrap();
            let plant = Furuta::new(FurutaParams::lund_2002(), dahl);
            let offset = if hanging { std::f64::consts::PI } else { 0.0 };
            let mut x = FurutaState { theta: theta + offset, theta_dot, phi: 0.0, phi_dot, friction_state: z };
            let mut est = FrictionEstimator::new(FurutaParams::lund_2002(), h).unwrap();
            prop_assert_eq!(est.try_update(&x.mechanical(), 0.0).unwrap(), Err(NoEstimate::Warmup));
            for u in [u0, u1] {
                let f0 = dahl.force(x.phi_dot, x.friction_state);
                plant.step(&mut x, u, h, 20).unwrap();
                let f1 = dahl.force(x.phi_dot, x.friction_state);
                let f_hat = est.update(&x.mechanical(), u).unwrap();
                prop_assert!((f_hat - f64::midpoint(f0, f1)).abs() < 1e-4, "{} vs {}", f_hat, f64::midpoint(f0, f1));
            }
        }
    }

    #[test]
    fn horizontal_pendulum_and_bad_data_give_no_estimate() {
        let mut est = FrictionEstimator::new(FurutaParams::lund_2002(), 1e-3).unwrap();
        let y = Vector4::new(std::f64::consts::FRAC_PI_2, 0.0, 0.0, 0.0);
        assert_eq!(est.try_update(&y, 0.0).unwrap(), Err(NoEstimate::Warmup));
        assert_eq!(est.try_update(&y, 0.0).unwrap(), Err(NoEstimate::PendulumHorizontal));
        assert!(matches!(
            est.try_update(&Vector4::new(f64::NAN, 0.0, 0.0, 0.0), 0.0),
            Err(EstimationError::NonFiniteData { .. })
        ));
        assert_eq!(est.update(&Vector4::new(0.0, f64::INFINITY, 0.0, 0.0), 0.0), None);
        assert!(FrictionEstimator::new(FurutaParams::lund_2002(), 0.0).is_err());
    }

    #[test]
    fn prefilter_is_a_first_order_lag() {
        let h = 1e-3;
        let mut est = FrictionEstimator::new(FurutaParams::lund_2002(), h)
            .unwrap()
            .with_prefilter(0.01)
            .unwrap();
        assert!((est.lag() - 0.0105).abs() < 1e-12);
        // Hanging at rest with a constant torque that friction fully cancels (no motion): the
        // raw estimate is u, and the filter output is u from the first estimate on.
        let y = Vector4::new(std::f64::consts::PI, 0.0, 0.0, 0.0);
        est.update(&y, 0.0);
        assert!(est.update(&y, 0.0).unwrap().abs() < 1e-12);
        // A torque step: after 10 ms (one time constant) the output is 1 − e^{−1} of it.
        let mut last = 0.0;
        for _ in 0..10 {
            last = est.update(&y, 0.2).unwrap();
        }
        assert!((last - 0.2 * (1.0 - (-1.0f64).exp())).abs() < 1e-12, "{last}");
    }
}
