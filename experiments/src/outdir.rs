//! An output folder written as one whole.
//!
//! A run writes into a staging folder beside the target (`DIR.staging-PID`) and
//! [`OutputDir::commit`] swaps it in for the previous outputs in two renames, so the folder
//! never mixes files of two runs (no stale CSV beside a new `summary.json`, no new summary
//! beside an old `report.md`). A lock file beside the folder (`DIR.lock`, holding the
//! writer's process id) keeps a second writer out; the lock, staging folders and temporary
//! files of killed runs (their process is gone) are removed by the next run. The target is
//! checked before anything is computed ([`OutputDir::prepare`]): a non-empty folder that is
//! not an output folder of ours (it has no [`MARKER`] and no `summary.json`) is refused, never
//! replaced, so `--out ~/Documents` cannot delete anything.

use std::fs;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use crate::error::{ExperimentError, Result};

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> ExperimentError + '_ {
    move |source| ExperimentError::Io { path: path.to_path_buf(), source }
}

/// The file that marks a folder as one of our output folders.
pub const MARKER: &str = ".furuta-output";

/// Whether `dir` may be replaced: absent, empty, or one of our output folders.
fn replaceable(dir: &Path) -> bool {
    match fs::read_dir(dir) {
        Err(_) => true,
        Ok(mut entries) => {
            entries.next().is_none()
                || dir.join(MARKER).exists()
                || dir.join("summary.json").exists()
        }
    }
}

/// Whether process `pid` is running (Linux: its `/proc` entry; elsewhere assumed running, so
/// nothing of another process is ever removed).
fn alive(pid: u32) -> bool {
    if cfg!(target_os = "linux") { Path::new(&format!("/proc/{pid}")).exists() } else { true }
}

/// A sibling of `dir` named `<name><suffix>`.
fn sibling(dir: &Path, suffix: &str) -> PathBuf {
    let name = dir.file_name().map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
    dir.with_file_name(format!("{name}{suffix}"))
}

/// An output folder being written: a lock and a staging folder until [`OutputDir::commit`].
#[derive(Debug)]
pub struct OutputDir {
    target: PathBuf,
    staging: PathBuf,
    lock: PathBuf,
    committed: bool,
}

impl OutputDir {
    /// Checks `target` (not a file; its parent can be created), takes the lock, removes what
    /// killed runs left behind, and creates a fresh staging folder.
    ///
    /// # Errors
    /// [`ExperimentError::OutputLocked`] if another running process holds the lock,
    /// [`ExperimentError::Io`] if the folder cannot be prepared.
    pub fn prepare(target: &Path) -> Result<Self> {
        let target =
            if target.as_os_str().is_empty() { PathBuf::from(".") } else { target.to_path_buf() };
        if target.exists() && !target.is_dir() {
            return Err(ExperimentError::Io {
                path: target.clone(),
                source: std::io::Error::new(
                    std::io::ErrorKind::AlreadyExists,
                    "exists and is not a folder",
                ),
            });
        }
        if target.exists() && !replaceable(&target) {
            return Err(ExperimentError::Io {
                path: target.clone(),
                source: std::io::Error::new(
                    std::io::ErrorKind::AlreadyExists,
                    "is a non-empty folder that is not an output folder (no .furuta-output or \
                     summary.json): refusing to replace it; choose another --out",
                ),
            });
        }
        let parent = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        fs::create_dir_all(&parent).map_err(io(&parent))?;
        let lock = sibling(&target, ".lock");
        take_lock(&lock)?;
        let pid = std::process::id();
        let staging = sibling(&target, &format!(".staging-{pid}"));
        let out = Self { target, staging, lock, committed: false };
        out.clean_leftovers(&parent);
        if out.staging.exists() {
            fs::remove_dir_all(&out.staging).map_err(io(&out.staging))?;
        }
        fs::create_dir_all(&out.staging).map_err(io(&out.staging))?;
        let marker = out.staging.join(MARKER);
        fs::write(&marker, b"output folder of the friction toolkit; replaced whole by each run\n")
            .map_err(io(&marker))?;
        Ok(out)
    }

    /// Where the run writes its files until [`OutputDir::commit`].
    pub fn path(&self) -> &Path {
        &self.staging
    }

    /// The final folder.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Replaces the previous outputs by the staged ones and releases the lock.
    ///
    /// # Errors
    /// [`ExperimentError::Io`] if a rename fails (the previous outputs are then kept, or
    /// restored).
    pub fn commit(mut self) -> Result<PathBuf> {
        let old = sibling(&self.target, &format!(".old-{}", std::process::id()));
        let had_old = self.target.exists();
        if had_old {
            if old.exists() {
                fs::remove_dir_all(&old).map_err(io(&old))?;
            }
            fs::rename(&self.target, &old).map_err(io(&self.target))?;
        }
        if let Err(e) = fs::rename(&self.staging, &self.target) {
            if had_old {
                let _ = fs::rename(&old, &self.target);
            }
            return Err(io(&self.target)(e));
        }
        if had_old {
            let _ = fs::remove_dir_all(&old);
        }
        self.committed = true;
        Ok(self.target.clone())
    }

    /// Removes staging and old folders of dead runs beside the target, and temporary files of
    /// dead runs inside it. Best effort: what cannot be removed stays.
    fn clean_leftovers(&self, parent: &Path) {
        let name = self.target.file_name().map(|n| n.to_string_lossy().into_owned());
        let Some(name) = name else { return };
        let Ok(entries) = fs::read_dir(parent) else { return };
        for entry in entries.flatten() {
            let file = entry.file_name().to_string_lossy().into_owned();
            let pid = file
                .strip_prefix(&format!("{name}.staging-"))
                .or_else(|| file.strip_prefix(&format!("{name}.old-")))
                .and_then(|p| p.parse::<u32>().ok());
            if let Some(pid) = pid {
                if pid != std::process::id() && !alive(pid) {
                    let _ = fs::remove_dir_all(entry.path());
                }
            }
        }
        let Ok(entries) = fs::read_dir(&self.target) else { return };
        for entry in entries.flatten() {
            let file = entry.file_name().to_string_lossy().into_owned();
            // `.NAME.PID.tmp`, the temporary of `write_atomic`.
            let pid = file
                .strip_prefix('.')
                .and_then(|f| f.strip_suffix(".tmp"))
                .and_then(|f| f.rsplit('.').next())
                .and_then(|p| p.parse::<u32>().ok());
            if let Some(pid) = pid {
                if !alive(pid) {
                    let _ = fs::remove_file(entry.path());
                }
            }
        }
    }
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        if !self.committed {
            let _ = fs::remove_dir_all(&self.staging);
        }
        let _ = fs::remove_file(&self.lock);
    }
}

/// Creates the lock file holding our pid; a lock of a dead process is taken over.
fn take_lock(lock: &Path) -> Result<()> {
    for _ in 0..2 {
        match fs::OpenOptions::new().write(true).create_new(true).open(lock) {
            Ok(mut f) => {
                return writeln!(f, "{}", std::process::id()).map_err(io(lock));
            }
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                let holder =
                    fs::read_to_string(lock).ok().and_then(|s| s.trim().parse::<u32>().ok());
                match holder {
                    Some(pid) if alive(pid) => {
                        return Err(ExperimentError::OutputLocked {
                            path: lock.to_path_buf(),
                            pid,
                        });
                    }
                    // A dead holder, or a lock file without a pid: stale.
                    _ => fs::remove_file(lock).map_err(io(lock))?,
                }
            }
            Err(e) => return Err(io(lock)(e)),
        }
    }
    Err(ExperimentError::OutputLocked { path: lock.to_path_buf(), pid: 0 })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("outdir-{name}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn commit_replaces_the_whole_folder() {
        let base = scratch("commit");
        let target = base.join("out");
        fs::create_dir_all(&target).unwrap();
        fs::write(target.join("stale.csv"), b"old").unwrap();
        fs::write(target.join("summary.json"), b"{}").unwrap();
        let out = OutputDir::prepare(&target).unwrap();
        fs::write(out.path().join("summary.json"), b"{}").unwrap();
        out.commit().unwrap();
        assert!(target.join("summary.json").exists());
        assert!(!target.join("stale.csv").exists());
        assert!(!sibling(&target, ".lock").exists());
        let _ = fs::remove_dir_all(&base);
    }

    #[test]
    fn a_second_writer_is_refused_and_a_dropped_run_leaves_the_old_outputs() {
        let base = scratch("lock");
        let target = base.join("out");
        fs::create_dir_all(&target).unwrap();
        fs::write(target.join("keep.csv"), b"old").unwrap();
        fs::write(target.join(MARKER), b"").unwrap();
        let first = OutputDir::prepare(&target).unwrap();
        assert!(matches!(OutputDir::prepare(&target), Err(ExperimentError::OutputLocked { .. })));
        drop(first);
        assert!(target.join("keep.csv").exists());
        // A stale lock (a pid that cannot be running) and leftovers are cleaned.
        fs::write(sibling(&target, ".lock"), b"4294967295\n").unwrap();
        fs::create_dir_all(sibling(&target, ".staging-4294967295")).unwrap();
        fs::write(target.join(".x.csv.4294967295.tmp"), b"").unwrap();
        let out = OutputDir::prepare(&target).unwrap();
        if cfg!(target_os = "linux") {
            assert!(!sibling(&target, ".staging-4294967295").exists());
            assert!(!target.join(".x.csv.4294967295.tmp").exists());
        }
        drop(out);
        let _ = fs::remove_dir_all(&base);
    }

    #[test]
    fn a_folder_of_other_files_is_refused() {
        let base = scratch("foreign");
        let target = base.join("docs");
        fs::create_dir_all(&target).unwrap();
        fs::write(target.join("thesis.pdf"), b"precious").unwrap();
        assert!(matches!(OutputDir::prepare(&target), Err(ExperimentError::Io { .. })));
        assert!(target.join("thesis.pdf").exists());
        assert!(!sibling(&target, ".lock").exists());
        let _ = fs::remove_dir_all(&base);
    }

    #[test]
    fn a_file_is_not_an_output_folder() {
        let base = scratch("file");
        let target = base.join("f");
        fs::write(&target, b"").unwrap();
        assert!(matches!(OutputDir::prepare(&target), Err(ExperimentError::Io { .. })));
        let _ = fs::remove_dir_all(&base);
    }
}
