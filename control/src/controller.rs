//! Sampled controllers behind one small trait.
//!
//! - [`Controller`]: a measurement in, the control signal out.
//! - [`StateFeedback`]: `v = −f·K(x − x_ref)` with a fixed gain (`K` from [`crate::lqr`],
//!   [`crate::lq::lqr_static`], …).
//!
//! `f` is the gain multiplier ("factor"; the thesis's lab applies the state feedback ×2,
//! SPEC §5.2). The thesis's velocity-tracking and mode-switching controllers are in
//! [`crate::thesis`].

use nalgebra::{RowSVector, SVector};

use crate::error::ControlError;

/// A sampled controller: a measurement in, the state-feedback output `v` out.
///
/// ```
/// use control::ControlError;
/// use control::controller::Controller;
///
/// /// A PD law on a scalar position, `v = −kp y − kd ẏ` with `ẏ` by backward difference.
/// struct Pd {
///     kp: f64,
///     kd: f64,
///     last: Option<(f64, f64)>,
/// }
///
/// impl Controller for Pd {
///     type Measurement = f64;
///     fn control(&mut self, t: f64, y: &f64) -> Result<f64, ControlError> {
///         if !y.is_finite() {
///             return Err(ControlError::NonFiniteMeasurement { t, index: 0 });
///         }
///         let rate = match self.last {
///             Some((t0, y0)) if t > t0 => (y - y0) / (t - t0),
///             _ => 0.0,
///         };
///         self.last = Some((t, *y));
///         Ok(-self.kp * y - self.kd * rate)
///     }
///     fn reset(&mut self) {
///         self.last = None;
///     }
/// }
///
/// let mut c = Pd { kp: 2.0, kd: 0.5, last: None };
/// assert_eq!(c.control(0.0, &1.0)?, -2.0);
/// assert!((c.control(0.1, &0.9)? - (-2.0 * 0.9 + 0.5)).abs() < 1e-12);
/// assert!(c.control(0.2, &f64::NAN).is_err());
/// # Ok::<(), ControlError>(())
/// ```
pub trait Controller {
    /// What the controller measures at each sample.
    type Measurement;
    /// The control signal at sample time `t`.
    ///
    /// # Errors
    /// Implementation specific: non-finite measurements, failed designs.
    fn control(&mut self, t: f64, y: &Self::Measurement) -> Result<f64, ControlError>;
    /// Forgets all internal state.
    fn reset(&mut self);
}

pub(crate) fn check_measurement<const N: usize>(
    t: f64,
    y: &SVector<f64, N>,
) -> Result<(), ControlError> {
    match y.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(ControlError::NonFiniteMeasurement { t, index }),
        None => Ok(()),
    }
}

pub(crate) fn check_factor(factor: f64) -> Result<f64, ControlError> {
    if factor.is_finite() {
        Ok(factor)
    } else {
        Err(ControlError::InvalidParameter {
            name: "factor",
            value: factor,
            reason: "the gain multiplier must be finite",
        })
    }
}

/// Fixed-gain state feedback `v = −f·L(x − x_ref)`.
#[derive(Debug, Clone, PartialEq)]
pub struct StateFeedback<const N: usize> {
    gain: RowSVector<f64, N>,
    reference: SVector<f64, N>,
    factor: f64,
}

impl<const N: usize> StateFeedback<N> {
    /// Feedback with gain `L`, zero reference and factor 1.
    ///
    /// # Errors
    /// [`ControlError::NonFinite`] if `L` has a non-finite entry.
    pub fn new(gain: RowSVector<f64, N>) -> Result<Self, ControlError> {
        if let Some(col) = gain.iter().position(|x| !x.is_finite()) {
            return Err(ControlError::NonFinite { name: "L", row: 0, col });
        }
        Ok(Self { gain, reference: SVector::zeros(), factor: 1.0 })
    }

    /// Sets the state reference `x_ref`.
    ///
    /// # Errors
    /// [`ControlError::NonFinite`] if it has a non-finite entry.
    pub fn with_reference(mut self, reference: SVector<f64, N>) -> Result<Self, ControlError> {
        if let Some(row) = reference.iter().position(|x| !x.is_finite()) {
            return Err(ControlError::NonFinite { name: "x_ref", row, col: 0 });
        }
        self.reference = reference;
        Ok(self)
    }

    /// Sets the gain multiplier.
    ///
    /// # Errors
    /// [`ControlError::InvalidParameter`] unless it is finite.
    pub fn with_factor(mut self, factor: f64) -> Result<Self, ControlError> {
        self.factor = check_factor(factor)?;
        Ok(self)
    }

    /// The gain `L`.
    pub fn gain(&self) -> &RowSVector<f64, N> {
        &self.gain
    }

    /// The state reference.
    pub fn reference(&self) -> &SVector<f64, N> {
        &self.reference
    }

    pub(crate) fn set_reference_unchecked(&mut self, reference: SVector<f64, N>) {
        self.reference = reference;
    }
}

impl<const N: usize> Controller for StateFeedback<N> {
    type Measurement = SVector<f64, N>;

    fn control(&mut self, t: f64, y: &SVector<f64, N>) -> Result<f64, ControlError> {
        check_measurement(t, y)?;
        let v = -self.factor * (self.gain * (y - self.reference))[(0, 0)];
        if v.is_finite() { Ok(v) } else { Err(ControlError::NonFiniteControl { t }) }
    }

    fn reset(&mut self) {}
}
