//! O(n³) Lyapunov and Stein solvers for the Newton–Kleinman / Hewer refinement of the
//! Riccati solvers, without Schur forms (faer 0.24 has no public real Schur
//! decomposition) and never through an n² × n² Kronecker system.
//!
//! - [`lyapunov_stable`]: `AᵀX + XA + W = 0` for a Hurwitz `A` by the matrix-sign-function
//!   iteration (Roberts 1971; determinant scaling of Byers 1987): the sign of
//!   `[[Aᵀ, W], [0, −A]]` is `[[−I, 2X], [0, I]]`, so only `A` and `W` are iterated.
//! - [`stein_stable`]: `AᵀXA − X + W = 0` for a Schur-stable `A` by the squared Smith
//!   iteration (Smith 1968): `X = Σₖ (Aᵀ)ᵏ W Aᵏ`, doubling the number of terms per step.
//!
//! Both take several right-hand sides so that the refinement can estimate the Riccati
//! condition number (`W = I`) with the same factorisations. Each step costs a few n × n
//! products or one LU: O(n³) time, O(n²) memory. `None` means the coefficient matrix was
//! not stable (or the iteration broke down); the caller then keeps its unrefined answer.

use faer::linalg::solvers::DenseSolveCore;
use faer::{Mat, MatRef};

/// Symmetric part `(M + Mᵀ)/2`.
pub(crate) fn symmetrize(mat: &Mat<f64>) -> Mat<f64> {
    Mat::from_fn(mat.nrows(), mat.ncols(), |i, j| f64::midpoint(mat[(i, j)], mat[(j, i)]))
}

pub(crate) fn is_finite(mat: MatRef<'_, f64>) -> bool {
    (0..mat.ncols()).all(|j| (0..mat.nrows()).all(|i| mat[(i, j)].is_finite()))
}

/// Relative change `‖new − old‖₁ / ‖new‖₁` (entrywise 1-norm; 0 when both are zero).
pub(crate) fn relative_change(new: MatRef<'_, f64>, old: MatRef<'_, f64>) -> f64 {
    let diff = (new - old).norm_l1();
    if diff == 0.0 { 0.0 } else { diff / new.norm_l1() }
}

/// Whether a quadratically convergent iteration has finished: the change is below the
/// tolerance, or it is small and has stopped decreasing (the rounding floor is reached).
pub(crate) fn converged(change: f64, previous: f64, tolerance: f64) -> bool {
    change <= tolerance || (change < 1e-8 && change >= previous)
}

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

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use faer::mat;

    #[test]
    fn lyapunov_matches_closed_form() {
        // A = diag(−1, −2), W = I: X = diag(1/2, 1/4).
        let a = mat![[-1.0, 0.0], [0.0, -2.0]];
        let w = Mat::<f64>::identity(2, 2);
        let x = lyapunov_stable(a.as_ref(), &[w.as_ref()], 100).unwrap();
        assert!((x[0][(0, 0)] - 0.5).abs() < 1e-14);
        assert!((x[0][(1, 1)] - 0.25).abs() < 1e-14);
        assert!(x[0][(0, 1)].abs() < 1e-14);
        // Unstable A is refused.
        let a = mat![[1.0, 0.0], [0.0, -2.0]];
        assert!(lyapunov_stable(a.as_ref(), &[w.as_ref()], 100).is_none());
    }

    #[test]
    fn stein_matches_closed_form() {
        // a = 0.5, w = 1: x = 1/(1 − a²) = 4/3.
        let a = mat![[0.5]];
        let w = mat![[1.0]];
        let x = stein_stable(a.as_ref(), &[w.as_ref()], 100).unwrap();
        assert!((x[0][(0, 0)] - 4.0 / 3.0).abs() < 1e-14);
        assert!(stein_stable(mat![[1.5]].as_ref(), &[w.as_ref()], 100).is_none());
    }
}
