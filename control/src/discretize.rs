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

use faer::linalg::solvers::{DenseSolveCore, Solve};
use faer::{Mat, MatRef};
use nalgebra::{DMatrix, SMatrix};

use crate::check::expect_shape;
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

/// How a continuous state-space model is discretised (SciPy's `cont2discrete` methods,
/// MATLAB's / python-control's `c2d` names in brackets).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Discretisation {
    /// Zero-order hold (`'zoh'`): the input is held over each period.
    Zoh,
    /// First-order hold (`'foh'`, triangle hold): the input is interpolated linearly
    /// between samples (Franklin, Powell & Workman 1998, §6.3.2).
    Foh,
    /// Impulse invariance (`'impulse'`): `A_d = e^{Ah}`, `B_d = e^{Ah}Bh`, `D_d = CBh`;
    /// only for strictly proper systems (`D = 0`), as in SciPy.
    Impulse,
    /// The generalised bilinear transform with weight `α ∈ [0, 1]` (`'gbt'`, Zhang, Chen &
    /// Zhang 2007): `A_d = (I − αhA)⁻¹(I + (1 − α)hA)`, `B_d = (I − αhA)⁻¹hB`,
    /// `C_d = C(I − αhA)⁻¹`, `D_d = D + αCB_d`.
    Gbt(f64),
    /// The bilinear (Tustin) transform (`'bilinear'`, `'tustin'`): [`Discretisation::Gbt`]
    /// with `α = ½`.
    Bilinear,
    /// Forward Euler (`'euler'`, `'forward_diff'`): `α = 0`, `A_d = I + hA`, `B_d = hB`.
    Euler,
    /// Backward difference (`'backward_diff'`): `α = 1`.
    BackwardDiff,
}

impl Discretisation {
    /// The method named as SciPy's `cont2discrete` / python-control's `c2d` name it
    /// (`"zoh"`, `"foh"`, `"impulse"`, `"bilinear"` or `"tustin"`, `"euler"` or
    /// `"forward_diff"`, `"backward_diff"`, `"gbt"` with `alpha`). `None` for other names,
    /// or `"gbt"` without `alpha`.
    #[must_use]
    pub fn from_name(name: &str, alpha: Option<f64>) -> Option<Self> {
        Some(match name {
            "zoh" => Self::Zoh,
            "foh" => Self::Foh,
            "impulse" => Self::Impulse,
            "bilinear" | "tustin" => Self::Bilinear,
            "euler" | "forward_diff" => Self::Euler,
            "backward_diff" => Self::BackwardDiff,
            "gbt" => Self::Gbt(alpha?),
            _ => return None,
        })
    }
}

/// A discrete state-space model `x_{k+1} = A x_k + B u_k`, `y_k = C x_k + D u_k`
/// (the result of [`c2d_state_space`]).
#[derive(Debug, Clone)]
pub struct DiscreteStateSpace {
    /// `A_d` (n × n).
    pub a: Mat<f64>,
    /// `B_d` (n × m).
    pub b: Mat<f64>,
    /// `C_d` (p × n).
    pub c: Mat<f64>,
    /// `D_d` (p × m).
    pub d: Mat<f64>,
}

/// Discretises `ẋ = Ax + Bu`, `y = Cx + Du` at sample period `h` by `method`: SciPy's
/// `cont2discrete((A, B, C, D), h, method, alpha)` and python-control's
/// `c2d(sys, h, method)`, with the same formulas, so the results agree to rounding.
///
/// # Errors
/// [`ControlError::DimensionMismatch`] for inconsistent shapes (`A` n × n, `B` n × m,
/// `C` p × n, `D` p × m), [`ControlError::NonFinite`] for non-finite data,
/// [`ControlError::InvalidParameter`] unless `h` is finite and positive, for a
/// [`Discretisation::Gbt`] weight outside `[0, 1]`, or for [`Discretisation::Impulse`] with
/// `D ≠ 0`,
/// [`ControlError::SingularDiscretisation`] when `I − αhA` is numerically singular.
///
/// # Example
/// ```
/// use control::discretize::{Discretisation, c2d_state_space};
/// use faer::mat;
/// // ẋ = −x + u, y = x, Tustin at h = 0.1: A_d = (1 − 0.05)/(1 + 0.05), B_d = 0.1/1.05.
/// let one = mat![[1.0]];
/// let sys = c2d_state_space(&mat![[-1.0]], &one, &one, &mat![[0.0]], 0.1, Discretisation::Bilinear)?;
/// assert!((sys.a[(0, 0)] - 0.95 / 1.05).abs() < 1e-15);
/// assert!((sys.b[(0, 0)] - 0.1 / 1.05).abs() < 1e-15);
/// assert!((sys.d[(0, 0)] - 0.05 / 1.05).abs() < 1e-15);
/// # Ok::<(), control::ControlError>(())
/// ```
#[allow(clippy::many_single_char_names)]
pub fn c2d_state_space(
    a: impl AsMatRef,
    b: impl AsMatRef,
    c: impl AsMatRef,
    d: impl AsMatRef,
    h: f64,
    method: Discretisation,
) -> Result<DiscreteStateSpace, ControlError> {
    let (a, b, c, d) = (a.as_mat_ref(), b.as_mat_ref(), c.as_mat_ref(), d.as_mat_ref());
    let (n, m, p) = (a.nrows(), b.ncols(), c.nrows());
    expect_shape("A", a, n, n)?;
    expect_shape("B", b, n, m)?;
    expect_shape("C", c, p, n)?;
    expect_shape("D", d, p, m)?;
    check_step(h)?;
    for (name, x) in [("A", a), ("B", b), ("C", c), ("D", d)] {
        check_finite(name, x)?;
    }
    let alpha = match method {
        Discretisation::Gbt(alpha) => {
            if !(0.0..=1.0).contains(&alpha) {
                return Err(ControlError::InvalidParameter {
                    name: "alpha",
                    value: alpha,
                    reason: "the weight of the generalised bilinear transform must be in [0, 1]",
                });
            }
            Some(alpha)
        }
        Discretisation::Bilinear => Some(0.5),
        Discretisation::Euler => Some(0.0),
        Discretisation::BackwardDiff => Some(1.0),
        Discretisation::Zoh | Discretisation::Foh | Discretisation::Impulse => None,
    };
    if let Some(alpha) = alpha {
        return gbt(a, b, c, d, h, alpha);
    }
    let (ad, bd, cd, dd) = match method {
        Discretisation::Foh => {
            // e^{Mh}, M = [[A, B, 0], [0, 0, I/h], [0, 0, 0]] (SciPy's block layout):
            // Φ = e^{Ah}, Γ₁ = ∫₀ʰ e^{As}ds B, Γ₂ = ∫₀ʰ e^{As}(h − s)/h ds B, and
            // B_d = Γ₁ − Γ₂ + ΦΓ₂, D_d = D + CΓ₂.
            let size = n + 2 * m;
            let em = Mat::from_fn(size, size, |i, j| {
                if i < n && j < n {
                    a[(i, j)] * h
                } else if i < n && j < n + m {
                    b[(i, j - n)] * h
                } else if (n..n + m).contains(&i) && j >= n + m && j - n - m == i - n {
                    1.0
                } else {
                    0.0
                }
            });
            let e = expm(em.as_ref())?;
            let phi = Mat::from_fn(n, n, |i, j| e[(i, j)]);
            let g1 = Mat::from_fn(n, m, |i, j| e[(i, n + j)]);
            let g2 = Mat::from_fn(n, m, |i, j| e[(i, n + m + j)]);
            let bd = &g1 - &g2 + &phi * &g2;
            let dd = d + c * &g2;
            (phi, bd, c.to_owned(), dd)
        }
        Discretisation::Impulse => {
            // As SciPy: the impulse response of a system with a feedthrough has a Dirac
            // term that no discrete D_d represents.
            let feedthrough = (0..m)
                .flat_map(|j| (0..p).map(move |i| (i, j)))
                .fold(0.0_f64, |acc, (i, j)| acc.max(d[(i, j)].abs()));
            if feedthrough > 0.0 {
                return Err(ControlError::InvalidParameter {
                    name: "D",
                    value: feedthrough,
                    reason: "impulse invariance needs a strictly proper system (D = 0)",
                });
            }
            let ah = Mat::from_fn(n, n, |i, j| a[(i, j)] * h);
            let phi = expm(ah.as_ref())?;
            let bd = faer::Scale(h) * (&phi * b);
            let dd = faer::Scale(h) * (c * b);
            (phi, bd, c.to_owned(), dd)
        }
        _ => {
            let (ad, bd) = zoh(a, b, h)?;
            (ad, bd, c.to_owned(), d.to_owned())
        }
    };
    for (name, x) in [("A_d", &ad), ("B_d", &bd), ("D_d", &dd)] {
        check_finite(name, x.as_ref())?;
    }
    Ok(DiscreteStateSpace { a: ad, b: bd, c: cd, d: dd })
}

/// The generalised bilinear transform (see [`Discretisation::Gbt`]).
#[allow(clippy::many_single_char_names)]
fn gbt(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    d: MatRef<'_, f64>,
    h: f64,
    alpha: f64,
) -> Result<DiscreteStateSpace, ControlError> {
    let n = a.nrows();
    let identity = Mat::<f64>::identity(n, n);
    let ima = Mat::from_fn(n, n, |i, j| identity[(i, j)] - alpha * h * a[(i, j)]);
    let ipa = Mat::from_fn(n, n, |i, j| identity[(i, j)] + (1.0 - alpha) * h * a[(i, j)]);
    let lu = ima.partial_piv_lu();
    let inv = lu.inverse();
    let rcond = 1.0 / (norm_one(ima.as_ref()) * norm_one(inv.as_ref()));
    if !(rcond.is_finite() && rcond > f64::EPSILON * (n.max(1) as f64)) {
        return Err(ControlError::SingularDiscretisation { alpha, h, rcond: rcond.max(0.0) });
    }
    let ad = lu.solve(&ipa);
    let bd = lu.solve(faer::Scale(h) * b);
    // C_d = C(I − αhA)⁻¹, i.e. (I − αhA)ᵀC_dᵀ = Cᵀ.
    let cd = ima.transpose().partial_piv_lu().solve(c.transpose()).transpose().to_owned();
    let dd = d + faer::Scale(alpha) * (c * &bd);
    for (name, x) in [("A_d", &ad), ("B_d", &bd), ("C_d", &cd), ("D_d", &dd)] {
        check_finite(name, x.as_ref())?;
    }
    Ok(DiscreteStateSpace { a: ad, b: bd, c: cd, d: dd })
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
