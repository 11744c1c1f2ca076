//! `friction_toolkit._native.control`: the `control` crate's Riccati, Lyapunov and
//! zero-order-hold routines on NumPy arrays. The Python module `friction_toolkit.control`
//! gives them python-control's signatures and return order.

use control::riccati::{RiccatiOptions, RiccatiProblem, solve_care, solve_dare};
use control::{RiccatiSolution, c2d, dlyap, lyap};
use faer::Mat;
use numpy::{Complex64, PyArray1};
use pyo3::prelude::*;

use crate::arrays::{Matrix, Out2, from_complex, from_mat, to_mat, to_mat_opt};
use crate::errors;

/// `(X, closed-loop eigenvalues, G, relative residual)` of a Riccati solve.
type RiccatiTuple<'py> = (Out2<'py>, Bound<'py, PyArray1<Complex64>>, Out2<'py>, f64);

/// The owned data of a generalised Riccati problem, so that the solve runs without the GIL.
struct Owned {
    a: Mat<f64>,
    b: Mat<f64>,
    q: Mat<f64>,
    r: Mat<f64>,
    s: Option<Mat<f64>>,
    e: Option<Mat<f64>>,
}

impl Owned {
    fn solve(&self, discrete: bool) -> Result<RiccatiSolution, control::ControlError> {
        let mut problem =
            RiccatiProblem::new(self.a.as_ref(), self.b.as_ref(), self.q.as_ref(), self.r.as_ref());
        if let Some(s) = &self.s {
            problem = problem.with_cross(s.as_ref());
        }
        if let Some(e) = &self.e {
            problem = problem.with_descriptor(e.as_ref());
        }
        let options = RiccatiOptions::default();
        if discrete { solve_dare(&problem, &options) } else { solve_care(&problem, &options) }
    }
}

#[allow(clippy::too_many_arguments)]
fn riccati<'py>(
    py: Python<'py>,
    discrete: bool,
    a: &Matrix<'py>,
    b: &Matrix<'py>,
    q: &Matrix<'py>,
    r: &Matrix<'py>,
    s: Option<&Matrix<'py>>,
    e: Option<&Matrix<'py>>,
) -> PyResult<RiccatiTuple<'py>> {
    let owned = Owned {
        a: to_mat(a),
        b: to_mat(b),
        q: to_mat(q),
        r: to_mat(r),
        s: to_mat_opt(s),
        e: to_mat_opt(e),
    };
    let sol = py.detach(|| owned.solve(discrete)).map_err(|e| errors::control(&e))?;
    Ok((
        from_mat(py, &sol.x),
        from_complex(py, sol.l.iter().map(|p| (p.re, p.im))),
        from_mat(py, &sol.g),
        sol.residual,
    ))
}

/// Stabilising solution of the generalised continuous-time algebraic Riccati equation
/// `AᵀXE + EᵀXA − (EᵀXB + S)R⁻¹(BᵀXE + Sᵀ) + Q = 0`.
///
/// Returns `(X, L, G, residual)`: `L` the closed-loop eigenvalues (of `E⁻¹(A − BG)`),
/// `G = R⁻¹(BᵀXE + Sᵀ)` and the checked relative residual of `X`.
#[pyfunction]
#[pyo3(signature = (a, b, q, r, s=None, e=None))]
fn care<'py>(
    py: Python<'py>,
    a: Matrix<'py>,
    b: Matrix<'py>,
    q: Matrix<'py>,
    r: Matrix<'py>,
    s: Option<Matrix<'py>>,
    e: Option<Matrix<'py>>,
) -> PyResult<RiccatiTuple<'py>> {
    riccati(py, false, &a, &b, &q, &r, s.as_ref(), e.as_ref())
}

/// Stabilising solution of the generalised discrete-time algebraic Riccati equation
/// `AᵀXA − EᵀXE − (AᵀXB + S)(R + BᵀXB)⁻¹(BᵀXA + Sᵀ) + Q = 0`.
///
/// Returns `(X, L, G, residual)` with `G = (R + BᵀXB)⁻¹(BᵀXA + Sᵀ)`.
#[pyfunction]
#[pyo3(signature = (a, b, q, r, s=None, e=None))]
fn dare<'py>(
    py: Python<'py>,
    a: Matrix<'py>,
    b: Matrix<'py>,
    q: Matrix<'py>,
    r: Matrix<'py>,
    s: Option<Matrix<'py>>,
    e: Option<Matrix<'py>>,
) -> PyResult<RiccatiTuple<'py>> {
    riccati(py, true, &a, &b, &q, &r, s.as_ref(), e.as_ref())
}

/// `X` of the continuous Lyapunov equation `AX + XAᵀ + Q = 0` (python-control's
/// `lyap(A, Q)`) and its relative residual.
#[pyfunction]
#[pyo3(name = "lyap")]
fn lyap_py<'py>(py: Python<'py>, a: Matrix<'py>, q: Matrix<'py>) -> PyResult<(Out2<'py>, f64)> {
    let (a, q) = (to_mat(&a), to_mat(&q));
    let sol = py.detach(|| lyap(&a, &q)).map_err(|e| errors::control(&e))?;
    Ok((from_mat(py, &sol.x), sol.residual))
}

/// `X` of the discrete Lyapunov (Stein) equation `AXAᵀ − X + Q = 0` (python-control's
/// `dlyap(A, Q)`) and its relative residual.
#[pyfunction]
#[pyo3(name = "dlyap")]
fn dlyap_py<'py>(py: Python<'py>, a: Matrix<'py>, q: Matrix<'py>) -> PyResult<(Out2<'py>, f64)> {
    let (a, q) = (to_mat(&a), to_mat(&q));
    let sol = py.detach(|| dlyap(&a, &q)).map_err(|e| errors::control(&e))?;
    Ok((from_mat(py, &sol.x), sol.residual))
}

/// Zero-order-hold discretisation `(A_d, B_d)` of `ẋ = Ax + Bu` with sample period `dt`
/// (the matrix exponential of the augmented matrix `[[A, B], [0, 0]]·dt`).
#[pyfunction]
#[pyo3(name = "zoh")]
fn zoh_py<'py>(
    py: Python<'py>,
    a: Matrix<'py>,
    b: Matrix<'py>,
    dt: f64,
) -> PyResult<(Out2<'py>, Out2<'py>)> {
    let (a, b) = (to_mat(&a), to_mat(&b));
    let (ad, bd) = py.detach(|| c2d(&a, &b, dt)).map_err(|e| errors::control(&e))?;
    Ok((from_mat(py, &ad), from_mat(py, &bd)))
}

/// Registers the functions on the `control` submodule.
///
/// # Errors
/// A Python error if a function cannot be added.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(care, m)?)?;
    m.add_function(wrap_pyfunction!(dare, m)?)?;
    m.add_function(wrap_pyfunction!(lyap_py, m)?)?;
    m.add_function(wrap_pyfunction!(dlyap_py, m)?)?;
    m.add_function(wrap_pyfunction!(zoh_py, m)?)?;
    Ok(())
}
