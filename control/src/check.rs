//! Shape, finiteness and small matrix helpers shared by the solvers (the lowest layer:
//! it uses nothing of this crate but the error type).

use faer::{Mat, MatRef};

use crate::error::ControlError;

pub(crate) fn expect_shape(
    name: &'static str,
    mat: MatRef<'_, f64>,
    rows: usize,
    cols: usize,
) -> Result<(), ControlError> {
    if mat.nrows() == rows && mat.ncols() == cols {
        Ok(())
    } else {
        Err(ControlError::DimensionMismatch {
            name,
            expected_rows: rows,
            expected_cols: cols,
            rows: mat.nrows(),
            cols: mat.ncols(),
        })
    }
}

pub(crate) fn expect_finite(name: &'static str, mat: MatRef<'_, f64>) -> Result<(), ControlError> {
    for j in 0..mat.ncols() {
        for i in 0..mat.nrows() {
            if !mat[(i, j)].is_finite() {
                return Err(ControlError::NonFinite { name, row: i, col: j });
            }
        }
    }
    Ok(())
}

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
