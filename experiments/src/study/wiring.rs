//! What a study cell is on the lab: the registered `lab-*` scenario of the calibrated family
//! member ([`crate::lab::calibrated()`]) with only the cell's factors changed. Nothing here reads
//! a constant of the pre-family lab: the Dahl plant, the observer's true parameters, the noise
//! levels, the encoder resolution and the non-friction torques all come from the registered
//! scenario, i.e. from the member.
//!
//! | factor | what it changes in the registered scenario |
//! | --- | --- |
//! | sample period `h` | `sample_period`; the encoder counts become `N·h_lab/h` so that the velocity quantum `2π/(N h)` of the backward differences stays the cell's; the plant sub-step stays the lab's 1 ms (`substeps = h / 1 ms`) |
//! | velocity noise | the member's velocity-noise standard deviation × the level |
//! | encoder resolution `N` | the counts per revolution at `h_lab` (the velocity quantum `2π/(N h_lab)`; the angle quantum `2π/N`) |
//! | plant friction | the member's LuGre, or its Dahl equivalent ([`dahl_equivalent`]) |
//! | observer parameters | the identification of the registered scenario, or the Dahl equivalent × (1 + e) on `fc`, `σ0` |
//! | observer gain | identified: `k = gain · k_lab` (the registered scenario's `k`); given: `k = gain · κ_lab / σ̂0` |
//! | non-friction torques | removed: the rig's cogging and constant disturbance torque and the bent pendulum's offset set to 0 |

use crate::error::{ExperimentError, Result};
use crate::identify::Identification;
use crate::spec::{CompensatorSpec, DahlSource, FrictionSpec, ScenarioSpec};

use super::{Cell, DahlModel, Method, Mode, ParameterError, PlantFriction};

/// The lab's plant sub-step (s): [`crate::lab::SUBSTEPS`] per [`crate::lab::SAMPLE_PERIOD`].
pub const LAB_SUBSTEP: f64 = crate::lab::SAMPLE_PERIOD / crate::lab::SUBSTEPS as f64;

/// The registered lab scenario of `method` in `mode` (`lab-none-pos`, …).
///
/// # Errors
/// An unregistered scenario.
pub fn registered(method: Method, mode: Mode) -> Result<ScenarioSpec> {
    let stem = match method {
        Method::None => "lab-none",
        Method::FrictionFeedback => "lab-ffb",
        Method::Observer => "lab-dahl-observer",
    };
    crate::registry::find(&format!("{stem}-{}", mode.suffix()))
}

/// The Dahl model closest to a LuGre friction: its `σ0`, and the means of the two directions'
/// Coulomb and viscous levels, as `(σ0, fc, fv)`.
///
/// # Errors
/// [`ExperimentError::InvalidParameter`] if the friction is not an asymmetric LuGre or LuGre
/// model.
pub fn dahl_equivalent_of(friction: &FrictionSpec) -> Result<DahlModel> {
    match friction {
        FrictionSpec::AsymmetricLugre { sigma0, positive, negative, .. } => Ok((
            *sigma0,
            f64::midpoint(positive.coulomb, negative.coulomb),
            f64::midpoint(positive.viscous, negative.viscous),
        )),
        FrictionSpec::Lugre { sigma0, coulomb, viscous, .. } => Ok((*sigma0, *coulomb, *viscous)),
        _ => Err(ExperimentError::InvalidParameter {
            name: "lab friction",
            value: f64::NAN,
            reason: "the study needs a LuGre lab friction",
        }),
    }
}

/// The Dahl equivalent ([`dahl_equivalent_of`]) of the registered lab's friction, which is
/// the calibrated member's ([`crate::lab::family::Member::friction`]).
///
/// # Errors
/// As [`dahl_equivalent_of`], or an unregistered lab scenario.
pub fn dahl_equivalent() -> Result<DahlModel> {
    dahl_equivalent_of(&registered(Method::None, Mode::Position)?.friction)
}

/// The lab's encoder resolution (counts per revolution): the registered scenario's, i.e. the
/// calibrated member's.
///
/// # Errors
/// An unregistered lab scenario or a lab without encoders.
pub fn lab_encoder_counts() -> Result<u32> {
    registered(Method::None, Mode::Position)?.sensors.encoder_counts_per_rev.ok_or(
        ExperimentError::InvalidParameter {
            name: "lab sensors",
            value: f64::NAN,
            reason: "the study needs the lab's encoders",
        },
    )
}

/// The counts per revolution of `cell`'s encoders at its sample period: `N·h_lab/h`
/// (rounded), which holds the velocity quantum `2π/(N h)` at the cell's resolution level.
pub fn counts_at(cell: &Cell) -> u32 {
    let n = f64::from(cell.encoder_counts) * crate::lab::SAMPLE_PERIOD / cell.sample_period;
    n.round().clamp(1.0, f64::from(u32::MAX)) as u32
}

/// Plant sub-steps per sample at `h`: the lab's 1 ms sub-step (at least one).
pub fn substeps_at(h: f64) -> usize {
    ((h / LAB_SUBSTEP).round() as usize).max(1)
}

/// The scenario of one run: `method` in `cell` with noise seed index `seed` (added to
/// [`crate::lab::SEED`]) in `mode` — the registered scenario with the cell's factors set. For
/// the observer this is the thesis's identified procedure with `k = gain · k_lab`: the
/// registered scenario itself at the baseline.
///
/// # Errors
/// An unregistered lab scenario or a non-LuGre lab friction.
pub fn cell_spec_in(
    cell: &Cell,
    method: Method,
    seed: u64,
    horizon: f64,
    mode: Mode,
) -> Result<ScenarioSpec> {
    let mut spec = registered(method, mode)?;
    let lab_h = spec.sample_period;
    let dahl = dahl_equivalent_of(&spec.friction)?;
    spec.id = format!("study-{}-{}-{}", method.name(), mode.suffix(), seed);
    spec.horizon = horizon;
    spec.identification_horizon = horizon;
    spec.seed = crate::lab::SEED + seed;
    if cell.sample_period != lab_h {
        spec.sample_period = cell.sample_period;
        spec.substeps = Some(substeps_at(cell.sample_period));
    }
    spec.sensors.noise_std = spec.sensors.noise_std.map(|s| s * cell.noise);
    if spec.sensors.encoder_counts_per_rev.is_some() {
        spec.sensors.encoder_counts_per_rev = Some(counts_at(cell));
    }
    if !cell.torques {
        spec.sensors.pendulum_angle_offset = 0.0;
        if let Some(rig) = spec.rig.as_mut() {
            rig.cogging_amplitude = 0.0;
            rig.disturbance_torque = 0.0;
        }
    }
    if cell.plant == PlantFriction::Dahl {
        let (sigma0, coulomb, viscous) = dahl;
        spec.friction =
            FrictionSpec::Dahl(friction_models::DahlParams { sigma0, coulomb, viscous });
    }
    if method == Method::Observer {
        spec.compensator = CompensatorSpec::DahlObserver {
            parameters: DahlSource::Identified,
            k: cell.gain * crate::registry::LAB_OBSERVER_GAIN,
        };
    }
    Ok(spec)
}

/// [`cell_spec_in`] in position mode.
///
/// # Errors
/// As [`cell_spec_in`].
pub fn cell_spec(cell: &Cell, method: Method, seed: u64, horizon: f64) -> Result<ScenarioSpec> {
    cell_spec_in(cell, method, seed, horizon, Mode::Position)
}

/// The observer's given model in `cell`: `None` for identified parameters, else the Dahl
/// equivalent of the member's friction with `fc` and `σ0` scaled by `1 + e`.
///
/// # Errors
/// A non-LuGre lab friction.
pub fn given_model(cell: &Cell) -> Result<Option<DahlModel>> {
    Ok(match cell.parameters {
        ParameterError::Identified => None,
        ParameterError::Relative { error } => {
            let (sigma0, coulomb, viscous) = dahl_equivalent()?;
            Some((sigma0 * (1.0 + error), coulomb * (1.0 + error), viscous))
        }
    })
}

/// The observer's model in `cell`: `identified` for identified parameters, else
/// [`given_model`].
///
/// # Errors
/// A non-LuGre lab friction.
pub fn observer_model(cell: &Cell, identified: Option<DahlModel>) -> Result<Option<DahlModel>> {
    Ok(match cell.parameters {
        ParameterError::Identified => identified,
        ParameterError::Relative { .. } => given_model(cell)?,
    })
}

/// The observer's run in `cell` with the given model `model`: `k = gain · κ_lab / σ̂0`
/// (`lab_rate` = `κ_lab`).
///
/// # Errors
/// As [`cell_spec_in`].
pub fn observer_spec_in(
    cell: &Cell,
    seed: u64,
    horizon: f64,
    model: DahlModel,
    lab_rate: f64,
    mode: Mode,
) -> Result<ScenarioSpec> {
    let mut spec = cell_spec_in(cell, Method::Observer, seed, horizon, mode)?;
    let (sigma0, coulomb, viscous) = model;
    spec.compensator = CompensatorSpec::DahlObserver {
        parameters: DahlSource::Given(friction_models::DahlParams { sigma0, coulomb, viscous }),
        k: cell.gain * lab_rate / sigma0,
    };
    Ok(spec)
}

/// [`observer_spec_in`] in position mode.
///
/// # Errors
/// As [`cell_spec_in`].
pub fn observer_spec(
    cell: &Cell,
    seed: u64,
    horizon: f64,
    model: DahlModel,
    lab_rate: f64,
) -> Result<ScenarioSpec> {
    observer_spec_in(cell, seed, horizon, model, lab_rate, Mode::Position)
}

/// The run of `method` in `cell` on noise seed `seed` in `mode`: the scenario and, for an
/// identified observer, that it needs its identification (`true`).
///
/// # Errors
/// As [`cell_spec_in`].
pub fn run_spec(
    cell: &Cell,
    method: Method,
    seed: u64,
    horizon: f64,
    mode: Mode,
    lab_rate: f64,
) -> Result<ScenarioSpec> {
    match (method, given_model(cell)?) {
        (Method::Observer, Some(model)) => {
            observer_spec_in(cell, seed, horizon, model, lab_rate, mode)
        }
        _ => cell_spec_in(cell, method, seed, horizon, mode),
    }
}

/// The model `(σ̂0, f̂c, f̂v)` of an identification, if it found one.
pub fn model_of(id: &Identification) -> Option<DahlModel> {
    match id.identified {
        Some(crate::identify::Identified::Dahl(p)) => Some((p.sigma0, p.coulomb, p.viscous)),
        _ => None,
    }
}

/// Whether an identification failed because its estimates were not physical (a failed
/// experiment, not a diverged run): the identification's divergence reason says so.
pub fn identification_failed(id: &Identification) -> bool {
    id.identified.is_none()
        && id.divergence.as_ref().is_some_and(|d| d.reason.starts_with("identified parameters"))
}

/// The Dahl model identified by the thesis's procedure in `spec` (an identified observer
/// scenario), `None` if the identification run diverged or its estimates were not physical.
///
/// # Errors
/// A scenario error.
pub fn identify(spec: &ScenarioSpec) -> Result<Option<DahlModel>> {
    Ok(crate::identify::identify(spec)?.as_ref().and_then(model_of))
}
