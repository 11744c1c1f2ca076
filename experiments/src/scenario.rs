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

use crate::axis_log::{AxisLog, Tee};
use crate::build::{self, LoopChoice};
use crate::compensation::AnyCompensator;
use crate::design;
use crate::error::{ExperimentError, Result};
use crate::identify::{self, Identification, TraceSink};
use crate::metric::CostParts;
use crate::modes::{PositionController, SineReference, VelocityController};
use crate::output::TimeSeries;
use crate::result::{ModeKind, ScenarioResult, ScenarioSummary, Status, TraceFiles};
use crate::sim::{EstimateSource, Identifier, NoRecorder, RunOutcome};
use crate::spec::{CompensatorSpec, DahlSource, ModeSpec, ScenarioSpec};

pub use crate::build::{friction, plant_params};
pub use crate::identify::{IDENTIFICATION_DEAD_BAND, RECORD_PERIOD};

/// The plant sub-steps per sample a spec runs with ([`crate::build::plant`]).
///
/// # Errors
/// Invalid plant or friction parameters, or a bad `substeps`.
pub fn substeps(spec: &ScenarioSpec) -> Result<usize> {
    if spec.plant.axis().is_some() {
        return Ok(crate::axis_loop::axis(spec, build::friction(&spec.friction)?)?.1);
    }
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
    if !(spec.sample_period.is_finite()
        && spec.sample_period > 0.0
        && spec.sample_period <= MAX_SAMPLE_PERIOD)
    {
        return bad(
            "sample_period",
            spec.sample_period,
            "must be finite, positive and at most 1 s",
        );
    }
    if !(spec.horizon.is_finite() && spec.horizon > 0.0) {
        return bad("horizon", spec.horizon, "must be finite and positive");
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
    evaluate_with(spec, identification, start, &TraceSink::memory())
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
    run_to(spec, identification, &TraceSink::memory())
}

/// [`run_identified`], with the traces going to `sink` (streamed to CSV files in a folder,
/// so that memory does not grow with the horizon). An identification trace streamed under
/// another scenario's id (a shared identification) is copied to this one's name.
///
/// # Errors
/// As [`run`], and trace files that cannot be written.
pub fn run_to(
    spec: &ScenarioSpec,
    identification: Option<Identification>,
    sink: &TraceSink<'_>,
) -> Result<ScenarioResult> {
    let start = Instant::now();
    check_spec(spec)?;
    let identification = match (identification, sink.dir) {
        (Some(mut i), Some(dir)) => {
            if let Some(src) = &i.trace_file {
                let dest = dir.join(format!("{}-identification.csv", spec.id));
                if *src != dest {
                    std::fs::copy(src, &dest)
                        .map_err(|source| ExperimentError::Io { path: dest.clone(), source })?;
                }
                i.trace_file = Some(dest);
            }
            Some(i)
        }
        (i, _) => i,
    };
    evaluate_with(spec, identification, start, sink)
}

fn evaluate_with(
    spec: &ScenarioSpec,
    identification: Option<Identification>,
    start: Instant,
    sink: &TraceSink<'_>,
) -> Result<ScenarioResult> {
    let (identified, identification_trace, identification_file) = match identification {
        Some(Identification { divergence: Some(d), trace, trace_file, .. }) => {
            let summary = Evaluation {
                cost: None,
                diverged_at: Some(d.time),
                reason: Some(format!("identification run: {}", d.reason)),
                samples: 0,
            }
            .summary(spec, None, start);
            return Ok(ScenarioResult {
                summary,
                trace: TimeSeries::default(),
                identification_trace: trace,
                files: TraceFiles { trace: None, identification: trace_file },
            });
        }
        Some(i) => (i.identified, i.trace, i.trace_file),
        None => (None, None, None),
    };
    let choice = design::design(spec, identified.as_ref())?;
    let mut recorder = sink.recorder(spec, spec.horizon, "")?;
    let out = match (spec.plant.axis(), sink.dir) {
        // An axis run also writes its log as a rig would (`ID-log.csv`: t, u, x, v).
        (Some(_), Some(dir)) => {
            let mut log = AxisLog::create(&dir.join(format!("{}-log.csv", spec.id)))?;
            let out =
                build::simulate(spec, spec.horizon, choice, &mut Tee(&mut recorder, &mut log))?;
            log.finish()?;
            out
        }
        _ => build::simulate(spec, spec.horizon, choice, &mut recorder)?,
    };
    let (trace, trace_file) = recorder.finish()?;
    let summary = Evaluation::of(&out).summary(spec, identified.as_ref(), start);
    Ok(ScenarioResult {
        summary,
        trace,
        identification_trace,
        files: TraceFiles { trace: trace_file, identification: identification_file },
    })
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
            mode: ModeKind::of(&spec.mode),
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
    let mut recorder = TraceSink::memory().recorder(spec, spec.horizon, "")?;
    let out = build::simulate(spec, spec.horizon, choice, &mut recorder)?;
    Ok((out, recorder.into_series()))
}

/// Longest sample period a spec may ask for (s): the loop is a sampled-data controller.
pub const MAX_SAMPLE_PERIOD: f64 = 1.0;
/// Most plant sub-steps one run may take (samples × sub-steps per sample): about an hour of
/// CPU for the stiffest plant, far beyond every registered scenario (2e7 at most).
pub const MAX_SUBSTEPS_PER_RUN: f64 = 1e10;

/// Checks every parameter of `spec` by building its components, without running it.
///
/// # Errors
/// The first invalid parameter, as the component reports it.
pub fn validate(spec: &ScenarioSpec) -> Result<()> {
    validate_in_context(spec).map_err(|e| e.1)
}

/// [`validate`], with the spec table the failing check belongs to (`friction`, `sensors`,
/// `compensator`, …; `""` for top-level keys), for error locations in config files.
///
/// # Errors
/// The table and the first invalid parameter.
pub fn validate_in_context(
    spec: &ScenarioSpec,
) -> std::result::Result<(), Box<(&'static str, ExperimentError)>> {
    let at = |context: &'static str| move |e: ExperimentError| Box::new((context, e));
    check_spec(spec).map_err(at(""))?;
    if spec.plant.axis().is_some() {
        crate::axis_loop::check(spec)?;
        build::friction(&spec.friction).map_err(at("friction"))?;
        build::actuator(spec).map_err(at("actuator"))?;
        build::settings(spec, spec.horizon).samples().map_err(at(""))?;
        build::settings(spec, spec.identification_horizon).samples().map_err(at(""))?;
        if let Some(n) = spec.substeps.filter(|n| *n == 0 || *n > build::MAX_SUBSTEPS) {
            return Err(Box::new((
                "",
                ExperimentError::InvalidParameter {
                    name: "substeps",
                    value: n as f64,
                    reason: "must be between 1 and 100000",
                },
            )));
        }
        return design::check(spec).map_err(at("compensator"));
    }
    build::plant_params(&spec.plant).map_err(at("plant"))?;
    // The design below is the controller's, on its model.
    let params = build::model_params(spec).map_err(at("model"))?;
    build::friction(&spec.friction).map_err(at("friction"))?;
    let (_, substeps) = build::plant(spec).map_err(at(""))?;
    let h = spec.sample_period;
    let samples = build::settings(spec, spec.horizon).samples().map_err(at(""))?;
    build::settings(spec, spec.identification_horizon).samples().map_err(at(""))?;
    let work =
        samples.max((spec.identification_horizon / h).round() as usize) as f64 * substeps as f64;
    if work > MAX_SUBSTEPS_PER_RUN {
        return Err(Box::new((
            "",
            ExperimentError::InvalidParameter {
                name: "horizon",
                value: spec.horizon,
                reason: "the run would take more than 1e10 plant sub-steps (horizon / sample_period x substeps)",
            },
        )));
    }
    build::sensors(spec).map_err(at("sensors"))?;
    build::actuator(spec).map_err(at("actuator"))?;
    match spec.mode {
        ModeSpec::Position => {
            PositionController::design(&params, spec.design.kind, h, spec.design.factor)
                .map_err(at("design"))?;
        }
        ModeSpec::Velocity { amplitude, angular_frequency } => {
            VelocityController::design(
                &params,
                spec.design.kind,
                h,
                spec.design.factor,
                SineReference { amplitude, angular_frequency },
            )
            .and_then(|c| c.gain_at(0.0))
            .map_err(at("mode"))?;
        }
    }
    design::check(spec).map_err(at("compensator"))?;
    Ok(())
}
