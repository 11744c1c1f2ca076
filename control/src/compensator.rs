//! Friction compensators (SPEC §3.2) and their building blocks.
//!
//! A compensator maps the state-feedback output `v` to the applied torque `u`. Parameters
//! are validated at construction; a non-finite input propagates to the output (the
//! simulation loop that applies `u` stops on a non-finite torque and reports it).

use crate::error::ControlError;

/// What a compensator sees at sample `k` besides `v_k`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CompensatorInput {
    /// Sample time `t_k`.
    pub t: f64,
    /// Sample period `h`.
    pub h: f64,
    /// Measured arm speed `φ̇_k`.
    pub velocity: f64,
    /// Friction estimate `F̂_k` (SPEC §4.1 or an observer, §3.3).
    pub friction_estimate: f64,
}

/// `u = v + (compensation)`.
///
/// Implement [`Compensator::compensate`] and [`Compensator::reset`]; the checked
/// [`Compensator::try_compensate`] comes for free.
///
/// ```
/// use control::compensator::{Compensator, CompensatorInput};
///
/// /// A constant torque offset on the command, e.g. a known load.
/// struct Offset(f64);
///
/// impl Compensator for Offset {
///     fn compensate(&mut self, v: f64, _input: &CompensatorInput) -> f64 {
///         v + self.0
///     }
///     fn reset(&mut self) {}
/// }
///
/// let mut c = Offset(0.05);
/// let input = CompensatorInput { h: 1e-3, ..CompensatorInput::default() };
/// assert_eq!(c.compensate(0.1, &input), 0.1 + 0.05);
/// assert!(c.try_compensate(0.1, &CompensatorInput { h: -1.0, ..input }).is_err());
/// ```
pub trait Compensator {
    /// The applied torque `u_k` for the state-feedback output `v_k`.
    fn compensate(&mut self, v: f64, input: &CompensatorInput) -> f64;

    /// [`Compensator::compensate`] with its inputs and output checked.
    ///
    /// # Errors
    /// [`ControlError::InvalidSamplePeriod`] for a negative or non-finite `input.h`,
    /// [`ControlError::NonFiniteSignal`] for a non-finite `v`, `input.t`, `input.velocity`
    /// or `input.friction_estimate` (the compensator is not called), or for a non-finite
    /// torque.
    fn try_compensate(&mut self, v: f64, input: &CompensatorInput) -> Result<f64, ControlError> {
        if !(input.h.is_finite() && input.h >= 0.0) {
            return Err(ControlError::InvalidSamplePeriod { value: input.h });
        }
        for (name, value) in [
            ("v", v),
            ("t", input.t),
            ("velocity", input.velocity),
            ("friction_estimate", input.friction_estimate),
        ] {
            if !value.is_finite() {
                return Err(ControlError::NonFiniteSignal { name, value });
            }
        }
        let u = self.compensate(v, input);
        if u.is_finite() {
            Ok(u)
        } else {
            Err(ControlError::NonFiniteSignal { name: "u", value: u })
        }
    }
    /// Forgets all internal state.
    fn reset(&mut self);
}

fn positive(name: &'static str, value: f64) -> Result<f64, ControlError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(ControlError::InvalidParameter { name, value, reason: "must be finite and positive" })
    }
}

fn non_negative(name: &'static str, value: f64) -> Result<f64, ControlError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(ControlError::InvalidParameter {
            name,
            value,
            reason: "must be finite and non-negative",
        })
    }
}

/// First-order low pass `1/(τs + 1)`, discretised exactly for an input held over each
/// sample: `y_k = a y_{k−1} + (1 − a) x_k`, `a = e^{−h/τ}`.
///
/// The input `x_k` is taken to be the value over the interval that ends at `t_k` (a friction
/// estimate from a backward difference describes exactly that interval), so the output
/// responds in the same sample; a unit step from rest gives `y_k = 1 − e^{−kh/τ}`,
/// `k = 1, 2, …`.
#[derive(Debug, Clone, PartialEq)]
pub struct LowPass {
    time_constant: f64,
    state: f64,
    pole: Option<(f64, f64)>,
}

impl LowPass {
    /// A low pass with time constant `τ > 0`, at rest.
    ///
    /// # Errors
    /// [`ControlError::InvalidParameter`] unless `τ` is finite and positive.
    pub fn new(time_constant: f64) -> Result<Self, ControlError> {
        Ok(Self {
            time_constant: positive("time_constant", time_constant)?,
            state: 0.0,
            pole: None,
        })
    }

    /// The time constant `τ`.
    pub fn time_constant(&self) -> f64 {
        self.time_constant
    }

    /// The current output.
    pub fn output(&self) -> f64 {
        self.state
    }

    /// Advances one sample of period `h ≥ 0` with input `x` and returns the new output.
    ///
    /// # Errors
    /// [`ControlError::InvalidSamplePeriod`] for a negative or non-finite `h` (a negative `h`
    /// would make the filter unstable, `e^{−h/τ} > 1`), [`ControlError::NonFiniteSignal`] for a
    /// non-finite `x`. The state is left unchanged.
    pub fn update(&mut self, x: f64, h: f64) -> Result<f64, ControlError> {
        if !(h.is_finite() && h >= 0.0) {
            return Err(ControlError::InvalidSamplePeriod { value: h });
        }
        if !x.is_finite() {
            return Err(ControlError::NonFiniteSignal { name: "x", value: x });
        }
        // e^{−h/τ} is cached: the period is constant in every scenario.
        let a = match self.pole {
            Some((h0, a)) if h0 == h => a,
            _ => {
                let a = (-h / self.time_constant).exp();
                self.pole = Some((h, a));
                a
            }
        };
        self.state = a * self.state + (1.0 - a) * x;
        Ok(self.state)
    }

    /// Back to rest.
    pub fn reset(&mut self) {
        self.state = 0.0;
    }
}

/// Saturation to `[lower, upper]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Saturation {
    lower: f64,
    upper: f64,
}

impl Saturation {
    /// Symmetric saturation `[−limit, limit]`.
    ///
    /// # Errors
    /// [`ControlError::InvalidParameter`] unless `limit ≥ 0` (may be `+∞`).
    pub fn symmetric(limit: f64) -> Result<Self, ControlError> {
        Self::new(-limit, limit)
    }

    /// Saturation to `[lower, upper]`.
    ///
    /// # Errors
    /// [`ControlError::InvalidParameter`] if a bound is NaN or `lower > upper`.
    pub fn new(lower: f64, upper: f64) -> Result<Self, ControlError> {
        if lower.is_nan() || upper.is_nan() || lower > upper {
            return Err(ControlError::InvalidParameter {
                name: "lower",
                value: lower,
                reason: "saturation bounds must satisfy lower ≤ upper",
            });
        }
        Ok(Self { lower, upper })
    }

    /// `x` clamped to the bounds (NaN stays NaN).
    pub fn apply(&self, x: f64) -> f64 {
        x.clamp(self.lower, self.upper)
    }
}

/// The velocity gate of SPEC §3.2: a signal is zeroed while `|φ̇| < width`.
///
/// This is a gate on a second signal (the measured speed), not the classical dead-zone
/// nonlinearity that shifts its input by the width.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeadZone {
    width: f64,
}

impl DeadZone {
    /// A gate of half-width `width ≥ 0`.
    ///
    /// # Errors
    /// [`ControlError::InvalidParameter`] unless `width` is finite and non-negative.
    pub fn new(width: f64) -> Result<Self, ControlError> {
        Ok(Self { width: non_negative("width", width)? })
    }

    /// The thesis's gate, `|φ̇| < 0.01 rad/s`.
    pub fn thesis() -> Self {
        Self { width: 0.01 }
    }

    /// Whether `velocity` lies inside the dead zone.
    pub fn is_inside(&self, velocity: f64) -> bool {
        velocity.abs() < self.width
    }

    /// `signal` when `|velocity| ≥ width`, else 0.
    pub fn gate(&self, signal: f64, velocity: f64) -> f64 {
        if self.is_inside(velocity) { 0.0 } else { signal }
    }
}

/// `u = v`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct NoCompensation;

impl Compensator for NoCompensation {
    fn compensate(&mut self, v: f64, _input: &CompensatorInput) -> f64 {
        v
    }

    fn reset(&mut self) {}
}

/// Parameters of [`Pi`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct PiParams {
    /// Integral gain `Ki ≥ 0` of `G(s) = 1 + Ki/s`.
    pub ki: f64,
    /// Ramp-in time: `Ki(t) = Ki·min(1, t/ramp_time)`; 0 applies `Ki` from the start.
    pub ramp_time: f64,
    /// Anti-windup: the integral is clamped so that `|Ki·I| ≤ integral_limit`
    /// (`+∞` disables the clamp).
    pub integral_limit: f64,
}

impl PiParams {
    /// The scenario PI: gain `ki`, no ramp, no clamp.
    pub fn plain(ki: f64) -> Self {
        Self { ki, ramp_time: 0.0, integral_limit: f64::INFINITY }
    }

    /// Validates the parameters.
    ///
    /// # Errors
    /// [`ControlError::InvalidParameter`] unless `ki` and `ramp_time` are finite and
    /// non-negative and `integral_limit` is positive (possibly `+∞`).
    pub fn check(self) -> Result<Pi, ControlError> {
        non_negative("ki", self.ki)?;
        non_negative("ramp_time", self.ramp_time)?;
        if self.integral_limit.is_nan() || self.integral_limit <= 0.0 {
            return Err(ControlError::InvalidParameter {
                name: "integral_limit",
                value: self.integral_limit,
                reason: "must be positive (or +∞)",
            });
        }
        Ok(Pi { params: self, integral: 0.0 })
    }
}

/// PI compensation (SPEC §3.2, thesis §3.3): `u_k = v_k + Ki(t_k) I_k`,
/// `I_{k+1} = I_k + h v_k`, `I_0 = 0`.
#[derive(Debug, Clone, PartialEq)]
pub struct Pi {
    params: PiParams,
    integral: f64,
}

impl Pi {
    /// The integral state `I_k`.
    pub fn integral(&self) -> f64 {
        self.integral
    }

    /// The parameters.
    pub fn params(&self) -> &PiParams {
        &self.params
    }

    fn gain_at(&self, t: f64) -> f64 {
        let p = &self.params;
        if p.ramp_time > 0.0 { p.ki * (t / p.ramp_time).clamp(0.0, 1.0) } else { p.ki }
    }
}

impl Compensator for Pi {
    fn compensate(&mut self, v: f64, input: &CompensatorInput) -> f64 {
        let u = v + self.gain_at(input.t) * self.integral;
        let next = self.integral + input.h * v;
        let p = &self.params;
        self.integral = if p.ki > 0.0 && p.integral_limit.is_finite() {
            let bound = p.integral_limit / p.ki;
            next.clamp(-bound, bound)
        } else {
            next
        };
        u
    }

    fn reset(&mut self) {
        self.integral = 0.0;
    }
}

/// Static-map compensation (SPEC §3.2): `u = v + F̂(φ̇)`, with `F̂ = 0` inside the dead zone.
///
/// `M` is any friction map `Fn(f64) -> f64` of the arm speed, e.g. the identified
/// `fc sgn(φ̇) + fv φ̇` (or a per-direction map).
#[derive(Clone)]
pub struct StaticMapCompensation<M> {
    map: M,
    dead_zone: DeadZone,
}

impl<M> core::fmt::Debug for StaticMapCompensation<M> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("StaticMapCompensation")
            .field("dead_zone", &self.dead_zone)
            .finish_non_exhaustive()
    }
}

impl<M: Fn(f64) -> f64> StaticMapCompensation<M> {
    /// Compensation with the friction map `map` and the velocity gate `dead_zone`.
    pub fn new(map: M, dead_zone: DeadZone) -> Self {
        Self { map, dead_zone }
    }
}

impl<M: Fn(f64) -> f64> Compensator for StaticMapCompensation<M> {
    fn compensate(&mut self, v: f64, input: &CompensatorInput) -> f64 {
        if self.dead_zone.is_inside(input.velocity) { v } else { v + (self.map)(input.velocity) }
    }

    fn reset(&mut self) {}
}

/// Observer compensation (SPEC §3.2): `u = v + F̂` with `F̂` from a friction observer,
/// passed in [`CompensatorInput::friction_estimate`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ObserverCompensation;

impl Compensator for ObserverCompensation {
    fn compensate(&mut self, v: f64, input: &CompensatorInput) -> f64 {
        v + input.friction_estimate
    }

    fn reset(&mut self) {}
}

impl<C: Compensator + ?Sized> Compensator for Box<C> {
    fn compensate(&mut self, v: f64, input: &CompensatorInput) -> f64 {
        (**self).compensate(v, input)
    }

    fn reset(&mut self) {
        (**self).reset();
    }
}
