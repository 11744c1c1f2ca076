//! `cells.csv` and `manifest.json`: writing them (atomically) and reading them back.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use super::{FORMAT, Sweep, SweepError};
use crate::error::{ExperimentError, Result};

/// The CSV file of a sweep's output folder.
pub const CELLS_CSV: &str = "cells.csv";
/// The manifest of a sweep's output folder.
pub const MANIFEST_JSON: &str = "manifest.json";

/// The rows of `cells.csv` by cell index: every field of the row, the index included.
pub type Rows = BTreeMap<usize, Vec<String>>;

/// `manifest.json`: which sweep, which shard, which cells are done.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// [`FORMAT`].
    pub format: String,
    /// `[sweep] name`.
    pub sweep: String,
    /// The sweep file's name (without its folder).
    pub sweep_file: String,
    /// [`Sweep::hash`].
    pub sweep_hash: String,
    /// The `furuta` version that ran the cells.
    pub tool_version: String,
    /// `K/N` (a merge writes `1/1`).
    pub shard: String,
    /// Cells of the whole sweep.
    pub total_cells: usize,
    /// Cells of this shard.
    pub shard_cells: usize,
    /// The columns of `cells.csv`.
    pub columns: Vec<String>,
    /// The indices of the cells done, ascending.
    pub done: Vec<usize>,
    /// `sha256:<hex>` of the `cells.csv` written with this manifest (a merge refuses a
    /// shard whose `cells.csv` does not have it).
    pub cells_sha256: String,
    /// The canonical TOML of the resolved sweep, whose SHA-256 is `sweep_hash`: the plan a
    /// merge checks every row against (labels, seeds, cell order).
    pub sweep_canonical: String,
}

/// `sha256:<hex>` of `bytes`.
pub fn sha256_hex(bytes: &[u8]) -> String {
    use std::fmt::Write as _;
    let mut hex = String::with_capacity(71);
    hex.push_str("sha256:");
    for b in Sha256::digest(bytes) {
        let _ = write!(hex, "{b:02x}");
    }
    hex
}

/// The statuses a `status` field may hold ([`crate::result::Status`]).
pub const STATUSES: [&str; 3] = ["ok", "diverged", "failed"];

/// Largest `manifest.json` read (bytes; 100 000 cells take about 1 MiB).
pub const MAX_MANIFEST_BYTES: u64 = 16 << 20;

/// Largest `cells.csv` read (bytes).
pub const MAX_CELLS_BYTES: u64 = 256 << 20;

/// Reads at most `limit` bytes of `path`; `None` if it does not exist.
fn read_capped(path: &Path, limit: u64, dir: &Path) -> Result<Option<Vec<u8>>> {
    use std::io::Read as _;
    let file = match std::fs::File::open(path) {
        Ok(f) => f,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(source) => return Err(ExperimentError::Io { path: path.to_path_buf(), source }),
    };
    let mut bytes = Vec::new();
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(|source| ExperimentError::Io { path: path.to_path_buf(), source })?;
    if bytes.len() as u64 > limit {
        let name = path.file_name().map_or_else(String::new, |n| n.to_string_lossy().into_owned());
        return Err(output_error(dir, format!("{name} is larger than {limit} bytes")));
    }
    Ok(Some(bytes))
}

impl Manifest {
    /// The manifest of `shard` of `sweep` with these cells done; `cells_sha256` is filled in
    /// by [`write_outputs`].
    pub fn new(sweep: &Sweep, shard: super::Shard, rows: &Rows) -> Self {
        Self {
            format: FORMAT.to_owned(),
            sweep: sweep.name.clone(),
            sweep_file: sweep.file_name(),
            sweep_hash: sweep.hash().to_owned(),
            tool_version: env!("CARGO_PKG_VERSION").to_owned(),
            shard: shard.to_string(),
            total_cells: sweep.len(),
            shard_cells: shard.cell_count(sweep.len()),
            columns: sweep.columns(),
            done: rows.keys().copied().collect(),
            cells_sha256: String::new(),
            sweep_canonical: sweep.canonical().to_owned(),
        }
    }

    /// Pretty JSON with a trailing newline.
    ///
    /// # Errors
    /// [`ExperimentError::Serialise`] (not expected).
    pub fn to_json(&self) -> Result<String> {
        let mut s = serde_json::to_string_pretty(self).map_err(|e| ExperimentError::Serialise {
            what: "sweep manifest.json",
            reason: e.to_string(),
        })?;
        s.push('\n');
        Ok(s)
    }
}

fn output_error(dir: &Path, reason: String) -> ExperimentError {
    SweepError::Output { dir: dir.to_path_buf(), reason }.into()
}

/// Reads `DIR/manifest.json`; `None` if there is none.
///
/// # Errors
/// [`ExperimentError::Io`] if it cannot be read, [`SweepError::Output`] if it is not a
/// manifest of this format.
pub fn read_manifest(dir: &Path) -> Result<Option<Manifest>> {
    let path = dir.join(MANIFEST_JSON);
    let Some(bytes) = read_capped(&path, MAX_MANIFEST_BYTES, dir)? else { return Ok(None) };
    let m: Manifest = serde_json::from_slice(&bytes)
        .map_err(|e| output_error(dir, format!("{MANIFEST_JSON} is not a sweep manifest: {e}")))?;
    if m.format != FORMAT {
        return Err(output_error(
            dir,
            format!("{MANIFEST_JSON} has format `{}`, expected `{FORMAT}`", m.format),
        ));
    }
    Ok(Some(m))
}

/// Reads `DIR/cells.csv` with the expected `columns`; `None` if there is none.
///
/// # Errors
/// [`ExperimentError::Io`], or [`SweepError::Output`] for another header, a row of the wrong
/// length, a cell index that is not canonical (`01`, `+1`) or repeated, a status outside
/// [`STATUSES`].
pub fn read_cells(dir: &Path, columns: &[String]) -> Result<Option<Rows>> {
    Ok(read_cells_bytes(dir, columns)?.map(|(rows, _)| rows))
}

/// [`read_cells`] and the file's bytes.
fn read_cells_bytes(dir: &Path, columns: &[String]) -> Result<Option<(Rows, Vec<u8>)>> {
    let path = dir.join(CELLS_CSV);
    let Some(bytes) = read_capped(&path, MAX_CELLS_BYTES, dir)? else { return Ok(None) };
    let status_at = columns.iter().position(|c| c == "status");
    let reason_at = columns.iter().position(|c| c == "reason");
    let bad = |reason: String| output_error(dir, format!("{CELLS_CSV}: {reason}"));
    let mut r = csv::ReaderBuilder::new().has_headers(false).from_reader(bytes.as_slice());
    let mut records = r.records();
    let header = records
        .next()
        .ok_or_else(|| bad("empty file".to_owned()))?
        .map_err(|e| bad(e.to_string()))?;
    if header.iter().ne(columns.iter().map(String::as_str)) {
        return Err(bad(format!(
            "header `{}` is not the sweep's `{}`",
            header.iter().collect::<Vec<_>>().join(","),
            columns.join(",")
        )));
    }
    let mut rows = Rows::new();
    for rec in records {
        let rec = rec.map_err(|e| bad(e.to_string()))?;
        let fields: Vec<String> = rec.iter().map(str::to_owned).collect();
        let index: usize = fields
            .first()
            .and_then(|s| s.parse().ok().filter(|i: &usize| i.to_string() == *s))
            .ok_or_else(|| {
                bad(format!("row `{}` has no canonical cell index", fields.join(",")))
            })?;
        if let Some(status) = status_at.and_then(|i| fields.get(i)) {
            if !STATUSES.contains(&status.as_str()) {
                return Err(bad(format!(
                    "cell {index} has status `{status}`, not one of {}",
                    STATUSES.join(", ")
                )));
            }
            // A run that diverged or failed always says why.
            let reason = reason_at.and_then(|i| fields.get(i));
            if status != "ok" && reason.is_some_and(String::is_empty) {
                return Err(bad(format!("cell {index} has status `{status}` but no reason")));
            }
        }
        if rows.insert(index, fields).is_some() {
            return Err(bad(format!("cell {index} appears twice")));
        }
    }
    Ok(Some((rows, bytes)))
}

/// The bytes of `cells.csv`: the header and the rows by index.
///
/// # Errors
/// [`ExperimentError::Serialise`] if the CSV writer fails.
pub fn cells_csv(columns: &[String], rows: &Rows) -> Result<Vec<u8>> {
    let ser =
        |e: csv::Error| ExperimentError::Serialise { what: "cells.csv", reason: e.to_string() };
    let mut w = csv::Writer::from_writer(Vec::with_capacity(64 * (rows.len() + 1)));
    w.write_record(columns).map_err(ser)?;
    for row in rows.values() {
        w.write_record(row).map_err(ser)?;
    }
    w.into_inner()
        .map_err(|e| ExperimentError::Serialise { what: "cells.csv", reason: e.to_string() })
}

/// Writes `cells.csv`, then `manifest.json`, each atomically (a reader of the manifest finds
/// every cell it lists in the CSV).
///
/// # Errors
/// As [`cells_csv`] and [`crate::output::write_atomic`].
pub fn write_outputs(dir: &Path, manifest: &Manifest, rows: &Rows) -> Result<()> {
    let csv = cells_csv(&manifest.columns, rows)?;
    let manifest = Manifest { cells_sha256: sha256_hex(&csv), ..manifest.clone() };
    crate::output::write_atomic(&dir.join(CELLS_CSV), &csv)?;
    crate::output::write_atomic(&dir.join(MANIFEST_JSON), manifest.to_json()?.as_bytes())
}

/// A folder's manifest and rows, checked against each other.
#[derive(Debug, Clone, PartialEq)]
pub struct ShardOutput {
    /// The folder.
    pub dir: PathBuf,
    /// Its manifest.
    pub manifest: Manifest,
    /// Its rows.
    pub rows: Rows,
}

/// Reads a finished or partial shard folder for merging: the manifest, and `cells.csv`, whose
/// bytes must have the manifest's checksum and whose cells must be the manifest's `done`.
///
/// # Errors
/// [`SweepError::Output`] for a missing or inconsistent manifest or CSV.
pub fn read_shard(dir: &Path) -> Result<ShardOutput> {
    let manifest = read_manifest(dir)?
        .ok_or_else(|| output_error(dir, format!("no {MANIFEST_JSON}: not a sweep output")))?;
    let (rows, bytes) = read_cells_bytes(dir, &manifest.columns)?
        .ok_or_else(|| output_error(dir, format!("no {CELLS_CSV}")))?;
    let sum = sha256_hex(&bytes);
    if sum != manifest.cells_sha256 {
        return Err(output_error(
            dir,
            format!(
                "{CELLS_CSV} has checksum {sum}, {MANIFEST_JSON} records {}: the file was \
                 changed after the shard wrote it; rerun the shard",
                manifest.cells_sha256
            ),
        ));
    }
    if rows.keys().ne(manifest.done.iter()) {
        return Err(output_error(
            dir,
            format!(
                "{CELLS_CSV} holds {} cells, {MANIFEST_JSON} lists {} done: rerun the shard to \
                 repair it",
                rows.len(),
                manifest.done.len()
            ),
        ));
    }
    Ok(ShardOutput { dir: dir.to_path_buf(), manifest, rows })
}
