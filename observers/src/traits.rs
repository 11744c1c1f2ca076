//! The observer interface and its sample timing.

use crate::error::{ObserverError, Result};

/// What an observer sees at the sampling instant `t_k`.
///
/// Not every observer reads every field; each observer's docs say which it uses. Unused fields
/// may be left at 0 ([`Default`]).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ObserverInput {
    /// The relative velocity of the friction contact `φ̇_k` (rad/s, the arm speed).
    pub velocity: f64,
    /// The state-feedback output `v_k = −L x_k` (N·m): the control law designed without
    /// friction, *before* compensation. This is the `u` of Theorem 3.2 (see [`crate::lq`]).
    pub control: f64,
    /// The passive output `y_k` of the friction-free closed loop (Theorem 3.1). For an LQ
    /// design `y = 2 Bᵀ S x = −2 R v` ([`crate::lq::passive_output`]).
    pub passive_output: f64,
    /// The torque actually commanded over `[t_k, t_{k+1})` (N·m): `v_k + F̂_k` when the
    /// estimate is fed back, `v_k` when it is not. Only model-free observers
    /// ([`crate::DisturbanceObserver`]) read it, and only in [`FrictionObserver::update`].
    pub applied: f64,
}

impl ObserverInput {
    /// A valid sample period and finite fields, else the matching error.
    pub(crate) fn check(&self, h: f64) -> Result<()> {
        if !(h.is_finite() && h >= 0.0) {
            return Err(ObserverError::InvalidSamplePeriod { value: h });
        }
        for (name, value) in [
            ("velocity", self.velocity),
            ("control", self.control),
            ("passive_output", self.passive_output),
            ("applied", self.applied),
        ] {
            if !value.is_finite() {
                return Err(ObserverError::NonFiniteInput { name, value });
            }
        }
        Ok(())
    }
}

/// A friction observer running in a sampled control loop.
///
/// # Sample timing
///
/// At `t_k` the loop measures the velocity and computes the state feedback `v_k` (and, for
/// Theorem 3.1, `y_k`), then
///
/// 1. `F̂_k = observer.estimate(&input_k)` — the friction estimate *now*, from the state at
///    `t_k`; the loop applies `u_k = v_k + F̂_k` over the sample (zero-order hold);
/// 2. `observer.update(&input_k, h)` advances the internal state over `[t_k, t_k + h)` with
///    `φ̇_k` and the correction term held, i.e. the observer sees the same piecewise-constant
///    signals as a zero-order-hold controller. The dynamic-model observers use the exact
///    solution of the bristle equation for held inputs, so the update is stable for any `h`
///    and any stiffness `σ0`.
///
/// The trait is object safe: a scenario may hold a `Box<dyn FrictionObserver>`.
///
/// # Implementing it
///
/// ```
/// use observers::{FrictionObserver, ObserverError, ObserverInput};
///
/// /// A static-map "observer": `F̂ = fc sgn(v) + fv v`, low-pass filtered with time constant τ.
/// struct FilteredMap {
///     coulomb: f64,
///     viscous: f64,
///     tau: f64,
///     state: f64,
/// }
///
/// impl FrictionObserver for FilteredMap {
///     fn estimate(&self, _input: &ObserverInput) -> f64 {
///         self.state
///     }
///     fn update(&mut self, input: &ObserverInput, h: f64) -> Result<(), ObserverError> {
///         if !(h.is_finite() && h >= 0.0) {
///             return Err(ObserverError::InvalidSamplePeriod { value: h });
///         }
///         let v = input.velocity;
///         if !v.is_finite() {
///             return Err(ObserverError::NonFiniteInput { name: "velocity", value: v });
///         }
///         let target = if v == 0.0 { 0.0 } else { self.coulomb * v.signum() } + self.viscous * v;
///         self.state = target + (self.state - target) * (-h / self.tau).exp();
///         Ok(())
///     }
///     fn reset(&mut self) {
///         self.state = 0.0;
///     }
///     fn state(&self) -> f64 {
///         self.state
///     }
/// }
///
/// // Used like the crate's observers, also behind `dyn`.
/// let mut obs: Box<dyn FrictionObserver> =
///     Box::new(FilteredMap { coulomb: 0.1, viscous: 0.04, tau: 0.01, state: 0.0 });
/// let input = ObserverInput { velocity: 0.5, ..ObserverInput::default() };
/// for _ in 0..200 {
///     let _f_hat = obs.estimate(&input); // u_k = v_k + F̂_k
///     obs.update(&input, 1e-3)?;
/// }
/// assert!((obs.estimate(&input) - 0.12).abs() < 1e-9);
/// # Ok::<(), ObserverError>(())
/// ```
pub trait FrictionObserver {
    /// The friction estimate `F̂_k` at the sampling instant, from the current state.
    ///
    /// Finite inputs give a finite estimate; a non-finite input propagates.
    fn estimate(&self, input: &ObserverInput) -> f64;

    /// Advances the state over one sample of length `h ≥ 0` with `input` held.
    ///
    /// # Errors
    /// [`ObserverError::InvalidSamplePeriod`] for a negative or non-finite `h`,
    /// [`ObserverError::NonFiniteInput`] for a non-finite input. The state is left unchanged.
    fn update(&mut self, input: &ObserverInput, h: f64) -> Result<()>;

    /// Returns the observer to its initial state (`ẑ(0) = 0`, thesis eq. 10).
    fn reset(&mut self);

    /// The observer's main internal state: the bristle-deflection estimate `ẑ` for the model
    /// based observers, the disturbance estimate for [`crate::DisturbanceObserver`].
    fn state(&self) -> f64;
}

impl<T: FrictionObserver + ?Sized> FrictionObserver for Box<T> {
    fn estimate(&self, input: &ObserverInput) -> f64 {
        (**self).estimate(input)
    }
    fn update(&mut self, input: &ObserverInput, h: f64) -> Result<()> {
        (**self).update(input, h)
    }
    fn reset(&mut self) {
        (**self).reset();
    }
    fn state(&self) -> f64 {
        (**self).state()
    }
}

impl<T: FrictionObserver + ?Sized> FrictionObserver for &mut T {
    fn estimate(&self, input: &ObserverInput) -> f64 {
        (**self).estimate(input)
    }
    fn update(&mut self, input: &ObserverInput, h: f64) -> Result<()> {
        (**self).update(input, h)
    }
    fn reset(&mut self) {
        (**self).reset();
    }
    fn state(&self) -> f64 {
        (**self).state()
    }
}
