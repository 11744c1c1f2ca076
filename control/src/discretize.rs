//! Zero-order-hold discretisation (SPEC §3.1): `x_{k+1} = A_d x_k + B_d u_k` with
//! `A_d = e^{Ah}` and `B_d = ∫₀ʰ e^{As} ds B`, from the exponential of the augmented matrix
//! `[[A, B], [0, 0]] h = [[A_d, B_d], [0, I]]`.
//!
//! - [`expm`] and [`zoh`] on faer: scaling and squaring with the diagonal [6/6] Padé
//!   approximant, the scaled matrix having 1-norm ≤ ½ (truncation error below 1e-18
//!   relative).
//! - [`zoh_dynamic`] on nalgebra dynamic matrices (through [`zoh`]).
//! - [`zoh_static`] on stack matrices, allocation-free: the same augmented exponential
//!   computed block-wise, the blocks `(e^{Aτ}, ∫₀^τ e^{As} ds)` by a Taylor series at
//!   `‖Aτ‖₁ ≤ ½` and doubled back with `E(2τ) = E(τ)²`, `Γ(2τ) = (I + E(τ)) Γ(τ)` — exactly
//!   what squaring the augmented matrix does to its blocks.

use faer::linalg::solvers::Solve;
use faer::{Mat, MatRef};
use nalgebra::{DMatrix, SMatrix};

use crate::error::ControlError;
use crate::matrix::AsMatRef;

/// Operator 1-norm (largest absolute column sum).
fn norm_one(m: MatRef<'_, f64>) -> f64 {
    (0..m.ncols()).map(|j| (0..m.nrows()).map(|i| m[(i, j)].abs()).sum::<f64>()).fold(0.0, f64::max)
}

/// Number of halvings that bring a matrix of 1-norm `norm` to ≤ ½.
fn halvings(norm: f64) -> i32 {
    if norm <= 0.5 {
        0
    } else {
        // At most ~1080 for finite norms; the cast is exact.
        (norm / 0.5).log2().ceil() as i32
    }
}

fn check_step(h: f64) -> Result<(), ControlError> {
    if h.is_finite() && h > 0.0 {
        Ok(())
    } else {
        Err(ControlError::InvalidParameter {
            name: "h",
            value: h,
            reason: "the sample period must be finite and positive",
        })
    }
}

fn check_finite(name: &'static str, m: MatRef<'_, f64>) -> Result<(), ControlError> {
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            if !m[(i, j)].is_finite() {
                return Err(ControlError::NonFinite { name, row: i, col: j });
            }
        }
    }
    Ok(())
}

/// Matrix exponential `e^A` by scaling and squaring with the [6/6] Padé approximant.
///
/// # Errors
/// [`ControlError::DimensionMismatch`] if `A` is not square, [`ControlError::NonFinite`] if
/// it (or the result) has a non-finite entry.
pub fn expm(a: MatRef<'_, f64>) -> Result<Mat<f64>, ControlError> {
    // Padé coefficients c_k = (2p − k)! p! / ((2p)! k! (p − k)!), p = 6.
    const C: [f64; 7] =
        [1.0, 0.5, 5.0 / 44.0, 1.0 / 66.0, 1.0 / 792.0, 1.0 / 15840.0, 1.0 / 665280.0];
    let n = a.nrows();
    if a.ncols() != n {
        return Err(ControlError::DimensionMismatch {
            name: "A",
            expected_rows: n,
            expected_cols: n,
            rows: n,
            cols: a.ncols(),
        });
    }
    check_finite("A", a)?;
    let s = halvings(norm_one(a));
    let x = Mat::from_fn(n, n, |i, j| a[(i, j)] * 0.5f64.powi(s));
    let identity = Mat::<f64>::identity(n, n);
    let mut power = identity.clone();
    let mut numerator = Mat::from_fn(n, n, |i, j| C[0] * identity[(i, j)]);
    let mut denominator = numerator.clone();
    for (k, c) in C.iter().enumerate().skip(1) {
        power = &power * &x;
        let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
        numerator = Mat::from_fn(n, n, |i, j| numerator[(i, j)] + c * power[(i, j)]);
        denominator = Mat::from_fn(n, n, |i, j| denominator[(i, j)] + sign * c * power[(i, j)]);
    }
    let mut e = denominator.partial_piv_lu().solve(&numerator);
    for _ in 0..s {
        e = &e * &e;
    }
    check_finite("e^A", e.as_ref())?;
    Ok(e)
}

/// Zero-order-hold discretisation at sample period `h`: `(A_d, B_d)`.
///
/// # Errors
/// [`ControlError::DimensionMismatch`] for inconsistent shapes, [`ControlError::NonFinite`]
/// for non-finite data, [`ControlError::InvalidParameter`] unless `h` is finite and positive.
///
/// # Example
/// ```
/// use control::discretize::zoh;
/// use faer::mat;
/// // Double integrator: A_d = [[1, h], [0, 1]], B_d = [h²/2, h].
/// let (ad, bd) = zoh(&mat![[0.0, 1.0], [0.0, 0.0]], &mat![[0.0], [1.0]], 0.1)?;
/// assert!((ad[(0, 1)] - 0.1).abs() < 1e-15);
/// assert!((bd[(0, 0)] - 0.005).abs() < 1e-15);
/// # Ok::<(), control::ControlError>(())
/// ```
pub fn zoh(
    a: impl AsMatRef,
    b: impl AsMatRef,
    h: f64,
) -> Result<(Mat<f64>, Mat<f64>), ControlError> {
    let (a, b) = (a.as_mat_ref(), b.as_mat_ref());
    let n = a.nrows();
    let m = b.ncols();
    if a.ncols() != n {
        return Err(ControlError::DimensionMismatch {
            name: "A",
            expected_rows: n,
            expected_cols: n,
            rows: n,
            cols: a.ncols(),
        });
    }
    if b.nrows() != n {
        return Err(ControlError::DimensionMismatch {
            name: "B",
            expected_rows: n,
            expected_cols: m,
            rows: b.nrows(),
            cols: m,
        });
    }
    check_step(h)?;
    check_finite("A", a)?;
    check_finite("B", b)?;
    let augmented = Mat::from_fn(n + m, n + m, |i, j| match (i < n, j < n) {
        (true, true) => a[(i, j)] * h,
        (true, false) => b[(i, j - n)] * h,
        _ => 0.0,
    });
    let e = expm(augmented.as_ref())?;
    let ad = Mat::from_fn(n, n, |i, j| e[(i, j)]);
    let bd = Mat::from_fn(n, m, |i, j| e[(i, j + n)]);
    Ok((ad, bd))
}

/// Zero-order-hold discretisation `(A_d, B_d)` of `ẋ = Ax + Bu` with sample period `h`:
/// python-control's `c2d(sys, h, 'zoh')` and MATLAB's `c2d(sys, h)` on the state
/// matrices (this crate has no system type), the same as [`zoh`].
///
/// # Errors
/// As [`zoh`].
///
/// # Example
/// ```
/// // ẋ = −x + u at h = 0.1: a_d = e^(−0.1), b_d = 1 − e^(−0.1).
/// let (ad, bd) = control::c2d(-1.0, 1.0, 0.1)?;
/// assert!((ad[(0, 0)] - (-0.1f64).exp()).abs() < 1e-15);
/// assert!((bd[(0, 0)] - (1.0 - (-0.1f64).exp())).abs() < 1e-15);
/// # Ok::<(), control::ControlError>(())
/// ```
pub fn c2d(
    a: impl AsMatRef,
    b: impl AsMatRef,
    h: f64,
) -> Result<(Mat<f64>, Mat<f64>), ControlError> {
    zoh(a, b, h)
}

/// [`zoh`] on nalgebra dynamic matrices.
///
/// # Errors
/// As [`zoh`].
pub fn zoh_dynamic(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    h: f64,
) -> Result<(DMatrix<f64>, DMatrix<f64>), ControlError> {
    let af = Mat::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)]);
    let bf = Mat::from_fn(b.nrows(), b.ncols(), |i, j| b[(i, j)]);
    let (ad, bd) = zoh(&af, &bf, h)?;
    Ok((
        DMatrix::from_fn(ad.nrows(), ad.ncols(), |i, j| ad[(i, j)]),
        DMatrix::from_fn(bd.nrows(), bd.ncols(), |i, j| bd[(i, j)]),
    ))
}

/// Allocation-free zero-order-hold discretisation of a static-size system.
///
/// # Errors
/// [`ControlError::NonFinite`] for non-finite data or result,
/// [`ControlError::InvalidParameter`] unless `h` is finite and positive.
pub fn zoh_static<const N: usize, const M: usize>(
    a: &SMatrix<f64, N, N>,
    b: &SMatrix<f64, N, M>,
    h: f64,
) -> Result<(SMatrix<f64, N, N>, SMatrix<f64, N, M>), ControlError> {
    // Horner: e^X = I + X(I + X/2(I + X/3(…))), φ₁(X) = Σ X^k/(k+1)! = I + X/2(I + X/3(…)).
    // 18 terms: ½¹⁸/18! < 1e-21.
    const TERMS: usize = 18;
    check_step(h)?;
    if let Some(k) = a.iter().position(|x| !x.is_finite()) {
        return Err(ControlError::NonFinite { name: "A", row: k % N.max(1), col: k / N.max(1) });
    }
    if let Some(k) = b.iter().position(|x| !x.is_finite()) {
        return Err(ControlError::NonFinite { name: "B", row: k % N.max(1), col: k / N.max(1) });
    }
    let norm = a.column_iter().map(|c| c.abs().sum()).fold(0.0, f64::max) * h;
    let s = halvings(norm);
    let tau = h * 0.5f64.powi(s);
    let x = a * tau;
    let identity = SMatrix::<f64, N, N>::identity();
    let mut exp = identity;
    let mut phi = identity;
    for k in (1..=TERMS).rev() {
        exp = identity + x * exp / k as f64;
        phi = identity + x * phi / (k + 1) as f64;
    }
    let mut gamma = phi * tau;
    for _ in 0..s {
        gamma = (identity + exp) * gamma;
        exp = exp * exp;
    }
    let bd = gamma * b;
    if exp.iter().chain(bd.iter()).any(|x| !x.is_finite()) {
        return Err(ControlError::NonFinite { name: "e^{Ah}", row: 0, col: 0 });
    }
    Ok((exp, bd))
}
