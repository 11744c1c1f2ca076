//! The closed-loop sampled-data simulation (SPEC §5, §6): one generic loop for every
//! scenario, assembled with a builder.
//!
//! # Sample timing
//!
//! At `t_k = k h`, `k = 0 … N−1`, `N = T/h`:
//!
//! 1. the divergence rule of SPEC §6 is checked on the true state (a fallen pendulum or a
//!    non-finite state ends the run, with the time and reason, and no `J`);
//! 2. the sensors measure `y_k` (exact in simulation; quantised, noisy, offset in the lab);
//! 3. the controller (control's [`Controller`] trait) gives the state-feedback output `v_k`
//!    (velocity mode: the design is recomputed at `φ̇0 = φ̇_ref(t_k)`);
//! 4. the friction estimator of SPEC §4.1, if the loop has one, turns `y_k` and the previous
//!    command `u_{k−1}` into `F̂_k` (the friction over `[t_{k−1}, t_k)`, from the backward
//!    difference of `θ̇`);
//! 5. the observer gives its estimate from its state at `t_k`;
//! 6. the compensator forms the command `u_k` from `v_k` and the estimate it is wired to
//!    (the §4.1 estimate counts as 0 on the first sample, before it has a history);
//! 7. the [`CostMetric`] accumulates `x_kᵀ Q x_k + R u_k²` with the TRUE state of the mode
//!    and `u_k` (kept apart from the controller: the metric is not part of the loop);
//! 8. the recorder, if it wants sample `k`, receives a [`SampleRecord`];
//! 9. the plant ([`ArmPlant`], a [`SampledPlant`] of the pendulum: actuator, mechanics,
//!    friction) is integrated over `[t_k, t_{k+1})` with `u_k` held (zero-order hold);
//! 10. the observer advances over the same sample with `φ̇_k` and its correction held;
//! 11. in an identification run, `(φ̇_k, F̂_k)` feeds the recursive identifier.
//!
//! Before sample `k` whenever `k` is a positive multiple of [`PROGRESS_EVERY`], and once at
//! the end, the recorder is told how many samples are done ([`Recorder::progress`]: progress
//! bars inside a long run; nothing of the run depends on it).
//!
//! The loop is generic over the plant, the controller, the compensator, the observer, the
//! sensors, the metric and the recorder, so the inner loop is monomorphic; run-time choice
//! happens once per scenario ([`crate::scenario`]). Nothing is allocated per sample.
//!
//! ```
//! use control::controller::StateFeedback;
//! use experiments::modes::{PositionController, PositionMetric};
//! use experiments::sim::{ClosedLoop, LoopSettings, NoRecorder};
//! use furuta_dynamics::{Furuta, FurutaParams, FurutaState};
//! use friction_models::NoFriction;
//! use nalgebra::RowVector4;
//!
//! let plant = Furuta::new(FurutaParams::lund_2002(), NoFriction);
//! let gain = RowVector4::new(-2.6042, -0.44718, -0.26726, -0.18520); // SPEC §1.2
//! let controller = PositionController::new(StateFeedback::new(gain)?);
//! let settings = LoopSettings::new(1e-3, 2.0, FurutaState::at_rest(0.1));
//! // Defaults: no compensation, no observer, ideal sensors, no §4.1 estimator.
//! let out = ClosedLoop::new(&plant, controller).run(&PositionMetric, &settings, &mut NoRecorder)?;
//! assert!(out.divergence.is_none() && out.samples == 2000);
//! # Ok::<(), experiments::ExperimentError>(())
//! ```

use control::compensator::{Compensator, CompensatorInput, NoCompensation};
use control::controller::Controller;
use estimation::{DahlIdentifier, RecursiveEstimator, StaticIdentifier};
use friction_models::FrictionModel;
use furuta_dynamics::{Actuator, Furuta, FurutaState, Measurement, SampledPlant, Sensors};
use nalgebra::SVector;
use observers::{FrictionObserver, ObserverInput};

use crate::error::{ExperimentError, Result};
use crate::estimate::LoopEstimator;
use crate::metric::{CostAccumulator, CostParts, Divergence, check_divergence};

/// What the cost of a mode is measured on (SPEC §6): the true state of the mode, its
/// reference and its LQ weights. Separate from the controller, which only sees measurements.
///
/// `N` is the dimension of the mode's state: 4 for position mode `(θ, θ̇, φ, φ̇)`, 3 for
/// velocity mode `(θ, θ̇, φ̇ − φ̇_ref)`.
///
/// A user metric that only weighs the pendulum angle and the torque:
///
/// ```
/// use experiments::sim::CostMetric;
/// use furuta_dynamics::FurutaState;
/// use nalgebra::{SVector, Vector1};
///
/// struct PendulumOnly;
/// impl CostMetric<1> for PendulumOnly {
///     fn cost_state(&self, _t: f64, x: &FurutaState) -> SVector<f64, 1> {
///         Vector1::new(x.theta)
///     }
///     fn reference(&self, _t: f64) -> f64 {
///         0.0
///     }
///     fn weights(&self) -> (SVector<f64, 1>, f64) {
///         (Vector1::new(100.0), 1.0)
///     }
/// }
/// let x = FurutaState::at_rest(0.1);
/// assert_eq!(PendulumOnly.cost_state(0.0, &x)[0], 0.1);
/// ```
pub trait CostMetric<const N: usize> {
    /// The true state of the mode at `t`, the `x_k` of the metric.
    fn cost_state(&self, t: f64, x: &FurutaState) -> SVector<f64, N>;

    /// The reference at `t` (arm angle in position mode, arm speed in velocity mode).
    fn reference(&self, t: f64) -> f64;

    /// The diagonal of `Q` and the scalar `R`.
    fn weights(&self) -> (SVector<f64, N>, f64);
}

/// A pendulum rig simulated one sample at a time: the plant of the closed loop.
///
/// Implemented for [`Furuta`] (ideal actuator, the plant's default sub-steps) and for
/// [`Rig`] (an actuator and a fixed sub-step count); a richer rig (delays, actuator
/// dynamics, position-dependent friction) implements it for its own type:
///
/// ```
/// use experiments::sim::ArmPlant;
/// use friction_models::NoFriction;
/// use furuta_dynamics::{DynamicsError, Furuta, FurutaParams, FurutaState, SampledPlant};
///
/// /// A pendulum whose arm sees a constant disturbance torque besides the command.
/// struct Disturbed {
///     plant: Furuta<NoFriction>,
///     torque: f64,
/// }
/// impl SampledPlant for Disturbed {
///     type State = FurutaState;
///     fn step_sample(&self, x: &mut FurutaState, u: f64, h: f64) -> Result<(), DynamicsError> {
///         self.plant.step_sample(x, u + self.torque, h)
///     }
/// }
/// impl ArmPlant for Disturbed {
///     fn arm_friction(&self, _x: &FurutaState) -> f64 {
///         -self.torque // reported as the friction it stands for
///     }
/// }
/// let rig = Disturbed { plant: Furuta::new(FurutaParams::lund_2002(), NoFriction), torque: 0.01 };
/// let mut x = FurutaState::at_rest(0.0);
/// rig.step_sample(&mut x, 0.0, 1e-3)?;
/// assert!(x.phi_dot > 0.0);
/// # Ok::<(), DynamicsError>(())
/// ```
pub trait ArmPlant: SampledPlant<State = FurutaState> {
    /// The arm friction torque at `x`, for the trace (`NaN` if the plant does not model it).
    fn arm_friction(&self, x: &FurutaState) -> f64;
}

impl<F: FrictionModel> ArmPlant for Furuta<F> {
    fn arm_friction(&self, x: &FurutaState) -> f64 {
        self.friction().force(x.phi_dot, x.friction_state)
    }
}

/// A [`Furuta`] plant behind an [`Actuator`], integrated with a fixed number of sub-steps
/// per sample.
#[derive(Debug, Clone, Copy)]
pub struct Rig<'p, F: FrictionModel> {
    /// The pendulum with its friction.
    pub plant: &'p Furuta<F>,
    /// Command → delivered torque.
    pub actuator: Actuator,
    /// Plant sub-steps per sample (at least 1).
    pub substeps: usize,
}

impl<F: FrictionModel> SampledPlant for Rig<'_, F> {
    type State = FurutaState;

    fn step_sample(
        &self,
        state: &mut FurutaState,
        input: f64,
        h: f64,
    ) -> std::result::Result<(), furuta_dynamics::DynamicsError> {
        self.plant.step(state, self.actuator.apply(input), h, self.substeps)
    }
}

impl<F: FrictionModel> ArmPlant for Rig<'_, F> {
    fn arm_friction(&self, x: &FurutaState) -> f64 {
        self.plant.arm_friction(x)
    }
}

/// What the loop measures with.
///
/// A user sensor that sees the arm speed through a first-order filter:
///
/// ```
/// use experiments::sim::MeasurementModel;
/// use furuta_dynamics::{FurutaState, Measurement};
///
/// struct FilteredSpeed {
///     alpha: f64,
///     speed: f64,
/// }
/// impl MeasurementModel for FilteredSpeed {
///     fn measure(&mut self, x: &FurutaState) -> Measurement {
///         self.speed += self.alpha * (x.phi_dot - self.speed);
///         Measurement { theta: x.theta, theta_dot: x.theta_dot, phi: x.phi, phi_dot: self.speed }
///     }
/// }
/// let mut s = FilteredSpeed { alpha: 0.5, speed: 0.0 };
/// let x = FurutaState { phi_dot: 1.0, ..FurutaState::at_rest(0.0) };
/// assert_eq!(s.measure(&x).phi_dot, 0.5);
/// ```
pub trait MeasurementModel {
    /// The measurement `y_k` of the true state.
    fn measure(&mut self, x: &FurutaState) -> Measurement;
}

impl MeasurementModel for Sensors {
    #[inline]
    fn measure(&mut self, x: &FurutaState) -> Measurement {
        Sensors::measure(self, x)
    }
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
#[derive(Debug, Clone, PartialEq, Default)]
pub enum Identifier {
    /// No identification.
    #[default]
    None,
    /// Coulomb + viscous per direction (SPEC §4.2).
    Static(Box<StaticIdentifier>),
    /// The Dahl regression (SPEC §4.3).
    Dahl(Box<DahlIdentifier>),
}

/// Fixed settings of one run.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct LoopSettings {
    /// Sample period `h` (s).
    pub h: f64,
    /// Horizon `T` (s); the run has `N = round(T/h)` samples.
    pub horizon: f64,
    /// Initial state of the plant.
    pub initial: FurutaState,
}

/// Largest number of samples of one run.
pub const MAX_SAMPLES: f64 = 1e9;

impl LoopSettings {
    /// Settings for sample period `h`, horizon `T` and the initial state.
    pub fn new(h: f64, horizon: f64, initial: FurutaState) -> Self {
        Self { h, horizon, initial }
    }

    /// Number of samples `N = round(T/h)`.
    ///
    /// # Errors
    /// [`ExperimentError::InvalidParameter`] for a non-positive `h` or `T`, a horizon shorter
    /// than one sample, or more than [`MAX_SAMPLES`] samples.
    pub fn samples(&self) -> Result<usize> {
        let bad =
            |name, value, reason| Err(ExperimentError::InvalidParameter { name, value, reason });
        if !(self.h.is_finite() && self.h > 0.0) {
            return bad("sample_period", self.h, "must be finite and positive");
        }
        if !(self.horizon.is_finite() && self.horizon >= self.h) {
            return bad("horizon", self.horizon, "must be finite and at least one sample");
        }
        let n = (self.horizon / self.h).round();
        if n > MAX_SAMPLES {
            return bad("horizon", self.horizon, "more than 1e9 samples");
        }
        Ok(n as usize)
    }
}

/// One sample of a run, as the recorder sees it: the TRUE plant state, the commands and the
/// estimates (`NaN` where an estimate is not yet available).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct SampleRecord {
    /// `t_k` (s).
    pub t: f64,
    /// The true plant state at `t_k`.
    pub state: FurutaState,
    /// The mode's reference at `t_k`.
    pub reference: f64,
    /// State-feedback output `v_k`.
    pub v: f64,
    /// Applied command `u_k`.
    pub u: f64,
    /// The plant's arm friction at `t_k`.
    pub friction: f64,
    /// The §4.1 estimate `F̂_k` (`NaN` without an estimator or before it has a history).
    pub friction_estimate: f64,
    /// The observer's estimate at `t_k`.
    pub observer_estimate: f64,
    /// The observer's state at `t_k`.
    pub observer_state: f64,
    /// What the sensors gave the controller at `t_k` (`y_k`).
    pub measurement: Measurement,
}

/// Receives the samples of a run (the loop's hook for traces, streaming, statistics).
///
/// A user recorder that keeps the largest pendulum angle of the run:
///
/// ```
/// use experiments::sim::{Recorder, SampleRecord};
///
/// #[derive(Default)]
/// struct PeakAngle(f64);
/// impl Recorder for PeakAngle {
///     fn wants(&self, _k: usize) -> bool {
///         true
///     }
///     fn record(&mut self, _k: usize, s: &SampleRecord) -> experiments::Result<()> {
///         self.0 = self.0.max(s.state.theta.abs());
///         Ok(())
///     }
/// }
/// // `ClosedLoop::run(&metric, &settings, &mut PeakAngle::default())` fills it.
/// let peak = PeakAngle::default();
/// assert_eq!(peak.0, 0.0);
/// ```
pub trait Recorder {
    /// Whether sample `k` is wanted (the record is only formed for wanted samples).
    fn wants(&self, k: usize) -> bool;
    /// Takes sample `k`.
    ///
    /// # Errors
    /// Implementation specific (an I/O error of a streaming recorder).
    fn record(&mut self, k: usize, sample: &SampleRecord) -> Result<()>;

    /// Progress of the run: called with `done` = `k` before sample `k` whenever `k` is a
    /// positive multiple of [`PROGRESS_EVERY`], and once at the end with the run's `N` (a run
    /// that stops early has nothing left to do). The default ignores it; it must not change
    /// the run (the loop's results do not depend on it).
    fn progress(&mut self, done: usize) {
        let _ = done;
    }
}

/// Samples between two [`Recorder::progress`] calls of a run.
pub const PROGRESS_EVERY: usize = 4096;

/// Records nothing.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct NoRecorder;

impl Recorder for NoRecorder {
    fn wants(&self, _k: usize) -> bool {
        false
    }
    fn record(&mut self, _k: usize, _sample: &SampleRecord) -> Result<()> {
        Ok(())
    }
}

/// What a run produced.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOutcome {
    /// `J` of SPEC §6 with its state and control parts, `None` if the run diverged.
    pub cost: Option<CostParts>,
    /// Why and when the run stopped early.
    pub divergence: Option<Divergence>,
    /// Samples simulated.
    pub samples: usize,
    /// The identifier after the run (for identification runs).
    pub identifier: Identifier,
}

impl RunOutcome {
    /// `J`, `None` if the run diverged.
    pub fn j(&self) -> Option<f64> {
        self.cost.map(|c| c.j)
    }
}

/// The parts of one closed loop; build it with [`ClosedLoop::new`] and the `with_*`
/// methods.
#[derive(Debug)]
pub struct ClosedLoop<'p, P, C, K = NoCompensation, O = NoObserver, S = Sensors> {
    plant: &'p P,
    controller: C,
    compensator: K,
    observer: O,
    estimate_source: EstimateSource,
    sensors: S,
    estimator: Option<LoopEstimator>,
    identifier: Identifier,
}

impl<'p, P: ArmPlant, C: Controller<Measurement = Measurement>> ClosedLoop<'p, P, C> {
    /// A loop of `plant` under `controller`, with no compensation, no observer, ideal sensors
    /// and no §4.1 estimator.
    pub fn new(plant: &'p P, controller: C) -> Self {
        Self {
            plant,
            controller,
            compensator: NoCompensation,
            observer: NoObserver,
            estimate_source: EstimateSource::Estimator,
            sensors: Sensors::ideal(),
            estimator: None,
            identifier: Identifier::None,
        }
    }
}

impl<'p, P, C, K, O, S> ClosedLoop<'p, P, C, K, O, S> {
    /// With this compensator.
    pub fn with_compensator<K2: Compensator>(
        self,
        compensator: K2,
    ) -> ClosedLoop<'p, P, C, K2, O, S> {
        ClosedLoop {
            plant: self.plant,
            controller: self.controller,
            compensator,
            observer: self.observer,
            estimate_source: self.estimate_source,
            sensors: self.sensors,
            estimator: self.estimator,
            identifier: self.identifier,
        }
    }

    /// With this observer; `source` says which estimate the compensator receives.
    pub fn with_observer<O2: FrictionObserver>(
        self,
        observer: O2,
        source: EstimateSource,
    ) -> ClosedLoop<'p, P, C, K, O2, S> {
        ClosedLoop {
            plant: self.plant,
            controller: self.controller,
            compensator: self.compensator,
            observer,
            estimate_source: source,
            sensors: self.sensors,
            estimator: self.estimator,
            identifier: self.identifier,
        }
    }

    /// With these sensors.
    pub fn with_sensors<S2: MeasurementModel>(self, sensors: S2) -> ClosedLoop<'p, P, C, K, O, S2> {
        ClosedLoop {
            plant: self.plant,
            controller: self.controller,
            compensator: self.compensator,
            observer: self.observer,
            estimate_source: self.estimate_source,
            sensors,
            estimator: self.estimator,
            identifier: self.identifier,
        }
    }

    /// With the §4.1 friction estimator (friction feedback, identification runs): the
    /// pendulum's `FrictionEstimator` or an axis's.
    #[must_use]
    pub fn with_estimator(self, estimator: impl Into<LoopEstimator>) -> Self {
        Self { estimator: Some(estimator.into()), ..self }
    }

    /// Feeding `identifier` with `(φ̇_k, F̂_k)` (needs the estimator).
    #[must_use]
    pub fn with_identifier(self, identifier: Identifier) -> Self {
        Self { identifier, ..self }
    }
}

impl<P, C, K, O, S> ClosedLoop<'_, P, C, K, O, S>
where
    P: ArmPlant,
    C: Controller<Measurement = Measurement>,
    K: Compensator,
    O: FrictionObserver,
    S: MeasurementModel,
{
    /// Runs the loop of the [module docs](self) for `settings`, measuring `metric` and
    /// handing wanted samples to `recorder`.
    ///
    /// A divergence is not an error: it ends the run and is reported in the outcome.
    ///
    /// # Errors
    /// Invalid settings, a failed design, an identifier rejecting its data, or the
    /// recorder's error.
    pub fn run<M: CostMetric<N>, R: Recorder, const N: usize>(
        mut self,
        metric: &M,
        settings: &LoopSettings,
        recorder: &mut R,
    ) -> Result<RunOutcome> {
        let n = settings.samples()?;
        let h = settings.h;
        let (q, r) = metric.weights();
        let mut cost = CostAccumulator::new(q, r, h)?;
        let mut state = settings.initial;
        let mut u_prev = 0.0;
        let mut divergence = None;
        for k in 0..n {
            if k % PROGRESS_EVERY == 0 && k > 0 {
                recorder.progress(k);
            }
            let t = k as f64 * h;
            let mech = [state.theta, state.theta_dot, state.phi, state.phi_dot];
            if let Some(d) = check_divergence(t, &mech, state.friction_state) {
                divergence = Some(d);
                break;
            }
            let y = self.sensors.measure(&state);
            let v = self.controller.control(t, &y)?;
            let estimate = match &mut self.estimator {
                Some(e) => e.update(&y, u_prev),
                None => None,
            };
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
            cost.add(&metric.cost_state(t, &state), u);
            if recorder.wants(k) {
                recorder.record(
                    k,
                    &SampleRecord {
                        t,
                        state,
                        reference: metric.reference(t),
                        v,
                        u,
                        friction: self.plant.arm_friction(&state),
                        friction_estimate: estimate.unwrap_or(f64::NAN),
                        observer_estimate,
                        observer_state: self.observer.state(),
                        measurement: y,
                    },
                )?;
            }
            if let Err(e) = self.plant.step_sample(&mut state, u, h) {
                divergence = Some(Divergence { time: t, reason: e.to_string() });
                break;
            }
            obs_input.applied = u;
            if let Err(e) = self.observer.update(&obs_input, h) {
                divergence = Some(Divergence { time: t, reason: format!("observer: {e}") });
                break;
            }
            if let (Some(f), Some(est)) = (estimate, &self.estimator) {
                match &mut self.identifier {
                    Identifier::None => {}
                    Identifier::Static(id) => id.update(&est.velocity(), f)?,
                    Identifier::Dahl(id) => id.update(&est.velocity(), f)?,
                }
            }
            u_prev = u;
        }
        recorder.progress(n);
        Ok(RunOutcome {
            cost: if divergence.is_none() { cost.parts() } else { None },
            divergence,
            samples: cost.samples(),
            identifier: self.identifier,
        })
    }
}
