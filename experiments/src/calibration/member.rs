//! A family member's runs: the five position-mode methods (and the velocity-mode runs) on
//! noise seeds, with the Dahl observer's gain tuned over [`OBSERVER_K_GRID`] or fixed.

use crate::calibration::evidence::{self, SeedRuns, TraceStats};
use crate::calibration::settings::Settings;
use crate::error::{ExperimentError, Result};
use crate::lab::THESIS_J;
use crate::lab::family::Member;
use crate::result::ScenarioResult;
use crate::runs::{RunCache, map_ordered};
use crate::spec::{CompensatorSpec, ScenarioSpec};

/// What the calibration's readers keep of one lab run: its `J`, its position trace's
/// statistics and the identified parameters (not the trace itself, so that a cache of them
/// stays small). `None` in a [`LabRuns`] entry: the method's identification failed on the
/// member (an estimation, observer or friction error of its identification).
#[derive(Debug, Clone, PartialEq)]
pub struct KeptRun {
    /// The run's `J` (`None`: the pendulum fell).
    pub j: Option<f64>,
    /// [`TraceStats::of`] the run's trace.
    pub stats: Option<TraceStats>,
    /// The parameters identified in the identification run.
    pub identified: std::collections::BTreeMap<String, f64>,
}

impl KeptRun {
    fn of(r: &ScenarioResult) -> Self {
        Self {
            j: r.summary.j,
            stats: TraceStats::of(&r.trace),
            identified: r.summary.identified.clone(),
        }
    }
}

/// The lab runs of one report (run-all's lab section) by spec ([`RunCache`]): the sections
/// that run the same member on the same seeds (the report's five methods and the ensemble's
/// member of the same vector, the report's velocity runs and the `velocity-upright` check)
/// compute each run once. Every entry is a deterministic function of its spec, so sharing one
/// changes no byte of any section.
pub type LabRuns = RunCache<Option<KeptRun>>;

/// The run of `spec` (tolerating a failed identification) through `runs`.
///
/// # Errors
/// As [`crate::scenario::run`], except a failed identification (`None`).
pub fn kept_run(runs: &LabRuns, spec: &ScenarioSpec) -> Result<Option<KeptRun>> {
    kept(runs, spec)
}

fn kept(runs: &LabRuns, spec: &ScenarioSpec) -> Result<Option<KeptRun>> {
    runs.get_or_compute(spec, || {
        tolerate(crate::scenario::run(spec)).map(|r| r.as_ref().map(KeptRun::of))
    })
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
pub fn member_spec(member: &Member, id: &str, seed: u64, horizon: f64) -> Result<ScenarioSpec> {
    let mut s = crate::registry::find(id)?;
    apply(member, &mut s);
    s.seed = crate::lab::SEED + seed;
    s.horizon = horizon;
    s.identification_horizon = horizon;
    Ok(s)
}

/// Whether the pendulum fell in the run of `spec` (SPEC §6); a method whose identification
/// fails on this member counts as fallen: the run does not exist.
pub(super) fn falls(spec: &ScenarioSpec, runs: &LabRuns) -> Result<bool> {
    kept(runs, spec).map(|r| r.is_none_or(|r| r.j.is_none()))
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
    /// A run the caller does not read (the friction-feedback variants of
    /// [`run_member_methods`]).
    Skip,
}

/// A method whose identification gives unphysical parameters failed on this member (as a
/// diverged run): `None`, not an error of the calibration.
pub(super) fn tolerate(r: Result<ScenarioResult>) -> Result<Option<ScenarioResult>> {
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
pub(super) fn set_observer_gain(spec: &mut ScenarioSpec, k: f64) {
    if let CompensatorSpec::DahlObserver { k: gain, .. } = &mut spec.compensator {
        *gain = k;
    }
}

/// The observer scenario `spec` at every gain of `grid`, all from one identification run
/// (made only if a gain is not in `runs` yet; the run of a gain is that of
/// [`crate::scenario::run`] on its spec, so the cache holds the same values either way).
fn observer_grid(
    spec: &ScenarioSpec,
    grid: &[f64],
    runs: &LabRuns,
) -> Result<Vec<Option<KeptRun>>> {
    // `None`: not identified yet; `Some(None)`: the identification failed (tolerated).
    let mut id: Option<Option<Option<crate::identify::Identification>>> = None;
    let mut out = Vec::with_capacity(grid.len());
    for &k in grid {
        let mut g = spec.clone();
        set_observer_gain(&mut g, k);
        out.push(runs.get_or_compute(&g, || {
            let found = if let Some(found) = &id {
                found.clone()
            } else {
                let found = match crate::identify::identify(spec) {
                    Ok(found) => Some(found),
                    Err(e) => tolerate(Err(e)).map(|_| None)?,
                };
                id = Some(found.clone());
                found
            };
            let Some(found) = found else { return Ok(None) };
            tolerate(crate::scenario::run_identified(&g, found))
                .map(|r| r.as_ref().map(KeptRun::of))
        })?);
    }
    Ok(out)
}

/// Index of the gain of lowest mean position-mode `J` over the seeds, from each seed's runs
/// at every gain of the grid (a diverged or failed run counts as infinite).
fn lowest_mean(grid_len: usize, per_seed: &[&[Option<KeptRun>]]) -> usize {
    let mean = |g: usize| {
        let js: Vec<f64> = per_seed
            .iter()
            .map(|v| v.get(g).and_then(Option::as_ref).and_then(|x| x.j))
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
    run_member_in(member, seeds, horizon, parallel, gain, velocity, &LabRuns::new())
}

/// [`run_member_with`] through `runs`: a run already in `runs` is not made again (the
/// results are the same bytes).
///
/// # Errors
/// As [`run_member`].
pub fn run_member_in(
    member: &Member,
    seeds: &[u64],
    horizon: f64,
    parallel: bool,
    gain: ObserverGain,
    velocity: bool,
    runs: &LabRuns,
) -> Result<(Vec<SeedRuns>, f64)> {
    run_member_runs(member, seeds, horizon, parallel, gain, (velocity, true), runs)
}

/// [`run_member`] without the three friction-feedback variants (their fields of
/// [`SeedRuns`] are `None`): the five methods' runs alone, for a reader of their `J` (the
/// ensemble study), at five eighths of the cost. The five methods' results are those of
/// [`run_member`], bit for bit.
///
/// # Errors
/// As [`run_member`].
pub fn run_member_methods(
    member: &Member,
    seeds: &[u64],
    horizon: f64,
    parallel: bool,
    gain: ObserverGain,
) -> Result<(Vec<SeedRuns>, f64)> {
    run_member_methods_in(member, seeds, horizon, parallel, gain, &LabRuns::new())
}

/// [`run_member_methods`] through `runs` (as [`run_member_in`]).
///
/// # Errors
/// As [`run_member`].
pub fn run_member_methods_in(
    member: &Member,
    seeds: &[u64],
    horizon: f64,
    parallel: bool,
    gain: ObserverGain,
    runs: &LabRuns,
) -> Result<(Vec<SeedRuns>, f64)> {
    run_member_runs(member, seeds, horizon, parallel, gain, (false, false), runs)
}

/// `(velocity, variants)`: the velocity-mode runs, the friction-feedback variants.
fn run_member_runs(
    member: &Member,
    seeds: &[u64],
    horizon: f64,
    parallel: bool,
    gain: ObserverGain,
    (velocity, variants): (bool, bool),
    cache: &LabRuns,
) -> Result<(Vec<SeedRuns>, f64)> {
    let grid: Vec<f64> = match gain {
        ObserverGain::Tuned => OBSERVER_K_GRID.to_vec(),
        ObserverGain::Fixed(k) => vec![k],
    };
    let mut jobs = Vec::new();
    for &s in seeds {
        let specs = member_specs(member, s, horizon, grid[0])?;
        for (i, spec) in specs.into_iter().enumerate() {
            jobs.push(if i >= THESIS_J.len() && !variants {
                Job::Skip
            } else if i == OBSERVER {
                Job::Grid(Box::new(spec))
            } else {
                Job::One(Box::new(spec))
            });
        }
    }
    let results = map_ordered(&jobs, parallel, |job| match job {
        Job::One(s) => Ok(vec![kept(cache, s)?]),
        Job::Grid(s) => observer_grid(s, &grid, cache),
        Job::Skip => Ok(Vec::new()),
    })?;
    let per_seed: Vec<&[Vec<Option<KeptRun>>]> = results.chunks(8).collect();
    let observer: Vec<&[Option<KeptRun>]> =
        per_seed.iter().map(|r| r.get(OBSERVER).map_or(&[][..], Vec::as_slice)).collect();
    let chosen = lowest_mean(grid.len(), &observer);
    let mut runs: Vec<SeedRuns> = per_seed
        .iter()
        .map(|r| {
            let get = |i: usize| {
                let g = if i == OBSERVER { chosen } else { 0 };
                r.get(i).and_then(|v| v.get(g)).and_then(Option::as_ref)
            };
            let j = |i: usize| get(i).and_then(|x| x.j);
            let st = |i: usize| get(i).filter(|x| x.j.is_some()).and_then(|x| x.stats);
            SeedRuns {
                j: [j(0), j(1), j(2), j(3), j(4)],
                stats: [st(0), st(1), st(2), st(3), st(4)],
                dahl: get(OBSERVER).map(|x| x.identified.clone()).unwrap_or_default(),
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
        let fell = map_ordered(&jobs, parallel, |s| falls(s, cache))?;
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
    tune_observer_in(member, seeds, horizon, parallel, &LabRuns::new())
}

/// [`tune_observer`] through `runs` (as [`run_member_in`]).
///
/// # Errors
/// As [`run_member`].
pub fn tune_observer_in(
    member: &Member,
    seeds: &[u64],
    horizon: f64,
    parallel: bool,
    runs: &LabRuns,
) -> Result<f64> {
    let mut jobs = Vec::new();
    for &s in seeds {
        if let Some(spec) = member_specs(member, s, horizon, OBSERVER_K_GRID[0])?.get(OBSERVER) {
            jobs.push(spec.clone());
        }
    }
    let results = map_ordered(&jobs, parallel, |spec| observer_grid(spec, &OBSERVER_K_GRID, runs))?;
    let per_seed: Vec<&[Option<KeptRun>]> = results.iter().map(Vec::as_slice).collect();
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
pub(super) fn settings_runs(
    member: &Member,
    seeds: &[u64],
    settings: &Settings,
    parallel: bool,
    gain: ObserverGain,
    velocity: bool,
    cache: &LabRuns,
) -> Result<(Vec<SeedRuns>, f64)> {
    let (runs, k) =
        run_member_in(member, seeds, settings.horizon, parallel, gain, velocity, cache)?;
    Ok((evidence::with_identification_share(runs, settings.identification_share), k))
}
