//! The solvers' options and what they return.

use faer::{Mat, c64};

use crate::error::ControlError;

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
    /// Largest accepted relative residual (see [`care_residual`](crate::riccati::care_residual), [`dare_residual`](crate::riccati::dare_residual);
    /// finite, ≥ 0).
    pub residual_tolerance: f64,
    /// Required stability margin (finite, in `[0, 1)`): continuous closed-loop eigenvalues
    /// must have `Re λ < −margin·‖A_cl‖_F`, discrete ones `|λ| < 1 − margin`, where
    /// `A_cl = E⁻¹(A − BL)`. Relative to the closed loop's scale, so that scaling the data
    /// does not change the verdict.
    pub stability_margin: f64,
    /// Refuse problems whose estimated workspace ([`workspace_bytes`](crate::riccati::workspace_bytes)) exceeds this many
    /// bytes, before allocating anything (≥ 1).
    pub max_workspace_bytes: usize,
    /// Whether to estimate the solution's condition number
    /// ([`RiccatiSolution::condition_estimate`]); costs one more Lyapunov / Stein solve
    /// when no refinement step was taken.
    pub estimate_condition: bool,
    /// Whether only a stabilising solution is accepted (the default, and what LQ design
    /// needs). With `false`, a continuous problem whose Hamiltonian has eigenvalues on the
    /// imaginary axis, so that no stabilising solution exists, returns the maximal
    /// (almost stabilising) solution `X₊` instead when there is one: the largest symmetric
    /// solution, its closed-loop poles in the closed left half plane (Lancaster & Rodman
    /// 1995, §9), found by Newton–Kleinman steps with exact line search from a
    /// stabilising start ([`Method::NewtonMaximal`]). What SciPy's
    /// `solve_continuous_are` returns for such data without saying so (CAREX 11).
    pub require_stabilising: bool,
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
            require_stabilising: true,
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
    /// at most [`FIXED_SIZE_MAX_STATES`](crate::riccati::FIXED_SIZE_MAX_STATES) states). Such discrete problems report
    /// [`Method::Doubling`].
    CayleyDoubling,
    /// Laub's (1979) Schur-vector method: the stable invariant subspace of the Hamiltonian
    /// from its real Schur form reordered by swaps of adjacent blocks (Bai & Demmel 1993),
    /// then Newton refinement (continuous; the second opinion where the sign function's
    /// answer has closed-loop poles within `√ε` of the imaginary axis, and returned when
    /// its residual is smaller, as on CAREX 14).
    OrderedSchur,
    /// Newton–Kleinman steps with exact line search (Benner & Byers 1998) from the
    /// stabilising solution of the same problem with `Q = I`, converging to the maximal
    /// solution when the Hamiltonian has eigenvalues on the imaginary axis (only with
    /// [`RiccatiOptions::require_stabilising`] `= false`).
    NewtonMaximal,
}

/// A checked stabilising solution of a Riccati equation, named as python-control's
/// `X, L, G = care(A, B, Q, R, S, E)` (MATLAB: `[X, K, L] = icare(A, B, Q, R, S, E)`,
/// `K` = [`RiccatiSolution::g`]); [`RiccatiSolution::into_tuple`] gives `(X, L, G)`.
#[derive(Debug, Clone)]
pub struct RiccatiSolution {
    /// The stabilising solution `X` (symmetric; python-control's `X`, called `S` in
    /// SPEC §3.1 and by `lqr`).
    pub x: Mat<f64>,
    /// The closed-loop eigenvalues `L`, of `E⁻¹(A − BG)` (python-control's `L`, MATLAB
    /// `icare`'s third output).
    pub l: Vec<c64>,
    /// The gain `G` (m × n), `u = −Gx`: `R⁻¹(BᵀXE + Sᵀ)` (continuous) or
    /// `(R + BᵀXB)⁻¹(BᵀXA + Sᵀ)` (discrete) (python-control's `G`, MATLAB's `K`).
    pub g: Mat<f64>,
    /// Sign-function or doubling iterations performed.
    pub iterations: usize,
    /// Newton–Kleinman / Hewer refinement steps that were accepted.
    pub refinement_steps: usize,
    /// Relative residual of `X` in the original equation (see [`care_residual`](crate::riccati::care_residual),
    /// [`dare_residual`](crate::riccati::dare_residual), [`RiccatiProblem::care_residual`](crate::riccati::RiccatiProblem::care_residual)).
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

impl RiccatiSolution {
    /// `(X, L, G)`: solution, closed-loop eigenvalues, gain (python-control's order).
    #[must_use]
    pub fn into_tuple(self) -> (Mat<f64>, Vec<c64>, Mat<f64>) {
        (self.x, self.l, self.g)
    }
}
