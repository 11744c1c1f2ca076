//! Trace recorders: the sampled time series of a run (columns [`TRACE_COLUMNS`]), kept in
//! memory or streamed to a CSV file with a thinned copy in memory for figures, so that a
//! long run's memory does not grow with its horizon.

use std::fmt::Write as _;
use std::fs;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use crate::error::{ExperimentError, Result};
use crate::output::TimeSeries;
use crate::progress::SampleCounter;
use crate::sim::{Recorder, SampleRecord};

/// Column names of a trace, in order.
pub const TRACE_COLUMNS: [&str; 13] = [
    "t",
    "theta",
    "theta_dot",
    "phi",
    "phi_dot",
    "reference",
    "v",
    "u",
    "friction",
    "friction_estimate",
    "observer_estimate",
    "friction_state",
    "observer_state",
];

impl SampleRecord {
    /// The record as one row of [`TRACE_COLUMNS`].
    pub fn row(&self) -> [f64; 13] {
        let x = &self.state;
        [
            self.t,
            x.theta,
            x.theta_dot,
            x.phi,
            x.phi_dot,
            self.reference,
            self.v,
            self.u,
            self.friction,
            self.friction_estimate,
            self.observer_estimate,
            x.friction_state,
            self.observer_state,
        ]
    }
}

/// Most rows a trace keeps in memory (about 100 MB): longer runs must stream
/// ([`TraceRecorder::streaming`]).
pub const MAX_MEMORY_ROWS: usize = 1_000_000;

/// Rows of the thinned copy a streaming recorder keeps for figures (at least this many
/// samples of the run are kept evenly spaced, at most twice as many).
pub const FIGURE_ROWS: usize = 4096;

struct CsvFile {
    cell: String,
    tmp: PathBuf,
    path: PathBuf,
    writer: csv::Writer<BufWriter<fs::File>>,
}

/// Keeps every `every`-th sample as a row of [`TRACE_COLUMNS`]: all of them in memory, or
/// streamed to a CSV file and thinned in memory.
pub struct TraceRecorder {
    every: usize,
    series: TimeSeries,
    /// Of the recorded rows, every `stride`-th is kept in `series` (streaming only).
    stride: usize,
    recorded: usize,
    max_rows: usize,
    file: Option<CsvFile>,
    /// Where the loop's progress goes, and how much of this run it has been told.
    samples: Option<(SampleCounter, usize)>,
}

impl std::fmt::Debug for TraceRecorder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TraceRecorder")
            .field("every", &self.every)
            .field("rows", &self.series.len())
            .field("stride", &self.stride)
            .field("recorded", &self.recorded)
            .field("file", &self.file.as_ref().map(|c| &c.path))
            .field("samples", &self.samples.as_ref().map(|(_, n)| n))
            .finish_non_exhaustive()
    }
}

fn check_every(every: usize) -> Result<()> {
    if every == 0 {
        return Err(ExperimentError::InvalidParameter {
            name: "record_every",
            value: 0.0,
            reason: "must be at least 1",
        });
    }
    Ok(())
}

impl TraceRecorder {
    /// Records samples `0, every, 2·every, …` in memory, `rows` of them expected.
    ///
    /// # Errors
    /// [`ExperimentError::InvalidParameter`] for `every = 0` or more than
    /// [`MAX_MEMORY_ROWS`] rows (checked before anything is allocated).
    pub fn new(every: usize, rows: usize) -> Result<Self> {
        check_every(every)?;
        if rows > MAX_MEMORY_ROWS {
            return Err(ExperimentError::InvalidParameter {
                name: "horizon",
                value: rows as f64,
                reason: "the trace would hold more than 1e6 rows in memory: stream it to a file (furuta run streams)",
            });
        }
        Ok(Self {
            every,
            series: TimeSeries::new(&TRACE_COLUMNS, rows),
            stride: 1,
            recorded: 0,
            max_rows: usize::MAX,
            file: None,
            samples: None,
        })
    }

    /// Streams samples `0, every, 2·every, …` as CSV to `path` (through a temporary file in
    /// its folder, renamed by [`TraceRecorder::finish`]) and keeps at most `2 ·`
    /// [`FIGURE_ROWS`] evenly spaced rows in memory. The file's bytes equal
    /// [`TimeSeries::to_csv`] of the full trace.
    ///
    /// # Errors
    /// `every = 0`, or the file cannot be created.
    pub fn streaming(every: usize, path: &Path) -> Result<Self> {
        check_every(every)?;
        let name = path
            .file_name()
            .map_or_else(|| "trace.csv".into(), |n| n.to_string_lossy().into_owned());
        let dir = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        // Created exclusively (never through a planted link); kept until `finish` renames it.
        let (file, tmp) = crate::output::temp_in(dir, &name)?
            .keep()
            .map_err(|e| ExperimentError::Io { path: path.to_path_buf(), source: e.error })?;
        let mut writer = csv::Writer::from_writer(BufWriter::new(file));
        writer.write_record(TRACE_COLUMNS).map_err(|e| serialise(&e))?;
        Ok(Self {
            every,
            series: TimeSeries::new(&TRACE_COLUMNS, FIGURE_ROWS + 1),
            stride: 1,
            recorded: 0,
            max_rows: 2 * FIGURE_ROWS,
            file: Some(CsvFile {
                cell: String::with_capacity(32),
                tmp,
                path: path.to_path_buf(),
                writer,
            }),
            samples: None,
        })
    }

    /// Adds the run's samples to `counter` as the loop reports them
    /// ([`Recorder::progress`]); nothing recorded changes.
    #[must_use]
    pub fn counting(self, counter: SampleCounter) -> Self {
        Self { samples: Some((counter, 0)), ..self }
    }

    /// The series in memory (the whole trace, or the thinned copy of a streamed one), and the
    /// CSV file of a streamed trace, complete.
    ///
    /// # Errors
    /// Flushing or renaming the file failed.
    pub fn finish(self) -> Result<(TimeSeries, Option<PathBuf>)> {
        let Some(CsvFile { tmp, path, writer, .. }) = self.file else {
            return Ok((self.series, None));
        };
        let done = (|| {
            let buf = writer.into_inner().map_err(|e| serialise(&e.into_error().into()))?;
            let file = buf
                .into_inner()
                .map_err(|e| ExperimentError::Io { path: tmp.clone(), source: e.into_error() })?;
            file.sync_all().map_err(|source| ExperimentError::Io { path: tmp.clone(), source })?;
            fs::rename(&tmp, &path)
                .map_err(|source| ExperimentError::Io { path: path.clone(), source })
        })();
        if done.is_err() {
            let _ = fs::remove_file(&tmp);
        }
        done.map(|()| (self.series, Some(path)))
    }

    /// The recorded series (in memory; thinned if streaming).
    pub fn into_series(self) -> TimeSeries {
        self.series
    }
}

fn serialise(e: &csv::Error) -> ExperimentError {
    ExperimentError::Serialise { what: "CSV", reason: e.to_string() }
}

impl Recorder for TraceRecorder {
    fn wants(&self, k: usize) -> bool {
        k % self.every == 0
    }
    fn record(&mut self, _k: usize, sample: &SampleRecord) -> Result<()> {
        let row = sample.row();
        if let Some(f) = &mut self.file {
            // One reused buffer per cell (no allocation per value); the same text as
            // `TimeSeries::to_csv`, Rust's shortest round-trip `Display` of an f64.
            for x in row {
                f.cell.clear();
                let _ = write!(f.cell, "{x}");
                f.writer.write_field(f.cell.as_bytes()).map_err(|e| serialise(&e))?;
            }
            f.writer.write_record(None::<&[u8]>).map_err(|e| serialise(&e))?;
        }
        if self.recorded % self.stride == 0 {
            self.series.push(&row)?;
            if self.series.len() > self.max_rows {
                self.series.keep_every_other();
                self.stride *= 2;
            }
        }
        self.recorded += 1;
        Ok(())
    }
    fn progress(&mut self, done: usize) {
        if let Some((counter, told)) = &mut self.samples {
            if done > *told {
                counter.add((done - *told) as u64);
                *told = done;
            }
        }
    }
}
