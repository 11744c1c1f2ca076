//! A disturbance observer (extended-state observer) for the lumped friction torque, beyond
//! the thesis, for comparison with the model-based observers.
//!
//! Plant model: a single inertia, `J ω̇ = u − d`, with `ω` the measured joint speed, `u` the
//! applied torque and `d` the lumped torque the model does not explain — friction, and for
//! the Furuta arm also the pendulum's reaction (`γ cos θ θ̈ − γ sin θ θ̇² + ...`, SPEC §1.3),
//! which is small near the upright equilibrium. Take `J` = the arm inertia `Ja` (or the
//! effective inertia seen by the motor). No friction model is needed: the observer is the
//! model-free baseline.
//!
//! Observer (extended state `(ω̂, d̂)`, `d` modelled as constant):
//!
//! ```text
//! dω̂/dt = (u − d̂)/J + l1 (ω − ω̂)
//! dd̂/dt = −l2 (ω − ω̂)
//! ```
//!
//! Its error `(ω − ω̂, d − d̂)` has the matrix `[[−l1, −1/J], [l2, 0]]`, characteristic
//! polynomial `s² + l1 s + l2/J`; the bandwidth parametrisation `l1 = 2ω0`, `l2 = J ω0²`
//! puts both poles at `−ω0`. A constant disturbance is then recovered as
//! `d̂(t) = d (1 − e^{−ω0 t}(1 + ω0 t))`.
//!
//! Discretisation: with `ω` and `u` held over the sample, the observer is linear and time
//! invariant, so the update is its exact zero-order-hold solution. Because the pole is
//! double, `N = A + ω0 I` is nilpotent (`N² = 0`) and `e^{Ah} = e^{−ω0h}(I + N h)` in
//! closed form — stable for every `h` and `ω0`.

use nalgebra::{Matrix2, Vector2};

use crate::error::{Result, positive};
use crate::traits::{FrictionObserver, ObserverInput};

/// Unchecked parameters of a [`DisturbanceObserver`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct DisturbanceObserverParams {
    /// The inertia `J` of the model `J ω̇ = u − d` (kg·m²), > 0.
    pub inertia: f64,
    /// The observer bandwidth `ω0` (rad/s), > 0: both error poles at `−ω0`.
    pub bandwidth: f64,
}

impl DisturbanceObserverParams {
    /// Validates the parameters.
    ///
    /// # Errors
    /// [`crate::ObserverError::InvalidParameter`] naming the first bad field.
    pub fn check(self) -> Result<DisturbanceObserver> {
        positive("DisturbanceObserver", "inertia", self.inertia)?;
        positive("DisturbanceObserver", "bandwidth", self.bandwidth)?;
        Ok(DisturbanceObserver { p: self, state: Vector2::zeros() })
    }
}

/// The extended-state disturbance observer of the module docs.
///
/// Reads [`ObserverInput::velocity`] and [`ObserverInput::applied`]; its estimate is `d̂`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DisturbanceObserver {
    p: DisturbanceObserverParams,
    /// `(ω̂, d̂)`.
    state: Vector2<f64>,
}

impl DisturbanceObserver {
    /// The validated parameters.
    pub fn params(&self) -> &DisturbanceObserverParams {
        &self.p
    }

    /// The velocity estimate `ω̂`.
    pub fn velocity_estimate(&self) -> f64 {
        self.state.x
    }

    /// Sets `(ω̂, d̂)`, e.g. `ω̂` to the first measured speed to avoid a start-up transient.
    ///
    /// # Errors
    /// [`crate::ObserverError::NonFiniteState`] for a non-finite value; the state is left
    /// unchanged.
    pub fn set_state(&mut self, velocity: f64, disturbance: f64) -> Result<()> {
        for value in [velocity, disturbance] {
            if !value.is_finite() {
                return Err(crate::ObserverError::NonFiniteState {
                    observer: "DisturbanceObserver",
                    value,
                });
            }
        }
        self.state = Vector2::new(velocity, disturbance);
        Ok(())
    }
}

impl FrictionObserver for DisturbanceObserver {
    #[inline]
    fn estimate(&self, _input: &ObserverInput) -> f64 {
        self.state.y
    }

    fn update(&mut self, input: &ObserverInput, h: f64) -> Result<()> {
        input.check(h)?;
        let (j, w0) = (self.p.inertia, self.p.bandwidth);
        let x = w0 * h;
        let decay = (-x).exp();
        // φ1 = ∫0^h e^{−ω0 s} ds,  φ2 = ∫0^h s e^{−ω0 s} ds, both without cancellation.
        let one_minus = -(-x).exp_m1();
        let phi1 = one_minus / w0;
        let phi2 = if x < 1e-4 {
            h * h * (0.5 - x / 3.0 + x * x / 8.0)
        } else {
            (one_minus - x * decay) / (w0 * w0)
        };
        // N = A + ω0 I for A = [[−2ω0, −1/J], [J ω0², 0]].
        let n = Matrix2::new(-w0, -1.0 / j, j * w0 * w0, w0);
        // Past e^{−700} the transition is exactly zero in f64; skip `N h`, which may overflow.
        let phi = if x > 700.0 { Matrix2::zeros() } else { (Matrix2::identity() + n * h) * decay };
        let gamma = Matrix2::identity() * phi1 + n * phi2;
        // Constant input of the observer: B_u u + B_ω ω.
        let forcing = Vector2::new(
            input.applied / j + 2.0 * w0 * input.velocity,
            -j * w0 * w0 * input.velocity,
        );
        let next = phi * self.state + gamma * forcing;
        if let Some(&value) = next.iter().find(|x| !x.is_finite()) {
            return Err(crate::ObserverError::NonFiniteState {
                observer: "DisturbanceObserver",
                value,
            });
        }
        self.state = next;
        Ok(())
    }

    fn reset(&mut self) {
        self.state = Vector2::zeros();
    }

    fn state(&self) -> f64 {
        self.state.y
    }
}
