//! NumPy arrays in and out: owned copies on the Rust side, so that the GIL can be released
//! while a crate works on them.

use faer::Mat;
use numpy::ndarray::Array2;
use numpy::{
    AllowTypeChange, Complex64, IntoPyArray, PyArray1, PyArray2, PyArrayLike1, PyArrayLike2,
};
use pyo3::prelude::*;

/// A 1-D array-like of floats (a list, a tuple or an array of any real dtype).
pub type Vector<'py> = PyArrayLike1<'py, f64, AllowTypeChange>;
/// A 2-D array-like of floats.
pub type Matrix<'py> = PyArrayLike2<'py, f64, AllowTypeChange>;

/// A new 1-D float array handed to Python.
pub type Out1<'py> = Bound<'py, PyArray1<f64>>;
/// A new 2-D float array handed to Python.
pub type Out2<'py> = Bound<'py, PyArray2<f64>>;

/// The entries of a 1-D array, copied.
pub fn to_vec(v: &Vector<'_>) -> Vec<f64> {
    v.as_array().iter().copied().collect()
}

/// A 2-D array as a faer matrix, copied (any memory layout).
pub fn to_mat(m: &Matrix<'_>) -> Mat<f64> {
    let a = m.as_array();
    Mat::from_fn(a.nrows(), a.ncols(), |i, j| a[[i, j]])
}

/// An optional 2-D array as a faer matrix.
pub fn to_mat_opt(m: Option<&Matrix<'_>>) -> Option<Mat<f64>> {
    m.map(to_mat)
}

/// A faer matrix as a new NumPy array.
pub fn from_mat<'py>(py: Python<'py>, m: &Mat<f64>) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((m.nrows(), m.ncols()), |(i, j)| m[(i, j)]).into_pyarray(py)
}

/// A vector as a new NumPy array.
pub fn from_vec(py: Python<'_>, v: Vec<f64>) -> Bound<'_, PyArray1<f64>> {
    v.into_pyarray(py)
}

/// Complex numbers (real and imaginary parts) as a new complex NumPy array.
pub fn from_complex(
    py: Python<'_>,
    z: impl Iterator<Item = (f64, f64)>,
) -> Bound<'_, PyArray1<Complex64>> {
    z.map(|(re, im)| Complex64::new(re, im)).collect::<Vec<_>>().into_pyarray(py)
}
