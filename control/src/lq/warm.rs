//! The warm-started per-sample designs: Newton–Kleinman (continuous) / Hewer (discrete)
//! steps from a nearby problem's solution, each a Lyapunov / Stein solve in the
//! `M = N(N+1)/2` symmetric unknowns on the stack, with the cold path's check.

use nalgebra::{RowSVector, SMatrix, SVector};

use crate::error::Equation;
use crate::riccati::options::RiccatiOptions;
use crate::stack::{LqDesignN, Solver, StaticLu, finish_static, quick_valid, symmetric_part};

/// Most Newton–Kleinman / Hewer steps of a warm start before it gives up and falls back
/// to the cold solve.
pub const WARM_MAX_STEPS: usize = 4;

/// A warm start stops once the predicted relative error (Frobenius norm) of its `S` is at
/// most this. The predicted error of iterate `k` is the relative size of the next step's
/// correction, solved from the exact residual `−ΔLᵀ m ΔL` of iterate `k` (`ΔL` the change
/// of the gain, `m = r` or `r + bᵀSb`) with step `k`'s factorised Lyapunov/Stein operator;
/// the steps converge quadratically, so the next iterate's error is negligible beside it.
/// It is computed once a step changes `S` by at most 1e-6 relative.
pub const WARM_TOLERANCE: f64 = 1e-15;

pub(crate) fn warm_attempt<const N: usize, const M: usize>(
    equation: Equation,
    a: &SMatrix<f64, N, N>,
    b: &SVector<f64, N>,
    q: &SMatrix<f64, N, N>,
    r: f64,
    previous: &SMatrix<f64, N, N>,
    options: &RiccatiOptions,
) -> Option<LqDesignN<N>> {
    const { assert!(M == N * (N + 1) / 2, "M must be N(N+1)/2") };
    if N > 0
        && quick_valid(a, b, q, r)
        && previous.iter().all(|x| x.is_finite())
        && let Some((s, steps)) = newton_steps::<N, M>(equation, a, b, q, r, previous)
        && let Some(mut design) = finish_static(equation, a, b, q, r, &s, steps, options)
    {
        design.solver = Solver::WarmStart;
        return Some(design);
    }
    None
}

/// Newton–Kleinman / Hewer steps from `s0` until the predicted error is at most
/// [`WARM_TOLERANCE`]; `None` if that takes more than [`WARM_MAX_STEPS`] or a solve is
/// singular or not finite.
pub(crate) fn newton_steps<const N: usize, const M: usize>(
    equation: Equation,
    a: &SMatrix<f64, N, N>,
    b: &SVector<f64, N>,
    q: &SMatrix<f64, N, N>,
    r: f64,
    s0: &SMatrix<f64, N, N>,
) -> Option<(SMatrix<f64, N, N>, usize)> {
    let mut s = symmetric_part(s0);
    let mut gain = optimal_gain(equation, a, b, r, &s)?;
    for step in 1..=WARM_MAX_STEPS {
        let acl = a - b * gain;
        // Correction form: the step's Lyapunov/Stein equation for Δ = S_{k+1} − S_k has
        // the Riccati residual of S_k on the right, so the solve's relative error (the
        // conditioning of the Lyapunov operator times ε) applies to the small Δ, not to S.
        let feedback = gain.transpose() * gain * r + q;
        let residual = match equation {
            Equation::Continuous => acl.transpose() * s + s * acl + feedback,
            Equation::Discrete => acl.transpose() * s * acl + feedback - s,
        };
        let (lu, pairs) = lyapunov_lu::<N, M>(equation, &acl)?;
        let delta = lyapunov_solve(equation, &lu, &pairs, &symmetric_part(&residual))?;
        s += delta;
        let scale = s.norm();
        if !(delta.norm().is_finite() && scale.is_finite() && scale > 0.0) {
            return None;
        }
        let change = delta.norm() / scale;
        let next_gain = optimal_gain(equation, a, b, r, &s)?;
        // Predicted error of S_{k+1}: the next step's correction. S_{k+1} solves the
        // step's equation for the gain L_k exactly, so its Riccati residual is
        // −(L_{k+1} − L_k)ᵀ m (L_{k+1} − L_k) with m = r (CARE) or r + bᵀS_{k+1}b (DARE),
        // a product of small terms without cancellation; the next correction solves the
        // Lyapunov/Stein equation of A − bL_{k+1}, which differs from this step's by
        // O(‖Δ‖), so this step's factorisation predicts it to first order. Skipped (one
        // more step instead) while the steps are too large for the quadratic model to be
        // trusted or to reach the tolerance.
        if change <= 1e-6 {
            let gain_change = next_gain - gain;
            let m = match equation {
                Equation::Continuous => r,
                Equation::Discrete => r + (b.transpose() * s * b)[(0, 0)],
            };
            let next_residual = -(gain_change.transpose() * gain_change) * m;
            let next = lyapunov_solve(equation, &lu, &pairs, &next_residual)?;
            if next.norm() / scale <= WARM_TOLERANCE {
                return Some((s, step));
            }
        }
        gain = next_gain;
    }
    None
}

/// The optimal gain of `S`: `r⁻¹bᵀS` (CARE) or `(r + bᵀSb)⁻¹bᵀSA` (DARE); `None` when
/// the discrete denominator is not positive and finite.
pub(crate) fn optimal_gain<const N: usize>(
    equation: Equation,
    a: &SMatrix<f64, N, N>,
    b: &SVector<f64, N>,
    r: f64,
    s: &SMatrix<f64, N, N>,
) -> Option<RowSVector<f64, N>> {
    match equation {
        Equation::Continuous => Some((s * b).transpose() / r),
        Equation::Discrete => {
            let m = r + (b.transpose() * s * b)[(0, 0)];
            (m > 0.0 && m.is_finite()).then(|| b.transpose() * s * a / m)
        }
    }
}

pub(crate) fn indicator(condition: bool) -> f64 {
    if condition { 1.0 } else { 0.0 }
}

/// The LU of the operator of `A_clᵀX + XA_cl = −W` (continuous) or `X − A_clᵀXA_cl = W`
/// (discrete) on symmetric `X` in its `M = N(N+1)/2` upper-triangle unknowns (half the
/// unknowns of the Kronecker form, no allocation), with the unknowns' `(i, j)` positions;
/// [`lyapunov_solve`] solves with it, so a step's factorisation serves twice.
pub(crate) fn lyapunov_lu<const N: usize, const M: usize>(
    equation: Equation,
    acl: &SMatrix<f64, N, N>,
) -> Option<(StaticLu<M>, [(usize, usize); M])> {
    let mut pairs = [(0, 0); M];
    let mut p = 0;
    for i in 0..N {
        for j in i..N {
            pairs[p] = (i, j);
            p += 1;
        }
    }
    // Column (k, l) holds the operator applied to the symmetric basis matrix E_kl
    // (ones at (k, l) and (l, k)), read off at the upper-triangle entries (i, j).
    let operator = SMatrix::<f64, M, M>::from_fn(|row, col| {
        let (i, j) = pairs[row];
        let (k, l) = pairs[col];
        let off = indicator(k != l);
        match equation {
            Equation::Continuous => {
                acl[(k, i)] * indicator(l == j)
                    + off * acl[(l, i)] * indicator(k == j)
                    + acl[(l, j)] * indicator(i == k)
                    + off * acl[(k, j)] * indicator(i == l)
            }
            Equation::Discrete => {
                indicator(i == k && j == l)
                    - acl[(k, i)] * acl[(l, j)]
                    - off * acl[(l, i)] * acl[(k, j)]
            }
        }
    });
    Some((StaticLu::new(operator)?, pairs))
}

/// Solves the equation of [`lyapunov_lu`] for symmetric `W`; `None` if not finite.
pub(crate) fn lyapunov_solve<const N: usize, const M: usize>(
    equation: Equation,
    lu: &StaticLu<M>,
    pairs: &[(usize, usize); M],
    w: &SMatrix<f64, N, N>,
) -> Option<SMatrix<f64, N, N>> {
    let sign = match equation {
        Equation::Continuous => -1.0,
        Equation::Discrete => 1.0,
    };
    let rhs = SMatrix::<f64, M, 1>::from_fn(|row, _| sign * w[pairs[row]]);
    let x = lu.solve(&rhs);
    let mut out = SMatrix::<f64, N, N>::zeros();
    for (row, &(i, j)) in pairs.iter().enumerate() {
        out[(i, j)] = x[row];
        out[(j, i)] = x[row];
    }
    out.iter().all(|v| v.is_finite()).then_some(out)
}
