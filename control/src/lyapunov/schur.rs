//! Bartels–Stewart's triangular stage: nalgebra's real Schur form (with a fallback for a
//! stagnating Francis iteration) and the quasi-triangular Sylvester / Stein solves.

use faer::c64;
use nalgebra::DMatrix;

use crate::error::ControlError;

/// A real Schur form `M = U T Uᵀ` with its diagonal blocks `(start, size)` (sizes 1 or 2,
/// ascending) and eigenvalues.
pub(crate) struct RealSchur {
    pub(crate) u: DMatrix<f64>,
    pub(crate) t: DMatrix<f64>,
    pub(crate) blocks: Vec<(usize, usize)>,
    pub(crate) eigenvalues: Vec<c64>,
}

impl RealSchur {
    /// The Schur form of `Mᵀ` from that of `M`: `Mᵀ = (UJ)(JTᵀJ)(UJ)ᵀ`, `J` the reversal
    /// permutation, `JTᵀJ` upper quasi-triangular.
    pub(crate) fn transposed(&self) -> Self {
        let n = self.t.nrows();
        let t = DMatrix::from_fn(n, n, |i, j| self.t[(n - 1 - j, n - 1 - i)]);
        let u = DMatrix::from_fn(n, n, |i, j| self.u[(i, n - 1 - j)]);
        let blocks = self.blocks.iter().rev().map(|&(s, p)| (n - s - p, p)).collect();
        Self { u, t, blocks, eigenvalues: self.eigenvalues.clone() }
    }
}

/// nalgebra's real Schur form with an iteration cap; should the Francis iteration
/// stagnate (it has no exceptional shifts, e.g. on cyclic permutations), it is retried on
/// `PMP` for a fixed Householder reflection `P`, which changes the Hessenberg form but not
/// the eigenvalues (`M = (PQ) T (PQ)ᵀ`).
pub(crate) fn real_schur(m: &DMatrix<f64>, name: &'static str) -> Result<RealSchur, ControlError> {
    let n = m.nrows();
    let cap = 30 * n.max(10);
    let (u, t) = match nalgebra::Schur::try_new(m.clone(), f64::EPSILON, cap) {
        Some(s) => s.unpack(),
        None => reflected_schur(m, cap).ok_or(ControlError::EigenvalueFailure { name })?,
    };
    if !t.iter().all(|x| x.is_finite()) || !u.iter().all(|x| x.is_finite()) {
        return Err(ControlError::EigenvalueFailure { name });
    }
    let mut blocks = Vec::with_capacity(n);
    let mut eigenvalues = Vec::with_capacity(n);
    let mut i = 0;
    while i < n {
        if i + 1 < n && t[(i + 1, i)] != 0.0 {
            if i + 2 < n && t[(i + 2, i + 1)] != 0.0 {
                // Not quasi-triangular: two consecutive non-zero subdiagonal entries.
                return Err(ControlError::EigenvalueFailure { name });
            }
            // Eigenvalues of the block, scaled by its largest entry against overflow.
            let block = [t[(i, i)], t[(i, i + 1)], t[(i + 1, i)], t[(i + 1, i + 1)]];
            let scale = block.iter().fold(0.0_f64, |acc, v| acc.max(v.abs()));
            let [p, q, r, s] = block.map(|v| v / scale);
            let half_trace = 0.5 * (p + s);
            let half_diff = 0.5 * (p - s);
            let disc = half_diff * half_diff + q * r;
            let root = disc.abs().sqrt();
            if disc >= 0.0 {
                eigenvalues.push(c64::new(scale * (half_trace + root), 0.0));
                eigenvalues.push(c64::new(scale * (half_trace - root), 0.0));
            } else {
                eigenvalues.push(c64::new(scale * half_trace, scale * root));
                eigenvalues.push(c64::new(scale * half_trace, -scale * root));
            }
            blocks.push((i, 2));
            i += 2;
        } else {
            eigenvalues.push(c64::new(t[(i, i)], 0.0));
            blocks.push((i, 1));
            i += 1;
        }
    }
    Ok(RealSchur { u, t, blocks, eigenvalues })
}

/// The Schur form of `M` through that of `PMP`, `P = I − 2vvᵀ` for a fixed pseudo-random
/// unit vector `v`: `M = (PQ) T (PQ)ᵀ`.
pub(crate) fn reflected_schur(
    m: &DMatrix<f64>,
    cap: usize,
) -> Option<(DMatrix<f64>, DMatrix<f64>)> {
    let n = m.nrows();
    let v = nalgebra::DVector::from_fn(n, |i, _| 1.0 + ((i * 7 + 3) % 11) as f64 / 7.0).normalize();
    let p = DMatrix::identity(n, n) - (&v * v.transpose()) * 2.0;
    let (q, t) = nalgebra::Schur::try_new(&p * m * &p, f64::EPSILON, cap)?.unpack();
    Some((&p * q, t))
}

/// `y ← y + alpha·x` on slices of equal length.
pub(crate) fn axpy(y: &mut [f64], alpha: f64, x: &[f64]) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi += alpha * xi;
    }
}

/// Solves the `k × k` (`k ≤ 4`) system `M z = r` by Gaussian elimination with complete
/// pivoting; `None` if a pivot vanishes or the result is not finite.
#[allow(clippy::needless_range_loop)]
pub(crate) fn small_solve(mut mat: [[f64; 4]; 4], mut r: [f64; 4], k: usize) -> Option<[f64; 4]> {
    let mut cols = [0, 1, 2, 3];
    for s in 0..k {
        let (mut pi, mut pj, mut best) = (s, s, 0.0_f64);
        for i in s..k {
            for j in s..k {
                if mat[i][j].abs() > best {
                    (pi, pj, best) = (i, j, mat[i][j].abs());
                }
            }
        }
        if best == 0.0 || !best.is_finite() {
            return None;
        }
        mat.swap(s, pi);
        r.swap(s, pi);
        for row in &mut mat {
            row.swap(s, pj);
        }
        cols.swap(s, pj);
        for i in s + 1..k {
            let factor = mat[i][s] / mat[s][s];
            for j in s..k {
                mat[i][j] -= factor * mat[s][j];
            }
            r[i] -= factor * r[s];
        }
    }
    let mut z = [0.0; 4];
    for s in (0..k).rev() {
        let mut v = r[s];
        for j in s + 1..k {
            v -= mat[s][j] * z[j];
        }
        z[s] = v / mat[s][s];
    }
    let mut out = [0.0; 4];
    for s in 0..k {
        out[cols[s]] = z[s];
    }
    out.iter().all(|v| v.is_finite()).then_some(out)
}

/// Solves `TY + YS = F` for upper quasi-triangular `T` (n × n) and `S` (m × m): column
/// blocks of `S` left to right, row blocks of `T` bottom up, each a `pq × pq` Kronecker
/// system `(I ⊗ Tᵢᵢ + Sₖₖᵀ ⊗ I) vec Yᵢₖ = vec Rᵢₖ`. O(n²m + nm²).
pub(crate) fn triangular_continuous(
    a: &RealSchur,
    b: &RealSchur,
    f: &DMatrix<f64>,
) -> Option<DMatrix<f64>> {
    let (t, s) = (&a.t, &b.t);
    let n = t.nrows();
    let mut y = DMatrix::<f64>::zeros(n, s.nrows());
    let mut rhs = vec![0.0; 2 * n];
    for &(c0, q) in &b.blocks {
        // R = F[:, k] − Y[:, :c0] S[:c0, k].
        for c in 0..q {
            let col = &mut rhs[c * n..(c + 1) * n];
            col.copy_from_slice(&f.as_slice()[(c0 + c) * n..(c0 + c + 1) * n]);
            for l in 0..c0 {
                let coeff = s[(l, c0 + c)];
                if coeff != 0.0 {
                    axpy(col, -coeff, &y.as_slice()[l * n..(l + 1) * n]);
                }
            }
        }
        for &(r0, p) in a.blocks.iter().rev() {
            let k = p * q;
            let mut mat = [[0.0; 4]; 4];
            let mut r = [0.0; 4];
            for c in 0..q {
                for i in 0..p {
                    let row = i + c * p;
                    r[row] = rhs[c * n + r0 + i];
                    for cc in 0..q {
                        for ii in 0..p {
                            let col = ii + cc * p;
                            let mut v = 0.0;
                            if c == cc {
                                v += t[(r0 + i, r0 + ii)];
                            }
                            if i == ii {
                                v += s[(c0 + cc, c0 + c)];
                            }
                            mat[row][col] = v;
                        }
                    }
                }
            }
            let z = small_solve(mat, r, k)?;
            for c in 0..q {
                for i in 0..p {
                    let v = z[i + c * p];
                    y[(r0 + i, c0 + c)] = v;
                    // Rows above this block: R[:r0, c] −= T[:r0, r0 + i]·v.
                    let t_col = &t.as_slice()[(r0 + i) * n..(r0 + i) * n + r0];
                    axpy(&mut rhs[c * n..c * n + r0], -v, t_col);
                }
            }
        }
    }
    Some(y)
}

/// Solves `TYS − Y = F` for upper quasi-triangular `T` and `S`: for column block `k`,
/// `TYₖSₖₖ − Yₖ = Fₖ − T(Σ_{l<k} Y_l S_{lk})`, then row blocks bottom up, each the Kronecker
/// system `(Sₖₖᵀ ⊗ Tᵢᵢ − I) vec Yᵢₖ = vec(Gᵢₖ − (Σ_{j>i} TᵢⱼYⱼₖ)Sₖₖ)`. O(n²m + nm²).
pub(crate) fn triangular_discrete(
    a: &RealSchur,
    b: &RealSchur,
    f: &DMatrix<f64>,
) -> Option<DMatrix<f64>> {
    let (t, s) = (&a.t, &b.t);
    let n = t.nrows();
    let mut y = DMatrix::<f64>::zeros(n, s.nrows());
    let mut w = vec![0.0; 2 * n];
    let mut g = vec![0.0; 2 * n];
    let mut z_acc = vec![0.0; 2 * n];
    for &(c0, q) in &b.blocks {
        for c in 0..q {
            // W = Y[:, :c0] S[:c0, k].
            let wc = &mut w[c * n..(c + 1) * n];
            wc.fill(0.0);
            for l in 0..c0 {
                let coeff = s[(l, c0 + c)];
                if coeff != 0.0 {
                    axpy(wc, coeff, &y.as_slice()[l * n..(l + 1) * n]);
                }
            }
            // G = F[:, k] − T W (T has one subdiagonal).
            let gc = &mut g[c * n..(c + 1) * n];
            gc.copy_from_slice(&f.as_slice()[(c0 + c) * n..(c0 + c + 1) * n]);
            for j in 0..n {
                let wj = w[c * n + j];
                if wj != 0.0 {
                    let end = (j + 2).min(n);
                    axpy(&mut gc[..end], -wj, &t.as_slice()[j * n..j * n + end]);
                }
            }
            z_acc[c * n..(c + 1) * n].fill(0.0);
        }
        for &(r0, p) in a.blocks.iter().rev() {
            let k = p * q;
            let mut mat = [[0.0; 4]; 4];
            let mut r = [0.0; 4];
            for c in 0..q {
                for i in 0..p {
                    let row = i + c * p;
                    let mut v = g[c * n + r0 + i];
                    for cc in 0..q {
                        v -= z_acc[cc * n + r0 + i] * s[(c0 + cc, c0 + c)];
                    }
                    r[row] = v;
                    for cc in 0..q {
                        for ii in 0..p {
                            let col = ii + cc * p;
                            let mut e = s[(c0 + cc, c0 + c)] * t[(r0 + i, r0 + ii)];
                            if row == col {
                                e -= 1.0;
                            }
                            mat[row][col] = e;
                        }
                    }
                }
            }
            let z = small_solve(mat, r, k)?;
            for c in 0..q {
                for i in 0..p {
                    let v = z[i + c * p];
                    y[(r0 + i, c0 + c)] = v;
                    // Z[:r0, c] += T[:r0, r0 + i]·v.
                    let t_col = &t.as_slice()[(r0 + i) * n..(r0 + i) * n + r0];
                    axpy(&mut z_acc[c * n..c * n + r0], v, t_col);
                }
            }
        }
    }
    Some(y)
}
