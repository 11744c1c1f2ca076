//! The study's vocabulary: a cell (one level of every factor), its plant friction and
//! observer parameters, the compared methods, the factors and the modes.

use serde::{Deserialize, Serialize};

/// The plant friction of a cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PlantFriction {
    /// The Dahl model closest to the member's friction ([`super::dahl_equivalent`]).
    Dahl,
    /// The member's asymmetric LuGre friction with Stribeck effect.
    Lugre,
}

impl PlantFriction {
    /// Short name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Dahl => "dahl",
            Self::Lugre => "lugre",
        }
    }
}

/// Where the observer's parameters come from in a cell.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum ParameterError {
    /// The thesis's procedure: an identification run (RLS, SPEC §4.3) in the cell's
    /// conditions, then the evaluation run with the frozen estimates.
    Identified,
    /// The true (Dahl-equivalent) parameters with `fc` and `σ0` scaled by `1 + e`.
    Relative {
        /// `e` (−0.3 … 0.3).
        error: f64,
    },
}

impl ParameterError {
    /// Label for tables: `identified` or `+15 %`.
    pub fn label(self) -> String {
        match self {
            Self::Identified => "identified".to_owned(),
            Self::Relative { error } => format!("{:+.0} %", error * 100.0),
        }
    }
}

/// One cell of the study: a level of every factor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Cell {
    /// Sample period (s).
    pub sample_period: f64,
    /// Velocity-noise level, a multiple of the member's standard deviations.
    pub noise: f64,
    /// Encoder resolution: counts per revolution at the lab's 10 ms (at `h` the encoders have
    /// `N·h_lab/h`, [`super::wiring::counts_at`]).
    pub encoder_counts: u32,
    /// Plant friction.
    pub plant: PlantFriction,
    /// Observer parameters.
    pub parameters: ParameterError,
    /// Observer gain: a multiple of the lab's `k` (identified) or integral rate (given).
    pub gain: f64,
    /// Whether the rig's non-friction torques (cogging, constant disturbance torque,
    /// pendulum offset) are present.
    pub torques: bool,
}

/// `(h, noise, N, plant, torques)`: what the observer-independent runs and the
/// identification depend on.
pub(crate) type PlantKey = (u64, u64, u32, PlantFriction, bool);

impl Cell {
    pub(crate) fn same(&self, other: &Self) -> bool {
        self == other
    }

    /// The key of the runs that do not depend on the observer (none, friction feedback).
    pub(crate) fn plant_key(&self) -> PlantKey {
        (
            self.sample_period.to_bits(),
            self.noise.to_bits(),
            self.encoder_counts,
            self.plant,
            self.torques,
        )
    }
}

/// The compared methods.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// No compensation (`lab-none`).
    None,
    /// Friction feedback (`lab-ffb`).
    FrictionFeedback,
    /// The Dahl observer (`lab-dahl-observer`) with the cell's parameters and gain.
    Observer,
}

impl Method {
    /// All methods, in table order.
    pub const ALL: [Method; 3] = [Method::None, Method::FrictionFeedback, Method::Observer];

    /// Short name.
    pub fn name(self) -> &'static str {
        match self {
            Self::None => "none",
            Self::FrictionFeedback => "ffb",
            Self::Observer => "observer",
        }
    }
}

/// The factors: those moved one at a time ([`Factor::ONE_AT_A_TIME`]) and those of the
/// factorial ([`Factor::FACTORIAL`], where [`Factor::Sensors`] moves noise and resolution
/// together).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Factor {
    /// Sample period, the velocity quantum held.
    SamplePeriod,
    /// Velocity noise.
    Noise,
    /// Encoder resolution.
    EncoderCounts,
    /// Sensor quality: velocity noise and encoder resolution together (factorial).
    Sensors,
    /// Plant friction model.
    PlantFriction,
    /// Observer parameter error.
    ParameterError,
    /// Observer gain.
    Gain,
    /// The rig's non-friction torques.
    Torques,
}

impl Factor {
    /// The factors moved one at a time.
    pub const ONE_AT_A_TIME: [Factor; 7] = [
        Factor::SamplePeriod,
        Factor::Noise,
        Factor::EncoderCounts,
        Factor::PlantFriction,
        Factor::ParameterError,
        Factor::Gain,
        Factor::Torques,
    ];

    /// The factorial's factors: bit `i` of a mask is `FACTORIAL[i]` at its ideal level.
    pub const FACTORIAL: [Factor; 6] = [
        Factor::SamplePeriod,
        Factor::Sensors,
        Factor::PlantFriction,
        Factor::ParameterError,
        Factor::Gain,
        Factor::Torques,
    ];

    /// The name used in the generated text.
    pub fn name(self) -> &'static str {
        match self {
            Self::SamplePeriod => "the sample period (velocity quantum held)",
            Self::Noise => "the velocity noise",
            Self::EncoderCounts => "the encoder resolution",
            Self::Sensors => "the sensor quality (velocity noise and encoder resolution)",
            Self::PlantFriction => "the friction model mismatch (LuGre plant, Dahl observer)",
            Self::ParameterError => "the observer's parameter error",
            Self::Gain => "the observer gain",
            Self::Torques => "the non-friction torques (cogging, constant torque, pendulum offset)",
        }
    }

    /// Short column name.
    pub fn short(self) -> &'static str {
        match self {
            Self::SamplePeriod => "h",
            Self::Noise => "noise",
            Self::EncoderCounts => "counts",
            Self::Sensors => "sensors",
            Self::PlantFriction => "plant",
            Self::ParameterError => "parameters",
            Self::Gain => "k",
            Self::Torques => "torques",
        }
    }
}

/// A Dahl model `(σ0, fc, fv)`.
pub type DahlModel = (f64, f64, f64);

/// Position or velocity mode of a study run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mode {
    /// Hold φ = 0 (`-pos`, the thesis's lab table).
    Position,
    /// Track φ̇_ref (`-vel`).
    Velocity,
}

impl Mode {
    /// Registry suffix.
    pub fn suffix(self) -> &'static str {
        match self {
            Self::Position => "pos",
            Self::Velocity => "vel",
        }
    }
}
