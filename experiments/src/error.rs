//! The crate's error type.

use std::path::PathBuf;

/// Errors of the experiments crate.
///
/// Errors of the crates below are wrapped with `#[from]`; the variants here name what the
/// experiments layer itself can get wrong (unknown ids, bad configuration, I/O).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ExperimentError {
    /// A friction model rejected its parameters.
    #[error(transparent)]
    Friction(#[from] friction_models::FrictionError),
    /// The pendulum model rejected its parameters or a step failed.
    #[error(transparent)]
    Dynamics(#[from] furuta_dynamics::DynamicsError),
    /// An LQ design failed.
    #[error(transparent)]
    Control(#[from] control::ControlError),
    /// Identification failed.
    #[error(transparent)]
    Estimation(#[from] estimation::EstimationError),
    /// An observer rejected its parameters.
    #[error(transparent)]
    Observer(#[from] observers::ObserverError),
    /// A parameter of a scenario, the lab or the simulation loop is invalid.
    #[error("parameter `{name}` = {value} is invalid: {reason}")]
    InvalidParameter {
        /// The parameter's name.
        name: &'static str,
        /// The rejected value.
        value: f64,
        /// Why it was rejected.
        reason: &'static str,
    },
    /// An option of one plant kind given to the other: a Furuta-pendulum option on a single
    /// axis (`[plant] kind = "axis"`), or the reverse.
    #[error("`{option}` does not apply to the scenario's plant, a {plant}")]
    WrongPlant {
        /// The option (its key in a config).
        option: &'static str,
        /// The plant it was given to ([`crate::axis_loop::AXIS`] or
        /// [`crate::axis_loop::PENDULUM`]).
        plant: &'static str,
    },
    /// A scenario id that cannot be one file-name component.
    #[error("scenario id `{id}` is invalid: {reason}")]
    InvalidId {
        /// The rejected id.
        id: String,
        /// Why.
        reason: &'static str,
    },
    /// Two scenarios of one run have the same id.
    #[error("scenario id `{id}` appears twice in one run (ids name the output files)")]
    DuplicateId {
        /// The repeated id.
        id: String,
    },
    /// The identification a scenario needs failed.
    #[error("identification for `{id}` failed: {reason}")]
    Identification {
        /// The scenario.
        id: String,
        /// The identification's error.
        reason: String,
    },
    /// Another running process writes the output folder.
    #[error("{path}: the output folder is being written by process {pid}")]
    OutputLocked {
        /// The lock file.
        path: PathBuf,
        /// The process holding it (0 if unknown).
        pid: u32,
    },
    /// No scenario has this id.
    #[error("unknown scenario id `{id}` (run `furuta list` for the ids)")]
    UnknownScenario {
        /// The id that was asked for.
        id: String,
    },
    /// A scenario configuration file could not be read or parsed.
    #[error("{file}:{line}:{column}: {reason}")]
    Config {
        /// The file.
        file: PathBuf,
        /// 1-based line of the offending key or value (0 if unknown).
        line: usize,
        /// 1-based column (0 if unknown).
        column: usize,
        /// What is wrong.
        reason: String,
    },
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// Serialising an output (CSV, JSON, TOML) failed.
    #[error("cannot serialise {what}: {reason}")]
    Serialise {
        /// What was being written.
        what: &'static str,
        /// The serialiser's message.
        reason: String,
    },
    /// The lab calibration failed (the optimiser, or a stored calibration that does not
    /// parse or is stale).
    #[error("lab calibration, {stage}: {reason}")]
    Calibration {
        /// The stage that failed.
        stage: &'static str,
        /// What went wrong.
        reason: String,
    },
    /// Drawing a figure failed.
    #[error("figure `{figure}`: {reason}")]
    Plot {
        /// The figure's file stem.
        figure: String,
        /// The backend's message.
        reason: String,
    },
    /// A sweep file, shard, sweep output folder or merge is invalid ([`crate::sweep`]).
    #[error(transparent)]
    Sweep(#[from] crate::sweep::SweepError),
}

/// Result alias of the crate.
pub type Result<T> = core::result::Result<T, ExperimentError>;
