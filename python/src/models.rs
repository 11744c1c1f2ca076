//! `friction_toolkit._native.models`: the `friction-models` crate's models with checked
//! parameters, evaluated over whole NumPy arrays in one call, and its golden LuGre
//! experiments (Canudas de Wit et al. 1995, SPEC §2.1).

use friction_models::golden::{
    BreakawayConfig, LagConfig, PreslidingConfig, StickSlipConfig, breakaway_with,
    frictional_lag_with, presliding_with, stick_slip_with,
};
use friction_models::{
    AnyFriction, AsymmetricLuGreParams, CoulombViscousParams, DahlParams, Directional,
    FilteredParams, FrictionModel, KarnoppParams, LuGre, LuGreParams, MicroDamping, NoFriction,
    Regularisation, RegularisedParams, StribeckParams,
};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::arrays::{Out1, Vector, from_vec, to_vec};
use crate::errors;

/// A checked friction model of any kind (`friction_models::AnyFriction`). `F(v, z)` opposes
/// the motion: a plant applies `u − F`. Static maps have no state (pass none, or zeros).
#[pyclass(frozen, name = "FrictionModel", module = "friction_toolkit.models")]
#[derive(Clone)]
pub struct PyFriction {
    pub(crate) model: AnyFriction,
    kind: &'static str,
    params: Vec<(String, f64)>,
}

impl PyFriction {
    fn new(model: AnyFriction, kind: &'static str, params: Vec<(String, f64)>) -> Self {
        Self { model, kind, params }
    }
}

/// `state` broadcast to the length of `velocity`: absent means zero, one value means the
/// same state for every velocity.
fn states(velocity: &[f64], state: Option<&Vector<'_>>) -> PyResult<Vec<f64>> {
    let n = velocity.len();
    match state.map(to_vec) {
        None => Ok(vec![0.0; n]),
        Some(s) if s.len() == n => Ok(s),
        Some(s) if s.len() == 1 => Ok(vec![s[0]; n]),
        Some(s) => Err(errors::argument(format!(
            "state has {} entries, velocity {n}: they must match (or state have one)",
            s.len()
        ))),
    }
}

fn finite_step(dt: f64) -> PyResult<f64> {
    if dt.is_finite() && dt > 0.0 {
        Ok(dt)
    } else {
        Err(errors::argument(format!("dt = {dt} is invalid: must be finite and positive")))
    }
}

#[pymethods]
impl PyFriction {
    /// The friction force `F(v, z)` for every velocity (and bristle state) of the arrays.
    #[pyo3(signature = (velocity, state=None))]
    fn force<'py>(
        &self,
        py: Python<'py>,
        velocity: Vector<'py>,
        state: Option<Vector<'py>>,
    ) -> PyResult<Out1<'py>> {
        let v = to_vec(&velocity);
        let z = states(&v, state.as_ref())?;
        let f = v.iter().zip(&z).map(|(&v, &z)| self.model.force(v, z)).collect();
        Ok(from_vec(py, f))
    }

    /// The force given the applied force (Karnopp's stick band cancels the applied force up
    /// to the break-away level; other models ignore `applied`).
    fn force_with_applied<'py>(
        &self,
        py: Python<'py>,
        velocity: Vector<'py>,
        applied: Vector<'py>,
    ) -> PyResult<Out1<'py>> {
        let v = to_vec(&velocity);
        let u = states(&v, Some(&applied))?;
        let f = v.iter().zip(&u).map(|(&v, &u)| self.model.force_with_applied(v, 0.0, u)).collect();
        Ok(from_vec(py, f))
    }

    /// The state derivative `ż(v, z)` (zero for static maps).
    #[pyo3(signature = (velocity, state=None))]
    fn state_derivative<'py>(
        &self,
        py: Python<'py>,
        velocity: Vector<'py>,
        state: Option<Vector<'py>>,
    ) -> PyResult<Out1<'py>> {
        let v = to_vec(&velocity);
        let z = states(&v, state.as_ref())?;
        let d = v.iter().zip(&z).map(|(&v, &z)| self.model.state_derivative(v, z)).collect();
        Ok(from_vec(py, d))
    }

    /// The steady state `z_ss(v)` at each constant velocity.
    fn steady_state<'py>(&self, py: Python<'py>, velocity: Vector<'py>) -> Out1<'py> {
        let s = to_vec(&velocity).iter().map(|&v| self.model.steady_state(v)).collect();
        from_vec(py, s)
    }

    /// The state after `dt` with each velocity held, from each state: the exact (Dahl,
    /// LuGre) or unconditionally stable update of the crate.
    fn advance<'py>(
        &self,
        py: Python<'py>,
        velocity: Vector<'py>,
        state: Vector<'py>,
        dt: f64,
    ) -> PyResult<Out1<'py>> {
        let dt = finite_step(dt)?;
        let v = to_vec(&velocity);
        let z = states(&v, Some(&state))?;
        let next = v.iter().zip(&z).map(|(&v, &z)| self.model.advance(v, z, dt)).collect();
        Ok(from_vec(py, next))
    }

    /// Force and state along a velocity record sampled every `dt`: `z_0 = state0`, and over
    /// each interval the state is advanced with the mean of its two velocity samples held
    /// (second-order accurate, as `estimation::lugre_force_along`); `F_k = F(v_k, z_k)`.
    /// Returns `(force, state)`. The loop runs without the GIL.
    #[pyo3(signature = (velocity, dt, state0=0.0))]
    fn simulate<'py>(
        &self,
        py: Python<'py>,
        velocity: Vector<'py>,
        dt: f64,
        state0: f64,
    ) -> PyResult<(Out1<'py>, Out1<'py>)> {
        let dt = finite_step(dt)?;
        if !state0.is_finite() {
            return Err(errors::argument(format!("state0 = {state0} is not finite")));
        }
        let v = to_vec(&velocity);
        let model = self.model;
        let (f, z) = py.detach(|| {
            let mut z = Vec::with_capacity(v.len());
            let mut state = state0;
            for (k, &vk) in v.iter().enumerate() {
                if k > 0 {
                    state = model.advance(0.5 * (v[k - 1] + vk), state, dt);
                }
                z.push(state);
            }
            let f: Vec<f64> = v.iter().zip(&z).map(|(&v, &z)| model.force(v, z)).collect();
            (f, z)
        });
        Ok((from_vec(py, f), from_vec(py, z)))
    }

    /// Force and state along a position record sampled every `dt`: over each interval the
    /// velocity `(x_k − x_{k−1})/dt` (exact for piecewise-linear motion) advances the state;
    /// the velocity at a sample is the central difference (one-sided at the ends).
    /// Returns `(velocity, force, state)`.
    #[pyo3(signature = (position, dt, state0=0.0))]
    fn simulate_position<'py>(
        &self,
        py: Python<'py>,
        position: Vector<'py>,
        dt: f64,
        state0: f64,
    ) -> PyResult<(Out1<'py>, Out1<'py>, Out1<'py>)> {
        let dt = finite_step(dt)?;
        let x = to_vec(&position);
        if x.len() < 2 {
            return Err(errors::argument("position needs at least two samples"));
        }
        if let Some(bad) = x.iter().find(|x| !x.is_finite()) {
            return Err(errors::argument(format!("position has a non-finite entry {bad}")));
        }
        let model = self.model;
        let (v, f, z) = py.detach(|| {
            let n = x.len();
            let interval: Vec<f64> = x.windows(2).map(|w| (w[1] - w[0]) / dt).collect();
            let v: Vec<f64> = (0..n)
                .map(|k| match k {
                    0 => interval[0],
                    k if k == n - 1 => interval[n - 2],
                    k => 0.5 * (interval[k - 1] + interval[k]),
                })
                .collect();
            let mut z = Vec::with_capacity(n);
            let mut state = state0;
            for k in 0..n {
                if k > 0 {
                    state = model.advance(interval[k - 1], state, dt);
                }
                z.push(state);
            }
            let f = v.iter().zip(&z).map(|(&v, &z)| model.force(v, z)).collect();
            (v, f, z)
        });
        Ok((from_vec(py, v), from_vec(py, f), from_vec(py, z)))
    }

    /// Whether the model has a state (Dahl, LuGre, filtered).
    #[getter]
    fn is_dynamic(&self) -> bool {
        self.model.is_dynamic()
    }

    /// The model's kind, e.g. `"lugre"`.
    #[getter]
    fn kind(&self) -> &'static str {
        self.kind
    }

    /// The parameters it was built from, as a dict.
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (k, v) in &self.params {
            d.set_item(k, v)?;
        }
        Ok(d)
    }

    /// The LuGre passivity check of `friction_models::LuGre::is_dissipative` (None for other
    /// models).
    #[getter]
    fn is_dissipative(&self) -> Option<bool> {
        match &self.model {
            AnyFriction::LuGre(m) => Some(m.is_dissipative()),
            AnyFriction::AsymmetricLuGre(m) => Some(m.is_dissipative()),
            _ => None,
        }
    }

    fn __repr__(&self) -> String {
        let args: Vec<String> = self.params.iter().map(|(k, v)| format!("{k}={v}")).collect();
        format!("FrictionModel.{}({})", self.kind, args.join(", "))
    }
}

fn params(pairs: &[(&str, f64)]) -> Vec<(String, f64)> {
    pairs.iter().map(|&(k, v)| ((*k).to_owned(), v)).collect()
}

fn prefixed(prefix: &str, base: &PyFriction) -> Vec<(String, f64)> {
    base.params.iter().map(|(k, v)| (format!("{prefix}{k}"), *v)).collect()
}

/// No friction.
#[pyfunction]
fn none() -> PyFriction {
    PyFriction::new(AnyFriction::None(NoFriction), "none", Vec::new())
}

/// Coulomb plus viscous friction `fc sgn(v) + fv v`.
#[pyfunction]
#[pyo3(signature = (coulomb, viscous=0.0))]
fn coulomb_viscous(coulomb: f64, viscous: f64) -> PyResult<PyFriction> {
    let m = CoulombViscousParams { coulomb, viscous }.check().map_err(|e| errors::friction(&e))?;
    Ok(PyFriction::new(
        AnyFriction::CoulombViscous(m),
        "coulomb_viscous",
        params(&[("coulomb", coulomb), ("viscous", viscous)]),
    ))
}

/// Stiction and Stribeck curve `g(v) sgn(v) + fv v`, `g = fc + (fs − fc) e^{−|v/vs|^δ}`.
#[pyfunction]
#[pyo3(signature = (coulomb, stiction, stribeck_velocity, exponent=2.0, viscous=0.0))]
fn stribeck(
    coulomb: f64,
    stiction: f64,
    stribeck_velocity: f64,
    exponent: f64,
    viscous: f64,
) -> PyResult<PyFriction> {
    let m = StribeckParams { coulomb, stiction, stribeck_velocity, exponent, viscous }
        .check()
        .map_err(|e| errors::friction(&e))?;
    Ok(PyFriction::new(
        AnyFriction::Stribeck(m),
        "stribeck",
        params(&[
            ("coulomb", coulomb),
            ("stiction", stiction),
            ("stribeck_velocity", stribeck_velocity),
            ("exponent", exponent),
            ("viscous", viscous),
        ]),
    ))
}

fn not_static(base: &PyFriction, wrapper: &str) -> PyErr {
    errors::argument(format!(
        "{wrapper} wraps a coulomb_viscous or stribeck map, not {}",
        base.kind
    ))
}

/// A static map with `sgn(v)` smoothed: `kind = "tanh"` (`tanh(v/ε)`) or `"algebraic"`
/// (`v/√(v² + ε²)`).
#[pyfunction]
#[pyo3(signature = (base, epsilon, kind="tanh"))]
fn regularised(base: &PyFriction, epsilon: f64, kind: &str) -> PyResult<PyFriction> {
    let kind = match kind {
        "tanh" => Regularisation::Tanh,
        "algebraic" => Regularisation::Algebraic,
        other => {
            return Err(errors::argument(format!(
                "kind = {other:?} is unknown: \"tanh\" or \"algebraic\""
            )));
        }
    };
    let model = match base.model {
        AnyFriction::CoulombViscous(map) => AnyFriction::SmoothCoulombViscous(
            RegularisedParams { map, epsilon, kind }.check().map_err(|e| errors::friction(&e))?,
        ),
        AnyFriction::Stribeck(map) => AnyFriction::SmoothStribeck(
            RegularisedParams { map, epsilon, kind }.check().map_err(|e| errors::friction(&e))?,
        ),
        _ => return Err(not_static(base, "regularised")),
    };
    let mut p = prefixed("base.", base);
    p.push(("epsilon".to_owned(), epsilon));
    Ok(PyFriction::new(model, "regularised", p))
}

/// Karnopp stick/slip around a static map: inside `|v| < stick_velocity` the friction
/// cancels the applied force up to the break-away force (see `force_with_applied`).
#[pyfunction]
fn karnopp(base: &PyFriction, stick_velocity: f64) -> PyResult<PyFriction> {
    let model = match base.model {
        AnyFriction::CoulombViscous(map) => AnyFriction::KarnoppCoulombViscous(
            KarnoppParams { map, stick_velocity }.check().map_err(|e| errors::friction(&e))?,
        ),
        AnyFriction::Stribeck(map) => AnyFriction::KarnoppStribeck(
            KarnoppParams { map, stick_velocity }.check().map_err(|e| errors::friction(&e))?,
        ),
        _ => return Err(not_static(base, "karnopp")),
    };
    let mut p = prefixed("base.", base);
    p.push(("stick_velocity".to_owned(), stick_velocity));
    Ok(PyFriction::new(model, "karnopp", p))
}

/// Parameters per direction of motion: `positive` for `v > 0`, `negative` for `v < 0`
/// (two maps of the same kind).
#[pyfunction]
fn directional(positive: &PyFriction, negative: &PyFriction) -> PyResult<PyFriction> {
    let model = match (positive.model, negative.model) {
        (AnyFriction::CoulombViscous(p), AnyFriction::CoulombViscous(n)) => {
            AnyFriction::DirectionalCoulombViscous(Directional::new(p, n))
        }
        (AnyFriction::Stribeck(p), AnyFriction::Stribeck(n)) => {
            AnyFriction::DirectionalStribeck(Directional::new(p, n))
        }
        _ => {
            return Err(errors::argument(format!(
                "directional takes two coulomb_viscous or two stribeck maps, not {} and {}",
                positive.kind, negative.kind
            )));
        }
    };
    let mut p = prefixed("positive.", positive);
    p.extend(prefixed("negative.", negative));
    Ok(PyFriction::new(model, "directional", p))
}

/// A Coulomb + viscous map through the first-order filter `1/(τ s + 1)` (the `sim-static`
/// plant friction); the state is the filtered force.
#[pyfunction]
fn filtered(base: &PyFriction, time_constant: f64) -> PyResult<PyFriction> {
    let AnyFriction::CoulombViscous(map) = base.model else {
        return Err(errors::argument(format!(
            "filtered wraps a coulomb_viscous map, not {}",
            base.kind
        )));
    };
    let m = FilteredParams { map, time_constant }.check().map_err(|e| errors::friction(&e))?;
    let mut p = prefixed("base.", base);
    p.push(("time_constant".to_owned(), time_constant));
    Ok(PyFriction::new(AnyFriction::FilteredCoulombViscous(m), "filtered", p))
}

/// The Dahl model (thesis eq. 1–2): `ż = v − σ0|v|z/fc`, `F = σ0 z + fv v`.
#[pyfunction]
#[pyo3(signature = (sigma0, coulomb, viscous=0.0))]
fn dahl(sigma0: f64, coulomb: f64, viscous: f64) -> PyResult<PyFriction> {
    let m = DahlParams { sigma0, coulomb, viscous }.check().map_err(|e| errors::friction(&e))?;
    Ok(PyFriction::new(
        AnyFriction::Dahl(m),
        "dahl",
        params(&[("sigma0", sigma0), ("coulomb", coulomb), ("viscous", viscous)]),
    ))
}

fn micro_damping(vd: Option<f64>) -> MicroDamping {
    vd.map_or(MicroDamping::Constant, |vd| MicroDamping::VelocityDependent { vd })
}

/// The LuGre model (thesis eq. 3–5): `ż = v − σ0|v|z/g(v)`, `F = σ0 z + σ1(v) ż + σ2 v`.
/// `vd` makes `σ1` velocity dependent, `σ1 e^{−(v/vd)²}`; without it `σ1` is constant.
#[pyfunction]
#[pyo3(signature = (sigma0, sigma1, viscous, coulomb, stiction, stribeck_velocity, vd=None))]
fn lugre(
    sigma0: f64,
    sigma1: f64,
    viscous: f64,
    coulomb: f64,
    stiction: f64,
    stribeck_velocity: f64,
    vd: Option<f64>,
) -> PyResult<PyFriction> {
    let p = LuGreParams {
        sigma0,
        sigma1,
        viscous,
        coulomb,
        stiction,
        stribeck_velocity,
        micro_damping: micro_damping(vd),
    };
    lugre_from(p)
}

pub(crate) fn lugre_from(p: LuGreParams) -> PyResult<PyFriction> {
    let m = p.check().map_err(|e| errors::friction(&e))?;
    let mut pairs = params(&[
        ("sigma0", p.sigma0),
        ("sigma1", p.sigma1),
        ("viscous", p.viscous),
        ("coulomb", p.coulomb),
        ("stiction", p.stiction),
        ("stribeck_velocity", p.stribeck_velocity),
    ]);
    if let MicroDamping::VelocityDependent { vd } = p.micro_damping {
        pairs.push(("vd".to_owned(), vd));
    }
    Ok(PyFriction::new(AnyFriction::LuGre(m), "lugre", pairs))
}

/// The LuGre parameters of Canudas de Wit, Olsson, Åström and Lischinsky (1995), used by
/// the golden experiments (unit mass, SI units).
#[pyfunction]
fn lugre_canudas_1995() -> PyResult<PyFriction> {
    lugre_from(LuGreParams::canudas_1995())
}

/// LuGre with a Stribeck curve and viscous coefficient per direction (the virtual lab's
/// plant friction): `positive` and `negative` are `stribeck` maps (their `viscous` is `σ2`
/// of that direction).
#[pyfunction]
#[pyo3(signature = (sigma0, sigma1, positive, negative, vd=None))]
fn asymmetric_lugre(
    sigma0: f64,
    sigma1: f64,
    positive: &PyFriction,
    negative: &PyFriction,
    vd: Option<f64>,
) -> PyResult<PyFriction> {
    let (AnyFriction::Stribeck(p), AnyFriction::Stribeck(n)) = (positive.model, negative.model)
    else {
        return Err(errors::argument(format!(
            "asymmetric_lugre takes two stribeck maps, not {} and {}",
            positive.kind, negative.kind
        )));
    };
    let m = AsymmetricLuGreParams {
        sigma0,
        sigma1,
        micro_damping: micro_damping(vd),
        positive: *p.params(),
        negative: *n.params(),
    }
    .check()
    .map_err(|e| errors::friction(&e))?;
    let mut pairs = params(&[("sigma0", sigma0), ("sigma1", sigma1)]);
    pairs.extend(prefixed("positive.", positive));
    pairs.extend(prefixed("negative.", negative));
    if let Some(vd) = vd {
        pairs.push(("vd".to_owned(), vd));
    }
    Ok(PyFriction::new(AnyFriction::AsymmetricLuGre(m), "asymmetric_lugre", pairs))
}

fn golden_model(model: Option<&PyFriction>) -> AnyFriction {
    model.map_or(AnyFriction::LuGre(LuGre::canudas_1995()), |m| m.model)
}

fn series<'py>(py: Python<'py>, d: &Bound<'py, PyDict>, name: &str, v: Vec<f64>) -> PyResult<()> {
    d.set_item(name, from_vec(py, v))
}

/// Golden experiment 1, presliding: a unit mass under a slow force cycle of peak 1.425 N
/// (below the stiction level). Returns a dict of arrays `time`, `applied_force`,
/// `friction_force`, `displacement`, `velocity`, `bristle`.
#[pyfunction]
#[pyo3(signature = (model=None))]
fn presliding<'py>(py: Python<'py>, model: Option<&PyFriction>) -> PyResult<Bound<'py, PyDict>> {
    let m = golden_model(model);
    let r = py
        .detach(|| presliding_with(&m, &PreslidingConfig::default()))
        .map_err(|e| errors::friction(&e))?;
    let d = PyDict::new(py);
    series(py, &d, "time", r.time)?;
    series(py, &d, "applied_force", r.applied_force)?;
    series(py, &d, "friction_force", r.friction_force)?;
    series(py, &d, "displacement", r.displacement)?;
    series(py, &d, "velocity", r.velocity)?;
    series(py, &d, "bristle", r.bristle)?;
    Ok(d)
}

/// Golden experiment 2, frictional lag: velocity `1.5e-3 + 1e-3 cos(ωt)` for each `ω`.
/// Returns a list of dicts `omega`, `loop_area` (`∮F dv`), arrays `time`, `velocity`,
/// `friction` of the last period.
#[pyfunction]
#[pyo3(signature = (omegas, model=None))]
fn frictional_lag<'py>(
    py: Python<'py>,
    omegas: Vector<'py>,
    model: Option<&PyFriction>,
) -> PyResult<Bound<'py, PyList>> {
    let m = golden_model(model);
    let w = to_vec(&omegas);
    let loops = py
        .detach(|| frictional_lag_with(&m, &w, &LagConfig::default()))
        .map_err(|e| errors::friction(&e))?;
    let out = PyList::empty(py);
    for l in loops {
        let d = PyDict::new(py);
        d.set_item("omega", l.omega)?;
        d.set_item("loop_area", l.loop_area)?;
        series(py, &d, "time", l.time)?;
        series(py, &d, "velocity", l.velocity)?;
        series(py, &d, "friction", l.friction)?;
        out.append(d)?;
    }
    Ok(out)
}

/// Golden experiment 3, varying break-away force: the mass at rest pushed by
/// `u = rate · t` for each rate. Returns a list of dicts `rate`, `breakaway_force`,
/// `sliding_onset_force` (None when not seen), arrays `time`, `applied_force`, `friction`,
/// `displacement`, `velocity`.
#[pyfunction]
#[pyo3(signature = (rates, model=None))]
fn breakaway<'py>(
    py: Python<'py>,
    rates: Vector<'py>,
    model: Option<&PyFriction>,
) -> PyResult<Bound<'py, PyList>> {
    let m = golden_model(model);
    let r = to_vec(&rates);
    let runs = py
        .detach(|| breakaway_with(&m, &r, &BreakawayConfig::default()))
        .map_err(|e| errors::friction(&e))?;
    let out = PyList::empty(py);
    for b in runs {
        let d = PyDict::new(py);
        d.set_item("rate", b.rate)?;
        d.set_item("breakaway_force", b.breakaway_force)?;
        d.set_item("sliding_onset_force", b.sliding_onset_force)?;
        series(py, &d, "time", b.time)?;
        series(py, &d, "applied_force", b.applied_force)?;
        series(py, &d, "friction", b.friction)?;
        series(py, &d, "displacement", b.displacement)?;
        series(py, &d, "velocity", b.velocity)?;
        out.append(d)?;
    }
    Ok(out)
}

/// Golden experiment 4, stick-slip: the mass pulled through a spring `k = 2 N/m` at
/// 0.1 m/s for 40 s. Returns a dict: arrays `time`, `position`, `velocity`, `friction`,
/// `spring_force`, `slip_onsets`, and `period` (None with fewer than three onsets).
#[pyfunction]
#[pyo3(signature = (model=None))]
fn stick_slip<'py>(py: Python<'py>, model: Option<&PyFriction>) -> PyResult<Bound<'py, PyDict>> {
    let m = golden_model(model);
    let r = py
        .detach(|| stick_slip_with(&m, &StickSlipConfig::default()))
        .map_err(|e| errors::friction(&e))?;
    let d = PyDict::new(py);
    series(py, &d, "time", r.time)?;
    series(py, &d, "position", r.position)?;
    series(py, &d, "velocity", r.velocity)?;
    series(py, &d, "friction", r.friction)?;
    series(py, &d, "spring_force", r.spring_force)?;
    series(py, &d, "slip_onsets", r.slip_onsets)?;
    d.set_item("period", r.period)?;
    Ok(d)
}

/// Registers the class and functions on the `models` submodule.
///
/// # Errors
/// A Python error if a function cannot be added.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyFriction>()?;
    for f in [
        wrap_pyfunction!(none, m)?,
        wrap_pyfunction!(coulomb_viscous, m)?,
        wrap_pyfunction!(stribeck, m)?,
        wrap_pyfunction!(regularised, m)?,
        wrap_pyfunction!(karnopp, m)?,
        wrap_pyfunction!(directional, m)?,
        wrap_pyfunction!(filtered, m)?,
        wrap_pyfunction!(dahl, m)?,
        wrap_pyfunction!(lugre, m)?,
        wrap_pyfunction!(lugre_canudas_1995, m)?,
        wrap_pyfunction!(asymmetric_lugre, m)?,
        wrap_pyfunction!(presliding, m)?,
        wrap_pyfunction!(frictional_lag, m)?,
        wrap_pyfunction!(breakaway, m)?,
        wrap_pyfunction!(stick_slip, m)?,
    ] {
        m.add_function(f)?;
    }
    Ok(())
}
