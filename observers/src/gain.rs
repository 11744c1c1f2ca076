//! The correction term `K` of the model-based observers (thesis §3.1–3.2).

use friction_models::BristleModel;

use crate::error::{Result, positive};
use crate::traits::ObserverInput;

/// The choice of the correction term `K` in `dẑ/dt = v − σ0|v|ẑ/g(v) + K`.
///
/// With the observer error `e = z − ẑ` and the friction-free closed loop passive from the
/// input disturbance `w` to `y` with storage `V`, the composite storage
/// `W = V + (ρ/2) e²` decreases along the closed loop for both gains below (derivation in
/// [`crate::lq`]). For the LuGre observer both carry the factor `1 − σ1(v)|v|/g(v)`, which
/// is 1 for Dahl (`σ1 = 0`).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub enum Gain {
    /// `K = 0`: the observer is a copy of the model. With exact parameters its error obeys
    /// `ė = −(σ0|v|/g(v)) e` (SPEC §3.3): it decays only while the contact slides.
    None,
    /// Theorem 3.1, output injection of the passive output `y`:
    /// `K = −(σ0/ρ)(1 − σ1(v)|v|/g(v)) y` (Dahl: `K = −(σ0/ρ) y`).
    ///
    /// `ρ > 0` is the weight of the observer-error energy `(ρ/2) e²` in the composite
    /// storage function, in the storage's units per rad² (for an LQ design `V = xᵀSx`, the
    /// units of the LQ cost). Small `ρ` means aggressive correction.
    PassiveOutput {
        /// The storage weight `ρ > 0`.
        rho: f64,
    },
    /// Theorem 3.2, injection of the state-feedback output `u` (= [`ObserverInput::control`]):
    /// `K = k (1 − σ1(v)|v|/g(v)) u` (Dahl: `K = k u`), `k = 2 Q2 σ0 / ρ > 0`.
    ///
    /// `k` converts torque into bristle velocity, so it is in rad/(s·N·m); `σ0 k` (1/s) is
    /// the rate at which the estimate integrates the feedback while the contact sticks,
    /// the counterpart of `Ki` in the PI compensator `1 + Ki/s` ([`crate::lq`]).
    Control {
        /// The gain `k > 0`, rad/(s·N·m).
        k: f64,
    },
}

impl Gain {
    /// Validates the gain (`ρ > 0`, `k > 0`, finite); `observer` names the observer in the
    /// error.
    ///
    /// # Errors
    /// [`crate::ObserverError::InvalidParameter`] for a non-positive or non-finite `ρ` or `k`.
    pub fn check(self, observer: &'static str) -> Result<Self> {
        match self {
            Gain::None => {}
            Gain::PassiveOutput { rho } => {
                positive(observer, "rho", rho)?;
            }
            Gain::Control { k } => {
                positive(observer, "k", k)?;
            }
        }
        Ok(self)
    }

    /// [`Gain::check`], and the bound of the update's finiteness for a model of stiffness
    /// `sigma0`. Theorems 3.1/3.2 ask only `ρ > 0`, `k > 0`; but the correction integrates
    /// at the rate `σ0 k` (1/s) or scales the passive output by `σ0/ρ`, and beyond
    /// [`friction_models::MAX_MAGNITUDE`] (1e100) one ordinary input makes the update ∞
    /// (issue 26: a Dahl observer gain `k = 1e300` was accepted). So `k`, `ρ` and those
    /// products must lie within `[1e-100, 1e100]`, the range of the friction models' own
    /// parameters.
    ///
    /// # Errors
    /// [`crate::ObserverError::InvalidParameter`] naming `k` or `rho`.
    pub fn check_for(self, observer: &'static str, sigma0: f64) -> Result<Self> {
        use friction_models::{MAX_MAGNITUDE, MIN_MAGNITUDE};
        let gain = self.check(observer)?;
        let (name, value, rate) = match gain {
            Gain::None => return Ok(gain),
            Gain::PassiveOutput { rho } => ("rho", rho, sigma0 / rho),
            Gain::Control { k } => ("k", k, sigma0 * k),
        };
        let range = MIN_MAGNITUDE..=MAX_MAGNITUDE;
        if !(range.contains(&value) && range.contains(&rate)) {
            return Err(crate::ObserverError::InvalidParameter {
                observer,
                name,
                value,
                reason: "the gain and its rate (σ0·k, σ0/ρ) must lie within 1e-100 … 1e100,                          beyond which one ordinary input makes the observer's update overflow",
            });
        }
        Ok(gain)
    }

    /// The gain correction factor of Theorems 3.1/3.2 for a bristle model at velocity `v`
    /// with level `level = g(v)`: `1 − σ1(v)|v|/g(v)` (exactly 1 for Dahl, `σ1 = 0`).
    ///
    /// The thesis prints `1 + σ1|v|/g`, which is not dimensionless; the derivation in
    /// [`crate::lq`] gives this one.
    #[inline]
    pub fn factor<M: BristleModel + ?Sized>(model: &M, velocity: f64, level: f64) -> f64 {
        let sigma1 = model.micro_damping(velocity);
        if sigma1 == 0.0 { 1.0 } else { 1.0 - sigma1 * (velocity.abs() / level) }
    }

    /// The correction `K` of Theorem 3.1 (`−(σ0/ρ) factor · y`) or 3.2
    /// (`k · factor · u`), or 0; `factor` is [`Gain::factor`] (`1 − σ1|v|/g`, 1 for Dahl).
    ///
    /// ```
    /// use observers::{Gain, ObserverInput};
    ///
    /// let input = ObserverInput { control: 0.02, passive_output: -0.5, ..ObserverInput::default() };
    /// assert_eq!(Gain::Control { k: 15.0 }.correction(&input, 2.0, 1.0), 15.0 * 0.02);
    /// assert_eq!(Gain::PassiveOutput { rho: 4.0 }.correction(&input, 2.0, 1.0), 0.25);
    /// assert_eq!(Gain::None.correction(&input, 2.0, 1.0), 0.0);
    /// ```
    #[inline]
    pub fn correction(self, input: &ObserverInput, sigma0: f64, factor: f64) -> f64 {
        match self {
            Gain::None => 0.0,
            Gain::PassiveOutput { rho } => -(sigma0 / rho) * factor * input.passive_output,
            Gain::Control { k } => k * factor * input.control,
        }
    }

    /// The correction `K` for a bristle model at `input.velocity`: [`Gain::correction`] with
    /// `σ0` and [`Gain::factor`] of `model`.
    #[inline]
    pub fn correction_for<M: BristleModel + ?Sized>(self, model: &M, input: &ObserverInput) -> f64 {
        let v = input.velocity;
        let factor =
            if matches!(self, Gain::None) { 1.0 } else { Gain::factor(model, v, model.level(v)) };
        self.correction(input, model.stiffness(), factor)
    }
}
