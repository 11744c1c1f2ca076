//! `furuta identify`: a single axis's measured log read from CSV, and the fit built on it.
//!
//! The log is streamed row by row (crate `csv`; only the numbers of the mapped columns are
//! kept, never the text), so a log of any size can be read. Its columns are mapped to the
//! signals by [`ColumnMap`] (`--columns t=time,u=torque,x=angle`; default `t`, `u`, and
//! `x` and/or `v`, whichever the header has). Every problem is an error naming the file, its
//! line and the CSV field: a missing or unknown column, a field that is not a number,
//! non-finite values, time that does not increase, a log too short, a velocity that is not
//! the derivative of the position. The fit itself is [`estimation::identify_friction`]: the
//! library route and the command are the same code.

use std::path::{Path, PathBuf};

use estimation::{AxisLog, EstimationError, FrictionModelKind, Inertia};

use crate::error::{ExperimentError, Result};

/// Which CSV column holds which signal.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ColumnMap {
    /// Time (s).
    pub t: String,
    /// Command: torque or force.
    pub u: String,
    /// Position, if mapped (`None`: column `x` if the header has one).
    pub x: Option<String>,
    /// Velocity, if mapped (`None`: column `v` if the header has one).
    pub v: Option<String>,
}

impl Default for ColumnMap {
    fn default() -> Self {
        Self { t: "t".into(), u: "u".into(), x: None, v: None }
    }
}

impl ColumnMap {
    /// Parses `t=time,u=torque,x=angle` (any subset of `t`, `u`, `x`, `v`; the rest keep
    /// their defaults).
    ///
    /// # Errors
    /// [`ExperimentError::InvalidParameter`]-like usage errors as [`ExperimentError::Config`]
    /// on `--columns` (unknown signal, missing `=`, a signal given twice, an empty name).
    pub fn parse(spec: &str) -> Result<Self> {
        let bad = |reason: String| ExperimentError::Config {
            file: PathBuf::from("--columns"),
            line: 0,
            column: 0,
            reason,
        };
        let mut map = Self::default();
        let mut seen = Vec::new();
        for item in spec.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let (key, name) = item
                .split_once('=')
                .ok_or_else(|| bad(format!("`{item}`: expected SIGNAL=COLUMN, e.g. u=torque")))?;
            let (key, name) = (key.trim(), name.trim());
            if name.is_empty() {
                return Err(bad(format!("`{item}`: empty column name")));
            }
            if seen.contains(&key) {
                return Err(bad(format!("signal `{key}` mapped twice")));
            }
            match key {
                "t" => map.t = name.into(),
                "u" => map.u = name.into(),
                "x" => map.x = Some(name.into()),
                "v" => map.v = Some(name.into()),
                other => {
                    return Err(bad(format!(
                        "unknown signal `{other}` (expected t, u, x or v: time, command, \
                         position, velocity)"
                    )));
                }
            }
            seen.push(key);
        }
        Ok(map)
    }
}

/// A log read from CSV: the signals and, per sample, the file line it came from.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct AxisLogData {
    /// Time.
    pub t: Vec<f64>,
    /// Command.
    pub u: Vec<f64>,
    /// Position, if logged.
    pub x: Option<Vec<f64>>,
    /// Velocity, if logged.
    pub v: Option<Vec<f64>>,
    /// 1-based file line of each sample.
    pub lines: Vec<u64>,
    /// 1-based CSV field of `t`, `u`, `x`, `v` (0 when absent).
    pub fields: [usize; 4],
}

impl AxisLogData {
    /// The log as the library's arrays.
    pub fn as_axis_log(&self) -> AxisLog<'_> {
        AxisLog { t: &self.t, u: &self.u, x: self.x.as_deref(), v: self.v.as_deref() }
    }
}

fn config_error(file: &Path, line: u64, column: usize, reason: String) -> ExperimentError {
    ExperimentError::Config {
        file: file.to_path_buf(),
        line: usize::try_from(line).unwrap_or(usize::MAX),
        column,
        reason,
    }
}

/// Reads the log `path` with `columns`, row by row.
///
/// # Errors
/// [`ExperimentError::Io`] if the file cannot be opened; [`ExperimentError::Config`] with
/// the line (and CSV field) of the first problem.
pub fn read_csv(path: &Path, columns: &ColumnMap) -> Result<AxisLogData> {
    let file = std::fs::File::open(path)
        .map_err(|source| ExperimentError::Io { path: path.to_path_buf(), source })?;
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .trim(csv::Trim::All)
        .from_reader(std::io::BufReader::new(file));
    let header: Vec<String> = reader
        .headers()
        .map_err(|e| config_error(path, 1, 0, format!("cannot read the header: {e}")))?
        .iter()
        .map(str::to_owned)
        .collect();
    let find = |name: &str| header.iter().position(|h| h == name);
    let require = |signal: &str, name: &str| {
        find(name).ok_or_else(|| {
            config_error(
                path,
                1,
                0,
                format!(
                    "no column `{name}` for the {signal} (the header has: {}); map it with \
                     --columns",
                    header.join(", ")
                ),
            )
        })
    };
    let t = require("time `t`", &columns.t)?;
    let u = require("command `u`", &columns.u)?;
    let x = match &columns.x {
        Some(name) => Some(require("position `x`", name)?),
        None => find("x"),
    };
    let v = match &columns.v {
        Some(name) => Some(require("velocity `v`", name)?),
        None => find("v"),
    };
    if x.is_none() && v.is_none() {
        return Err(config_error(
            path,
            1,
            0,
            format!(
                "no position or velocity column (the header has: {}); map one with --columns \
                 x=NAME or v=NAME",
                header.join(", ")
            ),
        ));
    }
    let mut data = AxisLogData {
        x: x.map(|_| Vec::new()),
        v: v.map(|_| Vec::new()),
        fields: [t + 1, u + 1, x.map_or(0, |i| i + 1), v.map_or(0, |i| i + 1)],
        ..AxisLogData::default()
    };
    let mut record = csv::StringRecord::new();
    loop {
        let more = reader.read_record(&mut record).map_err(|e| {
            let line = e.position().map_or(0, csv::Position::line);
            config_error(path, line, 0, format!("unreadable row: {e}"))
        })?;
        if !more {
            break;
        }
        let line = record.position().map_or(0, csv::Position::line);
        let number = |i: usize, signal: &str| -> Result<f64> {
            let text = record.get(i).unwrap_or("");
            text.parse::<f64>().map_err(|_| {
                config_error(
                    path,
                    line,
                    i + 1,
                    format!("{signal} column `{}` = `{text}` is not a number", header[i]),
                )
            })
        };
        data.t.push(number(t, "time")?);
        data.u.push(number(u, "command")?);
        if let (Some(i), Some(col)) = (x, data.x.as_mut()) {
            col.push(number(i, "position")?);
        }
        if let (Some(i), Some(col)) = (v, data.v.as_mut()) {
            col.push(number(i, "velocity")?);
        }
        data.lines.push(line);
    }
    Ok(data)
}

/// An estimation error about the log, placed at its file line and CSV field.
fn locate(path: &Path, data: &AxisLogData, e: EstimationError) -> ExperimentError {
    let line_of = |index: usize| data.lines.get(index).copied().unwrap_or(0);
    match e {
        EstimationError::InvalidLog { index, column, .. } => {
            let field = match column {
                "t" => data.fields[0],
                "u" => data.fields[1],
                "x" => data.fields[2],
                _ => data.fields[3],
            };
            config_error(path, line_of(index), field, e.to_string())
        }
        EstimationError::VelocityNotDerivative { index, .. } => {
            config_error(path, line_of(index), data.fields[3], e.to_string())
        }
        EstimationError::InsufficientData { .. } => {
            config_error(path, data.lines.last().copied().unwrap_or(1), 0, e.to_string())
        }
        other => ExperimentError::Estimation(other),
    }
}

/// `furuta identify`: reads `path`, fits `model`, returns the `[friction]` table (and writes
/// it to `out`, which must not exist: it is created exclusively, never through a link).
///
/// # Errors
/// The errors of [`read_csv`]; the log's validation errors with their line; the
/// identification's errors; [`ExperimentError::Io`] for an `out` that exists or cannot be
/// written.
pub fn identify_command(
    path: &Path,
    columns: &ColumnMap,
    inertia: Option<f64>,
    model: FrictionModelKind,
    out: Option<&Path>,
) -> Result<String> {
    let data = read_csv(path, columns)?;
    let inertia = match inertia {
        Some(j) => {
            if !(j.is_finite() && j > 0.0) {
                return Err(ExperimentError::InvalidParameter {
                    name: "inertia",
                    value: j,
                    reason: "must be positive and finite",
                });
            }
            Inertia::Known(j)
        }
        None => Inertia::Identify,
    };
    let log = data.as_axis_log();
    log.validate().map_err(|e| locate(path, &data, e))?;
    let id =
        estimation::identify_friction(&log, inertia, model).map_err(|e| locate(path, &data, e))?;
    let text = id.to_toml();
    if let Some(out) = out {
        use std::io::Write as _;
        let io = |source| ExperimentError::Io { path: out.to_path_buf(), source };
        // create_new: O_CREAT | O_EXCL, which also refuses a symlink planted at `out`.
        let mut file =
            std::fs::OpenOptions::new().write(true).create_new(true).open(out).map_err(io)?;
        if let Err(e) = file.write_all(text.as_bytes()).and_then(|()| file.sync_all()) {
            // The file is ours (created exclusively above): do not leave half of it behind.
            drop(file);
            let _ = std::fs::remove_file(out);
            return Err(io(e));
        }
    }
    Ok(text)
}

/// The arguments of `furuta identify`.
#[cfg(feature = "cli")]
#[derive(Debug, Clone, clap::Args)]
pub struct IdentifyArgs {
    /// The CSV log: a header, then one row per sample (time, command held until the next
    /// row, position and/or velocity).
    pub log: PathBuf,
    /// The friction model to fit.
    #[arg(long, value_parser = ["coulomb-viscous", "stribeck", "dahl", "lugre"])]
    pub model: String,
    /// Column mapping, e.g. `t=time,u=torque,x=angle` (defaults: t, u, and x and/or v).
    #[arg(long)]
    pub columns: Option<String>,
    /// The axis's inertia (kg·m²) or mass (kg); identified from the log when not given.
    #[arg(long, allow_negative_numbers = true)]
    pub inertia: Option<f64>,
    /// Also write the table to this file (which must not exist).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Runs `furuta identify` with parsed arguments; returns the text to print.
///
/// # Errors
/// As [`identify_command`], and a bad `--columns` or `--model`.
#[cfg(feature = "cli")]
pub fn run_identify(args: &IdentifyArgs) -> Result<String> {
    let columns =
        args.columns.as_deref().map_or_else(|| Ok(ColumnMap::default()), ColumnMap::parse)?;
    let model: FrictionModelKind = args.model.parse()?;
    let text = identify_command(&args.log, &columns, args.inertia, model, args.out.as_deref())?;
    Ok(match &args.out {
        Some(out) => format!("{text}# written to {}", out.display()),
        None => text,
    })
}
