//! The scenario registry: every id of SPEC §5.1 (`sim-*`) and §5.2 (`lab-*`), each in
//! position (`-pos`) and velocity (`-vel`) mode, built as [`ScenarioSpec`]s.

use friction_models::{CoulombViscousParams, DahlParams};

use crate::error::{ExperimentError, Result};
use crate::lab;
use crate::spec::{
    CompensatorSpec, DahlSource, FrictionSpec, ModeSpec, ScenarioSpec, StaticSource,
};

/// The simulation's Dahl friction (SPEC §5.1): `fc = 0.1`, `fv = 0.04`, `σ0 = 2`.
pub const SIM_DAHL: FrictionSpec =
    FrictionSpec::Dahl(DahlParams { sigma0: 2.0, coulomb: 0.1, viscous: 0.04 });

/// The simulation's filtered static friction (SPEC §5.1): `0.1 sgn(φ̇) + 0.04 φ̇` through
/// `1/(0.01 s + 1)`.
pub const SIM_STATIC: FrictionSpec =
    FrictionSpec::FilteredCoulombViscous { coulomb: 0.1, viscous: 0.04, time_constant: 0.01 };

/// Saturation of the friction-feedback estimate in `sim-dahl-ffb` (N·m): twice the Coulomb
/// level, so the estimate's differentiation spikes (the §4.1 estimate differentiates `θ̇`)
/// are clipped while the friction itself (|F| ≤ fc + fv|φ̇| ≈ 0.14 N·m here) passes.
pub const SIM_FFB_SATURATION: f64 = 0.2;

/// The Theorem 3.2 gain `k` of `sim-dahl-observer` (rad/(s·N·m)), `K = k v` with `v` the
/// state-feedback output (the theorem's `u`, see the observers crate's `lq` module).
///
/// Chosen by the sweep in `tests/observer_gain_sweep.rs` (re-run it with
/// `cargo test -p experiments --test observer_gain_sweep -- --nocapture`): one `k` for both
/// modes, the grid point (0.5 … 1.5e4, logarithmic) of lowest `J_pos + J_vel`. Sweep:
/// `J_pos` = 0.543, 0.511, 0.483, 0.472, **0.470** (k = 50), 0.475, 14.5 (k = 500), then
/// divergence; `J_vel` ≈ 1.149–1.157 up to k = 150. J is flat over 5 ≤ k ≤ 150 and the loop
/// destabilises once the per-sample injection `σ0 k h` approaches 1. `σ0 k = 100` 1/s here,
/// against `Ki = 30` of `sim-dahl-pi`. The thesis's `1.5e4` is in unstated Simulink units;
/// read in N·m it diverges here.
pub const SIM_OBSERVER_GAIN: f64 = 50.0;

/// The Theorem 3.2 gain of today's pre-family lab (rad/(s·N·m)), by the same sweep on that lab
/// (`h = 10 ms`), each `J` averaged over 8 noise seeds: `J_pos + J_vel` = 2.033 (k = 0.5),
/// **1.931** (k = 1.5), 1.926 (5), 1.900 (15), then 132.7 (k = 50, velocity mode
/// destabilised), 6032 (k = 150) and divergence. The lab's position-mode `J` moves by ≈ 2 %
/// with rounding-level changes (experiments README), so the sweep is flat from k = 1.5 to 15
/// and the test checks a band: this gain within 2 % of the best grid point, k = 0.5 more
/// than 3 % worse, k ≥ 50 destabilising.
pub const TODAY_LAB_OBSERVER_GAIN: f64 = 1.5;

/// Gain `k` of the `lab-dahl-observer` scenarios: the calibrated family member's, tuned over
/// [`crate::lab::calibrate::OBSERVER_K_GRID`] on the calibration seeds as the thesis tuned
/// its correction term ([`crate::lab::calibrated::OBSERVER_GAIN`]).
pub const LAB_OBSERVER_GAIN: f64 = crate::lab::calibrated::OBSERVER_GAIN;

/// Plant sub-steps per 1 ms sample of the `sim-static*` scenarios. The filtered map's state
/// law jumps with `sgn(v)`, which the plant's scheme resolves at first order at every arm
/// reversal: its default (4 sub-steps) leaves `J` 2.6e-4 (`sim-static-pos`) to 9.6e-4
/// (`sim-static-rls-pos`) from the 256-sub-step value, 64 sub-steps within 4e-5 and 8e-5,
/// inside SPEC §5.1's 1e-4 (furuta-dynamics' crate docs; `tests/scenarios.rs` checks that
/// doubling it changes `J` by less than 1e-4). The filtered map is cheap: 64 sub-steps
/// cost ≈ 4 µs per sample.
pub const SIM_STATIC_SUBSTEPS: usize = 64;

/// Every `(stem, description, friction, compensator)` of SPEC §5.1.
fn sim_table() -> Vec<(&'static str, &'static str, FrictionSpec, CompensatorSpec)> {
    vec![
        ("sim-nofric", "no friction, no compensation", FrictionSpec::None, CompensatorSpec::None),
        (
            "sim-static",
            "filtered static friction, no compensation",
            SIM_STATIC,
            CompensatorSpec::None,
        ),
        (
            "sim-static-oracle",
            "filtered static friction, static map with the true parameters",
            SIM_STATIC,
            CompensatorSpec::StaticMap {
                parameters: StaticSource::Given(CoulombViscousParams {
                    coulomb: 0.1,
                    viscous: 0.04,
                }),
                dead_zone: 0.01,
            },
        ),
        (
            "sim-static-rls",
            "filtered static friction, static map identified by RLS (one pair per direction)",
            SIM_STATIC,
            CompensatorSpec::StaticMap {
                // SPEC §4.2: a separate fit for each direction of motion.
                parameters: StaticSource::Identified { per_direction: true },
                dead_zone: 0.01,
            },
        ),
        ("sim-dahl", "Dahl friction, no compensation", SIM_DAHL, CompensatorSpec::None),
        (
            "sim-dahl-oracle",
            "Dahl friction, Dahl observer with the true parameters and K = 0",
            SIM_DAHL,
            CompensatorSpec::DahlObserver {
                parameters: DahlSource::Given(DahlParams {
                    sigma0: 2.0,
                    coulomb: 0.1,
                    viscous: 0.04,
                }),
                k: 0.0,
            },
        ),
        (
            "sim-dahl-observer",
            "Dahl friction, Dahl observer with RLS-identified parameters and K = k v",
            SIM_DAHL,
            CompensatorSpec::DahlObserver {
                parameters: DahlSource::Identified,
                k: SIM_OBSERVER_GAIN,
            },
        ),
        (
            "sim-dahl-pi",
            "Dahl friction, PI 1 + 30/s",
            SIM_DAHL,
            CompensatorSpec::Pi { ki: 30.0, ramp_time: None },
        ),
        (
            "sim-dahl-ffb",
            "Dahl friction, friction feedback through saturation and 1/(0.01 s + 1)",
            SIM_DAHL,
            CompensatorSpec::FrictionFeedback {
                time_constant: 0.01,
                saturation: SIM_FFB_SATURATION,
            },
        ),
    ]
}

/// Every `(stem, description, compensator)` of SPEC §5.2.
fn lab_table() -> Vec<(&'static str, &'static str, CompensatorSpec)> {
    vec![
        ("lab-none", "virtual lab, no compensation", CompensatorSpec::None),
        (
            "lab-static",
            "virtual lab, static map with 4 RLS parameters (two per direction)",
            CompensatorSpec::StaticMap {
                parameters: StaticSource::Identified { per_direction: true },
                dead_zone: 0.01,
            },
        ),
        (
            "lab-pi",
            "virtual lab, PI 1 + 60/s with the integral ramped in",
            CompensatorSpec::Pi { ki: 60.0, ramp_time: Some(lab::PI_RAMP_TIME) },
        ),
        (
            "lab-ffb",
            "virtual lab, friction feedback through saturation and 1/(0.05 s + 1)",
            CompensatorSpec::FrictionFeedback {
                time_constant: 0.05,
                saturation: lab::FFB_SATURATION,
            },
        ),
        (
            "lab-dahl-observer",
            "virtual lab, Dahl observer with RLS-identified parameters",
            CompensatorSpec::DahlObserver {
                parameters: DahlSource::Identified,
                k: LAB_OBSERVER_GAIN,
            },
        ),
    ]
}

fn modes() -> [ModeSpec; 2] {
    [ModeSpec::Position, ModeSpec::thesis_velocity()]
}

/// The simulation scenario `stem-mode` (SPEC §5.1): `h = 1 ms`, CARE designs, exact sensors.
fn sim_spec(
    stem: &str,
    description: &str,
    friction: FrictionSpec,
    compensator: CompensatorSpec,
    mode: ModeSpec,
) -> ScenarioSpec {
    let mut s = ScenarioSpec::thesis_base(stem, description, friction, compensator, mode);
    if friction == SIM_STATIC {
        s.substeps = Some(SIM_STATIC_SUBSTEPS);
    }
    s
}

/// The 28 scenarios of the thesis (SPEC §5.1 and §5.2), simulation first, then the lab;
/// each stem in position then velocity mode.
pub fn thesis() -> Vec<ScenarioSpec> {
    let mut out = Vec::new();
    for (stem, description, friction, compensator) in sim_table() {
        for mode in modes() {
            out.push(sim_spec(stem, description, friction, compensator, mode));
        }
    }
    for (stem, description, compensator) in lab_table() {
        for mode in modes() {
            out.push(lab::spec(stem, description, compensator, mode));
        }
    }
    out
}

/// Every registered scenario, in a fixed order: the thesis's simulation scenarios, the
/// tracks beyond the thesis, then the lab; each stem in position then velocity mode.
pub fn all() -> Vec<ScenarioSpec> {
    let mut out = Vec::new();
    for (stem, description, friction, compensator) in sim_table() {
        for mode in modes() {
            out.push(sim_spec(stem, description, friction, compensator, mode));
        }
    }
    // The LuGre track (issue 8, beyond the thesis).
    out.extend(crate::lugre_track::specs());
    for (stem, description, compensator) in lab_table() {
        for mode in modes() {
            out.push(lab::spec(stem, description, compensator, mode));
        }
    }
    // Single-axis scenarios from the literature (issue 27).
    out.extend(crate::axis_registry::specs());
    out
}

/// The ids of [`all`], in order.
pub fn ids() -> Vec<String> {
    all().into_iter().map(|s| s.id).collect()
}

/// The scenario with this id.
///
/// # Errors
/// [`ExperimentError::UnknownScenario`].
pub fn find(id: &str) -> Result<ScenarioSpec> {
    all()
        .into_iter()
        .find(|s| s.id == id)
        .ok_or_else(|| ExperimentError::UnknownScenario { id: id.to_owned() })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_spec_id_is_registered_once() {
        assert_eq!(thesis().len(), 28);
        let ids = ids();
        assert_eq!(
            ids.len(),
            28 + crate::lugre_track::specs().len() + crate::axis_registry::specs().len()
        );
        let mut sorted = ids.clone();
        sorted.sort();
        sorted.dedup();
        assert_eq!(sorted.len(), ids.len());
        for stem in [
            "sim-nofric",
            "sim-static",
            "sim-static-oracle",
            "sim-static-rls",
            "sim-dahl",
            "sim-dahl-oracle",
            "sim-dahl-observer",
            "sim-dahl-pi",
            "sim-dahl-ffb",
            "lab-none",
            "lab-static",
            "lab-pi",
            "lab-ffb",
            "lab-dahl-observer",
        ] {
            for m in ["pos", "vel"] {
                assert!(ids.contains(&format!("{stem}-{m}")), "{stem}-{m}");
            }
        }
        assert!(find("sim-dahl-pos").is_ok());
        assert!(matches!(find("nope"), Err(ExperimentError::UnknownScenario { .. })));
    }
}
