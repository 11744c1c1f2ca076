//! The virtual lab of SPEC §5.2: the thesis's §7 experiments on a simulated pendulum that
//! models, explicitly and seeded, the effects the thesis blames for the lab's behaviour.
//!
//! | effect | parameter | value | why |
//! | --- | --- | --- | --- |
//! | sample period | `h` | 10 ms | thesis §7 |
//! | design | ZOH + DARE | `Q`, `R` of §3.1 | thesis §7 ("discretized for this sample time") |
//! | feedback factor | [`FEEDBACK_FACTOR`] | 2 | thesis §7 ("scaled with a gain of 2") |
//! | actuator gain | [`ACTUATOR_GAIN`] | see const | motor constant below its nominal value: with it the factor 2 is needed to keep the loop gain |
//! | encoders | [`ENCODER_COUNTS`] | counts/rev on θ and φ | quantisation |
//! | velocity noise | [`NOISE_STD`] | rad/s on θ̇, φ̇ (white, Gaussian) | tachometer / differentiation noise |
//! | bent pendulum | [`PENDULUM_OFFSET`] | rad added to measured θ | limit cycles not symmetric about φ = 0 |
//! | arm friction | [`friction`] | asymmetric LuGre with Stribeck effect | "neither Dahl nor symmetric" |
//! | noise seed | [`SEED`] | fixed | reproducible |
//!
//! Only ONE number was calibrated: the friction level [`FRICTION_SCALE`] (a common factor on
//! every Coulomb, stiction and viscous level), so that `lab-none-pos` gives `J` within 10 % of
//! the thesis's 1.255. The search is the bisection in `examples/calibrate_lab.rs`; its
//! result is fixed here and `tests/scenarios.rs` asserts the 10 % band. All the other lab
//! numbers were chosen a priori as plausible values for the Lund pendulum and not tuned.
//!
//! The lab's position-mode `J` moves by about ±2 % with any rounding-level change (an
//! integrator detail, the noise seed, the sub-step count): stick-slip under quantised, noisy
//! sensors. `study-observer`'s means and standard deviations over seeds measure that spread;
//! differences between methods below a few percent are not significant (experiments README).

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
    }
}

/// A lab scenario at the calibrated friction level.
pub fn spec(
    stem: &str,
    description: &str,
    compensator: CompensatorSpec,
    mode: ModeSpec,
) -> ScenarioSpec {
    spec_with_scale(stem, description, compensator, mode, FRICTION_SCALE)
}

/// The thesis's lab `J` (position mode, SPEC §5.2), by scenario stem.
pub const THESIS_J: [(&str, f64); 5] = [
    ("lab-none", 1.255),
    ("lab-static", 0.934),
    ("lab-pi", 0.697),
    ("lab-ffb", 0.512),
    ("lab-dahl-observer", 1.055),
];
