//! Pipeline stage 2, identification: what a scenario's compensator needs to know about the
//! plant's friction, found by the thesis's procedure and passed on as a value.
//!
//! - Static map and Dahl observer with identified parameters (SPEC §4.2, §4.3): an
//!   identification run — the same scenario without compensation, the §4.1 estimator feeding
//!   the recursive identifier, for `identification_horizon`.
//! - LuGre-model observers with identified parameters (SPEC §4.4): the staged experiments of
//!   `estimation::LuGreIdentification` on the scenario's plant, with its sensors.
//!
//! An identification is a deterministic function of [`key`]: a run set that holds several
//! scenarios with the same key identifies once and hands the result to each
//! ([`crate::runs::run_specs`]); nothing is cached globally.

use std::collections::BTreeMap;

use estimation::{DahlIdentifier, IdentificationPlan, LuGreIdentification, StaticIdentifier};
use friction_models::{DahlParams, LuGreParams};

use crate::build::{self, LoopChoice};
use crate::compensation::CoulombViscousLevels;
use crate::error::{ExperimentError, Result};
use crate::metric::Divergence;
use crate::output::TimeSeries;
use crate::sim::Identifier;
use crate::spec::{CompensatorSpec, DahlSource, LugreSource, ScenarioSpec, StaticSource};
use crate::trace::TraceRecorder;

/// Dead band of the static identifier: samples with `|φ̇| < 0.01 rad/s` are left out
/// (SPEC §4.2).
pub const IDENTIFICATION_DEAD_BAND: f64 = 0.01;

/// The trace is recorded every this many seconds (J always uses every sample).
pub const RECORD_PERIOD: f64 = 0.01;

/// Which identification a scenario needs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IdentificationKind {
    /// Coulomb + viscous by RLS, one symmetric pair or one pair per direction.
    Static {
        /// One pair per direction.
        per_direction: bool,
    },
    /// The Dahl regression.
    Dahl,
    /// The staged LuGre identification.
    LuGre,
}

/// The identification `spec` needs, if any.
pub fn needed(spec: &ScenarioSpec) -> Option<IdentificationKind> {
    match spec.compensator {
        CompensatorSpec::StaticMap {
            parameters: StaticSource::Identified { per_direction },
            ..
        } => Some(IdentificationKind::Static { per_direction }),
        CompensatorSpec::DahlObserver { parameters: DahlSource::Identified, .. } => {
            Some(IdentificationKind::Dahl)
        }
        CompensatorSpec::LugreObserver(o) if o.parameters == LugreSource::Identified => {
            Some(IdentificationKind::LuGre)
        }
        CompensatorSpec::AdaptiveLugreObserver(o) if o.parameters == LugreSource::Identified => {
            Some(IdentificationKind::LuGre)
        }
        _ => None,
    }
}

/// What an identification found, frozen for the evaluation run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Identified {
    /// Static map levels per direction (equal for a symmetric fit).
    Static {
        /// `φ̇ > 0`.
        positive: CoulombViscousLevels,
        /// `φ̇ < 0` (positive magnitudes).
        negative: CoulombViscousLevels,
    },
    /// A Dahl model.
    Dahl(DahlParams),
    /// A LuGre model.
    LuGre(LuGreParams),
}

impl Identified {
    /// The parameters by name, for `summary.json`.
    pub fn to_map(&self) -> BTreeMap<String, f64> {
        let pairs: Vec<(&str, f64)> = match *self {
            Identified::Static { positive, negative } => vec![
                ("coulomb_positive", positive.coulomb),
                ("viscous_positive", positive.viscous),
                ("coulomb_negative", negative.coulomb),
                ("viscous_negative", negative.viscous),
            ],
            Identified::Dahl(p) => {
                vec![("sigma0", p.sigma0), ("coulomb", p.coulomb), ("viscous", p.viscous)]
            }
            Identified::LuGre(p) => vec![
                ("sigma0", p.sigma0),
                ("sigma1", p.sigma1),
                ("viscous", p.viscous),
                ("coulomb", p.coulomb),
                ("stiction", p.stiction),
                ("stribeck_velocity", p.stribeck_velocity),
            ],
        };
        pairs.into_iter().map(|(k, v)| (k.to_owned(), v)).collect()
    }
}

/// The outcome of an identification.
#[derive(Debug, Clone, PartialEq)]
pub struct Identification {
    /// What was found; `None` if the identification run diverged.
    pub identified: Option<Identified>,
    /// Why the identification run stopped early, if it did.
    pub divergence: Option<Divergence>,
    /// The identification run's trace (static and Dahl identifications; thinned when it
    /// was streamed to `trace_file`).
    pub trace: Option<TimeSeries>,
    /// The CSV file the identification run's trace was streamed to, if it was.
    pub trace_file: Option<std::path::PathBuf>,
}

/// Where a scenario's traces go, and where its samples are counted.
#[derive(Debug, Clone, Default)]
pub struct TraceSink<'a> {
    /// `None`: in memory, whole (at most `trace::MAX_MEMORY_ROWS` rows). `Some(dir)`:
    /// streamed to `ID.csv` / `ID-identification.csv` in `dir`, thinned in memory.
    pub dir: Option<&'a std::path::Path>,
    /// The counter every closed-loop run adds its samples to (progress), if any.
    pub samples: Option<crate::progress::SampleCounter>,
}

impl<'a> TraceSink<'a> {
    /// Traces in memory, no counting.
    pub fn memory() -> Self {
        Self::default()
    }

    /// Traces streamed to files in `dir`, no counting.
    pub fn files(dir: &'a std::path::Path) -> Self {
        Self { dir: Some(dir), samples: None }
    }

    /// With the runs' samples added to `counter`.
    #[must_use]
    pub fn counting(self, counter: crate::progress::SampleCounter) -> Self {
        Self { samples: Some(counter), ..self }
    }

    /// The recorder of the run of `spec` over `horizon` whose file name is `ID` + `suffix`
    /// (one row every [`RECORD_PERIOD`]).
    ///
    /// # Errors
    /// A non-positive sample period or horizon, too long an in-memory trace, or a file that
    /// cannot be created.
    pub fn recorder(
        &self,
        spec: &ScenarioSpec,
        horizon: f64,
        suffix: &str,
    ) -> Result<TraceRecorder> {
        let n = build::settings(spec, horizon).samples()?;
        let every = ((RECORD_PERIOD / spec.sample_period).round() as usize).max(1);
        let recorder = match self.dir {
            None => TraceRecorder::new(every, n / every + 1)?,
            Some(dir) => {
                crate::spec::check_id(&spec.id)?;
                TraceRecorder::streaming(every, &dir.join(format!("{}{suffix}.csv", spec.id)))?
            }
        };
        Ok(match &self.samples {
            Some(c) => recorder.counting(c.clone()),
            None => recorder,
        })
    }
}

/// The identity of an identification: two specs with the same key get the same result.
/// `None` for a spec that needs none.
///
/// # Errors
/// [`ExperimentError::Serialise`] (never for a valid spec).
pub fn key(spec: &ScenarioSpec) -> Result<Option<String>> {
    let ser = |e: serde_json::Error| ExperimentError::Serialise {
        what: "identification key",
        reason: e.to_string(),
    };
    Ok(match needed(spec) {
        None => None,
        Some(IdentificationKind::LuGre) => Some(
            serde_json::to_string(&(
                "lugre",
                &spec.plant,
                &spec.friction,
                &spec.sensors,
                spec.seed,
            ))
            .map_err(ser)?,
        ),
        Some(kind) => {
            // The identification run is the scenario without compensation.
            let mut s = spec.clone();
            s.id.clear();
            s.description.clear();
            s.compensator = CompensatorSpec::None;
            s.horizon = spec.identification_horizon;
            Some(serde_json::to_string(&(format!("{kind:?}"), &s)).map_err(ser)?)
        }
    })
}

/// The identification `spec` needs (see the [module docs](self)); `None` if it needs none.
///
/// # Errors
/// Invalid parameters, a failed experiment or fit, or an identifier that saw too little
/// excitation.
pub fn identify(spec: &ScenarioSpec) -> Result<Option<Identification>> {
    identify_to(spec, &TraceSink::memory())
}

/// [`identify`], with the identification run's trace going to `sink`.
///
/// # Errors
/// As [`identify`], and a trace file that cannot be written.
pub fn identify_to(spec: &ScenarioSpec, sink: &TraceSink<'_>) -> Result<Option<Identification>> {
    let Some(kind) = needed(spec) else { return Ok(None) };
    if kind == IdentificationKind::LuGre {
        let plan = IdentificationPlan {
            sensors: build::sensor_params(spec),
            ..IdentificationPlan::default()
        };
        let est = LuGreIdentification::run(
            build::plant_params(&spec.plant)?,
            build::friction(&spec.friction)?,
            &plan,
        )?;
        return Ok(Some(Identification {
            identified: Some(Identified::LuGre(est.params)),
            divergence: None,
            trace: None,
            trace_file: None,
        }));
    }
    let identifier = match kind {
        IdentificationKind::Static { .. } => {
            Identifier::Static(Box::new(StaticIdentifier::new(IDENTIFICATION_DEAD_BAND)?))
        }
        // On a rig of the virtual-lab family a viscous level too small to resolve through
        // the rig's effects is projected onto 0 rather than failing the method (SPEC §5.2).
        _ => Identifier::Dahl(Box::new(
            DahlIdentifier::new(spec.sample_period, false)?
                .with_viscous_projection(spec.rig.is_some()),
        )),
    };
    let horizon = spec.identification_horizon;
    let mut recorder = sink.recorder(spec, horizon, "-identification")?;
    let run =
        build::simulate(spec, horizon, LoopChoice::identification(identifier), &mut recorder)?;
    let (series, trace_file) = recorder.finish()?;
    let trace = Some(series);
    if run.divergence.is_some() {
        return Ok(Some(Identification {
            identified: None,
            divergence: run.divergence,
            trace,
            trace_file,
        }));
    }
    match identified(&run.identifier, kind) {
        Ok(identified) => Ok(Some(Identification {
            identified: Some(identified),
            divergence: None,
            trace,
            trace_file,
        })),
        // On a rig of the virtual-lab family an identification whose estimates are not
        // physical is a failed experiment (the method cannot be evaluated), reported like a
        // diverged identification run rather than as an error of the scenario.
        Err(ExperimentError::Estimation(e)) if spec.rig.is_some() => Ok(Some(Identification {
            identified: None,
            divergence: Some(crate::metric::Divergence {
                time: horizon,
                reason: format!("identified parameters not usable: {e}"),
            }),
            trace,
            trace_file,
        })),
        Err(e) => Err(e),
    }
}

fn identified(identifier: &Identifier, kind: IdentificationKind) -> Result<Identified> {
    Ok(match (identifier, kind) {
        (Identifier::Static(id), IdentificationKind::Static { per_direction }) => {
            let e = id.try_estimate()?;
            let level = |c: f64, v: f64| CoulombViscousLevels { coulomb: c, viscous: v };
            if per_direction {
                Identified::Static {
                    positive: level(e.positive.coulomb, e.positive.viscous),
                    negative: level(e.negative.coulomb, e.negative.viscous),
                }
            } else {
                let l = level(e.symmetric.coulomb, e.symmetric.viscous);
                Identified::Static { positive: l, negative: l }
            }
        }
        (Identifier::Dahl(id), _) => {
            let e = id.try_estimate()?.symmetric;
            Identified::Dahl(DahlParams {
                sigma0: e.sigma0,
                coulomb: e.coulomb,
                viscous: e.viscous,
            })
        }
        _ => {
            return Err(ExperimentError::InvalidParameter {
                name: "identifier",
                value: f64::NAN,
                reason: "identification run without a matching identifier",
            });
        }
    })
}
