//! Running the study: each distinct cell once on its seeds, the plant-key runs and the
//! identifications shared ([`run_study`]), the count of its runs ([`run_count`]), and the
//! steps from cell results to [`StudyResults`] (`assemble`), which a merged sweep feeds too.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

use super::cell::{Cell, Factor, Method, Mode, ParameterError, PlantKey};
use super::design::StudyDesign;
use super::factor2;
use super::results::{CellResult, CellStats, Outcome, Selection};
use super::wiring::{self, cell_spec, dahl_equivalent, identify};
use crate::error::Result;
use crate::identify::Identification;
use crate::spec::ScenarioSpec;

/// The whole study's results. Everything but [`StudyResults::selection`] is on the report
/// seeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudyResults {
    /// The design that was run.
    pub design: StudyDesign,
    /// `σ̂0` of the baseline identification (seed 0).
    pub lab_sigma0: f64,
    /// The lab's integral rate `κ_lab = k_lab σ̂0` (1/s) of the observers with given
    /// parameters.
    pub lab_integral_rate: f64,
    /// The choices on the selection seeds.
    pub selection: Selection,
    /// One-factor-at-a-time cells (`factor` `None`: the baseline), report seeds; the gain
    /// sweep's cells (and the baseline) also in velocity mode.
    pub one_factor: Vec<(Option<Factor>, CellResult)>,
    /// The ideal cell used by the factorial (its `h` and gain chosen on the selection seeds).
    pub ideal: Cell,
    /// Factorial cells by mask (bit `i`: `Factor::FACTORIAL[i]` ideal); empty if not run.
    pub factorial: Vec<(u32, CellResult)>,
    /// The actuator-gain × feedback-factor sweep, report seeds.
    pub factor2: factor2::Factor2Results,
}

fn unique_plant_keys(cells: &[Cell]) -> Vec<(PlantKey, Cell)> {
    let mut out: Vec<(PlantKey, Cell)> = Vec::new();
    for c in cells {
        if !out.iter().any(|(k, _)| *k == c.plant_key()) {
            out.push((c.plant_key(), *c));
        }
    }
    out
}

fn identified_keys(cells: &[Cell]) -> Vec<(PlantKey, Cell)> {
    let with: Vec<Cell> =
        cells.iter().filter(|c| c.parameters == ParameterError::Identified).copied().collect();
    unique_plant_keys(&with)
}

/// Which cells run in velocity mode as well.
type VelocityFilter<'a> = &'a dyn Fn(&Cell) -> bool;

/// One evaluation run: its scenario and, for an identified observer, the index of its
/// identification.
struct Job {
    spec: ScenarioSpec,
    identification: Option<usize>,
}

/// The distinct cells of `cells`, in first-appearance order.
fn distinct(cells: &[Cell]) -> Vec<Cell> {
    let mut out: Vec<Cell> = Vec::with_capacity(cells.len());
    for c in cells {
        if !out.contains(c) {
            out.push(*c);
        }
    }
    out
}

/// What the study's runs have computed, by [`crate::runs::spec_hash`]: a run asked for
/// twice (the factor-2 sweep's cells at the lab's actuator gain and factor are the
/// baseline cell's runs) is computed once.
pub(crate) type StudyCache = crate::runs::RunCache<Outcome>;

/// Runs `cells` on `seeds` (every method; position mode, and velocity mode for the cells
/// `velocity` selects), each distinct cell once, sharing the observer-independent runs, and
/// the identification of the identified observers of one plant key, mode and seed (the
/// identification run is the scenario without compensation, so it does not depend on the
/// gain: each run is the registered procedure, `scenario::run`, exactly). Jobs are in a
/// fixed order and collected in that order; each evaluation run goes through `cache`.
#[allow(clippy::too_many_arguments)] // The study's context, passed down once.
fn run_cells(
    design: &StudyDesign,
    cells: &[Cell],
    seeds: &[u64],
    velocity: VelocityFilter<'_>,
    lab_rate: f64,
    parallel: bool,
    tick: &(dyn Fn() + Sync),
    cache: &StudyCache,
) -> Result<Vec<CellResult>> {
    let unique = distinct(cells);
    let results = run_distinct(design, &unique, seeds, velocity, lab_rate, parallel, tick, cache)?;
    Ok(cells
        .iter()
        .filter_map(|c| unique.iter().position(|u| u == c).and_then(|i| results.get(i)).cloned())
        .collect())
}

/// [`run_cells`] on distinct `cells`.
#[allow(clippy::too_many_arguments)] // As run_cells.
fn run_distinct(
    design: &StudyDesign,
    cells: &[Cell],
    seeds: &[u64],
    velocity: VelocityFilter<'_>,
    lab_rate: f64,
    parallel: bool,
    tick: &(dyn Fn() + Sync),
    cache: &StudyCache,
) -> Result<Vec<CellResult>> {
    let n = seeds.len();
    let h = design.horizon;
    let vel_cells: Vec<Cell> = cells.iter().filter(|c| velocity(c)).copied().collect();
    let modes = [(Mode::Position, cells), (Mode::Velocity, vel_cells.as_slice())];
    // Identifications: per mode, identified plant key and seed.
    let mut id_specs = Vec::new();
    let mut id_index: Vec<(Mode, PlantKey)> = Vec::new();
    for (mode, list) in modes {
        for (k, c) in identified_keys(list) {
            id_index.push((mode, k));
            for &s in seeds {
                id_specs.push(wiring::cell_spec_in(&c, Method::Observer, s, h, mode)?);
            }
        }
    }
    let idents: Vec<Option<Identification>> = crate::runs::map_ordered(&id_specs, parallel, |s| {
        let r = crate::identify::identify(s);
        tick();
        r
    })?;
    let plant_pos = unique_plant_keys(cells);
    let plant_vel = unique_plant_keys(&vel_cells);
    // Job layout: [observer pos per cell][observer vel per velocity cell]
    // [none, ffb pos per plant key][none, ffb vel per velocity plant key], each × seeds.
    let mut jobs = Vec::new();
    for (mode, list) in modes {
        for c in list {
            let ki = id_index.iter().position(|k| *k == (mode, c.plant_key()));
            for (si, &s) in seeds.iter().enumerate() {
                let spec = wiring::run_spec(c, Method::Observer, s, h, mode, lab_rate)?;
                let identification = match c.parameters {
                    ParameterError::Identified => ki.map(|i| i * n + si),
                    ParameterError::Relative { .. } => None,
                };
                jobs.push(Job { spec, identification });
            }
        }
    }
    let plants = [(Mode::Position, &plant_pos), (Mode::Velocity, &plant_vel)];
    for (mode, list) in plants {
        for (_, c) in list {
            for m in [Method::None, Method::FrictionFeedback] {
                for &s in seeds {
                    let spec = wiring::cell_spec_in(c, m, s, h, mode)?;
                    jobs.push(Job { spec, identification: None });
                }
            }
        }
    }
    let outcomes = crate::runs::map_ordered(&jobs, parallel, |job| {
        cache.get_or_compute(&job.spec, || {
            let out = match job.identification {
                None => Outcome::run(crate::scenario::run(&job.spec)?.summary.j),
                Some(i) => match idents.get(i).cloned().flatten() {
                    Some(id) if wiring::identification_failed(&id) => {
                        Outcome { j: None, identification_failed: true }
                    }
                    id => Outcome::run(crate::scenario::run_identified(&job.spec, id)?.summary.j),
                },
            };
            tick();
            Ok(out)
        })
    })?;
    let slice =
        |start: usize| outcomes.get(start..start + n).map(<[_]>::to_vec).unwrap_or_default();
    let js = |o: Vec<Outcome>| o.into_iter().map(|o| o.j).collect::<Vec<_>>();
    let obs_vel = cells.len() * n;
    let plant_pos_start = obs_vel + vel_cells.len() * n;
    let plant_vel_start = plant_pos_start + plant_pos.len() * 2 * n;
    let group = |c: &Cell, obs: usize, plant: &[(PlantKey, Cell)], start: usize| {
        let pi = plant.iter().position(|(k, _)| *k == c.plant_key()).unwrap_or(0);
        let none = js(slice(start + pi * 2 * n));
        let ffb = slice(start + (pi * 2 + 1) * n);
        let mut m = BTreeMap::new();
        m.insert(Method::Observer, CellStats::from_outcomes(seeds.to_vec(), &slice(obs), &none));
        m.insert(Method::FrictionFeedback, CellStats::from_outcomes(seeds.to_vec(), &ffb, &none));
        m.insert(Method::None, CellStats::from_runs(seeds.to_vec(), none, &[]));
        m
    };
    let mut out = Vec::with_capacity(cells.len());
    let mut vi = 0;
    for (ci, c) in cells.iter().enumerate() {
        let pos = group(c, ci * n, &plant_pos, plant_pos_start);
        let vel = if velocity(c) {
            let v = group(c, obs_vel + vi * n, &plant_vel, plant_vel_start);
            vi += 1;
            v
        } else {
            BTreeMap::new()
        };
        out.push(CellResult::new(*c, pos, vel));
    }
    Ok(out)
}

fn count_cells(cells: &[Cell], seeds: usize, velocity: VelocityFilter<'_>) -> u64 {
    let cells = distinct(cells);
    let vel: Vec<Cell> = cells.iter().filter(|c| velocity(c)).copied().collect();
    let ident = identified_keys(&cells).len() + identified_keys(&vel).len();
    let plant = unique_plant_keys(&cells).len() + unique_plant_keys(&vel).len();
    ((ident + cells.len() + vel.len() + 2 * plant) * seeds) as u64
}

/// Number of runs (identifications and evaluations) of the whole study when the selection
/// seeds choose the sample period `h` and the gain `gain`: the baseline identification, the
/// selection cells, the one-factor and factorial cells on the report seeds as one set (each
/// distinct cell, plant key and identification once), and the factor-2 sweep's runs that
/// are not the baseline cell's. `run_study` makes exactly these runs (tested).
pub fn run_count_for(design: &StudyDesign, h: f64, gain: f64) -> u64 {
    let report = design.report_seeds.len();
    let gain_sweep = |c: &Cell| design.in_gain_sweep(c);
    let ideal = Cell { sample_period: h, gain, ..design.ideal };
    let mut cells: Vec<Cell> = design.one_factor_cells().into_iter().map(|(_, c)| c).collect();
    if design.factorial {
        cells.extend(design.factorial_cells(&ideal).into_iter().map(|(_, c)| c));
    }
    1 + count_cells(&design.selection_cells(), design.selection_seeds.len(), &|_| false)
        + count_cells(&cells, report, &gain_sweep)
        + factor2::run_count(design)
}

/// Number of runs of the whole study (for the progress bar and the cost note): the largest
/// [`run_count_for`] over the `h` and gain levels the selection may choose.
pub fn run_count(design: &StudyDesign) -> u64 {
    let hs = design.sample_periods.iter().chain([&design.ideal.sample_period]);
    hs.flat_map(|&h| {
        design
            .gains
            .iter()
            .chain([&design.baseline.gain])
            .map(move |&g| run_count_for(design, h, g))
    })
    .max()
    .unwrap_or(0)
}

/// Runs the study: the lab's integral rate from the baseline identification; the `h` and
/// gain sweeps on the selection seeds and the choice of the ideal `h` and gain; then on the
/// report seeds the one-factor sweeps, the factorial and the feedback-factor sweep. `tick`
/// is called after every run.
///
/// # Errors
/// An invalid design, or a scenario error (not a divergence: diverged runs are results).
pub fn run_study(
    design: &StudyDesign,
    parallel: bool,
    tick: &(dyn Fn() + Sync),
) -> Result<StudyResults> {
    design.check()?;
    let baseline_id = identify(&cell_spec(&design.baseline, Method::Observer, 0, design.horizon)?)?;
    tick();
    let lab_sigma0 = baseline_id.map_or(dahl_equivalent()?.0, |m| m.0);
    let lab_rate = crate::registry::LAB_OBSERVER_GAIN * lab_sigma0;
    let cache = StudyCache::new();
    let mut results = assemble(design, lab_sigma0, &mut |cells, seeds, in_gain| {
        run_cells(design, cells, seeds, in_gain, lab_rate, parallel, tick, &cache)
    })?;
    results.factor2 = factor2::run(design, parallel, tick, &cache)?;
    Ok(results)
}

/// Where [`assemble`] gets the results of `cells` on `seeds` (`in_gain_sweep` marks the
/// cells also run in velocity mode).
pub(crate) type CellSource<'a> =
    dyn FnMut(&[Cell], &[u64], &dyn Fn(&Cell) -> bool) -> Result<Vec<CellResult>> + 'a;

/// The study's steps on cell results from `cells(cells, seeds, in_gain_sweep)` — run here
/// ([`run_study`]) or read from a merged sweep ([`cells::results_from_cells`]): the choices
/// on the selection seeds (position mode), the one-factor cells and the factorial on the
/// report seeds. The factor-2 part is left empty.
///
/// # Errors
/// Those of `cells`.
pub(crate) fn assemble(
    design: &StudyDesign,
    lab_sigma0: f64,
    cells: &mut CellSource<'_>,
) -> Result<StudyResults> {
    let sel = cells(&design.selection_cells(), &design.selection_seeds, &|_| false)?;
    let b = design.baseline;
    let gains: Vec<CellResult> =
        sel.iter().filter(|r| design.in_gain_sweep(&r.cell)).cloned().collect();
    let hs: Vec<CellResult> = sel
        .iter()
        .filter(|r| Cell { sample_period: b.sample_period, ..r.cell }.same(&b))
        .cloned()
        .collect();
    let best_gain = Selection::choose(&gains, b.gain);
    let best_sample_period = Selection::choose_sample_period(&hs, design.ideal.sample_period);
    let tagged = design.one_factor_cells();
    let ideal = Cell { gain: best_gain, sample_period: best_sample_period, ..design.ideal };
    let fc = if design.factorial { design.factorial_cells(&ideal) } else { Vec::new() };
    // One set on the report seeds: a factorial cell that is a one-factor cell (the baseline;
    // with the lab's gain chosen, every cell two factors from it with one of them the gain),
    // and the plant keys and identifications they share, are run once.
    let all: Vec<Cell> = tagged.iter().map(|(_, c)| *c).chain(fc.iter().map(|(_, c)| *c)).collect();
    let mut results = cells(&all, &design.report_seeds, &|c| design.in_gain_sweep(c))?;
    let mut factorial_results = results.split_off(tagged.len().min(results.len()));
    // The factorial is analysed in position mode only.
    for r in &mut factorial_results {
        r.velocity.clear();
        r.velocity_gap = None;
    }
    let one_factor: Vec<(Option<Factor>, CellResult)> =
        tagged.iter().map(|(f, _)| *f).zip(results).collect();
    let factorial: Vec<(u32, CellResult)> =
        fc.iter().map(|(m, _)| *m).zip(factorial_results).collect();
    Ok(StudyResults {
        design: design.clone(),
        lab_sigma0,
        lab_integral_rate: crate::registry::LAB_OBSERVER_GAIN * lab_sigma0,
        selection: Selection { cells: sel, best_gain, best_sample_period },
        one_factor,
        ideal,
        factorial,
        factor2: factor2::Factor2Results::default(),
    })
}
