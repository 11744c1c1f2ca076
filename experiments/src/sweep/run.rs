//! Running a shard of a sweep: resumable, checkpointed, parallel inside the shard, with
//! progress and an estimate of the time left on stderr.

use std::fmt;
#[cfg(feature = "cli")]
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

#[cfg(feature = "parallel")]
use rayon::prelude::*;

use super::output::{self, Manifest, Rows};
use super::{Cell, Sweep, SweepError};
use crate::error::{ExperimentError, Result};

/// Shard `K/N`: the cells `K, K + N, K + 2N, …` (1-based).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// `K`, 1-based.
    pub index: usize,
    /// `N`.
    pub count: usize,
}

impl Shard {
    /// The whole sweep, `1/1`.
    pub const ALL: Shard = Shard { index: 1, count: 1 };

    /// Whether cell `cell` (1-based) belongs to this shard.
    pub fn contains(self, cell: usize) -> bool {
        cell >= 1 && (cell - 1) % self.count == self.index - 1
    }

    /// Number of this shard's cells in a sweep of `total` cells.
    pub fn cell_count(self, total: usize) -> usize {
        if total < self.index { 0 } else { (total - self.index) / self.count + 1 }
    }

    /// This shard's cell indices in a sweep of `total` cells.
    pub fn cells(self, total: usize) -> impl Iterator<Item = usize> {
        (self.index..=total).step_by(self.count)
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Shard {
    type Err = SweepError;

    fn from_str(s: &str) -> core::result::Result<Self, SweepError> {
        let bad = |reason| SweepError::Shard { shard: s.to_owned(), reason };
        let (k, n) = s.split_once('/').ok_or_else(|| bad("expected K/N, e.g. 2/8"))?;
        let k: usize = k.trim().parse().map_err(|_| bad("K is not a positive integer"))?;
        let n: usize = n.trim().parse().map_err(|_| bad("N is not a positive integer"))?;
        if n == 0 || k == 0 || k > n {
            return Err(bad("need 1 ≤ K ≤ N (K is 1-based)"));
        }
        Ok(Self { index: k, count: n })
    }
}

/// Most worker threads of a shard run.
pub const MAX_THREADS: usize = 1024;

/// How to run a shard.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOptions {
    /// Which cells.
    pub shard: Shard,
    /// The output folder (`cells.csv`, `manifest.json`).
    pub out: PathBuf,
    /// Stop after running this many cells (the rest is left for a rerun to resume).
    pub max_cells: Option<usize>,
    /// Worker threads, 1 to [`MAX_THREADS`] (default: rayon's, i.e. the available cores; one
    /// without the `parallel` feature).
    pub threads: Option<usize>,
    /// Write `cells.csv` and the manifest at least this often while running.
    pub checkpoint_every: Duration,
    /// Show progress on stderr.
    pub progress: bool,
}

impl RunOptions {
    /// Shard `shard` into `out`, all cells, default threads, checkpoint every 2 s, no progress.
    pub fn new(shard: Shard, out: impl Into<PathBuf>) -> Self {
        Self {
            shard,
            out: out.into(),
            max_cells: None,
            threads: None,
            checkpoint_every: Duration::from_secs(2),
            progress: false,
        }
    }
}

/// What a shard run did.
#[derive(Debug, Clone, PartialEq)]
pub struct RunReport {
    /// Cells of the shard.
    pub shard_cells: usize,
    /// Cells found done in the output folder (skipped).
    pub skipped: usize,
    /// Cells run now.
    pub ran: usize,
    /// Cells run now whose run failed (rows with status `failed`).
    pub failed: usize,
    /// Whether every cell of the shard is done.
    pub complete: bool,
    /// Wall time (s).
    pub elapsed_s: f64,
}

/// The rendered value of an output of a summary.
fn output_field(summary: &serde_json::Value, name: &str) -> Option<String> {
    let v = match name.strip_prefix("identified.") {
        Some(p) => summary.get("identified")?.get(p)?,
        None => summary.get(name)?,
    };
    Some(match v {
        serde_json::Value::Null => String::new(),
        serde_json::Value::Bool(b) => b.to_string(),
        serde_json::Value::Number(n) => n
            .as_u64()
            .map(|u| u.to_string())
            .or_else(|| n.as_i64().map(|i| i.to_string()))
            .or_else(|| n.as_f64().map(|x| x.to_string()))
            .unwrap_or_default(),
        serde_json::Value::String(s) => s.clone(),
        other => other.to_string(),
    })
}

/// Runs one cell and renders its CSV row. A run that errs (not a divergence, which is a
/// result) is rendered as a row with status `failed` and the error as its `reason`
/// ([`crate::result::ScenarioSummary::failed`]).
///
/// # Errors
/// [`SweepError::Cell`] if the cell's scenario is invalid, [`SweepError::CellFailed`] if its
/// summary cannot be rendered.
pub fn run_cell(sweep: &Sweep, cell: &Cell) -> Result<Vec<String>> {
    let failed = |e: ExperimentError| -> ExperimentError {
        SweepError::CellFailed { index: cell.index, id: cell.id.clone(), source: Box::new(e) }
            .into()
    };
    let spec = sweep.cell_spec(cell)?;
    let summary = match crate::scenario::run(&spec) {
        Ok(result) => result.summary,
        Err(e) => crate::result::ScenarioSummary::failed(&spec, &e),
    };
    let summary = serde_json::to_value(&summary).map_err(|e| {
        failed(ExperimentError::Serialise { what: "scenario summary", reason: e.to_string() })
    })?;
    let mut row = sweep.key_fields(cell);
    for name in &sweep.result_columns() {
        // An identified parameter the method does not have, and a missing reason, are empty;
        // a summary field that does not exist is an error (the output list is checked when
        // the file is read).
        match output_field(&summary, name) {
            Some(s) => row.push(s),
            None if name.starts_with("identified.") || name == "reason" => {
                row.push(String::new());
            }
            None => {
                return Err(failed(ExperimentError::Serialise {
                    what: "sweep output",
                    reason: format!("the scenario summary has no field `{name}`"),
                }));
            }
        }
    }
    Ok(row)
}

/// Whether a rendered row of `sweep` is of a failed cell.
fn is_failed(sweep: &Sweep, row: &[String]) -> bool {
    let status = sweep.columns().iter().position(|c| c == "status");
    status.and_then(|i| row.get(i)).is_some_and(|s| s == "failed")
}

/// Progress on stderr: a bar on a terminal (with the `cli` feature), else a line every few
/// seconds.
struct Progress {
    label: String,
    #[cfg(feature = "cli")]
    bar: Option<indicatif::ProgressBar>,
    total: usize,
    start_done: usize,
    done: AtomicUsize,
    start: Instant,
    last_line: Mutex<Instant>,
    enabled: bool,
}

impl Progress {
    fn new(label: String, total: usize, done: usize, enabled: bool) -> Self {
        #[cfg(feature = "cli")]
        let bar = (enabled && std::io::stderr().is_terminal()).then(|| {
            let bar = indicatif::ProgressBar::with_draw_target(
                Some(total as u64),
                indicatif::ProgressDrawTarget::stderr(),
            );
            if let Ok(style) = indicatif::ProgressStyle::with_template(
                "{prefix} [{bar:30}] {pos}/{len} cells, {elapsed} elapsed, ETA {eta}",
            ) {
                bar.set_style(style);
            }
            bar.set_prefix(label.clone());
            bar.set_position(done as u64);
            bar.reset_eta();
            bar
        });
        let now = Instant::now();
        Self {
            label,
            #[cfg(feature = "cli")]
            bar,
            total,
            start_done: done,
            done: AtomicUsize::new(done),
            start: now,
            last_line: Mutex::new(now),
            enabled,
        }
    }

    fn line(&self, done: usize) -> String {
        let elapsed = self.start.elapsed().as_secs_f64();
        let ran = done.saturating_sub(self.start_done);
        let eta = if ran == 0 {
            "?".to_owned()
        } else {
            format!("{:.1} s", elapsed / ran as f64 * self.total.saturating_sub(done) as f64)
        };
        format!("{}: {done}/{} cells, {elapsed:.1} s elapsed, ETA {eta}", self.label, self.total)
    }

    fn tick(&self) {
        let done = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        if !self.enabled {
            return;
        }
        #[cfg(feature = "cli")]
        if let Some(bar) = &self.bar {
            bar.inc(1);
            return;
        }
        let Ok(mut last) = self.last_line.lock() else { return };
        if last.elapsed() >= Duration::from_secs(5) && done < self.total {
            *last = Instant::now();
            stderr_line(format_args!("{}", self.line(done)));
        }
    }

    fn finish(&self, message: &str) {
        #[cfg(feature = "cli")]
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
        if self.enabled {
            stderr_line(format_args!(
                "{}: {message}",
                self.line(self.done.load(Ordering::Relaxed))
            ));
        }
    }
}

/// Checks an existing output folder against this sweep and shard; returns the rows done.
fn existing_rows(sweep: &Sweep, shard: Shard, dir: &Path) -> Result<Rows> {
    let bad = |reason: String| -> ExperimentError {
        SweepError::Output { dir: dir.to_path_buf(), reason }.into()
    };
    let columns = sweep.columns();
    let Some(m) = output::read_manifest(dir)? else {
        if dir.join(output::CELLS_CSV).exists() {
            return Err(bad(format!(
                "{} without {}: not written by `furuta sweep run`; remove it or choose another \
                 --out",
                output::CELLS_CSV,
                output::MANIFEST_JSON
            )));
        }
        return Ok(Rows::new());
    };
    if m.sweep_hash != sweep.hash() {
        return Err(bad(format!(
            "holds results of another sweep file (`{}`, {}), not of `{}` ({}): the sweep file \
             changed since; use a new --out folder",
            m.sweep_file,
            m.sweep_hash,
            sweep.file_name(),
            sweep.hash()
        )));
    }
    if m.shard != shard.to_string() {
        return Err(bad(format!("holds shard {}, not shard {shard}", m.shard)));
    }
    let version = env!("CARGO_PKG_VERSION");
    if m.tool_version != version {
        return Err(bad(format!(
            "was written by furuta {}, this is {version}: results may differ; use a new --out",
            m.tool_version
        )));
    }
    if m.columns != columns || m.total_cells != sweep.len() {
        return Err(bad("the manifest's columns or cell count differ from the sweep's".to_owned()));
    }
    let rows = output::read_cells(dir, &columns)?.unwrap_or_default();
    for (&index, row) in &rows {
        let expected = sweep.cell(index).filter(|_| shard.contains(index)).map(|c| {
            let key = sweep.key_fields(&c);
            (key.len(), key)
        });
        let ok = expected.is_some_and(|(n, key)| {
            row.len() == columns.len() && row.get(..n).is_some_and(|r| r == key.as_slice())
        });
        if !ok {
            return Err(bad(format!(
                "{} row of cell {index} does not match the sweep's plan",
                output::CELLS_CSV
            )));
        }
    }
    Ok(rows)
}

/// Runs shard `options.shard` of `sweep` into `options.out`, skipping the cells already
/// there (resume). The folder is checked first ([`crate::outdir::check_out`]), then every
/// cell of the sweep is validated, then the folder is locked for the whole run
/// ([`crate::outdir::OwnedDir`]: a second shard into the same folder is refused while this
/// one runs). `cells.csv` and the manifest are written at the start, every
/// `checkpoint_every` while running and at the end.
///
/// # Errors
/// An output folder that is not ours or is locked, an invalid cell (before anything runs),
/// a folder of another sweep or shard, a thread count outside 1 ..= [`MAX_THREADS`], I/O,
/// or a cell whose run failed (after checkpointing the cells that finished).
pub fn run_shard(sweep: &Sweep, options: &RunOptions) -> Result<RunReport> {
    let start = Instant::now();
    let shard = options.shard;
    if let Some(t) = options.threads.filter(|&t| t == 0 || t > MAX_THREADS) {
        return Err(ExperimentError::InvalidParameter {
            name: "threads",
            value: t as f64,
            reason: "must be 1 to 1024",
        });
    }
    crate::outdir::check_out(&options.out)?;
    sweep.validate()?;
    let owned = crate::outdir::OwnedDir::open(&options.out)?;
    let dir = owned.path();
    let mut rows = existing_rows(sweep, shard, dir)?;
    let skipped = rows.len();
    let shard_cells = shard.cell_count(sweep.len());
    let manifest = |rows: &Rows| Manifest::new(sweep, shard, rows);
    output::write_outputs(dir, &manifest(&rows), &rows)?;
    let pending: Vec<Cell> = shard
        .cells(sweep.len())
        .filter(|i| !rows.contains_key(i))
        .take(options.max_cells.unwrap_or(usize::MAX))
        .filter_map(|i| sweep.cell(i))
        .collect();
    let label = format!("sweep {} shard {shard}", sweep.name);
    let progress = Progress::new(label, shard_cells, skipped, options.progress);
    let one = |c: &Cell| {
        let r = run_cell(sweep, c);
        progress.tick();
        r
    };
    #[cfg(feature = "parallel")]
    let pool = {
        let mut builder = rayon::ThreadPoolBuilder::new();
        if let Some(t) = options.threads {
            builder = builder.num_threads(t);
        }
        builder.build().map_err(|_| ExperimentError::InvalidParameter {
            name: "threads",
            value: options.threads.unwrap_or(0) as f64,
            reason: "cannot start a thread pool of this size",
        })?
    };
    #[cfg(feature = "parallel")]
    let batch = pool.current_num_threads().max(1) * 4;
    #[cfg(not(feature = "parallel"))]
    let batch = 4;
    let mut last_checkpoint = Instant::now();
    let mut failure = None;
    let mut failed = 0;
    for chunk in pending.chunks(batch) {
        #[cfg(feature = "parallel")]
        let results: Vec<Result<Vec<String>>> =
            pool.install(|| chunk.par_iter().map(one).collect());
        #[cfg(not(feature = "parallel"))]
        let results: Vec<Result<Vec<String>>> = chunk.iter().map(one).collect();
        for (cell, r) in chunk.iter().zip(results) {
            match r {
                Ok(row) => {
                    failed += usize::from(is_failed(sweep, &row));
                    rows.insert(cell.index, row);
                }
                Err(e) => {
                    failure.get_or_insert(e);
                }
            }
        }
        if failure.is_some() {
            break;
        }
        if last_checkpoint.elapsed() >= options.checkpoint_every {
            output::write_outputs(dir, &manifest(&rows), &rows)?;
            last_checkpoint = Instant::now();
        }
    }
    output::write_outputs(dir, &manifest(&rows), &rows)?;
    if let Some(e) = failure {
        progress.finish("stopped by a failed cell");
        return Err(e);
    }
    let complete = rows.len() == shard_cells;
    progress.finish(if complete {
        "done"
    } else {
        "stopped by --max-cells; rerun the same command to resume"
    });
    Ok(RunReport {
        shard_cells,
        skipped,
        ran: pending.len(),
        failed,
        complete,
        elapsed_s: start.elapsed().as_secs_f64(),
    })
}

/// A line on stderr; a closed or broken stderr is ignored (`eprintln!` would panic).
fn stderr_line(text: std::fmt::Arguments<'_>) {
    use std::io::Write as _;
    let _ = writeln!(std::io::stderr(), "{text}");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_cells() {
        for n in 1..6 {
            let mut seen = [0; 17];
            for k in 1..=n {
                let s = Shard { index: k, count: n };
                let cells: Vec<usize> = s.cells(17).collect();
                assert_eq!(cells.len(), s.cell_count(17));
                for c in cells {
                    assert!(s.contains(c));
                    seen[c - 1] += 1;
                }
            }
            assert!(seen.iter().all(|&x| x == 1));
        }
        assert_eq!(Shard { index: 5, count: 8 }.cell_count(3), 0);
        assert_eq!("2/3".parse::<Shard>().unwrap(), Shard { index: 2, count: 3 });
        for bad in ["0/3", "4/3", "1/0", "3", "a/b", "1/-2"] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
    }
}
