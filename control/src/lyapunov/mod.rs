//! Lyapunov, Stein and Sylvester equations for general (not only stable) coefficient
//! matrices, by the Bartels–Stewart algorithm on real Schur forms; and Gramians.
//!
//! # Conventions
//!
//! The sign conventions differ between libraries, so every function names its equation
//! (all matrices real, `ᵀ` the transpose):
//!
//! | function | equation | as in |
//! | --- | --- | --- |
//! | [`lyap`] | `AX + XAᵀ + Q = 0` | MATLAB / python-control `lyap(A, Q)`, Julia `lyap(A, Q)` |
//! | [`solve_continuous_lyapunov`] | `AX + XAᵀ = Q` | SciPy `solve_continuous_lyapunov(a, q)` |
//! | [`dlyap`] | `AXAᵀ − X + Q = 0` | MATLAB / python-control `dlyap(A, Q)` |
//! | [`solve_discrete_lyapunov`] | `AXAᵀ − X + Q = 0` (the same) | SciPy `solve_discrete_lyapunov(a, q)` |
//! | [`solve_sylvester`] | `AX + XB = C` | SciPy `solve_sylvester(a, b, c)`, MATLAB `sylvester(A, B, C)` |
//! | [`solve_stein`] | `AXB − X + C = 0` | MATLAB `dlyap(A, B, C)` |
//!
//! So `lyap(A, Q)` is `−solve_continuous_lyapunov(A, Q)`. The Gramians of a stable system
//! are [`controllability_gramian`] (`AW + WAᵀ + BBᵀ = 0`), [`observability_gramian`]
//! (`AᵀW + WA + CᵀC = 0`) and their discrete counterparts
//! [`discrete_controllability_gramian`] (`AWAᵀ − W + BBᵀ = 0`) and
//! [`discrete_observability_gramian`] (`AᵀWA − W + CᵀC = 0`).
//!
//! # Method
//!
//! Bartels & Stewart (1972): the real Schur forms `A = UTUᵀ`, `B = VSVᵀ` (nalgebra's
//! Francis double-shift QR; faer 0.24 keeps its real Schur form private; for the Lyapunov
//! equations `B = Aᵀ`, whose Schur form is `A`'s reversed and transposed), the transformed
//! right-hand side `UᵀCV`, a block back substitution over the 1 × 1 and 2 × 2 diagonal
//! blocks (each a Kronecker system of order at most 4, solved with complete pivoting), and
//! `X = UYVᵀ`. O(n³) time (the Schur forms dominate), O(n²) memory; never an n² × n²
//! system. `A` need not be stable: the equation is uniquely solvable exactly when no
//! eigenvalues `λ` of `A` and `μ` of `B` have `λ + μ = 0` (continuous) or `λμ = 1`
//! (discrete), and the solvers refuse it
//! ([`ControlError::SingularMatrixEquation`]) when the relative gap
//! `min |λᵢ + μⱼ| / (‖A‖_F + ‖B‖_F)` (continuous) or `min |λᵢμⱼ − 1| / (1 + ‖A‖_F‖B‖_F)`
//! (discrete) is at most [`LyapunovOptions::singularity_tolerance`]. Every solution is
//! checked: its relative residual ([`LyapunovSolution::residual`]) must not exceed
//! [`LyapunovOptions::residual_tolerance`]. For a Lyapunov equation whose `Q` is exactly
//! symmetric the returned `X` is exactly symmetric. The problem's size is checked against
//! [`LyapunovOptions::max_workspace_bytes`] before anything is allocated.
//!
//! The crate's Riccati refinement keeps its own allocation-light solvers for stable
//! coefficient matrices (crate-private: the matrix-sign function and the squared Smith
//! iteration, `AᵀX + XA + W = 0` and `AᵀXA − X + W = 0`), which need no Schur form.
//!
//! # Example
//!
//! ```
//! use control::faer::mat;
//! use control::lyapunov::{LyapunovOptions, lyap_with, solve_continuous_lyapunov};
//! // An unstable A (eigenvalues 4.5 ± √22.25): AX + XAᵀ + Q = 0 has
//! // X = [[0.5, −0.5], [−0.5, 0.25]].
//! let a = mat![[3.0, 4.0], [5.0, 6.0]];
//! let q = mat![[1.0, 1.0], [1.0, 2.0]];
//! let opts = LyapunovOptions::default();
//! let sol = lyap_with(&a, &q, &opts)?;
//! assert!((sol.x[(0, 0)] - 0.5).abs() < 1e-12 && (sol.x[(1, 1)] - 0.25).abs() < 1e-12);
//! assert_eq!(sol.x[(0, 1)], sol.x[(1, 0)]); // exactly symmetric
//! assert!(sol.residual < 1e-14);
//! // SciPy's sign: AX + XAᵀ = Q gives −X.
//! let scipy = solve_continuous_lyapunov(a.as_ref(), q.as_ref(), &opts)?;
//! assert!((scipy.x[(0, 1)] - 0.5).abs() < 1e-12);
//! # Ok::<(), control::ControlError>(())
//! ```

use faer::{Mat, MatRef, c64};
use nalgebra::DMatrix;

use crate::error::{ControlError, MatrixEquation};
pub(crate) mod schur;
mod stable;

use crate::check::{expect_finite, expect_shape};
use crate::lyapunov::schur::{real_schur, triangular_continuous, triangular_discrete};
pub(crate) use crate::lyapunov::stable::{lyapunov_stable, stein_stable};
use crate::matrix::AsMatRef;

/// Tuning of the Lyapunov / Stein / Sylvester solvers. [`Default`] gives the values used
/// throughout the toolkit; [`LyapunovOptions::validate`] (called by every solver) rejects
/// meaningless values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LyapunovOptions {
    /// Refuse the equation as singular when the relative eigenvalue gap (see the
    /// [module documentation](self)) is at most this (finite, in `[0, 1)`; default 1e-10).
    pub singularity_tolerance: f64,
    /// Largest accepted relative residual (finite, in `[0, 1)`; default 1e-10). See
    /// [`LyapunovSolution::residual`].
    pub residual_tolerance: f64,
    /// Refuse problems whose workspace estimate ([`workspace_bytes`]) exceeds this many
    /// bytes, before anything is allocated (default 1 GiB, i.e. n ≲ 3000 for a Lyapunov
    /// equation).
    pub max_workspace_bytes: usize,
}

impl Default for LyapunovOptions {
    fn default() -> Self {
        Self {
            singularity_tolerance: 1e-10,
            residual_tolerance: 1e-10,
            max_workspace_bytes: 1 << 30,
        }
    }
}

impl LyapunovOptions {
    /// Checks that the tolerances are finite and in `[0, 1)`.
    ///
    /// # Errors
    /// [`ControlError::InvalidParameter`] naming the offending field.
    pub fn validate(&self) -> Result<(), ControlError> {
        for (name, value) in [
            ("singularity_tolerance", self.singularity_tolerance),
            ("residual_tolerance", self.residual_tolerance),
        ] {
            if !(value.is_finite() && (0.0..1.0).contains(&value)) {
                return Err(ControlError::InvalidParameter {
                    name,
                    value,
                    reason: "must be finite and in [0, 1)",
                });
            }
        }
        Ok(())
    }
}

/// A checked solution of a Lyapunov, Stein or Sylvester equation.
#[derive(Debug, Clone)]
pub struct LyapunovSolution {
    /// The solution `X` (n × m; symmetric for a Lyapunov equation with symmetric `Q`).
    pub x: Mat<f64>,
    /// Relative residual of `X` in the solved equation, Frobenius norms:
    /// `‖AX + XB − C‖ / (‖A‖‖X‖ + ‖X‖‖B‖ + ‖C‖)` (continuous) or
    /// `‖AXB − X + C‖ / (‖A‖‖X‖‖B‖ + ‖X‖ + ‖C‖)` (discrete), `B = Aᵀ` for the Lyapunov
    /// equations; 0 when numerator and denominator vanish.
    pub residual: f64,
    /// The relative eigenvalue gap that measures the distance to a singular equation (see
    /// the [module documentation](self)); `f64::INFINITY` for an empty problem. Only an
    /// indicator: for strongly non-normal data the equation can be worse conditioned.
    pub eigenvalue_gap: f64,
    /// The equation that was solved.
    pub equation: MatrixEquation,
}

/// The solvers' workspace estimate in bytes for an n × m unknown (`A` n × n, `B` m × m;
/// `m = n` for the Lyapunov equations): the Schur forms and their orthogonal factors, the
/// transformed right-hand side, the solution and the residual's products,
/// `8·(3n² + 3m² + 6nm)`, saturating.
#[must_use]
pub fn workspace_bytes(n: usize, m: usize) -> usize {
    let (n, m) = (n as u128, m as u128);
    let (nn, mm, nm) = (n.saturating_mul(n), m.saturating_mul(m), n.saturating_mul(m));
    let words = nn
        .saturating_mul(3)
        .saturating_add(mm.saturating_mul(3))
        .saturating_add(nm.saturating_mul(6));
    usize::try_from(words.saturating_mul(8)).unwrap_or(usize::MAX)
}

/// Solves the continuous Lyapunov equation `AX + XAᵀ + Q = 0` (MATLAB's and
/// python-control's `lyap(A, Q)`) for a general `A` (n × n) and `Q` (n × n, symmetric or
/// not). Uniquely solvable iff no two eigenvalues of `A` (a repeated one counts) add up to
/// zero; for a Hurwitz `A` and `Q ⪰ 0`, `X = ∫₀^∞ e^{At}Qe^{Aᵀt}dt ⪰ 0`.
///
/// # Errors
/// [`ControlError::InvalidParameter`] for bad options;
/// [`ControlError::DimensionMismatch`] (`A` not square, `Q` not n × n);
/// [`ControlError::MatrixEquationTooLarge`] (before allocating); [`ControlError::NonFinite`];
/// [`ControlError::EigenvalueFailure`] if the Schur iteration fails;
/// [`ControlError::SingularMatrixEquation`] when `λᵢ + λⱼ ≈ 0`;
/// [`ControlError::MatrixEquationResidual`] when the result fails its check.
///
/// # Example
/// ```
/// use control::faer::mat;
/// use control::lyap;
/// // A = diag(−1, −2), Q = I: x_ij = q_ij / (−λᵢ − λⱼ), X = diag(1/2, 1/4)
/// // (python-control: `X = lyap(A, Q)`).
/// let a = mat![[-1.0, 0.0], [0.0, -2.0]];
/// let q = mat![[1.0, 0.0], [0.0, 1.0]];
/// let sol = lyap(&a, &q)?;
/// assert!((sol.x[(0, 0)] - 0.5).abs() < 1e-15 && (sol.x[(1, 1)] - 0.25).abs() < 1e-15);
/// # Ok::<(), control::ControlError>(())
/// ```
pub fn lyap(a: impl AsMatRef, q: impl AsMatRef) -> Result<LyapunovSolution, ControlError> {
    lyap_with(a, q, &LyapunovOptions::default())
}

/// [`lyap`] with explicit options.
///
/// # Errors
/// As [`lyap`].
pub fn lyap_with(
    a: impl AsMatRef,
    q: impl AsMatRef,
    options: &LyapunovOptions,
) -> Result<LyapunovSolution, ControlError> {
    solve(MatrixEquation::ContinuousLyapunov, a.as_mat_ref(), None, q.as_mat_ref(), true, options)
        .map(|s| s.0)
}

/// Solves the generalised continuous Lyapunov equation `AXEᵀ + EXAᵀ + Q = 0`
/// (python-control's `lyap(A, Q, None, E)`, SLICOT `SG03AD`) for nonsingular `E`: with
/// `Ã = E⁻¹A` and `Q̃ = E⁻¹QE⁻ᵀ` it is `ÃX + XÃᵀ + Q̃ = 0`, solved by [`lyap_with`]; the
/// residual reported and checked is that of the original equation,
/// `‖AXEᵀ + EXAᵀ + Q‖ / (2‖A‖‖X‖‖E‖ + ‖Q‖)`.
///
/// # Errors
/// As [`lyap`]; [`ControlError::DimensionMismatch`] if `E` is not n × n,
/// [`ControlError::SingularDescriptor`] if `E` is numerically singular.
pub fn lyap_descriptor(
    a: impl AsMatRef,
    q: impl AsMatRef,
    e: impl AsMatRef,
    options: &LyapunovOptions,
) -> Result<LyapunovSolution, ControlError> {
    descriptor(false, a.as_mat_ref(), q.as_mat_ref(), e.as_mat_ref(), options)
}

/// Solves the generalised discrete Lyapunov equation `AXAᵀ − EXEᵀ + Q = 0`
/// (python-control's `dlyap(A, Q, None, E)`) for nonsingular `E`, as
/// `ÃXÃᵀ − X + Q̃ = 0` with `Ã = E⁻¹A`, `Q̃ = E⁻¹QE⁻ᵀ` ([`dlyap_with`]); residual
/// `‖AXAᵀ − EXEᵀ + Q‖ / (‖A‖²‖X‖ + ‖E‖²‖X‖ + ‖Q‖)`.
///
/// # Errors
/// As [`lyap_descriptor`].
pub fn dlyap_descriptor(
    a: impl AsMatRef,
    q: impl AsMatRef,
    e: impl AsMatRef,
    options: &LyapunovOptions,
) -> Result<LyapunovSolution, ControlError> {
    descriptor(true, a.as_mat_ref(), q.as_mat_ref(), e.as_mat_ref(), options)
}

fn descriptor(
    discrete: bool,
    a: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    e: MatRef<'_, f64>,
    options: &LyapunovOptions,
) -> Result<LyapunovSolution, ControlError> {
    use faer::linalg::solvers::DenseSolveCore;
    let equation = if discrete {
        MatrixEquation::DiscreteLyapunov
    } else {
        MatrixEquation::ContinuousLyapunov
    };
    let n = a.nrows();
    expect_shape("E", e, n, n)?;
    expect_finite("E", e)?;
    let e_inv = e.partial_piv_lu().inverse();
    let norm_1 = |m: MatRef<'_, f64>| {
        (0..m.ncols())
            .map(|j| (0..m.nrows()).map(|i| m[(i, j)].abs()).sum::<f64>())
            .fold(0.0, f64::max)
    };
    let rcond = 1.0 / (norm_1(e) * norm_1(e_inv.as_ref()));
    if !(rcond.is_finite() && rcond > (n.max(1) as f64) * f64::EPSILON) {
        return Err(ControlError::SingularDescriptor { rcond: rcond.max(0.0) });
    }
    // Shapes and finiteness of A and Q are checked by the standard solver; E⁻¹ needs A
    // square with n rows and Q n × n first.
    expect_shape("A", a, n, n)?;
    expect_shape("Q", q, n, n)?;
    let a_t = &e_inv * a;
    let mut q_t = &e_inv * q * e_inv.transpose();
    // A symmetric Q keeps Q̃ (and so X) exactly symmetric despite the rounding of E⁻¹QE⁻ᵀ.
    if (0..n).all(|i| (0..i).all(|j| q[(i, j)] == q[(j, i)])) {
        q_t = Mat::from_fn(n, n, |i, j| 0.5 * (q_t[(i, j)] + q_t[(j, i)]));
    }
    let mut sol =
        if discrete { dlyap_with(&a_t, &q_t, options)? } else { lyap_with(&a_t, &q_t, options)? };
    let (a, q, e, x) =
        (to_nalgebra(a), to_nalgebra(q), to_nalgebra(e), to_nalgebra(sol.x.as_ref()));
    let (na, nq, ne, nx) = (frobenius(&a), frobenius(&q), frobenius(&e), frobenius(&x));
    let (res, denom) = if discrete {
        (
            frobenius(&(&a * &x * a.transpose() - &e * &x * e.transpose() + &q)),
            (na * na + ne * ne) * nx + nq,
        )
    } else {
        let axe = &a * &x * e.transpose();
        (frobenius(&(&axe + axe.transpose() + &q)), 2.0 * na * nx * ne + nq)
    };
    let residual = if res == 0.0 { 0.0 } else { res / denom };
    if residual.is_nan() || residual > options.residual_tolerance {
        return Err(ControlError::MatrixEquationResidual {
            equation,
            residual,
            tolerance: options.residual_tolerance,
        });
    }
    sol.residual = residual;
    Ok(sol)
}

/// Solves `AX + XAᵀ = Q` (SciPy's `solve_continuous_lyapunov(a, q)` for real data; note
/// the sign: this is [`lyap`] with `−Q`). Reported as
/// [`MatrixEquation::ContinuousLyapunov`]; the residual is sign-independent.
///
/// # Errors
/// As [`lyap`].
pub fn solve_continuous_lyapunov(
    a: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    options: &LyapunovOptions,
) -> Result<LyapunovSolution, ControlError> {
    solve(MatrixEquation::ContinuousLyapunov, a, None, q, false, options).map(|s| s.0)
}

/// Solves the discrete Lyapunov (Stein) equation `AXAᵀ − X + Q = 0` (MATLAB's and
/// python-control's `dlyap(A, Q)`, SciPy's `solve_discrete_lyapunov(a, q)`) for a general
/// `A`. Uniquely solvable iff no two eigenvalues of `A` have `λᵢλⱼ = 1`; for a
/// Schur-stable `A` and `Q ⪰ 0`, `X = Σₖ AᵏQ(Aᵀ)ᵏ ⪰ 0`.
///
/// # Errors
/// As [`lyap`], with `λᵢλⱼ ≈ 1` for a singular equation.
///
/// # Example
/// ```
/// use control::faer::mat;
/// use control::dlyap;
/// // Scalar: a²x − x + q = 0 with a = 2 (unstable), q = 3 gives x = q/(1 − a²) = −1.
/// let sol = dlyap(2.0, 3.0)?;
/// assert!((sol.x[(0, 0)] + 1.0).abs() < 1e-15);
/// # Ok::<(), control::ControlError>(())
/// ```
pub fn dlyap(a: impl AsMatRef, q: impl AsMatRef) -> Result<LyapunovSolution, ControlError> {
    dlyap_with(a, q, &LyapunovOptions::default())
}

/// [`dlyap`] with explicit options.
///
/// # Errors
/// As [`dlyap`].
pub fn dlyap_with(
    a: impl AsMatRef,
    q: impl AsMatRef,
    options: &LyapunovOptions,
) -> Result<LyapunovSolution, ControlError> {
    solve(MatrixEquation::DiscreteLyapunov, a.as_mat_ref(), None, q.as_mat_ref(), true, options)
        .map(|s| s.0)
}

/// Solves `AXAᵀ − X + Q = 0`, SciPy's `solve_discrete_lyapunov(a, q)` convention, which is
/// the same equation as [`dlyap`] (provided under SciPy's name for ported code).
///
/// # Errors
/// As [`dlyap`].
pub fn solve_discrete_lyapunov(
    a: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    options: &LyapunovOptions,
) -> Result<LyapunovSolution, ControlError> {
    dlyap_with(a, q, options)
}

/// Solves the Sylvester equation `AX + XB = C` (SciPy's `solve_sylvester(a, b, c)`,
/// MATLAB's `sylvester(A, B, C)`; note that MATLAB's `lyap(A, B, C)` solves
/// `AX + XB + C = 0`) for `A` n × n, `B` m × m, `C` n × m. Uniquely solvable iff no
/// eigenvalues `λ` of `A` and `μ` of `B` have `λ + μ = 0`.
///
/// # Errors
/// As [`lyap`] (`C` must be n × m).
///
/// # Example
/// ```
/// use control::faer::mat;
/// use control::lyapunov::{LyapunovOptions, solve_sylvester};
/// // 4x + xB = c with x = [11/28, 9/28].
/// let (a, b, c) = (mat![[4.0]], mat![[2.0, 1.0], [2.0, 1.0]], mat![[3.0, 2.0]]);
/// let sol = solve_sylvester(a.as_ref(), b.as_ref(), c.as_ref(), &LyapunovOptions::default())?;
/// assert!((sol.x[(0, 0)] - 11.0 / 28.0).abs() < 1e-15);
/// assert!((sol.x[(0, 1)] - 9.0 / 28.0).abs() < 1e-15);
/// # Ok::<(), control::ControlError>(())
/// ```
pub fn solve_sylvester(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    options: &LyapunovOptions,
) -> Result<LyapunovSolution, ControlError> {
    solve(MatrixEquation::Sylvester, a, Some(b), c, false, options).map(|s| s.0)
}

/// Solves the discrete Sylvester (Stein) equation `AXB − X + C = 0` (MATLAB's
/// `dlyap(A, B, C)`) for `A` n × n, `B` m × m, `C` n × m. Uniquely solvable iff no
/// eigenvalues `λ` of `A` and `μ` of `B` have `λμ = 1`.
///
/// # Errors
/// As [`dlyap`] (`C` must be n × m).
pub fn solve_stein(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    options: &LyapunovOptions,
) -> Result<LyapunovSolution, ControlError> {
    solve(MatrixEquation::Stein, a, Some(b), c, true, options).map(|s| s.0)
}

/// The controllability Gramian `W` of a continuous-time system `(A, B)` with Hurwitz `A`:
/// `AW + WAᵀ + BBᵀ = 0`, `W = ∫₀^∞ e^{At}BBᵀe^{Aᵀt}dt ⪰ 0` (MATLAB's `gram(sys, 'c')`).
///
/// # Errors
/// [`ControlError::NotStable`] if `A` is not Hurwitz (spectral abscissa ≥ 0, or so close
/// to 0 that the equation is singular by [`LyapunovOptions::singularity_tolerance`]); `B`
/// must have n rows; otherwise as [`lyap`].
///
/// # Example
/// ```
/// use control::faer::mat;
/// use control::lyapunov::{LyapunovOptions, controllability_gramian};
/// // ẋ = −x + u: W = ∫ e^{−2t} dt = 1/2.
/// let w = controllability_gramian(mat![[-1.0]].as_ref(), mat![[1.0]].as_ref(),
///     &LyapunovOptions::default())?;
/// assert!((w.x[(0, 0)] - 0.5).abs() < 1e-15);
/// # Ok::<(), control::ControlError>(())
/// ```
pub fn controllability_gramian(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    options: &LyapunovOptions,
) -> Result<LyapunovSolution, ControlError> {
    gramian(MatrixEquation::ContinuousLyapunov, a, b, false, options)
}

/// The observability Gramian `W` of a continuous-time system `(A, C)` with Hurwitz `A`:
/// `AᵀW + WA + CᵀC = 0` (MATLAB's `gram(sys, 'o')`).
///
/// # Errors
/// As [`controllability_gramian`]; `C` must have n columns.
pub fn observability_gramian(
    a: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    options: &LyapunovOptions,
) -> Result<LyapunovSolution, ControlError> {
    gramian(MatrixEquation::ContinuousLyapunov, a, c, true, options)
}

/// The controllability Gramian `W` of a discrete-time system `(A, B)` with Schur-stable
/// `A`: `AWAᵀ − W + BBᵀ = 0`, `W = Σₖ AᵏBBᵀ(Aᵀ)ᵏ ⪰ 0`.
///
/// # Errors
/// [`ControlError::NotStable`] if `A` is not Schur-stable (spectral radius ≥ 1, or so
/// close to 1 that the equation is singular); otherwise as [`controllability_gramian`].
pub fn discrete_controllability_gramian(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    options: &LyapunovOptions,
) -> Result<LyapunovSolution, ControlError> {
    gramian(MatrixEquation::DiscreteLyapunov, a, b, false, options)
}

/// The observability Gramian `W` of a discrete-time system `(A, C)` with Schur-stable
/// `A`: `AᵀWA − W + CᵀC = 0`.
///
/// # Errors
/// As [`discrete_controllability_gramian`]; `C` must have n columns.
pub fn discrete_observability_gramian(
    a: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    options: &LyapunovOptions,
) -> Result<LyapunovSolution, ControlError> {
    gramian(MatrixEquation::DiscreteLyapunov, a, c, true, options)
}

/// `BBᵀ` (controllability) or `CᵀC` (observability, solved with `Aᵀ`), the Lyapunov
/// solve, and the stability check on the eigenvalues of its Schur form.
fn gramian(
    equation: MatrixEquation,
    a: MatRef<'_, f64>,
    factor: MatRef<'_, f64>,
    observability: bool,
    options: &LyapunovOptions,
) -> Result<LyapunovSolution, ControlError> {
    options.validate()?;
    let n = a.nrows();
    expect_shape("A", a, n, n)?;
    let (name, k) = if observability { ("C", factor.nrows()) } else { ("B", factor.ncols()) };
    if observability {
        expect_shape(name, factor, k, n)?;
    } else {
        expect_shape(name, factor, n, k)?;
    }
    check_size(equation, n, n, options)?;
    expect_finite("A", a)?;
    expect_finite(name, factor)?;
    let (a_eff, q) = if observability {
        (a.transpose().to_owned(), factor.transpose() * factor)
    } else {
        (a.to_owned(), factor * factor.transpose())
    };
    // Exactly symmetric `Q`, so that `X` is too.
    let q = Mat::from_fn(n, n, |i, j| if i <= j { q[(i, j)] } else { q[(j, i)] });
    let (solution, eigenvalues) =
        match solve(equation, a_eff.as_ref(), None, q.as_ref(), true, options) {
            Ok(found) => found,
            // Eigenvalues on (or near) the stability boundary make the equation singular;
            // report the instability when that is the cause.
            Err(err @ ControlError::SingularMatrixEquation { .. }) => {
                let eigenvalues =
                    a.eigenvalues().map_err(|_| ControlError::EigenvalueFailure { name: "A" })?;
                let spectral_bound = spectral_bound(equation, &eigenvalues);
                // Within the singularity tolerance of the boundary, by the gap's own measure
                // (λ + λ̄ = 2 Re λ, λλ̄ = |λ|²).
                let (tol, a_norm) = (options.singularity_tolerance, a.norm_l2());
                let near_boundary = if equation == MatrixEquation::DiscreteLyapunov {
                    spectral_bound * spectral_bound >= 1.0 - tol * (1.0 + a_norm * a_norm)
                } else {
                    spectral_bound >= -tol * a_norm
                };
                if near_boundary || !is_stable(equation, spectral_bound) {
                    return Err(ControlError::NotStable { name: "A", equation, spectral_bound });
                }
                return Err(err);
            }
            Err(err) => return Err(err),
        };
    let spectral_bound = spectral_bound(equation, &eigenvalues);
    if n > 0 && !is_stable(equation, spectral_bound) {
        return Err(ControlError::NotStable { name: "A", equation, spectral_bound });
    }
    Ok(solution)
}

/// Largest modulus (discrete) or real part (continuous) of the eigenvalues.
fn spectral_bound(equation: MatrixEquation, eigenvalues: &[c64]) -> f64 {
    if equation == MatrixEquation::DiscreteLyapunov {
        eigenvalues.iter().map(|z| z.norm()).fold(0.0, f64::max)
    } else {
        eigenvalues.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max)
    }
}

fn is_stable(equation: MatrixEquation, spectral_bound: f64) -> bool {
    if equation == MatrixEquation::DiscreteLyapunov {
        spectral_bound < 1.0
    } else {
        spectral_bound < 0.0
    }
}

fn check_size(
    equation: MatrixEquation,
    n: usize,
    m: usize,
    options: &LyapunovOptions,
) -> Result<(), ControlError> {
    let required_bytes = workspace_bytes(n, m);
    if required_bytes > options.max_workspace_bytes {
        return Err(ControlError::MatrixEquationTooLarge {
            equation,
            rows: n,
            cols: m,
            required_bytes,
            limit_bytes: options.max_workspace_bytes,
        });
    }
    Ok(())
}

fn to_nalgebra(m: MatRef<'_, f64>) -> DMatrix<f64> {
    DMatrix::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)])
}

fn is_discrete(equation: MatrixEquation) -> bool {
    matches!(equation, MatrixEquation::DiscreteLyapunov | MatrixEquation::Stein)
}

/// Validates and solves `AX + XB = σC` (continuous) or `AXB − X = σC` (discrete), with
/// `B = Aᵀ` when `b` is `None` and `σ = −1` when `negate`; returns the solution and the
/// eigenvalues of `A`.
fn solve(
    equation: MatrixEquation,
    a: MatRef<'_, f64>,
    b: Option<MatRef<'_, f64>>,
    c: MatRef<'_, f64>,
    negate: bool,
    options: &LyapunovOptions,
) -> Result<(LyapunovSolution, Vec<c64>), ControlError> {
    options.validate()?;
    let c_name = if b.is_some() { "C" } else { "Q" };
    let n = a.nrows();
    expect_shape("A", a, n, n)?;
    let m = b.map_or(n, |b| b.nrows());
    if let Some(b) = b {
        expect_shape("B", b, m, m)?;
    }
    expect_shape(c_name, c, n, m)?;
    check_size(equation, n, m, options)?;
    expect_finite("A", a)?;
    if let Some(b) = b {
        expect_finite("B", b)?;
    }
    expect_finite(c_name, c)?;
    let discrete = is_discrete(equation);
    if n == 0 || m == 0 {
        let solution = LyapunovSolution {
            x: Mat::zeros(n, m),
            residual: 0.0,
            eigenvalue_gap: f64::INFINITY,
            equation,
        };
        return Ok((solution, Vec::new()));
    }

    // Exactly symmetric data of a Lyapunov equation gives an exactly symmetric X.
    let symmetric = b.is_none() && (0..n).all(|j| (0..j).all(|i| c[(i, j)] == c[(j, i)]));
    let a_na = to_nalgebra(a);
    let b_na = b.map(to_nalgebra);
    let sign = if negate { -1.0 } else { 1.0 };
    let c_na = DMatrix::from_fn(n, m, |i, j| sign * c[(i, j)]);
    let schur_a = real_schur(&a_na, "A")?;
    let schur_b = match &b_na {
        Some(b) => real_schur(b, "B")?,
        None => schur_a.transposed(),
    };

    let a_norm = frobenius(&a_na);
    let b_norm = b_na.as_ref().map_or(a_norm, frobenius);
    let gap = eigenvalue_gap(discrete, &schur_a.eigenvalues, &schur_b.eigenvalues, a_norm, b_norm);
    let singular = |gap: f64| ControlError::SingularMatrixEquation {
        equation,
        gap,
        tolerance: options.singularity_tolerance,
    };
    if gap.is_nan() || gap <= options.singularity_tolerance {
        return Err(singular(if gap.is_nan() { 0.0 } else { gap }));
    }

    // F = UᵀCV, then the triangular equation, then X = UYVᵀ.
    let f = schur_a.u.tr_mul(&c_na) * &schur_b.u;
    let y = if discrete {
        triangular_discrete(&schur_a, &schur_b, &f)
    } else {
        triangular_continuous(&schur_a, &schur_b, &f)
    }
    .ok_or_else(|| singular(0.0))?;
    let mut x = &schur_a.u * y * schur_b.u.transpose();
    if symmetric {
        for j in 0..n {
            for i in 0..j {
                let v = f64::midpoint(x[(i, j)], x[(j, i)]);
                x[(i, j)] = v;
                x[(j, i)] = v;
            }
        }
    }
    if !x.iter().all(|v| v.is_finite()) {
        return Err(singular(0.0));
    }

    let residual = relative_residual(discrete, &a_na, b_na.as_ref(), &c_na, &x);
    if residual.is_nan() || residual > options.residual_tolerance {
        return Err(ControlError::MatrixEquationResidual {
            equation,
            residual,
            tolerance: options.residual_tolerance,
        });
    }
    let solution = LyapunovSolution {
        x: Mat::from_fn(n, m, |i, j| x[(i, j)]),
        residual,
        eigenvalue_gap: gap,
        equation,
    };
    Ok((solution, schur_a.eigenvalues))
}

/// `min |λᵢ + μⱼ| / (‖A‖ + ‖B‖)` (continuous) or `min |λᵢμⱼ − 1| / (1 + ‖A‖‖B‖)`
/// (discrete); 0 for a zero continuous problem.
fn eigenvalue_gap(discrete: bool, lambda: &[c64], mu: &[c64], a_norm: f64, b_norm: f64) -> f64 {
    let mut gap = f64::INFINITY;
    for l in lambda {
        for u in mu {
            let d = if discrete { (l * u - c64::new(1.0, 0.0)).norm() } else { (l + u).norm() };
            gap = gap.min(d);
        }
    }
    let scale = if discrete { 1.0 + a_norm * b_norm } else { a_norm + b_norm };
    if scale == 0.0 { 0.0 } else { gap / scale }
}

/// The relative residual of [`LyapunovSolution::residual`] for `AX + XB = C` or
/// `AXB − X = C` (`B = Aᵀ` when `None`).
fn relative_residual(
    discrete: bool,
    a: &DMatrix<f64>,
    b: Option<&DMatrix<f64>>,
    c: &DMatrix<f64>,
    x: &DMatrix<f64>,
) -> f64 {
    let x_b = match b {
        Some(b) => x * b,
        None => x * a.transpose(),
    };
    let a_norm = frobenius(a);
    let b_norm = b.map_or(a_norm, frobenius);
    let (x_norm, c_norm) = (frobenius(x), frobenius(c));
    let (res, denom) = if discrete {
        (frobenius(&(a * x_b - x - c)), a_norm * x_norm * b_norm + x_norm + c_norm)
    } else {
        (frobenius(&(a * x + x_b - c)), (a_norm + b_norm) * x_norm + c_norm)
    };
    if res == 0.0 { 0.0 } else { res / denom }
}

/// Frobenius norm without overflow or underflow of the squares (scaled by the largest
/// entry).
fn frobenius(m: &DMatrix<f64>) -> f64 {
    let scale = m.amax();
    if scale == 0.0 || !scale.is_finite() {
        return scale;
    }
    scale * m.iter().map(|v| (v / scale) * (v / scale)).sum::<f64>().sqrt()
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::lyapunov::schur::reflected_schur;
    use faer::mat;

    #[test]
    fn lyapunov_matches_closed_form() {
        // A = diag(−1, −2), W = I: X = diag(1/2, 1/4).
        let a = mat![[-1.0, 0.0], [0.0, -2.0]];
        let w = Mat::<f64>::identity(2, 2);
        let x = lyapunov_stable(a.as_ref(), &[w.as_ref()], 100).unwrap();
        assert!((x[0][(0, 0)] - 0.5).abs() < 1e-14);
        assert!((x[0][(1, 1)] - 0.25).abs() < 1e-14);
        assert!(x[0][(0, 1)].abs() < 1e-14);
        // Unstable A is refused.
        let a = mat![[1.0, 0.0], [0.0, -2.0]];
        assert!(lyapunov_stable(a.as_ref(), &[w.as_ref()], 100).is_none());
    }

    #[test]
    fn stein_matches_closed_form() {
        // a = 0.5, w = 1: x = 1/(1 − a²) = 4/3.
        let a = mat![[0.5]];
        let w = mat![[1.0]];
        let x = stein_stable(a.as_ref(), &[w.as_ref()], 100).unwrap();
        assert!((x[0][(0, 0)] - 4.0 / 3.0).abs() < 1e-14);
        assert!(stein_stable(mat![[1.5]].as_ref(), &[w.as_ref()], 100).is_none());
    }

    /// A deterministic pseudo-random matrix in [−1, 1].
    fn pseudo_random(n: usize, seed: u64) -> Mat<f64> {
        let mut state = seed;
        Mat::from_fn(n, n, |_, _| {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        })
    }

    #[test]
    fn bartels_stewart_agrees_with_the_stable_solvers() {
        // The internal solvers take the transposed convention: lyapunov_stable(A) solves
        // AᵀX + XA + W = 0 = lyap(Aᵀ, W), stein_stable(A) solves dlyap(Aᵀ, W).
        let opts = LyapunovOptions::default();
        for (k, n) in [1usize, 2, 3, 5, 8, 13, 30].into_iter().enumerate() {
            let m = pseudo_random(n, 17 + k as u64);
            let g = pseudo_random(n, 99 + k as u64);
            let w = &g * g.transpose();
            // Hurwitz: shift by the Gershgorin bound; Schur-stable: scale by it.
            let bound =
                (0..n).map(|i| (0..n).map(|j| m[(i, j)].abs()).sum::<f64>()).fold(0.0, f64::max);
            let a = &m - Mat::<f64>::identity(n, n) * faer::Scale(bound + 0.1);
            let x = lyap_with(a.transpose(), w.as_ref(), &opts).unwrap();
            let y = lyapunov_stable(a.as_ref(), &[w.as_ref()], 100).unwrap();
            let scale = y[0].norm_max();
            assert!((&x.x - &y[0]).norm_max() <= 1e-12 * scale, "continuous n = {n}");
            let ad = &m * faer::Scale(0.9 / bound);
            let x = dlyap_with(ad.transpose(), w.as_ref(), &opts).unwrap();
            let y = stein_stable(ad.as_ref(), &[w.as_ref()], 100).unwrap();
            let scale = y[0].norm_max();
            assert!((&x.x - &y[0]).norm_max() <= 1e-11 * scale, "discrete n = {n}");
        }
    }

    #[test]
    fn schur_fallback_on_a_cyclic_permutation() {
        // nalgebra's Francis iteration has no exceptional shifts; should it stall, the
        // retry on a reflected matrix must deliver a valid Schur form. Both paths are
        // checked here on cyclic permutations (eigenvalues the roots of unity).
        for n in 2..=9 {
            let p = DMatrix::from_fn(n, n, |i, j| if i == (j + 1) % n { 1.0 } else { 0.0 });
            let cap = 30 * n.max(10);
            let direct =
                nalgebra::Schur::try_new(p.clone(), f64::EPSILON, cap).map(nalgebra::Schur::unpack);
            for (u, t) in [direct, Some(reflected_schur(&p, cap).unwrap())].into_iter().flatten() {
                let back = &u * &t * u.transpose();
                assert!((back - &p).amax() < 1e-13, "n = {n}");
                assert!((u.transpose() * &u - DMatrix::<f64>::identity(n, n)).amax() < 1e-13);
            }
            let schur = real_schur(&p, "A").unwrap();
            for z in &schur.eigenvalues {
                assert!((z.norm() - 1.0).abs() < 1e-12, "n = {n}");
            }
        }
    }
}
