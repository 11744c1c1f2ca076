//! The fixed-size path of small standard single-input problems: the stack-matrix doubling
//! of the crate-private module `stack` with the reference path's checks and diagnostics.

use faer::Mat;
use nalgebra::{SMatrix, SVector};

use crate::error::Equation;
use crate::riccati::options::{Method, RiccatiOptions, RiccatiSolution};
use crate::riccati::problem::{
    RiccatiProblem, check_poles, condition_from_norms, general_residual,
};

/// Largest number of states for which [`care`](crate::riccati::care), [`dare`](crate::riccati::dare), [`solve_care`](crate::riccati::solve_care) and
/// [`solve_dare`](crate::riccati::solve_dare) first try the fixed-size path: standard single-input problems (no `E`,
/// no `S`, `m = 1`, `r > 0`, `Q` exactly symmetric and positive definite) are solved by
/// the structure-preserving doubling on stack matrices of the crate-private module `stack`
/// ([`Method::CayleyDoubling`] / [`Method::Doubling`], no refinement steps). Its
/// answer passes the same checks as the reference path's: the relative residual of the
/// same definition, the closed-loop eigenvalues with the same margin, and the condition
/// estimate of the same formula (with `Ω⁻¹(I)` from a stack Lyapunov / Stein solve).
/// Anything else, or a fixed-size answer that fails a check, goes to the reference path.
pub const FIXED_SIZE_MAX_STATES: usize = 10;

/// The fixed-size path for a validated problem (see [`FIXED_SIZE_MAX_STATES`]); `None`
/// when it does not apply or its answer fails a check.
pub(crate) fn fixed_size(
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

pub(crate) fn fixed<const N: usize>(
    equation: Equation,
    p: &RiccatiProblem<'_>,
    options: &RiccatiOptions,
) -> Option<RiccatiSolution> {
    let a = SMatrix::<f64, N, N>::from_fn(|i, j| p.a[(i, j)]);
    let b = SVector::<f64, N>::from_fn(|i, _| p.b[(i, 0)]);
    let q = SMatrix::<f64, N, N>::from_fn(|i, j| p.q[(i, j)]);
    let r = p.r[(0, 0)];
    let design = crate::stack::fast_design(equation, &a, &b, &q, r, options)?;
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
        crate::stack::closed_loop_gramian(equation, &design.closed_loop, options.max_iterations)
            .and_then(|h| {
                // ‖G‖_F = ‖bbᵀ‖_F / r = ‖b‖² / r.
                let g = b.norm_squared() / r;
                condition_from_norms(equation, q.norm(), a.norm(), g, design.s.norm(), h.norm())
            })
    } else {
        None
    };
    Some(RiccatiSolution {
        x,
        l: closed_loop_poles,
        g: gain,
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
