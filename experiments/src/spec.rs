//! [`ScenarioSpec`]: everything that defines one run, as plain data (serde, TOML configs).
//!
//! The registry ([`crate::registry`]) builds the thesis's scenarios from these structs, the
//! CLI reads user scenarios from TOML into them, and [`crate::scenario`] turns a spec into a
//! closed loop. Unknown keys are rejected everywhere (`deny_unknown_fields`). Where a
//! lower crate's parameter type has the spec's fields, the spec holds that type (their
//! `serde` feature), so the parameter sets are declared once: `LumpedParams`, `DahlParams`,
//! `CoulombViscousParams`.

pub mod rig;

use friction_models::{CoulombViscousParams, DahlParams, LuGreParams, MicroDamping};
use furuta_dynamics::LumpedParams;
use observers::Gain;
use serde::{Deserialize, Serialize};

use crate::axis_spec::AxisSpec;
use crate::lq_weights::WeightMatrix;
pub use rig::RigSpec;

fn default_horizon() -> f64 {
    20.0
}
fn default_initial_theta() -> f64 {
    ScenarioSpec::DEFAULT_INITIAL_THETA
}
fn default_factor() -> f64 {
    1.0
}
fn default_gain() -> f64 {
    1.0
}
fn default_amplitude() -> f64 {
    1.0
}
fn default_angular_frequency() -> f64 {
    std::f64::consts::PI / 10.0
}
fn default_dead_zone() -> f64 {
    0.01
}
fn default_exponent() -> f64 {
    2.0
}

/// Longest scenario id (bytes).
pub const MAX_ID_LEN: usize = 100;

/// Checks that `id` is one safe file-name component: 1 to [`MAX_ID_LEN`] ASCII letters,
/// digits, `-`, `_` or `.`, starting with a letter or digit (so no `..`, no path separator,
/// no hidden or absolute name). The id names the scenario's output files: `ID.csv`,
/// `ID-identification.csv` ([`IDENTIFICATION_SUFFIX`]), `ID.png`, `ID.svg`; an id ending in
/// that suffix is refused, so that no scenario's files can be another's.
///
/// # Errors
/// [`crate::ExperimentError::InvalidId`].
pub fn check_id(id: &str) -> crate::Result<()> {
    let bad = |reason| Err(crate::ExperimentError::InvalidId { id: id.to_owned(), reason });
    if id.is_empty() || id.len() > MAX_ID_LEN {
        return bad("must be 1 to 100 characters long");
    }
    if !id.bytes().all(|b| b.is_ascii_alphanumeric() || matches!(b, b'-' | b'_' | b'.')) {
        return bad("may only contain ASCII letters, digits, '-', '_' and '.'");
    }
    if !id.as_bytes().first().is_some_and(u8::is_ascii_alphanumeric) {
        return bad("must start with a letter or a digit");
    }
    if id.to_ascii_lowercase().ends_with(IDENTIFICATION_SUFFIX) {
        return bad(
            "must not end in `-identification`: `X-identification.csv` is the identification \
             trace of scenario `X`",
        );
    }
    Ok(())
}

/// The suffix of a scenario's identification-trace file stem (`ID-identification.csv`).
pub const IDENTIFICATION_SUFFIX: &str = "-identification";

/// Checks that the ids of one run are valid and distinct, also when letter case is ignored
/// (`A.csv` and `a.csv` are one file on a case-insensitive file system).
///
/// # Errors
/// [`crate::ExperimentError::InvalidId`] or [`crate::ExperimentError::DuplicateId`].
pub fn check_ids<'a>(ids: impl IntoIterator<Item = &'a str>) -> crate::Result<()> {
    let mut seen = std::collections::BTreeSet::new();
    for id in ids {
        check_id(id)?;
        if !seen.insert(id.to_ascii_lowercase()) {
            return Err(crate::ExperimentError::DuplicateId { id: id.to_owned() });
        }
    }
    Ok(())
}

/// A complete description of one run (SPEC §5).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioSpec {
    /// The scenario id (e.g. `sim-dahl-pos`).
    pub id: String,
    /// One line describing the scenario.
    #[serde(default)]
    pub description: String,
    /// The pendulum.
    #[serde(default)]
    pub plant: PlantSpec,
    /// The arm friction of the plant.
    pub friction: FrictionSpec,
    /// Position or velocity mode, with the reference.
    pub mode: ModeSpec,
    /// The LQ design.
    #[serde(default)]
    pub design: DesignSpec,
    /// Sample period `h` of the controller (s).
    pub sample_period: f64,
    /// Horizon `T` of the evaluation run (s).
    #[serde(default = "default_horizon")]
    pub horizon: f64,
    /// Horizon of the identification run of identified scenarios (s).
    #[serde(default = "default_horizon")]
    pub identification_horizon: f64,
    /// Initial pendulum angle θ(0) from upright (rad); the rest of the state is 0.
    #[serde(default = "default_initial_theta")]
    pub initial_theta: f64,
    /// The friction compensation.
    #[serde(default)]
    pub compensator: CompensatorSpec,
    /// The sensors (exact by default).
    #[serde(default)]
    pub sensors: SensorSpec,
    /// The actuator (ideal by default).
    #[serde(default)]
    pub actuator: ActuatorSpec,
    /// Seed of the sensor noise.
    #[serde(default)]
    pub seed: u64,
    /// Plant sub-steps per sample (default: the plant's own choice, sub-steps ≤ 1 ms; the
    /// `sim-static*` scenarios set [`crate::registry::SIM_STATIC_SUBSTEPS`] = 64).
    #[serde(default)]
    pub substeps: Option<usize>,
    /// The rig of the virtual-lab family ([`crate::lab::rig`]): actuator chain, cogging,
    /// friction ripple and drift, differentiated encoder velocities, backlash. None: the
    /// plain plant behind the actuator with the sensor spec's sensors.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rig: Option<RigSpec>,
    /// The pendulum model the controller knows: the LQ design, the friction estimate of
    /// SPEC §4.1 and the disturbance observer's inertia use it, while `plant` is the pendulum
    /// that is simulated. None: the plant itself (no model error). The staged LuGre
    /// identification simulates its own experiments and uses `plant`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<PlantSpec>,
}

impl ScenarioSpec {
    /// `initial_theta` when a config does not give it (an axis refuses any other value).
    pub const DEFAULT_INITIAL_THETA: f64 = 0.1;

    /// The common settings of SPEC §5 for `stem` in `mode` (id `stem-pos`/`stem-vel`): the
    /// `lund-2002` plant with `friction`, `θ(0) = 0.1`, 20 s runs and identification runs,
    /// and the simulation's defaults — `h = 1 ms`, continuous design with factor 1, exact
    /// sensors, ideal actuator, seed 0, the plant's own sub-steps, no rig. The lab and the
    /// tracks change the fields that differ.
    pub fn thesis_base(
        stem: &str,
        description: &str,
        friction: FrictionSpec,
        compensator: CompensatorSpec,
        mode: ModeSpec,
    ) -> Self {
        Self {
            id: format!("{stem}-{}", mode.short()),
            description: description.to_owned(),
            plant: PlantSpec::Lund2002,
            friction,
            mode,
            design: DesignSpec::default(),
            sample_period: 1e-3,
            horizon: 20.0,
            identification_horizon: 20.0,
            initial_theta: 0.1,
            compensator,
            sensors: SensorSpec::default(),
            actuator: ActuatorSpec::default(),
            seed: 0,
            substeps: None,
            rig: None,
            model: None,
        }
    }

    /// The pendulum model the controller knows: `model`, or the plant without one.
    pub fn controller_model(&self) -> &PlantSpec {
        self.model.as_ref().unwrap_or(&self.plant)
    }
}

/// The plant: the Furuta pendulum's parameters (`preset = "lund-2002"` or `"lumped"`), or a
/// single axis (`kind = "axis"`, [`crate::axis_spec`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum PlantSpec {
    /// The Lund robot-lab pendulum, SPEC §1.2.
    #[default]
    Lund2002,
    /// Lumped parameters of SPEC §1.1.
    /// (furuta-dynamics' own parameter type: `jp`, `ja`, `gamma`, `delta`).
    Lumped(LumpedParams),
    /// A single rotary or linear axis `J a = u − F` (issue 27).
    Axis(AxisSpec),
}

impl PlantSpec {
    /// The axis, if this is one.
    pub fn axis(&self) -> Option<&AxisSpec> {
        match self {
            Self::Axis(a) => Some(a),
            _ => None,
        }
    }
}

/// The pendulum's TOML/JSON form (tag `preset`), unchanged by the axis.
#[derive(Serialize, Deserialize)]
#[serde(tag = "preset", rename_all = "kebab-case", deny_unknown_fields)]
enum PendulumForm {
    #[serde(rename = "lund-2002")]
    Lund2002,
    Lumped(LumpedParams),
}

/// The axis's form (tag `kind`).
#[derive(Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
enum AxisForm {
    Axis(AxisSpec),
}

/// Keys of the pendulum's table, refused on an axis with a message saying so.
const PENDULUM_KEYS: [&str; 5] = ["preset", "jp", "ja", "gamma", "delta"];

impl Serialize for PlantSpec {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match *self {
            Self::Lund2002 => PendulumForm::Lund2002.serialize(s),
            Self::Lumped(p) => PendulumForm::Lumped(p).serialize(s),
            Self::Axis(a) => AxisForm::Axis(a).serialize(s),
        }
    }
}

impl<'de> Deserialize<'de> for PlantSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::Error as _;
        // A table with `kind` is an axis, any other the pendulum (its `preset` tag).
        let value = toml::Value::deserialize(d)?;
        if let Some(kind) = value.get("kind") {
            if let Some(key) = PENDULUM_KEYS.iter().find(|k| value.get(**k).is_some()) {
                return Err(D::Error::custom(format!(
                    "`plant.{key}` is a Furuta pendulum parameter; a plant with `kind = {kind}` takes `inertia` or `mass`"
                )));
            }
            return AxisForm::deserialize(value)
                .map(|AxisForm::Axis(a)| Self::Axis(a))
                .map_err(|e| D::Error::custom(e.message().trim()));
        }
        match PendulumForm::deserialize(value) {
            Ok(PendulumForm::Lund2002) => Ok(Self::Lund2002),
            Ok(PendulumForm::Lumped(p)) => Ok(Self::Lumped(p)),
            Err(e) => Err(D::Error::custom(e.message().trim())),
        }
    }
}

/// One direction's Stribeck curve and viscous term (LuGre plant friction).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StribeckSpec {
    /// Coulomb level `fc` (N·m).
    pub coulomb: f64,
    /// Stiction level `fs ≥ fc` (N·m).
    pub stiction: f64,
    /// Stribeck velocity `vs` (rad/s).
    pub stribeck_velocity: f64,
    /// Viscous coefficient `σ2` (N·m·s/rad).
    pub viscous: f64,
}

/// The plant's arm friction (SPEC §2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "kebab-case", deny_unknown_fields)]
pub enum FrictionSpec {
    /// No friction.
    None,
    /// `fc sgn(φ̇) + fv φ̇` through the low pass `1/(τ s + 1)` (a plant state; `sim-static`).
    FilteredCoulombViscous {
        /// Coulomb level `fc`.
        coulomb: f64,
        /// Viscous coefficient `fv`.
        viscous: f64,
        /// Low-pass time constant `τ` (s).
        time_constant: f64,
    },
    /// Dahl, thesis eq. 1–2.
    /// (friction-models' own parameter type: `sigma0`, `coulomb`, `viscous`).
    Dahl(DahlParams),
    /// Symmetric LuGre with constant `σ1`.
    Lugre {
        /// Stiffness `σ0`.
        sigma0: f64,
        /// Micro-damping `σ1`.
        sigma1: f64,
        /// Coulomb level `fc`.
        coulomb: f64,
        /// Stiction level `fs`.
        stiction: f64,
        /// Stribeck velocity `vs`.
        stribeck_velocity: f64,
        /// Viscous coefficient `σ2` (the `viscous` of every model; `sigma2` is accepted too,
        /// friction-models' former name for it).
        #[serde(alias = "sigma2")]
        viscous: f64,
    },
    /// Coulomb, viscous or both, `fc sgn(v) + fv v` (a plain static map: the body sticks at
    /// `v = 0` exactly, resolved set-valued by the plant's step).
    CoulombViscous {
        /// Coulomb level `fc` (≥ 0).
        coulomb: f64,
        /// Viscous coefficient `fv` (≥ 0).
        viscous: f64,
    },
    /// Stiction with the Stribeck curve, `g(v) sgn(v) + fv v`,
    /// `g = fc + (fs − fc) e^{−|v/vs|^δ}`.
    Stribeck {
        /// Coulomb level `fc`.
        coulomb: f64,
        /// Stiction level `fs ≥ fc`.
        stiction: f64,
        /// Stribeck velocity `vs`.
        stribeck_velocity: f64,
        /// Viscous coefficient `fv`.
        viscous: f64,
        /// Stribeck exponent `δ`, default 2.
        #[serde(default = "default_exponent")]
        exponent: f64,
    },
    /// Karnopp stick/slip on the Stribeck map: inside `|v| < stick_velocity` the friction
    /// cancels the applied force up to the break-away level `fs`.
    Karnopp {
        /// Coulomb level `fc`.
        coulomb: f64,
        /// Stiction (break-away) level `fs ≥ fc`.
        stiction: f64,
        /// Stribeck velocity `vs`.
        stribeck_velocity: f64,
        /// Viscous coefficient `fv`.
        viscous: f64,
        /// Stribeck exponent `δ`, default 2.
        #[serde(default = "default_exponent")]
        exponent: f64,
        /// Half-width of the stick band (rad/s or m/s).
        stick_velocity: f64,
    },
    /// LuGre with direction-dependent Stribeck curves (the virtual lab).
    AsymmetricLugre {
        /// Stiffness `σ0` (shared).
        sigma0: f64,
        /// Micro-damping `σ1` (shared, constant).
        sigma1: f64,
        /// Curve for `φ̇ > 0`.
        positive: StribeckSpec,
        /// Curve for `φ̇ < 0` (positive levels).
        negative: StribeckSpec,
    },
}

/// Position or velocity mode (SPEC §5).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum ModeSpec {
    /// Hold `φ = 0`, position design `Q = diag(100, 1, 5, 0.1)`, `R = 70`.
    Position,
    /// Track `φ̇_ref(t) = A sin(−ω t)`, velocity design `Q = diag(100, 1, 10)`, `R = 60`
    /// recomputed every sample at `φ̇0 = φ̇_ref(t_k)`.
    Velocity {
        /// Amplitude `A` (rad/s), default 1.
        #[serde(default = "default_amplitude")]
        amplitude: f64,
        /// Angular frequency `ω` (rad/s), default π/10.
        #[serde(default = "default_angular_frequency")]
        angular_frequency: f64,
    },
}

impl ModeSpec {
    /// The thesis's velocity reference `φ̇_ref(t) = sin(−πt/10)`.
    pub fn thesis_velocity() -> Self {
        Self::Velocity { amplitude: 1.0, angular_frequency: default_angular_frequency() }
    }

    /// Short name used in ids: `pos` or `vel`.
    pub fn short(&self) -> &'static str {
        match self {
            Self::Position => "pos",
            Self::Velocity { .. } => "vel",
        }
    }
}

/// Continuous (CARE) or discrete (ZOH + DARE) design.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum DesignKind {
    /// CARE on the continuous model (simulation, SPEC §5.1).
    #[default]
    Continuous,
    /// ZOH at the sample period, then DARE (the lab, SPEC §5.2).
    Discrete,
}

/// The LQ design.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DesignSpec {
    /// CARE or ZOH + DARE.
    #[serde(default)]
    pub kind: DesignKind,
    /// Multiplier on the state feedback (the lab's factor 2, thesis §7).
    #[serde(default = "default_factor")]
    pub factor: f64,
    /// State weight `Q` of the design, a diagonal or a full matrix ([`crate::lq_weights`]);
    /// none: the mode's (pendulum: SPEC §3.1; axis: [`crate::axis_loop::AXIS_Q`]). The cost
    /// `J` keeps the mode's own weights.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub q: Option<WeightMatrix>,
    /// Input weight `R` of the design; none: the mode's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub r: Option<f64>,
}

impl Default for DesignSpec {
    fn default() -> Self {
        Self { kind: DesignKind::Continuous, factor: 1.0, q: None, r: None }
    }
}

/// Where a compensator's friction parameters come from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "source", rename_all = "kebab-case", deny_unknown_fields)]
pub enum StaticSource {
    /// Given values (the oracle scenarios).
    /// (friction-models' own parameter type: `coulomb`, `viscous`).
    Given(CoulombViscousParams),
    /// Identified by RLS in an identification run (SPEC §4.2).
    Identified {
        /// Two parameters per direction (4 in all, the lab) instead of one symmetric pair.
        #[serde(default)]
        per_direction: bool,
    },
}

/// Where the Dahl observer's parameters come from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "source", rename_all = "kebab-case", deny_unknown_fields)]
pub enum DahlSource {
    /// Given values (the oracle scenario).
    /// (friction-models' own parameter type: `sigma0`, `coulomb`, `viscous`).
    Given(DahlParams),
    /// Identified by the Dahl regression in an identification run (SPEC §4.3).
    Identified,
}

/// The friction compensation (SPEC §3.2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum CompensatorSpec {
    /// `u = v`.
    #[default]
    None,
    /// `u = v + F̂(φ̇)`, a Coulomb + viscous map with a dead zone.
    StaticMap {
        /// Parameter source.
        parameters: StaticSource,
        /// `F̂ = 0` for `|φ̇| <` this (rad/s), default 0.01.
        #[serde(default = "default_dead_zone")]
        dead_zone: f64,
    },
    /// `u_k = v_k + Ki I_k`, `I_{k+1} = I_k + h v_k`.
    Pi {
        /// Integral gain `Ki` (1/s).
        ki: f64,
        /// Ramp `Ki` linearly from 0 over this time (s); none by default.
        #[serde(default)]
        ramp_time: Option<f64>,
    },
    /// The §4.1 friction estimate through a saturation and `1/(τ s + 1)`, added to `v`.
    FrictionFeedback {
        /// Low-pass time constant `τ` (s).
        time_constant: f64,
        /// Saturation level of the estimate (N·m).
        saturation: f64,
    },
    /// `u = v + F̂` from a Dahl observer.
    DahlObserver {
        /// Parameter source.
        parameters: DahlSource,
        /// Theorem 3.2 gain `k` in `K = k v` (rad/(s·N·m)); 0 means `K = 0`.
        #[serde(default)]
        k: f64,
    },
    /// `u = v + F̂` from a LuGre observer (the LuGre track).
    LugreObserver(LugreObserverSpec),
    /// `u = v + d̂` from a disturbance observer (the LuGre track).
    DisturbanceObserver(DisturbanceObserverSpec),
    /// `u = v + F̂` from an adaptive LuGre observer (the LuGre track).
    AdaptiveLugreObserver(AdaptiveObserverSpec),
}

impl CompensatorSpec {
    /// Whether the scenario needs an identification run first.
    pub fn needs_identification(&self) -> bool {
        matches!(
            self,
            Self::StaticMap { parameters: StaticSource::Identified { .. }, .. }
                | Self::DahlObserver { parameters: DahlSource::Identified, .. }
        )
    }
}

/// The sensors (SPEC §5.2; exact by default).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct SensorSpec {
    /// Encoder counts per revolution for θ and φ; none: exact angles.
    #[serde(default)]
    pub encoder_counts_per_rev: Option<u32>,
    /// Gaussian noise standard deviations on (θ, θ̇, φ, φ̇).
    #[serde(default)]
    pub noise_std: [f64; 4],
    /// Bent pendulum: measured θ = true θ + offset (rad).
    #[serde(default)]
    pub pendulum_angle_offset: f64,
}

/// The actuator.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActuatorSpec {
    /// Delivered torque per commanded torque.
    #[serde(default = "default_gain")]
    pub gain: f64,
    /// Symmetric saturation of the command (N·m); none by default.
    #[serde(default)]
    pub saturation: Option<f64>,
}

impl Default for ActuatorSpec {
    fn default() -> Self {
        Self { gain: 1.0, saturation: None }
    }
}

fn default_micro_damping_constant() -> bool {
    true
}

/// Given LuGre parameters (constant `σ1`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LugreValues {
    /// Stiffness `σ0`.
    pub sigma0: f64,
    /// Micro-damping `σ1`.
    pub sigma1: f64,
    /// Coulomb level `fc`.
    pub coulomb: f64,
    /// Stiction level `fs`.
    pub stiction: f64,
    /// Stribeck velocity `vs`.
    pub stribeck_velocity: f64,
    /// Viscous coefficient `σ2` (`sigma2` is accepted too).
    #[serde(alias = "sigma2")]
    pub viscous: f64,
    /// Constant micro-damping (the only kind offered here; kept for the file format).
    #[serde(default = "default_micro_damping_constant")]
    pub constant_micro_damping: bool,
}

impl LugreValues {
    /// The friction-models parameter set.
    pub fn params(&self) -> LuGreParams {
        LuGreParams {
            sigma0: self.sigma0,
            sigma1: self.sigma1,
            viscous: self.viscous,
            coulomb: self.coulomb,
            stiction: self.stiction,
            stribeck_velocity: self.stribeck_velocity,
            micro_damping: MicroDamping::Constant,
        }
    }
}

/// Where a LuGre-model observer's parameters come from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "source", rename_all = "kebab-case", deny_unknown_fields)]
pub enum LugreSource {
    /// Given values (the oracle).
    Given(LugreValues),
    /// The staged identification of SPEC §4.4 on the scenario's plant.
    Identified,
}

/// The correction term of the LuGre observer.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "theorem", rename_all = "kebab-case", deny_unknown_fields)]
pub enum LugreGainSpec {
    /// `K = 0`.
    None,
    /// Theorem 3.1, `K = −(σ0/ρ)(1 − σ1|v|/g) y`, `y = −2 R v`.
    #[serde(rename = "3.1")]
    PassiveOutput {
        /// Storage weight `ρ > 0`.
        rho: f64,
    },
    /// Theorem 3.2, `K = k (1 − σ1|v|/g) v`.
    #[serde(rename = "3.2")]
    Control {
        /// Gain `k > 0` (rad/(s·N·m)).
        k: f64,
    },
}

impl LugreGainSpec {
    /// The observers crate's gain.
    pub fn gain(self) -> Gain {
        match self {
            Self::None => Gain::None,
            Self::PassiveOutput { rho } => Gain::PassiveOutput { rho },
            Self::Control { k } => Gain::Control { k },
        }
    }
}

/// `u = v + F̂` from a LuGre observer.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LugreObserverSpec {
    /// Parameter source.
    pub parameters: LugreSource,
    /// Correction term.
    pub gain: LugreGainSpec,
}

/// `u = v + d̂` from the disturbance observer (`J` = the plant's `Ja`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DisturbanceObserverSpec {
    /// Bandwidth `ω0` (rad/s): both error poles at `−ω0`.
    pub bandwidth: f64,
}

/// `u = v + F̂` from the adaptive LuGre observer.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AdaptiveObserverSpec {
    /// Nominal model.
    pub parameters: LugreSource,
    /// Storage weight `ρ` of its Theorem 3.1 correction.
    pub rho: f64,
    /// Adaptation gain `γ`.
    pub adaptation_gain: f64,
}
