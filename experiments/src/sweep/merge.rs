//! `furuta sweep merge`: joins shard folders into one, refusing overlaps, gaps and shards of
//! different sweep files. The merged folder is byte for byte what the unsharded run writes.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::output::{self, Manifest, Rows, ShardOutput};
use super::{FORMAT, SweepError};
use crate::error::Result;

/// What a merge did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MergeReport {
    /// Shard folders read.
    pub shards: usize,
    /// Cells written.
    pub cells: usize,
}

fn check_same(
    reference: &ShardOutput,
    other: &ShardOutput,
) -> core::result::Result<(), SweepError> {
    let (a, b) = (&reference.manifest, &other.manifest);
    let fields: [(&'static str, String, String); 6] = [
        ("sweep_hash", a.sweep_hash.clone(), b.sweep_hash.clone()),
        ("sweep", a.sweep.clone(), b.sweep.clone()),
        ("total_cells", a.total_cells.to_string(), b.total_cells.to_string()),
        ("tool_version", a.tool_version.clone(), b.tool_version.clone()),
        ("columns", a.columns.join(","), b.columns.join(",")),
        ("sweep_file", a.sweep_file.clone(), b.sweep_file.clone()),
    ];
    for (field, expected, found) in fields {
        if expected != found {
            return Err(SweepError::Mismatch {
                dir: other.dir.clone(),
                field,
                expected,
                found,
                reference: reference.dir.clone(),
            });
        }
    }
    Ok(())
}

/// Merges the shard folders `dirs` into `out` (`cells.csv` and `manifest.json` with shard
/// `1/1`). `out` may be one of `dirs`.
///
/// # Errors
/// [`SweepError::Mismatch`] for shards of different sweeps, [`SweepError::Overlap`] for a
/// cell in two shards, [`SweepError::Gap`] for cells in none, [`SweepError::Output`] for a
/// damaged folder, I/O errors.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<MergeReport> {
    let shards: Vec<ShardOutput> =
        dirs.iter().map(|d| output::read_shard(d)).collect::<Result<_>>()?;
    let Some(first) = shards.first() else {
        return Err(SweepError::Output {
            dir: out.to_path_buf(),
            reason: "no shard folders to merge".to_owned(),
        }
        .into());
    };
    let mut owner: BTreeMap<usize, &Path> = BTreeMap::new();
    let mut rows = Rows::new();
    for s in &shards {
        check_same(first, s)?;
        for (&i, row) in &s.rows {
            if let Some(prev) = owner.insert(i, &s.dir) {
                return Err(SweepError::Overlap {
                    cell: i,
                    first: prev.to_path_buf(),
                    second: s.dir.clone(),
                }
                .into());
            }
            rows.insert(i, row.clone());
        }
    }
    let total = first.manifest.total_cells;
    let missing: Vec<usize> = (1..=total).filter(|i| !rows.contains_key(i)).collect();
    if !missing.is_empty() || rows.len() != total {
        return Err(SweepError::Gap {
            missing: missing.len(),
            total,
            first_missing: missing.into_iter().take(8).collect(),
        }
        .into());
    }
    let m = &first.manifest;
    let manifest = Manifest {
        format: FORMAT.to_owned(),
        sweep: m.sweep.clone(),
        sweep_file: m.sweep_file.clone(),
        sweep_hash: m.sweep_hash.clone(),
        tool_version: m.tool_version.clone(),
        shard: super::Shard::ALL.to_string(),
        total_cells: total,
        shard_cells: total,
        columns: m.columns.clone(),
        done: rows.keys().copied().collect(),
    };
    output::write_outputs(out, &manifest, &rows)?;
    Ok(MergeReport { shards: shards.len(), cells: total })
}
