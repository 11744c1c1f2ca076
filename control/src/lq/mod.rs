//! LQ design: python-control's and MATLAB's `lqr` / `dlqr`, and the fixed-size fast path
//! of the per-sample designs.
//!
//! | python-control / MATLAB | here |
//! | --- | --- |
//! | `K, S, E = lqr(A, B, Q, R)` | `let Lqr { k, s, e, .. } = lqr(&a, &b, &q, &r)?` |
//! | `K, S, E = lqr(A, B, Q, R, N)` | [`lqr_cross`]`(&a, &b, &q, &r, &n)` |
//! | `K, S, E = dlqr(A, B, Q, R)` / `dlqr(A, B, Q, R, N)` | [`dlqr`] / [`dlqr_cross`] |
//! | scalar `R` for one input | `lqr(&a, &b, &q, 1.0)` |
//!
//! `u = −Kx`; `S` is the stabilising Riccati solution, `E` the closed-loop eigenvalues
//! (of `A − BK`). Matrices go in through [`AsMatRef`] (faer or nalgebra, dynamic or
//! static, or an `f64`) and come out as faer [`Mat`]; [`Lqr::into_tuple`] gives
//! `(K, S, E)` in python-control's order. Every design type has
//! [`ClosedLoopPoles::closed_loop_poles`].
//!
//! - [`lqr`] / [`dlqr`] (and the `_with` forms taking [`RiccatiOptions`]): any size and
//!   number of inputs, solved by [`crate::riccati`].
//! - [`lqr_static`] / [`dlqr_static`]: static sizes and one input, for the small
//!   per-sample designs of the controllers: the structure-preserving doubling on stack
//!   matrices (module `stack`), checked exactly as the reference solvers check, with the
//!   reference solver as fallback, so their answer is always a checked one.
//! - [`lqr_warm_static`] / [`dlqr_warm_static`]: the per-sample fast path of a slowly
//!   moving design. From the previous sample's `S`, at most [`WARM_MAX_STEPS`]
//!   Newton–Kleinman / Hewer steps, each a Lyapunov/Stein solve in the `N(N+1)/2`
//!   symmetric unknowns (for `N = 3` a 6×6 LU on the stack); the same self-check as the
//!   cold path, and the cold path whenever the iteration or the check fails.

mod warm;

use faer::{Mat, c64};
use nalgebra::{RowSVector, SMatrix, SVector};

use crate::error::{ControlError, Equation};
pub use crate::lq::warm::{WARM_MAX_STEPS, WARM_TOLERANCE};
use crate::matrix::AsMatRef;
use crate::riccati::{self, Method, RiccatiOptions, RiccatiProblem, RiccatiSolution};
pub use crate::stack::{LqDesignN, Solver};

/// The closed-loop eigenvalues of a design, the same accessor on every design type
/// ([`Lqr`], [`LqDesignN`], [`RiccatiSolution`]).
pub trait ClosedLoopPoles {
    /// Eigenvalues of the closed loop `A − BK` (`E⁻¹(A − BK)` for a descriptor problem).
    ///
    /// # Errors
    /// [`ControlError::EigenvalueFailure`] if they have to be computed and the eigenvalue
    /// iteration fails (only [`LqDesignN`], whose per-sample designs skip them).
    fn closed_loop_poles(&self) -> Result<Vec<c64>, ControlError>;
}

impl ClosedLoopPoles for RiccatiSolution {
    fn closed_loop_poles(&self) -> Result<Vec<c64>, ControlError> {
        Ok(self.l.clone())
    }
}

impl<const N: usize> ClosedLoopPoles for LqDesignN<N> {
    fn closed_loop_poles(&self) -> Result<Vec<c64>, ControlError> {
        let acl = &self.closed_loop;
        Mat::from_fn(N, N, |i, j| acl[(i, j)])
            .eigenvalues()
            .map_err(|_| ControlError::EigenvalueFailure { name: "A − bK" })
    }
}

/// An LQ design, named as python-control's `K, S, E = lqr(A, B, Q, R)`.
#[derive(Debug, Clone)]
pub struct Lqr {
    /// The gain `K` (m × n), `u = −Kx`.
    pub k: Mat<f64>,
    /// The stabilising Riccati solution `S` (n × n, symmetric).
    pub s: Mat<f64>,
    /// The closed-loop eigenvalues `E` (of `A − BK`).
    pub e: Vec<c64>,
    /// Relative residual of `S` in its Riccati equation.
    pub residual: f64,
    /// Sign-function or doubling iterations.
    pub iterations: usize,
    /// The algorithm that produced `S`.
    pub method: Method,
}

impl Lqr {
    /// `(K, S, E)`, python-control's and MATLAB's order.
    #[must_use]
    pub fn into_tuple(self) -> (Mat<f64>, Mat<f64>, Vec<c64>) {
        (self.k, self.s, self.e)
    }
}

impl ClosedLoopPoles for Lqr {
    fn closed_loop_poles(&self) -> Result<Vec<c64>, ControlError> {
        Ok(self.e.clone())
    }
}

impl From<RiccatiSolution> for Lqr {
    fn from(sol: RiccatiSolution) -> Self {
        Self {
            k: sol.g,
            s: sol.x,
            e: sol.l,
            residual: sol.residual,
            iterations: sol.iterations,
            method: sol.method,
        }
    }
}

/// Continuous LQ design (SPEC §3.1; python-control's and MATLAB's `lqr`): the cost
/// `∫ xᵀQx + uᵀRu dt`, the stabilising solution `S` of `AᵀS + SA − SBR⁻¹BᵀS + Q = 0`,
/// `K = R⁻¹BᵀS`.
///
/// # Errors
/// See [`riccati::care`].
///
/// # Example
/// ```
/// use control::{Lqr, lqr};
/// use control::faer::mat;
/// // Double integrator, Q = I, R = 1 (a scalar for one input): K = [1, √3].
/// let a = mat![[0.0, 1.0], [0.0, 0.0]];
/// let b = mat![[0.0], [1.0]];
/// let q = mat![[1.0, 0.0], [0.0, 1.0]];
/// let Lqr { k, s, e, .. } = lqr(&a, &b, &q, 1.0)?;
/// assert!((k[(0, 0)] - 1.0).abs() < 1e-12 && (k[(0, 1)] - 3f64.sqrt()).abs() < 1e-12);
/// assert!((s[(0, 0)] - 3f64.sqrt()).abs() < 1e-12);
/// assert!(e.iter().all(|p| p.re < 0.0));
/// # Ok::<(), control::ControlError>(())
/// ```
pub fn lqr(
    a: impl AsMatRef,
    b: impl AsMatRef,
    q: impl AsMatRef,
    r: impl AsMatRef,
) -> Result<Lqr, ControlError> {
    lqr_with(a, b, q, r, &RiccatiOptions::default())
}

/// [`lqr`] with explicit solver options.
///
/// # Errors
/// See [`riccati::care`].
pub fn lqr_with(
    a: impl AsMatRef,
    b: impl AsMatRef,
    q: impl AsMatRef,
    r: impl AsMatRef,
    options: &RiccatiOptions,
) -> Result<Lqr, ControlError> {
    riccati::care_with(a, b, q, r, options).map(Lqr::from)
}

/// Discrete LQ design (SPEC §3.1; python-control's and MATLAB's `dlqr`): the cost
/// `Σ xₖᵀQxₖ + uₖᵀRuₖ`, the stabilising solution of
/// `S = AᵀSA − AᵀSB(R + BᵀSB)⁻¹BᵀSA + Q`, `K = (R + BᵀSB)⁻¹BᵀSA`.
///
/// # Errors
/// See [`riccati::dare`].
pub fn dlqr(
    a: impl AsMatRef,
    b: impl AsMatRef,
    q: impl AsMatRef,
    r: impl AsMatRef,
) -> Result<Lqr, ControlError> {
    dlqr_with(a, b, q, r, &RiccatiOptions::default())
}

/// [`dlqr`] with explicit solver options.
///
/// # Errors
/// See [`riccati::dare`].
pub fn dlqr_with(
    a: impl AsMatRef,
    b: impl AsMatRef,
    q: impl AsMatRef,
    r: impl AsMatRef,
    options: &RiccatiOptions,
) -> Result<Lqr, ControlError> {
    riccati::dare_with(a, b, q, r, options).map(Lqr::from)
}

/// Continuous LQ design with a cross weight `N` (n × m; python-control's
/// `lqr(A, B, Q, R, N)`): the cost `∫ xᵀQx + 2xᵀNu + uᵀRu dt`, the stabilising solution
/// of `AᵀS + SA − (SB + N)R⁻¹(BᵀS + Nᵀ) + Q = 0`, `K = R⁻¹(BᵀS + Nᵀ)`. Solved by
/// [`riccati::solve_care`] with [`RiccatiProblem::with_cross`], so `Q` may be indefinite
/// as long as a stabilising solution exists.
///
/// # Errors
/// See [`riccati::solve_care`] (`N` must be n × m and finite; errors name it `"S"`, the
/// cross term's name in [`crate::riccati`]).
///
/// # Example
/// ```
/// use control::lq::lqr_cross;
/// // a = 0, b = q = r = 1, n = 1/2: −(s + 1/2)² + 1 = 0 gives s = 1/2, K = s + n = 1.
/// let d = lqr_cross(0.0, 1.0, 1.0, 1.0, 0.5)?;
/// assert!((d.s[(0, 0)] - 0.5).abs() < 1e-12 && (d.k[(0, 0)] - 1.0).abs() < 1e-12);
/// # Ok::<(), control::ControlError>(())
/// ```
pub fn lqr_cross(
    a: impl AsMatRef,
    b: impl AsMatRef,
    q: impl AsMatRef,
    r: impl AsMatRef,
    n: impl AsMatRef,
) -> Result<Lqr, ControlError> {
    lqr_cross_with(a, b, q, r, n, &RiccatiOptions::default())
}

/// [`lqr_cross`] with explicit solver options.
///
/// # Errors
/// See [`riccati::solve_care`].
pub fn lqr_cross_with(
    a: impl AsMatRef,
    b: impl AsMatRef,
    q: impl AsMatRef,
    r: impl AsMatRef,
    n: impl AsMatRef,
    options: &RiccatiOptions,
) -> Result<Lqr, ControlError> {
    let problem =
        RiccatiProblem::new(a.as_mat_ref(), b.as_mat_ref(), q.as_mat_ref(), r.as_mat_ref())
            .with_cross(n.as_mat_ref());
    riccati::solve_care(&problem, options).map(Lqr::from)
}

/// Discrete LQ design with a cross weight `N` (python-control's `dlqr(A, B, Q, R, N)`):
/// the cost `Σ xₖᵀQxₖ + 2xₖᵀNuₖ + uₖᵀRuₖ`, the stabilising solution of
/// `S = AᵀSA − (AᵀSB + N)(R + BᵀSB)⁻¹(BᵀSA + Nᵀ) + Q`, `K = (R + BᵀSB)⁻¹(BᵀSA + Nᵀ)`.
///
/// # Errors
/// See [`riccati::solve_dare`] (`N` must be n × m and finite; errors name it `"S"`).
pub fn dlqr_cross(
    a: impl AsMatRef,
    b: impl AsMatRef,
    q: impl AsMatRef,
    r: impl AsMatRef,
    n: impl AsMatRef,
) -> Result<Lqr, ControlError> {
    dlqr_cross_with(a, b, q, r, n, &RiccatiOptions::default())
}

/// [`dlqr_cross`] with explicit solver options.
///
/// # Errors
/// See [`riccati::solve_dare`].
pub fn dlqr_cross_with(
    a: impl AsMatRef,
    b: impl AsMatRef,
    q: impl AsMatRef,
    r: impl AsMatRef,
    n: impl AsMatRef,
    options: &RiccatiOptions,
) -> Result<Lqr, ControlError> {
    let problem =
        RiccatiProblem::new(a.as_mat_ref(), b.as_mat_ref(), q.as_mat_ref(), r.as_mat_ref())
            .with_cross(n.as_mat_ref());
    riccati::solve_dare(&problem, options).map(Lqr::from)
}

/// Static-size continuous LQ design with one input: `(A, b, Q, r)` as in [`lqr`].
///
/// # Errors
/// See [`riccati::care`].
///
/// # Example
/// ```
/// use control::lq::lqr_static;
/// use nalgebra::{Matrix2, Vector2};
/// // Double integrator, Q = I, r = 1: L = [1, √3].
/// let a = Matrix2::new(0.0, 1.0, 0.0, 0.0);
/// let b = Vector2::new(0.0, 1.0);
/// let design = lqr_static(&a, &b, &Matrix2::identity(), 1.0)?;
/// assert!((design.gain[0] - 1.0).abs() < 1e-10);
/// assert!((design.gain[1] - 3f64.sqrt()).abs() < 1e-10);
/// # Ok::<(), control::ControlError>(())
/// ```
pub fn lqr_static<const N: usize>(
    a: &SMatrix<f64, N, N>,
    b: &SVector<f64, N>,
    q: &SMatrix<f64, N, N>,
    r: f64,
) -> Result<LqDesignN<N>, ControlError> {
    lqr_static_with(a, b, q, r, &RiccatiOptions::default())
}

/// [`lqr_static`] with explicit solver options.
///
/// # Errors
/// See [`riccati::care`].
pub fn lqr_static_with<const N: usize>(
    a: &SMatrix<f64, N, N>,
    b: &SVector<f64, N>,
    q: &SMatrix<f64, N, N>,
    r: f64,
    options: &RiccatiOptions,
) -> Result<LqDesignN<N>, ControlError> {
    static_design(Equation::Continuous, a, b, q, r, options)
}

/// Static-size discrete LQ design with one input: `(A, b, Q, r)` as in [`dlqr`].
///
/// # Errors
/// See [`riccati::dare`].
pub fn dlqr_static<const N: usize>(
    a: &SMatrix<f64, N, N>,
    b: &SVector<f64, N>,
    q: &SMatrix<f64, N, N>,
    r: f64,
) -> Result<LqDesignN<N>, ControlError> {
    dlqr_static_with(a, b, q, r, &RiccatiOptions::default())
}

/// [`dlqr_static`] with explicit solver options.
///
/// # Errors
/// See [`riccati::dare`].
pub fn dlqr_static_with<const N: usize>(
    a: &SMatrix<f64, N, N>,
    b: &SVector<f64, N>,
    q: &SMatrix<f64, N, N>,
    r: f64,
    options: &RiccatiOptions,
) -> Result<LqDesignN<N>, ControlError> {
    static_design(Equation::Discrete, a, b, q, r, options)
}

/// Warm-started continuous LQ design: `(A, b, Q, r)` as in [`lqr_static`], started from
/// `previous`, the solution of a nearby problem (the previous sample of a design that is
/// recomputed every sample).
///
/// `M` must be `N(N+1)/2`, the number of symmetric unknowns of the Lyapunov steps (a
/// compile-time check): `lqr_warm_static::<3, 6>`, `lqr_warm_static::<4, 10>`.
///
/// Newton–Kleinman: with `L_k = r⁻¹bᵀS_k`, `S_{k+1}` solves
/// `(A − bL_k)ᵀS + S(A − bL_k) = −(Q + L_kᵀ r L_k)`. The result passes the cold path's
/// check (relative residual ≤ `options.residual_tolerance`, `S ≻ 0` and `Q − Res ≻ 0`,
/// which certify a Hurwitz closed loop) and has `solver == Solver::WarmStart`; if the
/// steps do not settle within [`WARM_MAX_STEPS`] or the check fails, the answer is that of
/// [`lqr_static_with`] (its `solver` says which).
///
/// # Errors
/// See [`riccati::care`] (only the cold path reports errors).
///
/// # Example
/// ```
/// use control::lq::{Solver, lqr_static, lqr_warm_static};
/// use control::riccati::RiccatiOptions;
/// use nalgebra::{Matrix2, Vector2};
/// let a = |k: f64| Matrix2::new(0.0, 1.0, -k, 0.0);
/// let b = Vector2::new(0.0, 1.0);
/// let q = Matrix2::identity();
/// let cold = lqr_static(&a(1.0), &b, &q, 1.0)?;
/// let warm = lqr_warm_static::<2, 3>(&a(1.001), &b, &q, 1.0, &cold.s, &RiccatiOptions::default())?;
/// assert_eq!(warm.solver, Solver::WarmStart);
/// let exact = lqr_static(&a(1.001), &b, &q, 1.0)?;
/// assert!((warm.gain - exact.gain).norm() <= 1e-12 * exact.gain.norm());
/// # Ok::<(), control::ControlError>(())
/// ```
pub fn lqr_warm_static<const N: usize, const M: usize>(
    a: &SMatrix<f64, N, N>,
    b: &SVector<f64, N>,
    q: &SMatrix<f64, N, N>,
    r: f64,
    previous: &SMatrix<f64, N, N>,
    options: &RiccatiOptions,
) -> Result<LqDesignN<N>, ControlError> {
    options.validate()?;
    warm::warm_attempt::<N, M>(Equation::Continuous, a, b, q, r, previous, options)
        .map_or_else(|| static_design(Equation::Continuous, a, b, q, r, options), Ok)
}

/// Warm-started discrete LQ design: `(A, b, Q, r)` as in [`dlqr_static`], started from
/// `previous`; `M = N(N+1)/2` as in [`lqr_warm_static`].
///
/// Hewer: with `L_k = (r + bᵀS_k b)⁻¹bᵀS_kA`, `S_{k+1}` solves the Stein equation
/// `S = (A − bL_k)ᵀS(A − bL_k) + Q + L_kᵀ r L_k`. Checked and with the same fallback as
/// [`lqr_warm_static`] (`S ≻ 0`, `Q − Res ≻ 0` certify a Schur closed loop).
///
/// # Errors
/// See [`riccati::dare`] (only the cold path reports errors).
pub fn dlqr_warm_static<const N: usize, const M: usize>(
    a: &SMatrix<f64, N, N>,
    b: &SVector<f64, N>,
    q: &SMatrix<f64, N, N>,
    r: f64,
    previous: &SMatrix<f64, N, N>,
    options: &RiccatiOptions,
) -> Result<LqDesignN<N>, ControlError> {
    options.validate()?;
    warm::warm_attempt::<N, M>(Equation::Discrete, a, b, q, r, previous, options)
        .map_or_else(|| static_design(Equation::Discrete, a, b, q, r, options), Ok)
}

fn static_design<const N: usize>(
    equation: Equation,
    a: &SMatrix<f64, N, N>,
    b: &SVector<f64, N>,
    q: &SMatrix<f64, N, N>,
    r: f64,
    options: &RiccatiOptions,
) -> Result<LqDesignN<N>, ControlError> {
    // A NaN tolerance would switch the fast path's residual check off.
    options.validate()?;
    if let Some(design) = crate::stack::fast_design(equation, a, b, q, r, options) {
        return Ok(design);
    }
    reference_design(equation, a, b, q, r, options)
}

fn reference_design<const N: usize>(
    equation: Equation,
    a: &SMatrix<f64, N, N>,
    b: &SVector<f64, N>,
    q: &SMatrix<f64, N, N>,
    r: f64,
    options: &RiccatiOptions,
) -> Result<LqDesignN<N>, ControlError> {
    let af = Mat::from_fn(N, N, |i, j| a[(i, j)]);
    let bf = Mat::from_fn(N, 1, |i, _| b[i]);
    let qf = Mat::from_fn(N, N, |i, j| q[(i, j)]);
    let rf = Mat::from_fn(1, 1, |_, _| r);
    // Not `riccati::care` / `dare`: their dispatch of small problems would only repeat the
    // fast path that just failed.
    let sol = riccati::standard_reference(
        equation,
        af.as_ref(),
        bf.as_ref(),
        qf.as_ref(),
        rf.as_ref(),
        options,
    )?;
    Ok(LqDesignN {
        s: SMatrix::from_fn(|i, j| sol.x[(i, j)]),
        gain: RowSVector::from_fn(|_, j| sol.g[(0, j)]),
        closed_loop: SMatrix::from_fn(|i, j| a[(i, j)] - b[i] * sol.g[(0, j)]),
        iterations: sol.iterations,
        residual: sol.residual,
        solver: Solver::Reference,
    })
}
