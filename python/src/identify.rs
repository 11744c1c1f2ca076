//! `friction_toolkit._native.identify`: the `estimation` crate's fits on arrays, each with
//! its report (standard errors, singular values of the relative-sensitivity Jacobian, the
//! weakest parameter combination).

use estimation::nls::SteadyStateParams;
use estimation::{
    AxisFrictionEstimator, AxisLog, EstimateFilter, FitReport, FrictionModelKind,
    IdentifiedParameter, IdentifyOptions, Inertia, RecursiveEstimator, StaticIdentifier,
    fit_lugre_dynamics, fit_presliding_stiffness, fit_stribeck, identify_friction_with,
};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::arrays::{Out1, Vector, from_vec, to_vec};
use crate::errors;

/// A fit report as a dict: `parameters` (a list of `{name, value, std_error}`),
/// `rms_residual`, `singular_values`, `weakest_direction`, `condition_number`,
/// `evaluations`.
///
/// # Errors
/// A Python error if the dict cannot be filled.
pub fn report<'py>(py: Python<'py>, r: &FitReport) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let params = PyList::empty(py);
    for p in &r.parameters {
        let e = PyDict::new(py);
        e.set_item("name", p.name)?;
        e.set_item("value", p.value)?;
        e.set_item("std_error", p.std_error)?;
        params.append(e)?;
    }
    d.set_item("parameters", params)?;
    d.set_item("rms_residual", r.rms_residual)?;
    d.set_item("singular_values", r.singular_values.clone())?;
    d.set_item("weakest_direction", r.weakest_direction.clone())?;
    d.set_item("condition_number", r.condition_number())?;
    d.set_item("evaluations", r.evaluations)?;
    Ok(d)
}

/// Fits the Stribeck curve `F = sgn(v)(fc + (fs − fc) e^{−(v/vs)²}) + fv v` to steady-state
/// velocity/friction pairs (SPEC §4.4 stage 1). Returns a dict `coulomb`, `stiction`,
/// `stribeck_velocity`, `viscous`, `report`.
#[pyfunction]
#[pyo3(name = "fit_stribeck")]
fn fit_stribeck_py<'py>(
    py: Python<'py>,
    velocity: Vector<'py>,
    force: Vector<'py>,
) -> PyResult<Bound<'py, PyDict>> {
    let (v, f) = (to_vec(&velocity), to_vec(&force));
    let fit = py.detach(|| fit_stribeck(&v, &f)).map_err(|e| errors::estimation(&e))?;
    let d = PyDict::new(py);
    d.set_item("coulomb", fit.coulomb)?;
    d.set_item("stiction", fit.stiction)?;
    d.set_item("stribeck_velocity", fit.stribeck_velocity)?;
    d.set_item("viscous", fit.viscous)?;
    d.set_item("report", report(py, &fit.report)?)?;
    Ok(d)
}

/// The bristle stiffness `σ0` from the presliding slope `F ≈ σ0 x` of small displacements
/// (forces below `stiction`; SPEC §4.4 stage 2). Returns `(sigma0, report)`.
#[pyfunction]
#[pyo3(name = "fit_presliding_stiffness")]
fn fit_presliding_stiffness_py<'py>(
    py: Python<'py>,
    displacement: Vector<'py>,
    force: Vector<'py>,
    stiction: f64,
) -> PyResult<(f64, Bound<'py, PyDict>)> {
    let (x, f) = (to_vec(&displacement), to_vec(&force));
    let (sigma0, r) = py
        .detach(|| fit_presliding_stiffness(&x, &f, stiction))
        .map_err(|e| errors::estimation(&e))?;
    Ok((sigma0, report(py, &r)?))
}

/// The dynamic LuGre parameters `σ0`, `σ1` by output-error least squares on a
/// velocity/friction record sampled every `h` that starts at rest, the steady-state part
/// held at the given values (SPEC §4.4 stage 3). Returns `(sigma0, sigma1, report)`.
#[pyfunction]
#[pyo3(name = "fit_lugre_dynamics")]
#[allow(clippy::too_many_arguments)]
fn fit_lugre_dynamics_py<'py>(
    py: Python<'py>,
    velocity: Vector<'py>,
    force: Vector<'py>,
    h: f64,
    coulomb: f64,
    stiction: f64,
    stribeck_velocity: f64,
    viscous: f64,
    sigma0_start: f64,
) -> PyResult<(f64, f64, Bound<'py, PyDict>)> {
    let (v, f) = (to_vec(&velocity), to_vec(&force));
    let ss = SteadyStateParams { coulomb, stiction, stribeck_velocity, viscous };
    let (sigma0, sigma1, r) = py
        .detach(|| fit_lugre_dynamics(&ss, &v, &f, h, sigma0_start))
        .map_err(|e| errors::estimation(&e))?;
    Ok((sigma0, sigma1, report(py, &r)?))
}

/// Coulomb + viscous friction per direction and symmetric (SPEC §4.2) by least squares on
/// velocity/friction samples outside `|v| ≤ dead_band`. Returns a dict `positive`,
/// `negative`, `symmetric`, each `{coulomb, viscous, samples}`.
#[pyfunction]
fn fit_coulomb_viscous<'py>(
    py: Python<'py>,
    velocity: Vector<'py>,
    force: Vector<'py>,
    dead_band: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let (v, f) = (to_vec(&velocity), to_vec(&force));
    if v.len() != f.len() {
        return Err(errors::argument(format!(
            "velocity has {} samples, force {}: they must match",
            v.len(),
            f.len()
        )));
    }
    let estimate = py
        .detach(|| {
            let mut id = StaticIdentifier::new(dead_band)?;
            for (v, &f) in v.iter().zip(&f) {
                id.update(v, f)?;
            }
            id.try_estimate()
        })
        .map_err(|e| errors::estimation(&e))?;
    let d = PyDict::new(py);
    for (name, e) in [
        ("positive", estimate.positive),
        ("negative", estimate.negative),
        ("symmetric", estimate.symmetric),
    ] {
        let s = PyDict::new(py);
        s.set_item("coulomb", e.coulomb)?;
        s.set_item("viscous", e.viscous)?;
        s.set_item("samples", e.samples)?;
        d.set_item(name, s)?;
    }
    Ok(d)
}

/// The friction force of an axis `J a = u − F` from its samples (thesis §5.1, SPEC §4.1;
/// `estimation::AxisFrictionEstimator`, the estimate a closed loop and `identify_friction`
/// use): `F̂ = u_{k−1} − J (v_k − v_{k−1})/(t_k − t_{k−1})` per interval, clipped to
/// `±saturation` and low-passed by `1/(T s + 1)` with `T = time_constant` when given.
/// Returns `(t_mid, v_mid, f_hat)`: one value per interval, at its midpoint time and velocity
/// (where the estimate belongs).
#[pyfunction]
#[pyo3(signature = (t, u, v, inertia, saturation=None, time_constant=None))]
fn friction_estimate<'py>(
    py: Python<'py>,
    t: Vector<'py>,
    u: Vector<'py>,
    v: Vector<'py>,
    inertia: f64,
    saturation: Option<f64>,
    time_constant: Option<f64>,
) -> PyResult<(Out1<'py>, Out1<'py>, Out1<'py>)> {
    let (t, u, v) = (to_vec(&t), to_vec(&u), to_vec(&v));
    if t.len() != u.len() || t.len() != v.len() {
        return Err(errors::argument(format!(
            "t, u and v have {}, {} and {} samples: they must match",
            t.len(),
            u.len(),
            v.len()
        )));
    }
    let (tm, vm, f) = py
        .detach(|| {
            let mut filter = EstimateFilter::new();
            if let Some(s) = saturation {
                filter = filter.with_saturation(s)?;
            }
            if let Some(tc) = time_constant {
                filter = filter.with_low_pass(tc)?;
            }
            let mut est = AxisFrictionEstimator::new(inertia)?.with_filter(filter);
            let n = t.len().saturating_sub(1);
            let (mut tm, mut vm, mut f) =
                (Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n));
            for k in 0..t.len() {
                let u_prev = if k == 0 { 0.0 } else { u[k - 1] };
                if let Some(fk) = est.update(t[k], v[k], u_prev)? {
                    tm.push(est.time());
                    vm.push(est.velocity());
                    f.push(fk);
                }
            }
            Ok::<_, estimation::EstimationError>((tm, vm, f))
        })
        .map_err(|e| errors::estimation(&e))?;
    Ok((from_vec(py, tm), from_vec(py, vm), from_vec(py, f)))
}

fn identified<'py>(py: Python<'py>, p: &IdentifiedParameter) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("name", p.name)?;
    d.set_item("value", p.value)?;
    d.set_item("std_error", p.std_error)?;
    d.set_item("not_identified", p.not_identified.as_deref())?;
    Ok(d)
}

/// The friction of an axis identified from its log, as `furuta identify` does
/// (`estimation::identify_friction_with`): time `t`, applied force/torque `u`, and the
/// position `x` or the velocity `v` (or both), all sampled alike; `model` one of
/// `coulomb-viscous`, `stribeck`, `dahl`, `lugre`; `inertia` the known inertia, or None to
/// identify it. Returns a dict `model`, `inertia` and `parameters` (each `{name, value,
/// std_error, not_identified}`; `value` None with the reason where the log does not pin the
/// parameter down), `per_direction` (coulomb-viscous: the levels per direction of motion),
/// `inertia_identified`, `fit` (`rms_residual`, `r_squared`, `points`,
/// `points_are`), `samples`, and `toml`, the `[friction]` table of a scenario config.
#[pyfunction]
#[pyo3(signature = (t, u, x=None, v=None, model="coulomb-viscous", inertia=None, block=10, dead_band=None, max_relative_std_error=0.25, min_levels=3))]
#[allow(clippy::too_many_arguments)]
fn identify_friction<'py>(
    py: Python<'py>,
    t: Vector<'py>,
    u: Vector<'py>,
    x: Option<Vector<'py>>,
    v: Option<Vector<'py>>,
    model: &str,
    inertia: Option<f64>,
    block: usize,
    dead_band: Option<f64>,
    max_relative_std_error: f64,
    min_levels: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let kind: FrictionModelKind = model.parse().map_err(|e| errors::estimation(&e))?;
    let (t, u) = (to_vec(&t), to_vec(&u));
    let (x, v) = (x.as_ref().map(to_vec), v.as_ref().map(to_vec));
    let inertia = inertia.map_or(Inertia::Identify, Inertia::Known);
    let options = IdentifyOptions { block, dead_band, max_relative_std_error, min_levels };
    let id = py
        .detach(|| {
            let log = AxisLog { t: &t, u: &u, x: x.as_deref(), v: v.as_deref() };
            identify_friction_with(&log, inertia, kind, &options)
        })
        .map_err(|e| errors::estimation(&e))?;
    let d = PyDict::new(py);
    d.set_item("model", id.model.name())?;
    d.set_item("inertia", identified(py, &id.inertia)?)?;
    d.set_item("inertia_identified", id.inertia_identified)?;
    let params = PyList::empty(py);
    for p in &id.parameters {
        params.append(identified(py, p)?)?;
    }
    d.set_item("parameters", params)?;
    let per_direction = PyList::empty(py);
    for p in &id.per_direction {
        per_direction.append(identified(py, p)?)?;
    }
    d.set_item("per_direction", per_direction)?;
    let fit = PyDict::new(py);
    fit.set_item("rms_residual", id.fit.rms_residual)?;
    fit.set_item("r_squared", id.fit.r_squared)?;
    fit.set_item("points", id.fit.points)?;
    fit.set_item("points_are", id.fit.points_are)?;
    d.set_item("fit", fit)?;
    d.set_item("samples", id.samples)?;
    d.set_item("toml", id.to_toml())?;
    Ok(d)
}

/// Registers the functions on the `identify` submodule.
///
/// # Errors
/// A Python error if a function cannot be added.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(fit_stribeck_py, m)?)?;
    m.add_function(wrap_pyfunction!(fit_presliding_stiffness_py, m)?)?;
    m.add_function(wrap_pyfunction!(fit_lugre_dynamics_py, m)?)?;
    m.add_function(wrap_pyfunction!(fit_coulomb_viscous, m)?)?;
    m.add_function(wrap_pyfunction!(identify_friction, m)?)?;
    m.add_function(wrap_pyfunction!(friction_estimate, m)?)?;
    Ok(())
}
