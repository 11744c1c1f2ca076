//! The closed-loop sampled-data simulation (SPEC §5, §6): one generic loop for every
//! scenario.
//!
//! # Sample timing
//!
//! At `t_k = k h`, `k = 0 … N−1`, `N = T/h`:
//!
//! 1. the divergence rule of SPEC §6 is checked on the true state (a fallen pendulum or a
//!    non-finite state ends the run, with the time and reason, and no `J`);
//! 2. the sensors measure `y_k` (exact in simulation; quantised, noisy, offset in the lab);
//! 3. the mode's state feedback gives `v_k` (velocity mode: the design is recomputed at
//!    `φ̇0 = φ̇_ref(t_k)`);
//! 4. the friction estimator of SPEC §4.1 turns `y_k` and the previous command `u_{k−1}` into
//!    `F̂_k` (the friction over `[t_{k−1}, t_k)`, from the backward difference of `θ̇`);
//! 5. the observer gives its estimate from its state at `t_k`;
//! 6. the compensator forms the command `u_k` from `v_k` and the estimate it is wired to
//!    (the §4.1 estimate counts as 0 on the first sample, before it has a history);
//! 7. `J` accumulates `x_kᵀ Q x_k + R u_k²` with the TRUE state of the mode and `u_k`;
//! 8. the plant is integrated over `[t_k, t_{k+1})` with the actuator's torque for `u_k`
//!    held (zero-order hold), with a fixed number of sub-steps per sample (the plant's
//!    default, or the spec's `substeps`: 64 for `sim-static*`,
//!    [`crate::registry::SIM_STATIC_SUBSTEPS`]);
//! 9. the observer advances over the same sample with `φ̇_k` and its correction held;
//! 10. in an identification run, `(φ̇_k, F̂_k)` feeds the recursive identifier.
//!
//! The loop is generic over the plant's friction model, the mode, the compensator and the
//! observer, so the inner loop is monomorphic; run-time choice happens once per scenario in
//! [`crate::scenario`]. Nothing is allocated per sample except the recorded rows, whose
//! buffers are reserved up front.

use control::compensator::{Compensator, CompensatorInput};
use estimation::{DahlIdentifier, FrictionEstimator, RecursiveEstimator, StaticIdentifier};
use friction_models::FrictionModel;
use furuta_dynamics::{Actuator, Furuta, FurutaState, Measurement, Sensors};
use nalgebra::SVector;
use observers::{FrictionObserver, ObserverInput};

use crate::error::{ExperimentError, Result};
use crate::metric::{CostAccumulator, Divergence, check_divergence};
use crate::output::TimeSeries;

/// The mode of a run (position or velocity tracking): its state feedback and its `J` state.
///
/// `N` is the dimension of the mode's design: 4 for position mode `(θ, θ̇, φ, φ̇)`, 3 for
/// velocity mode `(θ, θ̇, φ̇ − φ̇_ref)`.
pub trait Mode<const N: usize> {
    /// The state-feedback output `v_k` for the measurement `y_k` at `t_k`.
    ///
    /// # Errors
    /// A failed design (velocity mode recomputes its gain every sample).
    fn feedback(&mut self, t: f64, y: &Measurement) -> Result<f64>;

    /// The true state of the mode at `t`, the `x_k` of the metric (SPEC §6).
    fn cost_state(&self, t: f64, x: &FurutaState) -> SVector<f64, N>;

    /// The reference at `t` (arm angle in position mode, arm speed in velocity mode).
    fn reference(&self, t: f64) -> f64;

    /// The diagonal of `Q` and the scalar `R` of the mode's LQ design.
    fn weights(&self) -> (SVector<f64, N>, f64);

    /// Back to the state at `t = 0`.
    fn reset(&mut self);
}

/// The observer of runs without one: estimate 0, nothing to update.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct NoObserver;

impl FrictionObserver for NoObserver {
    fn estimate(&self, _input: &ObserverInput) -> f64 {
        0.0
    }
    fn update(
        &mut self,
        _input: &ObserverInput,
        _h: f64,
    ) -> std::result::Result<(), observers::ObserverError> {
        Ok(())
    }
    fn reset(&mut self) {}
    fn state(&self) -> f64 {
        0.0
    }
}

/// Which friction estimate the compensator receives as `friction_estimate`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum EstimateSource {
    /// The model-based estimate `F̂ = u − τ` of SPEC §4.1 (friction feedback).
    #[default]
    Estimator,
    /// The friction observer's `F̂` (observer compensation).
    Observer,
}

/// A recursive identifier fed during an identification run.
#[derive(Debug, Clone, PartialEq)]
pub enum Identifier {
    /// No identification.
    None,
    /// Coulomb + viscous per direction (SPEC §4.2).
    Static(Box<StaticIdentifier>),
    /// The Dahl regression (SPEC §4.3).
    Dahl(Box<DahlIdentifier>),
}

/// Fixed settings of one run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopSettings {
    /// Sample period `h` (s).
    pub h: f64,
    /// Horizon `T` (s); the run has `N = round(T/h)` samples.
    pub horizon: f64,
    /// Plant sub-steps per sample.
    pub substeps: usize,
    /// Record every this many samples in the trace (J always uses every sample).
    pub record_every: usize,
    /// Initial state of the plant.
    pub initial: FurutaState,
}

impl LoopSettings {
    /// Number of samples `N = round(T/h)`.
    ///
    /// # Errors
    /// [`ExperimentError::InvalidParameter`] for a non-positive `h`, `T` or `substeps`, or
    /// a horizon shorter than one sample.
    pub fn samples(&self) -> Result<usize> {
        let bad =
            |name, value, reason| Err(ExperimentError::InvalidParameter { name, value, reason });
        if !(self.h.is_finite() && self.h > 0.0) {
            return bad("h", self.h, "sample period must be finite and positive");
        }
        if !(self.horizon.is_finite() && self.horizon >= self.h) {
            return bad("horizon", self.horizon, "must be finite and at least one sample");
        }
        if self.substeps == 0 {
            return bad("substeps", 0.0, "must be at least 1");
        }
        if self.record_every == 0 {
            return bad("record_every", 0.0, "must be at least 1");
        }
        let n = (self.horizon / self.h).round();
        if n > 1e9 {
            return bad("horizon", self.horizon, "more than 1e9 samples");
        }
        Ok(n as usize)
    }
}

/// Column names of the recorded trace, in order.
pub const TRACE_COLUMNS: [&str; 13] = [
    "t",
    "theta",
    "theta_dot",
    "phi",
    "phi_dot",
    "reference",
    "v",
    "u",
    "friction",
    "friction_estimate",
    "observer_estimate",
    "friction_state",
    "observer_state",
];

/// What a run produced.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOutcome {
    /// `J` of SPEC §6, `None` if the run diverged.
    pub j: Option<f64>,
    /// Why and when the run stopped early.
    pub divergence: Option<Divergence>,
    /// Samples simulated.
    pub samples: usize,
    /// The recorded trace (columns [`TRACE_COLUMNS`]: the TRUE plant state, the commands and
    /// the estimates; `NaN` where an estimate is not yet available).
    pub trace: TimeSeries,
    /// The identifier after the run (for identification runs).
    pub identifier: Identifier,
}

/// The parts of one closed loop.
#[derive(Debug)]
pub struct ClosedLoop<'p, F: FrictionModel, M, K, O> {
    /// The plant with its friction.
    pub plant: &'p Furuta<F>,
    /// The mode (state feedback and cost).
    pub mode: M,
    /// The compensator that turns `v_k` into `u_k`.
    pub compensator: K,
    /// The friction observer ([`NoObserver`] if none).
    pub observer: O,
    /// Which estimate the compensator receives.
    pub estimate_source: EstimateSource,
    /// The sensors.
    pub sensors: Sensors,
    /// The actuator.
    pub actuator: Actuator,
    /// The friction estimator of SPEC §4.1.
    pub estimator: FrictionEstimator,
    /// The identifier fed with `(φ̇_k, F̂_k)` (identification runs).
    pub identifier: Identifier,
}

impl<F: FrictionModel, M, K: Compensator, O: FrictionObserver> ClosedLoop<'_, F, M, K, O> {
    /// Runs the loop of the [module docs](self) for `settings`.
    ///
    /// A divergence is not an error: it ends the run and is reported in the outcome.
    ///
    /// # Errors
    /// Invalid settings, a failed design, or an identifier rejecting its data.
    pub fn run<const N: usize>(mut self, settings: &LoopSettings) -> Result<RunOutcome>
    where
        M: Mode<N>,
    {
        let n = settings.samples()?;
        let h = settings.h;
        let (q, r) = self.mode.weights();
        let mut cost = CostAccumulator::new(q, r, h)?;
        let mut trace = TimeSeries::new(&TRACE_COLUMNS, n / settings.record_every + 1);
        let mut state = settings.initial;
        let mut u_prev = 0.0;
        let mut divergence = None;
        for k in 0..n {
            let t = k as f64 * h;
            let mech = [state.theta, state.theta_dot, state.phi, state.phi_dot];
            if let Some(d) = check_divergence(t, &mech, state.friction_state) {
                divergence = Some(d);
                break;
            }
            let y = self.sensors.measure(&state);
            let v = self.mode.feedback(t, &y)?;
            let estimate = self.estimator.update(&y.as_vector(), u_prev);
            let mut obs_input = ObserverInput {
                velocity: y.phi_dot,
                control: v,
                passive_output: 0.0,
                applied: 0.0,
            };
            let observer_estimate = self.observer.estimate(&obs_input);
            let friction_estimate = match self.estimate_source {
                EstimateSource::Estimator => estimate.unwrap_or(0.0),
                EstimateSource::Observer => observer_estimate,
            };
            let u = self
                .compensator
                .compensate(v, &CompensatorInput { t, h, velocity: y.phi_dot, friction_estimate });
            if !u.is_finite() {
                divergence =
                    Some(Divergence { time: t, reason: format!("command u = {u} is not finite") });
                break;
            }
            cost.add(&self.mode.cost_state(t, &state), u);
            if k % settings.record_every == 0 {
                let row = [
                    t,
                    state.theta,
                    state.theta_dot,
                    state.phi,
                    state.phi_dot,
                    self.mode.reference(t),
                    v,
                    u,
                    self.plant.friction().force(state.phi_dot, state.friction_state),
                    estimate.unwrap_or(f64::NAN),
                    observer_estimate,
                    state.friction_state,
                    self.observer.state(),
                ];
                trace.push(&row)?;
            }
            if let Err(e) =
                self.plant.step(&mut state, self.actuator.apply(u), h, settings.substeps)
            {
                divergence = Some(Divergence { time: t, reason: e.to_string() });
                break;
            }
            obs_input.applied = u;
            if let Err(e) = self.observer.update(&obs_input, h) {
                divergence = Some(Divergence { time: t, reason: format!("observer: {e}") });
                break;
            }
            if let Some(f) = estimate {
                match &mut self.identifier {
                    Identifier::None => {}
                    Identifier::Static(id) => id.update(&self.estimator.velocity(), f)?,
                    Identifier::Dahl(id) => id.update(&self.estimator.velocity(), f)?,
                }
            }
            u_prev = u;
        }
        Ok(RunOutcome {
            j: if divergence.is_none() { cost.value() } else { None },
            divergence,
            samples: cost.samples(),
            trace,
            identifier: self.identifier,
        })
    }
}
