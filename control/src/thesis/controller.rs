//! The thesis's controllers (SPEC §1.4, §5): velocity tracking with the LQ design
//! recomputed every sample at `φ̇0 = φ̇_ref(t_k)`, and the mode switch that parks it in
//! position mode while the reference is held at zero.

use nalgebra::{Matrix3, RowSVector, Vector3, Vector4};

use crate::controller::{Controller, StateFeedback, check_factor, check_measurement};
use crate::discretize::zoh_static;
use crate::error::ControlError;
use crate::lq::{LqDesignN, Solver, dlqr_static, dlqr_warm_static, lqr_static, lqr_warm_static};
use crate::riccati::RiccatiOptions;
use crate::thesis::weights::Weights;

/// Continuous (CARE, simulation) or discrete (ZOH + DARE at period `h`, the lab) design.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Design {
    /// Continuous design: CARE on the linearisation.
    Continuous,
    /// Discrete design: zero-order hold at `h`, then the DARE.
    Discrete {
        /// Sample period.
        h: f64,
    },
}

/// How the per-sample designs of a [`VelocityTracking`] controller were obtained since it
/// was built or last reset.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct DesignStats {
    /// Cold designs without a previous solution to start from (the first sample, or every
    /// sample with the warm start off).
    pub cold: u64,
    /// Accepted warm starts.
    pub warm: u64,
    /// Warm starts rejected (no settling within [`crate::lq::WARM_MAX_STEPS`] or a failed
    /// check) and replaced by a cold design.
    pub fallbacks: u64,
    /// Newton–Kleinman / Hewer steps summed over the accepted warm starts.
    pub warm_steps: u64,
}

impl DesignStats {
    /// Fraction of the warm attempts that fell back to the cold design (0 without
    /// attempts).
    pub fn fallback_rate(&self) -> f64 {
        let attempts = self.warm + self.fallbacks;
        if attempts == 0 { 0.0 } else { self.fallbacks as f64 / attempts as f64 }
    }
}

/// Velocity tracking (SPEC §5): measurement `(θ, θ̇, φ̇)`, state error
/// `x = (θ, θ̇, φ̇ − φ̇_ref(t))`, gain from the velocity-mode design at `φ̇0 = φ̇_ref(t_k)`,
/// recomputed every sample (a sample whose `φ̇0` equals the previous one reuses its gain).
///
/// By default each design is warm-started from the quadratic extrapolation in `φ̇0` of the
/// last three samples' `S` ([`crate::lq::lqr_warm_static`] / [`crate::lq::dlqr_warm_static`]:
/// one Newton–Kleinman / Hewer step along the SPEC §5 sine, two from a plain previous `S`, the cold path's residual and stability check, the cold design
/// whenever the check fails), which cuts the design cost several-fold along the thesis's
/// reference; [`VelocityTracking::with_warm_start`] turns it off, and
/// [`VelocityTracking::design_stats`] counts how often it fell back.
///
/// `R: Fn(f64) -> f64` is the reference `φ̇_ref(t)`; `P: Fn(f64) -> (Matrix3, Vector3)` the
/// velocity-mode linearisation `(A, B)` about `φ̇0` (SPEC §1.4), so this crate does not
/// depend on the plant model.
pub struct VelocityTracking<R, P> {
    reference: R,
    linearisation: P,
    weights: Weights<3>,
    design: Design,
    factor: f64,
    cached: Option<(f64, RowSVector<f64, 3>)>,
    warm_start: bool,
    /// The last designs `(φ̇0, S)`, newest first, for the warm start's extrapolation.
    history: [Option<(f64, Matrix3<f64>)>; 3],
    stats: DesignStats,
}

impl<R, P> core::fmt::Debug for VelocityTracking<R, P> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("VelocityTracking")
            .field("weights", &self.weights)
            .field("design", &self.design)
            .field("factor", &self.factor)
            .field("cached", &self.cached)
            .field("warm_start", &self.warm_start)
            .field("stats", &self.stats)
            .finish_non_exhaustive()
    }
}

impl<R, P> VelocityTracking<R, P>
where
    R: Fn(f64) -> f64,
    P: Fn(f64) -> (Matrix3<f64>, Vector3<f64>),
{
    /// Velocity tracking with the thesis's weights ([`Weights::velocity`]) and factor 1.
    ///
    /// # Errors
    /// [`ControlError::InvalidParameter`] for a discrete design whose `h` is not finite and
    /// positive.
    pub fn new(reference: R, linearisation: P, design: Design) -> Result<Self, ControlError> {
        if let Design::Discrete { h } = design
            && !(h.is_finite() && h > 0.0)
        {
            return Err(ControlError::InvalidParameter {
                name: "h",
                value: h,
                reason: "the sample period must be finite and positive",
            });
        }
        Ok(Self {
            reference,
            linearisation,
            weights: Weights::velocity(),
            design,
            factor: 1.0,
            cached: None,
            warm_start: true,
            history: [None; 3],
            stats: DesignStats::default(),
        })
    }

    /// Replaces the LQ weights.
    #[must_use]
    pub fn with_weights(mut self, weights: Weights<3>) -> Self {
        self.weights = weights;
        self.cached = None;
        self.history = [None; 3];
        self
    }

    /// Turns the warm-started per-sample design on (the default) or off (every sample a
    /// cold [`lqr_static`] / [`dlqr_static`] design, as [`VelocityTracking::gain_at`]).
    #[must_use]
    pub fn with_warm_start(mut self, warm_start: bool) -> Self {
        self.warm_start = warm_start;
        self
    }

    /// Whether the per-sample design is warm-started.
    pub fn warm_start(&self) -> bool {
        self.warm_start
    }

    /// How the designs since construction or the last [`Controller::reset`] were obtained.
    pub fn design_stats(&self) -> DesignStats {
        self.stats
    }

    /// Sets the gain multiplier.
    ///
    /// # Errors
    /// [`ControlError::InvalidParameter`] unless it is finite.
    pub fn with_factor(mut self, factor: f64) -> Result<Self, ControlError> {
        self.factor = check_factor(factor)?;
        Ok(self)
    }

    /// The reference `φ̇_ref(t)`.
    pub fn reference(&self, t: f64) -> f64 {
        (self.reference)(t)
    }

    /// The velocity-mode gain at `φ̇0` (continuous or discrete per the design).
    ///
    /// # Errors
    /// Riccati and discretisation errors.
    pub fn gain_at(&self, w0: f64) -> Result<RowSVector<f64, 3>, ControlError> {
        let (a, b) = (self.linearisation)(w0);
        let design = match self.design {
            Design::Continuous => lqr_static(&a, &b, &self.weights.q, self.weights.r)?,
            Design::Discrete { h } => {
                let (ad, bd) = zoh_static(&a, &b, h)?;
                dlqr_static(&ad, &bd, &self.weights.q, self.weights.r)?
            }
        };
        Ok(design.gain)
    }

    /// The gain used at the last sample, with the `φ̇0` it was designed at.
    pub fn last_gain(&self) -> Option<(f64, RowSVector<f64, 3>)> {
        self.cached
    }

    /// The design of one sample at `φ̇0 = w0`: warm from the previous sample's `S` when
    /// there is one and the warm start is on, cold otherwise; updates the statistics.
    fn sample_design(&mut self, w0: f64) -> Result<LqDesignN<3>, ControlError> {
        let (a, b) = (self.linearisation)(w0);
        let (a, b) = match self.design {
            Design::Continuous => (a, b),
            Design::Discrete { h } => zoh_static(&a, &b, h)?,
        };
        let (q, r) = (&self.weights.q, self.weights.r);
        let design = if let (true, Some(previous)) = (self.warm_start, self.warm_guess(w0)) {
            let options = RiccatiOptions::default();
            let design = match self.design {
                Design::Continuous => lqr_warm_static::<3, 6>(&a, &b, q, r, &previous, &options)?,
                Design::Discrete { .. } => {
                    dlqr_warm_static::<3, 6>(&a, &b, q, r, &previous, &options)?
                }
            };
            if design.solver == Solver::WarmStart {
                self.stats.warm += 1;
                self.stats.warm_steps += design.iterations as u64;
            } else {
                self.stats.fallbacks += 1;
                // The old designs say nothing about the new neighbourhood.
                self.history = [None; 3];
            }
            design
        } else {
            self.stats.cold += 1;
            match self.design {
                Design::Continuous => lqr_static(&a, &b, q, r)?,
                Design::Discrete { .. } => dlqr_static(&a, &b, q, r)?,
            }
        };
        self.history = [Some((w0, design.s)), self.history[0], self.history[1]];
        Ok(design)
    }

    /// The warm start's `S` at `φ̇0 = w0`: `S(φ̇0)` is smooth, so the quadratic (or, with
    /// two designs, linear) Lagrange extrapolation through the last designs, which leaves
    /// one Newton–Kleinman / Hewer step along a smooth reference instead of two. Falls back
    /// to fewer points, down to the previous `S`, when the extrapolation weights are large
    /// (nodes bunched at a turn of the reference, or a jump far beyond them).
    fn warm_guess(&self, w0: f64) -> Option<Matrix3<f64>> {
        let (_, newest) = self.history[0]?;
        for points in [3, 2] {
            let mut nodes = [(0.0, Matrix3::zeros()); 3];
            for (node, past) in nodes.iter_mut().zip(&self.history[..points]) {
                let Some(past) = past else { break };
                *node = *past;
            }
            if self.history[..points].iter().any(Option::is_none) {
                continue;
            }
            let nodes = &nodes[..points];
            let mut guess = Matrix3::zeros();
            let mut weight_sum = 0.0;
            for (i, (wi, s)) in nodes.iter().enumerate() {
                let weight: f64 = nodes
                    .iter()
                    .enumerate()
                    .filter(|&(j, _)| j != i)
                    .map(|(_, (wj, _))| (w0 - wj) / (wi - wj))
                    .product();
                weight_sum += weight.abs();
                guess += s * weight;
            }
            // Uniform steps give the weights (3, −3, 1) and (2, −1).
            if weight_sum <= 8.0 && guess.iter().all(|x| x.is_finite()) {
                return Some(guess);
            }
        }
        Some(newest)
    }
}

impl<R, P> Controller for VelocityTracking<R, P>
where
    R: Fn(f64) -> f64,
    P: Fn(f64) -> (Matrix3<f64>, Vector3<f64>),
{
    type Measurement = Vector3<f64>;

    fn control(&mut self, t: f64, y: &Vector3<f64>) -> Result<f64, ControlError> {
        check_measurement(t, y)?;
        let w_ref = (self.reference)(t);
        if !w_ref.is_finite() {
            return Err(ControlError::InvalidParameter {
                name: "φ̇_ref(t)",
                value: w_ref,
                reason: "the reference must be finite",
            });
        }
        let gain = match self.cached {
            Some((w0, gain)) if w0 == w_ref => gain,
            _ => {
                let gain = self.sample_design(w_ref)?.gain;
                self.cached = Some((w_ref, gain));
                gain
            }
        };
        let x = Vector3::new(y[0], y[1], y[2] - w_ref);
        let v = -self.factor * (gain * x)[(0, 0)];
        if v.is_finite() { Ok(v) } else { Err(ControlError::NonFiniteControl { t }) }
    }

    /// Forgets the cached gain, the warm start's previous `S` and the statistics.
    fn reset(&mut self) {
        self.cached = None;
        self.history = [None; 3];
        self.stats = DesignStats::default();
    }
}

/// The active mode of a [`ModeSwitching`] controller.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Position mode: the arm is held at the angle where the mode was entered.
    Position,
    /// Velocity mode: the arm speed tracks `φ̇_ref(t)`.
    Velocity,
}

/// Velocity tracking that parks the arm in position mode while the reference is held at
/// zero. Measurement `(θ, θ̇, φ, φ̇)`.
///
/// Rule: the controller enters position mode once `|φ̇_ref(t)| ≤ threshold` has held for
/// `hold_time` seconds (measured between samples), taking the arm angle of that sample as
/// the position reference `φ_ref`; it returns to velocity mode at the first sample with
/// `|φ̇_ref(t)| > threshold`. A reference that only passes through zero (the SPEC §5
/// sine) never triggers position mode when `hold_time` exceeds a sample period.
pub struct ModeSwitching<R, P> {
    velocity: VelocityTracking<R, P>,
    position: StateFeedback<4>,
    threshold: f64,
    hold_time: f64,
    quiet_since: Option<f64>,
    mode: Mode,
}

impl<R, P> core::fmt::Debug for ModeSwitching<R, P> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("ModeSwitching")
            .field("velocity", &self.velocity)
            .field("position", &self.position)
            .field("threshold", &self.threshold)
            .field("hold_time", &self.hold_time)
            .field("mode", &self.mode)
            .finish_non_exhaustive()
    }
}

impl<R, P> ModeSwitching<R, P>
where
    R: Fn(f64) -> f64,
    P: Fn(f64) -> (Matrix3<f64>, Vector3<f64>),
{
    /// Combines a velocity-tracking controller with a position-mode state feedback
    /// (whose reference is overwritten when position mode is entered).
    ///
    /// # Errors
    /// [`ControlError::InvalidParameter`] unless `threshold ≥ 0` and `hold_time ≥ 0` are
    /// finite.
    pub fn new(
        velocity: VelocityTracking<R, P>,
        position: StateFeedback<4>,
        threshold: f64,
        hold_time: f64,
    ) -> Result<Self, ControlError> {
        for (name, value) in [("threshold", threshold), ("hold_time", hold_time)] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(ControlError::InvalidParameter {
                    name,
                    value,
                    reason: "must be finite and non-negative",
                });
            }
        }
        Ok(Self {
            velocity,
            position,
            threshold,
            hold_time,
            quiet_since: None,
            mode: Mode::Velocity,
        })
    }

    /// The mode used at the last sample.
    pub fn mode(&self) -> Mode {
        self.mode
    }
}

impl<R, P> Controller for ModeSwitching<R, P>
where
    R: Fn(f64) -> f64,
    P: Fn(f64) -> (Matrix3<f64>, Vector3<f64>),
{
    type Measurement = Vector4<f64>;

    fn control(&mut self, t: f64, y: &Vector4<f64>) -> Result<f64, ControlError> {
        check_measurement(t, y)?;
        let w_ref = self.velocity.reference(t);
        if w_ref.abs() <= self.threshold {
            let since = *self.quiet_since.get_or_insert(t);
            if self.mode == Mode::Velocity && t - since >= self.hold_time {
                self.mode = Mode::Position;
                self.position.set_reference_unchecked(Vector4::new(0.0, 0.0, y[2], 0.0));
            }
        } else {
            self.quiet_since = None;
            self.mode = Mode::Velocity;
        }
        match self.mode {
            Mode::Position => self.position.control(t, y),
            Mode::Velocity => self.velocity.control(t, &Vector3::new(y[0], y[1], y[3])),
        }
    }

    fn reset(&mut self) {
        self.velocity.reset();
        self.position.reset();
        self.quiet_since = None;
        self.mode = Mode::Velocity;
    }
}
