//! Laub's (1979) Schur-vector method for the continuous-time equation: the real Schur form
//! of the Hamiltonian, reordered so that its stable eigenvalues come first (the direct
//! swapping of adjacent diagonal blocks of Bai & Demmel 1993, LAPACK's `dlaexc`), whose
//! leading Schur vectors `[U₁₁; U₂₁]` span the stable invariant subspace and give
//! `X = U₂₁U₁₁⁻¹`.
//!
//! Every step is an orthogonal similarity, so the subspace is backward stable whatever the
//! distance of the eigenvalues from the imaginary axis: where the closed loop has poles
//! within `√ε` of the axis (CAREX 14: −5·10⁻¹³ ± i), the matrix-sign iteration passes
//! through a nearly singular iterate and the Newton steps' Lyapunov operator is singular to
//! the same order, so neither can bring the residual to the rounding level; this method
//! can. It costs a real Schur form of order 2n (nalgebra's Francis iteration, about
//! 25·(2n)³ flops) and is therefore the second opinion, not the first.

use faer::Mat;
use faer::linalg::solvers::Solve;
use nalgebra::DMatrix;

use crate::check::{is_finite, symmetrize};
use crate::error::{ControlError, Equation, NoSolutionReason};
use crate::lyapunov::schur::{real_schur, small_solve};

/// The stage named in this module's errors.
const STAGE: &str = "ordered Schur form";

fn refused(reason: NoSolutionReason) -> ControlError {
    ControlError::NoStabilisingSolution { equation: Equation::Continuous, reason }
}

/// `X` from the stable invariant subspace of the Hamiltonian `h` (2n × 2n) by the ordered
/// real Schur form. Not symmetric-checked or refined: the caller's checks decide.
///
/// # Errors
/// [`ControlError::EigenvalueFailure`] if the Schur form fails;
/// [`ControlError::NoStabilisingSolution`] if the computed Hamiltonian does not have
/// exactly n eigenvalues with negative real part (eigenvalues on the imaginary axis), if
/// a swap of two blocks is refused (their eigenvalues too close to be reordered stably),
/// or if `U₁₁` is singular.
pub(crate) fn schur_subspace(h: &Mat<f64>, n: usize) -> Result<Mat<f64>, ControlError> {
    let dim = 2 * n;
    let m = DMatrix::from_fn(dim, dim, |i, j| h[(i, j)]);
    let schur = real_schur(&m, "Hamiltonian")?;
    let (mut t, mut u) = (schur.t, schur.u);
    // (size, stable) of each diagonal block, top to bottom; a 2 × 2 block holds a complex
    // pair, so both of its eigenvalues have the same real part.
    let mut blocks: Vec<(usize, bool)> = schur
        .blocks
        .iter()
        .map(|&(start, size)| (size, schur.eigenvalues[start].re < 0.0))
        .collect();
    let stable: usize = blocks.iter().filter(|b| b.1).map(|b| b.0).sum();
    if stable != n {
        // The eigenvalues of a Hamiltonian come in pairs λ, −λ̄: an unequal split means
        // computed eigenvalues on the axis.
        return Err(refused(NoSolutionReason::SingularIteration { stage: STAGE }));
    }
    reorder(&mut t, &mut u, &mut blocks)?;
    // X = U₂₁U₁₁⁻¹, i.e. U₁₁ᵀXᵀ = U₂₁ᵀ.
    let u11t = Mat::from_fn(n, n, |i, j| u[(j, i)]);
    let u21t = Mat::from_fn(n, n, |i, j| u[(n + j, i)]);
    let lu = u11t.partial_piv_lu();
    let pivots = lu.U();
    if (0..n).any(|i| pivots[(i, i)] == 0.0 || !pivots[(i, i)].is_finite()) {
        return Err(refused(NoSolutionReason::SingularIteration { stage: STAGE }));
    }
    let xt = lu.solve(&u21t);
    if !is_finite(xt.as_ref()) {
        return Err(refused(NoSolutionReason::SingularIteration { stage: STAGE }));
    }
    Ok(symmetrize(&xt.transpose().to_owned()))
}

/// Reorders the real Schur form `(T, U)` with diagonal blocks `(size, selected)` so that
/// the selected blocks come first, each bubbled up by adjacent swaps to just below those
/// already placed (LAPACK's `dtrsen`); `blocks` is updated to the new order.
fn reorder(
    t: &mut DMatrix<f64>,
    u: &mut DMatrix<f64>,
    blocks: &mut [(usize, bool)],
) -> Result<(), ControlError> {
    let mut placed = 0;
    for k in 0..blocks.len() {
        if !blocks[k].1 {
            continue;
        }
        let mut i = k;
        while i > placed {
            let start: usize = blocks[..i - 1].iter().map(|b| b.0).sum();
            swap_blocks(t, u, start, blocks[i - 1].0, blocks[i].0)?;
            blocks.swap(i - 1, i);
            i -= 1;
        }
        placed += 1;
    }
    Ok(())
}

/// Swaps the adjacent diagonal blocks `T₁₁` (p × p, at `start`) and `T₂₂` (q × q) of the
/// quasi-triangular `T` by an orthogonal similarity, accumulated into `U` (Bai & Demmel
/// 1993): `X` solves `T₁₁X − XT₂₂ = T₁₂`, so the columns of `[−X; I]` span the invariant
/// subspace of `T₂₂`'s eigenvalues, and its QR factor `Q` gives
/// `QᵀDQ = [[T̃₂₂, ·], [0, T̃₁₁]]` for `D` the (p + q) × (p + q) window. The swap is refused
/// (LAPACK's test) when the new lower-left block exceeds `10ε·max|D|`.
fn swap_blocks(
    t: &mut DMatrix<f64>,
    u: &mut DMatrix<f64>,
    start: usize,
    p: usize,
    q: usize,
) -> Result<(), ControlError> {
    let size = p + q;
    let dim = t.nrows();
    let reject = || refused(NoSolutionReason::SingularIteration { stage: STAGE });
    // (I_q ⊗ T₁₁ − T₂₂ᵀ ⊗ I_p) vec X = vec T₁₂, vec by columns: X[r, c] at r + p·c.
    let mut kron = [[0.0; 4]; 4];
    let mut rhs = [0.0; 4];
    for c in 0..q {
        for r in 0..p {
            let row = r + p * c;
            rhs[row] = t[(start + r, start + p + c)];
            for c2 in 0..q {
                for r2 in 0..p {
                    let col = r2 + p * c2;
                    let mut v = 0.0;
                    if c == c2 {
                        v += t[(start + r, start + r2)];
                    }
                    if r == r2 {
                        v -= t[(start + p + c2, start + p + c)];
                    }
                    kron[row][col] = v;
                }
            }
        }
    }
    let x = small_solve(kron, rhs, p * q).ok_or_else(reject)?;
    // [−X; I_q], size × q, and its full orthogonal factor by Householder reflections.
    let mut basis = [[0.0; 4]; 4];
    for c in 0..q {
        for r in 0..p {
            basis[r][c] = -x[r + p * c];
        }
        basis[p + c][c] = 1.0;
    }
    let qmat = householder_q(basis, size, q);
    let window = DMatrix::from_fn(size, size, |i, j| t[(start + i, start + j)]);
    let scale = window.iter().fold(0.0_f64, |acc, v| acc.max(v.abs()));
    let swapped = qmat.transpose() * &window * &qmat;
    let lower = (q..size)
        .flat_map(|i| (0..q).map(move |j| (i, j)))
        .fold(0.0_f64, |acc, (i, j)| acc.max(swapped[(i, j)].abs()));
    if !swapped.iter().all(|v| v.is_finite()) || lower > 10.0 * f64::EPSILON * scale {
        return Err(reject());
    }
    // Rows start..start+size of T (columns from start on), then its columns (rows up to
    // start+size), then U's columns.
    let rows = t.view((start, start), (size, dim - start)).clone_owned();
    t.view_mut((start, start), (size, dim - start)).copy_from(&(qmat.transpose() * rows));
    let cols = t.view((0, start), (start + size, size)).clone_owned();
    t.view_mut((0, start), (start + size, size)).copy_from(&(cols * &qmat));
    let ucols = u.view((0, start), (dim, size)).clone_owned();
    u.view_mut((0, start), (dim, size)).copy_from(&(ucols * &qmat));
    for i in q..size {
        for j in 0..q {
            t[(start + i, start + j)] = 0.0;
        }
    }
    Ok(())
}

/// The full orthogonal factor `Q` (`rows × rows`, `rows ≤ 4`) of the QR factorisation of
/// the `rows × cols` matrix `a`: `Qᵀa` is upper triangular, so the first `cols` columns of
/// `Q` span the range of `a`.
#[allow(clippy::needless_range_loop)]
fn householder_q(mut a: [[f64; 4]; 4], rows: usize, cols: usize) -> DMatrix<f64> {
    let mut q = DMatrix::<f64>::identity(rows, rows);
    for c in 0..cols {
        let norm = (c..rows).map(|i| a[i][c] * a[i][c]).sum::<f64>().sqrt();
        if norm == 0.0 {
            continue;
        }
        let alpha = if a[c][c] > 0.0 { -norm } else { norm };
        let mut v = [0.0; 4];
        for i in c..rows {
            v[i] = a[i][c];
        }
        v[c] -= alpha;
        let vnorm2: f64 = (c..rows).map(|i| v[i] * v[i]).sum();
        if vnorm2 == 0.0 {
            continue;
        }
        // a ← (I − 2vvᵀ/vᵀv) a on the remaining columns; Q ← Q (I − 2vvᵀ/vᵀv).
        for j in c..cols {
            let dot: f64 = (c..rows).map(|i| v[i] * a[i][j]).sum();
            let f = 2.0 * dot / vnorm2;
            for i in c..rows {
                a[i][j] -= f * v[i];
            }
        }
        for r in 0..rows {
            let dot: f64 = (c..rows).map(|i| q[(r, i)] * v[i]).sum();
            let f = 2.0 * dot / vnorm2;
            for i in c..rows {
                q[(r, i)] -= f * v[i];
            }
        }
    }
    q
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::lyapunov::schur::real_schur;
    use proptest::prelude::*;

    /// `max|UTUᵀ − M|`, `max|UᵀU − I|` and the largest entry below the block structure.
    fn schur_errors(
        m: &DMatrix<f64>,
        t: &DMatrix<f64>,
        u: &DMatrix<f64>,
        sizes: &[usize],
    ) -> [f64; 3] {
        let n = m.nrows();
        let back = (u * t * u.transpose() - m).abs().max();
        let orth = (u.transpose() * u - DMatrix::identity(n, n)).abs().max();
        let mut below = 0.0_f64;
        let mut start = 0;
        for &s in sizes {
            for i in start + s..n {
                for j in start..start + s {
                    below = below.max(t[(i, j)].abs());
                }
            }
            start += s;
        }
        [back, orth, below]
    }

    #[test]
    fn swaps_keep_the_similarity_and_exchange_the_eigenvalues() {
        // Blocks 1×1 (2), 2×2 (−1 ± 3i), 1×1 (−4) with coupling above the diagonal.
        let m = DMatrix::from_row_slice(
            4,
            4,
            &[2.0, 1.0, 0.5, -0.3, 0.0, -1.0, 3.0, 0.7, 0.0, -3.0, -1.0, 0.2, 0.0, 0.0, 0.0, -4.0],
        );
        let mut t = m.clone();
        let mut u = DMatrix::identity(4, 4);
        // 1×1 ↔ 2×2, then the 1×1 (2) ↔ 1×1 (−4), then 2×2 ↔ 1×1 back at the top.
        swap_blocks(&mut t, &mut u, 0, 1, 2).unwrap();
        let e = schur_errors(&m, &t, &u, &[2, 1, 1]);
        assert!(e.iter().all(|&x| x < 1e-14), "{e:?}");
        assert!((t[(2, 2)] - 2.0).abs() < 1e-14);
        swap_blocks(&mut t, &mut u, 2, 1, 1).unwrap();
        assert!((t[(2, 2)] + 4.0).abs() < 1e-14 && (t[(3, 3)] - 2.0).abs() < 1e-14);
        swap_blocks(&mut t, &mut u, 0, 2, 1).unwrap();
        let e = schur_errors(&m, &t, &u, &[1, 2, 1]);
        assert!(e.iter().all(|&x| x < 1e-14), "{e:?}");
        assert!((t[(0, 0)] + 4.0).abs() < 1e-14);
        // The 2×2 block kept −1 ± 3i: trace −2, determinant 10.
        let (tr, det) = (t[(1, 1)] + t[(2, 2)], t[(1, 1)] * t[(2, 2)] - t[(1, 2)] * t[(2, 1)]);
        assert!((tr + 2.0).abs() < 1e-13 && (det - 10.0).abs() < 1e-13, "{tr} {det}");
    }

    #[test]
    fn stable_subspace_of_a_scalar_hamiltonian() {
        // ẋ = ax + u, q = r = 1: X = a + √(a² + 1); H = [[a, −1], [−1, −a]].
        for a in [-2.0, 0.0, 0.5, 3.0] {
            let h = Mat::from_fn(2, 2, |i, j| [[a, -1.0], [-1.0, -a]][i][j]);
            let x = schur_subspace(&h, 1).unwrap();
            let exact = a + f64::hypot(a, 1.0);
            assert!((x[(0, 0)] - exact).abs() < 1e-14 * exact.max(1.0), "a = {a}: {}", x[(0, 0)]);
        }
        // An eigenvalue pair on the axis (H = [[0, −1], [1, 0]], λ = ±i) is refused.
        let h = Mat::from_fn(2, 2, |i, j| [[0.0, -1.0], [1.0, 0.0]][i][j]);
        assert!(matches!(schur_subspace(&h, 1), Err(ControlError::NoStabilisingSolution { .. })));
    }

    proptest! {
        /// Reordering a random matrix's Schur form keeps `UTUᵀ = M`, `U` orthogonal and
        /// the block structure, and puts the eigenvalues with negative real part first.
        #[test]
        fn reordering_is_an_orthogonal_similarity(v in prop::collection::vec(-1.0..1.0f64, 36)) {
            let m = DMatrix::from_row_slice(6, 6, &v);
            let schur = real_schur(&m, "M").unwrap();
            let (mut t, mut u) = (schur.t, schur.u);
            let mut blocks: Vec<(usize, bool)> = schur
                .blocks
                .iter()
                .map(|&(s, p)| (p, schur.eigenvalues[s].re < 0.0))
                .collect();
            // Refused only for eigenvalues too close to swap (measure zero here).
            prop_assume!(reorder(&mut t, &mut u, &mut blocks).is_ok());
            let sizes: Vec<usize> = blocks.iter().map(|b| b.0).collect();
            let e = schur_errors(&m, &t, &u, &sizes);
            prop_assert!(e[0] < 1e-13 && e[1] < 1e-13 && e[2] == 0.0, "{e:?}");
            let mut start = 0;
            let mut seen_unstable = false;
            for &(s, stable) in &blocks {
                let re = if s == 1 { t[(start, start)] } else { 0.5 * (t[(start, start)] + t[(start + 1, start + 1)]) };
                prop_assert_eq!(re < 0.0, stable);
                prop_assert!(!(stable && seen_unstable));
                seen_unstable |= !stable;
                start += s;
            }
        }
    }
}
