//! `furuta sweep merge`: joins shard folders into one, refusing overlaps, gaps and shards of
//! different sweep files. The merged folder is byte for byte what the unsharded run writes.
//!
//! Nothing is taken on trust: each shard's `cells.csv` must have the checksum its manifest
//! records, the manifest's canonical sweep must hash to its `sweep_hash`, and every row must
//! be the plan's (its canonical index, the labels and seed of that cell; a status of
//! [`super::output::STATUSES`]). The output folder is one of ours ([`crate::outdir::OwnedDir`]:
//! checked, locked, never a foreign folder's `cells.csv` overwritten).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::output::{self, Manifest, Rows, ShardOutput};
use super::{FORMAT, SweepError};
use crate::error::Result;

/// The part of a manifest's canonical sweep that fixes each cell's key fields.
#[derive(Debug, Deserialize)]
struct Plan {
    seeds: Vec<u64>,
    #[serde(default)]
    factor: Vec<PlanFactor>,
}

#[derive(Debug, Deserialize)]
struct PlanFactor {
    labels: Vec<String>,
}

impl Plan {
    /// The plan of a shard's manifest, after checking that it hashes to `sweep_hash`.
    fn of(shard: &ShardOutput) -> core::result::Result<Self, SweepError> {
        let bad = |reason: String| SweepError::Output { dir: shard.dir.clone(), reason };
        let m = &shard.manifest;
        let sum = output::sha256_hex(m.sweep_canonical.as_bytes());
        if sum != m.sweep_hash {
            return Err(bad(format!(
                "the manifest's canonical sweep hashes to {sum}, not its sweep_hash {}",
                m.sweep_hash
            )));
        }
        let plan: Plan = toml::from_str(&m.sweep_canonical)
            .map_err(|e| bad(format!("the manifest's canonical sweep does not parse: {e}")))?;
        if plan.seeds.is_empty() || plan.factor.iter().any(|f| f.labels.is_empty()) {
            return Err(bad("the manifest's canonical sweep has no cells".to_owned()));
        }
        Ok(plan)
    }

    /// The key fields of cell `index`: the index, the factors' labels, the seed.
    fn key(&self, index: usize) -> Option<Vec<String>> {
        let counts: Vec<usize> = self.factor.iter().map(|f| f.labels.len()).collect();
        let (levels, seed) = super::decompose(index, &counts, &self.seeds)?;
        let labels = self.factor.iter().zip(levels).map(|(f, l)| f.labels.get(l).cloned());
        std::iter::once(Some(index.to_string()))
            .chain(labels)
            .chain(std::iter::once(Some(seed.to_string())))
            .collect()
    }
}

/// What a merge did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MergeReport {
    /// Shard folders read.
    pub shards: usize,
    /// Cells written.
    pub cells: usize,
    /// Cells whose status is `failed`.
    pub failed: usize,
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
/// `1/1`). `out` may be one of `dirs`; it is checked before any shard is read, and locked
/// while it is written.
///
/// # Errors
/// [`SweepError::Mismatch`] for shards of different sweeps, [`SweepError::Overlap`] for a
/// cell in two shards, [`SweepError::Gap`] for cells in none, [`SweepError::Output`] for a
/// damaged or edited folder (checksum, a row that is not the plan's), an output folder that
/// is not ours or is locked, I/O errors.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<MergeReport> {
    crate::outdir::check_out(out)?;
    let shards: Vec<ShardOutput> =
        dirs.iter().map(|d| output::read_shard(d)).collect::<Result<_>>()?;
    let Some(first) = shards.first() else {
        return Err(SweepError::Output {
            dir: out.to_path_buf(),
            reason: "no shard folders to merge".to_owned(),
        }
        .into());
    };
    let plan = Plan::of(first)?;
    let status_at = first.manifest.columns.iter().position(|c| c == "status");
    let mut owner: BTreeMap<usize, &Path> = BTreeMap::new();
    let mut rows = Rows::new();
    let mut failed = 0;
    for s in &shards {
        check_same(first, s)?;
        if s.manifest.sweep_canonical != first.manifest.sweep_canonical {
            return Err(SweepError::Mismatch {
                dir: s.dir.clone(),
                field: "sweep_canonical",
                expected: first.manifest.sweep_hash.clone(),
                found: output::sha256_hex(s.manifest.sweep_canonical.as_bytes()),
                reference: first.dir.clone(),
            }
            .into());
        }
        let shard: super::Shard = s.manifest.shard.parse()?;
        for (&i, row) in &s.rows {
            let key = plan.key(i).filter(|_| shard.contains(i));
            let matches = key.as_ref().is_some_and(|k| row.get(..k.len()) == Some(k.as_slice()));
            if !matches {
                return Err(SweepError::Output {
                    dir: s.dir.clone(),
                    reason: format!(
                        "row of cell {i} (`{}`) is not the plan's (expected `{}` in shard {})",
                        row.join(","),
                        key.map_or_else(|| "no such cell".to_owned(), |k| k.join(",")),
                        s.manifest.shard
                    ),
                }
                .into());
            }
            failed +=
                usize::from(status_at.and_then(|c| row.get(c)).is_some_and(|x| x == "failed"));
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
    if plan.key(total).is_none() || plan.key(total + 1).is_some() {
        return Err(SweepError::Output {
            dir: first.dir.clone(),
            reason: format!("total_cells {total} is not the plan's cell count"),
        }
        .into());
    }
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
        cells_sha256: String::new(),
        sweep_canonical: m.sweep_canonical.clone(),
    };
    // Locked for the write (a shard still running into `out` holds it: refused).
    let owned = crate::outdir::OwnedDir::open(out)?;
    output::write_outputs(owned.path(), &manifest, &rows)?;
    Ok(MergeReport { shards: shards.len(), cells: total, failed })
}
