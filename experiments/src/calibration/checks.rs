//! The §7 procedure checks ([`procedure_checks`]): what the thesis says about how its lab
//! was run, scored on a member's runs.

use serde::{Deserialize, Serialize};

use crate::calibration::member::{LabRuns, falls, member_spec, set_observer_gain};
use crate::error::Result;
use crate::lab::family::Member;
use crate::runs::map_ordered;
use crate::spec::{CompensatorSpec, ScenarioSpec};

/// A §7 statement about the thesis's rig runs, checked by running the lab as the statement
/// describes: met when the pendulum falls (SPEC §6) in at least half the runs, for a
/// statement that a measure the thesis took was needed ([`Expectation::Falls`]), or in none,
/// for runs the thesis shows ([`Expectation::StaysUp`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ProcedureCheck {
    /// Identifier.
    pub id: String,
    /// The thesis's sentence (quoted) and the run that tests it.
    pub observation: String,
    /// What the thesis's statement implies for these runs.
    pub expectation: Expectation,
    /// Runs in which the pendulum fell.
    pub fallen: usize,
    /// Runs.
    pub runs: usize,
    /// The methods with at least one fall, as `"method d of n"`.
    pub fallen_by_method: Vec<String>,
}

/// What a [`ProcedureCheck`]'s runs should do.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Expectation {
    /// The pendulum falls in at least half the runs (the measure was needed).
    Falls,
    /// The pendulum stays up in every run (the thesis shows such runs).
    StaysUp,
}

impl ProcedureCheck {
    /// `"d of n"`, with the methods that fell in brackets.
    #[must_use]
    pub fn fell_text(&self) -> String {
        if self.fallen_by_method.is_empty() {
            format!("{} of {}", self.fallen, self.runs)
        } else {
            format!("{} of {} ({})", self.fallen, self.runs, self.fallen_by_method.join(", "))
        }
    }

    /// Whether the runs did what the statement implies.
    #[must_use]
    pub fn met(&self) -> bool {
        match self.expectation {
            Expectation::Falls => self.runs > 0 && 2 * self.fallen >= self.runs,
            Expectation::StaysUp => self.runs > 0 && self.fallen == 0,
        }
    }
}

/// One check of [`procedure_checks`]: its id, the quoted statement, what it implies, and
/// the registry scenarios it runs, each changed by a function of the spec.
struct CheckDef {
    id: &'static str,
    observation: &'static str,
    expectation: Expectation,
    scenarios: &'static [&'static str],
    change: fn(&mut ScenarioSpec),
}

/// The §7 checks of `member` on `seeds`, its Dahl observer (in `velocity-upright`) with
/// gain `observer_k`, as in the member's other runs:
/// - `pi-ramp`: "To avoid instability the integration part is slowly ramped up" — the lab's
///   PI with its full `Ki` from the start (no ramp) should fall;
/// - `factor-2`: the state feedback "has to be scaled with a gain of 2 to be able to keep the
///   pendulum upright" — no compensation with factor 1 should fall;
/// - `velocity-upright`: figures 13–18 (right) show every method tracking
///   `φ̇_ref = sin(−πt/10)` on the rig — the five velocity-mode lab scenarios should stay up.
///
/// # Errors
/// A lab scenario missing from the registry, or a failed design.
pub fn procedure_checks(
    member: &Member,
    observer_k: f64,
    seeds: &[u64],
    horizon: f64,
    parallel: bool,
) -> Result<Vec<ProcedureCheck>> {
    procedure_checks_in(member, observer_k, seeds, horizon, parallel, &LabRuns::new())
}

/// [`procedure_checks`] through `runs`: a run already in `runs` is not made again (the same
/// bytes).
///
/// # Errors
/// As [`procedure_checks`].
pub fn procedure_checks_in(
    member: &Member,
    observer_k: f64,
    seeds: &[u64],
    horizon: f64,
    parallel: bool,
    runs: &LabRuns,
) -> Result<Vec<ProcedureCheck>> {
    let defs = [
        CheckDef {
            id: "pi-ramp",
            observation: "\"To avoid instability the integration part is slowly ramped up\": PI with its full Ki from t = 0",
            expectation: Expectation::Falls,
            scenarios: &["lab-pi-pos"],
            change: |s| {
                if let CompensatorSpec::Pi { ramp_time, .. } = &mut s.compensator {
                    *ramp_time = None;
                }
            },
        },
        CheckDef {
            id: "factor-2",
            observation: "\"has to be scaled with a gain of 2 to be able to keep the pendulum upright\": no compensation with factor 1",
            expectation: Expectation::Falls,
            scenarios: &["lab-none-pos"],
            change: |s| s.design.factor = 1.0,
        },
        CheckDef {
            id: "velocity-upright",
            observation: "figures 13–18 (right) show every method in velocity tracking on the rig: the five velocity-mode scenarios",
            expectation: Expectation::StaysUp,
            scenarios: &[
                "lab-none-vel",
                "lab-static-vel",
                "lab-pi-vel",
                "lab-ffb-vel",
                "lab-dahl-observer-vel",
            ],
            change: |_| {},
        },
    ];
    let mut jobs = Vec::new();
    for d in &defs {
        for id in d.scenarios {
            for &seed in seeds {
                let mut spec = member_spec(member, id, seed, horizon)?;
                set_observer_gain(&mut spec, observer_k);
                (d.change)(&mut spec);
                jobs.push(spec);
            }
        }
    }
    let fell = map_ordered(&jobs, parallel, |s| falls(s, runs))?;
    let n = seeds.len();
    let mut at = 0;
    let mut out = Vec::with_capacity(defs.len());
    for d in &defs {
        let (mut fallen, mut by_method) = (0, Vec::new());
        for id in d.scenarios {
            let f = fell.get(at..at + n).map_or(0, |v| v.iter().filter(|&&x| x).count());
            at += n;
            fallen += f;
            if f > 0 {
                by_method.push(format!("{id} {f} of {n}"));
            }
        }
        out.push(ProcedureCheck {
            id: d.id.to_owned(),
            observation: d.observation.to_owned(),
            expectation: d.expectation,
            fallen,
            runs: n * d.scenarios.len(),
            fallen_by_method: by_method,
        });
    }
    Ok(out)
}
