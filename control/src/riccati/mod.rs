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
//! Method (on faer's LU / Cholesky / QR, and nalgebra's real Schur form in step 4):
//!
//! 0. Standard single-input problems with at most [`FIXED_SIZE_MAX_STATES`] states first
//!    go to the fixed-size path on stack matrices (the doubling of module `stack`); the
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
//!    Bartels–Stewart where the sign function does not settle; module `lyapunov`),
//!    accepted only while the residual decreases; continuous steps take the exact line
//!    search of Benner & Byers 1998 (the step length `t ∈ (0, 2]` that minimises the
//!    residual along the Newton direction).
//! 4. Continuous, when the closed loop of that answer has poles within `√ε` of the
//!    imaginary axis (relative to its largest), or when the sign function settled but its
//!    refined candidate misses the residual tolerance: Laub's (1979) Schur-vector method
//!    on the Hamiltonian's real Schur form, reordered by swaps of adjacent blocks (Bai &
//!    Demmel 1993), refined and checked in the same way ([`Method::OrderedSchur`]); the
//!    smaller residual wins. It is backward stable where the sign iterate passes through
//!    a nearly singular matrix and Newton's Lyapunov operator is singular to the same
//!    order (CAREX 14, poles −5·10⁻¹³ ± i). A sign iteration that cycles (eigenvalues on
//!    the axis, CAREX 11) is refused, not handed to it.
//! 5. Only with [`RiccatiOptions::require_stabilising`] `= false`: a CARE without a
//!    stabilising solution (Hamiltonian eigenvalues on the imaginary axis) gets its maximal
//!    solution by Newton steps with line search from a stabilising start
//!    ([`Method::NewtonMaximal`]).
//!
//! Every solution is checked before it is returned: its relative residual on the original
//! (generalised) equation must not exceed [`RiccatiOptions::residual_tolerance`] and its
//! closed loop must be asymptotically stable with the margin
//! [`RiccatiOptions::stability_margin`], relative to the closed loop's own scale.
//! Otherwise the solver returns [`ControlError::NoStabilisingSolution`], never a matrix.
//! The problem's size is checked against [`RiccatiOptions::max_workspace_bytes`] before
//! anything is allocated.

mod fixed;
pub(crate) mod options;
mod problem;
mod reference;
mod schur;

use crate::error::{ControlError, Equation};
use crate::matrix::AsMatRef;
pub use crate::riccati::fixed::FIXED_SIZE_MAX_STATES;
use crate::riccati::fixed::fixed_size;
pub use crate::riccati::options::{Method, RiccatiOptions, RiccatiSolution};
pub use crate::riccati::problem::{
    RiccatiProblem, care_residual, care_residual_with_g, dare_residual, workspace_bytes,
};
use crate::riccati::problem::{check_problem, validate};
use crate::riccati::reference::solve_validated;
pub(crate) use crate::riccati::reference::standard_reference;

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
/// assert!((sol.x[(0, 0)] - 2.0).abs() < 1e-12 && (sol.x[(1, 1)] - 1.0).abs() < 1e-12);
/// assert!(sol.l.iter().all(|p| p.re < 0.0));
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
/// be positive definite, but [`NoSolutionReason::IndefiniteGainMatrix`](crate::NoSolutionReason::IndefiniteGainMatrix) when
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
/// use control::care;
/// use control::faer::mat;
/// // Double integrator, Q = I, R = 1: X = [[√3, 1], [1, √3]] (python-control:
/// // `X, L, G = care(A, B, Q, 1)`).
/// let a = mat![[0.0, 1.0], [0.0, 0.0]];
/// let b = mat![[0.0], [1.0]];
/// let q = mat![[1.0, 0.0], [0.0, 1.0]];
/// let sol = care(&a, &b, &q, 1.0)?;
/// assert!((sol.x[(0, 0)] - 3f64.sqrt()).abs() < 1e-12);
/// assert!((sol.g[(0, 1)] - 3f64.sqrt()).abs() < 1e-12);
/// assert!(sol.residual < 1e-12);
/// # Ok::<(), control::ControlError>(())
/// ```
pub fn care(
    a: impl AsMatRef,
    b: impl AsMatRef,
    q: impl AsMatRef,
    r: impl AsMatRef,
) -> Result<RiccatiSolution, ControlError> {
    care_with(a, b, q, r, &RiccatiOptions::default())
}

/// [`care`] with explicit solver options.
///
/// # Errors
/// As [`care`].
pub fn care_with(
    a: impl AsMatRef,
    b: impl AsMatRef,
    q: impl AsMatRef,
    r: impl AsMatRef,
    options: &RiccatiOptions,
) -> Result<RiccatiSolution, ControlError> {
    let (a, b, q, r) = (a.as_mat_ref(), b.as_mat_ref(), q.as_mat_ref(), r.as_mat_ref());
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
/// gain is `G = (R + BᵀSB)⁻¹BᵀSA` (python-control's `G`, MATLAB's `K`). [`solve_dare`] takes indefinite `Q`, singular `R`, a
/// cross term and a descriptor.
///
/// # Errors
/// As [`care`], with the unit circle in place of the imaginary axis.
///
/// # Example
/// ```
/// use faer::mat;
/// use control::riccati::dare;
/// // Scalar: s = a²s − a²s²/(r + s) + q with a = 2, q = r = 1 gives s = 2 + √5.
/// let one = mat![[1.0]];
/// let a = mat![[2.0]];
/// let sol = dare(&a, &one, &one, 1.0)?;
/// assert!((sol.x[(0, 0)] - (2.0 + 5f64.sqrt())).abs() < 1e-12);
/// # Ok::<(), control::ControlError>(())
/// ```
pub fn dare(
    a: impl AsMatRef,
    b: impl AsMatRef,
    q: impl AsMatRef,
    r: impl AsMatRef,
) -> Result<RiccatiSolution, ControlError> {
    dare_with(a, b, q, r, &RiccatiOptions::default())
}

/// [`dare`] with explicit solver options.
///
/// # Errors
/// As [`dare`].
pub fn dare_with(
    a: impl AsMatRef,
    b: impl AsMatRef,
    q: impl AsMatRef,
    r: impl AsMatRef,
    options: &RiccatiOptions,
) -> Result<RiccatiSolution, ControlError> {
    let (a, b, q, r) = (a.as_mat_ref(), b.as_mat_ref(), q.as_mat_ref(), r.as_mat_ref());
    let problem = RiccatiProblem::new(a, b, q, r);
    let (n, m) = check_problem(Equation::Discrete, &problem, options)?;
    validate(a, b, q, r)?;
    if let Some(solution) = fixed_size(Equation::Discrete, &problem, options) {
        return Ok(solution);
    }
    solve_validated(Equation::Discrete, &problem, n, m, options)
}
