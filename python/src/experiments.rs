//! `friction_toolkit._native.experiments`: the `experiments` crate's scenarios (registered,
//! TOML text or a dict given as JSON) run to `J`, its parts, the identified parameters and
//! the traces as arrays; sweep files run to their cells.

use std::path::{Path, PathBuf};

use experiments::output::TimeSeries;
use experiments::spec::ScenarioSpec;
use experiments::sweep::{RunOptions, Shard, Sweep, read_cells, run_shard};
use experiments::{ExperimentError, config, registry, scenario};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::from_vec;
use crate::errors;

/// `(report, columns, rows)` of a sweep run.
type SweepTuple<'py> = (Bound<'py, PyDict>, Vec<String>, Vec<Vec<String>>);

fn experiment<T>(r: Result<T, ExperimentError>) -> PyResult<T> {
    r.map_err(|e| errors::experiment(&e))
}

/// The ids of the registered scenarios (the thesis's and the virtual lab's).
#[pyfunction]
fn ids() -> Vec<String> {
    registry::ids()
}

/// A registered scenario as TOML text, to edit and run with `run_scenario(text, "toml")`.
#[pyfunction]
fn scenario_toml(id: &str) -> PyResult<String> {
    experiment(registry::find(id).and_then(|s| config::to_toml(&s)))
}

fn spec_from(source: &str, kind: &str) -> PyResult<ScenarioSpec> {
    match kind {
        "id" => experiment(registry::find(source)),
        "toml" => experiment(config::parse(source, Path::new("<toml>"))),
        "json" => {
            // A dict from Python: the same keys as the TOML file, checked by the same parser.
            let value: serde_json::Value = serde_json::from_str(source)
                .map_err(|e| errors::argument(format!("scenario dict: {e}")))?;
            let text = toml::to_string(&value)
                .map_err(|e| errors::argument(format!("scenario dict has no TOML form: {e}")))?;
            experiment(config::parse(&text, Path::new("<dict>")))
        }
        other => Err(errors::argument(format!("kind = {other:?} is unknown: id, toml or json"))),
    }
}

fn series<'py>(py: Python<'py>, t: &TimeSeries) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for name in t.names() {
        let column = t.column(name).unwrap_or_default().to_vec();
        d.set_item(name, from_vec(py, column))?;
    }
    Ok(d)
}

/// `(summary JSON, trace, identification trace or None)` of a scenario's run: `source` is
/// a registered id (`kind = "id"`), TOML text (`"toml"`) or JSON text of a dict with the
/// TOML file's keys (`"json"`); `horizon` and `seed` override the scenario's. The run
/// releases the GIL.
#[pyfunction]
#[pyo3(signature = (source, kind, horizon=None, seed=None))]
fn run_scenario<'py>(
    py: Python<'py>,
    source: &str,
    kind: &str,
    horizon: Option<f64>,
    seed: Option<u64>,
) -> PyResult<(String, Bound<'py, PyDict>, Option<Bound<'py, PyDict>>)> {
    let mut spec = spec_from(source, kind)?;
    if let Some(h) = horizon {
        spec.horizon = h;
    }
    if let Some(s) = seed {
        spec.seed = s;
    }
    let result =
        experiment(py.detach(|| scenario::validate(&spec).and_then(|()| scenario::run(&spec))))?;
    let summary = serde_json::to_string(&result.summary)
        .map_err(|e| errors::raise("ExperimentError", false, format!("summary: {e}")))?;
    let trace = series(py, &result.trace)?;
    let identification = result.identification_trace.as_ref().map(|t| series(py, t)).transpose()?;
    Ok((summary, trace, identification))
}

/// Runs every cell of a sweep file into `out` (`cells.csv`, `manifest.json`; cells already
/// there are skipped, so a rerun resumes). Returns `(report, columns, rows)`: the report
/// dict (`shard_cells`, `skipped`, `ran`, `failed`, `complete`, `elapsed_s`) and the
/// folder's cells as string rows. Releases the GIL.
#[pyfunction]
#[pyo3(signature = (file, out, threads=None, max_cells=None))]
fn run_sweep(
    py: Python<'_>,
    file: PathBuf,
    out: PathBuf,
    threads: Option<usize>,
    max_cells: Option<usize>,
) -> PyResult<SweepTuple<'_>> {
    let (report, columns, rows) = experiment(py.detach(|| {
        let sweep = Sweep::load(&file)?;
        let mut options = RunOptions::new(Shard { index: 1, count: 1 }, out.clone());
        options.threads = threads;
        options.max_cells = max_cells;
        let report = run_shard(&sweep, &options)?;
        let columns = sweep.columns();
        let rows = read_cells(&out, &columns)?.unwrap_or_default();
        Ok::<_, ExperimentError>((report, columns, rows))
    }))?;
    let d = PyDict::new(py);
    d.set_item("shard_cells", report.shard_cells)?;
    d.set_item("skipped", report.skipped)?;
    d.set_item("ran", report.ran)?;
    d.set_item("failed", report.failed)?;
    d.set_item("complete", report.complete)?;
    d.set_item("elapsed_s", report.elapsed_s)?;
    Ok((d, columns, rows.into_values().collect()))
}

/// Registers the functions on the `experiments` submodule.
///
/// # Errors
/// A Python error if a function cannot be added.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(ids, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_toml, m)?)?;
    m.add_function(wrap_pyfunction!(run_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(run_sweep, m)?)?;
    Ok(())
}
