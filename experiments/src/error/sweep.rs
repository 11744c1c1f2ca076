//! The sweep module's errors, wrapped in [`crate::ExperimentError::Sweep`].

use std::path::PathBuf;

/// What can go wrong with a sweep file, a shard, its output folder or a merge.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SweepError {
    /// The sweep file is malformed (syntax, unknown key, wrong type, bad value).
    #[error("{}", crate::error::located(file, *line, *column, reason))]
    File {
        /// The sweep file.
        file: PathBuf,
        /// 1-based line (0 if unknown).
        line: usize,
        /// 1-based column (0 if unknown).
        column: usize,
        /// What is wrong.
        reason: String,
    },
    /// One cell's scenario is invalid (found when every cell is checked before running).
    #[error(
        "{}",
        crate::error::located(file, *line, *column, &format!("cell {index} ({levels}): {reason}"))
    )]
    Cell {
        /// The sweep file.
        file: PathBuf,
        /// 1-based line of the level (or template) responsible, 0 if unknown.
        line: usize,
        /// 1-based column, 0 if unknown.
        column: usize,
        /// The cell's 1-based index.
        index: usize,
        /// The cell's levels, `factor = level, …, seed = s`.
        levels: String,
        /// Why the scenario was rejected.
        reason: String,
    },
    /// The sweep has more cells than [`crate::sweep::MAX_CELLS`].
    #[error("{file}: the sweep has {cells} cells, more than the limit of {limit}")]
    TooLarge {
        /// The sweep file.
        file: PathBuf,
        /// Number of cells (saturated at `usize::MAX`).
        cells: usize,
        /// The limit.
        limit: usize,
    },
    /// A `--shard K/N` that is not `1 ≤ K ≤ N`.
    #[error("invalid shard `{shard}`: {reason}")]
    Shard {
        /// The text given.
        shard: String,
        /// Why it was rejected.
        reason: &'static str,
    },
    /// An output folder holds results that do not belong to this sweep or shard, or are
    /// damaged.
    #[error("{dir}: {reason}")]
    Output {
        /// The folder.
        dir: PathBuf,
        /// What does not match.
        reason: String,
    },
    /// Two shards of a merge hold the same cell.
    #[error("cell {cell} is in both {first} and {second}: the shards overlap")]
    Overlap {
        /// The cell's index.
        cell: usize,
        /// The first folder holding it.
        first: PathBuf,
        /// The second folder holding it.
        second: PathBuf,
    },
    /// The shards of a merge do not cover every cell.
    #[error(
        "{missing} of {total} cells are in no shard (first missing: {first_missing:?}); \
             run the missing shards or resume the incomplete ones"
    )]
    Gap {
        /// How many cells are missing.
        missing: usize,
        /// The sweep's cell count.
        total: usize,
        /// The first few missing indices.
        first_missing: Vec<usize>,
    },
    /// Shards of a merge come from different sweep files, tools or layouts.
    #[error(
        "{dir}: {field} is `{found}`, but {reference} has `{expected}`: \
             the shards are not of the same sweep"
    )]
    Mismatch {
        /// The folder that differs.
        dir: PathBuf,
        /// The manifest field.
        field: &'static str,
        /// The reference value (of the first folder).
        expected: String,
        /// This folder's value.
        found: String,
        /// The first folder.
        reference: PathBuf,
    },
    /// A cell's result could not be rendered as its row (a run that errs is not this error:
    /// it is a row with status `failed`).
    #[error("cell {index} (`{id}`) failed: {source}")]
    CellFailed {
        /// The cell's index.
        index: usize,
        /// The cell's scenario id.
        id: String,
        /// The scenario's error.
        source: Box<crate::ExperimentError>,
    },
}
