//! The virtual lab of SPEC §5.2: the thesis's §7 experiments on a simulated pendulum, as a
//! documented **family of rig models** calibrated against all of §7's evidence (issue 12).
//!
//! - [`family`]: the family as a bounded parameter vector (below), [`family::Member`] turns a
//!   vector into a scenario's friction, sensors, actuator and [`RigSpec`];
//! - [`rig`]: [`LabRig`], the plant of a family member (D/A step, transport delay, motor lag,
//!   dead zone, cogging, position-dependent and drifting friction);
//! - [`sensors`](mod@sensors): [`LabSensors`], encoders with a seeded count phase, backlash and
//!   velocities from backward differences of the quantised angles or analog signals;
//! - [`calibrated`](mod@calibrated): the stored best vector, which every `lab-*` scenario uses ([`spec`]).
//!
//! The calibration that found it is an application above the pipeline: [`crate::calibration`]
//! (the cost, the scan and restarts, the ensemble, the held-out predictions; its
//! [`evidence`](crate::calibration::evidence) and [`margin`](crate::calibration::margin)).
//!
//! Fixed for every member: `h` = 10 ms, ZOH + DARE design with the §3.1 `Q`, `R`, the
//! thesis's feedback factor 2 ([`FEEDBACK_FACTOR`]), LuGre
//! `σ1 = 0.02` with the viscous levels 0.04/0.05 × the friction scale.
//!
//! # The family
//!
//! [`family::PARAMETERS`] lists the 25 parameters with their bounds and a physical
//! justification each: friction level, asymmetry, `fs/fc`, Stribeck velocity, bristle
//! stiffness `σ0`, position ripple and warm-up drift of the friction level, actuator gain,
//! dead zone, D/A quantisation, fractional and whole-sample delay, current-loop lag,
//! cogging, a constant disturbance torque, pendulum offset, encoder resolution, the velocity source (backward
//! differences of the quantised encoder angles, or analog velocity signals), a filter on
//! the velocities, velocity noise, backlash. The
//! table with the calibrated values, the ensemble's spreads, the evidence met and missed and
//! the held-out predictions is generated from the stored calibration into the experiments
//! README ([`crate::calibration::markdown`]; a test keeps it equal to the stored result).
//!
//! On a family rig, a negative identified Dahl viscous level is projected onto 0
//! (`estimation::DahlIdentifier::with_viscous_projection`): stiff bristles and cogging leave
//! the viscous level unresolvable, and the thesis used its estimates as they came.
//!
//! Today's pre-family lab ([`spec_with_scale`] at [`FRICTION_SCALE`]: no rig, white velocity
//! noise, true velocities) is the family's `today` point and the first point of the scan;
//! `tests/scenarios.rs` keeps its old calibration check.
//!
//! The lab's position-mode `J` moves with rounding-level changes and between noise seeds
//! (stick-slip under quantised sensors: about ±2 % on today's member; on the calibrated one
//! a single run's spread between seeds is 3–6 %, 31 % for the static map, as `report.md`
//! states), so every statistic is a mean over noise seeds: the calibration
//! uses 4 seeds and reports on 8 others (experiments README, virtual lab).

pub mod calibrated;
pub mod family;
pub mod rig;
pub mod sensors;

pub use rig::{LabRig, RigSpec};
pub use sensors::LabSensors;

use crate::spec::{
    ActuatorSpec, CompensatorSpec, DesignKind, DesignSpec, FrictionSpec, ModeSpec, ScenarioSpec,
    SensorSpec, StribeckSpec,
};

/// Sample period of the lab (s).
pub const SAMPLE_PERIOD: f64 = 0.01;
/// The thesis's factor on the state feedback.
pub const FEEDBACK_FACTOR: f64 = 2.0;
/// Delivered torque per commanded torque (the motor constant is lower than assumed).
pub const ACTUATOR_GAIN: f64 = 0.6;
/// Today's lab's encoder resolution on θ and φ (counts per revolution); a family member's is
/// its `encoder_counts` parameter.
pub const ENCODER_COUNTS: u32 = 4096;
/// Noise standard deviations on (θ, θ̇, φ, φ̇): angles are quantised instead.
pub const NOISE_STD: [f64; 4] = [0.0, 0.01, 0.0, 0.01];
/// Measured θ = true θ + this (rad): the bent pendulum.
pub const PENDULUM_OFFSET: f64 = 0.004;
/// Seed of the sensor noise.
pub const SEED: u64 = 2004;
/// The one calibrated number (see the module docs): the bisection of
/// `examples/calibrate_lab.rs` (at commit b372d16) found J(lab-none-pos) = 1.2586 at 0.5375 (J = 1.131 at 0.5,
/// 1.339 at 0.55, 5.51 at 1) with the plant of that time. With the current plant step (the
/// mean friction force held over each sub-step) `lab-none-pos` gives 1.267 at 0.5375
/// (1.254 ± 0.011 over `study-observer`'s 4 noise seeds): within 1 % of the thesis's 1.255
/// and inside the lab's ≈ ±2 % sensitivity to rounding-level changes (experiments README),
/// so the value is kept.
pub const FRICTION_SCALE: f64 = 0.5375;
/// Plant sub-steps per 10 ms sample of the calibrated lab (1 ms each, one per rig chunk).
/// The lab is chaotic (stick–slip under noise), so one seed's `J` moves with any change of
/// the numerics and only means over seeds can be compared: over 64 noise seeds, every
/// method's mean `J` at 10, 20, 40, 80 and 160 sub-steps agrees with the 320-sub-step mean
/// within 2.5 combined standard errors on family version 2's member and within 1.6 on
/// version 3's (within 1.7 % except the static map's, whose heavy-tailed seed distribution
/// scatters its means by up to 4 %; `examples/lab_substeps.rs` at b372d16, table in the experiments
/// README). 10 is a quarter of the plant's default of 40 (its
/// 0.25 ms rule for stiff friction) at that accuracy.
pub const SUBSTEPS: usize = 10;
/// Time over which the PI's `Ki` is ramped from 0 (s).
pub const PI_RAMP_TIME: f64 = 5.0;
/// Saturation of the friction-feedback estimate (N·m).
pub const FFB_SATURATION: f64 = 0.3;

/// The lab's arm friction at friction level `scale`: an asymmetric LuGre model with
/// Stribeck effect, stronger in the positive direction.
///
/// | | `fc` | `fs` | `vs` | `σ2` |
/// | --- | --- | --- | --- | --- |
/// | `φ̇ > 0` | 0.12 s | 0.18 s | 0.1 | 0.04 s |
/// | `φ̇ < 0` | 0.09 s | 0.14 s | 0.1 | 0.05 s |
///
/// with `σ0 = 20` N·m/rad, `σ1 = 0.02` N·m·s/rad (dissipative: `σ2 > σ1 (fs − fc)/fc`).
pub fn friction(scale: f64) -> FrictionSpec {
    FrictionSpec::AsymmetricLugre {
        sigma0: 20.0,
        sigma1: 0.02,
        positive: StribeckSpec {
            coulomb: 0.12 * scale,
            stiction: 0.18 * scale,
            stribeck_velocity: 0.1,
            viscous: 0.04 * scale,
        },
        negative: StribeckSpec {
            coulomb: 0.09 * scale,
            stiction: 0.14 * scale,
            stribeck_velocity: 0.1,
            viscous: 0.05 * scale,
        },
    }
}

/// The lab's sensors.
pub fn sensors() -> SensorSpec {
    SensorSpec {
        encoder_counts_per_rev: Some(ENCODER_COUNTS),
        noise_std: NOISE_STD,
        pendulum_angle_offset: PENDULUM_OFFSET,
    }
}

/// A lab scenario `stem-mode` with the given friction level.
pub fn spec_with_scale(
    stem: &str,
    description: &str,
    compensator: CompensatorSpec,
    mode: ModeSpec,
    scale: f64,
) -> ScenarioSpec {
    let mut s = ScenarioSpec::thesis_base(stem, description, friction(scale), compensator, mode);
    s.design =
        DesignSpec { kind: DesignKind::Discrete, factor: FEEDBACK_FACTOR, ..DesignSpec::default() };
    s.sample_period = SAMPLE_PERIOD;
    s.sensors = sensors();
    s.actuator = ActuatorSpec { gain: ACTUATOR_GAIN, saturation: None };
    s.seed = SEED;
    s
}

/// A lab scenario of the calibrated family member ([`calibrated`](fn@calibrated)); [`spec_with_scale`] is
/// today's (pre-family) lab.
pub fn spec(
    stem: &str,
    description: &str,
    compensator: CompensatorSpec,
    mode: ModeSpec,
) -> ScenarioSpec {
    let mut s = spec_with_scale(stem, description, compensator, mode, FRICTION_SCALE);
    apply(&calibrated(), &mut s);
    s
}

/// Puts `member`'s friction, sensors, actuator and rig into `spec`, at the lab's
/// [`SUBSTEPS`].
pub fn apply(member: &family::Member, spec: &mut ScenarioSpec) {
    spec.friction = member.friction();
    spec.sensors = member.sensors();
    spec.actuator = member.actuator();
    spec.rig = Some(member.rig());
    spec.substeps = Some(SUBSTEPS);
}

/// The thesis's lab `J` (position mode, SPEC §5.2), by scenario stem.
pub const THESIS_J: [(&str, f64); 5] = [
    ("lab-none", 1.255),
    ("lab-static", 0.934),
    ("lab-pi", 0.697),
    ("lab-ffb", 0.512),
    ("lab-dahl-observer", 1.055),
];

/// The calibrated family member ([`calibrated::BEST`]).
pub fn calibrated() -> family::Member {
    family::Member(calibrated::BEST)
}
