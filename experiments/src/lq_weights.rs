//! LQ weights of a `[design]` table (issue 27): `q` as a diagonal (`q = [100, 1, 5, 0.1]`) or
//! a full symmetric matrix (`q = [[1e4, 0], [0, 1]]`), and `r`, for either plant.
//!
//! The weights change the controller only; a mode's cost `J` (SPEC §6) keeps its own fixed
//! weights, so that designs are compared on one criterion.

use control::weights::Weights;
use nalgebra::SMatrix;
use serde::{Deserialize, Serialize};

use crate::error::{ExperimentError, Result};

/// A state weight `Q` as written in a config.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum WeightMatrix {
    /// `Q = diag(q)`.
    Diagonal(Vec<f64>),
    /// `Q` row by row (symmetric).
    Full(Vec<Vec<f64>>),
}

fn bad(name: &'static str, value: f64, reason: &'static str) -> ExperimentError {
    ExperimentError::InvalidParameter { name, value, reason }
}

impl WeightMatrix {
    /// The `N × N` matrix.
    ///
    /// # Errors
    /// [`ExperimentError::InvalidParameter`] (`design.q`) for the wrong size (the mode's state
    /// has `N` components), a non-finite entry, an asymmetric matrix or one that is not
    /// positive semidefinite.
    pub fn matrix<const N: usize>(&self) -> Result<SMatrix<f64, N, N>> {
        let wrong = |len: usize| {
            bad(
                "design.q",
                len as f64,
                "has the wrong size for the mode's state (axis: 2 = (x, v); pendulum position: 4, velocity: 3)",
            )
        };
        let q = match self {
            Self::Diagonal(d) => {
                if d.len() != N {
                    return Err(wrong(d.len()));
                }
                SMatrix::<f64, N, N>::from_fn(|i, j| if i == j { d[i] } else { 0.0 })
            }
            Self::Full(rows) => {
                if rows.len() != N {
                    return Err(wrong(rows.len()));
                }
                if let Some(row) = rows.iter().find(|r| r.len() != N) {
                    return Err(wrong(row.len()));
                }
                SMatrix::<f64, N, N>::from_fn(|i, j| rows[i][j])
            }
        };
        if let Some(&x) = q.iter().find(|x| !x.is_finite()) {
            return Err(bad("design.q", x, "entries must be finite"));
        }
        let scale = q.amax().max(f64::MIN_POSITIVE);
        for i in 0..N {
            for j in 0..i {
                if (q[(i, j)] - q[(j, i)]).abs() > 1e-12 * scale {
                    return Err(bad("design.q", q[(i, j)], "must be symmetric"));
                }
            }
        }
        // A dynamic copy: the static-size eigen solver needs dimension bounds a const N lacks.
        let lowest =
            nalgebra::DMatrix::from_column_slice(N, N, q.as_slice()).symmetric_eigenvalues().min();
        if lowest < -1e-12 * scale {
            return Err(bad(
                "design.q",
                lowest,
                "must be positive semidefinite (this is its lowest eigenvalue)",
            ));
        }
        Ok(q)
    }
}

/// The weights of a design: `q` and `r` where given, `default` otherwise.
///
/// # Errors
/// As [`WeightMatrix::matrix`], and `design.r` not finite and positive.
pub fn resolve<const N: usize>(
    q: Option<&WeightMatrix>,
    r: Option<f64>,
    default: Weights<N>,
) -> Result<Weights<N>> {
    let q = match q {
        Some(m) => m.matrix::<N>()?,
        None => default.q,
    };
    let r = match r {
        Some(r) if r.is_finite() && r > 0.0 => r,
        Some(r) => return Err(bad("design.r", r, "must be finite and positive")),
        None => default.r,
    };
    Ok(Weights { q, r })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn diagonal_full_and_refusals() {
        let d = WeightMatrix::Diagonal(vec![1.0, 2.0]).matrix::<2>().unwrap();
        assert_eq!(d, SMatrix::<f64, 2, 2>::new(1.0, 0.0, 0.0, 2.0));
        let f = WeightMatrix::Full(vec![vec![2.0, 1.0], vec![1.0, 2.0]]).matrix::<2>().unwrap();
        assert_eq!(f[(0, 1)], 1.0);
        for m in [
            WeightMatrix::Diagonal(vec![1.0, 2.0, 3.0]),
            WeightMatrix::Diagonal(vec![1.0, f64::NAN]),
            WeightMatrix::Full(vec![vec![1.0, 0.5], vec![0.0, 1.0]]),
            WeightMatrix::Full(vec![vec![1.0, 2.0], vec![2.0, 1.0]]), // eigenvalues 3, −1
            WeightMatrix::Full(vec![vec![1.0], vec![0.0, 1.0]]),
        ] {
            assert!(m.matrix::<2>().is_err(), "{m:?}");
        }
        let def = Weights::diagonal([1.0, 1.0], 3.0);
        assert_eq!(resolve::<2>(None, None, def).unwrap(), def);
        assert_eq!(resolve::<2>(None, Some(5.0), def).unwrap().r, 5.0);
        assert!(resolve::<2>(None, Some(0.0), def).is_err());
    }
}
