//! An adaptive Dormand–Prince 5(4) integrator (Dormand & Prince 1980; the "DOPRI5" tableau
//! with local extrapolation and first-same-as-last), used to cross-check the fixed-step
//! simulator on smooth problems.

use friction_models::FrictionModel;
use nalgebra::{SVector, Vector5};

use crate::error::{DynamicsError, Result};
use crate::model::Furuta;
use crate::state::FurutaState;

/// Tolerances and limits of [`integrate`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct DoPriOptions {
    /// Relative tolerance per component.
    pub rtol: f64,
    /// Absolute tolerance per component.
    pub atol: f64,
    /// First trial step; `None` picks 1 % of the interval.
    pub initial_step: Option<f64>,
    /// Smallest step before giving up.
    pub min_step: f64,
    /// Step budget (accepted plus rejected).
    pub max_steps: usize,
}

impl Default for DoPriOptions {
    fn default() -> Self {
        Self { rtol: 1e-10, atol: 1e-12, initial_step: None, min_step: 1e-14, max_steps: 1_000_000 }
    }
}

/// Work counters of one [`integrate`] call.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct DoPriStats {
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected steps.
    pub rejected: usize,
    /// Right-hand-side evaluations.
    pub evaluations: usize,
}

const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
// Fifth-order weights (also the last stage's row: FSAL).
const B1: f64 = 35.0 / 384.0;
const B3: f64 = 500.0 / 1113.0;
const B4: f64 = 125.0 / 192.0;
const B5: f64 = -2187.0 / 6784.0;
const B6: f64 = 11.0 / 84.0;
// Fifth minus fourth-order weights: the local error estimate.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;

/// Integrates `ẋ = f(t, x)` from `(t0, x0)` to `t1 > t0` with error-controlled steps and
/// returns `x(t1)`.
///
/// # Errors
/// [`DynamicsError::StepSizeUnderflow`], [`DynamicsError::TooManySteps`], or
/// [`DynamicsError::InvalidStep`] for a bad interval.
pub fn integrate<const N: usize>(
    mut f: impl FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>,
    t0: f64,
    x0: SVector<f64, N>,
    t1: f64,
    options: &DoPriOptions,
) -> Result<(SVector<f64, N>, DoPriStats)> {
    let span = t1 - t0;
    if !(span.is_finite() && span >= 0.0) {
        return Err(DynamicsError::InvalidStep { h: span, substeps: 1 });
    }
    let mut stats = DoPriStats::default();
    if span == 0.0 {
        return Ok((x0, stats));
    }
    let mut t = t0;
    let mut x = x0;
    let mut h = options.initial_step.unwrap_or(0.01 * span).min(span);
    let mut k1 = f(t, &x);
    stats.evaluations += 1;
    while t < t1 {
        if stats.accepted + stats.rejected >= options.max_steps {
            return Err(DynamicsError::TooManySteps { time: t, max_steps: options.max_steps });
        }
        let last = t + h >= t1;
        if last {
            h = t1 - t;
        }
        let k2 = f(t + C2 * h, &(x + k1 * (h * A21)));
        let k3 = f(t + C3 * h, &(x + (k1 * A31 + k2 * A32) * h));
        let k4 = f(t + C4 * h, &(x + (k1 * A41 + k2 * A42 + k3 * A43) * h));
        let k5 = f(t + C5 * h, &(x + (k1 * A51 + k2 * A52 + k3 * A53 + k4 * A54) * h));
        let k6 = f(t + h, &(x + (k1 * A61 + k2 * A62 + k3 * A63 + k4 * A64 + k5 * A65) * h));
        let x_new = x + (k1 * B1 + k3 * B3 + k4 * B4 + k5 * B5 + k6 * B6) * h;
        let k7 = f(t + h, &x_new);
        stats.evaluations += 6;
        let err = (k1 * E1 + k3 * E3 + k4 * E4 + k5 * E5 + k6 * E6 + k7 * E7) * h;
        let mut sum = 0.0;
        for i in 0..N {
            let scale = options.atol + options.rtol * x[i].abs().max(x_new[i].abs());
            let r = err[i] / scale;
            sum += r * r;
        }
        let norm = (sum / N.max(1) as f64).sqrt();
        if !norm.is_finite() {
            // A non-finite trial is treated as a failed step: shrink hard.
            stats.rejected += 1;
            h *= 0.1;
        } else if norm <= 1.0 {
            stats.accepted += 1;
            t = if last { t1 } else { t + h };
            x = x_new;
            k1 = k7;
            let factor = if norm == 0.0 { 5.0 } else { (0.9 * norm.powf(-0.2)).clamp(0.2, 5.0) };
            h *= factor;
        } else {
            stats.rejected += 1;
            h *= (0.9 * norm.powf(-0.2)).clamp(0.2, 1.0);
        }
        if h < options.min_step && t < t1 {
            return Err(DynamicsError::StepSizeUnderflow { time: t, step: h });
        }
    }
    Ok((x, stats))
}

impl<F: FrictionModel> Furuta<F> {
    /// Advances `state` by `duration` with `u` held using [`integrate`] on the plain ODE
    /// [`Furuta::derivative`]. Meant for smooth (low-stiffness) friction and cross-checks; it
    /// has no special treatment of stiff bristles or discontinuous maps.
    ///
    /// # Errors
    /// As [`integrate`], plus [`DynamicsError::NonFinite`] for a non-finite result.
    pub fn step_adaptive(
        &self,
        state: &mut FurutaState,
        u: f64,
        duration: f64,
        options: &DoPriOptions,
    ) -> Result<DoPriStats> {
        let x0 = Vector5::new(
            state.theta,
            state.theta_dot,
            state.phi,
            state.phi_dot,
            state.friction_state,
        );
        let rhs = |_t: f64, x: &Vector5<f64>| {
            let s = FurutaState {
                theta: x[0],
                theta_dot: x[1],
                phi: x[2],
                phi_dot: x[3],
                friction_state: x[4],
            };
            self.derivative(&s, u)
        };
        let (x, stats) = integrate(rhs, 0.0, x0, duration, options)?;
        let next = FurutaState {
            theta: x[0],
            theta_dot: x[1],
            phi: x[2],
            phi_dot: x[3],
            friction_state: x[4],
        };
        if !next.is_finite() {
            return Err(DynamicsError::NonFinite {
                time: duration,
                theta: next.theta,
                theta_dot: next.theta_dot,
                phi: next.phi,
                phi_dot: next.phi_dot,
                friction_state: next.friction_state,
            });
        }
        *state = next;
        Ok(stats)
    }
}
