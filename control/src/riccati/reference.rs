//! The reference path: reduction to a standard problem, the matrix sign function /
//! structure-preserving doubling, Newton–Kleinman / Hewer refinement with exact line
//! search, and the maximal solution of problems without a stabilising one.

use faer::linalg::solvers::{DenseSolveCore, Solve, SolveLstsq};
use faer::{Mat, MatRef, Side};

use crate::check::{converged, is_finite, relative_change, symmetrize};
use crate::error::{ControlError, Equation, NoSolutionReason};
use crate::lyapunov::{LyapunovOptions, lyap_with, lyapunov_stable, stein_stable};
use crate::riccati::options::{Method, RiccatiOptions, RiccatiSolution};
use crate::riccati::problem::{
    RiccatiProblem, care_residual_with_g, check_problem, closed_loop_check, condition_from_norms,
    dare_residual_parts, general_residual, norm_1, singular, symmetric_eigenvalues, validate,
};
use crate::riccati::schur::schur_subspace;

/// The standard problem that a generalised one is reduced to: CARE
/// `ĀᵀY + YĀ − YGY + Q̄ = 0`, DARE `Y = ĀᵀYĀ − ĀᵀYB̂(R₀ + B̂ᵀYB̂)⁻¹B̂ᵀYĀ + Q̄`, with
/// `EᵀXE = X̃ = Y + αI`.
pub(crate) struct Reduced {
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
pub(crate) fn reduce(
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
            let (a_hat, b_hat) = (&e_inv * p.a, &e_inv * p.b);
            if !(is_finite(a_hat.as_ref()) && is_finite(b_hat.as_ref())) {
                return Err(ControlError::ReductionOverflow {
                    equation,
                    quantity: "E⁻¹A, E⁻¹B",
                    cause: "the descriptor E is too small in scale (E⁻¹ overflows)",
                });
            }
            (a_hat, b_hat, Some(e_inv))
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
    // Finite data and a positive definite R, yet an overflow: the scale of E⁻¹ or of S.
    let overflow = |quantity, cause| ControlError::ReductionOverflow { equation, quantity, cause };
    if !is_finite(g.as_ref()) {
        return Err(overflow(
            "G = B̂R⁻¹B̂ᵀ",
            "E⁻¹B is too large for R (the descriptor E is badly scaled)",
        ));
    }
    if !is_finite(a_bar.as_ref()) {
        return Err(overflow("Ā = Â − B̂R⁻¹Sᵀ", "the cross term S is too large"));
    }
    if !is_finite(q_bar.as_ref()) {
        return Err(overflow("Q̄ = Q − SR⁻¹Sᵀ", "the cross term S is too large"));
    }
    Ok(Reduced { e_inv, a_hat, b_hat, a_bar, g, q_bar, r0, shift })
}

/// Runs the scaled sign iteration on `z` (2n × 2n) and returns `X` from the stable
/// invariant subspace `[I; X]`: `sign(Z)[I; X] = −[I; X]`, i.e.
/// `[W₁₂; W₂₂ + I] X = −[W₁₁ + I; W₂₁]`, solved by least squares. An iteration that hits
/// its cap still yields a candidate: eigenvalues close to the boundary converge slowly,
/// and the Newton refinement and the checks decide.
#[allow(clippy::cast_precision_loss)]
pub(crate) fn sign_subspace(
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
pub(crate) struct SignResult {
    x: Mat<f64>,
    iterations: usize,
    unsettled: Option<ControlError>,
}

/// Structure-preserving doubling (Chu, Fan & Lin 2005) for
/// `Y = ĀᵀYĀ − ĀᵀY(I + GY)⁻¹GYĀ + Q̄`: `A_{k+1} = A_k W⁻¹ A_k`,
/// `G_{k+1} = G_k + A_k W⁻¹ G_k A_kᵀ`, `H_{k+1} = H_k + A_kᵀ H_k W⁻¹ A_k`,
/// `W = I + G_k H_k`; `H_k → Y`.
pub(crate) fn doubling(
    red: &Reduced,
    n: usize,
    options: &RiccatiOptions,
) -> Result<SignResult, ControlError> {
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
pub(crate) fn cayley_sign(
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
pub(crate) fn refine(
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
    let bartels_stewart =
        LyapunovOptions { singularity_tolerance: 0.0, ..LyapunovOptions::default() };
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
        // Near the imaginary axis the sign-function Lyapunov solver may not settle; the
        // Schur-based Bartels–Stewart solve does not need a margin (CAREX 14).
        let Some(mut sol) = solve(acl.as_ref(), &rhs).or_else(|| {
            (equation == Equation::Continuous)
                .then(|| {
                    rhs.iter()
                        .map(|w| lyap_with(acl.transpose(), *w, &bartels_stewart).ok().map(|s| s.x))
                        .collect::<Option<Vec<_>>>()
                })
                .flatten()
        }) else {
            break;
        };
        if sol.len() > 1 {
            h = sol.pop();
        }
        // Continuous: exact line search along the Newton direction (Benner & Byers 1998),
        // which keeps the quadratic rate near a well-separated solution (t → 1) and takes
        // t ≈ 2 where Newton converges only linearly, near closed-loop poles close to the
        // imaginary axis (CAREX 14). Discrete: the plain Hewer step.
        let t = match equation {
            Equation::Continuous => {
                exact_line_search(res.as_ref(), sol[0].as_ref(), red.g.as_ref())
            }
            Equation::Discrete => 1.0,
        };
        let candidate = symmetrize(&(&y + faer::Scale(t) * &sol[0]));
        let Some((cand_res, cand_rel, cand_acl)) = residual(candidate.as_ref()) else {
            break;
        };
        if cand_rel >= rel || cand_rel.is_nan() {
            break;
        }
        // Near the rounding floor a step that gains less than 4× is the last worth taking,
        // unless the line search took a long step: then Newton is in its linear regime
        // (poles near the axis) and the next steps still gain.
        let stagnating = cand_rel > 0.25 * rel && cand_rel < 1e-12 && t < 1.5;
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

/// Frobenius inner product `⟨A, B⟩ = Σ aᵢⱼbᵢⱼ`.
pub(crate) fn frobenius_dot(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> f64 {
    let mut sum = 0.0;
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            sum += a[(i, j)] * b[(i, j)];
        }
    }
    sum
}

/// The step `t ∈ (0, 2]` along the Newton direction `Δ` that minimises the Frobenius norm
/// of the CARE residual (Benner & Byers 1998). With `A_clᵀΔ + ΔA_cl = −Res(X)`, the
/// residual along the line is exactly `Res(X + tΔ) = (1 − t)Res(X) − t²V`, `V = ΔGΔ`, so
/// `f(t) = ‖Res(X + tΔ)‖² = α(1 − t)² − 2β(1 − t)t² + γt⁴` with `α = ‖Res‖²`,
/// `β = ⟨Res, V⟩`, `γ = ‖V‖²`; its minimum on `[0, 2]` is at a root of the cubic
/// `f′(t) = 4γt³ + 6βt² + (2α − 4β)t − 2α` or at `t = 2`. `f′(0) = −2α < 0`, so the
/// roots are bracketed on the monotone pieces between the zeros of `f″` and found by
/// bisection. Returns 1 (the Newton step) if the data are not finite.
pub(crate) fn exact_line_search(
    res: MatRef<'_, f64>,
    delta: MatRef<'_, f64>,
    g: MatRef<'_, f64>,
) -> f64 {
    let v = delta * g * delta;
    let alpha = frobenius_dot(res, res);
    let beta = frobenius_dot(res, v.as_ref());
    let gamma = frobenius_dot(v.as_ref(), v.as_ref());
    if !(alpha.is_finite() && beta.is_finite() && gamma.is_finite()) || alpha == 0.0 {
        return 1.0;
    }
    let f = |t: f64| alpha * (1.0 - t).powi(2) - 2.0 * beta * (1.0 - t) * t * t + gamma * t.powi(4);
    let df =
        |t: f64| ((4.0 * gamma * t + 6.0 * beta) * t + 2.0 * alpha - 4.0 * beta) * t - 2.0 * alpha;
    // Zeros of f″(t) = 12γt² + 12βt + 2α − 4β split [0, 2] into pieces where f′ is monotone.
    let mut knots = vec![0.0, 2.0];
    let (qa, qb, qc) = (12.0 * gamma, 12.0 * beta, 2.0 * alpha - 4.0 * beta);
    if qa > 0.0 {
        let disc = qb * qb - 4.0 * qa * qc;
        if disc >= 0.0 {
            let root = disc.sqrt();
            knots.extend([(-qb - root) / (2.0 * qa), (-qb + root) / (2.0 * qa)]);
        }
    } else if qb != 0.0 {
        knots.push(-qc / qb);
    }
    knots.retain(|t| (0.0..=2.0).contains(t));
    knots.sort_by(f64::total_cmp);
    let mut best = (f(2.0), 2.0);
    if f(1.0) < best.0 {
        best = (f(1.0), 1.0);
    }
    for w in knots.windows(2) {
        let (mut lo, mut hi) = (w[0], w[1]);
        if !(df(lo) < 0.0 && df(hi) > 0.0) {
            continue;
        }
        for _ in 0..60 {
            let mid = f64::midpoint(lo, hi);
            if df(mid) < 0.0 { lo = mid } else { hi = mid }
        }
        let t = f64::midpoint(lo, hi);
        if t > 0.0 && f(t) < best.0 {
            best = (f(t), t);
        }
    }
    best.1
}

/// First-order relative condition estimate from `H = Ω⁻¹(I)` (see
/// [`RiccatiSolution::condition_estimate`]).
pub(crate) fn condition_estimate(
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

/// The solver proper, on validated data.
pub(crate) fn solve_validated(
    equation: Equation,
    p: &RiccatiProblem<'_>,
    n: usize,
    m: usize,
    options: &RiccatiOptions,
) -> Result<RiccatiSolution, ControlError> {
    let red = reduce(equation, p, n, m)?;
    let (candidate, method) = match equation {
        Equation::Continuous => {
            match sign_subspace(hamiltonian(&red, n), n, options, equation, "matrix sign function")
            {
                Ok(c) => (c, Method::SignFunction),
                Err(e) if !options.require_stabilising => {
                    return maximal_solution(p, &red, n, options).map_err(|_| e);
                }
                Err(e) => return Err(e),
            }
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
    // The ordered Schur form, refined and checked like every candidate.
    let schur = || {
        schur_subspace(&hamiltonian(&red, n), n)
            .and_then(|x| finish(equation, p, &red, x, 0, Method::OrderedSchur, n, options))
    };
    let continuous = equation == Equation::Continuous;
    let settled = candidate.unsettled.is_none();
    match attempt(candidate, method) {
        // Doubling can converge to a poor answer on indefinite data; the Cayley sign
        // function is the second opinion before giving up.
        Err(e) if method == Method::Doubling => match cayley_sign(&red, n, options) {
            Ok(c) => attempt(c, Method::CayleySignFunction).map_err(|_| e),
            Err(_) => Err(e),
        },
        // The sign function settled, so the Hamiltonian's eigenvalues are off the axis
        // (where it cycles, as on CAREX 11, the problem stays refused), but its refined
        // candidate misses the residual tolerance: poles so near the axis that the iterate
        // passed through a nearly singular matrix (CAREX 14 with ε = 3·10⁻⁷). The ordered
        // Schur form is backward stable there.
        Err(
            e @ ControlError::NoStabilisingSolution {
                reason: NoSolutionReason::ResidualTooLarge { .. },
                ..
            },
        ) if continuous && settled => schur().or_else(|schur_error| {
            // A Schur answer that passed the residual check but not the stability margin
            // is the sharper verdict (poles on the axis to within the margin).
            let e = match schur_error {
                ControlError::NoStabilisingSolution {
                    reason: NoSolutionReason::UnstableClosedLoop { .. },
                    ..
                } => schur_error,
                _ => e,
            };
            if options.require_stabilising {
                Err(e)
            } else {
                maximal_solution(p, &red, n, options).map_err(|_| e)
            }
        }),
        Err(e) if continuous && !options.require_stabilising => {
            maximal_solution(p, &red, n, options).map_err(|_| e)
        }
        // Closed-loop poles within √ε of the axis (relative to the largest): Newton's
        // Lyapunov operator is singular to that order, so the residual may have stalled
        // above the rounding level (CAREX 14: 4.8e-13 against SciPy's 1.5e-14). The
        // smaller residual wins.
        Ok(sol) if continuous && near_axis(&sol) => match schur() {
            Ok(better) if better.residual < sol.residual => Ok(better),
            _ => Ok(sol),
        },
        other => other,
    }
}

/// The Hamiltonian `[[Ā, −G], [−Q̄, −Āᵀ]]` of the standard continuous problem.
fn hamiltonian(red: &Reduced, n: usize) -> Mat<f64> {
    let (a, g, q) = (&red.a_bar, &red.g, &red.q_bar);
    Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
        (true, true) => a[(i, j)],
        (true, false) => -g[(i, j - n)],
        (false, true) => -q[(i - n, j)],
        (false, false) => -a[(j - n, i - n)],
    })
}

/// Whether the closed loop has a pole within `√ε·max|λ|` of the imaginary axis.
fn near_axis(sol: &RiccatiSolution) -> bool {
    let scale = sol.l.iter().map(|p| p.norm()).fold(0.0_f64, f64::max);
    let bound = sol.l.iter().map(|p| p.re).fold(f64::NEG_INFINITY, f64::max);
    bound >= -f64::EPSILON.sqrt() * scale
}

/// The maximal solution of a continuous problem without a stabilising one (see
/// [`RiccatiOptions::require_stabilising`]): Newton–Kleinman steps with exact line search
/// from the stabilising solution `Y₀` of the same problem with `Q̄ = I`. From any
/// stabilising start the Newton iterates decrease monotonically to the maximal solution
/// `Y₊` (Lancaster & Rodman 1995, Thm 9.2.1), linearly where the Hamiltonian has
/// eigenvalues on the imaginary axis (Guo & Lancaster 1998); the line search takes
/// `t ≈ 2` there. Each step's Lyapunov equation is solved by Bartels–Stewart, which does
/// not need the closed loop's margin. The answer passes the residual check of every
/// solution; its closed-loop poles must lie in the closed left half plane up to
/// `√ε·‖A_cl‖_F` (they approach the axis as the iterates converge).
#[allow(clippy::cast_precision_loss)]
pub(crate) fn maximal_solution(
    p: &RiccatiProblem<'_>,
    red: &Reduced,
    n: usize,
    options: &RiccatiOptions,
) -> Result<RiccatiSolution, ControlError> {
    const EQ: Equation = Equation::Continuous;
    let identity = Mat::<f64>::identity(n, n);
    let strict = RiccatiOptions { require_stabilising: true, ..*options };
    let start = standard_reference(
        EQ,
        red.a_bar.as_ref(),
        red.b_hat.as_ref(),
        identity.as_ref(),
        red.r0.as_ref(),
        &strict,
    )?;
    let lyapunov_options =
        LyapunovOptions { singularity_tolerance: 0.0, ..LyapunovOptions::default() };
    let mut y = start.x;
    let (a, g, q) = (red.a_bar.as_ref(), red.g.as_ref(), red.q_bar.as_ref());
    let (mut res, mut rel) = care_residual_with_g(a, g, q, y.as_ref());
    let target = 4.0 * f64::EPSILON * (n as f64).sqrt();
    let mut steps = 0;
    while steps < options.max_iterations && rel > target {
        let acl = a - g * &y;
        let Ok(delta) = lyap_with(acl.transpose(), res.as_ref(), &lyapunov_options) else {
            break;
        };
        let t = exact_line_search(res.as_ref(), delta.x.as_ref(), g);
        let candidate = symmetrize(&(&y + faer::Scale(t) * &delta.x));
        let (cand_res, cand_rel) = care_residual_with_g(a, g, q, candidate.as_ref());
        if cand_rel >= rel || cand_rel.is_nan() {
            break;
        }
        y = candidate;
        res = cand_res;
        rel = cand_rel;
        steps += 1;
    }
    let x = match &red.e_inv {
        None => y,
        Some(e_inv) => symmetrize(&(e_inv.transpose() * &y * e_inv)),
    };
    if !is_finite(x.as_ref()) {
        return Err(singular(EQ, "Newton iteration"));
    }
    let (residual, gain) = general_residual(EQ, p, x.as_ref())?;
    if residual > options.residual_tolerance || residual.is_nan() {
        return Err(ControlError::NoStabilisingSolution {
            equation: EQ,
            reason: NoSolutionReason::ResidualTooLarge {
                residual,
                tolerance: options.residual_tolerance,
            },
        });
    }
    let acl = &red.a_hat - &red.b_hat * &gain;
    let closed_loop_poles =
        acl.eigenvalues().map_err(|_| ControlError::EigenvalueFailure { name: "A − BL" })?;
    let bound = closed_loop_poles.iter().map(|p| p.re).fold(f64::NEG_INFINITY, f64::max);
    if bound > f64::EPSILON.sqrt() * acl.norm_l2() {
        return Err(ControlError::NoStabilisingSolution {
            equation: EQ,
            reason: NoSolutionReason::UnstableClosedLoop { spectral_bound: bound },
        });
    }
    Ok(RiccatiSolution {
        x,
        l: closed_loop_poles,
        g: gain,
        iterations: steps,
        refinement_steps: 0,
        residual,
        condition_estimate: None,
        method: Method::NewtonMaximal,
    })
}

#[allow(clippy::too_many_arguments)]
pub(crate) fn finish(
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
        x,
        l: closed_loop_poles,
        g: gain,
        iterations,
        refinement_steps,
        residual: rel,
        condition_estimate,
        method,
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

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn line_residual(res: &Mat<f64>, delta: &Mat<f64>, g: &Mat<f64>, t: f64) -> f64 {
        let v = delta * g * delta;
        (faer::Scale(1.0 - t) * res - faer::Scale(t * t) * &v).norm_l2().powi(2)
    }

    #[test]
    fn line_search_known_answers() {
        let res = Mat::from_fn(2, 2, |i, j| if i == j { 1.0 } else { 0.5 });
        let delta = Mat::from_fn(2, 2, |i, j| if i == j { 0.3 } else { 0.1 });
        // G = 0: the residual is exactly (1 − t)Res, minimised by the Newton step t = 1.
        let t = exact_line_search(res.as_ref(), delta.as_ref(), Mat::zeros(2, 2).as_ref());
        assert!((t - 1.0).abs() < 1e-12, "{t}");
        // Scalar Res = 1, V = ΔGΔ = −1/4: f = ((1 − t) + t²/4)² = (1 − t/2)⁴, zero at t = 2.
        let one = Mat::from_fn(1, 1, |_, _| 1.0);
        let half = Mat::from_fn(1, 1, |_, _| 0.5);
        let g = Mat::from_fn(1, 1, |_, _| -1.0);
        let t = exact_line_search(one.as_ref(), half.as_ref(), g.as_ref());
        assert!((t - 2.0).abs() < 1e-12, "{t}");
    }

    proptest! {
        /// The step is no worse than the Newton step nor than any point of a fine grid on
        /// (0, 2] (up to rounding of the quartic).
        #[test]
        fn line_search_minimises_on_the_interval(
            r in prop::collection::vec(-1.0..1.0f64, 9),
            d in prop::collection::vec(-1.0..1.0f64, 9),
            gs in prop::collection::vec(-1.0..1.0f64, 9),
        ) {
            let sym = |v: &[f64]| Mat::from_fn(3, 3, |i, j| v[3 * i.min(j) + i.max(j)]);
            let (res, delta, g) = (sym(&r), sym(&d), sym(&gs));
            let t = exact_line_search(res.as_ref(), delta.as_ref(), g.as_ref());
            prop_assert!(t > 0.0 && t <= 2.0);
            let best = line_residual(&res, &delta, &g, t);
            let scale = line_residual(&res, &delta, &g, 0.0).max(1e-300);
            for k in 1..=400 {
                let s = f64::from(k) / 200.0;
                prop_assert!(best <= line_residual(&res, &delta, &g, s) + 1e-12 * scale);
            }
        }
    }
}
