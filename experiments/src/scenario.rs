//! From a [`ScenarioSpec`] to a [`ScenarioResult`]: builds the plant, sensors, mode,
//! compensator and observer, and runs the thesis's procedure.
//!
//! Identified scenarios (static map or Dahl observer with identified parameters) run in two
//! runs (thesis §6.2–6.3, SPEC §5.1): an identification run — the same scenario without
//! compensation, the §4.1 estimator feeding the recursive identifier, for
//! `identification_horizon` — then the evaluation run from the initial state with the
//! identified parameters frozen and compensation on. `J` is the evaluation run's.

use std::collections::BTreeMap;
use std::time::Instant;

use estimation::{DahlIdentifier, FrictionEstimator, StaticIdentifier};
use friction_models::{
    AnyFriction, AsymmetricLuGreParams, CoulombViscousParams, DahlParams, FilteredParams,
    FrictionModel, LuGreParams, MicroDamping, NoFriction, StribeckParams,
};
use furuta_dynamics::{
    Actuator, ActuatorParams, Furuta, FurutaParams, FurutaState, LumpedParams, SensorParams,
    Sensors,
};
use observers::{DahlObserver, DahlObserverParams, FrictionObserver, Gain};

use crate::compensation::{AnyCompensator, CoulombViscousLevels};
use crate::error::{ExperimentError, Result};
use crate::modes::{PositionMode, VelocityMode};
use crate::result::{ScenarioResult, ScenarioSummary, Status};
use crate::sim::{
    ClosedLoop, EstimateSource, Identifier, LoopSettings, Mode, NoObserver, RunOutcome,
};
use crate::spec::{
    CompensatorSpec, DahlSource, FrictionSpec, ModeSpec, PlantSpec, ScenarioSpec, StaticSource,
    StribeckSpec,
};

/// Dead band of the static identifier: samples with `|φ̇| < 0.01 rad/s` are left out
/// (SPEC §4.2).
pub const IDENTIFICATION_DEAD_BAND: f64 = 0.01;

/// The trace is recorded every this many seconds (J always uses every sample).
pub const RECORD_PERIOD: f64 = 0.01;

/// The checked pendulum parameters of a spec.
///
/// # Errors
/// Invalid lumped parameters.
pub fn plant_params(spec: &PlantSpec) -> Result<FurutaParams> {
    Ok(match *spec {
        PlantSpec::Lund2002 => FurutaParams::lund_2002(),
        PlantSpec::Lumped { jp, ja, gamma, delta } => {
            LumpedParams { jp, ja, gamma, delta }.check()?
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
        FrictionSpec::Dahl { sigma0, coulomb, viscous } => {
            AnyFriction::from(DahlParams { sigma0, coulomb, viscous }.check()?)
        }
        FrictionSpec::Lugre { sigma0, sigma1, coulomb, stiction, stribeck_velocity, viscous } => {
            AnyFriction::from(
                LuGreParams {
                    sigma0,
                    sigma1,
                    sigma2: viscous,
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

/// The plant sub-steps per sample a spec runs with: its own `substeps`, or the plant's
/// default for the sample period (furuta-dynamics picks the sub-step from a probe of the
/// friction model's stiffness; `tests/scenarios.rs` checks that doubling it changes `J` by
/// less than 1e-4 relative in the simulation scenarios).
///
/// # Errors
/// Invalid plant or friction parameters, or `substeps = 0`.
pub fn substeps(spec: &ScenarioSpec) -> Result<usize> {
    Ok(plant(spec)?.1)
}

/// The plant of a spec, with its sub-step count.
pub(crate) fn plant(spec: &ScenarioSpec) -> Result<(Furuta<AnyFriction>, usize)> {
    let plant = Furuta::new(plant_params(&spec.plant)?, friction(&spec.friction)?);
    let substeps = match spec.substeps {
        Some(0) => {
            return Err(ExperimentError::InvalidParameter {
                name: "substeps",
                value: 0.0,
                reason: "must be at least 1",
            });
        }
        Some(n) => n,
        None => plant.substeps_for(spec.sample_period),
    };
    Ok((plant, substeps))
}

/// What an identification run found, frozen for the evaluation run.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Identified {
    Static { positive: CoulombViscousLevels, negative: CoulombViscousLevels },
    Dahl(DahlParams),
}

impl Identified {
    fn to_map(self) -> BTreeMap<String, f64> {
        let mut m = BTreeMap::new();
        match self {
            Identified::Static { positive, negative } => {
                m.insert("coulomb_positive".into(), positive.coulomb);
                m.insert("viscous_positive".into(), positive.viscous);
                m.insert("coulomb_negative".into(), negative.coulomb);
                m.insert("viscous_negative".into(), negative.viscous);
            }
            Identified::Dahl(p) => {
                m.insert("sigma0".into(), p.sigma0);
                m.insert("coulomb".into(), p.coulomb);
                m.insert("viscous".into(), p.viscous);
            }
        }
        m
    }
}

/// The compensator and observer of the evaluation run.
fn evaluation_parts(
    spec: &CompensatorSpec,
    identified: Option<Identified>,
) -> Result<(AnyCompensator, Option<DahlObserver>)> {
    let missing = || ExperimentError::InvalidParameter {
        name: "compensator.parameters",
        value: f64::NAN,
        reason: "identified parameters requested but the identification run produced none",
    };
    Ok(match *spec {
        CompensatorSpec::None => (AnyCompensator::none(), None),
        CompensatorSpec::StaticMap { parameters, dead_zone } => {
            let (positive, negative) = match parameters {
                StaticSource::Given { coulomb, viscous } => {
                    let l = CoulombViscousLevels { coulomb, viscous };
                    (l, l)
                }
                StaticSource::Identified { .. } => match identified {
                    Some(Identified::Static { positive, negative }) => (positive, negative),
                    _ => return Err(missing()),
                },
            };
            (AnyCompensator::static_map(positive, negative, dead_zone)?, None)
        }
        CompensatorSpec::Pi { ki, ramp_time } => {
            (AnyCompensator::pi(ki, ramp_time.unwrap_or(0.0))?, None)
        }
        CompensatorSpec::FrictionFeedback { time_constant, saturation } => {
            (AnyCompensator::friction_feedback(time_constant, saturation)?, None)
        }
        CompensatorSpec::DahlObserver { parameters, k } => {
            let friction = match parameters {
                DahlSource::Given { sigma0, coulomb, viscous } => {
                    DahlParams { sigma0, coulomb, viscous }
                }
                DahlSource::Identified => match identified {
                    Some(Identified::Dahl(p)) => p,
                    _ => return Err(missing()),
                },
            };
            let gain = if k == 0.0 { Gain::None } else { Gain::Control { k } };
            let observer = DahlObserverParams { friction, gain }.check()?;
            (AnyCompensator::observer(), Some(observer))
        }
        // Run by `crate::lugre_track::run`, which `run` dispatches to first.
        CompensatorSpec::LugreObserver(_)
        | CompensatorSpec::DisturbanceObserver(_)
        | CompensatorSpec::AdaptiveLugreObserver(_) => (AnyCompensator::observer(), None),
    })
}

fn check_spec(spec: &ScenarioSpec) -> Result<()> {
    let bad = |name, value, reason| Err(ExperimentError::InvalidParameter { name, value, reason });
    if !(spec.initial_theta.is_finite() && spec.initial_theta.abs() < crate::metric::FALL_ANGLE) {
        return bad(
            "initial_theta",
            spec.initial_theta,
            "must be finite and below the fall angle 1 rad",
        );
    }
    if !(spec.identification_horizon.is_finite()
        && spec.identification_horizon >= spec.sample_period)
    {
        return bad(
            "identification_horizon",
            spec.identification_horizon,
            "must be at least one sample",
        );
    }
    match spec.compensator {
        CompensatorSpec::StaticMap { dead_zone, .. }
            if !(dead_zone.is_finite() && dead_zone >= 0.0) =>
        {
            bad("compensator.dead_zone", dead_zone, "must be finite and non-negative")
        }
        CompensatorSpec::Pi { ki, .. } if !(ki.is_finite() && ki >= 0.0) => {
            bad("compensator.ki", ki, "must be finite and non-negative")
        }
        CompensatorSpec::Pi { ramp_time: Some(r), .. } if !(r.is_finite() && r >= 0.0) => {
            bad("compensator.ramp_time", r, "must be finite and non-negative")
        }
        CompensatorSpec::FrictionFeedback { time_constant, saturation }
            if !(time_constant.is_finite() && time_constant > 0.0) =>
        {
            let _ = saturation;
            bad("compensator.time_constant", time_constant, "must be finite and positive")
        }
        CompensatorSpec::FrictionFeedback { saturation, .. }
            if !(saturation.is_finite() && saturation > 0.0) =>
        {
            bad("compensator.saturation", saturation, "must be finite and positive")
        }
        CompensatorSpec::DahlObserver { k, .. } if !(k.is_finite() && k >= 0.0) => {
            bad("compensator.k", k, "must be finite and non-negative")
        }
        _ => Ok(()),
    }
}

/// Runs one closed loop of `spec` with the given compensator, observer and identifier.
fn run_loop(
    spec: &ScenarioSpec,
    horizon: f64,
    compensator: AnyCompensator,
    observer: Option<DahlObserver>,
    identifier: Identifier,
) -> Result<RunOutcome> {
    let (any, substeps) = plant(spec)?;
    let params = *any.params();
    // The common plant frictions get their own monomorphic loop (the enum's dispatch costs
    // about a third of a Dahl sample otherwise); the rest run through `AnyFriction`.
    macro_rules! on {
        ($model:expr) => {
            run_loop_on(
                spec,
                &Furuta::new(params, $model),
                substeps,
                horizon,
                compensator,
                observer,
                identifier,
            )
        };
    }
    match any.friction() {
        AnyFriction::None(m) => on!(*m),
        AnyFriction::Dahl(m) => on!(*m),
        AnyFriction::FilteredCoulombViscous(m) => on!(*m),
        AnyFriction::AsymmetricLuGre(m) => on!(*m),
        AnyFriction::LuGre(m) => on!(*m),
        _ => run_loop_on(spec, &any, substeps, horizon, compensator, observer, identifier),
    }
}

/// [`run_loop`] on a plant with a concrete friction model.
fn run_loop_on<F: FrictionModel>(
    spec: &ScenarioSpec,
    plant: &Furuta<F>,
    substeps: usize,
    horizon: f64,
    compensator: AnyCompensator,
    observer: Option<DahlObserver>,
    identifier: Identifier,
) -> Result<RunOutcome> {
    let (sensors, actuator, settings) = loop_parts(spec, horizon, substeps)?;
    let params = *plant.params();
    let estimate_source =
        if observer.is_some() { EstimateSource::Observer } else { EstimateSource::Estimator };
    let parts = LoopParts {
        plant,
        compensator,
        observer,
        estimate_source,
        sensors,
        actuator,
        estimator: FrictionEstimator::new(params, spec.sample_period)?,
        identifier,
    };
    run_in_mode(spec, &params, &settings, parts)
}

/// What the thesis scenarios' loops share besides the mode (see [`run_loop_on`]).
struct LoopParts<'p, F: FrictionModel> {
    plant: &'p Furuta<F>,
    compensator: AnyCompensator,
    observer: Option<DahlObserver>,
    estimate_source: EstimateSource,
    sensors: Sensors,
    actuator: Actuator,
    estimator: FrictionEstimator,
    identifier: Identifier,
}

impl<F: FrictionModel> InMode for LoopParts<'_, F> {
    fn run<M: Mode<N>, const N: usize>(
        self,
        mode: M,
        settings: &LoopSettings,
    ) -> Result<RunOutcome> {
        macro_rules! with_observer {
            ($observer:expr) => {
                ClosedLoop {
                    plant: self.plant,
                    mode,
                    compensator: self.compensator,
                    observer: $observer,
                    estimate_source: self.estimate_source,
                    sensors: self.sensors,
                    actuator: self.actuator,
                    estimator: self.estimator,
                    identifier: self.identifier,
                }
                .run::<N>(settings)
            };
        }
        match self.observer {
            Some(observer) => with_observer!(observer),
            None => with_observer!(NoObserver),
        }
    }
}

/// The sensors, actuator and loop settings of a closed loop of `spec` over `horizon`.
///
/// # Errors
/// Invalid sensor or actuator parameters.
pub(crate) fn loop_parts(
    spec: &ScenarioSpec,
    horizon: f64,
    substeps: usize,
) -> Result<(Sensors, Actuator, LoopSettings)> {
    let h = spec.sample_period;
    let sensors = SensorParams {
        encoder_counts_per_rev: spec.sensors.encoder_counts_per_rev,
        noise_std: spec.sensors.noise_std,
        pendulum_angle_offset: spec.sensors.pendulum_angle_offset,
        seed: spec.seed,
    }
    .check()?;
    let actuator =
        ActuatorParams { gain: spec.actuator.gain, saturation: spec.actuator.saturation }
            .check()?;
    let settings = LoopSettings {
        h,
        horizon,
        substeps,
        record_every: ((RECORD_PERIOD / h).round() as usize).max(1),
        initial: FurutaState::at_rest(spec.initial_theta),
    };
    Ok((sensors, actuator, settings))
}

/// A closed loop that runs in whichever mode a spec asks for: [`run_in_mode`] builds the mode
/// and calls [`InMode::run`] with its design dimension (a trait, as Rust has no generic
/// closures).
pub(crate) trait InMode {
    /// Runs the loop with `mode`.
    ///
    /// # Errors
    /// Those of [`ClosedLoop::run`].
    fn run<M: Mode<N>, const N: usize>(
        self,
        mode: M,
        settings: &LoopSettings,
    ) -> Result<RunOutcome>;
}

/// Builds the mode of `spec` (position: 4 states, velocity: 3) and runs `run` in it.
///
/// # Errors
/// A failed design, or those of `run`.
pub(crate) fn run_in_mode(
    spec: &ScenarioSpec,
    params: &FurutaParams,
    settings: &LoopSettings,
    run: impl InMode,
) -> Result<RunOutcome> {
    let (h, design) = (spec.sample_period, spec.design);
    match spec.mode {
        ModeSpec::Position => {
            run.run::<_, 4>(PositionMode::new(params, design.kind, h, design.factor)?, settings)
        }
        ModeSpec::Velocity { amplitude, angular_frequency } => run.run::<_, 3>(
            VelocityMode::new(params, design.kind, h, design.factor, amplitude, angular_frequency)?,
            settings,
        ),
    }
}

fn identify(spec: &ScenarioSpec) -> Result<(Identified, RunOutcome)> {
    let identifier = match spec.compensator {
        CompensatorSpec::StaticMap { .. } => {
            Identifier::Static(Box::new(StaticIdentifier::new(IDENTIFICATION_DEAD_BAND)?))
        }
        _ => Identifier::Dahl(Box::new(DahlIdentifier::new(spec.sample_period, false)?)),
    };
    let per_direction = matches!(
        spec.compensator,
        CompensatorSpec::StaticMap {
            parameters: StaticSource::Identified { per_direction: true },
            ..
        }
    );
    let run =
        run_loop(spec, spec.identification_horizon, AnyCompensator::none(), None, identifier)?;
    let identified = match &run.identifier {
        Identifier::Static(id) => {
            let e = id.try_estimate()?;
            if per_direction {
                Identified::Static {
                    positive: CoulombViscousLevels {
                        coulomb: e.positive.coulomb,
                        viscous: e.positive.viscous,
                    },
                    negative: CoulombViscousLevels {
                        coulomb: e.negative.coulomb,
                        viscous: e.negative.viscous,
                    },
                }
            } else {
                let l = CoulombViscousLevels {
                    coulomb: e.symmetric.coulomb,
                    viscous: e.symmetric.viscous,
                };
                Identified::Static { positive: l, negative: l }
            }
        }
        Identifier::Dahl(id) => {
            let e = id.try_estimate()?.symmetric;
            Identified::Dahl(DahlParams {
                sigma0: e.sigma0,
                coulomb: e.coulomb,
                viscous: e.viscous,
            })
        }
        Identifier::None => unreachable_identifier()?,
    };
    Ok((identified, run))
}

fn unreachable_identifier() -> Result<Identified> {
    Err(ExperimentError::InvalidParameter {
        name: "identifier",
        value: f64::NAN,
        reason: "identification run without an identifier",
    })
}

/// Runs a scenario with the thesis's procedure and returns its summary and traces.
///
/// A diverged run is a result with status `diverged`, not an error. A diverged
/// identification run also makes the scenario diverged (there is nothing to evaluate).
///
/// # Errors
/// Invalid parameters, failed designs, or an identification that cannot produce estimates.
pub fn run(spec: &ScenarioSpec) -> Result<ScenarioResult> {
    let start = Instant::now();
    check_spec(spec)?;
    if crate::lugre_track::handles(&spec.compensator) {
        return crate::lugre_track::run(spec);
    }
    let (identified, identification_trace) = if spec.compensator.needs_identification() {
        let (id, run) = identify(spec)?;
        if let Some(d) = run.divergence {
            let summary = summary(
                spec,
                None,
                Some(d.time),
                Some(format!("identification run: {}", d.reason)),
                BTreeMap::new(),
                run.samples,
                start,
            );
            return Ok(ScenarioResult { summary, trace: run.trace, identification_trace: None });
        }
        (Some(id), Some(run.trace))
    } else {
        (None, None)
    };
    let (compensator, observer) = evaluation_parts(&spec.compensator, identified)?;
    let out = run_loop(spec, spec.horizon, compensator, observer, Identifier::None)?;
    let identified_map = identified.map(Identified::to_map).unwrap_or_default();
    let summary = summary(
        spec,
        out.j,
        out.divergence.as_ref().map(|d| d.time),
        out.divergence.map(|d| d.reason),
        identified_map,
        out.samples,
        start,
    );
    Ok(ScenarioResult { summary, trace: out.trace, identification_trace })
}

fn summary(
    spec: &ScenarioSpec,
    j: Option<f64>,
    diverged_at: Option<f64>,
    reason: Option<String>,
    identified: BTreeMap<String, f64>,
    samples: usize,
    start: Instant,
) -> ScenarioSummary {
    ScenarioSummary {
        id: spec.id.clone(),
        status: if j.is_some() { Status::Ok } else { Status::Diverged },
        j,
        diverged_at,
        reason,
        identified,
        seed: spec.seed,
        sample_period: spec.sample_period,
        horizon: spec.horizon,
        samples,
        wall_time_s: start.elapsed().as_secs_f64(),
    }
}

/// Runs the evaluation loop of `spec` only, with an explicit Dahl observer gain `k` and
/// given observer parameters — the building block of the observer-gain sweep.
///
/// # Errors
/// As [`run`].
pub fn run_with_observer(spec: &ScenarioSpec, friction: DahlParams, k: f64) -> Result<RunOutcome> {
    let gain = if k == 0.0 { Gain::None } else { Gain::Control { k } };
    let observer = DahlObserverParams { friction, gain }.check()?;
    let _ = observer.state();
    run_loop(spec, spec.horizon, AnyCompensator::observer(), Some(observer), Identifier::None)
}

/// The thesis's figure 19 (left): for a Dahl-observer scenario with identified parameters,
/// the identification, then a run with compensation *inactive* and the observer (frozen
/// identified parameters) running alongside, so its output can be set against the §4.1
/// estimate.
///
/// # Errors
/// As [`run`]; [`ExperimentError::InvalidParameter`] if `spec` has no identified Dahl
/// observer.
pub fn run_passive_observer(spec: &ScenarioSpec) -> Result<RunOutcome> {
    let CompensatorSpec::DahlObserver { parameters: DahlSource::Identified, k } = spec.compensator
    else {
        return Err(ExperimentError::InvalidParameter {
            name: "compensator",
            value: f64::NAN,
            reason: "needs a Dahl observer with identified parameters",
        });
    };
    check_spec(spec)?;
    let (identified, _) = identify(spec)?;
    let (_, observer) = evaluation_parts(
        &CompensatorSpec::DahlObserver { parameters: DahlSource::Identified, k },
        Some(identified),
    )?;
    run_loop(spec, spec.horizon, AnyCompensator::none(), observer, Identifier::None)
}

/// Checks every parameter of `spec` by building its components, without running it.
///
/// # Errors
/// The first invalid parameter, as the component reports it.
pub fn validate(spec: &ScenarioSpec) -> Result<()> {
    check_spec(spec)?;
    let (plant, _) = plant(spec)?;
    let params = *plant.params();
    let h = spec.sample_period;
    if !(h.is_finite() && h > 0.0) {
        return Err(ExperimentError::InvalidParameter {
            name: "sample_period",
            value: h,
            reason: "must be finite and positive",
        });
    }
    LoopSettings {
        h,
        horizon: spec.horizon,
        substeps: 1,
        record_every: 1,
        initial: FurutaState::at_rest(spec.initial_theta),
    }
    .samples()?;
    SensorParams {
        encoder_counts_per_rev: spec.sensors.encoder_counts_per_rev,
        noise_std: spec.sensors.noise_std,
        pendulum_angle_offset: spec.sensors.pendulum_angle_offset,
        seed: spec.seed,
    }
    .check()?;
    ActuatorParams { gain: spec.actuator.gain, saturation: spec.actuator.saturation }.check()?;
    match spec.mode {
        ModeSpec::Position => {
            PositionMode::new(&params, spec.design.kind, h, spec.design.factor)?;
        }
        ModeSpec::Velocity { amplitude, angular_frequency } => {
            VelocityMode::new(
                &params,
                spec.design.kind,
                h,
                spec.design.factor,
                amplitude,
                angular_frequency,
            )?
            .gain_at(0.0)?;
        }
    }
    if !spec.compensator.needs_identification() {
        evaluation_parts(&spec.compensator, None)?;
    }
    Ok(())
}
