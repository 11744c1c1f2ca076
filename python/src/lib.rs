//! The native half of the Python package `friction_toolkit` (PyO3 + the `numpy` crate):
//! thin wrappers over the workspace's crates, NumPy arrays in and out. The Python modules
//! `friction_toolkit.models`, `.identify`, `.observers`, `.control` and `.experiments`
//! give them their Python signatures; nothing is computed twice.
//!
//! | module | wraps | what |
//! | --- | --- | --- |
//! | [`errors`] | every crate's error | the exception classes of `friction_toolkit.errors` |
//! | [`arrays`] | numpy ↔ faer / `Vec` | owned copies, so the GIL can be released |
//! | [`models`] | `friction-models` | checked models over arrays, the golden LuGre experiments |
//! | [`identify`] | `estimation` | the fits with their reports |
//! | [`observers`] | `observers` | step or run the friction observers |
//! | [`control`] | `control` | CARE/DARE (cross term, descriptor), Lyapunov, ZOH |
//! | [`experiments`] | `experiments` | scenarios and sweeps |
//!
//! Modules depend on `errors` and `arrays` only (and `observers` on `models`' class).
//! Inputs are checked before a crate is called or by the crate itself, so no panic reaches
//! Python; long loops run in `Python::detach` (without the GIL).
//!
//! Its examples are Python, run by pytest (`python/tests/test_readme.py` runs this one, the
//! package README's):
//!
//! ```python
//! import numpy as np
//! from friction_toolkit import control, models
//!
//! K, S, E = control.lqr([[0, 1], [0, 0]], [[0], [1]], np.eye(2), [[1]])
//! force, z = models.lugre_canudas_1995().simulate(np.full(1000, 1e-3), dt=1e-4)
//! ```
#![deny(missing_docs)]
// PyO3 extracts every argument by value; most are only read.
#![allow(clippy::needless_pass_by_value)]

pub mod arrays;
pub mod control;
pub mod errors;
pub mod experiments;
pub mod identify;
pub mod models;
pub mod observers;

use pyo3::prelude::*;

/// Adds the submodules `models`, `identify`, `observers`, `control` and `experiments`.
///
/// # Errors
/// A Python error if a submodule cannot be created.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    for (name, add) in [
        ("models", models::register as fn(&Bound<'_, PyModule>) -> PyResult<()>),
        ("identify", identify::register),
        ("observers", observers::register),
        ("control", control::register),
        ("experiments", experiments::register),
    ] {
        let sub = PyModule::new(py, name)?;
        add(&sub)?;
        m.add_submodule(&sub)?;
    }
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}

/// The extension module `friction_toolkit._native`.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    register(m)
}
