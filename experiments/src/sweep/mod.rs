//! Declarative sweeps (issue 17): a TOML file names a scenario template, factors with their
//! levels, seeds and the outputs to collect; `furuta sweep plan | run | merge` expands it into
//! cells, runs any shard `K/N` of them (resumable), and joins the shards. The library part
//! needs no feature; `parallel` runs a shard's cells on rayon's threads (the bytes do not
//! depend on it), `cli` adds the subcommand and a progress bar on terminals. The distributed
//! engine is the batch scheduler: `slurm/sweep.sbatch` runs one shard per array task,
//! `slurm/submit.sh` adds the dependent merge job (experiments README, "Sweeps on a
//! cluster").
//!
//! # The sweep file
//!
//! ```toml
//! [sweep]
//! name = "lab-methods"              # [A-Za-z0-9_-]+; the cells' scenario ids are NAME-cellNNNN
//! description = "five lab methods"  # free text, not part of the hash
//! seeds = { first = 1, count = 8 }  # or seeds = [1, 2, 3]; default: the template's seed
//! horizon = 20.0                    # optional: overrides the template's `horizon`
//! identification_horizon = 20.0     # optional: overrides `identification_horizon`
//! outputs = ["status", "J", "identified.sigma0"]   # default ["status", "J"]
//!
//! [template]
//! scenario = "lab-none-pos"         # a registry id; other keys here replace the spec's
//!                                   # top-level fields whole. Without `scenario`, the
//!                                   # table is an inline scenario (as in `furuta run --config`).
//!
//! [[factor]]
//! name = "method"                   # the CSV column
//! path = "compensator"              # dotted path into the scenario's TOML; `a.b[2]` indexes
//! levels = [{ kind = "none" }, { kind = "pi", ki = 60.0 }]   # numbers, strings or tables
//! labels = ["none", "pi"]           # optional: CSV text of each level (default: the level)
//! ```
//!
//! Every table rejects unknown keys; errors name the file, line and column. A level replaces
//! the value at its path whole (intermediate tables are created). The paths `id` and `seed`
//! are the sweep's own, `horizon` / `identification_horizon` cannot be a factor and an
//! override at once.
//!
//! # Cells
//!
//! The cells are the full factorial product, in a documented, stable order: factors in file
//! order (the first varies slowest), levels in file order, the seed innermost. Cell `i`
//! (1-based) has the id `NAME-cellNNNN` (at least four digits), which is also its
//! scenario's `id`. Every cell's scenario is built and validated (as `furuta run --config`
//! would) before any runs; a sweep over [`MAX_CELLS`] cells is rejected.
//!
//! # Outputs
//!
//! `DIR/cells.csv`: header `cell,<factor names…>,seed,<outputs…>`, then `status` and `reason`
//! where the outputs do not list them ([`ALWAYS_COLUMNS`]); one row per cell, sorted by cell
//! index; numbers in Rust's shortest round-trip formatting, a missing value (`J` of a
//! diverged run, an identified parameter the method has not) empty. A cell whose run fails
//! (an error, not a divergence: e.g. a design that cannot be solved along the reference) is a
//! row with status `failed`, the error in `reason` and the other outputs empty; the shard goes
//! on with the other cells, and a rerun takes the failed row as done (the failure is
//! deterministic). `DIR/manifest.json`
//! ([`Manifest`]): the sweep's name, file name and hash (SHA-256 of the canonical TOML of the
//! resolved sweep: the template expanded from the registry, the factors, seeds, horizons and
//! outputs; not comments, layout or the description), the tool version, the shard, the
//! total, the cell indices done, the SHA-256 of the `cells.csv` written with it and the
//! canonical TOML itself (so a merge can check every row against the plan without the sweep
//! file). Factor names cannot be columns of `cells.csv` (`cell`, `seed`, `status`, `reason`,
//! any output: [`is_reserved_column`]); the cell count is computed, and a sweep over
//! [`MAX_CELLS`] refused, before any level is looked at. The output folder follows
//! [`crate::outdir`]'s discipline (ours by marker, locked for the whole shard run: a second
//! shard into the same folder is refused). Both are written atomically and checkpointed while the
//! shard runs (`cells.csv` first), so a killed shard resumes where it stopped: a rerun
//! takes the rows of `cells.csv` as done (after checking them against the plan) and runs the
//! rest. A folder of another sweep (a changed file: another hash), another shard or another
//! tool version is refused.

pub mod merge;
pub mod output;
pub mod run;

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use toml::{Spanned, Table, Value};

pub use crate::error::sweep::SweepError;
pub use output::{Manifest, read_cells, read_manifest};
pub use run::{RunOptions, RunReport, Shard, run_shard};

use crate::config::line_column;
use crate::error::{ExperimentError, Result};
use crate::spec::ScenarioSpec;

/// The largest sweep accepted (cells).
pub const MAX_CELLS: usize = 100_000;

/// The most factors a sweep may have (17 factors of two levels already exceed
/// [`MAX_CELLS`]).
pub const MAX_FACTORS: usize = 64;

/// The format tag of a manifest.
pub const FORMAT: &str = "furuta-sweep/2";

/// The outputs a sweep may collect, besides `identified.NAME` (fields of
/// [`crate::result::ScenarioSummary`]; its `wall_time_s` is not deterministic and not offered).
pub const OUTPUTS: [&str; 9] =
    ["id", "status", "J", "diverged_at", "reason", "seed", "sample_period", "horizon", "samples"];

/// The result columns every `cells.csv` has, listed as outputs or not
/// ([`Sweep::result_columns`]).
pub const ALWAYS_COLUMNS: [&str; 2] = ["status", "reason"];

/// Column names a factor cannot have: `cell`, `seed`, every output a sweep may collect and
/// the columns every `cells.csv` has (a factor `status` would duplicate the column and hide
/// failed cells).
pub fn is_reserved_column(name: &str) -> bool {
    name == "cell" || name == "seed" || OUTPUTS.contains(&name) || ALWAYS_COLUMNS.contains(&name)
}

/// The default outputs.
pub const DEFAULT_OUTPUTS: [&str; 2] = ["status", "J"];

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    sweep: RawHeader,
    template: Spanned<Table>,
    #[serde(default)]
    factor: Vec<RawFactor>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawHeader {
    name: Spanned<String>,
    #[serde(default)]
    description: String,
    #[serde(default)]
    seeds: Option<Spanned<Value>>,
    #[serde(default)]
    horizon: Option<Spanned<f64>>,
    #[serde(default)]
    identification_horizon: Option<Spanned<f64>>,
    #[serde(default)]
    outputs: Option<Vec<Spanned<String>>>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFactor {
    name: Spanned<String>,
    path: Spanned<String>,
    levels: Spanned<Vec<Spanned<Value>>>,
    #[serde(default)]
    labels: Option<Spanned<Vec<String>>>,
}

/// One step of a factor's path: a key, optionally followed by array indices.
#[derive(Debug, Clone, PartialEq, Eq)]
struct Step {
    key: String,
    indices: Vec<usize>,
}

/// A factor: a path into the scenario and its levels.
#[derive(Debug, Clone, PartialEq)]
pub struct Factor {
    /// The factor's name (its CSV column).
    pub name: String,
    /// The dotted path, as written.
    pub path: String,
    steps: Vec<Step>,
    /// The levels, in file order.
    pub levels: Vec<Value>,
    /// The CSV text of each level.
    pub labels: Vec<String>,
    /// `(line, column)` of each level in the sweep file.
    spans: Vec<(usize, usize)>,
}

/// One cell of a sweep.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Cell {
    /// 1-based index in the documented order.
    pub index: usize,
    /// `NAME-cellNNNN`, also the id of the cell's scenario.
    pub id: String,
    /// The level index of each factor, in factor order.
    pub levels: Vec<usize>,
    /// The noise seed.
    pub seed: u64,
}

/// A parsed, checked sweep file.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    /// The file it was read from (for messages; its name goes into the manifest).
    pub file: PathBuf,
    /// `[sweep] name`.
    pub name: String,
    /// `[sweep] description`.
    pub description: String,
    /// The scenario template as a TOML table (registry scenarios expanded).
    pub template: Table,
    /// The factors, in file order.
    pub factors: Vec<Factor>,
    /// The seeds, in order.
    pub seeds: Vec<u64>,
    /// Override of every cell's `horizon`.
    pub horizon: Option<f64>,
    /// Override of every cell's `identification_horizon`.
    pub identification_horizon: Option<f64>,
    /// The outputs collected per cell.
    pub outputs: Vec<String>,
    template_at: (usize, usize),
    /// Byte offsets of the keys written in the file's `[template]`, by dotted path.
    template_keys: Vec<(String, (usize, usize))>,
    canonical: String,
    hash: String,
    total: usize,
}

/// The hashed, canonical form of a sweep.
#[derive(Serialize)]
struct Canonical<'a> {
    format: &'static str,
    name: &'a str,
    seeds: &'a [u64],
    horizon: Option<f64>,
    identification_horizon: Option<f64>,
    outputs: &'a [String],
    template: &'a Table,
    factor: Vec<CanonicalFactor<'a>>,
}

#[derive(Serialize)]
struct CanonicalFactor<'a> {
    name: &'a str,
    path: &'a str,
    labels: &'a [String],
    levels: &'a [Value],
}

fn is_name(s: &str) -> bool {
    !s.is_empty() && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
}

fn parse_path(path: &str) -> Option<Vec<Step>> {
    let mut steps = Vec::new();
    for part in path.split('.') {
        let (key, mut rest) = match part.find('[') {
            Some(i) => (part.get(..i)?, part.get(i..)?),
            None => (part, ""),
        };
        if !is_name(key) {
            return None;
        }
        let mut indices = Vec::new();
        while !rest.is_empty() {
            let close = rest.find(']')?;
            let number = rest.get(1..close)?;
            if !rest.starts_with('[') {
                return None;
            }
            indices.push(number.parse().ok()?);
            rest = rest.get(close + 1..)?;
        }
        steps.push(Step { key: key.to_owned(), indices });
    }
    Some(steps)
}

/// Replaces the value at `steps` in `table` by `value`, creating missing tables.
fn set_path(table: &mut Table, steps: &[Step], value: Value) -> core::result::Result<(), String> {
    let Some((last, init)) = steps.split_last() else {
        return Err("empty path".to_owned());
    };
    let mut here = table;
    for step in init {
        let entry = here.entry(step.key.clone()).or_insert_with(|| Value::Table(Table::new()));
        let target = descend(entry, step)?;
        here = match target {
            Value::Table(t) => t,
            other => {
                return Err(format!("`{}` is a {}, not a table", step.key, other.type_str()));
            }
        };
    }
    if last.indices.is_empty() {
        here.insert(last.key.clone(), value);
        return Ok(());
    }
    let entry = here
        .get_mut(&last.key)
        .ok_or_else(|| format!("`{}` is not in the scenario, so it cannot be indexed", last.key))?;
    *descend(entry, last)? = value;
    Ok(())
}

fn descend<'v>(mut v: &'v mut Value, step: &Step) -> core::result::Result<&'v mut Value, String> {
    for &i in &step.indices {
        v = match v {
            Value::Array(a) => {
                let len = a.len();
                a.get_mut(i).ok_or_else(|| {
                    format!("index {i} is out of range: `{}` has {len} elements", step.key)
                })?
            }
            other => return Err(format!("`{}` is a {}, not an array", step.key, other.type_str())),
        };
    }
    Ok(v)
}

/// The CSV text of a level: numbers in shortest round-trip form, strings as they are, tables
/// and arrays as inline TOML.
fn level_label(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        Value::Integer(i) => i.to_string(),
        Value::Float(x) => x.to_string(),
        Value::Boolean(b) => b.to_string(),
        other => other.to_string(),
    }
}

impl Sweep {
    /// Reads and checks a sweep file.
    ///
    /// # Errors
    /// [`ExperimentError::Io`] if it cannot be read, else as [`Sweep::parse`].
    pub fn load(path: &Path) -> Result<Self> {
        let text = crate::config::read_capped(path)?;
        Self::parse(&text, path)
    }

    /// Parses a sweep from TOML text; `file` names it in messages and the manifest. Checks the
    /// structure, the size limit and every factor level against the template; the cells'
    /// scenarios are checked by [`Sweep::validate`].
    ///
    /// # Errors
    /// [`SweepError::File`] with line and column, or [`SweepError::TooLarge`].
    pub fn parse(text: &str, file: &Path) -> Result<Self> {
        let err = |at: Option<std::ops::Range<usize>>, reason: String| -> ExperimentError {
            let (line, column) = at.map_or((0, 0), |s| line_column(text, s.start));
            SweepError::File { file: file.to_path_buf(), line, column, reason }.into()
        };
        if text.len() > crate::config::MAX_CONFIG_BYTES {
            return Err(err(
                None,
                format!("file larger than {} bytes", crate::config::MAX_CONFIG_BYTES),
            ));
        }
        let raw: RawFile =
            toml::from_str(text).map_err(|e| err(e.span(), e.message().trim().to_owned()))?;
        if raw.factor.len() > MAX_FACTORS {
            return Err(err(
                None,
                format!("{} factors: more than the limit of {MAX_FACTORS}", raw.factor.len()),
            ));
        }
        // Cells counted before any level is looked at (labels, spans, scenarios): a factor of
        // 200 000 levels is refused at once.
        let seed_count = match raw.sweep.seeds.as_ref().map(Spanned::get_ref) {
            Some(Value::Array(a)) => a.len(),
            _ => 1, // `{ first, count }` checks its count against the limit itself
        };
        let total = raw
            .factor
            .iter()
            .map(|f| f.levels.get_ref().len())
            .chain(std::iter::once(seed_count))
            .try_fold(1usize, usize::checked_mul)
            .unwrap_or(usize::MAX);
        if total > MAX_CELLS {
            return Err(SweepError::TooLarge {
                file: file.to_path_buf(),
                cells: total,
                limit: MAX_CELLS,
            }
            .into());
        }
        let lines = crate::config::LineIndex::new(text);
        let name = raw.sweep.name.get_ref().clone();
        if !is_name(&name) {
            return Err(err(
                Some(raw.sweep.name.span()),
                format!("sweep name `{name}` must be non-empty and of [A-Za-z0-9_-] only"),
            ));
        }
        let template_span = raw.template.span();
        let template_at = lines.at(template_span.start);
        let template_keys = template_key_positions(text, &lines);
        let template = resolve_template(raw.template.into_inner()).map_err(|reason| {
            err(Some(scenario_key(text, template_span.clone()).unwrap_or(template_span)), reason)
        })?;
        let seeds = match &raw.sweep.seeds {
            None => vec![match template.get("seed") {
                Some(Value::Integer(s)) => u64::try_from(*s).unwrap_or(0),
                _ => 0,
            }],
            Some(s) => parse_seeds(s.get_ref()).map_err(|reason| err(Some(s.span()), reason))?,
        };
        let outputs: Vec<String> = match &raw.sweep.outputs {
            None => DEFAULT_OUTPUTS.iter().map(|s| (*s).to_owned()).collect(),
            Some(list) => {
                let mut out = Vec::new();
                for o in list {
                    let name = o.get_ref();
                    let ok = OUTPUTS.contains(&name.as_str())
                        || name.strip_prefix("identified.").is_some_and(is_name);
                    if !ok {
                        return Err(err(
                            Some(o.span()),
                            format!(
                                "unknown output `{name}`: expected one of {} or identified.NAME",
                                OUTPUTS.join(", ")
                            ),
                        ));
                    }
                    if out.contains(name) {
                        return Err(err(Some(o.span()), format!("output `{name}` is repeated")));
                    }
                    out.push(name.clone());
                }
                out
            }
        };
        for (value, what) in [
            (&raw.sweep.horizon, "horizon"),
            (&raw.sweep.identification_horizon, "identification_horizon"),
        ] {
            if let Some(h) = value {
                let x = *h.get_ref();
                if !(x.is_finite() && x > 0.0) {
                    return Err(err(Some(h.span()), format!("{what} {x} must be finite and > 0")));
                }
            }
        }
        let mut factors: Vec<Factor> = Vec::new();
        for f in raw.factor {
            let fname = f.name.get_ref().clone();
            let reserved = is_reserved_column(&fname);
            if !is_name(&fname) || reserved || factors.iter().any(|g| g.name == fname) {
                return Err(err(
                    Some(f.name.span()),
                    format!(
                        "factor name `{fname}` must be of [A-Za-z0-9_-], unique, and not a \
                         column of cells.csv (`cell`, `seed`, `status`, `reason` or an output: \
                         {})",
                        OUTPUTS.join(", ")
                    ),
                ));
            }
            let path = f.path.get_ref().clone();
            let steps = parse_path(&path).ok_or_else(|| {
                err(
                    Some(f.path.span()),
                    format!("path `{path}` is not of the form key.key[index]…"),
                )
            })?;
            let first = steps.first().map(|s| s.key.as_str()).unwrap_or_default();
            let clash = match first {
                "id" | "seed" => Some("is set by the sweep"),
                "horizon" if raw.sweep.horizon.is_some() => Some("is set by [sweep] horizon"),
                "identification_horizon" if raw.sweep.identification_horizon.is_some() => {
                    Some("is set by [sweep] identification_horizon")
                }
                _ => None,
            };
            if let Some(why) = clash {
                return Err(err(Some(f.path.span()), format!("path `{path}`: `{first}` {why}")));
            }
            if factors.iter().any(|g| g.path == path) {
                return Err(err(Some(f.path.span()), format!("path `{path}` is repeated")));
            }
            let levels_span = f.levels.span();
            let levels: Vec<Spanned<Value>> = f.levels.into_inner();
            if levels.is_empty() {
                return Err(err(Some(levels_span), format!("factor `{fname}` has no levels")));
            }
            let spans: Vec<(usize, usize)> =
                levels.iter().map(|l| lines.at(l.span().start)).collect();
            let values: Vec<Value> = levels.into_iter().map(Spanned::into_inner).collect();
            let labels = match f.labels {
                None => values.iter().map(level_label).collect(),
                Some(l) => {
                    if l.get_ref().len() != values.len() {
                        return Err(err(
                            Some(l.span()),
                            format!(
                                "factor `{fname}` has {} labels for {} levels",
                                l.get_ref().len(),
                                values.len()
                            ),
                        ));
                    }
                    l.into_inner()
                }
            };
            let mut seen = std::collections::BTreeSet::new();
            for (i, label) in labels.iter().enumerate() {
                if !seen.insert(label.as_str()) {
                    let (line, column) = spans.get(i).copied().unwrap_or((0, 0));
                    return Err(SweepError::File {
                        file: file.to_path_buf(),
                        line,
                        column,
                        reason: format!("factor `{fname}`: level `{label}` is repeated"),
                    }
                    .into());
                }
            }
            factors.push(Factor { name: fname, path, steps, levels: values, labels, spans });
        }
        let total = factors
            .iter()
            .map(|f| f.levels.len())
            .chain(std::iter::once(seeds.len()))
            .try_fold(1usize, usize::checked_mul)
            .unwrap_or(usize::MAX);
        if total > MAX_CELLS {
            return Err(SweepError::TooLarge {
                file: file.to_path_buf(),
                cells: total,
                limit: MAX_CELLS,
            }
            .into());
        }
        let mut sweep = Self {
            file: file.to_path_buf(),
            name,
            description: raw.sweep.description,
            template,
            factors,
            seeds,
            horizon: raw.sweep.horizon.map(Spanned::into_inner),
            identification_horizon: raw.sweep.identification_horizon.map(Spanned::into_inner),
            outputs,
            template_at,
            template_keys,
            canonical: String::new(),
            hash: String::new(),
            total,
        };
        sweep.canonical = sweep.canonical_toml()?;
        sweep.hash = output::sha256_hex(sweep.canonical.as_bytes());
        sweep.check_levels()?;
        Ok(sweep)
    }

    fn canonical_toml(&self) -> Result<String> {
        let canonical = Canonical {
            format: FORMAT,
            name: &self.name,
            seeds: &self.seeds,
            horizon: self.horizon,
            identification_horizon: self.identification_horizon,
            outputs: &self.outputs,
            template: &self.template,
            factor: self
                .factors
                .iter()
                .map(|f| CanonicalFactor {
                    name: &f.name,
                    path: &f.path,
                    labels: &f.labels,
                    levels: &f.levels,
                })
                .collect(),
        };
        toml::to_string(&canonical).map_err(|e| ExperimentError::Serialise {
            what: "canonical sweep TOML",
            reason: e.to_string(),
        })
    }

    /// The canonical TOML whose SHA-256 is [`Sweep::hash`] (see the module docs).
    pub fn canonical(&self) -> &str {
        &self.canonical
    }

    /// The sweep's hash, `sha256:<hex>` of its canonical TOML (see the module docs).
    pub fn hash(&self) -> &str {
        &self.hash
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.total
    }

    /// Whether the sweep has no cells (never: every factor has a level and there is a seed).
    pub fn is_empty(&self) -> bool {
        self.total == 0
    }

    /// The sweep file's name without its folder (what the manifest records).
    pub fn file_name(&self) -> String {
        self.file.file_name().map_or_else(String::new, |n| n.to_string_lossy().into_owned())
    }

    /// The CSV columns: `cell`, the factors, `seed`, the [`Sweep::result_columns`].
    pub fn columns(&self) -> Vec<String> {
        std::iter::once("cell".to_owned())
            .chain(self.factors.iter().map(|f| f.name.clone()))
            .chain(std::iter::once("seed".to_owned()))
            .chain(self.result_columns())
            .collect()
    }

    /// The columns of a cell's result: the outputs, then `status` and `reason` where the
    /// outputs do not list them (so that a failed cell always says so, and why).
    pub fn result_columns(&self) -> Vec<String> {
        let mut out = self.outputs.clone();
        for always in ALWAYS_COLUMNS {
            if !out.iter().any(|o| o == always) {
                out.push(always.to_owned());
            }
        }
        out
    }

    /// Cell `index` (1-based), or `None` past the end.
    pub fn cell(&self, index: usize) -> Option<Cell> {
        let counts: Vec<usize> = self.factors.iter().map(|f| f.levels.len()).collect();
        let (levels, seed) = decompose(index, &counts, &self.seeds)?;
        let width = self.total.to_string().len().max(4);
        Some(Cell { index, id: format!("{}-cell{index:0width$}", self.name), levels, seed })
    }

    /// Every cell, in order.
    pub fn cells(&self) -> impl Iterator<Item = Cell> + '_ {
        (1..=self.total).filter_map(|i| self.cell(i))
    }

    /// The CSV fields that identify `cell`: index, the factors' labels, the seed.
    pub fn key_fields(&self, cell: &Cell) -> Vec<String> {
        std::iter::once(cell.index.to_string())
            .chain(
                self.factors
                    .iter()
                    .zip(&cell.levels)
                    .map(|(f, &l)| f.labels.get(l).cloned().unwrap_or_default()),
            )
            .chain(std::iter::once(cell.seed.to_string()))
            .collect()
    }

    /// `factor = label, …, seed = s` of a cell, for messages.
    pub fn describe(&self, cell: &Cell) -> String {
        self.factors
            .iter()
            .zip(&cell.levels)
            .map(|(f, &l)| format!("{} = {}", f.name, f.labels.get(l).map_or("?", String::as_str)))
            .chain(std::iter::once(format!("seed = {}", cell.seed)))
            .collect::<Vec<_>>()
            .join(", ")
    }

    fn table_with(&self, sets: &[(usize, usize)], cell: &Cell) -> Result<Table> {
        let mut t = self.template.clone();
        for &(fi, li) in sets {
            let (Some(f), Some(level)) =
                (self.factors.get(fi), self.factors.get(fi).and_then(|f| f.levels.get(li)))
            else {
                continue;
            };
            set_path(&mut t, &f.steps, level.clone()).map_err(|reason| {
                let (line, column) = f.spans.get(li).copied().unwrap_or((0, 0));
                SweepError::Cell {
                    file: self.file.clone(),
                    line,
                    column,
                    index: cell.index,
                    levels: self.describe(cell),
                    reason: format!("factor `{}` path `{}`: {reason}", f.name, f.path),
                }
            })?;
        }
        t.insert("id".to_owned(), Value::String(cell.id.clone()));
        let seed = i64::try_from(cell.seed).unwrap_or(i64::MAX);
        t.insert("seed".to_owned(), Value::Integer(seed));
        if let Some(h) = self.horizon {
            t.insert("horizon".to_owned(), Value::Float(h));
        }
        if let Some(h) = self.identification_horizon {
            t.insert("identification_horizon".to_owned(), Value::Float(h));
        }
        Ok(t)
    }

    fn spec_of(&self, table: &Table, cell: &Cell, at: (usize, usize)) -> Result<ScenarioSpec> {
        let fail = |at: (usize, usize), reason: String| -> ExperimentError {
            SweepError::Cell {
                file: self.file.clone(),
                line: at.0,
                column: at.1,
                index: cell.index,
                levels: self.describe(cell),
                reason,
            }
            .into()
        };
        let text = toml::to_string(table).map_err(|e| fail(at, e.to_string()))?;
        crate::config::parse(&text, Path::new(&cell.id)).map_err(|e| match e {
            ExperimentError::Config { reason, line, column, .. } => {
                // The key the scenario's check names, where the sweep file writes it (an
                // unknown template key at its own line, not at the `[template]` header).
                // A key a factor's level wrote stays at the level.
                let key = crate::config::key_at(&text, line, column).filter(|k| {
                    !self
                        .factors
                        .iter()
                        .any(|f| k == &f.path || k.starts_with(&format!("{}.", f.path)))
                });
                let here = key
                    .and_then(|k| {
                        self.template_keys.iter().find(|(p, _)| *p == k).map(|(_, at)| *at)
                    })
                    .unwrap_or(at);
                fail(here, reason)
            }
            other => fail(at, other.to_string()),
        })
    }

    /// The scenario of `cell`: the template with the cell's levels, id, seed and horizons.
    ///
    /// # Errors
    /// [`SweepError::Cell`] if the scenario is invalid.
    pub fn cell_spec(&self, cell: &Cell) -> Result<ScenarioSpec> {
        let sets: Vec<(usize, usize)> = cell.levels.iter().copied().enumerate().collect();
        let table = self.table_with(&sets, cell)?;
        self.spec_of(&table, cell, self.template_at)
    }

    /// Each level alone on the template (the first cell's other levels): reports a bad level
    /// at its own line and column.
    fn check_levels(&self) -> Result<()> {
        let Some(first) = self.cell(1) else { return Ok(()) };
        for (fi, f) in self.factors.iter().enumerate() {
            for li in 0..f.levels.len() {
                let mut cell = first.clone();
                if let Some(slot) = cell.levels.get_mut(fi) {
                    *slot = li;
                }
                let sets: Vec<(usize, usize)> = cell.levels.iter().copied().enumerate().collect();
                let table = self.table_with(&sets, &cell)?;
                let at = f.spans.get(li).copied().unwrap_or((0, 0));
                self.spec_of(&table, &cell, at).map_err(|e| match e {
                    ExperimentError::Sweep(SweepError::Cell {
                        file, line, column, reason, ..
                    }) => ExperimentError::Sweep(SweepError::File {
                        file,
                        line,
                        column,
                        reason: format!(
                            "factor `{}` level `{}` (path `{}`): {reason}",
                            f.name,
                            f.labels.get(li).map_or("?", String::as_str),
                            f.path
                        ),
                    }),
                    other => other,
                })?;
            }
        }
        Ok(())
    }

    /// Builds and validates every cell's scenario (before any runs).
    ///
    /// # Errors
    /// The first invalid cell, as [`SweepError::Cell`].
    pub fn validate(&self) -> Result<()> {
        for cell in self.cells() {
            self.cell_spec(&cell)?;
        }
        Ok(())
    }

    /// The plan as CSV: `cell,id,<factors…>,seed`, one row per cell.
    ///
    /// # Errors
    /// [`ExperimentError::Serialise`] if the CSV writer fails.
    pub fn plan_csv(&self) -> Result<Vec<u8>> {
        let ser = |e: csv::Error| ExperimentError::Serialise {
            what: "sweep plan CSV",
            reason: e.to_string(),
        };
        let mut w = csv::Writer::from_writer(Vec::new());
        let header: Vec<String> = ["cell".to_owned(), "id".to_owned()]
            .into_iter()
            .chain(self.factors.iter().map(|f| f.name.clone()))
            .chain(std::iter::once("seed".to_owned()))
            .collect();
        w.write_record(&header).map_err(ser)?;
        for cell in self.cells() {
            let mut row = self.key_fields(&cell);
            row.insert(1, cell.id.clone());
            w.write_record(&row).map_err(ser)?;
        }
        w.into_inner().map_err(|e| ExperimentError::Serialise {
            what: "sweep plan CSV",
            reason: e.to_string(),
        })
    }
}

/// `(levels, seed)` of cell `index` (1-based) of a plan with these level counts and seeds, in
/// the documented order (the first factor slowest, the seed innermost); `None` past the end.
pub(crate) fn decompose(
    index: usize,
    level_counts: &[usize],
    seeds: &[u64],
) -> Option<(Vec<usize>, u64)> {
    let total = level_counts
        .iter()
        .chain(std::iter::once(&seeds.len()))
        .try_fold(1usize, |a, &b| a.checked_mul(b))?;
    if index == 0 || index > total {
        return None;
    }
    let mut rest = index - 1;
    let seed = *seeds.get(rest % seeds.len())?;
    rest /= seeds.len();
    let mut levels = vec![0; level_counts.len()];
    for (slot, &n) in levels.iter_mut().zip(level_counts).rev() {
        *slot = rest % n;
        rest /= n;
    }
    Some((levels, seed))
}

/// The keys written in the file's `[template]` table, by dotted path, with their position.
fn template_key_positions(
    text: &str,
    lines: &crate::config::LineIndex,
) -> Vec<(String, (usize, usize))> {
    let Ok(doc) = toml::de::DeTable::parse(text) else { return Vec::new() };
    let Some(template) = doc.get_ref().get("template") else { return Vec::new() };
    let toml::de::DeValue::Table(t) = template.get_ref() else { return Vec::new() };
    crate::config::key_offsets(t).into_iter().map(|(p, at)| (p, lines.at(at))).collect()
}

/// The span of the `scenario = …` value of the template table starting at `span`, if it is
/// written there.
fn scenario_key(text: &str, span: std::ops::Range<usize>) -> Option<std::ops::Range<usize>> {
    let body = text.get(span.start..)?;
    let mut offset = span.start;
    for (n, line) in body.split_inclusive('\n').enumerate() {
        let trimmed = line.trim_start();
        if n > 0 && trimmed.starts_with('[') {
            break;
        }
        if let Some(rest) = trimmed.strip_prefix("scenario") {
            if let Some(value) = rest.trim_start().strip_prefix('=') {
                let start = offset + line.len() - value.trim_start().len();
                return Some(start..start + 1);
            }
        }
        offset += line.len();
    }
    None
}

fn resolve_template(mut t: Table) -> core::result::Result<Table, String> {
    let Some(id) = t.remove("scenario") else { return Ok(t) };
    let Value::String(id) = id else {
        return Err("`scenario` must be a registry id (a string)".to_owned());
    };
    let spec = crate::registry::find(&id).map_err(|e| e.to_string())?;
    let text = crate::config::to_toml(&spec).map_err(|e| e.to_string())?;
    let mut base: Table = toml::from_str(&text).map_err(|e| e.to_string())?;
    for (k, v) in t {
        base.insert(k, v);
    }
    Ok(base)
}

fn parse_seeds(v: &Value) -> core::result::Result<Vec<u64>, String> {
    let one = |x: &Value| match x {
        Value::Integer(i) => u64::try_from(*i).map_err(|_| format!("seed {i} is negative")),
        other => Err(format!("a seed must be an integer, not a {}", other.type_str())),
    };
    let seeds: Vec<u64> = match v {
        Value::Array(a) => a.iter().map(one).collect::<core::result::Result<_, _>>()?,
        Value::Table(t) => {
            if let Some(k) = t.keys().find(|k| *k != "first" && *k != "count") {
                return Err(format!("unknown key `{k}` in seeds: expected `first` and `count`"));
            }
            let first = t.get("first").map_or(Ok(0), one)?;
            let count =
                t.get("count").ok_or_else(|| "seeds needs `count`".to_owned()).and_then(one)?;
            let count = usize::try_from(count).unwrap_or(usize::MAX);
            if count > MAX_CELLS {
                return Err(format!("{count} seeds: more than the limit of {MAX_CELLS} cells"));
            }
            (0..count as u64)
                .map(|i| first.checked_add(i).ok_or_else(|| "seeds overflow u64".to_owned()))
                .collect::<core::result::Result<_, _>>()?
        }
        other => {
            return Err(format!(
                "seeds must be a list or {{ first, count }}, not a {}",
                other.type_str()
            ));
        }
    };
    if seeds.is_empty() {
        return Err("seeds is empty".to_owned());
    }
    if seeds.iter().any(|&s| i64::try_from(s).is_err()) {
        return Err("seeds above i64::MAX cannot be written to TOML".to_owned());
    }
    let mut seen = std::collections::BTreeSet::new();
    if let Some(s) = seeds.iter().find(|&&s| !seen.insert(s)) {
        return Err(format!("seed {s} is repeated"));
    }
    Ok(seeds)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_parse_and_set() {
        let steps = parse_path("sensors.noise_std[1]").unwrap();
        assert_eq!(steps.len(), 2);
        assert_eq!(steps[1].indices, vec![1]);
        assert!(parse_path("a..b").is_none());
        assert!(parse_path("a[x]").is_none());
        let mut t: Table = toml::from_str("[sensors]\nnoise_std = [0.0, 0.0]\n").unwrap();
        set_path(&mut t, &steps, Value::Float(0.5)).unwrap();
        assert_eq!(t["sensors"]["noise_std"][1].as_float(), Some(0.5));
        let bad = parse_path("sensors.noise_std[5]").unwrap();
        assert!(set_path(&mut t, &bad, Value::Float(0.5)).unwrap_err().contains("out of range"));
        set_path(&mut t, &parse_path("design.factor").unwrap(), Value::Float(2.0)).unwrap();
        assert_eq!(t["design"]["factor"].as_float(), Some(2.0));
    }

    #[test]
    fn seeds_forms() {
        let t: Table = toml::from_str("s = [3, 1]").unwrap();
        assert_eq!(parse_seeds(&t["s"]).unwrap(), [3, 1]);
        let t: Table = toml::from_str("s = { first = 5, count = 3 }").unwrap();
        assert_eq!(parse_seeds(&t["s"]).unwrap(), [5, 6, 7]);
        let t: Table = toml::from_str("s = { first = 5, n = 3 }").unwrap();
        assert!(parse_seeds(&t["s"]).is_err());
        let t: Table = toml::from_str("s = [1, 1]").unwrap();
        assert!(parse_seeds(&t["s"]).unwrap_err().contains("repeated"));
    }
}
