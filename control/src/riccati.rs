//! Algebraic Riccati equations on faer: the reference solvers, O(n³) time and O(n²)
//! memory, for the standard and the generalised problems.
//!
//! The continuous-time equation (CARE), with descriptor `E` and cross term `S`
//! (Arnold & Laub 1984),
//! `AᵀXE + EᵀXA − (EᵀXB + S)R⁻¹(BᵀXE + Sᵀ) + Q = 0`, and the discrete-time one (DARE)
//! `AᵀXA − EᵀXE − (AᵀXB + S)(R + BᵀXB)⁻¹(BᵀXA + Sᵀ) + Q = 0`; `E = I`, `S = 0` give
//! SPEC §3.1's equations. [`care`] / [`dare`] solve the LQ problems (`Q ⪰ 0`, `R ≻ 0`);
//! [`solve_care`] / [`solve_dare`] take a [`RiccatiProblem`] with optional `E` and `S`, a
//! symmetric indefinite `Q`, and for the DARE any symmetric `R` with `R + BᵀXB ≻ 0`.
//!
//! Method (all on faer's LU / Cholesky / QR, since faer 0.24 has no public Schur form):
//!
//! 0. Standard single-input problems with at most [`FIXED_SIZE_MAX_STATES`] states first
//!    go to the fixed-size path on stack matrices (the doubling of [`crate::lq`]); the
//!    rest of this list is the reference path, which also takes over whenever that
//!    path's answer fails a check.
//! 1. Reduction to a standard problem: `Â = E⁻¹A`, `B̂ = E⁻¹B` and `X̃ = EᵀXE` remove `E`
//!    (refused when `E` is numerically singular); `Ā = Â − B̂R⁻¹Sᵀ`, `Q̄ = Q − SR⁻¹Sᵀ`
//!    remove `S`. A DARE whose `R` is singular or nearly so is first shifted by
//!    `X̃ = αI + Y`, which turns `R` into `R + αB̂ᵀB̂` (`S`, `Q` change accordingly).
//! 2. CARE: the scaled matrix-sign function of the Hamiltonian `[[Ā, −G], [−Q̄, −Āᵀ]]`,
//!    `G = B̂R⁻¹B̂ᵀ` (Roberts 1971, determinant scaling of Byers 1987), whose stable
//!    invariant subspace `[I; X̃]` gives `X̃` by least squares (Laub 1979's subspace, found
//!    without a Schur form). DARE: the structure-preserving doubling algorithm (Chu, Fan &
//!    Lin 2005); should it break down (indefinite data), the sign function of the Cayley
//!    transform `(M + L)⁻¹(M − L)` of the symplectic pencil `M − λL`.
//! 3. Newton–Kleinman (Kleinman 1968) / Hewer (1971) refinement in correction form, each
//!    step a Lyapunov / Stein equation solved in O(n³) (sign function / squared Smith,
//!    module `lyapunov`), accepted only while the residual decreases.
//!
//! Every solution is checked before it is returned: its relative residual on the original
//! (generalised) equation must not exceed [`RiccatiOptions::residual_tolerance`] and its
//! closed loop must be asymptotically stable with the margin
//! [`RiccatiOptions::stability_margin`], relative to the closed loop's own scale.
//! Otherwise the solver returns [`ControlError::NoStabilisingSolution`], never a matrix.
//! The problem's size is checked against [`RiccatiOptions::max_workspace_bytes`] before
//! anything is allocated.

use faer::linalg::solvers::{DenseSolveCore, Solve, SolveLstsq};
use faer::{Mat, MatRef, Side, c64};
use nalgebra::{SMatrix, SVector};

use crate::error::{ControlError, Equation, NoSolutionReason};
use crate::lyapunov::{
    converged, is_finite, lyapunov_stable, relative_change, stein_stable, symmetrize,
};

/// Tuning of the Riccati solvers. [`Default`] gives the values used throughout the toolkit;
/// [`RiccatiOptions::validate`] (called by every solver) rejects meaningless values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RiccatiOptions {
    /// Cap on the sign-function / doubling iterations (≥ 1).
    pub max_iterations: usize,
    /// Stop the sign-function / doubling iteration when the relative change of the
    /// iterate falls below this (finite, in `[0, 1)`).
    pub convergence_tolerance: f64,
    /// Cap on the Newton–Kleinman / Hewer refinement steps (0 switches refinement off).
    pub max_refinement_steps: usize,
    /// Largest accepted relative residual (see [`care_residual`], [`dare_residual`];
    /// finite, ≥ 0).
    pub residual_tolerance: f64,
    /// Required stability margin (finite, in `[0, 1)`): continuous closed-loop eigenvalues
    /// must have `Re λ < −margin·‖A_cl‖_F`, discrete ones `|λ| < 1 − margin`, where
    /// `A_cl = E⁻¹(A − BL)`. Relative to the closed loop's scale, so that scaling the data
    /// does not change the verdict.
    pub stability_margin: f64,
    /// Refuse problems whose estimated workspace ([`workspace_bytes`]) exceeds this many
    /// bytes, before allocating anything (≥ 1).
    pub max_workspace_bytes: usize,
    /// Whether to estimate the solution's condition number
    /// ([`RiccatiSolution::condition_estimate`]); costs one more Lyapunov / Stein solve
    /// when no refinement step was taken.
    pub estimate_condition: bool,
}

impl Default for RiccatiOptions {
    fn default() -> Self {
        Self {
            max_iterations: 100,
            convergence_tolerance: 1e-13,
            max_refinement_steps: 8,
            residual_tolerance: 1e-10,
            stability_margin: 1e-14,
            max_workspace_bytes: 1 << 30,
            estimate_condition: true,
        }
    }
}

fn invalid(name: &'static str, value: f64, reason: &'static str) -> ControlError {
    ControlError::InvalidParameter { name, value, reason }
}

impl RiccatiOptions {
    /// Checks every field: a NaN or negative tolerance, a zero iteration cap or a zero
    /// workspace bound is an error, never a check switched off.
    ///
    /// # Errors
    /// [`ControlError::InvalidParameter`] naming the field.
    #[allow(clippy::cast_precision_loss)]
    pub fn validate(&self) -> Result<(), ControlError> {
        if self.max_iterations == 0 {
            return Err(invalid("max_iterations", 0.0, "must be at least 1"));
        }
        let unit = |name, value: f64| {
            if value.is_finite() && (0.0..1.0).contains(&value) {
                Ok(())
            } else {
                Err(invalid(name, value, "must be finite and in [0, 1)"))
            }
        };
        unit("convergence_tolerance", self.convergence_tolerance)?;
        unit("stability_margin", self.stability_margin)?;
        if !(self.residual_tolerance.is_finite() && self.residual_tolerance >= 0.0) {
            return Err(invalid(
                "residual_tolerance",
                self.residual_tolerance,
                "must be finite and non-negative",
            ));
        }
        if self.max_workspace_bytes == 0 {
            return Err(invalid("max_workspace_bytes", 0.0, "must be at least 1"));
        }
        Ok(())
    }
}

/// Which algorithm produced a [`RiccatiSolution`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Method {
    /// Matrix sign function of the Hamiltonian (continuous).
    SignFunction,
    /// Structure-preserving doubling (discrete).
    Doubling,
    /// Matrix sign function of the Cayley-transformed symplectic pencil (discrete; the
    /// fallback when doubling breaks down).
    CayleySignFunction,
    /// Structure-preserving doubling of the Cayley-transformed Hamiltonian on stack
    /// matrices (continuous; the fixed-size path of standard single-input problems with
    /// at most [`FIXED_SIZE_MAX_STATES`] states). Such discrete problems report
    /// [`Method::Doubling`].
    CayleyDoubling,
}

/// A checked stabilising solution of a Riccati equation.
#[derive(Debug, Clone)]
pub struct RiccatiSolution {
    /// The stabilising solution `X` (symmetric; called `S` in SPEC §3.1).
    pub s: Mat<f64>,
    /// The optimal gain `L` (m × n), `u = −Lx`: `R⁻¹(BᵀXE + Sᵀ)` (continuous) or
    /// `(R + BᵀXB)⁻¹(BᵀXA + Sᵀ)` (discrete).
    pub gain: Mat<f64>,
    /// Eigenvalues of `E⁻¹(A − BL)`.
    pub closed_loop_poles: Vec<c64>,
    /// Sign-function or doubling iterations performed.
    pub iterations: usize,
    /// Newton–Kleinman / Hewer refinement steps that were accepted.
    pub refinement_steps: usize,
    /// Relative residual of `X` in the original equation (see [`care_residual`],
    /// [`dare_residual`], [`RiccatiProblem::care_residual`]).
    pub residual: f64,
    /// Estimate of the relative condition number of `X` (first order, Byers 1985 /
    /// Gahinet, Laub, Kenney & Hewer 1990): `‖Ω⁻¹‖·(‖Q̄‖ + 2‖Ā‖‖X̃‖ + ‖G‖‖X̃‖²)/‖X̃‖`
    /// (continuous; discrete with `‖Ā‖²` in place of `2‖Ā‖`), where `Ω` is the closed-loop
    /// Lyapunov (Stein) operator, whose inverse is a positive map and so has the norm
    /// `‖Ω⁻¹(I)‖`. In the coordinates of the standard form. `None` when not requested
    /// or not computable.
    pub condition_estimate: Option<f64>,
    /// The algorithm that produced `X`.
    pub method: Method,
}

/// A generalised Riccati problem `(A, B, Q, R)` with optional cross term `S` (n × m) and
/// descriptor `E` (n × n); see the [module documentation](self) for the equations.
///
/// # Example
/// ```
/// use faer::mat;
/// use control::riccati::{RiccatiOptions, RiccatiProblem, solve_dare};
/// // DAREX 3 (Abels & Benner 1999): R = 0, yet R + BᵀXB ≻ 0 at X = I.
/// let a = mat![[2.0, -1.0], [1.0, 0.0]];
/// let b = mat![[1.0], [0.0]];
/// let q = mat![[0.0, 0.0], [0.0, 1.0]];
/// let r = mat![[0.0]];
/// let problem = RiccatiProblem::new(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref());
/// let sol = solve_dare(&problem, &RiccatiOptions::default())?;
/// assert!((sol.s[(0, 0)] - 1.0).abs() < 1e-10 && sol.s[(0, 1)].abs() < 1e-10);
/// # Ok::<(), control::ControlError>(())
/// ```
#[derive(Debug, Clone, Copy)]
pub struct RiccatiProblem<'a> {
    /// `A`, n × n.
    pub a: MatRef<'a, f64>,
    /// `B`, n × m.
    pub b: MatRef<'a, f64>,
    /// `Q`, n × n symmetric (indefinite allowed).
    pub q: MatRef<'a, f64>,
    /// `R`, m × m symmetric: positive definite for the CARE; for the DARE any `R` with
    /// `R + BᵀXB ≻ 0`.
    pub r: MatRef<'a, f64>,
    /// Cross term `S`, n × m (`None`: zero).
    pub cross: Option<MatRef<'a, f64>>,
    /// Descriptor `E`, n × n nonsingular (`None`: identity).
    pub e: Option<MatRef<'a, f64>>,
}

impl<'a> RiccatiProblem<'a> {
    /// The problem `(A, B, Q, R)` with `S = 0`, `E = I`.
    #[must_use]
    pub fn new(
        a: MatRef<'a, f64>,
        b: MatRef<'a, f64>,
        q: MatRef<'a, f64>,
        r: MatRef<'a, f64>,
    ) -> Self {
        Self { a, b, q, r, cross: None, e: None }
    }

    /// Adds the cross term `S` (n × m).
    #[must_use]
    pub fn with_cross(self, s: MatRef<'a, f64>) -> Self {
        Self { cross: Some(s), ..self }
    }

    /// Adds the descriptor matrix `E` (n × n).
    #[must_use]
    pub fn with_descriptor(self, e: MatRef<'a, f64>) -> Self {
        Self { e: Some(e), ..self }
    }

    /// Relative residual of `X` in the generalised CARE:
    /// `‖Res‖_F / (‖Q‖_F + 2‖AᵀXE‖_F + ‖(EᵀXB + S)R⁻¹(BᵀXE + Sᵀ)‖_F)`.
    ///
    /// # Errors
    /// The validation errors of [`solve_care`]; [`ControlError::DimensionMismatch`] for `X`.
    pub fn care_residual(&self, x: MatRef<'_, f64>) -> Result<f64, ControlError> {
        let (n, _) = check_problem(Equation::Continuous, self, &RiccatiOptions::default())?;
        expect_shape("X", x, n, n)?;
        expect_finite("X", x)?;
        Ok(general_residual(Equation::Continuous, self, x)?.0)
    }

    /// Relative residual of `X` in the generalised DARE:
    /// `‖Res‖_F / (‖Q‖_F + ‖EᵀXE‖_F + ‖AᵀXA‖_F + ‖(AᵀXB + S)(R + BᵀXB)⁻¹(BᵀXA + Sᵀ)‖_F)`;
    /// infinite when `R + BᵀXB` is not positive definite.
    ///
    /// # Errors
    /// The validation errors of [`solve_dare`]; [`ControlError::DimensionMismatch`] for `X`.
    pub fn dare_residual(&self, x: MatRef<'_, f64>) -> Result<f64, ControlError> {
        let (n, _) = check_problem(Equation::Discrete, self, &RiccatiOptions::default())?;
        expect_shape("X", x, n, n)?;
        expect_finite("X", x)?;
        Ok(general_residual(Equation::Discrete, self, x).map_or(f64::INFINITY, |p| p.0))
    }
}

/// The solvers' workspace estimate in bytes for `n` states and `m` inputs (the 2n × 2n
/// sign-function iterate, its inverse and LU, and the n × n standard-form matrices):
/// `8·(32n² + 8nm + 4m²)`, saturating.
#[must_use]
pub fn workspace_bytes(n: usize, m: usize) -> usize {
    let (n, m) = (n as u128, m as u128);
    let bytes = 8 * (32 * n * n + 8 * n * m + 4 * m * m);
    usize::try_from(bytes).unwrap_or(usize::MAX)
}

fn check_size(n: usize, m: usize, options: &RiccatiOptions) -> Result<(), ControlError> {
    let required_bytes = workspace_bytes(n, m);
    if required_bytes > options.max_workspace_bytes {
        return Err(ControlError::ProblemTooLarge {
            states: n,
            inputs: m,
            required_bytes,
            limit_bytes: options.max_workspace_bytes,
        });
    }
    Ok(())
}

/// Validates options, size, shapes and entries of a generalised problem; returns `(n, m)`.
/// The continuous equation needs `R ≻ 0`; the discrete one only a symmetric `R` (its
/// `R + BᵀXB ≻ 0` is checked on the solution).
fn check_problem(
    equation: Equation,
    p: &RiccatiProblem<'_>,
    options: &RiccatiOptions,
) -> Result<(usize, usize), ControlError> {
    options.validate()?;
    let n = p.a.nrows();
    let m = p.b.ncols();
    expect_shape("A", p.a, n.max(1), n.max(1))?;
    expect_shape("B", p.b, n, m.max(1))?;
    expect_shape("Q", p.q, n, n)?;
    expect_shape("R", p.r, m, m)?;
    if let Some(s) = p.cross {
        expect_shape("S", s, n, m)?;
    }
    if let Some(e) = p.e {
        expect_shape("E", e, n, n)?;
    }
    check_size(n, m, options)?;
    for (name, mat) in [("A", p.a), ("B", p.b), ("Q", p.q), ("R", p.r)] {
        expect_finite(name, mat)?;
    }
    if let Some(s) = p.cross {
        expect_finite("S", s)?;
    }
    if let Some(e) = p.e {
        expect_finite("E", e)?;
    }
    check_symmetric("Q", p.q)?;
    check_symmetric("R", p.r)?;
    if equation == Equation::Continuous {
        check_positive_definite_r(p.r)?;
    }
    Ok((n, m))
}

#[allow(clippy::cast_precision_loss)]
fn check_positive_definite_r(r: MatRef<'_, f64>) -> Result<(), ControlError> {
    let m = r.nrows();
    let r_eig = symmetric_eigenvalues("R", r)?;
    let r_scale = r_eig.iter().fold(0.0_f64, |acc, x| acc.max(x.abs()));
    let r_min = r_eig.iter().copied().fold(f64::INFINITY, f64::min);
    if r_min <= 1e-14 * r_scale * (m as f64) || r_min <= 0.0 {
        return Err(ControlError::NotPositiveDefinite { name: "R", min_eigenvalue: r_min });
    }
    Ok(())
}

/// Checks the shapes and entries of `(A, B, Q, R)`; returns `(n, m)`.
pub(crate) fn validate(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
) -> Result<(usize, usize), ControlError> {
    let n = a.nrows();
    let m = b.ncols();
    expect_shape("A", a, n.max(1), n.max(1))?;
    expect_shape("B", b, n, m.max(1))?;
    expect_shape("Q", q, n, n)?;
    expect_shape("R", r, m, m)?;
    for (name, mat) in [("A", a), ("B", b), ("Q", q), ("R", r)] {
        expect_finite(name, mat)?;
    }
    check_symmetric("Q", q)?;
    check_symmetric("R", r)?;
    let q_eig = symmetric_eigenvalues("Q", q)?;
    let q_scale = q_eig.iter().fold(0.0_f64, |acc, x| acc.max(x.abs()));
    let q_min = q_eig.iter().copied().fold(f64::INFINITY, f64::min);
    if q_min < -1e-12 * q_scale.max(f64::MIN_POSITIVE) {
        return Err(ControlError::NotPositiveSemidefinite { name: "Q", min_eigenvalue: q_min });
    }
    let r_eig = symmetric_eigenvalues("R", r)?;
    let r_scale = r_eig.iter().fold(0.0_f64, |acc, x| acc.max(x.abs()));
    let r_min = r_eig.iter().copied().fold(f64::INFINITY, f64::min);
    if r_min <= 1e-14 * r_scale * (m as f64) || r_min <= 0.0 {
        return Err(ControlError::NotPositiveDefinite { name: "R", min_eigenvalue: r_min });
    }
    Ok((n, m))
}

pub(crate) fn expect_shape(
    name: &'static str,
    mat: MatRef<'_, f64>,
    rows: usize,
    cols: usize,
) -> Result<(), ControlError> {
    if mat.nrows() == rows && mat.ncols() == cols {
        Ok(())
    } else {
        Err(ControlError::DimensionMismatch {
            name,
            expected_rows: rows,
            expected_cols: cols,
            rows: mat.nrows(),
            cols: mat.ncols(),
        })
    }
}

pub(crate) fn expect_finite(name: &'static str, mat: MatRef<'_, f64>) -> Result<(), ControlError> {
    for j in 0..mat.ncols() {
        for i in 0..mat.nrows() {
            if !mat[(i, j)].is_finite() {
                return Err(ControlError::NonFinite { name, row: i, col: j });
            }
        }
    }
    Ok(())
}

fn check_symmetric(name: &'static str, mat: MatRef<'_, f64>) -> Result<(), ControlError> {
    let n = mat.nrows();
    let mut asymmetry = 0.0_f64;
    for j in 0..n {
        for i in 0..j {
            asymmetry = asymmetry.max((mat[(i, j)] - mat[(j, i)]).abs());
        }
    }
    // Weights typed in by hand are exactly symmetric; allow only rounding noise.
    if asymmetry > 1e-12 * mat.norm_max().max(f64::MIN_POSITIVE) {
        return Err(ControlError::NotSymmetric { name, asymmetry });
    }
    Ok(())
}

fn symmetric_eigenvalues(
    name: &'static str,
    mat: MatRef<'_, f64>,
) -> Result<Vec<f64>, ControlError> {
    mat.self_adjoint_eigenvalues(Side::Lower).map_err(|_| ControlError::EigenvalueFailure { name })
}

/// `R⁻¹Bᵀ` through a Cholesky factorisation of `R`.
fn r_inv_bt(b: MatRef<'_, f64>, r: MatRef<'_, f64>) -> Result<Mat<f64>, ControlError> {
    let llt = r
        .llt(Side::Lower)
        .map_err(|_| ControlError::NotPositiveDefinite { name: "R", min_eigenvalue: 0.0 })?;
    Ok(llt.solve(b.transpose()))
}

/// Relative residual of the continuous-time equation (SPEC §3.1):
/// `‖AᵀS + SA − SGS + Q‖_F / (‖Q‖_F + 2‖AᵀS‖_F + ‖SGS‖_F)` with `G = BR⁻¹Bᵀ`.
pub fn care_residual_with_g(
    a: MatRef<'_, f64>,
    g: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    s: MatRef<'_, f64>,
) -> (Mat<f64>, f64) {
    let ats = a.transpose() * s;
    let sgs = s * g * s;
    let res = &ats + ats.transpose() - &sgs + q;
    let scale = q.norm_l2() + 2.0 * ats.norm_l2() + sgs.norm_l2();
    let norm = res.norm_l2();
    let rel = if norm == 0.0 { 0.0 } else { norm / scale };
    (res, rel)
}

/// Relative residual of `S` in the continuous-time equation `AᵀS + SA − SBR⁻¹BᵀS + Q = 0`:
/// `‖AᵀS + SA − SGS + Q‖_F / (‖Q‖_F + 2‖AᵀS‖_F + ‖SGS‖_F)`.
///
/// # Errors
/// The validation errors of [`care`].
pub fn care_residual(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
    s: MatRef<'_, f64>,
) -> Result<f64, ControlError> {
    let (n, _) = validate(a, b, q, r)?;
    expect_shape("S", s, n, n)?;
    let g = b * r_inv_bt(b, r)?;
    Ok(care_residual_with_g(a, g.as_ref(), q, s).1)
}

/// The discrete residual matrix and its relative norm
/// `‖AᵀSA − S − AᵀSB(R + BᵀSB)⁻¹BᵀSA + Q‖_F / (‖Q‖_F + ‖S‖_F + ‖AᵀSA‖_F + ‖…‖_F)`,
/// and the gain `(R + BᵀSB)⁻¹BᵀSA`.
fn dare_residual_parts(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
    s: MatRef<'_, f64>,
) -> Option<(Mat<f64>, f64, Mat<f64>)> {
    let sa = s * a;
    let sb = s * b;
    let bt_sa = b.transpose() * &sa;
    let m = r + b.transpose() * &sb;
    let gain = m.llt(Side::Lower).ok()?.solve(&bt_sa);
    let correction = bt_sa.transpose() * &gain;
    let atsa = a.transpose() * &sa;
    let res = &atsa - s - &correction + q;
    let scale = q.norm_l2() + s.norm_l2() + atsa.norm_l2() + correction.norm_l2();
    let norm = res.norm_l2();
    let rel = if norm == 0.0 { 0.0 } else { norm / scale };
    Some((res, rel, gain))
}

/// Relative residual of `S` in the discrete-time equation
/// `S = AᵀSA − AᵀSB(R + BᵀSB)⁻¹BᵀSA + Q`:
/// `‖AᵀSA − S − AᵀSB(R + BᵀSB)⁻¹BᵀSA + Q‖_F / (‖Q‖_F + ‖S‖_F + ‖AᵀSA‖_F + ‖…‖_F)`.
/// Infinite when `R + BᵀSB` is not positive definite.
///
/// # Errors
/// The validation errors of [`dare`].
pub fn dare_residual(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
    s: MatRef<'_, f64>,
) -> Result<f64, ControlError> {
    let (n, _) = validate(a, b, q, r)?;
    expect_shape("S", s, n, n)?;
    Ok(dare_residual_parts(a, b, q, r, s).map_or(f64::INFINITY, |p| p.1))
}

/// Induced 1-norm (largest column sum).
fn norm_1(mat: MatRef<'_, f64>) -> f64 {
    (0..mat.ncols())
        .map(|j| (0..mat.nrows()).map(|i| mat[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// The standard problem that a generalised one is reduced to: CARE
/// `ĀᵀY + YĀ − YGY + Q̄ = 0`, DARE `Y = ĀᵀYĀ − ĀᵀYB̂(R₀ + B̂ᵀYB̂)⁻¹B̂ᵀYĀ + Q̄`, with
/// `EᵀXE = X̃ = Y + αI`.
struct Reduced {
    /// `E⁻¹` (`None`: `E = I`).
    e_inv: Option<Mat<f64>>,
    /// `E⁻¹A`, `E⁻¹B`.
    a_hat: Mat<f64>,
    b_hat: Mat<f64>,
    a_bar: Mat<f64>,
    g: Mat<f64>,
    q_bar: Mat<f64>,
    /// `R` (continuous) or `R + αB̂ᵀB̂` (discrete), positive definite.
    r0: Mat<f64>,
    /// The shift `α` (0 unless a discrete `R` is singular or nearly so).
    shift: f64,
}

#[allow(clippy::cast_precision_loss, clippy::many_single_char_names)]
fn reduce(
    equation: Equation,
    p: &RiccatiProblem<'_>,
    n: usize,
    m: usize,
) -> Result<Reduced, ControlError> {
    let (a_hat, b_hat, e_inv) = match p.e {
        None => (p.a.to_owned(), p.b.to_owned(), None),
        Some(e) => {
            let e_inv = e.partial_piv_lu().inverse();
            let rcond = 1.0 / (norm_1(e) * norm_1(e_inv.as_ref()));
            // A numerically singular E means infinite eigenvalues of the pencil, which the
            // reduction to a standard problem cannot represent.
            if !(rcond.is_finite() && rcond > (n as f64) * f64::EPSILON) {
                return Err(ControlError::SingularDescriptor { rcond: rcond.max(0.0) });
            }
            (&e_inv * p.a, &e_inv * p.b, Some(e_inv))
        }
    };
    let cross = p.cross.map_or_else(|| Mat::zeros(n, m), |s| s.to_owned());
    let mut r0 = p.r.to_owned();
    let mut s0 = cross;
    let mut q0 = p.q.to_owned();
    let mut shift = 0.0;
    if equation == Equation::Discrete {
        let r_eig = symmetric_eigenvalues("R", p.r)?;
        let r_scale = r_eig.iter().fold(0.0_f64, |acc, x| acc.max(x.abs()));
        let r_min = r_eig.iter().copied().fold(f64::INFINITY, f64::min);
        if r_min <= f64::EPSILON.sqrt() * r_scale || r_min <= 0.0 {
            // X̃ = αI + Y: R + B̂ᵀX̃B̂ = (R + αB̂ᵀB̂) + B̂ᵀYB̂, so a singular R is replaced
            // by R + αB̂ᵀB̂ (positive definite when B̂ has full column rank), with
            // S₀ = S + αÂᵀB̂ and Q₀ = Q + αÂᵀÂ − αI. α is on the scale of the data.
            let b2 = b_hat.norm_l2().powi(2);
            if b2 > 0.0 {
                let data = p.r.norm_l2() + p.q.norm_l2() + s0.norm_l2();
                shift = if data > 0.0 { data / b2 } else { 1.0 / b2 };
                r0 = &r0 + faer::Scale(shift) * (b_hat.transpose() * &b_hat);
                s0 = &s0 + faer::Scale(shift) * (a_hat.transpose() * &b_hat);
                q0 = &q0 + faer::Scale(shift) * (a_hat.transpose() * &a_hat)
                    - faer::Scale(shift) * Mat::<f64>::identity(n, n);
            }
        }
    }
    r0 = symmetrize(&r0);
    let name = if equation == Equation::Discrete { "R + BᵀXB" } else { "R" };
    let llt = r0.llt(Side::Lower).map_err(|_| ControlError::NotPositiveDefinite {
        name,
        min_eigenvalue: symmetric_eigenvalues(name, r0.as_ref())
            .ok()
            .and_then(|e| e.into_iter().reduce(f64::min))
            .unwrap_or(0.0),
    })?;
    let rinv_bt = llt.solve(b_hat.transpose());
    let rinv_st = llt.solve(s0.transpose());
    let g = symmetrize(&(&b_hat * &rinv_bt));
    let a_bar = &a_hat - &b_hat * &rinv_st;
    let q_bar = symmetrize(&(&q0 - &s0 * &rinv_st));
    if !(is_finite(g.as_ref()) && is_finite(a_bar.as_ref()) && is_finite(q_bar.as_ref())) {
        return Err(ControlError::NotPositiveDefinite { name, min_eigenvalue: 0.0 });
    }
    Ok(Reduced { e_inv, a_hat, b_hat, a_bar, g, q_bar, r0, shift })
}

/// Runs the scaled sign iteration on `z` (2n × 2n) and returns `X` from the stable
/// invariant subspace `[I; X]`: `sign(Z)[I; X] = −[I; X]`, i.e.
/// `[W₁₂; W₂₂ + I] X = −[W₁₁ + I; W₂₁]`, solved by least squares. An iteration that hits
/// its cap still yields a candidate: eigenvalues close to the boundary converge slowly,
/// and the Newton refinement and the checks decide.
#[allow(clippy::cast_precision_loss)]
fn sign_subspace(
    mut z: Mat<f64>,
    n: usize,
    options: &RiccatiOptions,
    equation: Equation,
    stage: &'static str,
) -> Result<SignResult, ControlError> {
    let mut scaling = true;
    let mut previous = f64::INFINITY;
    let mut previous_change = f64::INFINITY;
    let mut iterations = 0;
    let mut settled = false;
    while iterations < options.max_iterations {
        iterations += 1;
        let lu = z.partial_piv_lu();
        let u = lu.U();
        let mut log_det = 0.0;
        for i in 0..2 * n {
            let pivot = u[(i, i)].abs();
            if !pivot.is_finite() || pivot <= 0.0 {
                return Err(singular(equation, stage));
            }
            log_det += pivot.ln();
        }
        let z_inv = lu.inverse();
        if !is_finite(z_inv.as_ref()) {
            return Err(singular(equation, stage));
        }
        // Determinant scaling μ = |det Z|^(−1/2n) speeds up the early iterations; it is
        // switched off near convergence, where it would only add rounding.
        let mu = if scaling { (-log_det / (2 * n) as f64).exp() } else { 1.0 };
        let next =
            Mat::from_fn(2 * n, 2 * n, |i, j| f64::midpoint(mu * z[(i, j)], z_inv[(i, j)] / mu));
        let change = relative_change(next.as_ref(), z.as_ref());
        z = next;
        if !change.is_finite() {
            return Err(singular(equation, stage));
        }
        if change < 1e-2 {
            scaling = false;
        }
        previous = change;
        if converged(change, previous_change, options.convergence_tolerance) {
            settled = true;
            break;
        }
        previous_change = change;
    }
    // Still changing by O(1) at the cap: cycling around eigenvalues on the boundary (the
    // sign function does not exist), whatever a refinement might make of the candidate.
    if !settled && (previous >= 1e-2 || previous.is_nan()) {
        return Err(ControlError::NoStabilisingSolution {
            equation,
            reason: NoSolutionReason::NotConverging { stage, change: previous },
        });
    }
    let lhs = Mat::from_fn(2 * n, n, |i, j| {
        if i < n { z[(i, j + n)] } else { z[(i, j + n)] + if i - n == j { 1.0 } else { 0.0 } }
    });
    let rhs = Mat::from_fn(2 * n, n, |i, j| {
        if i < n { -(z[(i, j)] + if i == j { 1.0 } else { 0.0 }) } else { -z[(i, j)] }
    });
    let x = lhs.qr().solve_lstsq(&rhs);
    if !is_finite(x.as_ref()) {
        return Err(singular(equation, "stable subspace"));
    }
    // A slowly converging iteration has not finished: the candidate may still be refined.
    let unsettled = (!settled).then_some(ControlError::NoConvergence {
        equation,
        stage,
        iterations,
        change: previous,
    });
    Ok(SignResult { x: symmetrize(&x), iterations, unsettled })
}

/// The sign function's candidate; `unsettled` is the error to report if the iteration hit
/// its cap and the candidate (after refinement) fails the checks.
struct SignResult {
    x: Mat<f64>,
    iterations: usize,
    unsettled: Option<ControlError>,
}

/// Structure-preserving doubling (Chu, Fan & Lin 2005) for
/// `Y = ĀᵀYĀ − ĀᵀY(I + GY)⁻¹GYĀ + Q̄`: `A_{k+1} = A_k W⁻¹ A_k`,
/// `G_{k+1} = G_k + A_k W⁻¹ G_k A_kᵀ`, `H_{k+1} = H_k + A_kᵀ H_k W⁻¹ A_k`,
/// `W = I + G_k H_k`; `H_k → Y`.
fn doubling(red: &Reduced, n: usize, options: &RiccatiOptions) -> Result<SignResult, ControlError> {
    const EQ: Equation = Equation::Discrete;
    const STAGE: &str = "structure-preserving doubling";
    let identity = Mat::<f64>::identity(n, n);
    let mut ak = red.a_bar.clone();
    let mut gk = red.g.clone();
    let mut hk = red.q_bar.clone();
    let mut previous = f64::INFINITY;
    let mut iterations = 0;
    loop {
        if iterations >= options.max_iterations {
            return Err(ControlError::NoConvergence {
                equation: EQ,
                stage: STAGE,
                iterations,
                change: previous,
            });
        }
        iterations += 1;
        let w = &identity + &gk * &hk;
        let lu = w.partial_piv_lu();
        let u = lu.U();
        if (0..n).any(|i| u[(i, i)] == 0.0 || !u[(i, i)].is_finite()) {
            return Err(singular(EQ, STAGE));
        }
        let v1 = lu.solve(&ak);
        let v2 = lu.solve(&gk);
        let a_next = &ak * &v1;
        let g_next = symmetrize(&(&gk + &ak * &v2 * ak.transpose()));
        let h_next = symmetrize(&(&hk + ak.transpose() * &hk * &v1));
        let change = relative_change(h_next.as_ref(), hk.as_ref());
        if !change.is_finite() || !is_finite(h_next.as_ref()) || !is_finite(a_next.as_ref()) {
            return Err(singular(EQ, STAGE));
        }
        ak = a_next;
        gk = g_next;
        hk = h_next;
        if converged(change, previous, options.convergence_tolerance) {
            return Ok(SignResult { x: hk, iterations, unsettled: None });
        }
        previous = change;
    }
}

/// The Cayley transform `Z = (M + L)⁻¹(M − L)` of the symplectic pencil
/// `M − λL`, `M = [[Ā, 0], [−Q̄, I]]`, `L = [[I, G], [0, Āᵀ]]`: `|λ| < 1 ↦ Re μ < 0`, so
/// the sign function finds the stable deflating subspace `[I; Y]`.
fn cayley_sign(
    red: &Reduced,
    n: usize,
    options: &RiccatiOptions,
) -> Result<SignResult, ControlError> {
    const EQ: Equation = Equation::Discrete;
    let (a, g, q) = (&red.a_bar, &red.g, &red.q_bar);
    let delta = |i: usize, j: usize| if i == j { 1.0 } else { 0.0 };
    let block = |sign: f64| {
        Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
            (true, true) => a[(i, j)] + sign * delta(i, j),
            (true, false) => sign * g[(i, j - n)],
            (false, true) => -q[(i - n, j)],
            (false, false) => delta(i, j) + sign * a[(j - n, i - n)],
        })
    };
    let plus = block(1.0);
    let minus = block(-1.0);
    let lu = plus.partial_piv_lu();
    let u = lu.U();
    // M + L singular: λ = −1 is an eigenvalue, on the unit circle.
    if (0..2 * n).any(|i| u[(i, i)] == 0.0 || !u[(i, i)].is_finite()) {
        return Err(singular(EQ, "Cayley transform"));
    }
    let z = lu.solve(&minus);
    if !is_finite(z.as_ref()) {
        return Err(singular(EQ, "Cayley transform"));
    }
    sign_subspace(z, n, options, EQ, "matrix sign function (Cayley)")
}

/// Newton–Kleinman (continuous) or Hewer (discrete) refinement of `Y` in correction form:
/// `A_clᵀΔ + ΔA_cl = −Res(Y)` / `A_clᵀΔA_cl − Δ = −Res(Y)`. Returns the refined `Y`, the
/// accepted steps, the relative standard-form residual, and `Ω⁻¹(I)` if requested.
#[allow(clippy::cast_precision_loss)]
fn refine(
    equation: Equation,
    red: &Reduced,
    mut y: Mat<f64>,
    n: usize,
    options: &RiccatiOptions,
) -> (Mat<f64>, usize, Option<Mat<f64>>) {
    let residual = |y: MatRef<'_, f64>| -> Option<(Mat<f64>, f64, Mat<f64>)> {
        match equation {
            Equation::Continuous => {
                let (res, rel) =
                    care_residual_with_g(red.a_bar.as_ref(), red.g.as_ref(), red.q_bar.as_ref(), y);
                let acl = &red.a_bar - &red.g * y;
                Some((res, rel, acl))
            }
            Equation::Discrete => {
                let (res, rel, gain) = dare_residual_parts(
                    red.a_bar.as_ref(),
                    red.b_hat.as_ref(),
                    red.q_bar.as_ref(),
                    red.r0.as_ref(),
                    y,
                )?;
                let acl = &red.a_bar - &red.b_hat * &gain;
                Some((res, rel, acl))
            }
        }
    };
    let identity = Mat::<f64>::identity(n, n);
    let solve = |acl: MatRef<'_, f64>, rhs: &[MatRef<'_, f64>]| match equation {
        Equation::Continuous => lyapunov_stable(acl, rhs, options.max_iterations),
        Equation::Discrete => stein_stable(acl, rhs, options.max_iterations),
    };
    let Some((mut res, mut rel, mut acl)) = residual(y.as_ref()) else {
        return (y, 0, None);
    };
    // Stop at the rounding level of the residual.
    let target = 4.0 * f64::EPSILON * (n as f64).sqrt();
    let mut steps = 0;
    let mut h = None;
    for _ in 0..options.max_refinement_steps {
        if rel <= target || rel.is_nan() {
            break;
        }
        // `Ω⁻¹(I)` for the condition estimate rides along with the correction once the
        // residual is small, i.e. in the last steps, whose closed loop is (to first
        // order) the answer's: a second right-hand side makes every iteration of the
        // Lyapunov / Stein solver two n × n products dearer (an inverse and two products
        // for one), so carrying it through the early steps of a long refinement
        // (CAREX 20: 2e-3 → 2e-7 → 1e-12 → 7e-14 → 5e-14) only to overwrite it cost a
        // fifth of the refinement.
        let rhs: Vec<MatRef<'_, f64>> = if options.estimate_condition && rel <= 1e-8 {
            vec![res.as_ref(), identity.as_ref()]
        } else {
            vec![res.as_ref()]
        };
        let Some(mut sol) = solve(acl.as_ref(), &rhs) else {
            break;
        };
        if sol.len() > 1 {
            h = sol.pop();
        }
        let candidate = &y + &sol[0];
        let Some((cand_res, cand_rel, cand_acl)) = residual(candidate.as_ref()) else {
            break;
        };
        if cand_rel >= rel || cand_rel.is_nan() {
            break;
        }
        // Near the rounding floor a step that gains less than 4× is the last worth taking.
        let stagnating = cand_rel > 0.25 * rel && cand_rel < 1e-12;
        y = candidate;
        res = cand_res;
        rel = cand_rel;
        acl = cand_acl;
        steps += 1;
        if stagnating {
            break;
        }
    }
    if options.estimate_condition && h.is_none() {
        h = solve(acl.as_ref(), &[identity.as_ref()]).and_then(|mut v| v.pop());
    }
    (y, steps, h)
}

/// First-order relative condition estimate from `H = Ω⁻¹(I)` (see
/// [`RiccatiSolution::condition_estimate`]).
fn condition_estimate(
    equation: Equation,
    red: &Reduced,
    x_tilde: &Mat<f64>,
    h: &Mat<f64>,
) -> Option<f64> {
    condition_from_norms(
        equation,
        red.q_bar.norm_l2(),
        red.a_bar.norm_l2(),
        red.g.norm_l2(),
        x_tilde.norm_l2(),
        h.norm_l2(),
    )
}

/// [`RiccatiSolution::condition_estimate`] from the Frobenius norms of `Q̄`, `Ā`, `G`,
/// `X̃` and `H = Ω⁻¹(I)`.
fn condition_from_norms(equation: Equation, q: f64, a: f64, g: f64, x: f64, h: f64) -> Option<f64> {
    let data = match equation {
        Equation::Continuous => q + 2.0 * a * x + g * x * x,
        Equation::Discrete => q + a * a * x + a * a * g * x * x,
    };
    let kappa = h * data / x.max(f64::MIN_POSITIVE);
    kappa.is_finite().then_some(kappa)
}

/// Residual of `X` in the original generalised equation: `(relative residual, gain)`.
#[allow(clippy::cast_precision_loss)]
fn general_residual(
    equation: Equation,
    p: &RiccatiProblem<'_>,
    x: MatRef<'_, f64>,
) -> Result<(f64, Mat<f64>), ControlError> {
    let (n, m) = (p.a.nrows(), p.b.ncols());
    let xe = p.e.map_or_else(|| x.to_owned(), |e| x * e);
    let cross = p.cross.map_or_else(|| Mat::zeros(n, m), |s| s.to_owned());
    let (res, scale, gain) = match equation {
        Equation::Continuous => {
            let atxe = p.a.transpose() * &xe;
            // EᵀXB + S.
            let t = xe.transpose() * p.b + &cross;
            let llt = p.r.llt(Side::Lower).map_err(|_| ControlError::NotPositiveDefinite {
                name: "R",
                min_eigenvalue: 0.0,
            })?;
            let gain = llt.solve(t.transpose());
            let corr = &t * &gain;
            let res = &atxe + atxe.transpose() - &corr + p.q;
            let scale = p.q.norm_l2() + 2.0 * atxe.norm_l2() + corr.norm_l2();
            (res, scale, gain)
        }
        Equation::Discrete => {
            let xa = x * p.a;
            let xb = x * p.b;
            let atxa = p.a.transpose() * &xa;
            let exe = p.e.map_or_else(|| x.to_owned(), |e| e.transpose() * &xe);
            let denominator = symmetrize(&(p.r + p.b.transpose() * &xb));
            let t = p.a.transpose() * &xb + &cross;
            let llt =
                denominator.llt(Side::Lower).map_err(|_| ControlError::NoStabilisingSolution {
                    equation,
                    reason: NoSolutionReason::IndefiniteGainMatrix,
                })?;
            // Positive definite relative to its own scale, not just by a lucky Cholesky:
            // a numerically singular R + BᵀXB makes the gain meaningless.
            let eig = symmetric_eigenvalues("R + BᵀXB", denominator.as_ref())?;
            let largest = eig.iter().fold(0.0_f64, |acc, x| acc.max(x.abs()));
            let smallest = eig.iter().copied().fold(f64::INFINITY, f64::min);
            if smallest <= 1e3 * (m as f64) * f64::EPSILON * largest {
                return Err(ControlError::NoStabilisingSolution {
                    equation,
                    reason: NoSolutionReason::IndefiniteGainMatrix,
                });
            }
            let gain = llt.solve(t.transpose());
            let corr = &t * &gain;
            let res = &atxa - &exe - &corr + p.q;
            let scale = p.q.norm_l2() + exe.norm_l2() + atxa.norm_l2() + corr.norm_l2();
            (res, scale, gain)
        }
    };
    let norm = res.norm_l2();
    let rel = if norm == 0.0 { 0.0 } else { norm / scale };
    Ok((rel, gain))
}

/// Closed-loop eigenvalues and the stability check of SPEC §3.1.
fn closed_loop_check(
    equation: Equation,
    acl: MatRef<'_, f64>,
    margin: f64,
) -> Result<Vec<c64>, ControlError> {
    let poles =
        acl.eigenvalues().map_err(|_| ControlError::EigenvalueFailure { name: "A − BL" })?;
    check_poles(equation, &poles, acl.norm_l2(), margin)?;
    Ok(poles)
}

/// Stability check of a list of closed-loop eigenvalues (see
/// [`RiccatiOptions::stability_margin`]).
fn check_poles(
    equation: Equation,
    poles: &[c64],
    acl_norm: f64,
    margin: f64,
) -> Result<(), ControlError> {
    let (bound, stable) = match equation {
        Equation::Continuous => {
            let bound = poles.iter().map(|p| p.re).fold(f64::NEG_INFINITY, f64::max);
            (bound, bound < -margin * acl_norm)
        }
        Equation::Discrete => {
            let bound = poles.iter().map(|p| p.norm()).fold(0.0_f64, f64::max);
            (bound, bound < 1.0 - margin)
        }
    };
    if stable {
        Ok(())
    } else {
        Err(ControlError::NoStabilisingSolution {
            equation,
            reason: NoSolutionReason::UnstableClosedLoop { spectral_bound: bound },
        })
    }
}

fn singular(equation: Equation, stage: &'static str) -> ControlError {
    ControlError::NoStabilisingSolution {
        equation,
        reason: NoSolutionReason::SingularIteration { stage },
    }
}

/// The solver proper, on validated data.
fn solve_validated(
    equation: Equation,
    p: &RiccatiProblem<'_>,
    n: usize,
    m: usize,
    options: &RiccatiOptions,
) -> Result<RiccatiSolution, ControlError> {
    let red = reduce(equation, p, n, m)?;
    let (candidate, method) = match equation {
        Equation::Continuous => {
            let (a, g, q) = (&red.a_bar, &red.g, &red.q_bar);
            let hamiltonian = Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
                (true, true) => a[(i, j)],
                (true, false) => -g[(i, j - n)],
                (false, true) => -q[(i - n, j)],
                (false, false) => -a[(j - n, i - n)],
            });
            let c = sign_subspace(hamiltonian, n, options, equation, "matrix sign function")?;
            (c, Method::SignFunction)
        }
        Equation::Discrete => match doubling(&red, n, options) {
            Ok(c) => (c, Method::Doubling),
            Err(_) => (cayley_sign(&red, n, options)?, Method::CayleySignFunction),
        },
    };
    let attempt = |c: SignResult, method: Method| {
        let unsettled = c.unsettled;
        finish(equation, p, &red, c.x, c.iterations, method, n, options)
            .map_err(|e| unsettled.unwrap_or(e))
    };
    match attempt(candidate, method) {
        // Doubling can converge to a poor answer on indefinite data; the Cayley sign
        // function is the second opinion before giving up.
        Err(e) if method == Method::Doubling => match cayley_sign(&red, n, options) {
            Ok(c) => attempt(c, Method::CayleySignFunction).map_err(|_| e),
            Err(_) => Err(e),
        },
        other => other,
    }
}

#[allow(clippy::too_many_arguments)]
fn finish(
    equation: Equation,
    p: &RiccatiProblem<'_>,
    red: &Reduced,
    y: Mat<f64>,
    iterations: usize,
    method: Method,
    n: usize,
    options: &RiccatiOptions,
) -> Result<RiccatiSolution, ControlError> {
    let (y, refinement_steps, h) = refine(equation, red, y, n, options);
    let x_tilde =
        if red.shift == 0.0 { y } else { &y + faer::Scale(red.shift) * Mat::<f64>::identity(n, n) };
    let x = match &red.e_inv {
        None => x_tilde.clone(),
        Some(e_inv) => symmetrize(&(e_inv.transpose() * &x_tilde * e_inv)),
    };
    if !is_finite(x.as_ref()) {
        return Err(singular(equation, "stable subspace"));
    }
    let (rel, gain) = general_residual(equation, p, x.as_ref())?;
    if rel > options.residual_tolerance || rel.is_nan() {
        return Err(ControlError::NoStabilisingSolution {
            equation,
            reason: NoSolutionReason::ResidualTooLarge {
                residual: rel,
                tolerance: options.residual_tolerance,
            },
        });
    }
    let acl = &red.a_hat - &red.b_hat * &gain;
    let closed_loop_poles = closed_loop_check(equation, acl.as_ref(), options.stability_margin)?;
    let condition_estimate = h.and_then(|h| condition_estimate(equation, red, &x_tilde, &h));
    Ok(RiccatiSolution {
        s: x,
        gain,
        closed_loop_poles,
        iterations,
        refinement_steps,
        residual: rel,
        condition_estimate,
        method,
    })
}

/// Largest number of states for which [`care`], [`dare`], [`solve_care`] and
/// [`solve_dare`] first try the fixed-size path: standard single-input problems (no `E`,
/// no `S`, `m = 1`, `r > 0`, `Q` exactly symmetric and positive definite) are solved by
/// the structure-preserving doubling on stack matrices of [`crate::lq`]
/// ([`Method::CayleyDoubling`] / [`Method::Doubling`], no refinement steps). Its
/// answer passes the same checks as the reference path's: the relative residual of the
/// same definition, the closed-loop eigenvalues with the same margin, and the condition
/// estimate of the same formula (with `Ω⁻¹(I)` from a stack Lyapunov / Stein solve).
/// Anything else, or a fixed-size answer that fails a check, goes to the reference path.
pub const FIXED_SIZE_MAX_STATES: usize = 10;

/// The fixed-size path for a validated problem (see [`FIXED_SIZE_MAX_STATES`]); `None`
/// when it does not apply or its answer fails a check.
fn fixed_size(
    equation: Equation,
    p: &RiccatiProblem<'_>,
    options: &RiccatiOptions,
) -> Option<RiccatiSolution> {
    if p.e.is_some() || p.cross.is_some() || p.b.ncols() != 1 {
        return None;
    }
    match p.a.nrows() {
        1 => fixed::<1>(equation, p, options),
        2 => fixed::<2>(equation, p, options),
        3 => fixed::<3>(equation, p, options),
        4 => fixed::<4>(equation, p, options),
        5 => fixed::<5>(equation, p, options),
        6 => fixed::<6>(equation, p, options),
        7 => fixed::<7>(equation, p, options),
        8 => fixed::<8>(equation, p, options),
        9 => fixed::<9>(equation, p, options),
        10 => fixed::<10>(equation, p, options),
        _ => None,
    }
}

fn fixed<const N: usize>(
    equation: Equation,
    p: &RiccatiProblem<'_>,
    options: &RiccatiOptions,
) -> Option<RiccatiSolution> {
    let a = SMatrix::<f64, N, N>::from_fn(|i, j| p.a[(i, j)]);
    let b = SVector::<f64, N>::from_fn(|i, _| p.b[(i, 0)]);
    let q = SMatrix::<f64, N, N>::from_fn(|i, j| p.q[(i, j)]);
    let r = p.r[(0, 0)];
    let design = crate::lq::fast_design(equation, &a, &b, &q, r, options)?;
    let x = Mat::from_fn(N, N, |i, j| design.s[(i, j)]);
    // The residual and gain as the reference path computes them for its answer, so that
    // the reported residual is that of `RiccatiProblem::care_residual` / `dare_residual`
    // (the stack check above agrees with it up to rounding).
    let (residual, gain) = general_residual(equation, p, x.as_ref()).ok()?;
    if residual > options.residual_tolerance || residual.is_nan() {
        return None;
    }
    let acl = p.a - p.b * &gain;
    // nalgebra's real Schur form is about three times faster than faer's eigenvalue
    // solver at these sizes; faer's is the fallback should it not converge.
    let acl_na = nalgebra::DMatrix::from_fn(N, N, |i, j| acl[(i, j)]);
    let closed_loop_poles = match nalgebra::Schur::try_new(acl_na, f64::EPSILON, 100 * N) {
        Some(schur) => schur.complex_eigenvalues().iter().copied().collect(),
        None => acl.eigenvalues().ok()?,
    };
    check_poles(equation, &closed_loop_poles, acl.norm_l2(), options.stability_margin).ok()?;
    let condition_estimate = if options.estimate_condition {
        crate::lq::closed_loop_gramian(equation, &design.closed_loop, options.max_iterations)
            .and_then(|h| {
                // ‖G‖_F = ‖bbᵀ‖_F / r = ‖b‖² / r.
                let g = b.norm_squared() / r;
                condition_from_norms(equation, q.norm(), a.norm(), g, design.s.norm(), h.norm())
            })
    } else {
        None
    };
    Some(RiccatiSolution {
        s: x,
        gain,
        closed_loop_poles,
        iterations: design.iterations,
        refinement_steps: 0,
        residual,
        condition_estimate,
        method: match equation {
            Equation::Continuous => Method::CayleyDoubling,
            Equation::Discrete => Method::Doubling,
        },
    })
}

/// The standard LQ problem `(A, B, Q, R)` on the reference path alone (no fixed-size
/// dispatch): for [`crate::lq`]'s fallback, whose own fast path has already failed.
pub(crate) fn standard_reference(
    equation: Equation,
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
    options: &RiccatiOptions,
) -> Result<RiccatiSolution, ControlError> {
    let problem = RiccatiProblem::new(a, b, q, r);
    let (n, m) = check_problem(equation, &problem, options)?;
    validate(a, b, q, r)?;
    solve_validated(equation, &problem, n, m, options)
}

/// Solves the generalised continuous-time algebraic Riccati equation
/// `AᵀXE + EᵀXA − (EᵀXB + S)R⁻¹(BᵀXE + Sᵀ) + Q = 0` for its stabilising solution
/// (Arnold & Laub 1984; MATLAB's `icare`, SciPy's `solve_continuous_are(e=, s=)`).
/// `Q` may be indefinite; `R` must be symmetric positive definite and `E` nonsingular.
///
/// # Errors
/// [`ControlError::InvalidParameter`] for bad options; [`ControlError::ProblemTooLarge`]
/// before any allocation; [`ControlError::DimensionMismatch`], [`ControlError::NonFinite`],
/// [`ControlError::NotSymmetric`], [`ControlError::NotPositiveDefinite`] (R),
/// [`ControlError::SingularDescriptor`] for ill-posed data;
/// [`ControlError::NoStabilisingSolution`] when the pair is not stabilisable or the
/// Hamiltonian has eigenvalues on or near the imaginary axis;
/// [`ControlError::NoConvergence`] when the sign iteration exceeds
/// [`RiccatiOptions::max_iterations`].
///
/// # Example
/// ```
/// use faer::mat;
/// use control::riccati::{RiccatiOptions, RiccatiProblem, solve_care};
/// // CAREX 11 (Abels & Benner 1999) with ε = 0.1: indefinite Q, X = [[2, 1], [1, 1]],
/// // closed-loop poles −ε ± i.
/// let a = mat![[2.9, 1.0], [4.0, 1.9]];
/// let b = mat![[1.0], [1.0]];
/// let q = mat![[-10.6, -4.8], [-4.8, -1.8]];
/// let r = mat![[1.0]];
/// let problem = RiccatiProblem::new(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref());
/// let sol = solve_care(&problem, &RiccatiOptions::default())?;
/// assert!((sol.s[(0, 0)] - 2.0).abs() < 1e-12 && (sol.s[(1, 1)] - 1.0).abs() < 1e-12);
/// assert!(sol.closed_loop_poles.iter().all(|p| p.re < 0.0));
/// assert!(sol.residual < 1e-12);
/// # Ok::<(), control::ControlError>(())
/// ```
pub fn solve_care(
    problem: &RiccatiProblem<'_>,
    options: &RiccatiOptions,
) -> Result<RiccatiSolution, ControlError> {
    let (n, m) = check_problem(Equation::Continuous, problem, options)?;
    if let Some(solution) = fixed_size(Equation::Continuous, problem, options) {
        return Ok(solution);
    }
    solve_validated(Equation::Continuous, problem, n, m, options)
}

/// Solves the generalised discrete-time algebraic Riccati equation
/// `AᵀXA − EᵀXE − (AᵀXB + S)(R + BᵀXB)⁻¹(BᵀXA + Sᵀ) + Q = 0` for its stabilising
/// solution (MATLAB's `idare`, SciPy's `solve_discrete_are(e=, s=)`). `Q` may be
/// indefinite and `R` singular, as long as `R + BᵀXB ≻ 0` at the solution.
///
/// # Errors
/// As [`solve_care`], with the unit circle in place of the imaginary axis; `R` need not
/// be positive definite, but [`NoSolutionReason::IndefiniteGainMatrix`] when
/// `R + BᵀXB` is not positive definite at the candidate.
pub fn solve_dare(
    problem: &RiccatiProblem<'_>,
    options: &RiccatiOptions,
) -> Result<RiccatiSolution, ControlError> {
    let (n, m) = check_problem(Equation::Discrete, problem, options)?;
    if let Some(solution) = fixed_size(Equation::Discrete, problem, options) {
        return Ok(solution);
    }
    solve_validated(Equation::Discrete, problem, n, m, options)
}

/// Solves the continuous-time algebraic Riccati equation (SPEC §3.1)
/// `AᵀS + SA − SBR⁻¹BᵀS + Q = 0` of LQ design for its stabilising solution.
///
/// `A` is n × n, `B` n × m, `Q` n × n symmetric positive semidefinite, `R` m × m symmetric
/// positive definite. [`solve_care`] takes indefinite `Q`, a cross term and a descriptor.
///
/// # Errors
/// [`ControlError::InvalidParameter`] for bad options; [`ControlError::ProblemTooLarge`];
/// [`ControlError::DimensionMismatch`], [`ControlError::NonFinite`],
/// [`ControlError::NotSymmetric`], [`ControlError::NotPositiveSemidefinite`] (Q),
/// [`ControlError::NotPositiveDefinite`] (R) for ill-posed data;
/// [`ControlError::NoStabilisingSolution`] when the pair is not stabilisable or the
/// Hamiltonian has eigenvalues on the imaginary axis; [`ControlError::NoConvergence`] when
/// the sign iteration exceeds [`RiccatiOptions::max_iterations`].
///
/// # Example
/// ```
/// use faer::mat;
/// use control::riccati::{care, RiccatiOptions};
/// // Double integrator, Q = I, R = 1: S = [[√3, 1], [1, √3]].
/// let a = mat![[0.0, 1.0], [0.0, 0.0]];
/// let b = mat![[0.0], [1.0]];
/// let q = mat![[1.0, 0.0], [0.0, 1.0]];
/// let r = mat![[1.0]];
/// let sol = care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref(), &RiccatiOptions::default())?;
/// assert!((sol.s[(0, 0)] - 3f64.sqrt()).abs() < 1e-12);
/// assert!(sol.residual < 1e-12);
/// # Ok::<(), control::ControlError>(())
/// ```
pub fn care(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
    options: &RiccatiOptions,
) -> Result<RiccatiSolution, ControlError> {
    let problem = RiccatiProblem::new(a, b, q, r);
    let (n, m) = check_problem(Equation::Continuous, &problem, options)?;
    validate(a, b, q, r)?;
    if let Some(solution) = fixed_size(Equation::Continuous, &problem, options) {
        return Ok(solution);
    }
    solve_validated(Equation::Continuous, &problem, n, m, options)
}

/// Solves the discrete-time algebraic Riccati equation (SPEC §3.1)
/// `S = AᵀSA − AᵀSB(R + BᵀSB)⁻¹BᵀSA + Q` of LQ design for its stabilising solution; the
/// gain is `L = (R + BᵀSB)⁻¹BᵀSA`. [`solve_dare`] takes indefinite `Q`, singular `R`, a
/// cross term and a descriptor.
///
/// # Errors
/// As [`care`], with the unit circle in place of the imaginary axis.
///
/// # Example
/// ```
/// use faer::mat;
/// use control::riccati::{dare, RiccatiOptions};
/// // Scalar: s = a²s − a²s²/(r + s) + q with a = 2, q = r = 1 gives s = 2 + √5.
/// let one = mat![[1.0]];
/// let a = mat![[2.0]];
/// let sol = dare(a.as_ref(), one.as_ref(), one.as_ref(), one.as_ref(), &RiccatiOptions::default())?;
/// assert!((sol.s[(0, 0)] - (2.0 + 5f64.sqrt())).abs() < 1e-12);
/// # Ok::<(), control::ControlError>(())
/// ```
pub fn dare(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
    options: &RiccatiOptions,
) -> Result<RiccatiSolution, ControlError> {
    let problem = RiccatiProblem::new(a, b, q, r);
    let (n, m) = check_problem(Equation::Discrete, &problem, options)?;
    validate(a, b, q, r)?;
    if let Some(solution) = fixed_size(Equation::Discrete, &problem, options) {
        return Ok(solution);
    }
    solve_validated(Equation::Discrete, &problem, n, m, options)
}
