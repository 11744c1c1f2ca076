//! Pipeline stages 4 and 5, run and evaluate: a [`ScenarioSpec`] through
//! [`crate::identify`] and [`crate::design`] to one evaluation run ([`crate::build::simulate`])
//! and its [`ScenarioResult`].
//!
//! Identified scenarios follow the thesis's procedure (thesis §6.2–6.3, SPEC §5.1): the
//! identification first (an identification run without compensation, or the staged LuGre
//! experiments), then the evaluation run from the initial state with the identified
//! parameters frozen and compensation on. `J` is the evaluation run's.

use std::time::Instant;

use friction_models::DahlParams;

use crate::build::{self, LoopChoice};
use crate::compensation::AnyCompensator;
use crate::design;
use crate::error::{ExperimentError, Result};
use crate::identify::{self, Identification};
use crate::metric::CostParts;
use crate::modes::{PositionController, SineReference, VelocityController};
use crate::result::{ScenarioResult, ScenarioSummary, Status};
use crate::sim::{EstimateSource, Identifier, NoRecorder, RunOutcome};
use crate::spec::{CompensatorSpec, DahlSource, ModeSpec, ScenarioSpec};

pub use crate::build::{friction, plant_params};
pub use crate::identify::{IDENTIFICATION_DEAD_BAND, RECORD_PERIOD};

/// The plant sub-steps per sample a spec runs with ([`crate::build::plant`]).
///
/// # Errors
/// Invalid plant or friction parameters, or a bad `substeps`.
pub fn substeps(spec: &ScenarioSpec) -> Result<usize> {
    Ok(build::plant(spec)?.1)
}

fn check_spec(spec: &ScenarioSpec) -> Result<()> {
    let bad = |name, value, reason| Err(ExperimentError::InvalidParameter { name, value, reason });
    if let Some(rig) = &spec.rig {
        rig.check()?;
    }
    if !(spec.initial_theta.is_finite() && spec.initial_theta.abs() < crate::metric::FALL_ANGLE) {
        return bad(
            "initial_theta",
            spec.initial_theta,
            "must be finite and below the fall angle 1 rad",
        );
    }
    if !(spec.sample_period.is_finite() && spec.sample_period > 0.0) {
        return bad("sample_period", spec.sample_period, "must be finite and positive");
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
    let identification = identify::identify(spec)?;
    evaluate_with(spec, identification, start)
}

/// [`run`] with the identification already done (by [`identify::identify`] on this spec or
/// one with the same [`identify::key`]): the way a run set shares identifications.
///
/// # Errors
/// As [`run`].
pub fn run_identified(
    spec: &ScenarioSpec,
    identification: Option<Identification>,
) -> Result<ScenarioResult> {
    let start = Instant::now();
    check_spec(spec)?;
    evaluate_with(spec, identification, start)
}

fn evaluate_with(
    spec: &ScenarioSpec,
    identification: Option<Identification>,
    start: Instant,
) -> Result<ScenarioResult> {
    let (identified, identification_trace) = match identification {
        Some(Identification { divergence: Some(d), trace, .. }) => {
            let summary = Evaluation {
                cost: None,
                diverged_at: Some(d.time),
                reason: Some(format!("identification run: {}", d.reason)),
                samples: 0,
            }
            .summary(spec, None, start);
            return Ok(ScenarioResult {
                summary,
                trace: trace.unwrap_or_default(),
                identification_trace: None,
            });
        }
        Some(i) => (i.identified, i.trace),
        None => (None, None),
    };
    let choice = design::design(spec, identified.as_ref())?;
    let mut recorder = identify::trace_recorder(spec, spec.horizon)?;
    let out = build::simulate(spec, spec.horizon, choice, &mut recorder)?;
    let summary = Evaluation::of(&out).summary(spec, identified.as_ref(), start);
    Ok(ScenarioResult { summary, trace: recorder.into_series(), identification_trace })
}

/// Stage 5: what the summary says of a run.
struct Evaluation {
    cost: Option<CostParts>,
    diverged_at: Option<f64>,
    reason: Option<String>,
    samples: usize,
}

impl Evaluation {
    fn of(out: &RunOutcome) -> Self {
        Self {
            cost: out.cost,
            diverged_at: out.divergence.as_ref().map(|d| d.time),
            reason: out.divergence.as_ref().map(|d| d.reason.clone()),
            samples: out.samples,
        }
    }

    fn summary(
        self,
        spec: &ScenarioSpec,
        identified: Option<&identify::Identified>,
        start: Instant,
    ) -> ScenarioSummary {
        ScenarioSummary {
            id: spec.id.clone(),
            status: if self.cost.is_some() { Status::Ok } else { Status::Diverged },
            j: self.cost.map(|c| c.j),
            j_state: self.cost.map(|c| c.state),
            j_control: self.cost.map(|c| c.control),
            diverged_at: self.diverged_at,
            reason: self.reason,
            identified: identified.map(identify::Identified::to_map).unwrap_or_default(),
            seed: spec.seed,
            sample_period: spec.sample_period,
            horizon: spec.horizon,
            samples: self.samples,
            wall_time_s: start.elapsed().as_secs_f64(),
        }
    }
}

/// Runs the evaluation loop of `spec` only, with an explicit Dahl observer gain `k` and
/// given observer parameters — the building block of the observer-gain sweep. Records no
/// trace.
///
/// # Errors
/// As [`run`].
pub fn run_with_observer(spec: &ScenarioSpec, friction: DahlParams, k: f64) -> Result<RunOutcome> {
    check_spec(spec)?;
    let choice = LoopChoice {
        compensator: AnyCompensator::observer(),
        observer: design::dahl_observer(friction, k)?,
        estimate_source: EstimateSource::Observer,
        identifier: Identifier::None,
    };
    build::simulate(spec, spec.horizon, choice, &mut NoRecorder)
}

/// The thesis's figure 19 (left): for a Dahl-observer scenario with identified parameters,
/// the identification, then a run with compensation *inactive* and the observer (frozen
/// identified parameters) running alongside, so its output can be set against the §4.1
/// estimate. Returns the run and its trace.
///
/// # Errors
/// As [`run`]; [`ExperimentError::InvalidParameter`] if `spec` has no identified Dahl
/// observer or its identification run diverged.
pub fn run_passive_observer(
    spec: &ScenarioSpec,
) -> Result<(RunOutcome, crate::output::TimeSeries)> {
    let CompensatorSpec::DahlObserver { parameters: DahlSource::Identified, .. } = spec.compensator
    else {
        return Err(ExperimentError::InvalidParameter {
            name: "compensator",
            value: f64::NAN,
            reason: "needs a Dahl observer with identified parameters",
        });
    };
    check_spec(spec)?;
    let identified = identify::identify(spec)?.and_then(|i| i.identified);
    let mut choice = design::design(spec, identified.as_ref())?;
    choice.compensator = AnyCompensator::none();
    choice.estimate_source = EstimateSource::Estimator;
    let mut recorder = identify::trace_recorder(spec, spec.horizon)?;
    let out = build::simulate(spec, spec.horizon, choice, &mut recorder)?;
    Ok((out, recorder.into_series()))
}

/// Checks every parameter of `spec` by building its components, without running it.
///
/// # Errors
/// The first invalid parameter, as the component reports it.
pub fn validate(spec: &ScenarioSpec) -> Result<()> {
    check_spec(spec)?;
    let (plant, _) = build::plant(spec)?;
    let params = *plant.params();
    let h = spec.sample_period;
    build::settings(spec, spec.horizon).samples()?;
    build::sensors(spec)?;
    build::actuator(spec)?;
    match spec.mode {
        ModeSpec::Position => {
            PositionController::design(&params, spec.design.kind, h, spec.design.factor)?;
        }
        ModeSpec::Velocity { amplitude, angular_frequency } => {
            VelocityController::design(
                &params,
                spec.design.kind,
                h,
                spec.design.factor,
                SineReference { amplitude, angular_frequency },
            )?
            .gain_at(0.0)?;
        }
    }
    if identify::needed(spec).is_none() {
        design::design(spec, None)?;
    }
    Ok(())
}
