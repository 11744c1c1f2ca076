//! Output folders: what a command may create, replace and delete.
//!
//! Every command that writes a folder (`furuta run`, `cargo xtask run-all`, `furuta sweep run`
//! and `merge`, `furuta study`) follows one discipline:
//!
//! - **`--out` is checked before anything is computed** ([`resolve_out`]): it must name a
//!   folder of its own (not `.`, `..`, the working directory or a folder above it), it must
//!   not be a file or a symbolic link (a link is neither replaced nor written through).
//! - **A folder is ours only if it carries our marker** ([`MARKER`], a regular file holding
//!   a random token and its SHA-256 check, [`marker_token`]); the presence of a common file
//!   name (`summary.json`) proves nothing. A non-empty folder without a valid marker, or one
//!   that cannot be read, is refused, never replaced.
//! - **One writer at a time** ([`OutputLock`]): `DIR.lock` beside the folder is created
//!   atomically (written whole, then linked into place without replacing anything) and held
//!   with an advisory `flock` that the kernel releases when its holder dies, so a stale lock
//!   is recognised without guessing from process ids, and only one of several racing runs
//!   takes it over. It is removed only by its owner (the inode and token are checked). A
//!   `DIR.lock` that is not a lock of ours is refused, never removed.
//! - **We delete only what we provably created**: a run writes into `DIR.staging-TOKEN`
//!   (with our marker of the same token) and [`OutputDir::commit`] swaps it in for the
//!   previous outputs (renamed to `DIR.old-TOKEN`, the token of their marker). Leftovers of a
//!   killed run (a staging or old folder whose marker's token is its name's) are removed
//!   only while the lock is held, i.e. when no run of ours can be writing them. A user's
//!   `results.old-2024/` has no such marker and is never touched.
//! - Temporary files are created exclusively in the target's folder (never through a link:
//!   [`crate::output::write_atomic`]).
//!
//! [`OwnedDir`] is the same discipline for commands that update a folder in place (a sweep
//! shard resumes into its folder).

use std::fs;
use std::io::{Read as _, Write as _};
use std::path::{Component, Path, PathBuf};

use sha2::{Digest, Sha256};

use crate::error::{ExperimentError, Result};

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> ExperimentError + '_ {
    move |source| ExperimentError::Io { path: path.to_path_buf(), source }
}

fn refuse(path: &Path, kind: std::io::ErrorKind, reason: &str) -> ExperimentError {
    ExperimentError::Io { path: path.to_path_buf(), source: std::io::Error::new(kind, reason) }
}

/// The file that marks a folder as one of our output folders.
pub const MARKER: &str = ".furuta-output";

/// First line of [`MARKER`].
const MARKER_MAGIC: &str = "furuta-output/1";

/// First line of a lock file.
const LOCK_MAGIC: &str = "furuta-lock/1";

/// Largest marker or lock file read (bytes).
const SMALL_FILE: u64 = 4096;

/// 32 hex digits that no other run of ours uses: the process id, the time, a counter and
/// the standard library's per-process random hash keys, hashed. Not a secret, only unique.
pub(crate) fn new_token() -> String {
    use std::hash::{BuildHasher as _, Hasher as _};
    static COUNTER: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos());
    let mut h = std::collections::hash_map::RandomState::new().build_hasher();
    h.write_u128(nanos);
    h.write_u64(n);
    h.write_u32(std::process::id());
    let mut g = std::collections::hash_map::RandomState::new().build_hasher();
    g.write_u64(h.finish());
    g.write_u64(n.wrapping_mul(0x9E37_79B9_7F4A_7C15));
    format!("{:016x}{:016x}", h.finish(), g.finish())
}

fn is_token(s: &str) -> bool {
    s.len() == 32 && s.bytes().all(|b| b.is_ascii_hexdigit() && !b.is_ascii_uppercase())
}

/// The check of a marker's token: the first 16 hex digits of SHA-256(`MAGIC TOKEN`).
fn token_check(token: &str) -> String {
    let digest = Sha256::digest(format!("{MARKER_MAGIC} {token}").as_bytes());
    digest.iter().take(8).fold(String::with_capacity(16), |mut s, b| {
        use std::fmt::Write as _;
        let _ = write!(s, "{b:02x}");
        s
    })
}

fn marker_text(token: &str) -> String {
    format!(
        "{MARKER_MAGIC}\ntoken {token}\ncheck {}\nThis folder was written by the friction \
         toolkit (furuta, cargo xtask); a later run into it replaces it whole.\n",
        token_check(token)
    )
}

/// Reads at most [`SMALL_FILE`] bytes of a regular file (not through a link).
fn read_small(path: &Path) -> Option<String> {
    let meta = fs::symlink_metadata(path).ok()?;
    if !meta.is_file() {
        return None;
    }
    let mut text = String::new();
    fs::File::open(path).ok()?.take(SMALL_FILE).read_to_string(&mut text).ok()?;
    Some(text)
}

/// The token of `dir`'s marker, if `dir` is a folder (not a link) with a valid marker of
/// ours: the magic line, a token and its check.
pub fn marker_token(dir: &Path) -> Option<String> {
    if !fs::symlink_metadata(dir).ok()?.is_dir() {
        return None;
    }
    let text = read_small(&dir.join(MARKER))?;
    let mut lines = text.lines();
    if lines.next()? != MARKER_MAGIC {
        return None;
    }
    let token = lines.next()?.strip_prefix("token ")?;
    let check = lines.next()?.strip_prefix("check ")?;
    (is_token(token) && check == token_check(token)).then(|| token.to_owned())
}

/// Writes our marker with `token` into `dir` (created exclusively: never through a link).
fn write_marker(dir: &Path, token: &str) -> Result<()> {
    let path = dir.join(MARKER);
    let mut f =
        fs::OpenOptions::new().write(true).create_new(true).open(&path).map_err(io(&path))?;
    f.write_all(marker_text(token).as_bytes()).map_err(io(&path))?;
    f.sync_all().map_err(io(&path))
}

/// A sibling of `dir` named `<name><suffix>`.
fn sibling(dir: &Path, suffix: &str) -> PathBuf {
    let name = dir.file_name().map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
    dir.with_file_name(format!("{name}{suffix}"))
}

/// Resolves and checks an output folder before anything is computed: the last component
/// must be a name (not `.` or `..`), the parent is created and made absolute, and the
/// result must not be a file, a symbolic link, the working directory or a folder above it.
///
/// # Errors
/// [`ExperimentError::Io`] naming the folder and why it is refused.
pub fn resolve_out(out: &Path) -> Result<PathBuf> {
    use std::io::ErrorKind::{AlreadyExists, InvalidInput};
    let Some(Component::Normal(name)) = out.components().next_back() else {
        return Err(refuse(
            out,
            InvalidInput,
            "names no folder of its own (empty, `.`, `..` or a root): give the output folder a \
             name, e.g. --out results",
        ));
    };
    let parent = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    fs::create_dir_all(&parent).map_err(io(&parent))?;
    let parent = fs::canonicalize(&parent).map_err(io(&parent))?;
    let target = parent.join(name);
    match fs::symlink_metadata(&target) {
        Ok(m) if m.file_type().is_symlink() => {
            return Err(refuse(
                &target,
                AlreadyExists,
                "is a symbolic link: refusing to replace it or write through it; give the \
                 folder it points to",
            ));
        }
        Ok(m) if !m.is_dir() => {
            return Err(refuse(&target, AlreadyExists, "exists and is not a folder"));
        }
        _ => {}
    }
    if let Ok(cwd) = std::env::current_dir().and_then(fs::canonicalize) {
        if cwd.starts_with(&target) {
            return Err(refuse(
                &target,
                InvalidInput,
                "is the working directory or a folder above it: refusing to replace it",
            ));
        }
    }
    Ok(target)
}

/// [`resolve_out`], then checks that the folder is absent, empty or ours: everything a
/// command checks about its output before computing, without creating the folder.
///
/// # Errors
/// As [`resolve_out`], and for a folder that is not ours.
pub fn check_out(out: &Path) -> Result<PathBuf> {
    let target = resolve_out(out)?;
    check_ours(&target)?;
    Ok(target)
}

/// Whether the folder at `target` may be replaced or written into: absent, empty, or ours.
fn check_ours(target: &Path) -> Result<()> {
    let Ok(meta) = fs::symlink_metadata(target) else { return Ok(()) };
    if !meta.is_dir() {
        return Err(refuse(target, std::io::ErrorKind::AlreadyExists, "is not a folder"));
    }
    let mut entries = fs::read_dir(target).map_err(|e| {
        refuse(
            target,
            e.kind(),
            &format!("cannot be read ({e}), so it cannot be shown to be an output folder of ours"),
        )
    })?;
    if entries.next().is_none() || marker_token(target).is_some() {
        return Ok(());
    }
    Err(refuse(
        target,
        std::io::ErrorKind::AlreadyExists,
        "is a non-empty folder without our marker (.furuta-output): it is not an output \
         folder of ours, refusing to replace or write into it; choose another --out",
    ))
}

/// `DIR.lock`, held by one run of ours at a time (see the module docs).
#[derive(Debug)]
pub struct OutputLock {
    path: PathBuf,
    token: String,
    file: Option<fs::File>,
}

fn lock_fields(text: &str) -> Option<(u32, String)> {
    let mut lines = text.lines();
    if lines.next()? != LOCK_MAGIC {
        return None;
    }
    let pid = lines.next()?.strip_prefix("pid ")?.parse().ok()?;
    let token = lines.next()?.strip_prefix("token ")?;
    is_token(token).then(|| (pid, token.to_owned()))
}

#[cfg(unix)]
fn try_flock(f: &fs::File) -> std::io::Result<bool> {
    use rustix::fs::{FlockOperation, flock};
    match flock(f, FlockOperation::NonBlockingLockExclusive) {
        Ok(()) => Ok(true),
        Err(e) if e == rustix::io::Errno::WOULDBLOCK => Ok(false),
        Err(e) => Err(e.into()),
    }
}

#[cfg(unix)]
fn same_file(f: &fs::File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt as _;
    match (f.metadata(), fs::symlink_metadata(path)) {
        (Ok(a), Ok(b)) => a.ino() == b.ino() && a.dev() == b.dev(),
        _ => false,
    }
}

impl OutputLock {
    /// Takes `TARGET.lock`: creates it atomically, or takes over a stale lock of ours (its
    /// holder died, so the kernel released its `flock`).
    ///
    /// # Errors
    /// [`ExperimentError::OutputLocked`] if a running process holds it,
    /// [`ExperimentError::Io`] if `TARGET.lock` is not a lock of ours or cannot be created.
    pub fn take(target: &Path) -> Result<Self> {
        let path = sibling(target, ".lock");
        let dir = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let token = new_token();
        let not_ours = |path: &Path| {
            refuse(
                path,
                std::io::ErrorKind::AlreadyExists,
                "exists and is not a lock of ours: refusing to remove it; remove it yourself \
                 if it is yours, or choose another --out",
            )
        };
        for _ in 0..16 {
            match fs::symlink_metadata(&path) {
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                    // Written whole in a temporary, locked, then linked into place without
                    // replacing anything: a reader never sees half a lock.
                    let mut tmp = crate::output::temp_in(&dir, ".lock")?;
                    let text = format!("{LOCK_MAGIC}\npid {}\ntoken {token}\n", std::process::id());
                    tmp.write_all(text.as_bytes()).map_err(io(tmp.path()))?;
                    #[cfg(unix)]
                    if !try_flock(tmp.as_file()).map_err(io(&path))? {
                        continue;
                    }
                    match tmp.persist_noclobber(&path) {
                        Ok(file) => return Ok(Self { path, token, file: Some(file) }),
                        Err(e) if e.error.kind() == std::io::ErrorKind::AlreadyExists => {}
                        Err(e) => return Err(io(&path)(e.error)),
                    }
                }
                Err(e) => return Err(io(&path)(e)),
                Ok(meta) if !meta.is_file() => return Err(not_ours(&path)),
                Ok(_) => {
                    let Some((pid, _)) = read_small(&path).as_deref().and_then(lock_fields) else {
                        return Err(not_ours(&path));
                    };
                    #[cfg(unix)]
                    {
                        let Ok(f) = fs::File::open(&path) else { continue };
                        if !try_flock(&f).map_err(io(&path))? {
                            return Err(ExperimentError::OutputLocked { path, pid });
                        }
                        // Its holder is gone. Remove it only if the path is still this file
                        // (another run may have replaced it meanwhile), while holding it:
                        // no other run can take it over at the same time.
                        if same_file(&f, &path) {
                            fs::remove_file(&path).map_err(io(&path))?;
                        }
                    }
                    #[cfg(not(unix))]
                    return Err(ExperimentError::OutputLocked { path, pid });
                }
            }
        }
        Err(ExperimentError::OutputLocked { path, pid: 0 })
    }
}

impl Drop for OutputLock {
    fn drop(&mut self) {
        let Some(f) = self.file.take() else { return };
        // Only the owner removes the lock: the path must still be our file with our token.
        #[cfg(unix)]
        let ours = same_file(&f, &self.path);
        #[cfg(not(unix))]
        let ours = true;
        let token = read_small(&self.path).as_deref().and_then(lock_fields).map(|(_, t)| t);
        if ours && token.as_deref() == Some(self.token.as_str()) {
            let _ = fs::remove_file(&self.path);
        }
        drop(f);
    }
}

/// Removes what killed runs of ours left beside `target` (staging and old folders whose
/// marker's token is their name's). Called with the lock held. Best effort.
fn clean_leftovers(target: &Path) {
    let (Some(name), Some(parent)) = (target.file_name(), target.parent()) else { return };
    let name = name.to_string_lossy().into_owned();
    let Ok(entries) = fs::read_dir(parent) else { return };
    for entry in entries.flatten() {
        let file = entry.file_name().to_string_lossy().into_owned();
        let token = file
            .strip_prefix(&format!("{name}.staging-"))
            .or_else(|| file.strip_prefix(&format!("{name}.old-")));
        if let Some(token) = token {
            if marker_token(&entry.path()).as_deref() == Some(token) {
                let _ = fs::remove_dir_all(entry.path());
            }
        }
    }
}

/// Removes the temporary files of killed writes ([`crate::output::write_atomic`]) from one
/// of our folders. Called with its lock held. Best effort.
fn clean_temporaries(dir: &Path) {
    let Ok(entries) = fs::read_dir(dir) else { return };
    for entry in entries.flatten() {
        let file = entry.file_name().to_string_lossy().into_owned();
        let is_file = fs::symlink_metadata(entry.path()).is_ok_and(|m| m.is_file());
        if is_file && crate::output::is_temp_name(&file) {
            let _ = fs::remove_file(entry.path());
        }
    }
}

/// An output folder being written: a lock and a staging folder until [`OutputDir::commit`].
#[derive(Debug)]
pub struct OutputDir {
    target: PathBuf,
    staging: PathBuf,
    committed: bool,
    _lock: OutputLock,
}

impl OutputDir {
    /// Checks `target` ([`resolve_out`]), takes the lock, checks that the folder is absent,
    /// empty or ours, removes what killed runs of ours left behind, and creates a fresh
    /// staging folder.
    ///
    /// # Errors
    /// [`ExperimentError::OutputLocked`] if another running process holds the lock,
    /// [`ExperimentError::Io`] if the folder is refused or cannot be prepared.
    pub fn prepare(target: &Path) -> Result<Self> {
        let target = resolve_out(target)?;
        check_ours(&target)?;
        let lock = OutputLock::take(&target)?;
        // Checked again under the lock: another run may have changed it meanwhile.
        check_ours(&target)?;
        clean_leftovers(&target);
        let token = new_token();
        let staging = sibling(&target, &format!(".staging-{token}"));
        fs::create_dir(&staging).map_err(io(&staging))?;
        let out = Self { target, staging, committed: false, _lock: lock };
        write_marker(&out.staging, &token)?;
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
    /// [`ExperimentError::Io`] if the target changed into a folder that is not ours, or a
    /// rename fails (the previous outputs are then kept, or restored).
    pub fn commit(mut self) -> Result<PathBuf> {
        let target = self.target.clone();
        let old = if fs::symlink_metadata(&target).is_ok() {
            check_ours(&target)?;
            if let Some(token) = marker_token(&target) {
                let old = sibling(&target, &format!(".old-{token}"));
                fs::rename(&target, &old).map_err(io(&target))?;
                Some(old)
            } else {
                // Empty: `remove_dir` removes nothing else.
                fs::remove_dir(&target).map_err(io(&target))?;
                None
            }
        } else {
            None
        };
        if let Err(e) = fs::rename(&self.staging, &target) {
            if let Some(old) = &old {
                let _ = fs::rename(old, &target);
            }
            return Err(io(&target)(e));
        }
        self.committed = true;
        if let Some(old) = old {
            let _ = fs::remove_dir_all(old);
        }
        Ok(target)
    }
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        // Our own staging folder (the lock is released after it, by its own Drop).
        if !self.committed && marker_token(&self.staging).is_some() {
            let _ = fs::remove_dir_all(&self.staging);
        }
    }
}

/// A folder of ours updated in place (a sweep shard, a merge): checked ([`resolve_out`]),
/// locked, absent, empty or ours; created with our marker if it is new.
#[derive(Debug)]
pub struct OwnedDir {
    path: PathBuf,
    _lock: OutputLock,
}

impl OwnedDir {
    /// Checks and locks `target`, creates it (with our marker) if needed, and removes the
    /// temporary files of killed writes inside it.
    ///
    /// # Errors
    /// As [`OutputDir::prepare`].
    pub fn open(target: &Path) -> Result<Self> {
        let path = resolve_out(target)?;
        check_ours(&path)?;
        let lock = OutputLock::take(&path)?;
        check_ours(&path)?;
        match fs::symlink_metadata(&path) {
            Err(_) => {
                fs::create_dir(&path).map_err(io(&path))?;
                write_marker(&path, &new_token())?;
            }
            Ok(_) if marker_token(&path).is_none() => write_marker(&path, &new_token())?,
            Ok(_) => clean_temporaries(&path),
        }
        Ok(Self { path, _lock: lock })
    }

    /// The folder (absolute).
    pub fn path(&self) -> &Path {
        &self.path
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("outdir-{name}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).unwrap();
        fs::canonicalize(d).unwrap()
    }

    #[test]
    fn commit_replaces_the_whole_folder_of_ours() {
        let base = scratch("commit");
        let target = base.join("out");
        let first = OutputDir::prepare(&target).unwrap();
        fs::write(first.path().join("stale.csv"), b"old").unwrap();
        first.commit().unwrap();
        assert!(marker_token(&target).is_some());
        let out = OutputDir::prepare(&target).unwrap();
        fs::write(out.path().join("summary.json"), b"{}").unwrap();
        out.commit().unwrap();
        assert!(target.join("summary.json").exists());
        assert!(!target.join("stale.csv").exists());
        let names: Vec<String> = fs::read_dir(&base)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        assert_eq!(names, ["out"]);
        let _ = fs::remove_dir_all(&base);
    }

    #[test]
    fn a_second_writer_is_refused_and_a_dropped_run_leaves_the_old_outputs() {
        let base = scratch("lock");
        let target = base.join("out");
        let first = OutputDir::prepare(&target).unwrap();
        fs::write(first.path().join("keep.csv"), b"old").unwrap();
        first.commit().unwrap();
        let first = OutputDir::prepare(&target).unwrap();
        assert!(matches!(OutputDir::prepare(&target), Err(ExperimentError::OutputLocked { .. })));
        drop(first);
        assert!(target.join("keep.csv").exists());
        assert!(!sibling(&target, ".lock").exists());
        let _ = fs::remove_dir_all(&base);
    }

    #[test]
    fn leftovers_of_ours_are_removed_and_look_alikes_kept() {
        let base = scratch("leftovers");
        let target = base.join("results");
        // A killed run's staging folder (our marker, its token in the name) and a user's
        // folders that merely look like leftovers.
        let token = new_token();
        let dead = sibling(&target, &format!(".staging-{token}"));
        fs::create_dir(&dead).unwrap();
        write_marker(&dead, &token).unwrap();
        let user_old = base.join("results.old-2024");
        fs::create_dir(&user_old).unwrap();
        fs::write(user_old.join("data.csv"), b"precious").unwrap();
        let forged = sibling(&target, &format!(".old-{}", new_token()));
        fs::create_dir(&forged).unwrap();
        write_marker(&forged, &token).unwrap(); // a marker whose token is not the name's
        let out = OutputDir::prepare(&target).unwrap();
        assert!(!dead.exists());
        assert!(user_old.join("data.csv").exists());
        assert!(forged.exists());
        drop(out);
        let _ = fs::remove_dir_all(&base);
    }

    #[test]
    fn foreign_folders_files_links_and_locks_are_refused_untouched() {
        let base = scratch("foreign");
        // A user's folder with a summary.json beside their thesis.
        let docs = base.join("docs");
        fs::create_dir_all(docs.join("src")).unwrap();
        fs::write(docs.join("summary.json"), b"{}").unwrap();
        fs::write(docs.join("thesis.tex"), b"precious").unwrap();
        assert!(matches!(OutputDir::prepare(&docs), Err(ExperimentError::Io { .. })));
        assert!(matches!(OwnedDir::open(&docs), Err(ExperimentError::Io { .. })));
        assert!(docs.join("thesis.tex").exists() && docs.join("src").exists());
        // A forged marker (no valid check) proves nothing.
        fs::write(docs.join(MARKER), format!("{MARKER_MAGIC}\ntoken {}\ncheck 0\n", new_token()))
            .unwrap();
        assert!(OutputDir::prepare(&docs).is_err());
        assert!(!sibling(&docs, ".lock").exists());
        // A file.
        let file = base.join("f");
        fs::write(&file, b"").unwrap();
        assert!(OutputDir::prepare(&file).is_err());
        // A user's DIR.lock is neither taken nor removed.
        let out = base.join("out");
        fs::write(sibling(&out, ".lock"), b"my notes").unwrap();
        assert!(matches!(OutputDir::prepare(&out), Err(ExperimentError::Io { .. })));
        assert_eq!(fs::read(sibling(&out, ".lock")).unwrap(), b"my notes");
        // `.`, `..` and an ancestor of the working directory.
        for bad in [".", "..", "a/missing/..", ""] {
            assert!(resolve_out(Path::new(bad)).is_err(), "{bad}");
        }
        let cwd = std::env::current_dir().unwrap();
        assert!(resolve_out(&cwd).is_err());
        #[cfg(unix)]
        {
            let real = base.join("real");
            fs::create_dir(&real).unwrap();
            let link = base.join("link");
            std::os::unix::fs::symlink(&real, &link).unwrap();
            assert!(OutputDir::prepare(&link).is_err());
            assert!(fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
        }
        let _ = fs::remove_dir_all(&base);
    }

    #[test]
    fn a_lock_is_released_only_by_its_owner() {
        let base = scratch("owner");
        let target = base.join("out");
        let lock = OutputLock::take(&target).unwrap();
        // Someone replaced the lock file meanwhile: dropping ours must not remove theirs.
        let path = sibling(&target, ".lock");
        fs::remove_file(&path).unwrap();
        let theirs = format!("{LOCK_MAGIC}\npid 1\ntoken {}\n", new_token());
        fs::write(&path, &theirs).unwrap();
        drop(lock);
        assert_eq!(fs::read_to_string(&path).unwrap(), theirs);
        let _ = fs::remove_dir_all(&base);
    }

    #[cfg(unix)]
    #[test]
    fn a_stale_lock_is_taken_over_by_exactly_one_of_many_racing_runs() {
        let base = scratch("race");
        let target = base.join("out");
        for _ in 0..20 {
            // A stale lock of ours: its holder is gone (nobody holds its flock).
            fs::write(
                sibling(&target, ".lock"),
                format!("{LOCK_MAGIC}\npid 4294967295\ntoken {}\n", new_token()),
            )
            .unwrap();
            let barrier = std::sync::Barrier::new(8);
            let won = std::sync::atomic::AtomicUsize::new(0);
            std::thread::scope(|s| {
                let handles: Vec<_> = (0..8)
                    .map(|_| {
                        s.spawn(|| {
                            barrier.wait();
                            let lock = OutputLock::take(&target);
                            if lock.is_ok() {
                                won.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
                            }
                            // Hold it until every thread has tried.
                            barrier.wait();
                            lock.is_ok()
                        })
                    })
                    .collect();
                for h in handles {
                    let _ = h.join();
                }
            });
            assert_eq!(won.load(std::sync::atomic::Ordering::SeqCst), 1);
            assert!(!sibling(&target, ".lock").exists(), "the owner released it");
        }
        let _ = fs::remove_dir_all(&base);
    }
}
