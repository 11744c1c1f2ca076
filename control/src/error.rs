//! The crate's error type.

use core::fmt;

/// Which algebraic Riccati equation a diagnostic refers to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Equation {
    /// The continuous-time equation `AᵀS + SA − SBR⁻¹BᵀS + Q = 0` (SPEC §3.1).
    Continuous,
    /// The discrete-time equation `S = AᵀSA − AᵀSB(R + BᵀSB)⁻¹BᵀSA + Q` (SPEC §3.1).
    Discrete,
}

impl fmt::Display for Equation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Continuous => "continuous-time",
            Self::Discrete => "discrete-time",
        })
    }
}

/// Which linear matrix equation a [`crate::lyapunov`] diagnostic refers to, in the form the
/// solver works on (`X` the unknown; the public functions document their own sign
/// conventions, which differ only in the sign of the right-hand side).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum MatrixEquation {
    /// The continuous Lyapunov equation `AX + XAᵀ + Q = 0`.
    ContinuousLyapunov,
    /// The discrete Lyapunov (Stein) equation `AXAᵀ − X + Q = 0`.
    DiscreteLyapunov,
    /// The Sylvester equation `AX + XB = C`.
    Sylvester,
    /// The discrete Sylvester (Stein) equation `AXB − X + C = 0`.
    Stein,
}

impl fmt::Display for MatrixEquation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::ContinuousLyapunov => "continuous Lyapunov equation AX + XAᵀ + Q = 0",
            Self::DiscreteLyapunov => "discrete Lyapunov equation AXAᵀ − X + Q = 0",
            Self::Sylvester => "Sylvester equation AX + XB = C",
            Self::Stein => "Stein equation AXB − X + C = 0",
        })
    }
}

/// Why a Riccati solver concluded that there is no stabilising solution.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum NoSolutionReason {
    /// An iteration matrix became singular: the Hamiltonian (continuous) or symplectic
    /// (discrete) pencil has an eigenvalue on the imaginary axis (unit circle).
    SingularIteration {
        /// The algorithm stage that met the singular matrix.
        stage: &'static str,
    },
    /// The candidate solution does not satisfy the equation.
    ResidualTooLarge {
        /// Relative residual of the best candidate.
        residual: f64,
        /// The accepted relative residual.
        tolerance: f64,
    },
    /// The candidate solution satisfies the equation but its closed loop is not
    /// asymptotically stable (the pair `(A, B)` is not stabilisable, or a mode is on the
    /// stability boundary).
    UnstableClosedLoop {
        /// Largest real part (continuous) or largest modulus (discrete) of the closed-loop
        /// eigenvalues.
        spectral_bound: f64,
    },
    /// `R + BᵀXB` is not positive definite at the candidate solution of a discrete
    /// equation, so the gain is not defined (the problem is not well posed there).
    IndefiniteGainMatrix,
    /// The sign-function iteration did not settle (relative change still `change` at the
    /// iteration cap) and its best candidate failed the checks: the Hamiltonian
    /// (symplectic pencil) has eigenvalues on or too near the imaginary axis (unit circle).
    NotConverging {
        /// The algorithm stage.
        stage: &'static str,
        /// Relative change of the last iteration.
        change: f64,
    },
}

impl fmt::Display for NoSolutionReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::SingularIteration { stage } => {
                write!(f, "singular matrix in {stage}: eigenvalues on the stability boundary")
            }
            Self::ResidualTooLarge { residual, tolerance } => {
                write!(f, "relative residual {residual:e} exceeds the tolerance {tolerance:e}")
            }
            Self::UnstableClosedLoop { spectral_bound } => write!(
                f,
                "closed loop not asymptotically stable (spectral bound {spectral_bound:e})"
            ),
            Self::NotConverging { stage, change } => write!(
                f,
                "{stage} did not settle (last relative change {change:e}): eigenvalues on \
                 or near the stability boundary"
            ),
            Self::IndefiniteGainMatrix => {
                f.write_str("R + BᵀXB is not positive definite at the candidate solution")
            }
        }
    }
}

/// Errors of the control crate.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ControlError {
    /// A matrix argument has the wrong shape.
    #[error("{name} must be {expected_rows}×{expected_cols}, but it is {rows}×{cols}")]
    DimensionMismatch {
        /// Name of the argument (`"A"`, `"B"`, `"Q"`, `"R"`, ...).
        name: &'static str,
        /// Required number of rows.
        expected_rows: usize,
        /// Required number of columns.
        expected_cols: usize,
        /// Actual number of rows.
        rows: usize,
        /// Actual number of columns.
        cols: usize,
    },
    /// A matrix argument has a NaN or infinite entry.
    #[error("{name} has a non-finite entry at ({row}, {col})")]
    NonFinite {
        /// Name of the argument.
        name: &'static str,
        /// Row of the first offending entry.
        row: usize,
        /// Column of the first offending entry.
        col: usize,
    },
    /// A weight matrix is not symmetric.
    #[error("{name} is not symmetric (largest |m_ij − m_ji| = {asymmetry:e})")]
    NotSymmetric {
        /// Name of the argument.
        name: &'static str,
        /// Largest absolute asymmetry.
        asymmetry: f64,
    },
    /// The state weight is not positive semidefinite.
    #[error("{name} is not positive semidefinite (smallest eigenvalue {min_eigenvalue:e})")]
    NotPositiveSemidefinite {
        /// Name of the argument.
        name: &'static str,
        /// Its smallest eigenvalue.
        min_eigenvalue: f64,
    },
    /// The input weight is not positive definite.
    #[error("{name} is not positive definite (smallest eigenvalue {min_eigenvalue:e})")]
    NotPositiveDefinite {
        /// Name of the argument.
        name: &'static str,
        /// Its smallest eigenvalue.
        min_eigenvalue: f64,
    },
    /// The Riccati equation has no stabilising solution.
    #[error("the {equation} Riccati equation has no stabilising solution: {reason}")]
    NoStabilisingSolution {
        /// Which equation.
        equation: Equation,
        /// What the solver found.
        reason: NoSolutionReason,
    },
    /// An iteration did not converge within its cap.
    #[error(
        "the {equation} Riccati solver ({stage}) did not converge in {iterations} iterations \
         (last relative change {change:e})"
    )]
    NoConvergence {
        /// Which equation.
        equation: Equation,
        /// The algorithm stage.
        stage: &'static str,
        /// Iterations performed.
        iterations: usize,
        /// Relative change of the last iteration.
        change: f64,
    },
    /// An eigenvalue computation failed.
    #[error("the eigenvalue computation of {name} failed")]
    EigenvalueFailure {
        /// Name of the matrix.
        name: &'static str,
    },
    /// A scalar parameter is out of its valid range.
    #[error("invalid parameter {name} = {value}: {reason}")]
    InvalidParameter {
        /// Parameter name.
        name: &'static str,
        /// The rejected value.
        value: f64,
        /// What the valid range is.
        reason: &'static str,
    },
    /// A sample period is negative or not finite.
    #[error("sample period h = {value} is invalid: must be finite and non-negative")]
    InvalidSamplePeriod {
        /// The rejected sample period.
        value: f64,
    },
    /// A signal given to a filter or compensator is not finite; its state was left unchanged.
    #[error("signal `{name}` = {value} is not finite")]
    NonFiniteSignal {
        /// The signal.
        name: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// A Riccati problem is too large for the configured workspace bound; refused before
    /// anything is allocated.
    #[error(
        "a Riccati problem with {states} states and {inputs} inputs needs about \
         {required_bytes} bytes of workspace, more than the limit of {limit_bytes}"
    )]
    ProblemTooLarge {
        /// Number of states n.
        states: usize,
        /// Number of inputs m.
        inputs: usize,
        /// Estimated workspace in bytes.
        required_bytes: usize,
        /// The configured limit (`RiccatiOptions::max_workspace_bytes`).
        limit_bytes: usize,
    },
    /// A Riccati problem with no states (`A` is 0 × 0): there is nothing to solve.
    #[error("the {equation} Riccati problem is empty (A is 0×0, no states): nothing to solve")]
    EmptyProblem {
        /// Which equation.
        equation: Equation,
    },
    /// The reduction of a generalised Riccati problem to a standard one overflowed: the
    /// descriptor `E` (through `E⁻¹`) or the cross term `S` is scaled beyond double
    /// precision's range, although each matrix is finite and `R` is positive definite.
    #[error(
        "the reduction of the {equation} Riccati problem to standard form overflows in {quantity}: \
         {cause}; rescale the data"
    )]
    ReductionOverflow {
        /// Which equation.
        equation: Equation,
        /// The quantity that is no longer finite, e.g. `"E⁻¹A, E⁻¹B"`.
        quantity: &'static str,
        /// What in the data causes it.
        cause: &'static str,
    },
    /// The matrix `I − αhA` of a generalised bilinear discretisation (Tustin, backward
    /// difference) is numerically singular: `αhλ ≈ 1` for an eigenvalue `λ` of `A`.
    #[error(
        "I − αhA is numerically singular (α = {alpha}, h = {h}, reciprocal condition \
         {rcond:e}): αh·λ = 1 for an eigenvalue λ of A"
    )]
    SingularDiscretisation {
        /// The weight `α` of the transform.
        alpha: f64,
        /// The sample period.
        h: f64,
        /// Estimated reciprocal 1-norm condition number of `I − αhA`.
        rcond: f64,
    },
    /// The descriptor matrix `E` of a generalised Riccati problem is numerically singular.
    #[error("the descriptor matrix E is numerically singular (reciprocal condition {rcond:e})")]
    SingularDescriptor {
        /// Estimated reciprocal 1-norm condition number of `E`.
        rcond: f64,
    },
    /// A linear matrix equation is singular or nearly so: two eigenvalues `λ` of `A` and `μ`
    /// of `B` (`Aᵀ` for the Lyapunov equations) have `λ + μ ≈ 0` (continuous) or `λμ ≈ 1`
    /// (discrete), relative to the data's scale, so that the solution is not unique or
    /// does not exist.
    #[error(
        "the {equation} is singular or nearly so: relative eigenvalue gap {gap:e} is at most \
         the tolerance {tolerance:e}"
    )]
    SingularMatrixEquation {
        /// Which equation.
        equation: MatrixEquation,
        /// The relative gap: `min |λᵢ + μⱼ| / (‖A‖_F + ‖B‖_F)` (continuous) or
        /// `min |λᵢμⱼ − 1| / (1 + ‖A‖_F‖B‖_F)` (discrete); 0 when a pivot vanished or the
        /// solution overflowed.
        gap: f64,
        /// The configured tolerance (`LyapunovOptions::singularity_tolerance`).
        tolerance: f64,
    },
    /// The computed solution of a linear matrix equation failed its residual check.
    #[error("the {equation}: relative residual {residual:e} exceeds the tolerance {tolerance:e}")]
    MatrixEquationResidual {
        /// Which equation.
        equation: MatrixEquation,
        /// The relative residual of the computed solution.
        residual: f64,
        /// The accepted relative residual (`LyapunovOptions::residual_tolerance`).
        tolerance: f64,
    },
    /// A linear matrix equation is too large for the configured workspace bound; refused
    /// before anything is allocated.
    #[error(
        "the {equation} with an {rows}×{cols} unknown needs about {required_bytes} bytes of \
         workspace, more than the limit of {limit_bytes}"
    )]
    MatrixEquationTooLarge {
        /// Which equation.
        equation: MatrixEquation,
        /// Rows of the unknown `X` (the order of `A`).
        rows: usize,
        /// Columns of the unknown `X` (the order of `B`).
        cols: usize,
        /// Estimated workspace in bytes.
        required_bytes: usize,
        /// The configured limit (`LyapunovOptions::max_workspace_bytes`).
        limit_bytes: usize,
    },
    /// A Gramian was asked of a system matrix that is not asymptotically stable.
    #[error(
        "{name} is not asymptotically stable, so the Gramian does not exist (spectral bound \
         {spectral_bound:e}: largest real part in continuous time, largest modulus in discrete \
         time)"
    )]
    NotStable {
        /// Name of the matrix.
        name: &'static str,
        /// Which Lyapunov equation the Gramian solves.
        equation: MatrixEquation,
        /// Largest real part (continuous) or largest modulus (discrete) of its eigenvalues.
        spectral_bound: f64,
    },
    /// A controller received a non-finite measurement.
    #[error("measurement component {index} is not finite at t = {t}")]
    NonFiniteMeasurement {
        /// Sample time.
        t: f64,
        /// Index of the offending component.
        index: usize,
    },
    /// A controller produced a non-finite control signal.
    #[error("the control signal is not finite at t = {t}")]
    NonFiniteControl {
        /// Sample time.
        t: f64,
    },
}
