//! The model-based friction observer, generic over a bristle (LuGre-family) model
//! (thesis §3, SPEC §3.3).
//!
//! [`crate::DahlObserver`] and [`crate::LuGreObserver`] are its instances for
//! [`friction_models::Dahl`] and [`friction_models::LuGre`]; any
//! [`friction_models::BristleModel`] (e.g. [`friction_models::AsymmetricLuGre`], or a
//! user's model) gets the same observer with the gains of Theorems 3.1 and 3.2.

use friction_models::BristleModel;
use friction_models::bristle::advance_exact_with_correction;

use crate::error::{ObserverError, Result};
use crate::gain::Gain;
use crate::traits::{FrictionObserver, ObserverInput};

/// The observer `dẑ/dt = v − σ0|v| ẑ/g(v) + K`, `F̂ = σ0 ẑ + σ1(v) dẑ/dt + f_v(v)` for a
/// bristle model `M` (thesis eq. 10–13 in the notation of SPEC §2).
///
/// `dẑ/dt` in `F̂` includes `K`, as in the thesis (for Dahl, `σ1 = 0`, it does not enter).
/// Reads [`ObserverInput::velocity`] and, depending on the [`Gain`], `passive_output` or
/// `control`. The update is the exact solution over the sample with `v`, `g(v)` and `K`
/// held ([`advance_exact_with_correction`]), stable for any `h` and `σ0`.
///
/// ```
/// use observers::friction_models::{AsymmetricLuGreParams, MicroDamping, StribeckParams};
/// use observers::{BristleObserver, FrictionObserver, Gain, ObserverInput};
///
/// let side = |fc: f64, fs: f64| StribeckParams {
///     coulomb: fc,
///     stiction: fs,
///     stribeck_velocity: 0.1,
///     exponent: 2.0,
///     viscous: 0.04,
/// };
/// let model = AsymmetricLuGreParams {
///     sigma0: 30.0,
///     sigma1: 0.05,
///     micro_damping: MicroDamping::Constant,
///     positive: side(0.1, 0.15),
///     negative: side(0.12, 0.18),
/// }
/// .check()?;
/// let mut observer = BristleObserver::new(model, Gain::Control { k: 10.0 })?;
/// let input = ObserverInput { velocity: -0.5, ..ObserverInput::default() };
/// for _ in 0..2000 {
///     observer.update(&input, 1e-3)?;
/// }
/// // Settled on the negative direction's sliding friction −(g⁻(v) ) + σ2⁻ v.
/// let expected = -(0.12 + 0.06 * (-25.0_f64).exp()) + 0.04 * -0.5;
/// assert!((observer.estimate(&input) - expected).abs() < 1e-9);
/// # Ok::<(), observers::ObserverError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BristleObserver<M> {
    model: M,
    gain: Gain,
    z: f64,
    name: &'static str,
}

impl<M: BristleModel> BristleObserver<M> {
    /// An observer of `model` (a checked friction model) with the correction `gain`,
    /// started at `ẑ = 0`.
    ///
    /// # Errors
    /// [`ObserverError::InvalidParameter`] for a bad gain.
    pub fn new(model: M, gain: Gain) -> Result<Self> {
        Self::named(model, gain, "BristleObserver")
    }

    /// [`BristleObserver::new`] with the observer's name for error messages.
    pub(crate) fn named(model: M, gain: Gain, name: &'static str) -> Result<Self> {
        let gain = gain.check_for(name, model.stiffness())?;
        Ok(Self { model, gain, z: 0.0, name })
    }

    /// The friction model the observer copies.
    pub fn model(&self) -> &M {
        &self.model
    }

    /// The correction term.
    pub fn gain(&self) -> Gain {
        self.gain
    }

    /// Sets the bristle estimate `ẑ` (e.g. to start from a known deflection).
    ///
    /// # Errors
    /// [`ObserverError::NonFiniteState`] for a non-finite `z`; the state is left unchanged.
    pub fn set_state(&mut self, z: f64) -> Result<()> {
        if !z.is_finite() {
            return Err(ObserverError::NonFiniteState { observer: self.name, value: z });
        }
        self.z = z;
        Ok(())
    }

    /// The correction term `K` for this input ([`Gain::correction_for`]).
    #[inline]
    pub fn correction(&self, input: &ObserverInput) -> f64 {
        self.gain.correction_for(&self.model, input)
    }
}

impl<M: BristleModel> FrictionObserver for BristleObserver<M> {
    #[inline]
    fn estimate(&self, input: &ObserverInput) -> f64 {
        let v = input.velocity;
        let sigma0 = self.model.stiffness();
        let sigma1 = self.model.micro_damping(v);
        if sigma1 == 0.0 {
            // Dahl (and LuGre without micro-damping): `dẑ/dt` does not enter the force.
            return sigma0 * self.z + self.model.viscous_force(v);
        }
        let speed_over_g = v.abs() / self.model.level(v);
        let k = self.gain.correction(input, sigma0, 1.0 - sigma1 * speed_over_g);
        let zdot = v - sigma0 * speed_over_g * self.z + k;
        sigma0 * self.z + sigma1 * zdot + self.model.viscous_force(v)
    }

    /// # Errors
    /// As [`FrictionObserver::update`], and [`ObserverError::NonFiniteState`] when finite
    /// but huge inputs overflow the new state (the state is left unchanged).
    #[inline]
    fn update(&mut self, input: &ObserverInput, h: f64) -> Result<()> {
        input.check(h)?;
        let v = input.velocity;
        let sigma0 = self.model.stiffness();
        let g = self.model.level(v);
        let k = self.gain.correction(input, sigma0, Gain::factor(&self.model, v, g));
        let next = advance_exact_with_correction(v, self.z, h, sigma0, g, k);
        if !next.is_finite() {
            return Err(ObserverError::NonFiniteState { observer: self.name, value: next });
        }
        self.z = next;
        Ok(())
    }

    fn reset(&mut self) {
        self.z = 0.0;
    }

    fn state(&self) -> f64 {
        self.z
    }
}
