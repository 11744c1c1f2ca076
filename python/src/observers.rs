//! `friction_toolkit._native.observers`: the `observers` crate's friction observers, stepped
//! one sample at a time or run over arrays of the signals they read.

use friction_models::{AnyFriction, DahlParams};
use observers::{
    AdaptiveLuGreObserver, AdaptiveLuGreObserverParams, DahlObserver, DahlObserverParams,
    DisturbanceObserver, DisturbanceObserverParams, FrictionObserver, Gain, LuGreObserver,
    LuGreObserverParams, ObserverInput,
};
use pyo3::prelude::*;

use crate::arrays::{Out1, Vector, from_vec, to_vec};
use crate::errors;
use crate::models::PyFriction;

/// The observers of the crate, picked at run time by the Python caller.
#[derive(Clone, Copy)]
enum AnyObserver {
    Dahl(DahlObserver),
    LuGre(LuGreObserver),
    Disturbance(DisturbanceObserver),
    Adaptive(AdaptiveLuGreObserver),
}

impl AnyObserver {
    fn get(&self) -> &dyn FrictionObserver {
        match self {
            Self::Dahl(o) => o,
            Self::LuGre(o) => o,
            Self::Disturbance(o) => o,
            Self::Adaptive(o) => o,
        }
    }

    fn get_mut(&mut self) -> &mut dyn FrictionObserver {
        match self {
            Self::Dahl(o) => o,
            Self::LuGre(o) => o,
            Self::Disturbance(o) => o,
            Self::Adaptive(o) => o,
        }
    }
}

/// A friction observer with its state. `estimate` gives `F̂_k` for the control
/// `u_k = v_k + F̂_k`; `update` advances the state over the sample with the inputs held.
#[pyclass(name = "Observer", module = "friction_toolkit.observers")]
pub struct PyObserver {
    observer: AnyObserver,
    kind: &'static str,
}

fn input(velocity: f64, control: f64, passive_output: f64, applied: f64) -> ObserverInput {
    ObserverInput { velocity, control, passive_output, applied }
}

/// An optional signal as a vector of `n` samples (absent: zeros).
fn signal(name: &str, s: Option<&Vector<'_>>, n: usize) -> PyResult<Option<Vec<f64>>> {
    match s.map(to_vec) {
        None => Ok(None),
        Some(v) if v.len() == n => Ok(Some(v)),
        Some(v) => Err(errors::argument(format!(
            "{name} has {} samples, velocity {n}: they must match",
            v.len()
        ))),
    }
}

#[pymethods]
impl PyObserver {
    /// The estimate `F̂_k` for these inputs at the current state.
    #[pyo3(signature = (velocity, control=0.0, passive_output=0.0, applied=0.0))]
    fn estimate(&self, velocity: f64, control: f64, passive_output: f64, applied: f64) -> f64 {
        self.observer.get().estimate(&input(velocity, control, passive_output, applied))
    }

    /// Advances the state over one sample period `h` with the inputs held.
    #[pyo3(signature = (h, velocity, control=0.0, passive_output=0.0, applied=0.0))]
    fn update(
        &mut self,
        h: f64,
        velocity: f64,
        control: f64,
        passive_output: f64,
        applied: f64,
    ) -> PyResult<()> {
        self.observer
            .get_mut()
            .update(&input(velocity, control, passive_output, applied), h)
            .map_err(|e| errors::observer(&e))
    }

    /// Back to the initial state.
    fn reset(&mut self) {
        self.observer.get_mut().reset();
    }

    /// The scalar state (bristle estimate `ẑ`, or `d̂` for the disturbance observer).
    #[getter]
    fn state(&self) -> f64 {
        self.observer.get().state()
    }

    /// The observer's kind, e.g. `"lugre"`.
    #[getter]
    fn kind(&self) -> &'static str {
        self.kind
    }

    /// The friction level `θ̂` of the adaptive LuGre observer (None for the others).
    #[getter]
    fn level(&self) -> Option<f64> {
        match &self.observer {
            AnyObserver::Adaptive(o) => Some(o.level()),
            _ => None,
        }
    }

    /// Runs the observer over sampled signals (all of `velocity`'s length; absent ones are
    /// zero): at each sample `F̂_k = estimate(inputs_k)`, then `update(inputs_k, h)`. Without
    /// `applied` the estimate is taken as fed back, `applied_k = control_k + F̂_k`. Returns
    /// `(estimate, state)` with `state_k` the state `F̂_k` was read from. Continues from the
    /// current state (call `reset` first for a fresh run); the loop runs without the GIL.
    #[pyo3(signature = (h, velocity, control=None, passive_output=None, applied=None))]
    fn run<'py>(
        &mut self,
        py: Python<'py>,
        h: f64,
        velocity: Vector<'py>,
        control: Option<Vector<'py>>,
        passive_output: Option<Vector<'py>>,
        applied: Option<Vector<'py>>,
    ) -> PyResult<(Out1<'py>, Out1<'py>)> {
        let v = to_vec(&velocity);
        let n = v.len();
        let u = signal("control", control.as_ref(), n)?;
        let y = signal("passive_output", passive_output.as_ref(), n)?;
        let a = signal("applied", applied.as_ref(), n)?;
        let at = |s: &Option<Vec<f64>>, k: usize| s.as_ref().map_or(0.0, |s| s[k]);
        let mut observer = self.observer;
        let run = py.detach(|| {
            let (mut estimates, mut states) = (Vec::with_capacity(n), Vec::with_capacity(n));
            for (k, &vk) in v.iter().enumerate() {
                let mut sample = input(vk, at(&u, k), at(&y, k), at(&a, k));
                let o = observer.get_mut();
                let f_hat = o.estimate(&sample);
                if a.is_none() {
                    sample.applied = sample.control + f_hat;
                }
                states.push(o.state());
                estimates.push(f_hat);
                o.update(&sample, h)?;
            }
            Ok::<_, observers::ObserverError>((estimates, states))
        });
        let (estimates, states) = run.map_err(|e| errors::observer(&e))?;
        self.observer = observer;
        Ok((from_vec(py, estimates), from_vec(py, states)))
    }

    fn __repr__(&self) -> String {
        format!("Observer.{}(state={})", self.kind, self.observer.get().state())
    }
}

/// The correction term from the keyword arguments: `k` (Theorem 3.2, injection of the
/// state-feedback output), `rho` (Theorem 3.1, the passive output) or neither (a copy of
/// the model).
fn gain(k: Option<f64>, rho: Option<f64>) -> PyResult<Gain> {
    match (k, rho) {
        (None, None) => Ok(Gain::None),
        (Some(k), None) => Ok(Gain::Control { k }),
        (None, Some(rho)) => Ok(Gain::PassiveOutput { rho }),
        (Some(_), Some(_)) => {
            Err(errors::argument("give k (Theorem 3.2) or rho (Theorem 3.1), not both"))
        }
    }
}

/// The Dahl observer (thesis eq. 12–13) copying `model` (a `models.dahl`).
#[pyfunction]
#[pyo3(signature = (model, k=None, rho=None))]
fn dahl(model: &PyFriction, k: Option<f64>, rho: Option<f64>) -> PyResult<PyObserver> {
    let AnyFriction::Dahl(m) = model.model else {
        return Err(errors::argument("the Dahl observer copies a models.dahl model"));
    };
    let friction: DahlParams = *m.params();
    let o = DahlObserverParams { friction, gain: gain(k, rho)? }
        .check()
        .map_err(|e| errors::observer(&e))?;
    Ok(PyObserver { observer: AnyObserver::Dahl(o), kind: "dahl" })
}

fn lugre_params(model: &PyFriction, what: &str) -> PyResult<friction_models::LuGreParams> {
    match model.model {
        AnyFriction::LuGre(m) => Ok(*m.params()),
        _ => Err(errors::argument(format!("the {what} copies a models.lugre model"))),
    }
}

/// The LuGre observer (thesis eq. 10–11) copying `model` (a `models.lugre`).
#[pyfunction]
#[pyo3(signature = (model, k=None, rho=None))]
fn lugre(model: &PyFriction, k: Option<f64>, rho: Option<f64>) -> PyResult<PyObserver> {
    let friction = lugre_params(model, "LuGre observer")?;
    let o = LuGreObserverParams { friction, gain: gain(k, rho)? }
        .check()
        .map_err(|e| errors::observer(&e))?;
    Ok(PyObserver { observer: AnyObserver::LuGre(o), kind: "lugre" })
}

/// The model-free disturbance observer of `J ω̇ = u − d`, both error poles at
/// `−bandwidth`; it reads `velocity` and `applied`.
#[pyfunction]
fn disturbance(inertia: f64, bandwidth: f64) -> PyResult<PyObserver> {
    let o = DisturbanceObserverParams { inertia, bandwidth }
        .check()
        .map_err(|e| errors::observer(&e))?;
    Ok(PyObserver { observer: AnyObserver::Disturbance(o), kind: "disturbance" })
}

/// The adaptive LuGre observer `F = θ(σ0z + σ1ż) + σ2v`, which also estimates the friction
/// level `θ` (projected onto `[min_level, max_level]`); it reads `velocity` and
/// `passive_output`. `initial_level` is `θ̂(0)`, 1 for the nominal model.
#[pyfunction]
#[pyo3(signature = (model, rho, adaptation_gain, min_level, max_level, initial_level=1.0))]
fn adaptive_lugre(
    model: &PyFriction,
    rho: f64,
    adaptation_gain: f64,
    min_level: f64,
    max_level: f64,
    initial_level: f64,
) -> PyResult<PyObserver> {
    let friction = lugre_params(model, "adaptive LuGre observer")?;
    let o = AdaptiveLuGreObserverParams {
        friction,
        rho,
        adaptation_gain,
        initial_level,
        min_level,
        max_level,
    }
    .check()
    .map_err(|e| errors::observer(&e))?;
    Ok(PyObserver { observer: AnyObserver::Adaptive(o), kind: "adaptive_lugre" })
}

/// Registers the class and functions on the `observers` submodule.
///
/// # Errors
/// A Python error if a function cannot be added.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyObserver>()?;
    m.add_function(wrap_pyfunction!(dahl, m)?)?;
    m.add_function(wrap_pyfunction!(lugre, m)?)?;
    m.add_function(wrap_pyfunction!(disturbance, m)?)?;
    m.add_function(wrap_pyfunction!(adaptive_lugre, m)?)?;
    Ok(())
}
