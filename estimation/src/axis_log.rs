//! A single axis's measured log, as arrays, and its validation.
//!
//! Row `k` holds the time `t_k`, the command `u_k` (torque or force) applied from `t_k` until
//! `t_{k+1}` (zero-order hold: the value the controller computed at `t_k`), and the position
//! `x_k` and/or velocity `v_k` measured at `t_k`.

use crate::error::{EstimationError, Result};

/// Fewest samples a log must hold.
pub const MIN_SAMPLES: usize = 20;

/// Relative tolerance on the scale between the integrated velocity and the position.
pub const DERIVATIVE_TOLERANCE: f64 = 0.1;

/// A log of one axis: time, command, and position and/or velocity (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisLog<'a> {
    /// Sample times (s), strictly increasing.
    pub t: &'a [f64],
    /// The command held from each sample to the next (N·m or N).
    pub u: &'a [f64],
    /// Position (rad or m), if logged.
    pub x: Option<&'a [f64]>,
    /// Velocity (rad/s or m/s), if logged.
    pub v: Option<&'a [f64]>,
}

impl AxisLog<'_> {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether the log holds no sample.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Checks the log: equal lengths, at least [`MIN_SAMPLES`] samples, finite values, strictly
    /// increasing time, and — when both are given — a velocity that integrates to the
    /// position (scale within [`DERIVATIVE_TOLERANCE`] of 1).
    ///
    /// ```
    /// use estimation::{AxisLog, EstimationError};
    ///
    /// let t: Vec<f64> = (0..50).map(|k| f64::from(k) * 1e-2).collect();
    /// let x: Vec<f64> = t.iter().map(|t| t.sin()).collect();
    /// let v_deg: Vec<f64> = t.iter().map(|t| t.cos().to_degrees()).collect();
    /// let u = vec![0.0; 50];
    /// let log = AxisLog { t: &t, u: &u, x: Some(&x), v: Some(&v_deg) };
    /// assert!(matches!(log.validate(), Err(EstimationError::VelocityNotDerivative { .. })));
    /// ```
    ///
    /// # Errors
    /// [`EstimationError::InvalidParameter`] when neither position nor velocity is given,
    /// [`EstimationError::LengthMismatch`], [`EstimationError::InsufficientData`],
    /// [`EstimationError::InvalidLog`] naming the first bad sample,
    /// [`EstimationError::VelocityNotDerivative`].
    pub fn validate(&self) -> Result<()> {
        const WHAT: &str = "axis log";
        if self.x.is_none() && self.v.is_none() {
            return Err(EstimationError::InvalidParameter {
                name: "log",
                value: f64::NAN,
                reason: "needs a position or a velocity column",
            });
        }
        let n = self.t.len();
        let columns = [("u", Some(self.u)), ("x", self.x), ("v", self.v)];
        for (_, c) in &columns {
            if let Some(c) = c
                && c.len() != n
            {
                return Err(EstimationError::LengthMismatch {
                    what: WHAT,
                    left: n,
                    right: c.len(),
                });
            }
        }
        let needed = if self.v.is_some() { MIN_SAMPLES } else { MIN_SAMPLES + 1 };
        if n < needed {
            return Err(EstimationError::InsufficientData { what: WHAT, needed, got: n });
        }
        for index in 0..n {
            let t = self.t[index];
            if !t.is_finite() {
                return Err(EstimationError::InvalidLog {
                    index,
                    column: "t",
                    value: t,
                    reason: "not a finite number",
                });
            }
            if index > 0 && t <= self.t[index - 1] {
                return Err(EstimationError::InvalidLog {
                    index,
                    column: "t",
                    value: t,
                    reason: if t == self.t[index - 1] {
                        "time repeats the previous sample's"
                    } else {
                        "time goes back (the log must be in increasing time)"
                    },
                });
            }
            for (column, c) in &columns {
                if let Some(c) = c
                    && !c[index].is_finite()
                {
                    return Err(EstimationError::InvalidLog {
                        index,
                        column,
                        value: c[index],
                        reason: "not a finite number",
                    });
                }
            }
        }
        if let (Some(x), Some(v)) = (self.x, self.v) {
            check_derivative(self.t, x, v)?;
        }
        Ok(())
    }
}

/// Compares, over windows of about 1/20 of the log, the position increment with the
/// trapezoidal integral of the velocity: robust to velocity noise and position quantisation,
/// and blind to a one-sample timing offset.
fn check_derivative(t: &[f64], x: &[f64], v: &[f64]) -> Result<()> {
    let n = t.len();
    let window = (n / 20).max(2);
    let mut windows = Vec::new();
    let mut start = 0;
    while start + 1 < n {
        let end = (start + window).min(n - 1);
        let integral: f64 =
            (start + 1..=end).map(|k| 0.5 * (v[k] + v[k - 1]) * (t[k] - t[k - 1])).sum();
        windows.push((start, x[end] - x[start], integral));
        start = end;
    }
    let (sxi, sii, sxx) = windows
        .iter()
        .fold((0.0, 0.0, 0.0), |(a, b, c), &(_, dx, i)| (a + dx * i, b + i * i, c + dx * dx));
    if sii == 0.0 && sxx == 0.0 {
        return Ok(()); // no motion at all: nothing to compare
    }
    // Scale of ∫v against Δx; symmetric in the two so that a missing signal fails either way.
    let scale = if sxi > 0.0 { sii / sxi } else { f64::INFINITY };
    let consistent = (scale - 1.0).abs() <= DERIVATIVE_TOLERANCE
        && sxi / (sii * sxx).sqrt() >= 1.0 - DERIVATIVE_TOLERANCE;
    if consistent {
        return Ok(());
    }
    let index = windows
        .iter()
        .max_by(|a, b| (a.1 - a.2).abs().total_cmp(&(b.1 - b.2).abs()))
        .map_or(0, |w| w.0);
    Err(EstimationError::VelocityNotDerivative { scale, index })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn base(n: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) {
        let t: Vec<f64> = (0..n).map(|k| k as f64 * 1e-3).collect();
        let x: Vec<f64> = t.iter().map(|&t| (3.0 * t).sin()).collect();
        let v: Vec<f64> = t.iter().map(|&t| 3.0 * (3.0 * t).cos()).collect();
        (t, vec![0.1; n], x, v)
    }

    #[test]
    fn bad_samples_are_named() {
        let (mut t, u, x, _) = base(100);
        t[40] = t[39];
        let log = AxisLog { t: &t, u: &u, x: Some(&x), v: None };
        assert!(matches!(
            log.validate(),
            Err(EstimationError::InvalidLog { index: 40, column: "t", .. })
        ));
        t[40] = 0.0;
        let log = AxisLog { t: &t, u: &u, x: Some(&x), v: None };
        let e = log.validate().unwrap_err();
        assert!(e.to_string().contains("goes back"), "{e}");
        let (t, u, x, mut v) = base(100);
        v[7] = f64::INFINITY;
        let log = AxisLog { t: &t, u: &u, x: Some(&x), v: Some(&v) };
        assert!(matches!(
            log.validate(),
            Err(EstimationError::InvalidLog { index: 7, column: "v", .. })
        ));
        let log = AxisLog { t: &t[..10], u: &u[..10], x: Some(&x[..10]), v: None };
        assert!(matches!(log.validate(), Err(EstimationError::InsufficientData { .. })));
        let log = AxisLog { t: &t, u: &u[..99], x: Some(&x), v: None };
        assert!(matches!(log.validate(), Err(EstimationError::LengthMismatch { .. })));
        let log = AxisLog { t: &t, u: &u, x: None, v: None };
        assert!(log.validate().is_err());
    }

    proptest! {
        #![proptest_config(ProptestConfig {
            rng_seed: proptest::test_runner::RngSeed::Fixed(2004),
            ..ProptestConfig::with_cases(64)
        })]

        /// A consistent log passes with any noise well below the motion; a velocity in other
        /// units (scale off by more than the tolerance) is refused.
        #[test]
        fn derivative_check_separates_units(scale in prop::sample::select(vec![0.5, 2.0, 57.29577951308232, 9.549296585513721, -1.0]), noise in 0.0f64..0.05) {
            let (t, u, x, v) = base(2000);
            let noisy: Vec<f64> = v.iter().enumerate().map(|(k, &v)| v + noise * if k % 2 == 0 { 1.0 } else { -1.0 }).collect();
            let log = AxisLog { t: &t, u: &u, x: Some(&x), v: Some(&noisy) };
            prop_assert!(log.validate().is_ok());
            let scaled: Vec<f64> = noisy.iter().map(|v| v * scale).collect();
            let log = AxisLog { t: &t, u: &u, x: Some(&x), v: Some(&scaled) };
            let is_unit_error = matches!(log.validate(), Err(EstimationError::VelocityNotDerivative { .. }));
            prop_assert!(is_unit_error);
        }
    }
}
