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
//! use control::lyapunov::{LyapunovOptions, lyap, solve_continuous_lyapunov};
//! // An unstable A (eigenvalues 4.5 ± √22.25): AX + XAᵀ + Q = 0 has
//! // X = [[0.5, −0.5], [−0.5, 0.25]].
//! let a = mat![[3.0, 4.0], [5.0, 6.0]];
//! let q = mat![[1.0, 1.0], [1.0, 2.0]];
//! let opts = LyapunovOptions::default();
//! let sol = lyap(a.as_ref(), q.as_ref(), &opts)?;
//! assert!((sol.x[(0, 0)] - 0.5).abs() < 1e-12 && (sol.x[(1, 1)] - 0.25).abs() < 1e-12);
//! assert_eq!(sol.x[(0, 1)], sol.x[(1, 0)]); // exactly symmetric
//! assert!(sol.residual < 1e-14);
//! // SciPy's sign: AX + XAᵀ = Q gives −X.
//! let scipy = solve_continuous_lyapunov(a.as_ref(), q.as_ref(), &opts)?;
//! assert!((scipy.x[(0, 1)] - 0.5).abs() < 1e-12);
//! # Ok::<(), control::ControlError>(())
//! ```

use faer::linalg::solvers::DenseSolveCore;
use faer::{Mat, MatRef, c64};
use nalgebra::DMatrix;

use crate::error::{ControlError, MatrixEquation};
use crate::riccati::{expect_finite, expect_shape};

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
/// use control::lyapunov::{LyapunovOptions, lyap};
/// // A = diag(−1, −2), Q = I: x_ij = q_ij / (−λᵢ − λⱼ), X = diag(1/2, 1/4).
/// let a = mat![[-1.0, 0.0], [0.0, -2.0]];
/// let q = mat![[1.0, 0.0], [0.0, 1.0]];
/// let sol = lyap(a.as_ref(), q.as_ref(), &LyapunovOptions::default())?;
/// assert!((sol.x[(0, 0)] - 0.5).abs() < 1e-15 && (sol.x[(1, 1)] - 0.25).abs() < 1e-15);
/// # Ok::<(), control::ControlError>(())
/// ```
pub fn lyap(
    a: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    options: &LyapunovOptions,
) -> Result<LyapunovSolution, ControlError> {
    solve(MatrixEquation::ContinuousLyapunov, a, None, q, true, options).map(|s| s.0)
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
/// use control::lyapunov::{LyapunovOptions, dlyap};
/// // Scalar: a²x − x + q = 0 with a = 2 (unstable), q = 3 gives x = q/(1 − a²) = −1.
/// let sol = dlyap(mat![[2.0]].as_ref(), mat![[3.0]].as_ref(), &LyapunovOptions::default())?;
/// assert!((sol.x[(0, 0)] + 1.0).abs() < 1e-15);
/// # Ok::<(), control::ControlError>(())
/// ```
pub fn dlyap(
    a: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    options: &LyapunovOptions,
) -> Result<LyapunovSolution, ControlError> {
    solve(MatrixEquation::DiscreteLyapunov, a, None, q, true, options).map(|s| s.0)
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
    dlyap(a, q, options)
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

/// A real Schur form `M = U T Uᵀ` with its diagonal blocks `(start, size)` (sizes 1 or 2,
/// ascending) and eigenvalues.
struct RealSchur {
    u: DMatrix<f64>,
    t: DMatrix<f64>,
    blocks: Vec<(usize, usize)>,
    eigenvalues: Vec<c64>,
}

impl RealSchur {
    /// The Schur form of `Mᵀ` from that of `M`: `Mᵀ = (UJ)(JTᵀJ)(UJ)ᵀ`, `J` the reversal
    /// permutation, `JTᵀJ` upper quasi-triangular.
    fn transposed(&self) -> Self {
        let n = self.t.nrows();
        let t = DMatrix::from_fn(n, n, |i, j| self.t[(n - 1 - j, n - 1 - i)]);
        let u = DMatrix::from_fn(n, n, |i, j| self.u[(i, n - 1 - j)]);
        let blocks = self.blocks.iter().rev().map(|&(s, p)| (n - s - p, p)).collect();
        Self { u, t, blocks, eigenvalues: self.eigenvalues.clone() }
    }
}

/// nalgebra's real Schur form with an iteration cap; should the Francis iteration
/// stagnate (it has no exceptional shifts, e.g. on cyclic permutations), it is retried on
/// `PMP` for a fixed Householder reflection `P`, which changes the Hessenberg form but not
/// the eigenvalues (`M = (PQ) T (PQ)ᵀ`).
fn real_schur(m: &DMatrix<f64>, name: &'static str) -> Result<RealSchur, ControlError> {
    let n = m.nrows();
    let cap = 30 * n.max(10);
    let (u, t) = match nalgebra::Schur::try_new(m.clone(), f64::EPSILON, cap) {
        Some(s) => s.unpack(),
        None => reflected_schur(m, cap).ok_or(ControlError::EigenvalueFailure { name })?,
    };
    if !t.iter().all(|x| x.is_finite()) || !u.iter().all(|x| x.is_finite()) {
        return Err(ControlError::EigenvalueFailure { name });
    }
    let mut blocks = Vec::with_capacity(n);
    let mut eigenvalues = Vec::with_capacity(n);
    let mut i = 0;
    while i < n {
        if i + 1 < n && t[(i + 1, i)] != 0.0 {
            if i + 2 < n && t[(i + 2, i + 1)] != 0.0 {
                // Not quasi-triangular: two consecutive non-zero subdiagonal entries.
                return Err(ControlError::EigenvalueFailure { name });
            }
            // Eigenvalues of the block, scaled by its largest entry against overflow.
            let block = [t[(i, i)], t[(i, i + 1)], t[(i + 1, i)], t[(i + 1, i + 1)]];
            let scale = block.iter().fold(0.0_f64, |acc, v| acc.max(v.abs()));
            let [p, q, r, s] = block.map(|v| v / scale);
            let half_trace = 0.5 * (p + s);
            let half_diff = 0.5 * (p - s);
            let disc = half_diff * half_diff + q * r;
            let root = disc.abs().sqrt();
            if disc >= 0.0 {
                eigenvalues.push(c64::new(scale * (half_trace + root), 0.0));
                eigenvalues.push(c64::new(scale * (half_trace - root), 0.0));
            } else {
                eigenvalues.push(c64::new(scale * half_trace, scale * root));
                eigenvalues.push(c64::new(scale * half_trace, -scale * root));
            }
            blocks.push((i, 2));
            i += 2;
        } else {
            eigenvalues.push(c64::new(t[(i, i)], 0.0));
            blocks.push((i, 1));
            i += 1;
        }
    }
    Ok(RealSchur { u, t, blocks, eigenvalues })
}

/// The Schur form of `M` through that of `PMP`, `P = I − 2vvᵀ` for a fixed pseudo-random
/// unit vector `v`: `M = (PQ) T (PQ)ᵀ`.
fn reflected_schur(m: &DMatrix<f64>, cap: usize) -> Option<(DMatrix<f64>, DMatrix<f64>)> {
    let n = m.nrows();
    let v = nalgebra::DVector::from_fn(n, |i, _| 1.0 + ((i * 7 + 3) % 11) as f64 / 7.0).normalize();
    let p = DMatrix::identity(n, n) - (&v * v.transpose()) * 2.0;
    let (q, t) = nalgebra::Schur::try_new(&p * m * &p, f64::EPSILON, cap)?.unpack();
    Some((&p * q, t))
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

/// `y ← y + alpha·x` on slices of equal length.
fn axpy(y: &mut [f64], alpha: f64, x: &[f64]) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi += alpha * xi;
    }
}

/// Solves the `k × k` (`k ≤ 4`) system `M z = r` by Gaussian elimination with complete
/// pivoting; `None` if a pivot vanishes or the result is not finite.
#[allow(clippy::needless_range_loop)]
fn small_solve(mut mat: [[f64; 4]; 4], mut r: [f64; 4], k: usize) -> Option<[f64; 4]> {
    let mut cols = [0, 1, 2, 3];
    for s in 0..k {
        let (mut pi, mut pj, mut best) = (s, s, 0.0_f64);
        for i in s..k {
            for j in s..k {
                if mat[i][j].abs() > best {
                    (pi, pj, best) = (i, j, mat[i][j].abs());
                }
            }
        }
        if best == 0.0 || !best.is_finite() {
            return None;
        }
        mat.swap(s, pi);
        r.swap(s, pi);
        for row in &mut mat {
            row.swap(s, pj);
        }
        cols.swap(s, pj);
        for i in s + 1..k {
            let factor = mat[i][s] / mat[s][s];
            for j in s..k {
                mat[i][j] -= factor * mat[s][j];
            }
            r[i] -= factor * r[s];
        }
    }
    let mut z = [0.0; 4];
    for s in (0..k).rev() {
        let mut v = r[s];
        for j in s + 1..k {
            v -= mat[s][j] * z[j];
        }
        z[s] = v / mat[s][s];
    }
    let mut out = [0.0; 4];
    for s in 0..k {
        out[cols[s]] = z[s];
    }
    out.iter().all(|v| v.is_finite()).then_some(out)
}

/// Solves `TY + YS = F` for upper quasi-triangular `T` (n × n) and `S` (m × m): column
/// blocks of `S` left to right, row blocks of `T` bottom up, each a `pq × pq` Kronecker
/// system `(I ⊗ Tᵢᵢ + Sₖₖᵀ ⊗ I) vec Yᵢₖ = vec Rᵢₖ`. O(n²m + nm²).
fn triangular_continuous(a: &RealSchur, b: &RealSchur, f: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let (t, s) = (&a.t, &b.t);
    let n = t.nrows();
    let mut y = DMatrix::<f64>::zeros(n, s.nrows());
    let mut rhs = vec![0.0; 2 * n];
    for &(c0, q) in &b.blocks {
        // R = F[:, k] − Y[:, :c0] S[:c0, k].
        for c in 0..q {
            let col = &mut rhs[c * n..(c + 1) * n];
            col.copy_from_slice(&f.as_slice()[(c0 + c) * n..(c0 + c + 1) * n]);
            for l in 0..c0 {
                let coeff = s[(l, c0 + c)];
                if coeff != 0.0 {
                    axpy(col, -coeff, &y.as_slice()[l * n..(l + 1) * n]);
                }
            }
        }
        for &(r0, p) in a.blocks.iter().rev() {
            let k = p * q;
            let mut mat = [[0.0; 4]; 4];
            let mut r = [0.0; 4];
            for c in 0..q {
                for i in 0..p {
                    let row = i + c * p;
                    r[row] = rhs[c * n + r0 + i];
                    for cc in 0..q {
                        for ii in 0..p {
                            let col = ii + cc * p;
                            let mut v = 0.0;
                            if c == cc {
                                v += t[(r0 + i, r0 + ii)];
                            }
                            if i == ii {
                                v += s[(c0 + cc, c0 + c)];
                            }
                            mat[row][col] = v;
                        }
                    }
                }
            }
            let z = small_solve(mat, r, k)?;
            for c in 0..q {
                for i in 0..p {
                    let v = z[i + c * p];
                    y[(r0 + i, c0 + c)] = v;
                    // Rows above this block: R[:r0, c] −= T[:r0, r0 + i]·v.
                    let t_col = &t.as_slice()[(r0 + i) * n..(r0 + i) * n + r0];
                    axpy(&mut rhs[c * n..c * n + r0], -v, t_col);
                }
            }
        }
    }
    Some(y)
}

/// Solves `TYS − Y = F` for upper quasi-triangular `T` and `S`: for column block `k`,
/// `TYₖSₖₖ − Yₖ = Fₖ − T(Σ_{l<k} Y_l S_{lk})`, then row blocks bottom up, each the Kronecker
/// system `(Sₖₖᵀ ⊗ Tᵢᵢ − I) vec Yᵢₖ = vec(Gᵢₖ − (Σ_{j>i} TᵢⱼYⱼₖ)Sₖₖ)`. O(n²m + nm²).
fn triangular_discrete(a: &RealSchur, b: &RealSchur, f: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let (t, s) = (&a.t, &b.t);
    let n = t.nrows();
    let mut y = DMatrix::<f64>::zeros(n, s.nrows());
    let mut w = vec![0.0; 2 * n];
    let mut g = vec![0.0; 2 * n];
    let mut z_acc = vec![0.0; 2 * n];
    for &(c0, q) in &b.blocks {
        for c in 0..q {
            // W = Y[:, :c0] S[:c0, k].
            let wc = &mut w[c * n..(c + 1) * n];
            wc.fill(0.0);
            for l in 0..c0 {
                let coeff = s[(l, c0 + c)];
                if coeff != 0.0 {
                    axpy(wc, coeff, &y.as_slice()[l * n..(l + 1) * n]);
                }
            }
            // G = F[:, k] − T W (T has one subdiagonal).
            let gc = &mut g[c * n..(c + 1) * n];
            gc.copy_from_slice(&f.as_slice()[(c0 + c) * n..(c0 + c + 1) * n]);
            for j in 0..n {
                let wj = w[c * n + j];
                if wj != 0.0 {
                    let end = (j + 2).min(n);
                    axpy(&mut gc[..end], -wj, &t.as_slice()[j * n..j * n + end]);
                }
            }
            z_acc[c * n..(c + 1) * n].fill(0.0);
        }
        for &(r0, p) in a.blocks.iter().rev() {
            let k = p * q;
            let mut mat = [[0.0; 4]; 4];
            let mut r = [0.0; 4];
            for c in 0..q {
                for i in 0..p {
                    let row = i + c * p;
                    let mut v = g[c * n + r0 + i];
                    for cc in 0..q {
                        v -= z_acc[cc * n + r0 + i] * s[(c0 + cc, c0 + c)];
                    }
                    r[row] = v;
                    for cc in 0..q {
                        for ii in 0..p {
                            let col = ii + cc * p;
                            let mut e = s[(c0 + cc, c0 + c)] * t[(r0 + i, r0 + ii)];
                            if row == col {
                                e -= 1.0;
                            }
                            mat[row][col] = e;
                        }
                    }
                }
            }
            let z = small_solve(mat, r, k)?;
            for c in 0..q {
                for i in 0..p {
                    let v = z[i + c * p];
                    y[(r0 + i, c0 + c)] = v;
                    // Z[:r0, c] += T[:r0, r0 + i]·v.
                    let t_col = &t.as_slice()[(r0 + i) * n..(r0 + i) * n + r0];
                    axpy(&mut z_acc[c * n..c * n + r0], v, t_col);
                }
            }
        }
    }
    Some(y)
}

// ---------------------------------------------------------------------------------------
// Crate-private solvers for stable coefficient matrices (the Riccati refinement): O(n³),
// no Schur form, several right-hand sides per factorisation.
// ---------------------------------------------------------------------------------------

/// Symmetric part `(M + Mᵀ)/2`.
pub(crate) fn symmetrize(mat: &Mat<f64>) -> Mat<f64> {
    Mat::from_fn(mat.nrows(), mat.ncols(), |i, j| f64::midpoint(mat[(i, j)], mat[(j, i)]))
}

pub(crate) fn is_finite(mat: MatRef<'_, f64>) -> bool {
    (0..mat.ncols()).all(|j| (0..mat.nrows()).all(|i| mat[(i, j)].is_finite()))
}

/// Relative change `‖new − old‖₁ / ‖new‖₁` (entrywise 1-norm; 0 when both are zero).
pub(crate) fn relative_change(new: MatRef<'_, f64>, old: MatRef<'_, f64>) -> f64 {
    let diff = (new - old).norm_l1();
    if diff == 0.0 { 0.0 } else { diff / new.norm_l1() }
}

/// Whether a quadratically convergent iteration has finished: the change is below the
/// tolerance, or it is small and has stopped decreasing (the rounding floor is reached).
pub(crate) fn converged(change: f64, previous: f64, tolerance: f64) -> bool {
    change <= tolerance || (change < 1e-8 && change >= previous)
}

/// Solves `AᵀXᵢ + XᵢA + Wᵢ = 0` for every symmetric `Wᵢ` in `rhs`, `A` Hurwitz, by the
/// scaled sign-function iteration `A ← (cA + (cA)⁻¹)/2`, `W ← (cW + (cA)⁻ᵀW(cA)⁻¹)/2`,
/// `X = W_∞/2` (Roberts 1971, Byers 1987). `None` if `A` is not (numerically) Hurwitz.
pub(crate) fn lyapunov_stable(
    a: MatRef<'_, f64>,
    rhs: &[MatRef<'_, f64>],
    max_iterations: usize,
) -> Option<Vec<Mat<f64>>> {
    let n = a.nrows();
    if n == 0 {
        return Some(rhs.iter().map(MatRef::to_owned).collect());
    }
    let mut ak = a.to_owned();
    let mut ws: Vec<Mat<f64>> = rhs.iter().map(MatRef::to_owned).collect();
    let mut previous = f64::INFINITY;
    let mut scaling = true;
    let mut done = false;
    for _ in 0..max_iterations {
        let lu = ak.partial_piv_lu();
        let u = lu.U();
        let mut log_det = 0.0;
        for i in 0..n {
            let pivot = u[(i, i)].abs();
            if !pivot.is_finite() || pivot <= 0.0 {
                return None;
            }
            log_det += pivot.ln();
        }
        let inv = lu.inverse();
        if !is_finite(inv.as_ref()) {
            return None;
        }
        let c = if scaling { (-log_det / n as f64).exp() } else { 1.0 };
        for w in &mut ws {
            let t = inv.transpose() * &*w * &inv;
            *w = Mat::from_fn(n, n, |i, j| {
                0.25 * (c * (w[(i, j)] + w[(j, i)]) + (t[(i, j)] + t[(j, i)]) / c)
            });
        }
        let next = Mat::from_fn(n, n, |i, j| f64::midpoint(c * ak[(i, j)], inv[(i, j)] / c));
        let change = relative_change(next.as_ref(), ak.as_ref());
        ak = next;
        if !change.is_finite() {
            return None;
        }
        if change < 1e-2 {
            scaling = false;
        }
        if converged(change, previous, 1e-14) {
            done = true;
            break;
        }
        previous = change;
    }
    // A Hurwitz ⇔ sign(A) = −I.
    let off = Mat::from_fn(n, n, |i, j| ak[(i, j)] + if i == j { 1.0 } else { 0.0 }).norm_max();
    if !done || off > 1e-6 {
        return None;
    }
    let out: Vec<Mat<f64>> = ws.iter().map(|w| w * faer::Scale(0.5)).collect();
    out.iter().all(|x| is_finite(x.as_ref())).then_some(out)
}

/// Solves `AᵀXᵢA − Xᵢ + Wᵢ = 0` for every symmetric `Wᵢ` in `rhs`, `A` Schur-stable, by the
/// squared Smith iteration `X ← X + AₖᵀXAₖ`, `Aₖ₊₁ = Aₖ²` (Smith 1968). `None` if `A` is not
/// (numerically) Schur-stable.
pub(crate) fn stein_stable(
    a: MatRef<'_, f64>,
    rhs: &[MatRef<'_, f64>],
    max_iterations: usize,
) -> Option<Vec<Mat<f64>>> {
    let n = a.nrows();
    let mut ak = a.to_owned();
    let mut xs: Vec<Mat<f64>> = rhs.iter().map(|w| symmetrize(&w.to_owned())).collect();
    for _ in 0..max_iterations {
        let mut largest = 0.0_f64;
        for x in &mut xs {
            let t = ak.transpose() * &*x * &ak;
            let scale = x.norm_l2();
            let norm = t.norm_l2();
            largest = largest.max(if norm == 0.0 { 0.0 } else { norm / scale });
            *x = Mat::from_fn(n, n, |i, j| x[(i, j)] + 0.5 * (t[(i, j)] + t[(j, i)]));
        }
        if !largest.is_finite() {
            return None;
        }
        ak = &ak * &ak;
        let a_norm = ak.norm_l2();
        if !a_norm.is_finite() || a_norm > 1e150 {
            return None;
        }
        // The next term is at most ‖Aₖ‖²‖X‖: stop once it is below rounding.
        if a_norm * a_norm <= f64::EPSILON {
            return xs.iter().all(|x| is_finite(x.as_ref())).then_some(xs);
        }
    }
    None
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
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
            let x = lyap(a.transpose(), w.as_ref(), &opts).unwrap();
            let y = lyapunov_stable(a.as_ref(), &[w.as_ref()], 100).unwrap();
            let scale = y[0].norm_max();
            assert!((&x.x - &y[0]).norm_max() <= 1e-12 * scale, "continuous n = {n}");
            let ad = &m * faer::Scale(0.9 / bound);
            let x = dlyap(ad.transpose(), w.as_ref(), &opts).unwrap();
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
