//! The study's analysis from a sweep's cells (issue 17): instead of running its designs in
//! code, the study reads the `J` of every run it needs, and the identified `σ̂0` of the
//! baseline, from the cells of its sweep ([`super::sweep`]): a merged `cells.csv`
//! ([`CellTable::read`]) or the same cells run in code ([`CellTable::run`]); the two give the
//! same results (tested). [`results_from_cells`] then builds the study's tables exactly as
//! [`super::run_study`] does from its own runs: the gain chosen on the selection seeds, the
//! one-factor sweeps, the factorial with the chosen gain, on the report seeds.
//!
//! The sweep holds the design's sweepable part ([`StudyDesign::sweepable`]: the lab's `h`,
//! encoder resolution and torques), so the results are those of that design; its cells are
//! the study's own runs. The actuator-gain × feedback-factor sweep is a separate sweep file
//! (`observer-study-factor2.toml`) and is left empty here.

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

use super::sweep::{self as study_sweep, Job};
use super::{Cell, CellResult, CellStats, Method, Mode, Outcome, StudyDesign, StudyResults};
use crate::error::{ExperimentError, Result};
use crate::sweep::{Sweep, SweepError, output::Rows};

/// Where a cell table came from, for messages.
const IN_CODE: &str = "<cells run in code>";

/// The sweep's cells by their key (the factor labels and the seed), with the columns the
/// analysis reads.
#[derive(Debug, Clone, PartialEq)]
pub struct CellTable {
    source: PathBuf,
    rows: HashMap<Vec<String>, Vec<String>>,
    /// Number of key fields after the cell index.
    key_len: usize,
    status: usize,
    j: usize,
    sigma0: usize,
    reason: usize,
}

fn bad(source: &Path, reason: String) -> ExperimentError {
    SweepError::Output { dir: source.to_path_buf(), reason }.into()
}

impl CellTable {
    /// The table of `rows` of `sweep` (from `source`, for messages).
    ///
    /// # Errors
    /// [`SweepError::Output`] if the sweep does not collect `status`, `J` and
    /// `identified.sigma0`.
    pub fn from_rows(sweep: &Sweep, rows: &Rows, source: &Path) -> Result<Self> {
        let columns = sweep.columns();
        let at = |name: &str| {
            columns.iter().position(|c| c == name).ok_or_else(|| {
                bad(source, format!("the sweep does not collect `{name}`, which the study needs"))
            })
        };
        let key_len = sweep.factors.len() + 1;
        let (status, j, sigma0) = (at("status")?, at("J")?, at("identified.sigma0")?);
        let reason = at("reason")?;
        let rows =
            rows.values().filter_map(|r| Some((r.get(1..=key_len)?.to_vec(), r.clone()))).collect();
        Ok(Self { source: source.to_path_buf(), rows, key_len, status, j, sigma0, reason })
    }

    /// The merged (or unsharded) output folder `dir` of `sweep`: its manifest must be of this
    /// sweep file (same hash) and complete.
    ///
    /// # Errors
    /// I/O, or [`SweepError::Output`] for a folder of another sweep, an incomplete one, or
    /// one without `cells.csv`.
    pub fn read(sweep: &Sweep, dir: &Path) -> Result<Self> {
        let m = crate::sweep::read_manifest(dir)?
            .ok_or_else(|| bad(dir, "no manifest.json: not a sweep output folder".to_owned()))?;
        if m.sweep_hash != sweep.hash() {
            return Err(bad(
                dir,
                format!(
                    "holds cells of sweep `{}` ({}), not of `{}` ({})",
                    m.sweep_file,
                    m.sweep_hash,
                    sweep.file_name(),
                    sweep.hash()
                ),
            ));
        }
        let rows = crate::sweep::read_cells(dir, &sweep.columns())?
            .ok_or_else(|| bad(dir, "no cells.csv".to_owned()))?;
        if rows.len() != sweep.len() {
            return Err(bad(
                dir,
                format!("{} of {} cells done: merge every shard first", rows.len(), sweep.len()),
            ));
        }
        Self::from_rows(sweep, &rows, dir)
    }

    /// Runs every cell of `sweep` in code (as `furuta sweep run` would, in parallel when
    /// `parallel`) and tables them.
    ///
    /// # Errors
    /// As [`crate::sweep::run::run_cell`].
    pub fn run(sweep: &Sweep, parallel: bool) -> Result<Self> {
        let cells: Vec<crate::sweep::Cell> = sweep.cells().collect();
        let rendered = crate::runs::map_ordered(&cells, parallel, |c| {
            crate::sweep::run::run_cell(sweep, c).map(|r| (c.index, r))
        })?;
        Self::from_rows(sweep, &rendered.into_iter().collect(), Path::new(IN_CODE))
    }

    fn row(&self, job: &Job) -> Result<&Vec<String>> {
        let key = job.key();
        if key.len() != self.key_len {
            return Err(bad(&self.source, "the sweep's factors are not the study's".to_owned()));
        }
        let row = self.rows.get(&key).ok_or_else(|| {
            bad(&self.source, format!("no cell for the study's run {}", key.join(", ")))
        })?;
        match row.get(self.status).map(String::as_str) {
            Some("failed") => Err(bad(
                &self.source,
                format!("the study's run {} failed: see its reason column", key.join(", ")),
            )),
            _ => Ok(row),
        }
    }

    fn number(&self, job: &Job, column: usize) -> Result<Option<f64>> {
        let row = self.row(job)?;
        match row.get(column).map(String::as_str) {
            None | Some("") => Ok(None),
            Some(text) => text.parse().map(Some).map_err(|_| {
                bad(&self.source, format!("`{text}` is not a number ({})", job.key().join(", ")))
            }),
        }
    }

    /// `J` of a run (`None`: diverged).
    ///
    /// # Errors
    /// [`SweepError::Output`]: no such cell, a failed cell or a bad number.
    pub fn j(&self, job: &Job) -> Result<Option<f64>> {
        self.number(job, self.j)
    }

    /// Whether a run did not happen because its identification gave non-physical estimates
    /// (its divergence reason says so, as [`super::wiring::identification_failed`] reads it).
    ///
    /// # Errors
    /// As [`CellTable::j`].
    pub fn identification_failed(&self, job: &Job) -> Result<bool> {
        let row = self.row(job)?;
        Ok(row.get(self.reason).is_some_and(|r| r.contains("identified parameters not usable")))
    }

    /// The identified `σ̂0` of a run (`None`: none identified).
    ///
    /// # Errors
    /// As [`CellTable::j`].
    pub fn sigma0(&self, job: &Job) -> Result<Option<f64>> {
        self.number(job, self.sigma0)
    }
}

/// Per-method statistics of `cell` in `mode` on `seeds`, from the table.
fn method_stats(
    table: &CellTable,
    cell: &Cell,
    mode: Mode,
    seeds: &[u64],
) -> Result<BTreeMap<Method, CellStats>> {
    let runs = |method| -> Result<Vec<Option<f64>>> {
        seeds.iter().map(|&seed| table.j(&Job { cell: *cell, method, mode, seed })).collect()
    };
    let none = runs(Method::None)?;
    let observer: Vec<Outcome> = seeds
        .iter()
        .map(|&seed| {
            let job = Job { cell: *cell, method: Method::Observer, mode, seed };
            Ok(if table.identification_failed(&job)? {
                Outcome { j: None, identification_failed: true }
            } else {
                Outcome::run(table.j(&job)?)
            })
        })
        .collect::<Result<_>>()?;
    let mut m = BTreeMap::new();
    m.insert(Method::Observer, CellStats::from_outcomes(seeds.to_vec(), &observer, &none));
    let ffb = runs(Method::FrictionFeedback)?;
    m.insert(Method::FrictionFeedback, CellStats::from_runs(seeds.to_vec(), ffb, &none));
    m.insert(Method::None, CellStats::from_runs(seeds.to_vec(), none, &[]));
    Ok(m)
}

/// The results of `cells` on `seeds` (velocity mode too for the cells `velocity` selects),
/// as [`super::run_study`]'s `run_cells` forms them.
fn cell_results(
    table: &CellTable,
    cells: &[Cell],
    seeds: &[u64],
    velocity: &dyn Fn(&Cell) -> bool,
) -> Result<Vec<CellResult>> {
    cells
        .iter()
        .map(|c| {
            let pos = method_stats(table, c, Mode::Position, seeds)?;
            let vel = if velocity(c) {
                method_stats(table, c, Mode::Velocity, seeds)?
            } else {
                BTreeMap::new()
            };
            Ok(CellResult::new(*c, pos, vel))
        })
        .collect()
}

/// The study's results of `design`'s sweepable part ([`StudyDesign::sweepable`]) from the
/// cells of its sweep (module docs): the same steps and tables as [`super::run_study`] of that
/// design, every run's `J` read from `table`.
///
/// # Errors
/// An invalid design, or a run of the study that is not a cell of the table (another
/// design's sweep), a failed one, or a bad number.
pub fn results_from_cells(design: &StudyDesign, table: &CellTable) -> Result<StudyResults> {
    let design = &design.sweepable();
    design.check()?;
    let baseline =
        Job { cell: design.baseline, method: Method::Observer, mode: Mode::Position, seed: 0 };
    let lab_sigma0 = match table.sigma0(&baseline)? {
        Some(s) => s,
        None => super::dahl_equivalent()?.0,
    };
    super::assemble(design, lab_sigma0, &mut |cells, seeds, in_gain| {
        cell_results(table, cells, seeds, in_gain)
    })
}

/// Checks that `sweep` is the sweep of `design` ([`study_sweep::observer_sweep_toml`]: same
/// hash), so that its cells are the design's runs.
///
/// # Errors
/// [`SweepError::Output`] naming the regeneration command if it is not; errors of the
/// generation.
pub fn check_sweep(design: &StudyDesign, sweep: &Sweep) -> Result<()> {
    let design = &design.sweepable();
    let text = study_sweep::observer_sweep_toml(design)?;
    let expected = Sweep::parse(&text, &sweep.file)?;
    if expected.hash() != sweep.hash() {
        return Err(bad(
            &sweep.file,
            format!(
                "is not the sweep of the study's design ({} expected, {} found): regenerate it \
                 (cargo xtask write-observer-sweep) and rerun it",
                expected.hash(),
                sweep.hash()
            ),
        ));
    }
    Ok(())
}
