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

pub mod evidence;
pub mod margin;

use std::fmt::Write as _;
use std::sync::Mutex;

use argmin::core::{CostFunction, Executor};
use argmin::solver::neldermead::NelderMead;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::error::{ExperimentError, Result};
use crate::lab::THESIS_J;
use crate::lab::family::{ANALOG_VELOCITY, DIM, FAMILY_VERSION, Member, PARAMETERS, START_POINTS};
use crate::result::ScenarioResult;
use crate::runs::map_ordered;
use crate::spec::{CompensatorSpec, ScenarioSpec};
use evidence::{Held, ItemOutcome, SeedRuns, TraceStats};

/// Version of the stored calibration's format.
pub const FORMAT_VERSION: u32 = 5;
/// Without a consistent vector, the ensemble is the vectors with cost ≤ this × the best.
pub const NEAR_BEST: f64 = 2.0;
/// Largest budget (evaluations).
pub const MAX_BUDGET: usize = 100_000;

/// What a calibration run does.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    /// Seed of the scan's points.
    pub seed: u64,
    /// Evaluations of the search (scan + restarts); the held-out refinements add
    /// `holdout_budget` each.
    pub budget: usize,
    /// Nelder–Mead restarts.
    pub restarts: usize,
    /// Evaluations of each held-out refinement.
    pub holdout_budget: usize,
    /// Noise seeds (offsets from [`crate::lab::SEED`]) of the cost.
    pub seeds: Vec<u64>,
    /// Noise seeds of the report (disjoint from `seeds`).
    pub report_seeds: Vec<u64>,
    /// Horizon of every run (s).
    pub horizon: f64,
    /// Whether the cost also scores the five velocity-mode runs staying up
    /// (`velocity-upright`, figures 13–18); on for the stored calibration (off with
    /// `cargo xtask calibrate-lab --without-velocity-upright`) and for the reduced budget.
    #[serde(default)]
    pub velocity_upright_in_cost: bool,
    /// Share of the penalty window that the model-based methods spend in their
    /// identification phase (`evidence::with_identification_share`): 0 for the stored
    /// calibration (SPEC §5.2's reading), another reading with `cargo xtask calibrate-lab
    /// --identification-share W`.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub identification_share: f64,
    /// Noise seeds of the numerics check ([`numerics_check`]; disjoint from `seeds` and
    /// `report_seeds`; empty: no check).
    pub numerics_seeds: Vec<u64>,
}

#[allow(clippy::trivially_copy_pass_by_ref)] // serde's `skip_serializing_if` passes a reference
fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

impl Settings {
    /// The stored calibration's settings with `budget` evaluations.
    pub fn full(budget: usize) -> Self {
        Self {
            seed: 2004,
            budget,
            restarts: 4,
            holdout_budget: 0,
            seeds: (0..4).collect(),
            report_seeds: (100..108).collect(),
            horizon: 20.0,
            velocity_upright_in_cost: true,
            identification_share: 0.0,
            numerics_seeds: (200..232).collect(),
        }
    }

    /// The reduced budget of the fingerprint test.
    pub fn reduced() -> Self {
        Self {
            seed: 2004,
            budget: 12,
            restarts: 2,
            holdout_budget: 2,
            seeds: vec![0, 1],
            report_seeds: vec![100],
            horizon: 2.0,
            velocity_upright_in_cost: true,
            identification_share: 0.0,
            numerics_seeds: vec![200],
        }
    }

    fn check(&self) -> Result<()> {
        let bad = |name, value: f64, reason| {
            Err(ExperimentError::InvalidParameter { name, value, reason })
        };
        if self.budget < 2 * (self.restarts.max(1)) || self.budget > MAX_BUDGET {
            return bad("budget", self.budget as f64, "must be 2 × restarts ..= 100000");
        }
        if self.seeds.is_empty() || self.report_seeds.is_empty() {
            return bad("seeds", 0.0, "need calibration and report seeds");
        }
        if self.seeds.iter().any(|s| self.report_seeds.contains(s)) {
            return bad("report_seeds", 0.0, "must be disjoint from the calibration seeds");
        }
        if self
            .numerics_seeds
            .iter()
            .any(|s| self.seeds.contains(s) || self.report_seeds.contains(s))
        {
            return bad(
                "numerics_seeds",
                0.0,
                "must be disjoint from the calibration and report seeds",
            );
        }
        if !(self.horizon.is_finite() && self.horizon >= 1.0 && self.horizon <= 100.0) {
            return bad("horizon", self.horizon, "must be in 1 ..= 100 s");
        }
        let w = self.identification_share;
        if !(w.is_finite() && (0.0..=evidence::MAX_IDENTIFICATION_SHARE).contains(&w)) {
            return bad("identification_share", w, "must be in 0 ..= 0.5");
        }
        Ok(())
    }
}

/// One evaluated vector.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Evaluated {
    /// The member.
    pub member: Member,
    /// Its cost.
    pub cost: f64,
    /// Its cost without each `J` in turn (held-out costs).
    pub held_costs: [f64; 5],
    /// Whether it meets every item of the cost.
    pub consistent: bool,
    /// Its mean `J` per method (calibration seeds).
    pub j: [f64; 5],
    /// The observer gain tuned on the calibration seeds ([`OBSERVER_K_GRID`]).
    pub observer_k: f64,
}

/// The grid of the Dahl observer's gain `k` (rad/(s·N·m)) over which every member's
/// observer is tuned, as the thesis tuned its correction term ("the optimal correction term
/// … is seen to be K = 0.2u", §7.5): the gain of lowest mean position-mode `J` over the
/// seeds of the evaluation (a gain that destabilises the loop has a huge `J` and loses).
/// Velocity mode is not scored; on today's lab it destabilises from `k = 50`.
pub const OBSERVER_K_GRID: [f64; 6] = [1.5, 5.0, 15.0, 30.0, 60.0, 120.0];

/// How a member's observer gain is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ObserverGain {
    /// Tuned over [`OBSERVER_K_GRID`] on the seeds of the evaluation itself.
    Tuned,
    /// This gain (chosen on other seeds).
    Fixed(f64),
}

/// The five specs of a member plus the three friction-feedback variants, for one seed; the
/// observer (index 4) with gain `k`.
///
/// # Errors
/// A lab scenario missing from the registry.
pub fn member_specs(member: &Member, seed: u64, horizon: f64, k: f64) -> Result<Vec<ScenarioSpec>> {
    let mut out = Vec::with_capacity(8);
    let mut push = |id: &str, tc: Option<f64>| -> Result<()> {
        let mut s = member_spec(member, id, seed, horizon)?;
        match (tc, &mut s.compensator) {
            (Some(t), CompensatorSpec::FrictionFeedback { time_constant, .. }) => {
                *time_constant = t;
                s.id = format!("{}-tc{t}", s.id);
            }
            _ => set_observer_gain(&mut s, k),
        }
        out.push(s);
        Ok(())
    };
    for (stem, _) in THESIS_J {
        push(&format!("{stem}-pos"), None)?;
    }
    push("lab-ffb-pos", Some(0.025))?;
    push("lab-ffb-vel", Some(0.05))?;
    push("lab-ffb-vel", Some(0.1))?;
    Ok(out)
}

/// The five velocity-mode lab scenarios of `member` for one seed (the observer with gain
/// `k`), in [`THESIS_J`] order: what `velocity-upright` reads.
///
/// # Errors
/// A lab scenario missing from the registry.
pub fn velocity_specs(
    member: &Member,
    seed: u64,
    horizon: f64,
    k: f64,
) -> Result<Vec<ScenarioSpec>> {
    THESIS_J
        .iter()
        .map(|(stem, _)| {
            let mut s = member_spec(member, &format!("{stem}-vel"), seed, horizon)?;
            set_observer_gain(&mut s, k);
            Ok(s)
        })
        .collect()
}

/// The registry scenario `id` on `member`'s rig, with noise seed `seed` (an offset from
/// [`crate::lab::SEED`]) and `horizon` for the run and its identification.
///
/// # Errors
/// `id` is not registered.
fn member_spec(member: &Member, id: &str, seed: u64, horizon: f64) -> Result<ScenarioSpec> {
    let mut s = crate::registry::find(id)?;
    apply(member, &mut s);
    s.seed = crate::lab::SEED + seed;
    s.horizon = horizon;
    s.identification_horizon = horizon;
    Ok(s)
}

/// Whether the pendulum fell in the run of `spec` (SPEC §6); a method whose identification
/// fails on this member counts as fallen: the run does not exist.
fn falls(spec: &ScenarioSpec) -> Result<bool> {
    tolerate(crate::scenario::run(spec)).map(|r| r.is_none_or(|r| r.summary.j.is_none()))
}

/// Puts `member`'s friction, sensors, actuator and rig into `spec` (defined in the lab
/// component, which uses it for every `lab-*` scenario; re-exported here).
pub use crate::lab::apply;

/// Index of the observer among [`member_specs`].
const OBSERVER: usize = 4;

/// One unit of work of [`run_member`]: a run, or the observer at every gain of the grid
/// sharing one identification run ([`observer_grid`]).
enum Job {
    One(Box<ScenarioSpec>),
    Grid(Box<ScenarioSpec>),
}

/// A method whose identification gives unphysical parameters failed on this member (as a
/// diverged run): `None`, not an error of the calibration.
fn tolerate(r: Result<ScenarioResult>) -> Result<Option<ScenarioResult>> {
    match r {
        Ok(r) => Ok(Some(r)),
        Err(
            ExperimentError::Estimation(_)
            | ExperimentError::Observer(_)
            | ExperimentError::Friction(_),
        ) => Ok(None),
        Err(e) => Err(e),
    }
}

/// `spec` with its Dahl observer's gain set to `k` (unchanged for another compensator).
fn set_observer_gain(spec: &mut ScenarioSpec, k: f64) {
    if let CompensatorSpec::DahlObserver { k: gain, .. } = &mut spec.compensator {
        *gain = k;
    }
}

/// The observer scenario `spec` at every gain of `grid`, all from one identification run.
fn observer_grid(spec: &ScenarioSpec, grid: &[f64]) -> Result<Vec<Option<ScenarioResult>>> {
    let id = match crate::identify::identify(spec) {
        Ok(id) => id,
        Err(e) => return tolerate(Err(e)).map(|_| vec![None; grid.len()]),
    };
    grid.iter()
        .map(|&k| {
            let mut g = spec.clone();
            set_observer_gain(&mut g, k);
            tolerate(crate::scenario::run_identified(&g, id.clone()))
        })
        .collect()
}

/// Index of the gain of lowest mean position-mode `J` over the seeds, from each seed's runs
/// at every gain of the grid (a diverged or failed run counts as infinite).
fn lowest_mean(grid_len: usize, per_seed: &[&[Option<ScenarioResult>]]) -> usize {
    let mean = |g: usize| {
        let js: Vec<f64> = per_seed
            .iter()
            .map(|v| v.get(g).and_then(Option::as_ref).and_then(|x| x.summary.j))
            .map(|j| j.unwrap_or(f64::INFINITY))
            .collect();
        js.iter().sum::<f64>() / js.len().max(1) as f64
    };
    (0..grid_len).min_by(|&a, &b| mean(a).total_cmp(&mean(b))).unwrap_or(0)
}

/// Runs `member` on `seeds` (what the evidence reads) and returns the observer gain used.
///
/// # Errors
/// Invalid parameters or failed designs (a diverged run is a `None`, not an error).
pub fn run_member(
    member: &Member,
    seeds: &[u64],
    horizon: f64,
    parallel: bool,
    gain: ObserverGain,
) -> Result<(Vec<SeedRuns>, f64)> {
    run_member_with(member, seeds, horizon, parallel, gain, false)
}

/// [`run_member`], and with `velocity` also the five velocity-mode runs of every seed
/// ([`velocity_specs`], the observer at the gain chosen in position mode), counted in
/// [`SeedRuns::velocity_fell`].
///
/// # Errors
/// As [`run_member`].
pub fn run_member_with(
    member: &Member,
    seeds: &[u64],
    horizon: f64,
    parallel: bool,
    gain: ObserverGain,
    velocity: bool,
) -> Result<(Vec<SeedRuns>, f64)> {
    let grid: Vec<f64> = match gain {
        ObserverGain::Tuned => OBSERVER_K_GRID.to_vec(),
        ObserverGain::Fixed(k) => vec![k],
    };
    let mut jobs = Vec::new();
    for &s in seeds {
        let specs = member_specs(member, s, horizon, grid[0])?;
        for (i, spec) in specs.into_iter().enumerate() {
            jobs.push(if i == OBSERVER {
                Job::Grid(Box::new(spec))
            } else {
                Job::One(Box::new(spec))
            });
        }
    }
    let results = map_ordered(&jobs, parallel, |job| match job {
        Job::One(s) => Ok(vec![tolerate(crate::scenario::run(s))?]),
        Job::Grid(s) => observer_grid(s, &grid),
    })?;
    let per_seed: Vec<&[Vec<Option<ScenarioResult>>]> = results.chunks(8).collect();
    let observer: Vec<&[Option<ScenarioResult>]> =
        per_seed.iter().map(|r| r.get(OBSERVER).map_or(&[][..], Vec::as_slice)).collect();
    let chosen = lowest_mean(grid.len(), &observer);
    let mut runs: Vec<SeedRuns> = per_seed
        .iter()
        .map(|r| {
            let get = |i: usize| {
                let g = if i == OBSERVER { chosen } else { 0 };
                r.get(i).and_then(|v| v.get(g)).and_then(Option::as_ref)
            };
            let j = |i: usize| get(i).and_then(|x| x.summary.j);
            let st = |i: usize| {
                get(i).filter(|x| x.summary.j.is_some()).and_then(|x| TraceStats::of(&x.trace))
            };
            SeedRuns {
                j: [j(0), j(1), j(2), j(3), j(4)],
                stats: [st(0), st(1), st(2), st(3), st(4)],
                dahl: get(OBSERVER).map(|x| x.summary.identified.clone()).unwrap_or_default(),
                ffb_fast_amplitude: if j(5).is_some() {
                    st(5).map(|s| s.phi_amplitude)
                } else {
                    None
                },
                ffb_vel_j: [j(6), j(7)],
                velocity_fell: None,
            }
        })
        .collect();
    let k = grid[chosen];
    if velocity {
        let mut jobs = Vec::new();
        for &s in seeds {
            jobs.extend(velocity_specs(member, s, horizon, k)?);
        }
        let fell = map_ordered(&jobs, parallel, falls)?;
        for (r, f) in runs.iter_mut().zip(fell.chunks(THESIS_J.len())) {
            r.velocity_fell = Some(f.iter().filter(|&&x| x).count());
        }
    }
    Ok((runs, k))
}

/// The observer gain of [`OBSERVER_K_GRID`] with the lowest mean position-mode `J` of
/// `member` over `seeds` (the observer runs of [`run_member`] alone, one identification per
/// seed).
///
/// # Errors
/// As [`run_member`].
pub fn tune_observer(member: &Member, seeds: &[u64], horizon: f64, parallel: bool) -> Result<f64> {
    let mut jobs = Vec::new();
    for &s in seeds {
        if let Some(spec) = member_specs(member, s, horizon, OBSERVER_K_GRID[0])?.get(OBSERVER) {
            jobs.push(spec.clone());
        }
    }
    let results = map_ordered(&jobs, parallel, |spec| observer_grid(spec, &OBSERVER_K_GRID))?;
    let per_seed: Vec<&[Option<ScenarioResult>]> = results.iter().map(Vec::as_slice).collect();
    let best = lowest_mean(OBSERVER_K_GRID.len(), &per_seed);
    Ok(OBSERVER_K_GRID[best])
}

/// The arm amplitude of the thesis's simulation without compensation (`sim-dahl-pos`).
///
/// # Errors
/// As [`crate::scenario::run`].
pub fn sim_amplitude(horizon: f64) -> Result<f64> {
    let mut spec = crate::registry::find("sim-dahl-pos")?;
    spec.horizon = horizon;
    let r = crate::scenario::run(&spec)?;
    TraceStats::of(&r.trace).map(|s| s.phi_amplitude).ok_or(ExperimentError::InvalidParameter {
        name: "sim-dahl-pos trace",
        value: f64::NAN,
        reason: "has no phi column",
    })
}

/// `member`'s runs on `seeds` as `settings` read them: at its horizon, the model-based
/// methods' `J` with its identification share — what every stage of the calibration scores.
fn settings_runs(
    member: &Member,
    seeds: &[u64],
    settings: &Settings,
    parallel: bool,
    gain: ObserverGain,
    velocity: bool,
) -> Result<(Vec<SeedRuns>, f64)> {
    let (runs, k) = run_member_with(member, seeds, settings.horizon, parallel, gain, velocity)?;
    Ok((evidence::with_identification_share(runs, settings.identification_share), k))
}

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

/// One parameter's spread over the ensemble and its profile.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Spread {
    /// The parameter.
    pub name: String,
    /// Best-fit value.
    pub best: f64,
    /// Smallest ensemble value.
    pub min: f64,
    /// Largest ensemble value.
    pub max: f64,
    /// Ensemble mean.
    pub mean: f64,
    /// Ensemble standard deviation.
    pub sd: f64,
    /// Ensemble sd of the unit coordinate (the value over the bound width, logarithmic for a
    /// scale parameter; 1/√12 ≈ 0.29: not determined at all).
    pub relative_sd: f64,
    /// Best cost over all evaluations in each fifth of the parameter's range.
    pub profile: [Option<f64>; 5],
}

/// One method's report-seed result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MethodJ {
    /// The scenario stem.
    pub method: String,
    /// The thesis's `J`.
    pub thesis: f64,
    /// Mean `J` over the report seeds.
    pub mean: f64,
    /// Its standard error.
    pub se: f64,
    /// `mean − thesis`.
    pub deviation: f64,
    /// `(mean − thesis)/thesis` in %.
    pub deviation_pct: f64,
}

/// A member's evaluation on the report seeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// `J` per method.
    pub j: Vec<MethodJ>,
    /// Pairs in the thesis's order (of 10).
    pub pairs_in_order: usize,
    /// Every evidence item with its margin.
    pub evidence: Vec<ItemOutcome>,
}

/// One held-out prediction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HeldOut {
    /// The held-out method.
    pub method: String,
    /// The thesis's `J`.
    pub thesis: f64,
    /// Predicted mean `J` on the report seeds.
    pub predicted: f64,
    /// Its standard error.
    pub se: f64,
    /// `(predicted − thesis)/thesis` in %.
    pub error_pct: f64,
    /// The member calibrated without it.
    pub member: Member,
}

/// The best evaluated member of one velocity source (`analog_velocity`), the family's one
/// discrete switch of sensing, re-run on the report seeds: how far the branch the search
/// did not pick is from the evidence.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BranchBest {
    /// `analog_velocity` of the branch (0: encoder differences, 1: analog signals).
    pub analog_velocity: f64,
    /// Its best member.
    pub member: Member,
    /// That member's cost on the calibration seeds.
    pub cost: f64,
    /// Its observer gain, tuned on the calibration seeds.
    pub observer_gain: f64,
    /// The member on the report seeds.
    pub report: Report,
}

/// The stored result of a calibration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Calibration {
    /// [`FORMAT_VERSION`].
    pub format_version: u32,
    /// [`FAMILY_VERSION`].
    pub family_version: u32,
    /// The settings.
    pub settings: Settings,
    /// Evaluations made (search and held-out refinements).
    pub evaluations: usize,
    /// Parameter names, in vector order.
    pub parameters: Vec<String>,
    /// The best vector: the lowest-cost member that passed the numerics check.
    pub best: Member,
    /// Its observer gain, tuned on the calibration seeds ([`OBSERVER_K_GRID`]).
    pub observer_gain: f64,
    /// Its cost on the calibration seeds.
    pub best_cost: f64,
    /// Whether the ensemble is the consistent set (true) or the near-best set (false); either
    /// without the members the numerics check rejected and their near copies.
    pub ensemble_consistent: bool,
    /// The ensemble's vectors with their costs.
    pub ensemble: Vec<(Member, f64)>,
    /// Per-parameter spread and profile.
    pub spreads: Vec<Spread>,
    /// The best vector on the report seeds.
    pub report: Report,
    /// The five held-out predictions.
    pub held_out: Vec<HeldOut>,
    /// The observer-drift check on the report seeds: `rms(F̂_obs − F̂)/rms(F̂)` with
    /// compensation off (met when ≥ 0.5).
    pub observer_drift: f64,
    /// The other §7 observations checked on the report seeds but not in the cost
    /// ([`procedure_checks`]).
    pub checks: Vec<ProcedureCheck>,
    /// The best member of each velocity source that was evaluated ([`BranchBest`]), members
    /// the numerics check rejected left out.
    pub branches: Vec<BranchBest>,
    /// The numerics checks made, in cost order; the last is the best's unless every
    /// candidate failed (then the best is the lowest-cost member).
    pub numerics: Vec<NumericsCheck>,
    /// FNV-1a of every evaluated cost's bits, in order.
    pub fingerprint: String,
    /// [`reduced_fingerprint`] of this code (a test checks it is what the code produces).
    pub fingerprint_reduced: String,
}

/// FNV-1a of the bits of `xs`.
pub fn fingerprint(xs: impl IntoIterator<Item = f64>) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for x in xs {
        for b in x.to_bits().to_le_bytes() {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    format!("{h:016x}")
}

/// Evaluates `member` on the report seeds.
///
/// # Errors
/// As [`run_member`].
pub fn report(
    member: &Member,
    observer_k: f64,
    settings: &Settings,
    sim_amp: f64,
    parallel: bool,
) -> Result<Report> {
    let (runs, _) = settings_runs(
        member,
        &settings.report_seeds,
        settings,
        parallel,
        ObserverGain::Fixed(observer_k),
        settings.velocity_upright_in_cost,
    )?;
    let items = evidence::evaluate(&runs, sim_amp, Held::None);
    let js = evidence::mean_j(&runs);
    let j = THESIS_J
        .iter()
        .zip(js)
        .map(|((stem, thesis), (mean, se))| MethodJ {
            method: (*stem).to_owned(),
            thesis: *thesis,
            mean,
            se,
            deviation: mean - thesis,
            deviation_pct: 100.0 * (mean - thesis) / thesis,
        })
        .collect();
    let pairs = items.iter().find(|i| i.id == "ordering").map_or(0, |i| i.value as usize);
    Ok(Report { j, pairs_in_order: pairs, evidence: items })
}

/// The observer-drift statistic of `member` with observer gain `k` on `seeds`: mean over seeds of
/// `rms(F̂_obs − F̂)/rms(F̂)` in a run with the identified Dahl observer running alongside and
/// compensation off.
///
/// # Errors
/// As [`crate::scenario::run_passive_observer`].
pub fn observer_drift(
    member: &Member,
    k: f64,
    seeds: &[u64],
    horizon: f64,
    parallel: bool,
) -> Result<f64> {
    let one = |s: &u64| -> Result<f64> {
        let mut spec = member_spec(member, "lab-dahl-observer-pos", *s, horizon)?;
        set_observer_gain(&mut spec, k);
        let trace = match crate::scenario::run_passive_observer(&spec) {
            Ok((_, trace)) => trace,
            Err(
                ExperimentError::Estimation(_)
                | ExperimentError::Observer(_)
                | ExperimentError::Friction(_),
            ) => return Ok(f64::NAN),
            Err(e) => return Err(e),
        };
        let (Some(obs), Some(est)) =
            (trace.column("observer_estimate"), trace.column("friction_estimate"))
        else {
            return Ok(f64::NAN);
        };
        let (mut d2, mut e2) = (0.0, 0.0);
        for (o, e) in obs.iter().zip(est) {
            if o.is_finite() && e.is_finite() {
                d2 += (o - e).powi(2);
                e2 += e * e;
            }
        }
        Ok(if e2 > 0.0 { (d2 / e2).sqrt() } else { f64::NAN })
    };
    let v = map_ordered(seeds, parallel, one)?;
    Ok(evidence::mean_se(&v).map_or(f64::NAN, |m| m.0))
}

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
    let fell = map_ordered(&jobs, parallel, falls)?;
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
    fn of(js: &[Option<f64>]) -> Self {
        let up: Vec<f64> = js.iter().flatten().copied().collect();
        let n = up.len() as f64;
        let mean = if up.is_empty() { f64::NAN } else { up.iter().sum::<f64>() / n };
        let var = up.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
        Self { mean, se: (var / n.max(1.0)).sqrt(), fell: js.len() - up.len() }
    }
}

/// A member's numerics check ([module docs](self), step 3): its five position-mode methods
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
/// As [`run_member`].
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
fn numerics_pick(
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
fn near(a: &Member, b: &Member) -> bool {
    a.to_unit().iter().zip(b.to_unit()).all(|(x, y)| (x - y).abs() <= NUMERICS_NEIGHBOURHOOD)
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
    let rep = report(&best.member, best.observer_k, settings, sim_amp, parallel)?;
    let mut held_out = Vec::new();
    for (i, m) in held_out_members.iter().enumerate() {
        let (runs, _) = settings_runs(
            &m.0,
            &settings.report_seeds,
            settings,
            parallel,
            ObserverGain::Fixed(m.1),
            false,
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
    let checks = procedure_checks(
        &best.member,
        best.observer_k,
        &settings.report_seeds,
        settings.horizon,
        parallel,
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

/// The stored calibration (`experiments/data/lab-calibration.json`), as written by
/// `cargo xtask calibrate-lab`.
pub const STORED: &str = include_str!("../../data/lab-calibration.json");

/// The stored calibration, parsed.
///
/// # Errors
/// [`ExperimentError::Calibration`] if it does not parse or is of another format or family
/// version.
pub fn stored() -> Result<serde_json::Value> {
    let v: serde_json::Value = serde_json::from_str(STORED).map_err(|e| {
        ExperimentError::Calibration { stage: "stored result", reason: e.to_string() }
    })?;
    let version = |k: &str| v.get(k).and_then(serde_json::Value::as_u64);
    if version("format_version") != Some(u64::from(FORMAT_VERSION))
        || version("family_version") != Some(u64::from(FAMILY_VERSION))
    {
        return Err(ExperimentError::Calibration {
            stage: "stored result",
            reason: format!(
                "format/family version {:?}/{:?}, this code is {FORMAT_VERSION}/{FAMILY_VERSION}: run `cargo xtask calibrate-lab`",
                version("format_version"),
                version("family_version")
            ),
        });
    }
    Ok(v)
}

/// A calibration from its JSON text (as [`write`](fn@write) writes it), checked to be of this code's
/// format and family version.
///
/// # Errors
/// [`ExperimentError::Calibration`] if it does not parse or is of another version.
pub fn parse(text: &str) -> Result<Calibration> {
    let cal: Calibration = serde_json::from_str(text).map_err(|e| {
        ExperimentError::Calibration { stage: "calibration file", reason: e.to_string() }
    })?;
    if cal.format_version != FORMAT_VERSION || cal.family_version != FAMILY_VERSION {
        return Err(ExperimentError::Calibration {
            stage: "calibration file",
            reason: format!(
                "format/family version {}/{}, this code is {FORMAT_VERSION}/{FAMILY_VERSION}",
                cal.format_version, cal.family_version
            ),
        });
    }
    Ok(cal)
}

/// The Rust source of `lab/calibrated.rs` for `best`.
pub fn calibrated_source(best: &Member, observer_gain: f64) -> String {
    let mut s = String::from(
        "//! The stored calibration's best vector, written by `cargo xtask calibrate-lab` together\n\
         //! with `experiments/data/lab-calibration.json` (a test checks that they agree).\n\n\
         use crate::lab::family::DIM;\n\n\
         /// The calibrated family member (in [`crate::lab::family::PARAMETERS`] order).\n\
         pub const BEST: [f64; DIM] = [\n",
    );
    for (x, p) in best.0.iter().zip(PARAMETERS.iter()) {
        let _ = writeln!(s, "    // {}\n    {x:?},", p.name);
    }
    s.push_str("];\n");
    let _ = write!(
        s,
        "\n/// Its Dahl observer gain `k` (rad/(s·N·m)), tuned over\n\
         /// [`crate::calibration::OBSERVER_K_GRID`] on the calibration seeds.\n\
         pub const OBSERVER_GAIN: f64 = {observer_gain:?};\n"
    );
    s
}

/// Writes `cal` as JSON to `json` and its best vector as Rust to `rust`, atomically.
///
/// # Errors
/// Serialisation or I/O errors.
pub fn write(
    cal: &Calibration,
    json: &std::path::Path,
    rust: Option<&std::path::Path>,
) -> Result<()> {
    let mut text = serde_json::to_string_pretty(cal).map_err(|e| ExperimentError::Serialise {
        what: "lab calibration",
        reason: e.to_string(),
    })?;
    text.push('\n');
    crate::output::write_atomic(json, text.as_bytes())?;
    if let Some(r) = rust {
        crate::output::write_atomic(r, calibrated_source(&cal.best, cal.observer_gain).as_bytes())?;
    }
    Ok(())
}

/// The numerics check's paragraph of [`markdown`].
fn numerics_markdown(cal: &Calibration) -> String {
    let Some(last) = cal.numerics.last() else {
        return "\nNo numerics check was made (no numerics seeds).\n".to_owned();
    };
    let mut s = String::new();
    let _ = write!(
        s,
        "\nNumerics check (the five position-mode methods on {} seeds at {} and {} plant \
         sub-steps per sample): ",
        last.seeds.len(),
        crate::lab::SUBSTEPS,
        NUMERICS_FINE_SUBSTEPS
    );
    let rejected: Vec<String> = cal
        .numerics
        .iter()
        .filter(|c| !c.passed())
        .map(|c| format!("cost {:.3} ({})", c.cost, c.failures()))
        .collect();
    if last.passed() {
        let _ = write!(s, "the best member (cost {:.3}) passed", last.cost);
        if !rejected.is_empty() {
            let _ =
                write!(s, "; rejected before it, with their near copies: {}", rejected.join(", "));
        }
        s.push_str(
            ". The ensemble leaves rejected members and their near copies out; the profiles are \
             over every evaluated member.\n",
        );
    } else {
        let _ = writeln!(
            s,
            "**no candidate passed** ({}); the best member is the lowest-cost one.",
            rejected.join(", ")
        );
    }
    s
}

/// Markers around the generated calibration section of the experiments README.
pub const README_MARKERS: (&str, &str) =
    ("<!-- lab-calibration:begin (cargo xtask calibrate-lab) -->", "<!-- lab-calibration:end -->");

fn sig(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let digits = (3 - x.abs().log10().floor() as i32).clamp(0, 8) as usize;
    let s = format!("{x:.digits$}");
    if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_owned() } else { s }
}

/// The Markdown table of `rows`: each method's `J` beside the thesis's, mean ± s.e. and the
/// deviation, absolute and in %.
pub fn j_table(rows: &[MethodJ]) -> String {
    let mut s = String::from(
        "| method | thesis J | ours J (mean ± s.e.) | deviation | deviation % |\n\
         | --- | --- | --- | --- | --- |\n",
    );
    for m in rows {
        let _ = writeln!(
            s,
            "| {} | {} | {:.3} ± {:.3} | {:+.3} | {:+.1} % |",
            m.method, m.thesis, m.mean, m.se, m.deviation, m.deviation_pct
        );
    }
    s
}

/// Ratio of the best cost in a fifth of a parameter's range to the overall best above which
/// that fifth is excluded ([`profile_classes`]).
pub const PINNED: f64 = 2.0;

/// The parameters whose every other fifth of the range (by the profile) costs at least
/// [`PINNED`] × the best cost, and the others.
pub fn profile_classes(cal: &Calibration) -> (Vec<String>, Vec<String>) {
    let (mut pinned, mut loose) = (Vec::new(), Vec::new());
    for sp in &cal.spreads {
        let bins: Vec<f64> = sp.profile.iter().flatten().copied().collect();
        let at = (0..bins.len()).min_by(|&a, &b| bins[a].total_cmp(&bins[b]));
        let best = at.map_or(f64::INFINITY, |i| bins[i]);
        let rest_min = (0..bins.len())
            .filter(|&i| Some(i) != at)
            .map(|i| bins[i])
            .fold(f64::INFINITY, f64::min);
        let name = format!("`{}`", sp.name);
        if best.is_finite() && rest_min >= PINNED * best {
            pinned.push(name);
        } else {
            loose.push(name);
        }
    }
    (pinned, loose)
}

/// How a check's [`Expectation`] reads in the generated tables.
#[must_use]
pub fn expectation_words(e: Expectation) -> &'static str {
    match e {
        Expectation::Falls => "falls in at least half the runs",
        Expectation::StaysUp => "stays up in every run",
    }
}

/// The ensemble's distinct vectors, lowest cost first (a vector evaluated by two stages of
/// the search is in the ensemble twice, with the same cost).
#[must_use]
pub fn distinct_ensemble(ensemble: &[(Member, f64)]) -> Vec<(Member, f64)> {
    let mut sorted = ensemble.to_vec();
    sorted.sort_by(|a, b| a.1.total_cmp(&b.1));
    sorted.dedup_by(|a, b| a.0 == b.0);
    sorted
}

/// The calibration's tables in Markdown (the family with its calibrated values and spreads,
/// the report-seed `J` beside the thesis's, the evidence, the held-out predictions): the
/// generated section of the experiments README, so that no number there is copied by hand.
pub fn markdown(cal: &Calibration) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Family version {}, {} evaluations (seed {}, budget {}, {} restarts), {} calibration \
         seeds, {} report seeds, horizon {} s.\n",
        cal.family_version,
        cal.evaluations,
        cal.settings.seed,
        cal.settings.budget,
        cal.settings.restarts,
        cal.settings.seeds.len(),
        cal.settings.report_seeds.len(),
        cal.settings.horizon
    );
    if cal.settings.identification_share > 0.0 {
        let _ = writeln!(
            s,
            "The static map's and the observer's J are read as penalties over a window whose \
             first {:.0} % is their identification phase (`identification_share` {}).\n",
            100.0 * cal.settings.identification_share,
            cal.settings.identification_share
        );
    }
    s.push_str(
        "| parameter | bounds | calibrated | ensemble min … max (sd of unit coordinate) | profile: best cost per fifth of the range | justification |\n\
         | --- | --- | --- | --- | --- | --- |\n",
    );
    for (p, sp) in PARAMETERS.iter().zip(&cal.spreads) {
        let _ = writeln!(
            s,
            "| `{}` | {} … {}{} | {} | {} … {} ({:.2}) | {} | {} |",
            p.name,
            sig(p.lower),
            sig(p.upper),
            if p.log { " (log)" } else { "" },
            sig(sp.best),
            sig(sp.min),
            sig(sp.max),
            sp.relative_sd,
            sp.profile
                .iter()
                .map(|c| c.map_or_else(|| "–".to_owned(), |c| format!("{c:.0}")))
                .collect::<Vec<_>>()
                .join(" · "),
            p.justification
        );
    }
    let (pinned, loose) = profile_classes(cal);
    let _ = writeln!(
        s,
        "\nBy the profiles, pinned (every other fifth of the range costs at least {PINNED} × the best): {}; not pinned: {}.",
        if pinned.is_empty() { "none".to_owned() } else { pinned.join(", ") },
        if loose.is_empty() { "none".to_owned() } else { loose.join(", ") }
    );
    s.push_str(&numerics_markdown(cal));
    let _ = writeln!(
        s,
        "\nThe best member on the {} report seeds (not those it was chosen on):\n",
        cal.settings.report_seeds.len()
    );
    s.push_str(&j_table(&cal.report.j));
    let _ = writeln!(s, "\npairs in the thesis's order: {}/10\n", cal.report.pairs_in_order);
    s.push_str(
        "| evidence | statistic | target | margin | met |\n| --- | --- | --- | --- | --- |\n",
    );
    for i in &cal.report.evidence {
        let _ = writeln!(
            s,
            "| `{}` | {} | {} | {:+.3} | {} |",
            i.id,
            sig(i.value),
            sig(i.target),
            i.margin,
            if i.met { "met" } else { "**missed**" }
        );
    }
    let _ = writeln!(
        s,
        "\nobserver drift (compensation off; met when ≥ 0.5): {:.3}\n",
        cal.observer_drift
    );
    if !cal.checks.is_empty() {
        s.push_str(
            "| §7 check | in the cost | observation | expected | fell | met |\n| --- | --- | --- | --- | --- | --- |\n",
        );
        for c in &cal.checks {
            let in_cost = cal.report.evidence.iter().any(|i| i.id == c.id && i.in_cost);
            let _ = writeln!(
                s,
                "| `{}` | {} | {} | {} | {} | {} |",
                c.id,
                if in_cost { "yes" } else { "no" },
                c.observation,
                expectation_words(c.expectation),
                c.fell_text(),
                if c.met() { "met" } else { "**missed**" }
            );
        }
        s.push('\n');
    }
    if !cal.branches.is_empty() {
        s.push_str(
            "| velocity source | best cost (calibration seeds) | report seeds: J none · static · PI · ffb · observer, mean ± s.e. (deviation from the thesis) | pairs | evidence missed |\n| --- | --- | --- | --- | --- |\n",
        );
        for b in &cal.branches {
            let js: Vec<String> = b
                .report
                .j
                .iter()
                .map(|m| {
                    if m.mean.is_finite() {
                        format!("{:.3} ± {:.3} ({:+.0} %)", m.mean, m.se, m.deviation_pct)
                    } else {
                        "no stable run".to_owned()
                    }
                })
                .collect();
            let missed: Vec<String> = b
                .report
                .evidence
                .iter()
                .filter(|i| !i.met)
                .map(|i| format!("`{}`", i.id))
                .collect();
            let _ = writeln!(
                s,
                "| {} | {:.1} | {} | {}/10 | {} |",
                if b.analog_velocity >= 0.5 { "analog signals" } else { "encoder differences" },
                b.cost,
                js.join(" · "),
                b.report.pairs_in_order,
                if missed.is_empty() { "none".to_owned() } else { missed.join(", ") }
            );
        }
        s.push('\n');
    }
    s.push_str(
        "| held-out method | thesis J | predicted (mean ± s.e.) | error % |\n| --- | --- | --- | --- |\n",
    );
    for h in &cal.held_out {
        let _ = writeln!(
            s,
            "| {} | {} | {:.3} ± {:.3} | {:+.1} % |",
            h.method, h.thesis, h.predicted, h.se, h.error_pct
        );
    }
    let _ = writeln!(
        s,
        "\nbest cost {:.3}; ensemble {} evaluated vectors, {} distinct ({})",
        cal.best_cost,
        cal.ensemble.len(),
        distinct_ensemble(&cal.ensemble).len(),
        if cal.ensemble_consistent {
            "every evaluated vector that meets every item of the cost".to_owned()
        } else {
            format!("none meets every item: the near-best, cost ≤ {NEAR_BEST} × best")
        }
    );
    s
}

/// `readme` with its generated calibration section (between [`README_MARKERS`]) replaced by
/// [`markdown`] of `cal`; `None` if the markers are missing.
pub fn with_readme_section(readme: &str, cal: &Calibration) -> Option<String> {
    let (begin, end) = README_MARKERS;
    let a = readme.find(begin)? + begin.len();
    let b = a + readme[a..].find(end)?;
    Some(format!("{}\n{}{}", &readme[..a], markdown(cal), &readme[b..]))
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
