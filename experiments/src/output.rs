//! Output files: atomic writes, the CSV time series and `summary.json` (SPEC §7).
//!
//! Every file is written whole: the bytes go to a temporary file in the target's folder,
//! which is then renamed over the target, so a reader never sees half a file and an
//! interrupted run leaves the previous version intact (CONTRIBUTING.md).

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::{ExperimentError, Result};

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> ExperimentError + '_ {
    move |source| ExperimentError::Io { path: path.to_path_buf(), source }
}

/// Creates `dir` and its parents if needed.
///
/// # Errors
/// [`ExperimentError::Io`] if the folder cannot be created.
pub fn ensure_dir(dir: &Path) -> Result<()> {
    fs::create_dir_all(dir).map_err(io_error(dir))
}

/// The suffix of our temporary files ([`temp_in`]).
const TEMP_SUFFIX: &str = ".furuta-tmp";

/// Whether a file name is one of [`temp_in`]'s.
pub(crate) fn is_temp_name(name: &str) -> bool {
    name.starts_with('.') && name.ends_with(TEMP_SUFFIX)
}

/// A new temporary file in `dir` named `.NAME.RANDOM.furuta-tmp`, created exclusively
/// (`O_CREAT | O_EXCL`: an existing file or a planted link of that name makes it pick
/// another name, never write through it), with the permissions `File::create` gives.
///
/// # Errors
/// [`ExperimentError::Io`] if it cannot be created.
pub(crate) fn temp_in(dir: &Path, name: &str) -> Result<tempfile::NamedTempFile> {
    let prefix = format!(".{name}.");
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).suffix(TEMP_SUFFIX);
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt as _;
        builder.permissions(fs::Permissions::from_mode(0o666));
    }
    builder.tempfile_in(dir).map_err(io_error(dir))
}

/// Writes `bytes` to `path` atomically: a temporary file created exclusively in the same
/// folder (`.NAME.RANDOM.furuta-tmp`, `O_CREAT | O_EXCL`), flushed and synced, then renamed over `path` (a link at `path` is
/// replaced, not written through).
///
/// # Errors
/// [`ExperimentError::Io`] naming the file that failed.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    synced_temp_beside(path, bytes)?.persist(path).map_err(|e| io_error(path)(e.error))?;
    Ok(())
}

/// Writes `bytes` to a new file `path`, whole: like [`write_atomic`], but the temporary is
/// linked in without replacing anything, so an existing file or link at `path` (a user's, or
/// one planted between a check and the write) is refused, never replaced or written through.
///
/// # Errors
/// [`ExperimentError::Io`] naming the file, also when `path` already exists.
pub fn write_new(path: &Path, bytes: &[u8]) -> Result<()> {
    synced_temp_beside(path, bytes)?
        .persist_noclobber(path)
        .map_err(|e| io_error(path)(e.error))?;
    Ok(())
}

/// `bytes` in a temporary created exclusively in `path`'s folder (made if missing), flushed
/// and synced: what [`write_atomic`] and [`write_new`] then link in. Dropped on an error,
/// the temporary is removed.
fn synced_temp_beside(path: &Path, bytes: &[u8]) -> Result<tempfile::NamedTempFile> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    ensure_dir(&dir)?;
    let name = path.file_name().map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
    let mut tmp = temp_in(&dir, &name)?;
    tmp.write_all(bytes).map_err(io_error(tmp.path()))?;
    tmp.as_file().sync_all().map_err(io_error(tmp.path()))?;
    Ok(tmp)
}

/// A sampled time series with named columns of equal length, written as CSV.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TimeSeries {
    names: Vec<String>,
    columns: Vec<Vec<f64>>,
}

impl TimeSeries {
    /// An empty series with these column names, with room for `capacity` rows.
    pub fn new<S: AsRef<str>>(names: &[S], capacity: usize) -> Self {
        Self {
            names: names.iter().map(|s| s.as_ref().to_owned()).collect(),
            columns: names.iter().map(|_| Vec::with_capacity(capacity)).collect(),
        }
    }

    /// Appends one row.
    ///
    /// # Errors
    /// [`ExperimentError::InvalidParameter`] if the row's length is not the column count.
    pub fn push(&mut self, row: &[f64]) -> Result<()> {
        if row.len() != self.columns.len() {
            return Err(ExperimentError::InvalidParameter {
                name: "row length",
                value: row.len() as f64,
                reason: "must equal the number of columns",
            });
        }
        for (c, &x) in self.columns.iter_mut().zip(row) {
            c.push(x);
        }
        Ok(())
    }

    /// The column names.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The column called `name`, if any.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.names
            .iter()
            .position(|n| n == name)
            .and_then(|i| self.columns.get(i))
            .map(Vec::as_slice)
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Keeps rows `0, 2, 4, …` (thinning a figure's copy of a long trace).
    pub fn keep_every_other(&mut self) {
        for c in &mut self.columns {
            let mut i = 0;
            c.retain(|_| {
                let keep = i % 2 == 0;
                i += 1;
                keep
            });
        }
    }

    /// The CSV text: a header row, then one row per sample. Numbers use Rust's shortest
    /// round-trip formatting, so the bytes are a deterministic function of the values.
    ///
    /// # Errors
    /// [`ExperimentError::Serialise`] if the CSV writer fails.
    pub fn to_csv(&self) -> Result<Vec<u8>> {
        let ser = |e: csv::Error| ExperimentError::Serialise { what: "CSV", reason: e.to_string() };
        let mut w =
            csv::Writer::from_writer(Vec::with_capacity(self.len() * 16 * self.names.len()));
        w.write_record(&self.names).map_err(ser)?;
        let mut row: Vec<String> = Vec::with_capacity(self.names.len());
        for i in 0..self.len() {
            row.clear();
            row.extend(
                self.columns.iter().map(|c| c.get(i).map_or_else(String::new, f64::to_string)),
            );
            // (`TraceRecorder::streaming` writes the same cells)
            w.write_record(&row).map_err(ser)?;
        }
        w.into_inner()
            .map_err(|e| ExperimentError::Serialise { what: "CSV", reason: e.to_string() })
    }

    /// Writes the CSV atomically to `path`.
    ///
    /// # Errors
    /// As [`TimeSeries::to_csv`] and [`write_atomic`].
    pub fn write_csv(&self, path: &Path) -> Result<()> {
        write_atomic(path, &self.to_csv()?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_has_header_and_rows() {
        let mut ts = TimeSeries::new(&["t", "x"], 2);
        ts.push(&[0.0, 1.5]).unwrap();
        ts.push(&[0.001, -2.0e-7]).unwrap();
        let text = String::from_utf8(ts.to_csv().unwrap()).unwrap();
        assert_eq!(text, "t,x\n0,1.5\n0.001,-0.0000002\n");
        assert!(ts.push(&[1.0]).is_err());
        assert_eq!(ts.column("x").unwrap(), &[1.5, -2.0e-7]);
        assert!(ts.column("y").is_none());
    }

    #[test]
    fn atomic_write_replaces_whole_file() {
        let dir = std::env::temp_dir().join(format!("experiments-atomic-{}", std::process::id()));
        let path = dir.join("a.txt");
        write_atomic(&path, b"first version").unwrap();
        write_atomic(&path, b"second").unwrap();
        assert_eq!(fs::read(&path).unwrap(), b"second");
        // No temporary left behind.
        let leftovers: Vec<_> =
            fs::read_dir(&dir).unwrap().filter_map(std::result::Result::ok).collect();
        assert_eq!(leftovers.len(), 1);
        // A planted link is replaced, never written through.
        #[cfg(unix)]
        {
            let victim = dir.join("victim");
            fs::write(&victim, b"keep").unwrap();
            let link = dir.join("b.txt");
            std::os::unix::fs::symlink(&victim, &link).unwrap();
            write_atomic(&link, b"new").unwrap();
            assert_eq!(fs::read(&victim).unwrap(), b"keep");
            assert_eq!(fs::read(&link).unwrap(), b"new");
            assert!(!fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
        }
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn write_new_refuses_an_existing_file_or_link() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("cal.json");
        write_new(&p, b"one").unwrap();
        assert!(write_new(&p, b"two").is_err());
        assert_eq!(fs::read(&p).unwrap(), b"one");
        #[cfg(unix)]
        {
            let target = dir.path().join("victim");
            fs::write(&target, b"theirs").unwrap();
            let link = dir.path().join("link.json");
            std::os::unix::fs::symlink(&target, &link).unwrap();
            assert!(write_new(&link, b"ours").is_err());
            assert_eq!(fs::read(&target).unwrap(), b"theirs");
        }
    }
}
