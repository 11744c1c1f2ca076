//! Linear margins of the lab's loops. The PI loop in velocity tracking: the sampled loop of SPEC
//! §3.1–3.2 in velocity mode, linearised about the upright pendulum at arm speed `φ̇0` (the
//! velocity design, feedback factor `f`, actuator gain `g`, PI `u_k = v_k + Ki I_k`,
//! `I_{k+1} = I_k + h v_k`), with the velocities measured exactly (analog signals) or as
//! backward differences of the sampled angles, `(y_k − y_{k−1})/h` (no quantisation, no
//! filter). Friction, noise and the rig's other effects are left out: this is the margin of
//! the loop itself, which says how much integral gain the velocity source leaves.
//!
//! The closed loop acts on `z = (θ, θ̇, φ̇ − φ̇0, θ_{k−1}, φ_k − φ_{k−1}, I)`: the arm angle
//! enters the loop only through its difference, and that difference's update needs no arm
//! angle (the arm angle feeds no row of the linear model).

use furuta_dynamics::nalgebra::SMatrix;
use furuta_dynamics::{FurutaParams, linearize_position, linearize_velocity};

use crate::error::{ExperimentError, Result};
use crate::modes::{POSITION_Q, POSITION_R, VELOCITY_Q, VELOCITY_R, design};
use crate::spec::DesignKind;

/// How the loop measures the velocities.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VelocitySource {
    /// The true velocities at the sample (analog signals).
    Exact,
    /// Backward differences of the sampled angles over one sample.
    BackwardDifference,
}

/// The loop of the [module docs](self).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PiVelocityLoop {
    /// The plant's parameters.
    pub params: FurutaParams,
    /// Sample period `h` (s).
    pub sample_period: f64,
    /// Feedback factor `f` on the state feedback.
    pub factor: f64,
    /// Actuator gain `g` (delivered per commanded torque).
    pub actuator_gain: f64,
    /// The velocity measurement.
    pub velocities: VelocitySource,
}

/// The loop's transition matrix.
pub type Transition = SMatrix<f64, 6, 6>;

impl PiVelocityLoop {
    /// The closed-loop transition of `z` at arm speed `phi_dot0` with integral gain `ki`.
    ///
    /// # Errors
    /// Non-finite or non-positive parameters, or a failed velocity design.
    pub fn transition(&self, phi_dot0: f64, ki: f64) -> Result<Transition> {
        let h = self.sample_period;
        for (name, value) in [
            ("margin.sample_period", h),
            ("margin.factor", self.factor),
            ("margin.actuator_gain", self.actuator_gain),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(ExperimentError::InvalidParameter {
                    name,
                    value,
                    reason: "must be finite and positive",
                });
            }
        }
        if !(ki.is_finite() && phi_dot0.is_finite()) {
            return Err(ExperimentError::InvalidParameter {
                name: "margin.ki",
                value: if ki.is_finite() { phi_dot0 } else { ki },
                reason: "Ki and the arm speed must be finite",
            });
        }
        let vel = linearize_velocity(&self.params, phi_dot0);
        let pos = linearize_position(&self.params, phi_dot0);
        let (ad, bd) = control::discretize::zoh_static(&vel.a, &SMatrix::from(vel.b), h)?;
        let (ad4, bd4) = control::discretize::zoh_static(&pos.a, &SMatrix::from(pos.b), h)?;
        let l = design::<3>(&vel.a, &vel.b, &VELOCITY_Q, VELOCITY_R, DesignKind::Discrete, h)?
            * self.factor;
        // v = −f L (θ, θ̇m, φ̇m − φ̇0) as a row over z.
        let mut v = [0.0; 6];
        v[0] = -l[0];
        match self.velocities {
            VelocitySource::Exact => {
                v[1] = -l[1];
                v[2] = -l[2];
            }
            VelocitySource::BackwardDifference => {
                v[0] -= l[1] / h;
                v[3] = l[1] / h;
                v[4] = -l[2] / h;
            }
        }
        let mut u = v;
        u[5] += ki;
        let g = self.actuator_gain;
        let mut m = Transition::zeros();
        for r in 0..3 {
            for c in 0..3 {
                m[(r, c)] = ad[(r, c)];
            }
            for (c, uc) in u.iter().enumerate() {
                m[(r, c)] += bd[r] * g * uc;
            }
        }
        m[(3, 0)] = 1.0;
        // φ_{k+1} − φ_k: the arm-angle row of the position model without φ_k itself, over
        // (θ, θ̇, φ̇) (position-model columns 0, 1, 3).
        for (c, c4) in [(0, 0), (1, 1), (2, 3)] {
            m[(4, c)] = ad4[(2, c4)];
        }
        for (c, uc) in u.iter().enumerate() {
            m[(4, c)] += bd4[2] * g * uc;
        }
        for (c, vc) in v.iter().enumerate() {
            m[(5, c)] = h * vc;
        }
        m[(5, 5)] += 1.0;
        Ok(m)
    }

    /// The spectral radius of [`Self::transition`]: the loop is stable below 1.
    ///
    /// # Errors
    /// As [`Self::transition`].
    pub fn spectral_radius(&self, phi_dot0: f64, ki: f64) -> Result<f64> {
        let m = self.transition(phi_dot0, ki)?;
        Ok(m.complex_eigenvalues().iter().map(|z| z.norm()).fold(0.0, f64::max))
    }

    /// The largest `Ki` in `(0, ki_max]` with a stable loop at `phi_dot0`, to 1e-9 relative
    /// (bisection from `Ki = 1e-3`: at `Ki = 0` the integrator's own eigenvalue is exactly 1);
    /// `None` if the loop is unstable already at `Ki = 1e-3`. It assumes the stable `Ki`
    /// form one interval from 0, which the tests check on a grid.
    ///
    /// # Errors
    /// As [`Self::transition`], and a `ki_max` not above 1e-3.
    pub fn critical_ki(&self, phi_dot0: f64, ki_max: f64) -> Result<Option<f64>> {
        let mut lo = 1e-3;
        if !(ki_max.is_finite() && ki_max > lo) {
            return Err(ExperimentError::InvalidParameter {
                name: "margin.ki_max",
                value: ki_max,
                reason: "must be finite and above 1e-3",
            });
        }
        let stable = |ki: f64| self.spectral_radius(phi_dot0, ki).map(|r| r < 1.0);
        if !stable(lo)? {
            return Ok(None);
        }
        let mut hi = ki_max;
        if stable(hi)? {
            return Ok(Some(hi));
        }
        while hi - lo > 1e-9 * hi {
            let mid = 0.5 * (lo + hi);
            if stable(mid)? {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Ok(Some(lo))
    }
}

/// The bare position-mode state feedback `u_k = −f L x̂_k` (the position design of SPEC §3.1,
/// no compensation), linearised about the upright pendulum at rest, with the velocities of
/// `velocities`; the loop acts on `z = (θ, θ̇, φ, φ̇, θ_{k−1}, φ_{k−1})`. What the thesis's
/// "gain of 2 … to keep the pendulum upright" asks of a rig: a loop gain `f g` at which the
/// bare feedback is unstable with `f = 1` and stable with `f = 2`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PositionLoop {
    /// The plant's parameters.
    pub params: FurutaParams,
    /// Sample period `h` (s).
    pub sample_period: f64,
    /// The velocity measurement.
    pub velocities: VelocitySource,
}

/// The position loop's transition matrix.
pub type PositionTransition = SMatrix<f64, 6, 6>;

impl PositionLoop {
    /// The closed-loop transition of `z` at loop gain `f g` (factor times actuator gain).
    ///
    /// # Errors
    /// Non-finite or non-positive `h` or loop gain, or a failed position design.
    pub fn transition(&self, loop_gain: f64) -> Result<PositionTransition> {
        let h = self.sample_period;
        for (name, value) in [("margin.sample_period", h), ("margin.loop_gain", loop_gain)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(ExperimentError::InvalidParameter {
                    name,
                    value,
                    reason: "must be finite and positive",
                });
            }
        }
        let pos = linearize_position(&self.params, 0.0);
        let (ad, bd) = control::discretize::zoh_static(&pos.a, &SMatrix::from(pos.b), h)?;
        let l = design::<4>(&pos.a, &pos.b, &POSITION_Q, POSITION_R, DesignKind::Discrete, h)?
            * loop_gain;
        // u = −f g L (θ, θ̇m, φ, φ̇m) as a row over z (the actuator gain folded into f g).
        let mut u = [-l[0], -l[1], -l[2], -l[3], 0.0, 0.0];
        if self.velocities == VelocitySource::BackwardDifference {
            u = [-l[0] - l[1] / h, 0.0, -l[2] - l[3] / h, 0.0, l[1] / h, l[3] / h];
        }
        let mut m = PositionTransition::zeros();
        for r in 0..4 {
            for c in 0..4 {
                m[(r, c)] = ad[(r, c)];
            }
            for (c, uc) in u.iter().enumerate() {
                m[(r, c)] += bd[r] * uc;
            }
        }
        m[(4, 0)] = 1.0;
        m[(5, 2)] = 1.0;
        Ok(m)
    }

    /// The spectral radius of [`Self::transition`].
    ///
    /// # Errors
    /// As [`Self::transition`].
    pub fn spectral_radius(&self, loop_gain: f64) -> Result<f64> {
        let m = self.transition(loop_gain)?;
        Ok(m.complex_eigenvalues().iter().map(|z| z.norm()).fold(0.0, f64::max))
    }

    /// The stable range of the loop gain `f g` within `[lo, hi]`, scanned on 2000 geometric
    /// steps and refined by bisection at both ends to 1e-9 relative: `None` if no step is
    /// stable. Assumes the stable set is one interval, which the tests check on a grid.
    ///
    /// # Errors
    /// As [`Self::transition`], and a range that is not `0 < lo < hi`, finite.
    pub fn stable_loop_gains(&self, lo: f64, hi: f64) -> Result<Option<(f64, f64)>> {
        const STEPS: i32 = 2000;
        if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && hi > lo) {
            return Err(ExperimentError::InvalidParameter {
                name: "margin.loop_gain_range",
                value: lo,
                reason: "must be 0 < lo < hi, finite",
            });
        }
        let stable = |g: f64| self.spectral_radius(g).map(|r| r < 1.0);
        let at = |i: i32| lo * (hi / lo).powf(f64::from(i) / f64::from(STEPS));
        let mut first = None;
        let mut last = None;
        for i in 0..=STEPS {
            if stable(at(i))? {
                first.get_or_insert(i);
                last = Some(i);
            }
        }
        let (Some(a), Some(b)) = (first, last) else { return Ok(None) };
        let refine = |mut s: f64, mut u: f64| -> Result<f64> {
            // s stable, u unstable.
            while (s - u).abs() > 1e-9 * s.abs() {
                let mid = 0.5 * (s + u);
                if stable(mid)? {
                    s = mid;
                } else {
                    u = mid;
                }
            }
            Ok(s)
        };
        let low = if a == 0 { lo } else { refine(at(a), at(a - 1))? };
        let high = if b == STEPS { hi } else { refine(at(b), at(b + 1))? };
        Ok(Some((low, high)))
    }
}
