//! Single-axis scenarios from the literature (issue 27): the servo of Canudas de Wit,
//! Olsson, Åström and Lischinsky (1995, IEEE TAC 40(3)), a unit mass `m = 1 kg` with their
//! LuGre set (`σ0 = 1e5 N/m`, `σ1 = √1e5 N·s/m`, `σ2 = 0.4 N·s/m`, `Fc = 1 N`, `Fs = 1.5 N`,
//! `vs = 1 mm/s`), under each of the toolkit's compensators.
//!
//! Ids `axis-canudas-METHOD-MODE`: `pos` holds `x = 0` from `x(0) = 2 cm`; `vel` tracks
//! the position `x_ref = (A/ω)(cos ωt − 1)` with `A = 0.1 m/s`, `ω = 1 rad/s`
//! ([`crate::axis_loop`]). Sample period 1 ms, 10 s, LQ position controller at 10 rad/s.
//! The paper's qualitative results are checked by `tests/axis.rs`: without friction
//! compensation the held mass stops short of the target (a stiction dead band), integral
//! action turns that into hunting (stick-slip about the target), and observer-based
//! compensation with the LuGre model removes both.
//!
//! # Results
//!
//! 10 s runs (`tests/axis.rs`; each takes 20–40 ms in the test profile on the loaded 2-core
//! machine). Hold: the mean `|x|` and the slips (entries into motion, `|v| > 1 mm/s`) over
//! the last 5 s; tracking: the RMS of `x − x_ref`. `J = J_state + J_control` with
//! `R = 1/m²`: a compensator that holds a force against the bristles at rest pays for it in
//! `J_control` (`lugre`, `ffb`), so `J_state` and the trace say more than `J` here.
//!
//! | method | hold `J` / `J_state` | hold `|x|` | slips | tracking `J` | tracking RMS |
//! | --- | --- | --- | --- | --- | --- |
//! | `none` | 1.920 / 0.978 | 9.7 mm (stuck) | 0 | 1.857 | 9.6 mm |
//! | `pi` | 0.685 / 0.047 | 0.83 mm | 3 (hunting) | 1.148 | 4.1 mm |
//! | `static` | 0.953 / 0.043 | 0.03 mm | 28 (limit cycle) | 1.067 | 1.2 mm |
//! | `ffb` | 2.053 / 0.045 | < 1e-9 m | 0 | 1.043 | 0.22 mm |
//! | `dahl` | 0.124 / 0.050 | 0.83 mm (stuck) | 0 | 1.078 | 0.40 mm |
//! | `lugre` | 1.641 / 0.043 | 0.02 mm | 0 | 1.059 | 0.02 mm |
//!
//! As in the paper: the uncompensated mass sticks inside the stiction band `Fs/kp ≈ 15 mm`,
//! integral action hunts (3 stick-slip cycles in 5 s at `Ki = 20`; at `Ki = 2` the integral
//! was too slow to break away within 10 s), and the LuGre observer-based compensation holds
//! the target without hunting and tracks 450 times more closely than no compensation. The
//! static map also reaches the target but chatters about it (overcompensation below the
//! Stribeck velocity), which the paper's dynamic model avoids.

use friction_models::LuGreParams;

use crate::axis_spec::AxisSpec;
use crate::spec::{
    ActuatorSpec, CompensatorSpec, DahlSource, DesignSpec, FrictionSpec, LugreGainSpec,
    LugreObserverSpec, LugreSource, LugreValues, ModeSpec, PlantSpec, ScenarioSpec, SensorSpec,
    StaticSource,
};

/// The LuGre set of Canudas de Wit et al. (1995) as a plant friction.
pub fn canudas_friction() -> FrictionSpec {
    let p = LuGreParams::canudas_1995();
    FrictionSpec::Lugre {
        sigma0: p.sigma0,
        sigma1: p.sigma1,
        coulomb: p.coulomb,
        stiction: p.stiction,
        stribeck_velocity: p.stribeck_velocity,
        viscous: p.viscous,
    }
}

/// Initial position of the position-hold runs (m).
pub const HOLD_START: f64 = 0.02;
/// Amplitude of the tracked velocity (m/s).
pub const TRACK_AMPLITUDE: f64 = 0.1;
/// Its angular frequency (rad/s).
pub const TRACK_FREQUENCY: f64 = 1.0;
/// Integral gain of the PI scenarios (1/s).
pub const PI_GAIN: f64 = 20.0;

fn compensators() -> Vec<(&'static str, &'static str, CompensatorSpec)> {
    let p = LuGreParams::canudas_1995();
    let lugre = LugreValues {
        sigma0: p.sigma0,
        sigma1: p.sigma1,
        coulomb: p.coulomb,
        stiction: p.stiction,
        stribeck_velocity: p.stribeck_velocity,
        viscous: p.viscous,
        constant_micro_damping: true,
    };
    vec![
        ("none", "no friction compensation", CompensatorSpec::None),
        (
            "pi",
            "integral action `1 + 20/s` on the LQ output",
            CompensatorSpec::Pi { ki: PI_GAIN, ramp_time: None },
        ),
        (
            "static",
            "Coulomb + viscous map, the true Fc and σ2",
            CompensatorSpec::StaticMap {
                parameters: StaticSource::Given(friction_models::CoulombViscousParams {
                    coulomb: p.coulomb,
                    viscous: p.viscous,
                }),
                dead_zone: 1e-3,
            },
        ),
        (
            "ffb",
            "friction feedback F̂ = u − m â, saturated at Fs, 1/(0.01 s + 1)",
            CompensatorSpec::FrictionFeedback { time_constant: 0.01, saturation: p.stiction },
        ),
        (
            "dahl",
            "Dahl observer with σ0 and Fc of the LuGre set",
            CompensatorSpec::DahlObserver {
                parameters: DahlSource::Given(friction_models::DahlParams {
                    sigma0: p.sigma0,
                    coulomb: p.coulomb,
                    viscous: p.viscous,
                }),
                k: 0.0,
            },
        ),
        (
            "lugre",
            "LuGre observer, the true parameters, K = 0 (the paper's observer-based compensation)",
            CompensatorSpec::LugreObserver(LugreObserverSpec {
                parameters: LugreSource::Given(lugre),
                gain: LugreGainSpec::None,
            }),
        ),
    ]
}

/// One servo scenario.
pub fn servo(
    stem: &str,
    description: &str,
    compensator: CompensatorSpec,
    mode: ModeSpec,
) -> ScenarioSpec {
    let initial_position = if mode == ModeSpec::Position { HOLD_START } else { 0.0 };
    let what = if mode == ModeSpec::Position { "position hold" } else { "sinusoidal tracking" };
    ScenarioSpec {
        id: format!("axis-canudas-{stem}-{}", mode.short()),
        description: format!("Canudas 1995 servo (m = 1, LuGre), {what}: {description}"),
        plant: PlantSpec::Axis(AxisSpec { initial_position, ..AxisSpec::linear(1.0) }),
        friction: canudas_friction(),
        mode,
        design: DesignSpec::default(),
        sample_period: 1e-3,
        horizon: 10.0,
        identification_horizon: 10.0,
        initial_theta: ScenarioSpec::DEFAULT_INITIAL_THETA,
        compensator,
        sensors: SensorSpec::default(),
        actuator: ActuatorSpec::default(),
        seed: 0,
        substeps: None,
        rig: None,
        model: None,
    }
}

/// The registered axis scenarios: each compensator in position then tracking mode.
pub fn specs() -> Vec<ScenarioSpec> {
    let track =
        ModeSpec::Velocity { amplitude: TRACK_AMPLITUDE, angular_frequency: TRACK_FREQUENCY };
    compensators()
        .into_iter()
        .flat_map(|(stem, description, c)| {
            [ModeSpec::Position, track].map(|mode| servo(stem, description, c, mode))
        })
        .collect()
}
