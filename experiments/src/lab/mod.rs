//! The virtual lab of SPEC §5.2: the thesis's §7 experiments on a simulated pendulum, as a
//! documented **family of rig models** calibrated against all of §7's evidence (issue 12).
//!
//! - [`family`]: the family as a bounded parameter vector (below), [`family::Member`] turns a
//!   vector into a scenario's friction, sensors, actuator and [`RigSpec`];
//! - [`rig`]: [`LabRig`], the plant of a family member (D/A step, transport delay, motor lag,
//!   dead zone, cogging, position-dependent and drifting friction);
//! - [`sensors`]: [`LabSensors`], encoders with a seeded count phase, backlash and velocities
//!   from backward differences of the quantised angles;
//! - [`evidence`]: the §7 evidence items, their statistics and weights;
//! - [`calibrate`]: the cost, the global scan and argmin Nelder–Mead restarts, the ensemble,
//!   spreads and profiles, the five held-out predictions (`cargo xtask calibrate-lab`);
//! - [`calibrated`]: the stored best vector, which every `lab-*` scenario uses ([`spec`]).
//!
//! Fixed for every member: `h` = 10 ms, ZOH + DARE design with the §3.1 `Q`, `R`, the
//! thesis's feedback factor 2 ([`FEEDBACK_FACTOR`]), 4096-count encoders, LuGre
//! `σ0 = 20`, `σ1 = 0.02` with the viscous levels 0.04/0.05 × the friction scale.
//!
//! # The family
//!
//! | parameter | bounds | calibrated | ensemble min … max (sd/width) | justification |
//! | --- | --- | --- | --- | --- |
//! | `friction_scale` | 0.2 … 1.2 | 0.5139 | 0.5139 … 1.117 (0.22) | common factor on the arm's Coulomb, stiction and viscous levels (the one number of the old calibration) |
//! | `asymmetry` | 0.5 … 1.0 | 0.7743 | 0.5121 … 0.84 (0.11) | negative- over positive-direction friction level: brushes and bearings are rarely symmetric |
//! | `stiction_ratio` | 1.0 … 2.0 | 1.567 | 1.085 … 1.65 (0.08) | fs/fc of the Stribeck curve (greased bearings: 1–2) |
//! | `stribeck_velocity` | 0.02 … 0.3 | 0.08753 | 0.02 … 0.1291 (0.10) | Stribeck velocity (rad/s) |
//! | `ripple_amplitude` | 0.0 … 0.6 | 0.03061 | 0 … 0.149 (0.05) | relative friction variation with arm angle (eccentric bearing, brush/commutator contact) |
//! | `ripple_periods` | 1.0 … 32.0 | 2 | 1 … 6 (0.03) | periods of that variation per arm revolution (commutator segments × gearing) |
//! | `ripple_phase` | 0.0 … 2π | 0.06651 | 0 … 3.899 (0.25) | its phase relative to the arm's zero |
//! | `warmup_drift` | -0.5 … 0.3 | 0.06011 | -0.1819 … 0.12 (0.10) | relative change of friction as the grease and motor warm over a run (typically a decrease) |
//! | `warmup_time_constant` | 5.0 … 120.0 | 50.17 | 28.14 … 112.2 (0.17) | time constant of the warm-up (s) |
//! | `actuator_gain` | 0.4 … 1.0 | 0.5219 | 0.5108 … 0.9182 (0.23) | delivered per commanded torque: motor constant and amplifier gain below nominal (why the factor 2 was needed) |
//! | `dead_zone` | 0.0 … 0.05 | 0.005052 | 0 … 0.0328 (0.22) | amplifier/motor dead zone (N·m): brush friction and the amplifier's offset |
//! | `dac_step` | 0.0 … 0.01 | 0 | 0 … 0.003937 (0.12) | D/A quantisation of the command (N·m): a 12-bit converter over ±10 V maps to a few mN·m |
//! | `delay_fraction` | 0.0 … 0.99 | 0 | 0 … 0.0847 (0.01) | computation time of the 2004 Simulink real-time target, as a fraction of the 10 ms sample |
//! | `delay_samples` | 0.0 … 2.0 | 0 | 0 … 0 (0.00) | whole samples of transport delay (I/O buffering) |
//! | `motor_time_constant` | 0.0 … 0.02 | 0 | 0 … 0.01573 (0.13) | current-loop and motor electrical time constant (s) |
//! | `cogging_amplitude` | 0.0 … 0.03 | 0 | 0 … 0.007643 (0.06) | cogging torque of the DC motor's magnets (N·m) |
//! | `cogging_periods` | 1.0 … 64.0 | 1 | 1 … 53 (0.31) | cogging periods per arm revolution (slots × gearing) |
//! | `pendulum_offset` | 0.0 … 0.02 | 0.005785 | 0.002352 … 0.02 (0.22) | the bent pendulum (rad): thesis §7.1 |
//! | `velocity_filter` | 0.0 … 0.05 | 0.00291 | 0 … 0.02704 (0.13) | first-order filter on the differentiated encoder velocities (s) |
//! | `velocity_noise` | 0.0 … 0.03 | 0.01248 | 0.007315 … 0.01613 (0.06) | white noise on the velocity channels (rad/s): electrical noise |
//! | `backlash` | 0.0 … 0.005 | 0.0008001 | 0 … 0.003422 (0.21) | gear play between the motor's encoder and the arm (rad) |
//!
//! (`sd/width`: the ensemble's standard deviation over the bound width; 0.29 would be a
//! parameter the evidence does not determine at all. The ensemble is the near-best set, see
//! the experiments README; the stored result has each parameter's cost profile.)
//!
//! Today's pre-family lab ([`spec_with_scale`] at [`FRICTION_SCALE`]: no rig, white velocity
//! noise, true velocities) is the family's `today` point and the first point of the scan;
//! `tests/scenarios.rs` keeps its old calibration check.
//!
//! The lab's position-mode `J` moves by about ±2 % with rounding-level changes (stick-slip
//! under quantised sensors), so every statistic is a mean over noise seeds: the calibration
//! uses 4 seeds and reports on 8 others (experiments README, virtual lab).

pub mod calibrate;
pub mod calibrated;
pub mod evidence;
pub mod family;
pub mod rig;
pub mod sensors;

pub use rig::{LabRig, RigSpec};
pub use sensors::LabSensors;

use crate::spec::{
    ActuatorSpec, CompensatorSpec, DesignKind, DesignSpec, FrictionSpec, ModeSpec, PlantSpec,
    ScenarioSpec, SensorSpec, StribeckSpec,
};

/// Sample period of the lab (s).
pub const SAMPLE_PERIOD: f64 = 0.01;
/// The thesis's factor on the state feedback.
pub const FEEDBACK_FACTOR: f64 = 2.0;
/// Delivered torque per commanded torque (the motor constant is lower than assumed).
pub const ACTUATOR_GAIN: f64 = 0.6;
/// Encoder resolution on θ and φ (counts per revolution).
pub const ENCODER_COUNTS: u32 = 4096;
/// Noise standard deviations on (θ, θ̇, φ, φ̇): angles are quantised instead.
pub const NOISE_STD: [f64; 4] = [0.0, 0.01, 0.0, 0.01];
/// Measured θ = true θ + this (rad): the bent pendulum.
pub const PENDULUM_OFFSET: f64 = 0.004;
/// Seed of the sensor noise.
pub const SEED: u64 = 2004;
/// The one calibrated number (see the module docs): the bisection of
/// `examples/calibrate_lab.rs` found J(lab-none-pos) = 1.2586 at 0.5375 (J = 1.131 at 0.5,
/// 1.339 at 0.55, 5.51 at 1) with the plant of that time. With the current plant step (the
/// mean friction force held over each sub-step) `lab-none-pos` gives 1.267 at 0.5375
/// (1.254 ± 0.011 over `study-observer`'s 4 noise seeds): within 1 % of the thesis's 1.255
/// and inside the lab's ≈ ±2 % sensitivity to rounding-level changes (experiments README),
/// so the value is kept.
pub const FRICTION_SCALE: f64 = 0.5375;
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
    ScenarioSpec {
        id: format!("{stem}-{}", mode.short()),
        description: description.to_owned(),
        plant: PlantSpec::Lund2002,
        friction: friction(scale),
        mode,
        design: DesignSpec { kind: DesignKind::Discrete, factor: FEEDBACK_FACTOR },
        sample_period: SAMPLE_PERIOD,
        horizon: 20.0,
        identification_horizon: 20.0,
        initial_theta: 0.1,
        compensator,
        sensors: sensors(),
        actuator: ActuatorSpec { gain: ACTUATOR_GAIN, saturation: None },
        seed: SEED,
        substeps: None,
        rig: None,
    }
}

/// A lab scenario of the calibrated family member ([`calibrated`]); [`spec_with_scale`] is
/// today's (pre-family) lab.
pub fn spec(
    stem: &str,
    description: &str,
    compensator: CompensatorSpec,
    mode: ModeSpec,
) -> ScenarioSpec {
    let mut s = spec_with_scale(stem, description, compensator, mode, FRICTION_SCALE);
    calibrate::apply(&calibrated(), &mut s);
    s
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
