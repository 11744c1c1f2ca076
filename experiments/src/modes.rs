//! The two modes of the thesis (§4.2, SPEC §3.1, §5): position control and velocity
//! tracking, each an LQ state feedback on the linearisation of SPEC §1.4 (a control
//! [`Controller`] on the pendulum's measurements) and a [`CostMetric`] (the mode's `J`).
//!
//! Continuous designs solve the CARE; discrete designs discretise the linear model with
//! zero-order hold at the sample period (`control::discretize::zoh_static`) and solve the DARE. The gain may be multiplied by a factor (the lab's 2, thesis §7).

use control::ControlError;
use control::controller::{Controller, StateFeedback};
use control::discretize::zoh_static;
use control::lq::{dlqr_static, lqr_static};
use control::thesis::{Design, VelocityTracking};
use control::weights::Weights;
use furuta_dynamics::{
    FurutaParams, FurutaState, Measurement, linearize_position, linearize_velocity,
};
use nalgebra::{Matrix3, RowSVector, SMatrix, SVector, Vector3, Vector4};

use crate::error::{ExperimentError, Result};
use crate::sim::CostMetric;
use crate::spec::DesignKind;

/// Position-mode weights `Q = diag(100, 1, 5, 0.1)`, `R = 70` (SPEC §3.1).
pub const POSITION_Q: [f64; 4] = [100.0, 1.0, 5.0, 0.1];
/// Position-mode `R`.
pub const POSITION_R: f64 = 70.0;
/// Velocity-mode weights `Q = diag(100, 1, 10)`, `R = 60` (SPEC §3.1).
pub const VELOCITY_Q: [f64; 3] = [100.0, 1.0, 10.0];
/// Velocity-mode `R`.
pub const VELOCITY_R: f64 = 60.0;

/// A mode's LQ gain `L` (`v = −L x`): CARE, or ZOH at `h` then DARE.
///
/// # Errors
/// [`ExperimentError::Control`] when the Riccati solver finds no stabilising solution.
pub fn design<const N: usize>(
    a: &SMatrix<f64, N, N>,
    b: &SVector<f64, N>,
    q: &[f64; N],
    r: f64,
    kind: DesignKind,
    h: f64,
) -> Result<RowSVector<f64, N>> {
    let q = SMatrix::<f64, N, N>::from_diagonal(&SVector::from_column_slice(q));
    design_full(a, b, &q, r, kind, h)
}

/// [`design`] with a full state weight `Q`.
///
/// # Errors
/// [`ExperimentError::Control`] when the Riccati solver finds no stabilising solution.
pub fn design_full<const N: usize>(
    a: &SMatrix<f64, N, N>,
    b: &SVector<f64, N>,
    q: &SMatrix<f64, N, N>,
    r: f64,
    kind: DesignKind,
    h: f64,
) -> Result<RowSVector<f64, N>> {
    let d = match kind {
        DesignKind::Continuous => lqr_static(a, b, q, r)?,
        DesignKind::Discrete => {
            let (ad, bd) = zoh_static::<N, 1>(a, &nalgebra::SMatrix::<f64, N, 1>::from(*b), h)?;
            let bd = SVector::<f64, N>::from(bd);
            dlqr_static(&ad, &bd, q, r)?
        }
    };
    Ok(d.gain)
}

/// Position control: `v = −factor · L y` on `(θ, θ̇, φ, φ̇)`, `φ_ref = 0`: control's
/// [`StateFeedback`] behind the loop's [`Controller`] seam.
#[derive(Debug, Clone, PartialEq)]
pub struct PositionController {
    feedback: StateFeedback<4>,
}

impl PositionController {
    /// Wraps a state feedback on `(θ, θ̇, φ, φ̇)`.
    pub fn new(feedback: StateFeedback<4>) -> Self {
        Self { feedback }
    }

    /// The thesis's design for `params` (linearised at `φ̇0 = 0`), multiplied by `factor`.
    ///
    /// # Errors
    /// A failed design or a non-finite factor.
    pub fn design(params: &FurutaParams, kind: DesignKind, h: f64, factor: f64) -> Result<Self> {
        Self::design_weighted(params, &Weights::position(), kind, h, factor)
    }

    /// [`PositionController::design`] with other LQ weights (`[design] q, r`).
    ///
    /// # Errors
    /// A failed design or a non-finite factor.
    pub fn design_weighted(
        params: &FurutaParams,
        weights: &Weights<4>,
        kind: DesignKind,
        h: f64,
        factor: f64,
    ) -> Result<Self> {
        check_factor(factor)?;
        let lin = linearize_position(params, 0.0);
        let gain = design_full::<4>(&lin.a, &lin.b, &weights.q, weights.r, kind, h)?;
        Ok(Self { feedback: StateFeedback::new(gain)?.with_factor(factor)? })
    }

    /// The gain `L` (without the factor).
    pub fn gain(&self) -> &RowSVector<f64, 4> {
        self.feedback.gain()
    }
}

fn check_factor(factor: f64) -> Result<()> {
    if factor.is_finite() && factor > 0.0 {
        Ok(())
    } else {
        Err(ExperimentError::InvalidParameter {
            name: "design.factor",
            value: factor,
            reason: "must be finite and positive",
        })
    }
}

impl Controller for PositionController {
    type Measurement = Measurement;
    fn control(&mut self, t: f64, y: &Measurement) -> std::result::Result<f64, ControlError> {
        self.feedback.control(t, &y.as_vector())
    }
    fn reset(&mut self) {
        self.feedback.reset();
    }
}

/// The position-mode metric: `x = (θ, θ̇, φ, φ̇)`, `Q = diag(100, 1, 5, 0.1)`, `R = 70`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct PositionMetric;

impl CostMetric<4> for PositionMetric {
    fn cost_state(&self, _t: f64, x: &FurutaState) -> SVector<f64, 4> {
        Vector4::new(x.theta, x.theta_dot, x.phi, x.phi_dot)
    }
    fn reference(&self, _t: f64) -> f64 {
        0.0
    }
    fn weights(&self) -> (SVector<f64, 4>, f64) {
        (SVector::from(POSITION_Q), POSITION_R)
    }
}

/// The reference `φ̇_ref(t) = A sin(−ω t)` of a velocity run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SineReference {
    /// Amplitude `A` (rad/s).
    pub amplitude: f64,
    /// Angular frequency `ω` (rad/s).
    pub angular_frequency: f64,
}

impl SineReference {
    /// `φ̇_ref(t)`.
    #[inline]
    pub fn at(&self, t: f64) -> f64 {
        self.amplitude * (-self.angular_frequency * t).sin()
    }

    fn check(self) -> Result<Self> {
        for (name, value) in
            [("mode.amplitude", self.amplitude), ("mode.angular_frequency", self.angular_frequency)]
        {
            if !value.is_finite() {
                return Err(ExperimentError::InvalidParameter {
                    name,
                    value,
                    reason: "must be finite",
                });
            }
        }
        Ok(self)
    }
}

/// The velocity-mode metric: `x = (θ, θ̇, φ̇ − φ̇_ref)`, `Q = diag(100, 1, 10)`, `R = 60`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VelocityMetric {
    /// The reference.
    pub reference: SineReference,
}

impl CostMetric<3> for VelocityMetric {
    fn cost_state(&self, t: f64, x: &FurutaState) -> SVector<f64, 3> {
        Vector3::new(x.theta, x.theta_dot, x.phi_dot - self.reference.at(t))
    }
    fn reference(&self, t: f64) -> f64 {
        self.reference.at(t)
    }
    fn weights(&self) -> (SVector<f64, 3>, f64) {
        (SVector::from(VELOCITY_Q), VELOCITY_R)
    }
}

/// The reference as control's tracking controller takes it.
pub type Reference = Box<dyn Fn(f64) -> f64 + Send + Sync>;
/// The velocity-mode linearisation `φ̇0 ↦ (A, B)` (SPEC §1.4).
pub type Linearisation = Box<dyn Fn(f64) -> (Matrix3<f64>, Vector3<f64>) + Send + Sync>;

/// Velocity tracking of a [`SineReference`] on `(θ, θ̇, φ̇ − φ̇_ref)`, with the design
/// recomputed every sample at `φ̇0 = φ̇_ref(t_k)` (control's [`VelocityTracking`]).
pub struct VelocityController {
    tracking: VelocityTracking<Reference, Linearisation>,
}

impl std::fmt::Debug for VelocityController {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("VelocityController").field("tracking", &self.tracking).finish()
    }
}

impl VelocityController {
    /// The thesis's velocity tracking for `params`.
    ///
    /// # Errors
    /// A non-finite factor, amplitude or frequency, or a bad sample period.
    pub fn design(
        params: &FurutaParams,
        kind: DesignKind,
        h: f64,
        factor: f64,
        reference: SineReference,
    ) -> Result<Self> {
        Self::design_weighted(params, &Weights::velocity(), kind, h, factor, reference)
    }

    /// [`VelocityController::design`] with other LQ weights (`[design] q, r`).
    ///
    /// # Errors
    /// As [`VelocityController::design`].
    pub fn design_weighted(
        params: &FurutaParams,
        weights: &Weights<3>,
        kind: DesignKind,
        h: f64,
        factor: f64,
        reference: SineReference,
    ) -> Result<Self> {
        check_factor(factor)?;
        let r = reference.check()?;
        let p = *params;
        let reference: Reference = Box::new(move |t| r.at(t));
        let linearisation: Linearisation = Box::new(move |w0| {
            let lin = linearize_velocity(&p, w0);
            (lin.a, lin.b)
        });
        let design = match kind {
            DesignKind::Continuous => Design::Continuous,
            DesignKind::Discrete => Design::Discrete { h },
        };
        let tracking = VelocityTracking::new(reference, linearisation, design)?
            .with_weights(*weights)
            .with_factor(factor)?;
        Ok(Self { tracking })
    }

    /// The gain at the operating point `φ̇0` (without the factor).
    ///
    /// # Errors
    /// A failed design.
    pub fn gain_at(&self, phi_dot0: f64) -> Result<RowSVector<f64, 3>> {
        Ok(self.tracking.gain_at(phi_dot0)?)
    }
}

impl Controller for VelocityController {
    type Measurement = Measurement;
    fn control(&mut self, t: f64, y: &Measurement) -> std::result::Result<f64, ControlError> {
        self.tracking.control(t, &Vector3::new(y.theta, y.theta_dot, y.phi_dot))
    }
    fn reset(&mut self) {
        self.tracking.reset();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn position_gain_matches_the_thesis() {
        // SPEC §1.2: L ≈ [−2.6042, −0.44718, −0.26726, −0.18520].
        let m = PositionController::design(
            &FurutaParams::lund_2002(),
            DesignKind::Continuous,
            1e-3,
            1.0,
        )
        .unwrap();
        let expected = [-2.6042, -0.44718, -0.26726, -0.18520];
        for (g, e) in m.gain().iter().zip(expected) {
            assert!((g - e).abs() < 1e-4, "{g} vs {e}");
        }
        // The discrete design at a short period approaches the continuous one.
        let d =
            PositionController::design(&FurutaParams::lund_2002(), DesignKind::Discrete, 1e-4, 2.0)
                .unwrap();
        for (g, e) in d.gain().iter().zip(expected) {
            assert!((g - e).abs() < 0.02 * e.abs(), "{g} vs {e}");
        }
    }
}
