//! The correction term `K` of the model-based observers (thesis §3.1–3.2).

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
    pub(crate) fn check(self, observer: &'static str) -> Result<Self> {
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

    /// The correction `K`; `factor` is `1 − σ1|v|/g` (1 for Dahl).
    #[inline]
    pub(crate) fn correction(self, input: &ObserverInput, sigma0: f64, factor: f64) -> f64 {
        match self {
            Gain::None => 0.0,
            Gain::PassiveOutput { rho } => -(sigma0 / rho) * factor * input.passive_output,
            Gain::Control { k } => k * factor * input.control,
        }
    }
}
