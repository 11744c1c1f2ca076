//! Pipeline stage 3, design: the compensator and observer of an evaluation run, from the
//! spec and what the identification stage found (SPEC §3.2, §3.3).

use friction_models::DahlParams;
use observers::{
    AdaptiveLuGreObserverParams, DahlObserverParams, DisturbanceObserverParams, Gain,
    LuGreObserverParams,
};

use crate::build::{self, LoopChoice};
use crate::compensation::{AnyCompensator, CoulombViscousLevels};
use crate::error::{ExperimentError, Result};
use crate::identify::Identified;
use crate::modes::{POSITION_R, VELOCITY_R};
use crate::observer::{AnyObserver, LqPassiveOutput};
use crate::sim::{EstimateSource, Identifier};
use crate::spec::{
    CompensatorSpec, DahlSource, LugreGainSpec, LugreSource, ModeSpec, ScenarioSpec, StaticSource,
};

/// Projection bounds of the adaptive observer's level `θ̂` (around the identified 1).
pub const ADAPTIVE_LEVEL_BOUNDS: (f64, f64) = (0.25, 4.0);

fn check_positive(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ExperimentError::InvalidParameter {
            name,
            value,
            reason: "must be finite and positive",
        })
    }
}

fn missing() -> ExperimentError {
    ExperimentError::InvalidParameter {
        name: "compensator.parameters",
        value: f64::NAN,
        reason: "identified parameters requested but the identification produced none",
    }
}

/// The Dahl observer with model `friction` and Theorem 3.2 gain `k` (`K = 0` for `k = 0`).
///
/// # Errors
/// Invalid observer parameters.
pub fn dahl_observer(friction: DahlParams, k: f64) -> Result<AnyObserver> {
    let gain = if k == 0.0 { Gain::None } else { Gain::Control { k } };
    Ok(AnyObserver::Dahl(DahlObserverParams { friction, gain }.check()?))
}

/// Checks the compensator of `spec` without its identification: every value the evaluation
/// run's design will use, so that a config file is refused at load, not at run time.
///
/// # Errors
/// The first invalid compensator or observer parameter.
pub fn check(spec: &ScenarioSpec) -> Result<()> {
    let gain = |g: LugreGainSpec| match g {
        LugreGainSpec::PassiveOutput { rho } => check_positive("compensator.gain.rho", rho),
        LugreGainSpec::Control { k } => check_positive("compensator.gain.k", k),
        LugreGainSpec::None => Ok(()),
    };
    match spec.compensator {
        CompensatorSpec::StaticMap { parameters: StaticSource::Identified { .. }, dead_zone } => {
            AnyCompensator::static_map(
                CoulombViscousLevels { coulomb: 0.0, viscous: 0.0 },
                CoulombViscousLevels { coulomb: 0.0, viscous: 0.0 },
                dead_zone,
            )
            .map(|_| ())
        }
        CompensatorSpec::DahlObserver { parameters: DahlSource::Identified, k } => {
            if k.is_finite() && k >= 0.0 {
                Ok(())
            } else {
                Err(ExperimentError::InvalidParameter {
                    name: "compensator.k",
                    value: k,
                    reason: "must be finite and non-negative",
                })
            }
        }
        CompensatorSpec::LugreObserver(o) if o.parameters == LugreSource::Identified => {
            gain(o.gain)
        }
        CompensatorSpec::AdaptiveLugreObserver(o) if o.parameters == LugreSource::Identified => {
            check_positive("compensator.rho", o.rho)?;
            check_positive("compensator.adaptation_gain", o.adaptation_gain)
        }
        _ => design(spec, None).map(|_| ()),
    }
}

/// The compensator, observer and estimate wiring of `spec`'s evaluation run, given what was
/// identified (`None` for scenarios that need no identification).
///
/// # Errors
/// Invalid compensator or observer parameters, or identified parameters asked for but
/// missing.
pub fn design(spec: &ScenarioSpec, identified: Option<&Identified>) -> Result<LoopChoice> {
    let with = |compensator, observer: AnyObserver| {
        let estimate_source =
            if observer.is_some() { EstimateSource::Observer } else { EstimateSource::Estimator };
        Ok(LoopChoice { compensator, observer, estimate_source, identifier: Identifier::None })
    };
    // The passive output `y = −2 R v` uses the design's `R`.
    let r = match (spec.design.r, spec.plant.axis()) {
        (Some(r), _) => r,
        (None, Some(_)) => crate::axis_loop::axis_r(crate::axis_loop::model_inertia(spec)?),
        (None, None) => match spec.mode {
            ModeSpec::Position => POSITION_R,
            ModeSpec::Velocity { .. } => VELOCITY_R,
        },
    };
    let lugre = |source: LugreSource| match (source, identified) {
        (LugreSource::Given(v), _) => Ok(v.params()),
        (LugreSource::Identified, Some(Identified::LuGre(p))) => Ok(*p),
        (LugreSource::Identified, _) => Err(missing()),
    };
    match spec.compensator {
        CompensatorSpec::None => with(AnyCompensator::none(), AnyObserver::default()),
        CompensatorSpec::StaticMap { parameters, dead_zone } => {
            let (positive, negative) = match (parameters, identified) {
                (StaticSource::Given(p), _) => {
                    let l = CoulombViscousLevels { coulomb: p.coulomb, viscous: p.viscous };
                    (l, l)
                }
                (
                    StaticSource::Identified { .. },
                    Some(Identified::Static { positive, negative }),
                ) => (*positive, *negative),
                (StaticSource::Identified { .. }, _) => return Err(missing()),
            };
            with(AnyCompensator::static_map(positive, negative, dead_zone)?, AnyObserver::default())
        }
        CompensatorSpec::Pi { ki, ramp_time } => {
            with(AnyCompensator::pi(ki, ramp_time.unwrap_or(0.0))?, AnyObserver::default())
        }
        CompensatorSpec::FrictionFeedback { time_constant, saturation } => with(
            AnyCompensator::friction_feedback(time_constant, saturation)?,
            AnyObserver::default(),
        ),
        CompensatorSpec::DahlObserver { parameters, k } => {
            let friction = match (parameters, identified) {
                (DahlSource::Given(p), _) => p,
                (DahlSource::Identified, Some(Identified::Dahl(p))) => *p,
                (DahlSource::Identified, _) => return Err(missing()),
            };
            with(AnyCompensator::observer(), dahl_observer(friction, k)?)
        }
        CompensatorSpec::LugreObserver(o) => {
            match o.gain {
                LugreGainSpec::PassiveOutput { rho } => {
                    check_positive("compensator.gain.rho", rho)?;
                }
                LugreGainSpec::Control { k } => check_positive("compensator.gain.k", k)?,
                LugreGainSpec::None => {}
            }
            let inner = LuGreObserverParams { friction: lugre(o.parameters)?, gain: o.gain.gain() }
                .check()?;
            with(AnyCompensator::observer(), AnyObserver::LuGre(LqPassiveOutput { inner, r }))
        }
        CompensatorSpec::DisturbanceObserver(o) => {
            check_positive("compensator.bandwidth", o.bandwidth)?;
            let inertia = if spec.plant.axis().is_some() {
                crate::axis_loop::model_inertia(spec)?
            } else {
                build::model_params(spec)?.ja()
            };
            let observer = DisturbanceObserverParams { inertia, bandwidth: o.bandwidth }.check()?;
            with(AnyCompensator::observer(), AnyObserver::Disturbance(observer))
        }
        CompensatorSpec::AdaptiveLugreObserver(o) => {
            check_positive("compensator.rho", o.rho)?;
            check_positive("compensator.adaptation_gain", o.adaptation_gain)?;
            let inner = AdaptiveLuGreObserverParams {
                friction: lugre(o.parameters)?,
                rho: o.rho,
                adaptation_gain: o.adaptation_gain,
                initial_level: 1.0,
                min_level: ADAPTIVE_LEVEL_BOUNDS.0,
                max_level: ADAPTIVE_LEVEL_BOUNDS.1,
            }
            .check()?;
            with(
                AnyCompensator::observer(),
                AnyObserver::AdaptiveLuGre(LqPassiveOutput { inner, r }),
            )
        }
    }
}
