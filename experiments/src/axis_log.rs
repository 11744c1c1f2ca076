//! The log of a single-axis run as a user's rig would write it (issue 27): one row per
//! sample, `t,u,x,v` — time, the command `u_k`, and the MEASURED position and velocity
//! (the sensors' readings `y_k`, with their quantisation, noise and delay). `furuta run`
//! writes it as `ID-log.csv` beside the trace of an axis scenario, in the column names
//! `furuta identify` takes by default.
//!
//! ```
//! use experiments::axis_log::{AxisLog, Tee};
//! use experiments::sim::NoRecorder;
//!
//! let dir = std::env::temp_dir().join(format!("axis-log-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir).unwrap();
//! let mut spec = experiments::registry::find("axis-canudas-none-vel")?;
//! spec.horizon = 0.01;
//! let choice = experiments::design::design(&spec, None)?;
//! let mut log = AxisLog::create(&dir.join("run-log.csv"))?;
//! experiments::build::simulate(&spec, spec.horizon, choice, &mut Tee(&mut NoRecorder, &mut log))?;
//! let path = log.finish()?;
//! let text = std::fs::read_to_string(&path).unwrap();
//! assert_eq!(text.lines().next(), Some("t,u,x,v"));
//! assert_eq!(text.lines().count(), 1 + 10); // 10 samples of 1 ms
//! std::fs::remove_dir_all(&dir).unwrap();
//! # Ok::<(), experiments::ExperimentError>(())
//! ```

use std::fmt::Write as _;
use std::fs;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use crate::error::{ExperimentError, Result};
use crate::sim::{Recorder, SampleRecord};

/// The log's columns.
pub const LOG_COLUMNS: [&str; 4] = ["t", "u", "x", "v"];

/// Streams every sample of a run as a row of [`LOG_COLUMNS`] (through a temporary file in the
/// target's folder, created exclusively and renamed by [`AxisLog::finish`]); nothing of the
/// run is held in memory.
pub struct AxisLog {
    tmp: PathBuf,
    path: PathBuf,
    writer: csv::Writer<BufWriter<fs::File>>,
    cell: String,
}

impl std::fmt::Debug for AxisLog {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("AxisLog").field("path", &self.path).finish_non_exhaustive()
    }
}

fn serialise(e: &csv::Error) -> ExperimentError {
    ExperimentError::Serialise { what: "axis log CSV", reason: e.to_string() }
}

impl AxisLog {
    /// Starts the log that [`AxisLog::finish`] puts at `path`.
    ///
    /// # Errors
    /// The temporary file cannot be created (or exists already: it is never reused, nor
    /// followed through a link).
    pub fn create(path: &Path) -> Result<Self> {
        let name =
            path.file_name().map_or_else(|| "log.csv".into(), |n| n.to_string_lossy().into_owned());
        let tmp = path.with_file_name(format!(".{name}.{}.tmp", std::process::id()));
        let file = fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)
            .map_err(|source| ExperimentError::Io { path: tmp.clone(), source })?;
        let mut writer = csv::Writer::from_writer(BufWriter::new(file));
        if let Err(e) = writer.write_record(LOG_COLUMNS) {
            let _ = fs::remove_file(&tmp);
            return Err(serialise(&e));
        }
        Ok(Self { tmp, path: path.to_path_buf(), writer, cell: String::with_capacity(32) })
    }

    /// Flushes the log and moves it to its path.
    ///
    /// # Errors
    /// Flushing or renaming failed (the temporary file is then removed).
    pub fn finish(self) -> Result<PathBuf> {
        let Self { tmp, path, writer, .. } = self;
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
        done.map(|()| path)
    }
}

impl Recorder for AxisLog {
    fn wants(&self, _k: usize) -> bool {
        true
    }
    fn record(&mut self, _k: usize, s: &SampleRecord) -> Result<()> {
        for x in [s.t, s.u, s.measurement.phi, s.measurement.phi_dot] {
            self.cell.clear();
            let _ = write!(self.cell, "{x}");
            self.writer.write_field(self.cell.as_bytes()).map_err(|e| serialise(&e))?;
        }
        self.writer.write_record(None::<&[u8]>).map_err(|e| serialise(&e))
    }
}

/// Two recorders fed by one run, each with the samples it wants.
#[derive(Debug)]
pub struct Tee<'a, A, B>(pub &'a mut A, pub &'a mut B);

impl<A: Recorder, B: Recorder> Recorder for Tee<'_, A, B> {
    fn wants(&self, k: usize) -> bool {
        self.0.wants(k) || self.1.wants(k)
    }
    fn record(&mut self, k: usize, sample: &SampleRecord) -> Result<()> {
        if self.0.wants(k) {
            self.0.record(k, sample)?;
        }
        if self.1.wants(k) {
            self.1.record(k, sample)?;
        }
        Ok(())
    }
    fn progress(&mut self, done: usize) {
        self.0.progress(done);
        self.1.progress(done);
    }
}
