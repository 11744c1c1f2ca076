//! A Riccati problem: its data and their validation, the residuals of a candidate on the
//! original equation and the closed-loop check every answer passes.

use faer::linalg::solvers::Solve;
use faer::{Mat, MatRef, Side, c64};

use crate::check::{expect_finite, expect_shape, symmetrize};
use crate::error::{ControlError, Equation, NoSolutionReason};
use crate::riccati::options::RiccatiOptions;

/// A generalised Riccati problem `(A, B, Q, R)` with optional cross term `S` (n × m) and
/// descriptor `E` (n × n); see the [module documentation](crate::riccati) for the equations.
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
/// assert!((sol.x[(0, 0)] - 1.0).abs() < 1e-10 && sol.x[(0, 1)].abs() < 1e-10);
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
    /// The validation errors of [`solve_care`](crate::riccati::solve_care); [`ControlError::DimensionMismatch`] for `X`.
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
    /// The validation errors of [`solve_dare`](crate::riccati::solve_dare); [`ControlError::DimensionMismatch`] for `X`.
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

pub(crate) fn check_size(n: usize, m: usize, options: &RiccatiOptions) -> Result<(), ControlError> {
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
pub(crate) fn check_problem(
    equation: Equation,
    p: &RiccatiProblem<'_>,
    options: &RiccatiOptions,
) -> Result<(usize, usize), ControlError> {
    options.validate()?;
    let n = p.a.nrows();
    let m = p.b.ncols();
    if n == 0 && p.a.ncols() == 0 {
        return Err(ControlError::EmptyProblem { equation });
    }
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
pub(crate) fn check_positive_definite_r(r: MatRef<'_, f64>) -> Result<(), ControlError> {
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

pub(crate) fn check_symmetric(
    name: &'static str,
    mat: MatRef<'_, f64>,
) -> Result<(), ControlError> {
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

pub(crate) fn symmetric_eigenvalues(
    name: &'static str,
    mat: MatRef<'_, f64>,
) -> Result<Vec<f64>, ControlError> {
    mat.self_adjoint_eigenvalues(Side::Lower).map_err(|_| ControlError::EigenvalueFailure { name })
}

/// `R⁻¹Bᵀ` through a Cholesky factorisation of `R`.
pub(crate) fn r_inv_bt(b: MatRef<'_, f64>, r: MatRef<'_, f64>) -> Result<Mat<f64>, ControlError> {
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
/// The validation errors of [`care`](crate::riccati::care).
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
pub(crate) fn dare_residual_parts(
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
/// The validation errors of [`dare`](crate::riccati::dare).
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
pub(crate) fn norm_1(mat: MatRef<'_, f64>) -> f64 {
    (0..mat.ncols())
        .map(|j| (0..mat.nrows()).map(|i| mat[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// [`RiccatiSolution::condition_estimate`] from the Frobenius norms of `Q̄`, `Ā`, `G`,
/// `X̃` and `H = Ω⁻¹(I)`.
pub(crate) fn condition_from_norms(
    equation: Equation,
    q: f64,
    a: f64,
    g: f64,
    x: f64,
    h: f64,
) -> Option<f64> {
    let data = match equation {
        Equation::Continuous => q + 2.0 * a * x + g * x * x,
        Equation::Discrete => q + a * a * x + a * a * g * x * x,
    };
    let kappa = h * data / x.max(f64::MIN_POSITIVE);
    kappa.is_finite().then_some(kappa)
}

/// Residual of `X` in the original generalised equation: `(relative residual, gain)`.
#[allow(clippy::cast_precision_loss)]
pub(crate) fn general_residual(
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
pub(crate) fn closed_loop_check(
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
pub(crate) fn check_poles(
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

pub(crate) fn singular(equation: Equation, stage: &'static str) -> ControlError {
    ControlError::NoStabilisingSolution {
        equation,
        reason: NoSolutionReason::SingularIteration { stage },
    }
}
