//! Calibration of the virtual-lab family against the §7 evidence ([`evidence`]).
//!
//! 1. **Global scan** (a third of the budget): the family's today's-lab point, its fixed
//!    [`START_POINTS`] and seeded uniform points of the unit cube of [`PARAMETERS`], each
//!    evaluated on the calibration seeds.
//! 2. **Restarts**: argmin's Nelder–Mead from the best scan points of each velocity source,
//!    half the restarts each (`restart_points`), each within its start's velocity source
//!    (in unit coordinates, clamped, with a penalty outside the cube).
//! 3. **Numerics check**: the lab runs at [`crate::lab::SUBSTEPS`] plant sub-steps per
//!    sample, where only seed means are converged (SPEC §5.2 choice 3). The best member is
//!    kept only if, on [`Settings::numerics_seeds`], none of its five position-mode runs
//!    falls at [`crate::lab::SUBSTEPS`] or at four times as many and every method's mean `J`
//!    agrees between the two ([`numerics_check`]); otherwise the next member in cost order
//!    is tried, skipping members within [`NUMERICS_NEIGHBOURHOOD`] of a rejected one, up to
//!    [`NUMERICS_CANDIDATES`] candidates. A member near a stability edge can be held up by
//!    the coarse step's numerical damping: the check keeps the search from calibrating to it.
//! 4. **Ensemble**: every evaluated vector that meets every item of the cost (the evidence's
//!    tolerance); if there is none, the vectors within [`NEAR_BEST`] of the best cost (the
//!    report says which). Per-parameter spread (min, max, mean, sd) over the ensemble and a
//!    profile (best cost per fifth of each parameter's range over all evaluations).
//! 5. **Held-out check**: for each of the five `J`, the best evaluated vector of the cost
//!    without that `J` (and the ordering pairs it is in), refined by a short Nelder–Mead,
//!    predicts it on the report seeds.
//! 6. **Report**: the best vector and the held-out predictions are re-run on the *report*
//!    seeds (disjoint from the calibration seeds); `J` means with standard errors, the
//!    evidence met or missed with margins, the observer-drift check.
//!
//! Everything is a deterministic function of [`Settings`]: evaluations are independent runs
//! collected in order ([`crate::runs::map_ordered`]), so thread count changes no byte.

//!
//! # Modules (each uses only those above it)
//!
//! | module | what |
//! | --- | --- |
//! | [`evidence`], [`margin`] | the §7 evidence items and their cost; linear margins of the lab's loops |
//! | `settings` | [`Settings`], [`Evaluated`] |
//! | `member` | a member's runs on noise seeds ([`run_member`], [`member_specs`], [`tune_observer`]) |
//! | `checks`, `numerics` | the §7 procedure checks ([`procedure_checks`]); the numerics check ([`numerics_check`]) |
//! | `report` | [`Calibration`] and the report on the report seeds ([`report()`]) |
//! | `stored`, `markdown` | the stored result ([`parse`], [`write()`]); its Markdown ([`markdown()`]) |
//! | this module | the search: scan, Nelder–Mead restarts, ensemble, held-out predictions ([`calibrate()`]) |
//!
//! Every item is re-exported here, so its path is `calibration::ITEM` whichever file holds it.

pub mod evidence;
pub mod margin;

mod checks;
mod markdown;
mod member;
mod numerics;
mod report;
mod settings;
mod stored;

pub use checks::{Expectation, ProcedureCheck, procedure_checks, procedure_checks_in};
pub use markdown::{
    PINNED, README_MARKERS, distinct_ensemble, expectation_words, j_table, markdown,
    profile_classes, with_readme_section,
};
pub use member::{
    KeptRun, LabRuns, OBSERVER_K_GRID, ObserverGain, apply, kept_run, member_spec, member_specs,
    run_member, run_member_in, run_member_methods, run_member_methods_in, run_member_with,
    sim_amplitude, tune_observer, tune_observer_in, velocity_specs,
};
pub use numerics::{
    NUMERICS_CANDIDATES, NUMERICS_FINE_SUBSTEPS, NUMERICS_NEIGHBOURHOOD, NumericsCheck,
    NumericsRuns, numerics_check,
};
pub use report::{
    BranchBest, Calibration, HeldOut, MethodJ, Report, Spread, fingerprint, observer_drift, report,
    report_in,
};
pub use settings::{Evaluated, FORMAT_VERSION, MAX_BUDGET, NEAR_BEST, Settings};
pub use stored::{STORED, calibrated_source, parse, stored, to_json, write};

use member::settings_runs;
use numerics::{near, numerics_pick};

use std::sync::Mutex;

use argmin::core::{CostFunction, Executor};
use argmin::solver::neldermead::NelderMead;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::error::{ExperimentError, Result};
use crate::lab::THESIS_J;
use crate::lab::family::{ANALOG_VELOCITY, DIM, FAMILY_VERSION, Member, PARAMETERS, START_POINTS};
use crate::runs::map_ordered;
use evidence::Held;

struct Evaluator<'a> {
    settings: &'a Settings,
    sim_amplitude: f64,
}

impl Evaluator<'_> {
    fn eval(&self, member: Member, parallel: bool) -> Result<Evaluated> {
        let s = self.settings;
        let (runs, observer_k) = settings_runs(
            &member,
            &s.seeds,
            s,
            parallel,
            ObserverGain::Tuned,
            s.velocity_upright_in_cost,
            &LabRuns::new(),
        )?;
        let items = evidence::evaluate(&runs, self.sim_amplitude, Held::None);
        let mut held_costs = [0.0; 5];
        for (i, h) in held_costs.iter_mut().enumerate() {
            *h = evidence::cost(&evidence::evaluate(&runs, self.sim_amplitude, Held::Out(i)));
        }
        let js = evidence::mean_j(&runs);
        Ok(Evaluated {
            member,
            cost: evidence::cost(&items),
            held_costs,
            consistent: evidence::consistent(&items),
            j: js.map(|j| j.0),
            observer_k,
        })
    }
}

/// argmin's view of the cost: unit coordinates, clamped, with a penalty outside the cube.
struct Problem<'a> {
    evaluator: &'a Evaluator<'a>,
    held: Held,
    log: Mutex<Vec<Evaluated>>,
    first_error: Mutex<Option<String>>,
}

impl CostFunction for Problem<'_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, u: &Self::Param) -> std::result::Result<f64, argmin::core::Error> {
        let outside: f64 = u.iter().map(|x| (x - x.clamp(0.0, 1.0)).powi(2)).sum();
        let member = Member::from_unit(u);
        match self.evaluator.eval(member, false) {
            Ok(e) => {
                let c = match self.held {
                    Held::None => e.cost,
                    Held::Out(i) => e.held_costs[i],
                };
                if let Ok(mut log) = self.log.lock() {
                    log.push(e);
                }
                Ok(c + 1e3 * outside)
            }
            Err(err) => {
                if let Ok(mut f) = self.first_error.lock() {
                    f.get_or_insert(err.to_string());
                }
                Ok(evidence::DIVERGED_COST * 10.0)
            }
        }
    }
}

/// The initial Nelder–Mead simplex of a restart at unit coordinates `start`: `start` and one
/// vertex per coordinate moved by 0.15 (inward near the upper bound). The velocity source is
/// a switch between two branches of the family, not a scale, so the simplex spans the other
/// coordinates only, and every point Nelder–Mead forms keeps the start's branch exactly.
pub fn branch_simplex(start: &[f64]) -> Vec<Vec<f64>> {
    let mut simplex = vec![start.to_vec()];
    for i in (0..start.len()).filter(|&i| i != ANALOG_VELOCITY) {
        let mut v = start.to_vec();
        v[i] = if v[i] > 0.85 { v[i] - 0.15 } else { v[i] + 0.15 };
        simplex.push(v);
    }
    simplex
}

fn nelder_mead(
    evaluator: &Evaluator<'_>,
    start: &[f64],
    held: Held,
    budget: usize,
) -> Result<Vec<Evaluated>> {
    let simplex = branch_simplex(start);
    let problem =
        Problem { evaluator, held, log: Mutex::new(Vec::new()), first_error: Mutex::new(None) };
    let iters = budget.saturating_sub(DIM + 1).div_ceil(2).max(1) as u64;
    let fail = |e: argmin::core::Error| ExperimentError::Calibration {
        stage: "nelder-mead",
        reason: e.to_string(),
    };
    let solver: NelderMead<Vec<f64>, f64> =
        NelderMead::new(simplex).with_sd_tolerance(1e-9).map_err(fail)?;
    let result =
        Executor::new(problem, solver).configure(|s| s.max_iters(iters)).run().map_err(fail)?;
    let problem = result.problem.problem.ok_or(ExperimentError::Calibration {
        stage: "nelder-mead",
        reason: "argmin returned no problem".into(),
    })?;
    if let Some(reason) = problem.first_error.into_inner().ok().flatten() {
        return Err(ExperimentError::Calibration { stage: "evaluation", reason });
    }
    problem.log.into_inner().map_err(|_| ExperimentError::Calibration {
        stage: "nelder-mead",
        reason: "a poisoned evaluation log".into(),
    })
}

/// Runs the calibration of the [module docs](self); `progress` receives a line per stage.
///
/// # Errors
/// Bad settings, failed runs or an optimiser error.
pub fn calibrate(
    settings: &Settings,
    parallel: bool,
    progress: &dyn Fn(&str),
) -> Result<Calibration> {
    settings.check()?;
    let sim_amp = sim_amplitude(settings.horizon)?;
    let evaluator = Evaluator { settings, sim_amplitude: sim_amp };
    // 1. Scan.
    let restarts = settings.restarts.max(1);
    let scan_n = (settings.budget / 3).max(restarts);
    let mut rng = ChaCha8Rng::seed_from_u64(settings.seed);
    let today = Member(PARAMETERS.map(|p| p.today)).to_unit();
    let mut points = vec![today];
    points.extend(START_POINTS.iter().map(|m| Member(*m).to_unit()));
    while points.len() < scan_n {
        points.push((0..DIM).map(|_| rng.random::<f64>()).collect());
    }
    progress(&format!("scan: {} points", points.len()));
    let mut all: Vec<Evaluated> =
        map_ordered(&points, parallel, |u| evaluator.eval(Member::from_unit(u), false))?;
    // 2. Restarts from the best distinct scan points.
    let mut order: Vec<usize> = (0..all.len()).collect();
    order.sort_by(|&a, &b| all[a].cost.total_cmp(&all[b].cost).then(a.cmp(&b)));
    let starts: Vec<Vec<f64>> =
        restart_points(&all, &order, restarts).iter().map(|&i| all[i].member.to_unit()).collect();
    let per = (settings.budget - scan_n) / restarts;
    progress(&format!("restarts: {restarts} × {per} evaluations"));
    let logs = map_ordered(&starts, parallel, |s| nelder_mead(&evaluator, s, Held::None, per))?;
    for l in logs {
        all.extend(l);
    }
    // 3. Numerics check.
    progress("numerics check");
    let (best_i, numerics, rejected) = numerics_pick(&all, settings, parallel, progress)?;
    let best = all[best_i].clone();
    // 5. Held-out check.
    progress("held-out refinements");
    let held: Vec<usize> = (0..5).collect();
    let held_logs = map_ordered(&held, parallel, |&i| {
        let start = (0..all.len())
            .min_by(|&a, &b| all[a].held_costs[i].total_cmp(&all[b].held_costs[i]).then(a.cmp(&b)))
            .unwrap_or(0);
        // Refine only with a budget beyond the simplex; otherwise the pool's best is the fit.
        let log = if settings.holdout_budget > DIM + 1 {
            nelder_mead(
                &evaluator,
                &all[start].member.to_unit(),
                Held::Out(i),
                settings.holdout_budget,
            )?
        } else {
            Vec::new()
        };
        let pick = std::iter::once(&all[start])
            .chain(log.iter())
            .min_by(|a, b| a.held_costs[i].total_cmp(&b.held_costs[i]))
            .map_or((all[start].member, all[start].observer_k), |e| (e.member, e.observer_k));
        Ok((log, pick))
    })?;
    let mut held_out_members = Vec::new();
    for (log, pick) in held_logs {
        all.extend(log);
        held_out_members.push(pick);
    }
    let evaluations = all.len();
    let fp = fingerprint(all.iter().map(|e| e.cost));
    // 4. Ensemble and spreads.
    // Members the numerics check rejected, and their near copies, are in no ensemble and
    // lead no branch.
    let kept = |e: &&Evaluated| !rejected.iter().any(|r| near(r, &e.member));
    let consistent: Vec<&Evaluated> = all.iter().filter(|e| e.consistent).filter(kept).collect();
    let ensemble_consistent = !consistent.is_empty();
    let ensemble: Vec<&Evaluated> = if ensemble_consistent {
        consistent
    } else {
        all.iter().filter(|e| e.cost <= NEAR_BEST * best.cost).filter(kept).collect()
    };
    let spreads = PARAMETERS
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let v: Vec<f64> = ensemble.iter().map(|e| e.member.0[k]).collect();
            let n = v.len().max(1) as f64;
            let mean = v.iter().sum::<f64>() / n;
            let sd = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n).sqrt();
            let mut profile: [Option<f64>; 5] = [None; 5];
            for e in &all {
                let u = p.unit(e.member.0[k]);
                let bin = ((u * 5.0) as usize).min(4);
                profile[bin] = Some(profile[bin].map_or(e.cost, |c: f64| c.min(e.cost)));
            }
            Spread {
                name: p.name.to_owned(),
                best: best.member.0[k],
                min: v.iter().copied().fold(f64::INFINITY, f64::min),
                max: v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                mean,
                sd,
                relative_sd: {
                    let u: Vec<f64> = v.iter().map(|x| p.unit(*x)).collect();
                    let mu = u.iter().sum::<f64>() / n;
                    (u.iter().map(|x| (x - mu).powi(2)).sum::<f64>() / n).sqrt()
                },
                profile,
            }
        })
        .collect();
    // 6. Report seeds.
    progress("report seeds");
    // The report's velocity runs are the `velocity-upright` check's: run once.
    let best_runs = LabRuns::new();
    let rep = report_in(&best.member, best.observer_k, settings, sim_amp, parallel, &best_runs)?;
    let mut held_out = Vec::new();
    for (i, m) in held_out_members.iter().enumerate() {
        let (runs, _) = settings_runs(
            &m.0,
            &settings.report_seeds,
            settings,
            parallel,
            ObserverGain::Fixed(m.1),
            false,
            &LabRuns::new(),
        )?;
        let (mean, se) = evidence::mean_j(&runs)[i];
        let (stem, thesis) = THESIS_J[i];
        held_out.push(HeldOut {
            method: stem.to_owned(),
            thesis,
            predicted: mean,
            se,
            error_pct: 100.0 * (mean - thesis) / thesis,
            member: m.0,
        });
    }
    let drift = observer_drift(
        &best.member,
        best.observer_k,
        &settings.report_seeds,
        settings.horizon,
        parallel,
    )?;
    let checks = procedure_checks_in(
        &best.member,
        best.observer_k,
        &settings.report_seeds,
        settings.horizon,
        parallel,
        &best_runs,
    )?;
    progress("best of each velocity source");
    let mut branches = Vec::new();
    for analog in [false, true] {
        // A rejected member (or a near-copy) is no branch's best; the best's branch is
        // then led by the best.
        let pick = all
            .iter()
            .filter(|e| e.member.analog_velocity() == analog)
            .filter(kept)
            .min_by(|a, b| a.cost.total_cmp(&b.cost));
        if let Some(e) = pick {
            branches.push(BranchBest {
                analog_velocity: if analog { 1.0 } else { 0.0 },
                member: e.member,
                cost: e.cost,
                observer_gain: e.observer_k,
                report: report(&e.member, e.observer_k, settings, sim_amp, parallel)?,
            });
        }
    }
    Ok(Calibration {
        format_version: FORMAT_VERSION,
        family_version: FAMILY_VERSION,
        settings: settings.clone(),
        evaluations,
        parameters: PARAMETERS.iter().map(|p| p.name.to_owned()).collect(),
        best: best.member,
        observer_gain: best.observer_k,
        best_cost: best.cost,
        ensemble_consistent,
        ensemble: ensemble.iter().map(|e| (e.member, e.cost)).collect(),
        spreads,
        report: rep,
        held_out,
        observer_drift: drift,
        checks,
        branches,
        numerics,
        fingerprint: fp,
        fingerprint_reduced: String::new(),
    })
}

/// Indices of the restarts' start points (`order` sorts `scan` by cost): both branches of
/// the family's one discrete switch of sensing (`analog_velocity`) are refined alike, each
/// restart within its branch — the best `⌈n/2⌉` scan points of the branch of the scan's
/// best and the best `⌊n/2⌋` of the other (fewer if a branch has fewer points; the rest
/// then from the other branch), in cost order.
fn restart_points(scan: &[Evaluated], order: &[usize], n: usize) -> Vec<usize> {
    let analog = |i: usize| scan[i].member.analog_velocity();
    let Some(&best) = order.first() else { return Vec::new() };
    let lead = analog(best);
    let same: Vec<usize> = order.iter().copied().filter(|&i| analog(i) == lead).collect();
    let other: Vec<usize> = order.iter().copied().filter(|&i| analog(i) != lead).collect();
    let n_other = (n / 2).min(other.len());
    let n_same = (n - n_other).min(same.len());
    let n_other = (n - n_same).min(other.len());
    let mut picked: Vec<usize> = same[..n_same].iter().chain(&other[..n_other]).copied().collect();
    picked.sort_by_key(|&i| order.iter().position(|&j| j == i));
    picked
}

/// The reduced-budget fingerprint: the FNV-1a of the costs that [`calibrate`] evaluates with
/// [`Settings::reduced`] (no report stage).
///
/// # Errors
/// As [`calibrate`].
pub fn reduced_fingerprint(parallel: bool) -> Result<String> {
    let settings = Settings::reduced();
    let sim_amp = sim_amplitude(settings.horizon)?;
    let evaluator = Evaluator { settings: &settings, sim_amplitude: sim_amp };
    let mut rng = ChaCha8Rng::seed_from_u64(settings.seed);
    let mut points = vec![Member(PARAMETERS.map(|p| p.today)).to_unit()];
    while points.len() < settings.budget / 2 {
        points.push((0..DIM).map(|_| rng.random::<f64>()).collect());
    }
    let mut all: Vec<Evaluated> =
        map_ordered(&points, parallel, |u| evaluator.eval(Member::from_unit(u), false))?;
    let mut order: Vec<usize> = (0..all.len()).collect();
    order.sort_by(|&a, &b| all[a].cost.total_cmp(&all[b].cost).then(a.cmp(&b)));
    let start = all[order[0]].member.to_unit();
    all.extend(nelder_mead(&evaluator, &start, Held::None, settings.budget / 2)?);
    Ok(fingerprint(all.iter().map(|e| e.cost)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lab::family::TODAY;

    #[test]
    fn an_identification_share_outside_the_half_window_is_rejected() {
        for w in [-0.1, 0.51, f64::NAN, f64::INFINITY] {
            let s = Settings { identification_share: w, ..Settings::reduced() };
            let e = s.check().unwrap_err().to_string();
            assert!(e.contains("identification_share"), "{e}");
        }
        let half = Settings { identification_share: 0.5, ..Settings::reduced() };
        assert!(half.check().is_ok());
        // Zero is not written, so the stored calibration's bytes keep their settings.
        let json = serde_json::to_string(&Settings::reduced()).unwrap();
        assert!(!json.contains("identification_share"), "{json}");
    }

    #[test]
    fn a_check_is_met_as_its_expectation_says() {
        let check = |expectation, fallen| ProcedureCheck {
            id: "x".into(),
            observation: String::new(),
            expectation,
            fallen,
            runs: 4,
            fallen_by_method: Vec::new(),
        };
        assert!(check(Expectation::Falls, 2).met() && !check(Expectation::Falls, 1).met());
        assert!(check(Expectation::StaysUp, 0).met() && !check(Expectation::StaysUp, 1).met());
    }

    #[test]
    fn distinct_ensemble_drops_repeated_vectors_and_sorts_by_cost() {
        let a = Member([0.1; DIM]);
        let b = Member([0.2; DIM]);
        let ensemble = vec![(b, 3.0), (a, 1.0), (b, 3.0), (a, 1.0)];
        assert_eq!(distinct_ensemble(&ensemble), vec![(a, 1.0), (b, 3.0)]);
    }

    #[test]
    fn restarts_refine_both_velocity_sources() {
        let point = |analog: f64, cost: f64| {
            let mut m = Member(TODAY);
            m.0[ANALOG_VELOCITY] = analog;
            Evaluated {
                member: m,
                cost,
                held_costs: [cost; 5],
                consistent: false,
                j: [1.0; 5],
                observer_k: 1.5,
            }
        };
        // Costs 1, 2, 3 differentiate; 4 and 5 are analog.
        let scan =
            [point(1.0, 5.0), point(0.0, 2.0), point(0.0, 1.0), point(1.0, 4.0), point(0.0, 3.0)];
        let order = [2, 1, 4, 3, 0];
        assert_eq!(restart_points(&scan, &order, 3), vec![2, 1, 3]);
        assert_eq!(restart_points(&scan, &order, 4), vec![2, 1, 3, 0]);
        assert_eq!(restart_points(&scan, &order, 1), vec![2]);
        // Not enough analog points: the rest from the other branch.
        assert_eq!(restart_points(&scan, &order, 5), vec![2, 1, 4, 3, 0]);
    }

    #[test]
    fn the_numerics_check_fails_on_a_fall_or_a_moved_mean() {
        let runs = |js: &[Option<f64>]| NumericsRuns::of(js);
        let a = runs(&[Some(1.0), Some(1.2), Some(0.8), Some(1.0)]);
        assert!((a.mean - 1.0).abs() < 1e-12 && a.fell == 0);
        // sd = √(0.08/3), se = sd/2.
        assert!((a.se - (0.08f64 / 3.0).sqrt() / 2.0).abs() < 1e-12);
        let check = |coarse: NumericsRuns, fine: NumericsRuns| NumericsCheck {
            cost: 1.0,
            seeds: vec![0, 1, 2, 3],
            coarse: vec![coarse; 5],
            fine: vec![fine; 5],
        };
        assert!(check(a, a).passed());
        assert!(check(a, a).failures().is_empty());
        let fell = runs(&[Some(1.0), None, Some(0.8), Some(1.2)]);
        assert_eq!(fell.fell, 1);
        assert!(!check(a, fell).passed());
        assert!(check(a, fell).failures().contains("fell in 0/4 and 1/4"));
        let tol = NumericsCheck::tolerance(&a, &a);
        let moved = NumericsRuns { mean: a.mean + 1.5 * tol, ..a };
        assert!(!check(a, moved).passed());
        let close = NumericsRuns { mean: a.mean + 0.5 * tol, ..a };
        assert!(check(a, close).passed());
        assert!(NumericsRuns::of(&[None, None]).mean.is_nan());
    }

    #[test]
    fn near_copies_are_within_the_neighbourhood() {
        let a = Member(TODAY);
        let mut u = a.to_unit();
        u[0] += 0.5 * NUMERICS_NEIGHBOURHOOD;
        assert!(near(&a, &Member::from_unit(&u)));
        u[0] += NUMERICS_NEIGHBOURHOOD;
        assert!(!near(&a, &Member::from_unit(&u)));
    }
}
