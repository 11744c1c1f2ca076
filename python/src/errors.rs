//! Each crate's typed error becomes an exception of `friction_toolkit.errors` (defined in
//! Python so that a class can derive from both the toolkit's base and `ValueError`), with the
//! Rust message. Which class a variant maps to says whether the input is at fault
//! (`…InputError`, a `ValueError`) or the computation failed on valid input.

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyType;

/// The Python module that holds the exception classes.
const ERRORS_MODULE: &str = "friction_toolkit.errors";

/// An exception of class `class` (a name in `friction_toolkit.errors`) with `message`.
/// Should the package's Python part be missing (the native module imported on its own),
/// the nearest built-in class stands in, so that an error is never lost.
pub fn raise(class: &'static str, input_at_fault: bool, message: String) -> PyErr {
    Python::attach(|py| {
        let found = py
            .import(ERRORS_MODULE)
            .and_then(|m| m.getattr(class))
            .and_then(|c| c.cast_into::<PyType>().map_err(PyErr::from));
        match found {
            Ok(ty) => PyErr::from_type(ty, (message,)),
            Err(_) if input_at_fault => PyValueError::new_err(message),
            Err(_) => PyRuntimeError::new_err(message),
        }
    })
}

/// A bad argument found by the bindings themselves (an unknown option name, a missing
/// parameter), before any crate is called.
pub fn argument(message: impl Into<String>) -> PyErr {
    raise("ArgumentError", true, message.into())
}

/// `friction-models`: every error is a rejected parameter.
pub fn friction(e: &friction_models::FrictionError) -> PyErr {
    raise("FrictionModelError", true, e.to_string())
}

/// `control`: shapes, symmetry, definiteness, non-finite data, a singular or unsolvable
/// equation are the input's fault; an iteration that failed on valid data is not.
pub fn control(e: &control::ControlError) -> PyErr {
    use control::ControlError as E;
    let message = e.to_string();
    match e {
        E::NoStabilisingSolution { .. } => raise("NoStabilizingSolutionError", true, message),
        E::NoConvergence { .. } | E::EigenvalueFailure { .. } => {
            raise("ControlError", false, message)
        }
        _ => raise("ControlInputError", true, message),
    }
}

/// `observers`: every error is a rejected parameter, sample period, input or state.
pub fn observer(e: &observers::ObserverError) -> PyErr {
    raise("ObserverError", true, e.to_string())
}

/// `estimation`: bad or too few data are the input's fault; a fit that broke down, did not
/// converge or recovered a non-physical value refused to answer.
pub fn estimation(e: &estimation::EstimationError) -> PyErr {
    use estimation::EstimationError as E;
    let message = e.to_string();
    match e {
        E::NumericalBreakdown { .. }
        | E::Unphysical { .. }
        | E::FitFailed { .. }
        | E::ExperimentFailed { .. } => raise("IdentificationError", false, message),
        _ => raise("EstimationInputError", true, message),
    }
}

/// `experiments`: wrapped errors keep their crate's class; a bad scenario, id or file is the
/// input's fault.
pub fn experiment(e: &experiments::ExperimentError) -> PyErr {
    use experiments::ExperimentError as E;
    use experiments::sweep::SweepError;
    let message = e.to_string();
    match e {
        E::Friction(inner) => friction(inner),
        E::Control(inner) => control(inner),
        E::Estimation(inner) => estimation(inner),
        E::Observer(inner) => observer(inner),
        E::InvalidParameter { .. }
        | E::InvalidId { .. }
        | E::DuplicateId { .. }
        | E::UnknownScenario { .. }
        | E::Config { .. }
        | E::Sweep(
            SweepError::File { .. }
            | SweepError::Cell { .. }
            | SweepError::TooLarge { .. }
            | SweepError::Shard { .. },
        ) => raise("ExperimentInputError", true, message),
        _ => raise("ExperimentError", false, message),
    }
}
