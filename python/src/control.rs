//! `friction_toolkit._native.control`: the `control` crate's Riccati, Lyapunov and
//! zero-order-hold routines on NumPy arrays. The Python module `friction_toolkit.control`
//! gives them python-control's signatures and return order.

use control::discretize::{Discretisation, c2d_state_space};
use control::lyapunov::{
    LyapunovOptions, dlyap_descriptor, lyap_descriptor, solve_stein, solve_sylvester,
};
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

/// `X` of python-control's `lyap(A, Q, C)`, the Sylvester equation `AX + XQ + C = 0`
/// (`A` n × n, `Q` m × m, `C` n × m), and its relative residual.
#[pyfunction]
fn sylvester<'py>(
    py: Python<'py>,
    a: Matrix<'py>,
    q: Matrix<'py>,
    c: Matrix<'py>,
) -> PyResult<(Out2<'py>, f64)> {
    let (a, q, minus_c) = (to_mat(&a), to_mat(&q), faer::Scale(-1.0) * to_mat(&c));
    let sol = py
        .detach(|| {
            solve_sylvester(a.as_ref(), q.as_ref(), minus_c.as_ref(), &LyapunovOptions::default())
        })
        .map_err(|e| errors::control(&e))?;
    Ok((from_mat(py, &sol.x), sol.residual))
}

/// `X` of python-control's `dlyap(A, Q, C)`, the Stein equation `AXQᵀ − X + C = 0`, and
/// its relative residual.
#[pyfunction]
fn stein<'py>(
    py: Python<'py>,
    a: Matrix<'py>,
    q: Matrix<'py>,
    c: Matrix<'py>,
) -> PyResult<(Out2<'py>, f64)> {
    let (a, qt, c) = (to_mat(&a), to_mat(&q).transpose().to_owned(), to_mat(&c));
    let sol = py
        .detach(|| solve_stein(a.as_ref(), qt.as_ref(), c.as_ref(), &LyapunovOptions::default()))
        .map_err(|e| errors::control(&e))?;
    Ok((from_mat(py, &sol.x), sol.residual))
}

/// `X` of the generalised Lyapunov equation `AXEᵀ + EXAᵀ + Q = 0` (`discrete = False`)
/// or `AXAᵀ − EXEᵀ + Q = 0` (`discrete = True`), and its relative residual.
#[pyfunction]
#[pyo3(name = "lyap_descriptor")]
fn lyap_descriptor_py<'py>(
    py: Python<'py>,
    a: Matrix<'py>,
    q: Matrix<'py>,
    e: Matrix<'py>,
    discrete: bool,
) -> PyResult<(Out2<'py>, f64)> {
    let (a, q, e) = (to_mat(&a), to_mat(&q), to_mat(&e));
    let options = LyapunovOptions::default();
    let sol = py
        .detach(|| {
            if discrete {
                dlyap_descriptor(&a, &q, &e, &options)
            } else {
                lyap_descriptor(&a, &q, &e, &options)
            }
        })
        .map_err(|e| errors::control(&e))?;
    Ok((from_mat(py, &sol.x), sol.residual))
}

/// `(A_d, B_d, C_d, D_d)` of SciPy's `cont2discrete((A, B, C, D), dt, method, alpha)`:
/// `method` one of zoh, foh, impulse, bilinear (tustin), euler (forward_diff),
/// backward_diff, gbt (with `alpha`).
#[pyfunction]
#[pyo3(signature = (a, b, c, d, dt, method, alpha=None))]
#[allow(clippy::too_many_arguments, clippy::many_single_char_names)]
fn cont2discrete<'py>(
    py: Python<'py>,
    a: Matrix<'py>,
    b: Matrix<'py>,
    c: Matrix<'py>,
    d: Matrix<'py>,
    dt: f64,
    method: &str,
    alpha: Option<f64>,
) -> PyResult<(Out2<'py>, Out2<'py>, Out2<'py>, Out2<'py>)> {
    let Some(method) = Discretisation::from_name(method, alpha) else {
        return Err(errors::argument(format!(
            "unknown discretisation method {method:?} (zoh, foh, impulse, bilinear, tustin, \
             euler, forward_diff, backward_diff, or gbt with alpha)"
        )));
    };
    let (a, b, c, d) = (to_mat(&a), to_mat(&b), to_mat(&c), to_mat(&d));
    let sys = py
        .detach(|| c2d_state_space(&a, &b, &c, &d, dt, method))
        .map_err(|e| errors::control(&e))?;
    Ok((from_mat(py, &sys.a), from_mat(py, &sys.b), from_mat(py, &sys.c), from_mat(py, &sys.d)))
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
    m.add_function(wrap_pyfunction!(sylvester, m)?)?;
    m.add_function(wrap_pyfunction!(stein, m)?)?;
    m.add_function(wrap_pyfunction!(lyap_descriptor_py, m)?)?;
    m.add_function(wrap_pyfunction!(cont2discrete, m)?)?;
    Ok(())
}
