//! Crate-private solvers for stable coefficient matrices (the Riccati refinement): O(n³),
//! no Schur form, several right-hand sides per factorisation.

use faer::linalg::solvers::DenseSolveCore;
use faer::{Mat, MatRef};

use crate::check::{converged, is_finite, relative_change, symmetrize};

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
