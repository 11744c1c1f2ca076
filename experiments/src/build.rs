//! Pipeline stage 1, spec → components: the checked plant, friction, sensors, actuator and
//! mode of a [`ScenarioSpec`], and [`simulate`], which runs one closed loop of a spec with
//! the compensator, observer and identifier that the later stages hand it.
//!
//! The pipeline flows one way: `build` → [`crate::identify`] → [`crate::design`] →
//! [`crate::scenario`] (run and evaluate) → `crate::report` (write); each stage only
//! uses the stages before it.

use estimation::FrictionEstimator;
use friction_models::{
    AnyFriction, AsymmetricLuGreParams, CoulombViscousParams, FilteredParams, FrictionModel,
    KarnoppParams, LuGreParams, MicroDamping, NoFriction, StribeckParams,
};
use furuta_dynamics::{
    Actuator, ActuatorParams, Furuta, FurutaParams, FurutaState, SensorParams, Sensors,
};

use crate::axis_loop::{self, AxisParts};
use crate::compensation::AnyCompensator;
use crate::error::{ExperimentError, Result};
use crate::lab::rig::LabRig;
use crate::lab::sensors::LabSensors;
use crate::lq_weights;
use crate::modes::{
    PositionController, PositionMetric, SineReference, VelocityController, VelocityMetric,
};
use crate::observer::AnyObserver;
use crate::sim::{
    ArmPlant, ClosedLoop, EstimateSource, Identifier, LoopSettings, MeasurementModel, Recorder,
    Rig, RunOutcome,
};
use crate::spec::{FrictionSpec, ModeSpec, PlantSpec, ScenarioSpec, StribeckSpec};
use control::weights::Weights;

/// The most plant sub-steps per sample a spec may ask for.
pub const MAX_SUBSTEPS: usize = 100_000;

/// The checked pendulum parameters of a spec.
///
/// # Errors
/// Invalid lumped parameters.
pub fn plant_params(spec: &PlantSpec) -> Result<FurutaParams> {
    Ok(match *spec {
        PlantSpec::Lund2002 => FurutaParams::lund_2002(),
        PlantSpec::Lumped(p) => p.check()?,
        PlantSpec::Axis(_) => {
            return Err(ExperimentError::WrongPlant { option: "kind", plant: axis_loop::PENDULUM });
        }
    })
}

fn stribeck(s: &StribeckSpec) -> StribeckParams {
    StribeckParams {
        coulomb: s.coulomb,
        stiction: s.stiction,
        stribeck_velocity: s.stribeck_velocity,
        exponent: 2.0,
        viscous: s.viscous,
    }
}

/// The checked plant friction of a spec.
///
/// # Errors
/// Invalid friction parameters.
pub fn friction(spec: &FrictionSpec) -> Result<AnyFriction> {
    Ok(match *spec {
        FrictionSpec::None => AnyFriction::from(NoFriction),
        FrictionSpec::FilteredCoulombViscous { coulomb, viscous, time_constant } => {
            let map = CoulombViscousParams { coulomb, viscous }.check()?;
            AnyFriction::from(FilteredParams { map, time_constant }.check()?)
        }
        FrictionSpec::Dahl(p) => AnyFriction::from(p.check()?),
        FrictionSpec::CoulombViscous { coulomb, viscous } => {
            AnyFriction::from(CoulombViscousParams { coulomb, viscous }.check()?)
        }
        FrictionSpec::Stribeck { coulomb, stiction, stribeck_velocity, viscous, exponent } => {
            let p = StribeckParams { coulomb, stiction, stribeck_velocity, exponent, viscous };
            AnyFriction::from(p.check()?)
        }
        FrictionSpec::Karnopp {
            coulomb,
            stiction,
            stribeck_velocity,
            viscous,
            exponent,
            stick_velocity,
        } => {
            let map = StribeckParams { coulomb, stiction, stribeck_velocity, exponent, viscous };
            AnyFriction::from(KarnoppParams { map: map.check()?, stick_velocity }.check()?)
        }
        FrictionSpec::Lugre { sigma0, sigma1, coulomb, stiction, stribeck_velocity, viscous } => {
            AnyFriction::from(
                LuGreParams {
                    sigma0,
                    sigma1,
                    viscous,
                    coulomb,
                    stiction,
                    stribeck_velocity,
                    micro_damping: MicroDamping::Constant,
                }
                .check()?,
            )
        }
        FrictionSpec::AsymmetricLugre { sigma0, sigma1, positive, negative } => AnyFriction::from(
            AsymmetricLuGreParams {
                sigma0,
                sigma1,
                micro_damping: MicroDamping::Constant,
                positive: stribeck(&positive),
                negative: stribeck(&negative),
            }
            .check()?,
        ),
    })
}

/// The plant of a spec, with its sub-step count: the spec's `substeps`, or the plant's
/// default for the sample period (furuta-dynamics picks the sub-step from a probe of the
/// friction model's stiffness; `tests/scenarios.rs` checks that doubling it changes `J` by
/// less than 1e-4 relative in the simulation scenarios).
///
/// # Errors
/// Invalid plant or friction parameters, or `substeps` outside `1 ..= MAX_SUBSTEPS`.
pub fn plant(spec: &ScenarioSpec) -> Result<(Furuta<AnyFriction>, usize)> {
    let plant = Furuta::new(plant_params(&spec.plant)?, friction(&spec.friction)?);
    let substeps = match spec.substeps {
        Some(n) if n == 0 || n > MAX_SUBSTEPS => {
            return Err(ExperimentError::InvalidParameter {
                name: "substeps",
                value: n as f64,
                reason: "must be between 1 and 100000",
            });
        }
        Some(n) => n,
        None => plant.substeps_for(spec.sample_period),
    };
    Ok((plant, substeps))
}

/// The checked sensors of a spec.
///
/// # Errors
/// Invalid sensor parameters.
pub fn sensors(spec: &ScenarioSpec) -> Result<Sensors> {
    Ok(sensor_params(spec).check()?)
}

/// The sensor parameters of a spec (its noise seed included).
pub fn sensor_params(spec: &ScenarioSpec) -> SensorParams {
    SensorParams {
        encoder_counts_per_rev: spec.sensors.encoder_counts_per_rev,
        noise_std: spec.sensors.noise_std,
        pendulum_angle_offset: spec.sensors.pendulum_angle_offset,
        seed: spec.seed,
    }
}

/// The checked actuator of a spec.
///
/// # Errors
/// Invalid actuator parameters.
pub fn actuator(spec: &ScenarioSpec) -> Result<Actuator> {
    Ok(ActuatorParams { gain: spec.actuator.gain, saturation: spec.actuator.saturation }.check()?)
}

/// The loop settings of a spec over `horizon`.
pub fn settings(spec: &ScenarioSpec, horizon: f64) -> LoopSettings {
    LoopSettings::new(spec.sample_period, horizon, FurutaState::at_rest(spec.initial_theta))
}

/// A closed loop that runs in whichever mode a spec asks for: [`in_mode`] builds the mode's
/// controller and metric and calls [`InMode::run`] with them (a trait, as Rust has no
/// generic closures).
///
/// ```
/// use experiments::build::{InMode, in_mode};
/// use experiments::sim::{ClosedLoop, CostMetric, NoRecorder, RunOutcome};
/// use friction_models::NoFriction;
/// use furuta_dynamics::{Furuta, FurutaParams, Measurement};
///
/// struct Frictionless<'a>(&'a experiments::spec::ScenarioSpec);
/// impl InMode for Frictionless<'_> {
///     fn run<C, M, const N: usize>(self, c: C, m: &M) -> experiments::Result<RunOutcome>
///     where
///         C: control::controller::Controller<Measurement = Measurement>,
///         M: CostMetric<N>,
///     {
///         let plant = Furuta::new(FurutaParams::lund_2002(), NoFriction);
///         let settings = experiments::build::settings(self.0, 1.0);
///         ClosedLoop::new(&plant, c).run(m, &settings, &mut NoRecorder)
///     }
/// }
/// let spec = experiments::registry::find("sim-nofric-vel")?;
/// let out = in_mode(&spec, &FurutaParams::lund_2002(), Frictionless(&spec))?;
/// assert_eq!(out.samples, 1000);
/// # Ok::<(), experiments::ExperimentError>(())
/// ```
pub trait InMode {
    /// Runs the loop with this controller and metric.
    ///
    /// # Errors
    /// Those of [`ClosedLoop::run`].
    fn run<C, M, const N: usize>(self, controller: C, metric: &M) -> Result<RunOutcome>
    where
        C: control::controller::Controller<Measurement = furuta_dynamics::Measurement>,
        M: crate::sim::CostMetric<N>;
}

/// Builds the controller and metric of `spec`'s mode (position: 4 states, velocity: 3) for
/// the plant `params`, and runs `run` with them.
///
/// # Errors
/// A failed design, or those of `run`.
pub fn in_mode(spec: &ScenarioSpec, params: &FurutaParams, run: impl InMode) -> Result<RunOutcome> {
    let (h, design) = (spec.sample_period, &spec.design);
    let (q, r) = (design.q.as_ref(), design.r);
    match spec.mode {
        ModeSpec::Position => {
            let weights = lq_weights::resolve(q, r, Weights::position())?;
            run.run::<_, _, 4>(
                PositionController::design_weighted(
                    params,
                    &weights,
                    design.kind,
                    h,
                    design.factor,
                )?,
                &PositionMetric,
            )
        }
        ModeSpec::Velocity { amplitude, angular_frequency } => {
            let reference = SineReference { amplitude, angular_frequency };
            let weights = lq_weights::resolve(q, r, Weights::velocity())?;
            run.run::<_, _, 3>(
                VelocityController::design_weighted(
                    params,
                    &weights,
                    design.kind,
                    h,
                    design.factor,
                    reference,
                )?,
                &VelocityMetric { reference },
            )
        }
    }
}

/// What a run of [`simulate`] is given besides the spec: the later stages' choices.
#[derive(Debug)]
pub struct LoopChoice {
    /// The compensator.
    pub compensator: AnyCompensator,
    /// The observer.
    pub observer: AnyObserver,
    /// Which estimate the compensator receives.
    pub estimate_source: EstimateSource,
    /// The identifier fed during the run.
    pub identifier: Identifier,
}

impl LoopChoice {
    /// No compensation, no observer, an identifier (an identification run).
    pub fn identification(identifier: Identifier) -> Self {
        Self {
            compensator: AnyCompensator::none(),
            observer: AnyObserver::default(),
            estimate_source: EstimateSource::Estimator,
            identifier,
        }
    }
}

/// Runs one closed loop of `spec` over `horizon` with `choice`, recording into `recorder`.
///
/// # Errors
/// Invalid parameters, a failed design, or those of [`ClosedLoop::run`].
pub fn simulate<R: Recorder>(
    spec: &ScenarioSpec,
    horizon: f64,
    choice: LoopChoice,
    recorder: &mut R,
) -> Result<RunOutcome> {
    if spec.plant.axis().is_some() {
        let parts = AxisParts {
            compensator: choice.compensator,
            observer: choice.observer,
            estimate_source: choice.estimate_source,
            identifier: choice.identifier,
        };
        let friction = friction(&spec.friction)?;
        return axis_loop::simulate(spec, friction, actuator(spec)?, horizon, parts, recorder);
    }
    let (any, substeps) = plant(spec)?;
    let params = *any.params();
    let parts = Parts {
        spec,
        horizon,
        choice,
        recorder,
        sensors: sensors(spec)?,
        actuator: actuator(spec)?,
        substeps,
    };
    // The common plant frictions get their own monomorphic loop (the enum's dispatch costs
    // about a third of a Dahl sample otherwise); the rest run through `AnyFriction`.
    match any.friction() {
        AnyFriction::None(m) => parts.on(&Furuta::new(params, *m)),
        AnyFriction::Dahl(m) => parts.on(&Furuta::new(params, *m)),
        AnyFriction::FilteredCoulombViscous(m) => parts.on(&Furuta::new(params, *m)),
        AnyFriction::AsymmetricLuGre(m) => parts.on(&Furuta::new(params, *m)),
        AnyFriction::LuGre(m) => parts.on(&Furuta::new(params, *m)),
        _ => parts.on(&any),
    }
}

struct Parts<'a, R> {
    spec: &'a ScenarioSpec,
    horizon: f64,
    choice: LoopChoice,
    recorder: &'a mut R,
    sensors: Sensors,
    actuator: Actuator,
    substeps: usize,
}

/// The rig clock's start for a run of `spec` with `choice`: an evaluation run of an
/// identified scenario comes after its identification run on the same (warming) rig.
fn rig_start_time(spec: &ScenarioSpec, choice: &LoopChoice) -> f64 {
    if spec.compensator.needs_identification() && matches!(choice.identifier, Identifier::None) {
        spec.identification_horizon
    } else {
        0.0
    }
}

impl<R: Recorder> Parts<'_, R> {
    fn on<F: FrictionModel + Clone>(self, plant: &Furuta<F>) -> Result<RunOutcome> {
        let params = *plant.params();
        let spec = self.spec;
        let model = model_params(spec)?;
        if let Some(rig_spec) = spec.rig {
            let start = rig_start_time(spec, &self.choice);
            let rig = LabRig::new(
                params,
                plant.friction().clone(),
                rig_spec,
                self.actuator,
                self.substeps,
                start,
            )?;
            let sensors = LabSensors::new(sensor_params(spec), &rig_spec, spec.sample_period)?;
            return in_mode(spec, &model, WithRig { rig: &rig, sensors, model, parts: self });
        }
        let rig = Rig { plant, actuator: self.actuator, substeps: self.substeps };
        let sensors = self.sensors.clone();
        in_mode(spec, &model, WithRig { rig: &rig, sensors, model, parts: self })
    }
}

struct WithRig<'a, 'r, P, S, R> {
    rig: &'a P,
    sensors: S,
    /// The pendulum the controller knows (the design's and the estimator's).
    model: FurutaParams,
    parts: Parts<'r, R>,
}

impl<P: ArmPlant, S: MeasurementModel, R: Recorder> InMode for WithRig<'_, '_, P, S, R> {
    fn run<C, M, const N: usize>(self, controller: C, metric: &M) -> Result<RunOutcome>
    where
        C: control::controller::Controller<Measurement = furuta_dynamics::Measurement>,
        M: crate::sim::CostMetric<N>,
    {
        let p = self.parts;
        let estimator = FrictionEstimator::new(self.model, p.spec.sample_period)?;
        ClosedLoop::new(self.rig, controller)
            .with_compensator(p.choice.compensator)
            .with_observer(p.choice.observer, p.choice.estimate_source)
            .with_sensors(self.sensors)
            .with_estimator(estimator)
            .with_identifier(p.choice.identifier)
            .run(metric, &settings(p.spec, p.horizon), p.recorder)
    }
}

/// The checked parameters of the pendulum model the controller knows
/// ([`ScenarioSpec::controller_model`]).
///
/// # Errors
/// Invalid lumped parameters.
pub fn model_params(spec: &ScenarioSpec) -> Result<FurutaParams> {
    plant_params(spec.controller_model())
}
