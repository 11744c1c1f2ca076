//! The one matrix type of the public API and the conversions into it.
//!
//! Every dynamic-size function of this crate ([`crate::lqr`], [`crate::care`],
//! [`crate::lyap`], [`crate::c2d`], …) returns faer's [`Mat<f64>`] and takes its matrix
//! arguments through [`AsMatRef`], which borrows without copying:
//!
//! | argument | as |
//! | --- | --- |
//! | `faer::Mat<f64>`, `faer::MatRef<f64>`, `faer::MatMut<f64>` | itself |
//! | `nalgebra::DMatrix<f64>`, `nalgebra::SMatrix<f64, R, C>` | a view of its column-major storage |
//! | `f64` | a 1 × 1 matrix (a scalar `R` for one input, as python-control accepts) |
//! | `&T` for any of these | the same |
//!
//! Results convert back with [`to_nalgebra`]; [`from_rows`] builds a `Mat` from nested
//! arrays the way `numpy.array([[…], […]])` does. The fixed-size fast path of
//! [`crate::lq`] (`lqr_static`, …) stays on nalgebra's stack matrices.

use faer::{Mat, MatMut, MatRef};
use nalgebra::{DMatrix, SMatrix};

/// A borrowed view of a real matrix as a faer [`MatRef`] (see the [module
/// documentation](self) for the implementations).
pub trait AsMatRef {
    /// The view.
    fn as_mat_ref(&self) -> MatRef<'_, f64>;
}

impl AsMatRef for Mat<f64> {
    fn as_mat_ref(&self) -> MatRef<'_, f64> {
        self.as_ref()
    }
}

impl AsMatRef for MatRef<'_, f64> {
    fn as_mat_ref(&self) -> MatRef<'_, f64> {
        *self
    }
}

impl AsMatRef for MatMut<'_, f64> {
    fn as_mat_ref(&self) -> MatRef<'_, f64> {
        self.as_ref()
    }
}

impl AsMatRef for DMatrix<f64> {
    fn as_mat_ref(&self) -> MatRef<'_, f64> {
        MatRef::from_column_major_slice(self.as_slice(), self.nrows(), self.ncols())
    }
}

impl<const R: usize, const C: usize> AsMatRef for SMatrix<f64, R, C> {
    fn as_mat_ref(&self) -> MatRef<'_, f64> {
        MatRef::from_column_major_slice(self.as_slice(), R, C)
    }
}

impl AsMatRef for f64 {
    fn as_mat_ref(&self) -> MatRef<'_, f64> {
        MatRef::from_column_major_slice(core::slice::from_ref(self), 1, 1)
    }
}

impl<T: AsMatRef + ?Sized> AsMatRef for &T {
    fn as_mat_ref(&self) -> MatRef<'_, f64> {
        (**self).as_mat_ref()
    }
}

/// A copy of `m` as a nalgebra [`DMatrix`].
#[must_use]
pub fn to_nalgebra(m: impl AsMatRef) -> DMatrix<f64> {
    let m = m.as_mat_ref();
    DMatrix::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)])
}

/// A [`Mat`] from its rows, `from_rows(&[[1.0, 2.0], [3.0, 4.0]])` (faer's `mat!` macro
/// does the same for literals).
#[must_use]
pub fn from_rows<const C: usize>(rows: &[[f64; C]]) -> Mat<f64> {
    Mat::from_fn(rows.len(), C, |i, j| rows[i][j])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn views_agree_with_the_source() {
        let d = DMatrix::from_row_slice(2, 3, &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        let s = nalgebra::Matrix2x3::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0);
        let f = from_rows(&[[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]);
        for v in [d.as_mat_ref(), s.as_mat_ref(), f.as_mat_ref(), (&&f).as_mat_ref()] {
            assert_eq!((v.nrows(), v.ncols()), (2, 3));
            for i in 0..2 {
                for j in 0..3 {
                    assert_eq!(v[(i, j)], f[(i, j)]);
                }
            }
        }
        assert_eq!(to_nalgebra(&f), d);
        let r = 2.5_f64;
        assert_eq!((r.as_mat_ref().nrows(), r.as_mat_ref()[(0, 0)]), (1, 2.5));
    }
}
