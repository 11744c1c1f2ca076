//! The friction force of any single axis estimated from sampled velocity and command (thesis
//! §5.1, SPEC §4.1, generalised).
//!
//! An axis `J a = u − F` (rotary: inertia and torque; linear: mass and force) gives
//! `F̂ = u − J â`. Under zero-order hold the command over `[t_{k−1}, t_k)` is `u_{k−1}` and the
//! backward difference `â = (v_k − v_{k−1})/(t_k − t_{k−1})` is exactly the mean acceleration
//! over that interval, so `F̂` is the mean friction over it: a second-order accurate value of
//! `F(t_{k−1/2})`, reported with the velocity at the same instant (the mean of the two
//! samples), which is what a friction model must be fitted against. Samples need not be
//! equally spaced.
//!
//! The Furuta pendulum's estimate ([`crate::FrictionEstimator`], feature `furuta`) is the same
//! construction with `J â` replaced by the torque the arm received through the pendulum's
//! coupling (`τ` of SPEC §4.1); both pass the raw estimate through the same
//! [`EstimateFilter`]: the thesis's saturation followed by the first-order low pass
//! `1/(T s + 1)` (thesis §6–7: "a saturation followed by a low pass filter"), discretised
//! exactly for an input held over the sample.
//!
//! Velocity noise of standard deviation `σ` gives `F̂` noise of about `√2 J σ / h`: noisy data
//! need the low pass (which adds a lag of about `T`) or, for fitting, averaging over blocks of
//! samples (what [`crate::identify`] does: the mean of `F̂` over a block needs only the
//! velocities at its ends).

use crate::error::{EstimationError, Result, finite_data, positive};

/// Saturation followed by the low pass `1/(T s + 1)`, both optional (thesis §6–7).
///
/// ```
/// use estimation::EstimateFilter;
///
/// let mut filter = EstimateFilter::new().with_saturation(0.2)?.with_low_pass(0.01)?;
/// assert_eq!(filter.apply(1.0, 1e-3), 0.2); // the first value passes (saturated)
/// let y = filter.apply(0.0, 1e-3); // then decays with time constant 10 ms
/// assert!((y - 0.2 * (-0.1f64).exp()).abs() < 1e-15);
/// # Ok::<(), estimation::EstimationError>(())
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct EstimateFilter {
    saturation: Option<f64>,
    time_constant: Option<f64>,
    state: Option<f64>,
}

impl EstimateFilter {
    /// No saturation, no low pass: the raw estimate passes unchanged.
    pub fn new() -> Self {
        Self::default()
    }

    /// Clips the raw estimate to `[−limit, limit]` before the low pass.
    ///
    /// # Errors
    /// [`EstimationError::InvalidParameter`] unless `limit` is positive and finite.
    pub fn with_saturation(mut self, limit: f64) -> Result<Self> {
        self.saturation = Some(positive("saturation", limit)?);
        Ok(self)
    }

    /// Adds the low pass `1/(T s + 1)` with `T = time_constant`.
    ///
    /// # Errors
    /// [`EstimationError::InvalidParameter`] unless `time_constant` is positive and finite.
    pub fn with_low_pass(mut self, time_constant: f64) -> Result<Self> {
        self.time_constant = Some(positive("time_constant", time_constant)?);
        Ok(self)
    }

    /// The saturation limit, if any.
    pub fn saturation(&self) -> Option<f64> {
        self.saturation
    }

    /// The low pass's time constant, if any.
    pub fn time_constant(&self) -> Option<f64> {
        self.time_constant
    }

    /// The filtered value after the raw estimate `raw`, held over the step `h` (> 0). The
    /// first value after [`EstimateFilter::reset`] initialises the low pass.
    pub fn apply(&mut self, raw: f64, h: f64) -> f64 {
        let clipped = self.saturation.map_or(raw, |s| raw.clamp(-s, s));
        let Some(tc) = self.time_constant else { return clipped };
        let y = match self.state {
            // 1 − e^{−h/T}: the exact response to an input held over the step.
            Some(prev) => prev + -(-h / tc).exp_m1() * (clipped - prev),
            None => clipped,
        };
        self.state = Some(y);
        y
    }

    /// The value the next [`EstimateFilter::apply`] would start from, if the low pass holds one.
    pub fn state(&self) -> Option<f64> {
        self.state
    }

    /// Restores a state returned by [`EstimateFilter::state`] (e.g. to undo a rejected step).
    pub fn set_state(&mut self, state: Option<f64>) {
        self.state = state;
    }

    /// The low pass's lag `T` (0 without one).
    pub fn lag(&self) -> f64 {
        self.time_constant.unwrap_or(0.0)
    }

    /// Forgets the low pass's state.
    pub fn reset(&mut self) {
        self.state = None;
    }
}

/// `F̂ = u − J â` for a single axis from sampled `(t, v)` and the held command (module docs).
///
/// ```
/// use estimation::AxisFrictionEstimator;
///
/// // J = 0.01, a constant command 0.3 against Coulomb friction 0.1: a = 20.
/// let mut est = AxisFrictionEstimator::new(0.01)?;
/// assert_eq!(est.update(0.0, 0.0, 0.3)?, None); // first sample: no history
/// let f = est.update(1e-3, 0.02, 0.3)?.unwrap();
/// assert!((f - 0.1).abs() < 1e-12);
/// assert!((est.velocity() - 0.01).abs() < 1e-15 && (est.time() - 5e-4).abs() < 1e-15);
/// # Ok::<(), estimation::EstimationError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct AxisFrictionEstimator {
    inertia: f64,
    filter: EstimateFilter,
    previous: Option<(f64, f64)>,
    velocity: f64,
    time: f64,
}

impl AxisFrictionEstimator {
    /// An estimator for an axis of inertia (or mass) `inertia`, without filter.
    ///
    /// # Errors
    /// [`EstimationError::InvalidParameter`] unless `inertia` is positive and finite.
    pub fn new(inertia: f64) -> Result<Self> {
        Ok(Self {
            inertia: positive("inertia", inertia)?,
            filter: EstimateFilter::new(),
            previous: None,
            velocity: 0.0,
            time: 0.0,
        })
    }

    /// Passes the raw estimate through `filter` (saturation, low pass).
    #[must_use]
    pub fn with_filter(mut self, filter: EstimateFilter) -> Self {
        self.filter = filter;
        self
    }

    /// Processes the velocity `v` measured at time `t` and the command `u_prev` held since the
    /// previous sample; returns the (filtered) estimate at the interval's midpoint, or `None`
    /// for the first sample after a restart.
    ///
    /// # Errors
    /// [`EstimationError::NonFiniteData`] for a non-finite input;
    /// [`EstimationError::InvalidParameter`] (`name = "t"`) for a time not after the previous
    /// one. The estimator is unchanged by an error.
    pub fn update(&mut self, t: f64, v: f64, u_prev: f64) -> Result<Option<f64>> {
        finite_data("t", t)?;
        finite_data("v", v)?;
        finite_data("u_prev", u_prev)?;
        let Some((t0, v0)) = self.previous else {
            self.previous = Some((t, v));
            return Ok(None);
        };
        let h = t - t0;
        if !(h > 0.0 && h.is_finite()) {
            return Err(EstimationError::InvalidParameter {
                name: "t",
                value: t,
                reason: "sample times must increase strictly",
            });
        }
        self.estimate((t0, v0), (t, v), h, u_prev)
    }

    /// As [`AxisFrictionEstimator::update`] for a sample taken the period `h` after the
    /// previous one (a control loop's fixed sample period, or the first sample's time `h`):
    /// the same estimate, with the step given rather than the difference of two sample times
    /// (which, at `t_k = k h`, differs from `h` by rounding).
    ///
    /// ```
    /// use estimation::AxisFrictionEstimator;
    ///
    /// // J = 2, u = 1.5 held, the velocity grew by 0.5e-3 in 1 ms: a = 0.5, F = 1.5 − 1 = 0.5.
    /// let mut est = AxisFrictionEstimator::new(2.0)?;
    /// assert_eq!(est.update_after(1e-3, 0.0, 0.0)?, None); // no history yet
    /// let f = est.update_after(1e-3, 0.5e-3, 1.5)?.unwrap();
    /// assert!((f - 0.5).abs() < 1e-12 && (est.velocity() - 0.25e-3).abs() < 1e-15);
    /// # Ok::<(), estimation::EstimationError>(())
    /// ```
    ///
    /// # Errors
    /// [`EstimationError::NonFiniteData`] for a non-finite input;
    /// [`EstimationError::InvalidParameter`] (`name = "h"`) unless `h` is positive and
    /// finite. The estimator is unchanged by an error.
    pub fn update_after(&mut self, h: f64, v: f64, u_prev: f64) -> Result<Option<f64>> {
        positive("h", h)?;
        finite_data("v", v)?;
        finite_data("u_prev", u_prev)?;
        let Some((t0, v0)) = self.previous else {
            self.previous = Some((h, v));
            return Ok(None);
        };
        self.estimate((t0, v0), (t0 + h, v), h, u_prev)
    }

    /// The estimate over the step `h` from the sample `(t0, v0)` to `(t, v)` (checked inputs).
    fn estimate(
        &mut self,
        (t0, v0): (f64, f64),
        (t, v): (f64, f64),
        h: f64,
        u_prev: f64,
    ) -> Result<Option<f64>> {
        let raw = u_prev - self.inertia * (v - v0) / h;
        if !raw.is_finite() {
            return Err(EstimationError::NumericalBreakdown { what: "axis friction estimate" });
        }
        self.previous = Some((t, v));
        self.velocity = f64::midpoint(v0, v);
        self.time = f64::midpoint(t0, t);
        Ok(Some(self.filter.apply(raw, h)))
    }

    /// The velocity at the instant of the latest estimate (the interval's midpoint).
    pub fn velocity(&self) -> f64 {
        self.velocity
    }

    /// The instant of the latest estimate (the interval's midpoint).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The inertia (or mass).
    pub fn inertia(&self) -> f64 {
        self.inertia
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
    use friction_models::{FrictionModel, LuGreParams};
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig {
            rng_seed: proptest::test_runner::RngSeed::Fixed(2004),
            ..ProptestConfig::with_cases(64)
        })]

        /// On an axis with LuGre friction stepped finely, the estimate equals the mean
        /// friction over each sample to the discretisation error, for any held commands and
        /// unequal sample periods.
        #[test]
        fn estimate_matches_mean_friction(
            j in 0.001f64..1.0, v0 in -0.5f64..0.5,
            u in prop::collection::vec(-3.0f64..3.0, 3), h in prop::collection::vec(1e-4f64..2e-3, 3),
        ) {
            let f = LuGreParams::canudas_1995().check().unwrap();
            let (mut v, mut z, mut t) = (v0, f.steady_state(v0), 0.0);
            let mut est = AxisFrictionEstimator::new(j).unwrap();
            prop_assert_eq!(est.update(t, v, 0.0).unwrap(), None);
            for (&uk, &hk) in u.iter().zip(&h) {
                // Fine explicit steps of J a = u − F with the exact bristle update.
                let n = 2000;
                let dt = hk / f64::from(n);
                let mut mean_f = 0.0;
                for _ in 0..n {
                    let (z1, force) = f.advance_with_mean_force(v, z, dt);
                    v += dt * (uk - force) / j;
                    z = z1;
                    mean_f += force / f64::from(n);
                }
                t += hk;
                let f_hat = est.update(t, v, uk).unwrap().unwrap();
                prop_assert!((f_hat - mean_f).abs() < 1e-9 * (1.0 + mean_f.abs()), "{} vs {}", f_hat, mean_f);
            }
        }

        /// The saturation bounds the output; the low pass never leaves the saturated range.
        #[test]
        fn filter_output_is_bounded(raw in prop::collection::vec(-1e3f64..1e3, 1..50), s in 0.01f64..10.0) {
            let mut filter = EstimateFilter::new().with_saturation(s).unwrap().with_low_pass(0.01).unwrap();
            for r in raw {
                let y = filter.apply(r, 1e-3);
                prop_assert!(y.abs() <= s * (1.0 + 1e-15));
            }
        }
    }

    #[test]
    fn bad_inputs_are_refused_and_leave_the_estimator_unchanged() {
        assert!(AxisFrictionEstimator::new(0.0).is_err());
        assert!(AxisFrictionEstimator::new(f64::NAN).is_err());
        assert!(EstimateFilter::new().with_saturation(-1.0).is_err());
        assert!(EstimateFilter::new().with_low_pass(f64::INFINITY).is_err());
        let mut est = AxisFrictionEstimator::new(1.0).unwrap();
        est.update(1.0, 0.0, 0.0).unwrap();
        let before = est.clone();
        assert!(matches!(
            est.update(1.0, 0.0, 0.0),
            Err(EstimationError::InvalidParameter { name: "t", .. })
        ));
        assert!(matches!(
            est.update(2.0, f64::NAN, 0.0),
            Err(EstimationError::NonFiniteData { .. })
        ));
        assert!(matches!(
            est.update(1.0 + 1e-300, 1e300, 0.0),
            Err(EstimationError::InvalidParameter { .. }
                | EstimationError::NumericalBreakdown { .. })
        ));
        assert_eq!(est, before);
        assert!(matches!(
            est.update_after(0.0, 0.0, 0.0),
            Err(EstimationError::InvalidParameter { name: "h", .. })
        ));
        assert!(matches!(
            est.update_after(1e-3, 0.0, f64::INFINITY),
            Err(EstimationError::NonFiniteData { .. })
        ));
        assert_eq!(est, before);
    }

    #[test]
    fn a_fixed_period_gives_the_estimate_of_the_accumulated_times() {
        let filter =
            EstimateFilter::new().with_saturation(0.3).unwrap().with_low_pass(0.01).unwrap();
        let mut by_step = AxisFrictionEstimator::new(0.02).unwrap().with_filter(filter);
        let mut by_time = by_step.clone();
        let h = 1e-3;
        let (mut t, mut v0) = (h, 0.0);
        assert_eq!(by_step.update_after(h, v0, 0.0).unwrap(), None);
        assert_eq!(by_time.update(t, v0, 0.0).unwrap(), None);
        for k in 1..50 {
            let v = (0.1 * f64::from(k)).sin();
            let u = 0.2 * (0.07 * f64::from(k)).cos();
            t += h;
            let a = by_step.update_after(h, v, u).unwrap().unwrap();
            let b = by_time.update(t, v, u).unwrap().unwrap();
            // `t − t_prev` differs from `h` by rounding only.
            assert!((a - b).abs() < 1e-9, "{a} vs {b}");
            assert_eq!(by_step.velocity().to_bits(), f64::midpoint(v0, v).to_bits());
            assert!((by_step.time() - by_time.time()).abs() < 1e-12);
            v0 = v;
        }
        // Unfiltered, the estimate is the formula itself, bit for bit.
        let mut raw = AxisFrictionEstimator::new(0.02).unwrap();
        raw.update_after(h, 0.25, 0.0).unwrap();
        let f = raw.update_after(h, 0.5, 0.1).unwrap().unwrap();
        assert_eq!(f.to_bits(), (0.1 - 0.02 * (0.5 - 0.25) / h).to_bits());
    }
}
