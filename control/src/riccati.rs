//! Algebraic Riccati equations on faer: the reference solvers.
//!
//! Both solvers use only LU, QR and Cholesky factorisations (faer 0.24 has no public
//! ordered Schur form):
//!
//! - [`care`]: the scaled matrix-sign function of the Hamiltonian
//!   `H = [[A, −G], [−Q, −Aᵀ]]`, `G = BR⁻¹Bᵀ` (Roberts 1971, determinant scaling of
//!   Byers 1987), whose stable invariant subspace `[I; S]` gives `S` by a least-squares
//!   solve, refined by Newton–Kleinman steps in correction form (Lyapunov equations solved
//!   by LU of their Kronecker form).
//! - [`dare`]: the structure-preserving doubling algorithm (Chu, Fan, Lin 2005), refined by
//!   Hewer (Newton) steps in correction form (Stein equations in Kronecker form).
//!
//! Every solution is checked before it is returned: its relative residual must not exceed
//! [`RiccatiOptions::residual_tolerance`] and its closed loop must be asymptotically stable
//! with the margin [`RiccatiOptions::stability_margin`]. Otherwise the solver returns
//! [`ControlError::NoStabilisingSolution`], never a matrix.
//!
//! The Kronecker Lyapunov/Stein solves cost O(n⁶); they are meant for the sizes of this
//! toolkit (n ≤ 20, a few milliseconds at n = 20).

use faer::linalg::solvers::{DenseSolveCore, Solve, SolveLstsq};
use faer::{Mat, MatRef, Side, c64};

use crate::error::{ControlError, Equation, NoSolutionReason};

/// Tuning of the Riccati solvers. [`Default`] gives the values used throughout the toolkit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RiccatiOptions {
    /// Cap on the sign-function / doubling iterations.
    pub max_iterations: usize,
    /// Stop the sign-function / doubling iteration when the relative change of the
    /// iterate falls below this.
    pub convergence_tolerance: f64,
    /// Cap on the Newton–Kleinman / Hewer refinement steps.
    pub max_refinement_steps: usize,
    /// Largest accepted relative residual (see [`care_residual`], [`dare_residual`]).
    pub residual_tolerance: f64,
    /// Required stability margin, relative to `1 + ‖A_cl‖_max`: continuous closed-loop
    /// eigenvalues must have `Re λ < −margin·(1 + ‖A_cl‖_max)`, discrete ones
    /// `|λ| < 1 − margin`.
    pub stability_margin: f64,
}

impl Default for RiccatiOptions {
    fn default() -> Self {
        Self {
            max_iterations: 100,
            convergence_tolerance: 1e-13,
            max_refinement_steps: 8,
            residual_tolerance: 1e-10,
            stability_margin: 1e-9,
        }
    }
}

/// A checked stabilising solution of a Riccati equation.
#[derive(Debug, Clone)]
pub struct RiccatiSolution {
    /// The stabilising solution `S` (symmetric).
    pub s: Mat<f64>,
    /// The optimal gain `L` (m × n), `u = −Lx`: `R⁻¹BᵀS` (continuous) or
    /// `(R + BᵀSB)⁻¹BᵀSA` (discrete).
    pub gain: Mat<f64>,
    /// Eigenvalues of `A − BL`.
    pub closed_loop_poles: Vec<c64>,
    /// Sign-function or doubling iterations performed.
    pub iterations: usize,
    /// Newton–Kleinman / Hewer refinement steps that were accepted.
    pub refinement_steps: usize,
    /// Relative residual of `S` (see [`care_residual`], [`dare_residual`]).
    pub residual: f64,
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

fn expect_shape(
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

fn expect_finite(name: &'static str, mat: MatRef<'_, f64>) -> Result<(), ControlError> {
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

fn is_finite(mat: MatRef<'_, f64>) -> bool {
    (0..mat.ncols()).all(|j| (0..mat.nrows()).all(|i| mat[(i, j)].is_finite()))
}

fn symmetrize(mat: &Mat<f64>) -> Mat<f64> {
    Mat::from_fn(mat.nrows(), mat.ncols(), |i, j| f64::midpoint(mat[(i, j)], mat[(j, i)]))
}

/// Relative change `‖new − old‖₁ / ‖new‖₁` (entrywise 1-norm; 0 when both are zero).
fn relative_change(new: MatRef<'_, f64>, old: MatRef<'_, f64>) -> f64 {
    let diff = (new - old).norm_l1();
    let scale = new.norm_l1();
    if diff == 0.0 { 0.0 } else { diff / scale }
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

/// Solves `AclᵀΔ + ΔAcl = −W` (continuous) or `AclᵀΔAcl − Δ = −W` (discrete) through the
/// LU factorisation of the n² × n² Kronecker form. `None` when that matrix is singular.
fn solve_lyapunov_kronecker(
    acl: MatRef<'_, f64>,
    w: MatRef<'_, f64>,
    discrete: bool,
) -> Option<Mat<f64>> {
    let n = acl.nrows();
    let nn = n * n;
    // Column-major vec: entry (i, j) of Δ sits at i + j n.
    // vec(AᵀΔ)  = (I ⊗ Aᵀ) vec Δ: ((i,j),(k,l)) ↦ δ_jl A_ki
    // vec(ΔA)   = (Aᵀ ⊗ I) vec Δ: ((i,j),(k,l)) ↦ A_lj δ_ik
    // vec(AᵀΔA) = (Aᵀ ⊗ Aᵀ) vec Δ: ((i,j),(k,l)) ↦ A_lj A_ki
    let kron = Mat::from_fn(nn, nn, |row, col| {
        let (i, j) = (row % n, row / n);
        let (k, l) = (col % n, col / n);
        if discrete {
            acl[(l, j)] * acl[(k, i)] - if row == col { 1.0 } else { 0.0 }
        } else {
            let mut v = 0.0;
            if j == l {
                v += acl[(k, i)];
            }
            if i == k {
                v += acl[(l, j)];
            }
            v
        }
    });
    let rhs = Mat::from_fn(nn, 1, |row, _| -w[(row % n, row / n)]);
    let lu = kron.partial_piv_lu();
    // Only exact breakdown is rejected here: a poor correction from a nearly singular
    // system is harmless, because the caller accepts a step only if it lowers the residual.
    let u = lu.U();
    if (0..nn).any(|i| u[(i, i)] == 0.0 || !u[(i, i)].is_finite()) {
        return None;
    }
    let x = lu.solve(&rhs);
    let delta = Mat::from_fn(n, n, |i, j| x[(i + j * n, 0)]);
    is_finite(delta.as_ref()).then(|| symmetrize(&delta))
}

/// Closed-loop eigenvalues and the stability check of SPEC §3.1.
fn closed_loop_check(
    equation: Equation,
    acl: MatRef<'_, f64>,
    margin: f64,
) -> Result<Vec<c64>, ControlError> {
    let poles =
        acl.eigenvalues().map_err(|_| ControlError::EigenvalueFailure { name: "A − BL" })?;
    check_poles(equation, &poles, acl.norm_max(), margin)?;
    Ok(poles)
}

/// Stability check of a list of closed-loop eigenvalues (see
/// [`RiccatiOptions::stability_margin`]).
fn check_poles(
    equation: Equation,
    poles: &[c64],
    acl_norm_max: f64,
    margin: f64,
) -> Result<(), ControlError> {
    let (bound, stable) = match equation {
        Equation::Continuous => {
            let bound = poles.iter().map(|p| p.re).fold(f64::NEG_INFINITY, f64::max);
            (bound, bound < -margin * (1.0 + acl_norm_max))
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

/// Whether a quadratically convergent iteration has finished: the change is below the
/// tolerance, or it is small and has stopped decreasing (the rounding floor is reached).
fn converged(change: f64, previous: f64, tolerance: f64) -> bool {
    change <= tolerance || (change < 1e-8 && change >= previous)
}

/// Solves the continuous-time algebraic Riccati equation (SPEC §3.1)
/// `AᵀS + SA − SBR⁻¹BᵀS + Q = 0` for its stabilising solution.
///
/// `A` is n × n, `B` n × m, `Q` n × n symmetric positive semidefinite, `R` m × m symmetric
/// positive definite.
///
/// # Errors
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
    const EQ: Equation = Equation::Continuous;
    let (n, _) = validate(a, b, q, r)?;
    let rinv_bt = r_inv_bt(b, r)?;
    let g = symmetrize(&(b * &rinv_bt));

    // Hamiltonian H = [[A, −G], [−Q, −Aᵀ]].
    let mut z = Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
        (true, true) => a[(i, j)],
        (true, false) => -g[(i, j - n)],
        (false, true) => -q[(i - n, j)],
        (false, false) => -a[(j - n, i - n)],
    });
    let mut scaling = true;
    let mut previous = f64::INFINITY;
    let mut iterations = 0;
    loop {
        if iterations >= options.max_iterations {
            return Err(ControlError::NoConvergence {
                equation: EQ,
                stage: "matrix sign function",
                iterations,
                change: previous,
            });
        }
        iterations += 1;
        let lu = z.partial_piv_lu();
        let u = lu.U();
        let mut log_det = 0.0;
        for i in 0..2 * n {
            let pivot = u[(i, i)].abs();
            if !pivot.is_finite() || pivot <= 0.0 {
                return Err(singular(EQ, "matrix sign function"));
            }
            log_det += pivot.ln();
        }
        let z_inv = lu.inverse();
        if !is_finite(z_inv.as_ref()) {
            return Err(singular(EQ, "matrix sign function"));
        }
        // Determinant scaling μ = |det Z|^(−1/2n) speeds up the early iterations; it is
        // switched off near convergence, where it would only add rounding.
        let mu = if scaling { (-log_det / (2 * n) as f64).exp() } else { 1.0 };
        let next =
            Mat::from_fn(2 * n, 2 * n, |i, j| f64::midpoint(mu * z[(i, j)], z_inv[(i, j)] / mu));
        let change = relative_change(next.as_ref(), z.as_ref());
        z = next;
        if !change.is_finite() {
            return Err(singular(EQ, "matrix sign function"));
        }
        if change < 1e-2 {
            scaling = false;
        }
        if converged(change, previous, options.convergence_tolerance) {
            break;
        }
        previous = change;
    }
    // sign(H)[I; S] = −[I; S]  ⇒  [W12; W22 + I] S = −[W11 + I; W21].
    let lhs = Mat::from_fn(2 * n, n, |i, j| {
        if i < n { z[(i, j + n)] } else { z[(i, j + n)] + if i - n == j { 1.0 } else { 0.0 } }
    });
    let rhs = Mat::from_fn(2 * n, n, |i, j| {
        if i < n { -(z[(i, j)] + if i == j { 1.0 } else { 0.0 }) } else { -z[(i, j)] }
    });
    let x = lhs.qr().solve_lstsq(&rhs);
    if !is_finite(x.as_ref()) {
        return Err(singular(EQ, "stable subspace"));
    }
    let mut s = symmetrize(&x);
    let (mut res, mut rel) = care_residual_with_g(a, g.as_ref(), q, s.as_ref());

    // Newton–Kleinman in correction form: (A − GS)ᵀΔ + Δ(A − GS) = −Res(S).
    let mut refinement_steps = 0;
    for _ in 0..options.max_refinement_steps {
        if rel <= 4.0 * f64::EPSILON {
            break;
        }
        let acl = a - &g * &s;
        let Some(delta) = solve_lyapunov_kronecker(acl.as_ref(), res.as_ref(), false) else {
            break;
        };
        let candidate = &s + &delta;
        let (cand_res, cand_rel) = care_residual_with_g(a, g.as_ref(), q, candidate.as_ref());
        if cand_rel >= rel || cand_rel.is_nan() {
            break;
        }
        s = candidate;
        res = cand_res;
        rel = cand_rel;
        refinement_steps += 1;
    }
    if rel > options.residual_tolerance || rel.is_nan() {
        return Err(ControlError::NoStabilisingSolution {
            equation: EQ,
            reason: NoSolutionReason::ResidualTooLarge {
                residual: rel,
                tolerance: options.residual_tolerance,
            },
        });
    }
    let gain = &rinv_bt * &s;
    let acl = a - b * &gain;
    let closed_loop_poles = closed_loop_check(EQ, acl.as_ref(), options.stability_margin)?;
    Ok(RiccatiSolution { s, gain, closed_loop_poles, iterations, refinement_steps, residual: rel })
}

/// Solves the discrete-time algebraic Riccati equation (SPEC §3.1)
/// `S = AᵀSA − AᵀSB(R + BᵀSB)⁻¹BᵀSA + Q` for its stabilising solution; the gain is
/// `L = (R + BᵀSB)⁻¹BᵀSA`.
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
    const EQ: Equation = Equation::Discrete;
    let (n, _) = validate(a, b, q, r)?;
    let rinv_bt = r_inv_bt(b, r)?;
    let identity = Mat::<f64>::identity(n, n);

    // Doubling: A_{k+1} = A_k W⁻¹ A_k, G_{k+1} = G_k + A_k W⁻¹ G_k A_kᵀ,
    // H_{k+1} = H_k + A_kᵀ H_k W⁻¹ A_k with W = I + G_k H_k; H_k → S.
    let mut ak = a.to_owned();
    let mut gk = symmetrize(&(b * &rinv_bt));
    let mut hk = q.to_owned();
    let mut previous = f64::INFINITY;
    let mut iterations = 0;
    loop {
        if iterations >= options.max_iterations {
            return Err(ControlError::NoConvergence {
                equation: EQ,
                stage: "structure-preserving doubling",
                iterations,
                change: previous,
            });
        }
        iterations += 1;
        let w = &identity + &gk * &hk;
        let lu = w.partial_piv_lu();
        let v1 = lu.solve(&ak);
        let v2 = lu.solve(&gk);
        let a_next = &ak * &v1;
        let g_next = symmetrize(&(&gk + &ak * &v2 * ak.transpose()));
        let h_next = symmetrize(&(&hk + ak.transpose() * &hk * &v1));
        let change = relative_change(h_next.as_ref(), hk.as_ref());
        if !change.is_finite() || !is_finite(h_next.as_ref()) || !is_finite(a_next.as_ref()) {
            return Err(singular(EQ, "structure-preserving doubling"));
        }
        ak = a_next;
        gk = g_next;
        hk = h_next;
        if converged(change, previous, options.convergence_tolerance) {
            break;
        }
        previous = change;
    }
    let mut s = hk;
    let Some((mut res, mut rel, mut gain)) = dare_residual_parts(a, b, q, r, s.as_ref()) else {
        return Err(singular(EQ, "gain"));
    };

    // Hewer in correction form: A_clᵀΔA_cl − Δ = −Res(S), A_cl = A − BL(S).
    let mut refinement_steps = 0;
    for _ in 0..options.max_refinement_steps {
        if rel <= 4.0 * f64::EPSILON {
            break;
        }
        let acl = a - b * &gain;
        let Some(delta) = solve_lyapunov_kronecker(acl.as_ref(), res.as_ref(), true) else {
            break;
        };
        let candidate = &s + &delta;
        let Some((cand_res, cand_rel, cand_gain)) =
            dare_residual_parts(a, b, q, r, candidate.as_ref())
        else {
            break;
        };
        if cand_rel >= rel || cand_rel.is_nan() {
            break;
        }
        s = candidate;
        res = cand_res;
        rel = cand_rel;
        gain = cand_gain;
        refinement_steps += 1;
    }
    if rel > options.residual_tolerance || rel.is_nan() {
        return Err(ControlError::NoStabilisingSolution {
            equation: EQ,
            reason: NoSolutionReason::ResidualTooLarge {
                residual: rel,
                tolerance: options.residual_tolerance,
            },
        });
    }
    let acl = a - b * &gain;
    let closed_loop_poles = closed_loop_check(EQ, acl.as_ref(), options.stability_margin)?;
    Ok(RiccatiSolution { s, gain, closed_loop_poles, iterations, refinement_steps, residual: rel })
}
