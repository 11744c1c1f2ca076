//! The numerics check ([`numerics_check`]): a member is kept only if its position-mode runs
//! agree between [`crate::lab::SUBSTEPS`] and [`NUMERICS_FINE_SUBSTEPS`] plant sub-steps.

use serde::{Deserialize, Serialize};

use crate::calibration::member::{member_specs, tolerate};
use crate::calibration::settings::{Evaluated, Settings};
use crate::error::Result;
use crate::lab::THESIS_J;
use crate::lab::family::Member;
use crate::runs::map_ordered;

/// How many distinct candidates the numerics check tries, in cost order.
pub const NUMERICS_CANDIDATES: usize = 8;
/// A candidate within this distance (largest unit-coordinate difference) of a rejected
/// member is not tried: the simplex's near-copies of a member share its numerics.
pub const NUMERICS_NEIGHBOURHOOD: f64 = 0.05;
/// The plant sub-steps per sample the numerics check compares with [`crate::lab::SUBSTEPS`].
pub const NUMERICS_FINE_SUBSTEPS: usize = 4 * crate::lab::SUBSTEPS;

/// One method's runs in the numerics check at one sub-step count.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct NumericsRuns {
    /// Mean `J` of the runs that stayed up (`NaN` if none did).
    pub mean: f64,
    /// Its standard error.
    pub se: f64,
    /// Runs in which the pendulum fell (or whose identification failed).
    pub fell: usize,
}

impl NumericsRuns {
    pub(super) fn of(js: &[Option<f64>]) -> Self {
        let up: Vec<f64> = js.iter().flatten().copied().collect();
        let n = up.len() as f64;
        let mean = if up.is_empty() { f64::NAN } else { up.iter().sum::<f64>() / n };
        let var = up.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
        Self { mean, se: (var / n.max(1.0)).sqrt(), fell: js.len() - up.len() }
    }
}

/// A member's numerics check ([module docs](crate::calibration), step 3): its five position-mode methods
/// on the same seeds at [`crate::lab::SUBSTEPS`] and at [`NUMERICS_FINE_SUBSTEPS`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NumericsCheck {
    /// The member's cost on the calibration seeds.
    pub cost: f64,
    /// The seeds.
    pub seeds: Vec<u64>,
    /// Per method ([`THESIS_J`] order), at [`crate::lab::SUBSTEPS`].
    pub coarse: Vec<NumericsRuns>,
    /// Per method, at [`NUMERICS_FINE_SUBSTEPS`].
    pub fine: Vec<NumericsRuns>,
}

impl NumericsCheck {
    /// The largest difference of means allowed for a method: 3 combined standard errors
    /// plus 2 % of the fine mean (the static map's seed distribution has a heavy tail).
    pub fn tolerance(coarse: &NumericsRuns, fine: &NumericsRuns) -> f64 {
        3.0 * coarse.se.hypot(fine.se) + 0.02 * fine.mean.abs()
    }

    /// Passed: no run fell at either sub-step count, and every method's means agree within
    /// [`NumericsCheck::tolerance`].
    pub fn passed(&self) -> bool {
        self.coarse.iter().zip(&self.fine).all(|(a, b)| {
            a.fell == 0 && b.fell == 0 && (a.mean - b.mean).abs() <= Self::tolerance(a, b)
        })
    }

    /// What failed, in words (empty if it passed).
    pub fn failures(&self) -> String {
        let n = self.seeds.len();
        let mut out = Vec::new();
        for (i, (a, b)) in self.coarse.iter().zip(&self.fine).enumerate() {
            let stem = THESIS_J.get(i).map_or("?", |t| t.0);
            if a.fell > 0 || b.fell > 0 {
                out.push(format!("{stem} fell in {}/{n} and {}/{n} runs", a.fell, b.fell));
            } else if (a.mean - b.mean).abs() > Self::tolerance(a, b) {
                out.push(format!("{stem} J {:.3} against {:.3}", a.mean, b.mean));
            }
        }
        out.join("; ")
    }
}

/// The numerics check of `member` (cost `cost`, observer gain `k`) on `seeds`: its five
/// position-mode methods at [`crate::lab::SUBSTEPS`] and at [`NUMERICS_FINE_SUBSTEPS`].
///
/// # Errors
/// As [`run_member`](super::run_member).
pub fn numerics_check(
    member: &Member,
    cost: f64,
    k: f64,
    seeds: &[u64],
    horizon: f64,
    parallel: bool,
) -> Result<NumericsCheck> {
    let mut jobs = Vec::new();
    for substeps in [crate::lab::SUBSTEPS, NUMERICS_FINE_SUBSTEPS] {
        for &seed in seeds {
            for mut s in member_specs(member, seed, horizon, k)?.into_iter().take(THESIS_J.len()) {
                s.substeps = Some(substeps);
                jobs.push(s);
            }
        }
    }
    let js = map_ordered(&jobs, parallel, |s| {
        tolerate(crate::scenario::run(s)).map(|r| r.and_then(|r| r.summary.j))
    })?;
    let per_count = seeds.len() * THESIS_J.len();
    let method = |half: &[Option<f64>], i: usize| {
        NumericsRuns::of(&half.iter().skip(i).step_by(THESIS_J.len()).copied().collect::<Vec<_>>())
    };
    let (coarse, fine) = js.split_at(per_count.min(js.len()));
    Ok(NumericsCheck {
        cost,
        seeds: seeds.to_vec(),
        coarse: (0..THESIS_J.len()).map(|i| method(coarse, i)).collect(),
        fine: (0..THESIS_J.len()).map(|i| method(fine, i)).collect(),
    })
}

/// Step 3 of the [module docs](self): the index into `all` of the lowest-cost member that
/// passes the numerics check (the lowest-cost member if none of the candidates passes or
/// there are no numerics seeds), the checks made in order, and the members rejected.
pub(super) fn numerics_pick(
    all: &[Evaluated],
    settings: &Settings,
    parallel: bool,
    progress: &dyn Fn(&str),
) -> Result<(usize, Vec<NumericsCheck>, Vec<Member>)> {
    let mut order: Vec<usize> = (0..all.len()).collect();
    order.sort_by(|&a, &b| all[a].cost.total_cmp(&all[b].cost).then(a.cmp(&b)));
    let lowest = order.first().copied().unwrap_or(0);
    if settings.numerics_seeds.is_empty() {
        return Ok((lowest, Vec::new(), Vec::new()));
    }
    let mut checks = Vec::new();
    let mut rejected: Vec<Member> = Vec::new();
    for &i in &order {
        if checks.len() == NUMERICS_CANDIDATES {
            break;
        }
        let e = &all[i];
        if rejected.iter().any(|r| near(r, &e.member)) {
            continue;
        }
        let check = numerics_check(
            &e.member,
            e.cost,
            e.observer_k,
            &settings.numerics_seeds,
            settings.horizon,
            parallel,
        )?;
        let passed = check.passed();
        progress(&format!(
            "numerics check of the member of cost {:.3}: {}",
            e.cost,
            if passed { "passed".to_owned() } else { check.failures() }
        ));
        checks.push(check);
        if passed {
            return Ok((i, checks, rejected));
        }
        rejected.push(e.member);
    }
    Ok((lowest, checks, Vec::new()))
}

/// Whether `b` is within [`NUMERICS_NEIGHBOURHOOD`] of `a` (unit coordinates).
pub(super) fn near(a: &Member, b: &Member) -> bool {
    a.to_unit().iter().zip(b.to_unit()).all(|(x, y)| (x - y).abs() <= NUMERICS_NEIGHBOURHOOD)
}
