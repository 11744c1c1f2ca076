//! Recursive least squares in Bierman's UD-factorised form, generic over the regressor size.
//!
//! The model is `y_t = φ_tᵀ θ + e_t`. With forgetting factor `λ ∈ (0, 1]` the estimate
//! minimises `Σ_t λ^{n−t} (y_t − φ_tᵀ θ)²` plus the prior term from the initial covariance.
//! The textbook recursion (Åström & Wittenmark, *Adaptive Control*, §2.2) is
//!
//! ```text
//! K = P φ / (λ + φᵀ P φ),   θ ← θ + K (y − φᵀ θ),   P ← (P − K φᵀ P) / λ.
//! ```
//!
//! Its covariance update subtracts two nearly equal matrices, so in floating point `P` can
//! lose symmetry and positive definiteness after many samples or from a large `P(0)`. This
//! implementation keeps `P = U D Uᵀ` (`U` unit upper triangular, `D` diagonal positive) and
//! updates the factors directly (Bierman 1977), which keeps `P` symmetric and positive
//! definite by construction. The cost is `O(N²)` per sample, the same as the textbook form.
//!
//! Covariance wind-up: with `λ < 1` and a regressor that stops exciting some direction, `P`
//! grows like `λ^{−t}` in that direction. With `max_trace` set, `D` is scaled down whenever
//! `tr P` exceeds the bound, so the gain stays bounded (a "bounded trace" scheme); the
//! direction of `P` is kept. [`Rls::reset_covariance`] is the other classic remedy.

use nalgebra::{SMatrix, SVector};

use crate::error::{EstimationError, Result, finite_data};

/// A recursive estimator fed one scalar observation with its regressor at a time.
///
/// ```
/// use estimation::{EstimationError, RecursiveEstimator};
///
/// /// The running mean of `y / x` (a one-parameter gain, e.g. a viscous coefficient).
/// #[derive(Default)]
/// struct MeanRatio {
///     sum: f64,
///     n: usize,
/// }
///
/// impl RecursiveEstimator for MeanRatio {
///     type Regressor = f64;
///     type Param = f64;
///     fn update(&mut self, x: &f64, y: f64) -> Result<(), EstimationError> {
///         let ratio = y / x;
///         if !ratio.is_finite() {
///             return Err(EstimationError::NonFiniteData { what: "y / x", value: ratio });
///         }
///         self.sum += ratio;
///         self.n += 1;
///         Ok(())
///     }
///     fn estimate(&self) -> f64 {
///         if self.n == 0 { 0.0 } else { self.sum / self.n as f64 }
///     }
/// }
///
/// // Generic code runs it like the crate's own identifiers.
/// fn feed<E: RecursiveEstimator<Regressor = f64>>(e: &mut E, data: &[(f64, f64)]) -> Result<(), EstimationError> {
///     data.iter().try_for_each(|(x, y)| e.update(x, *y))
/// }
/// let mut e = MeanRatio::default();
/// feed(&mut e, &[(1.0, 0.04), (2.0, 0.08), (0.5, 0.02)])?;
/// assert!((e.estimate() - 0.04).abs() < 1e-15);
/// assert!(e.update(&0.0, 1.0).is_err());
/// # Ok::<(), EstimationError>(())
/// ```
pub trait RecursiveEstimator {
    /// What the estimator is fed besides the observation.
    type Regressor;
    /// What it estimates.
    type Param;

    /// Processes one observation `y` with its regressor.
    ///
    /// # Errors
    /// [`EstimationError::NonFiniteData`] if the data are not finite, or
    /// [`EstimationError::NumericalBreakdown`]; the estimator is then left unchanged.
    fn update(&mut self, regressor: &Self::Regressor, y: f64) -> Result<()>;

    /// The current estimate.
    fn estimate(&self) -> Self::Param;
}

/// Unchecked RLS settings; [`RlsParams::check`] turns them into an [`Rls`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct RlsParams<const N: usize> {
    /// Forgetting factor `λ ∈ (0, 1]`; 1 gives ordinary least squares.
    pub forgetting: f64,
    /// Initial covariance `P(0) = p0 I`, `p0 > 0`. Large means a weak prior.
    pub initial_covariance: f64,
    /// Initial estimate `θ(0)`.
    pub initial_estimate: SVector<f64, N>,
    /// Upper bound on `tr P` (anti wind-up); `None` for no bound.
    pub max_trace: Option<f64>,
}

impl<const N: usize> Default for RlsParams<N> {
    /// `λ = 1`, `P(0) = 1e6 I`, `θ(0) = 0`, no trace bound.
    fn default() -> Self {
        Self {
            forgetting: 1.0,
            initial_covariance: 1e6,
            initial_estimate: SVector::zeros(),
            max_trace: None,
        }
    }
}

impl<const N: usize> RlsParams<N> {
    /// Validates the settings.
    ///
    /// # Errors
    /// [`EstimationError::InvalidParameter`] naming the first bad field.
    pub fn check(self) -> Result<Rls<N>> {
        if !(self.forgetting > 0.0 && self.forgetting <= 1.0) {
            return Err(EstimationError::InvalidParameter {
                name: "forgetting",
                value: self.forgetting,
                reason: "must lie in (0, 1]",
            });
        }
        crate::error::positive("initial_covariance", self.initial_covariance)?;
        if let Some(&bad) = self.initial_estimate.iter().find(|x| !x.is_finite()) {
            return Err(EstimationError::InvalidParameter {
                name: "initial_estimate",
                value: bad,
                reason: "must be finite",
            });
        }
        if let Some(t) = self.max_trace {
            crate::error::positive("max_trace", t)?;
        }
        let mut rls = Rls {
            theta: self.initial_estimate,
            u: SMatrix::identity(),
            d: SVector::repeat(self.initial_covariance),
            forgetting: self.forgetting,
            initial_covariance: self.initial_covariance,
            max_trace: self.max_trace,
            samples: 0,
        };
        rls.bound_trace();
        Ok(rls)
    }
}

/// Recursive least squares with `N` parameters, UD-factorised covariance, forgetting and
/// optional bounded trace. Built by [`RlsParams::check`].
///
/// ```
/// use estimation::{RecursiveEstimator, RlsParams};
/// use nalgebra::Vector2;
///
/// let mut rls = RlsParams::<2>::default().check()?;
/// for k in 0..50 {
///     let x = f64::from(k) * 0.1;
///     rls.update(&Vector2::new(1.0, x), 0.5 + 2.0 * x)?;
/// }
/// assert!((rls.estimate() - Vector2::new(0.5, 2.0)).norm() < 1e-6);
/// # Ok::<(), estimation::EstimationError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Rls<const N: usize> {
    theta: SVector<f64, N>,
    /// Unit upper-triangular factor `U` of `P = U D Uᵀ` (only the strict upper part is used).
    u: SMatrix<f64, N, N>,
    /// Diagonal factor `D` of `P`, all entries > 0.
    d: SVector<f64, N>,
    forgetting: f64,
    initial_covariance: f64,
    max_trace: Option<f64>,
    samples: usize,
}

impl<const N: usize> Rls<N> {
    /// Processes one observation; see [`RecursiveEstimator::update`]. Returns the a-priori
    /// prediction error `y − φᵀ θ(t−1)`.
    ///
    /// # Errors
    /// [`EstimationError::NonFiniteData`] for a non-finite `y` or regressor entry,
    /// [`EstimationError::NumericalBreakdown`] if the factor update is not finite and
    /// positive; in both cases the estimator is unchanged.
    pub fn update_with_error(&mut self, regressor: &SVector<f64, N>, y: f64) -> Result<f64> {
        finite_data("observation", y)?;
        if !regressor.iter().all(|x| x.is_finite()) {
            let bad = regressor.iter().copied().find(|x| !x.is_finite()).unwrap_or(f64::NAN);
            return Err(EstimationError::NonFiniteData { what: "regressor", value: bad });
        }
        let lambda = self.forgetting;
        // Bierman's update with measurement variance λ computes P − PφφᵀP/(λ + φᵀPφ) in
        // factored form; dividing D by λ then gives the forgetting-factor recursion.
        let mut u = self.u;
        let mut d = self.d;
        let mut k = SVector::<f64, N>::zeros();
        let inv_lambda = 1.0 / lambda;
        let mut alpha = lambda;
        let mut inv_alpha = inv_lambda;
        for j in 0..N {
            // f = Uᵀφ (U unit upper triangular), g = D f.
            let mut fj = regressor[j];
            for i in 0..j {
                fj += self.u[(i, j)] * regressor[i];
            }
            let gj = self.d[j] * fj;
            let (alpha_prev, inv_alpha_prev) = (alpha, inv_alpha);
            // α_j = α_{j−1} + D_j f_j² ≥ λ > 0, so no division below can be by zero. One
            // division per column: 1/α_j serves this column's D and the next column's μ.
            alpha += fj * gj;
            inv_alpha = 1.0 / alpha;
            d[j] = self.d[j] * alpha_prev * inv_alpha * inv_lambda;
            let mu = -fj * inv_alpha_prev;
            for i in 0..j {
                let uij = self.u[(i, j)];
                u[(i, j)] = uij + k[i] * mu;
                k[i] += uij * gj;
            }
            k[j] = gj;
        }
        let error = y - regressor.dot(&self.theta);
        let theta = self.theta + k * (error * inv_alpha);
        // With finite data, α finite keeps every ratio α_{j−1}/α_j in (0, 1] and μ, k, hence
        // U, finite; what remains is overflow in θ and underflow of D. The sum catches any
        // NaN/∞ in θ (they propagate).
        let healthy = (alpha + theta.sum()).is_finite() && d.min() > 0.0;
        if !healthy {
            return Err(EstimationError::NumericalBreakdown { what: "RLS UD update" });
        }
        // Forgetting without excitation (a zero regressor) divides D by λ every step: without
        // a trace bound P grows geometrically and would overflow to ∞ (then NaN in P = UDUᵀ)
        // after some thousand steps. Refuse that step, before the state becomes non-finite
        // (issue 26: it returned Ok and left P NaN).
        let bounded = d.iter().all(|&x| x < f64::MAX / N as f64);
        if !bounded || !covariance_trace(&u, &d).is_finite() {
            return Err(EstimationError::NumericalBreakdown {
                what: "RLS covariance (wind-up without excitation; set max_trace)",
            });
        }
        self.theta = theta;
        self.u = u;
        self.d = d;
        self.samples += 1;
        self.bound_trace();
        Ok(error)
    }

    /// Scales `D` so that `tr P ≤ max_trace`.
    fn bound_trace(&mut self) {
        if let Some(max) = self.max_trace {
            let trace = self.trace();
            if trace > max {
                self.d *= max / trace;
            }
        }
    }

    /// `tr P = Σ_j D_j Σ_i U_ij²`.
    pub fn trace(&self) -> f64 {
        covariance_trace(&self.u, &self.d)
    }

    /// The covariance `P = U D Uᵀ` (scaled by the noise variance it is the parameter
    /// covariance).
    pub fn covariance(&self) -> SMatrix<f64, N, N> {
        let mut u = self.u;
        // Only the strict upper part of `u` is meaningful; clear the rest.
        for j in 0..N {
            u[(j, j)] = 1.0;
            for i in j + 1..N {
                u[(i, j)] = 0.0;
            }
        }
        u * SMatrix::from_diagonal(&self.d) * u.transpose()
    }

    /// The prediction `φᵀ θ` of the current estimate.
    pub fn predict(&self, regressor: &SVector<f64, N>) -> f64 {
        regressor.dot(&self.theta)
    }

    /// Resets `P` to its initial value `p0 I`, keeping the estimate (restarts adaptation).
    pub fn reset_covariance(&mut self) {
        self.u = SMatrix::identity();
        self.d = SVector::repeat(self.initial_covariance);
        self.bound_trace();
    }

    /// Number of observations processed.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// The forgetting factor `λ`.
    pub fn forgetting(&self) -> f64 {
        self.forgetting
    }
}

/// `tr(U D Uᵀ) = Σ_j D_j Σ_i U_ij²` with `U` unit upper triangular (strict upper part used).
fn covariance_trace<const N: usize>(u: &SMatrix<f64, N, N>, d: &SVector<f64, N>) -> f64 {
    let mut trace = 0.0;
    for j in 0..N {
        let mut col = 1.0;
        for i in 0..j {
            col += u[(i, j)] * u[(i, j)];
        }
        trace += d[j] * col;
    }
    trace
}

impl<const N: usize> RecursiveEstimator for Rls<N> {
    type Regressor = SVector<f64, N>;
    type Param = SVector<f64, N>;

    #[inline]
    fn update(&mut self, regressor: &Self::Regressor, y: f64) -> Result<()> {
        self.update_with_error(regressor, y).map(|_| ())
    }

    fn estimate(&self) -> Self::Param {
        self.theta
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix4, Vector2, Vector4};
    use proptest::prelude::*;

    /// The textbook covariance recursion, for comparison.
    fn naive_step(p: &Matrix4<f64>, phi: &Vector4<f64>, lambda: f64) -> Matrix4<f64> {
        let pphi = p * phi;
        let denom = lambda + phi.dot(&pphi);
        (p - pphi * pphi.transpose() / denom) / lambda
    }

    fn lcg(seed: &mut u64) -> f64 {
        *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((*seed >> 11) as f64) / ((1u64 << 53) as f64) * 2.0 - 1.0
    }

    proptest! {
        #![proptest_config(ProptestConfig {
            rng_seed: proptest::test_runner::RngSeed::Fixed(2004),
            ..ProptestConfig::with_cases(64)
        })]

        #[test]
        fn recovers_exact_parameters(
            truth in prop::array::uniform4(-10.0f64..10.0),
            seed in any::<u64>(),
            lambda in 0.95f64..=1.0,
        ) {
            let truth = Vector4::from(truth);
            let mut rls = RlsParams::<4> { forgetting: lambda, initial_covariance: 1e10, ..Default::default() }
                .check().unwrap();
            let mut s = seed;
            for _ in 0..400 {
                let phi = Vector4::new(lcg(&mut s), lcg(&mut s), lcg(&mut s), lcg(&mut s));
                rls.update(&phi, phi.dot(&truth)).unwrap();
            }
            let err = (rls.estimate() - truth).amax();
            prop_assert!(err < 1e-9, "error {err}");
        }

        #[test]
        fn ud_covariance_matches_textbook_recursion(
            seed in any::<u64>(),
            lambda in 0.9f64..=1.0,
        ) {
            let mut rls = RlsParams::<4> { forgetting: lambda, initial_covariance: 10.0, ..Default::default() }
                .check().unwrap();
            let mut p = Matrix4::identity() * 10.0;
            let mut s = seed;
            for _ in 0..30 {
                let phi = Vector4::new(lcg(&mut s), lcg(&mut s), lcg(&mut s), lcg(&mut s));
                rls.update(&phi, lcg(&mut s)).unwrap();
                p = naive_step(&p, &phi, lambda);
            }
            let c = rls.covariance();
            prop_assert!((c - p).amax() <= 1e-9 * p.amax(), "{c} vs {p}");
            // Symmetric positive definite by construction.
            prop_assert!(c.symmetric_eigenvalues().min() > 0.0);
        }

        #[test]
        fn bounded_trace_is_respected(seed in any::<u64>(), bound in 1.0f64..100.0) {
            let mut rls = RlsParams::<4> {
                forgetting: 0.9, initial_covariance: 1.0, max_trace: Some(bound), ..Default::default()
            }.check().unwrap();
            let mut s = seed;
            let mut last_error: f64 = 0.3;
            for _ in 0..200 {
                // Only the first direction is excited: the others would wind up.
                let phi = Vector4::new(lcg(&mut s), 0.0, 0.0, 0.0);
                rls.update(&phi, 0.3 * phi[0]).unwrap();
                prop_assert!(rls.trace() <= bound * (1.0 + 1e-12));
                // Noise-free data: the error in the excited direction never grows.
                let error = (rls.estimate()[0] - 0.3).abs();
                prop_assert!(error <= last_error * (1.0 + 1e-12));
                last_error = error;
            }
            let est = rls.estimate();
            // Unexcited directions receive no gain; the excited one still converges (like
            // ordinary LS, ~1/k, once the bound is active).
            prop_assert!(est[1] == 0.0 && est[2] == 0.0 && est[3] == 0.0);
            prop_assert!(last_error < 0.1, "estimate {}", est[0]);
        }
    }

    /// Issue 26: forgetting 0.9 with a zero regressor returned Ok and left P NaN. Every Ok
    /// now leaves a finite covariance; the step that would overflow is an error that leaves
    /// the estimator unchanged.
    #[test]
    fn wind_up_to_overflow_is_refused_at_its_step() {
        let mut rls = RlsParams::<2> { forgetting: 0.9, ..RlsParams::default() }.check().unwrap();
        let zero = Vector2::zeros();
        let mut refused = None;
        for k in 0..10_000 {
            let before = rls.clone();
            match rls.update(&zero, 1.0) {
                Ok(()) => assert!(rls.covariance().iter().all(|p| p.is_finite()), "step {k}"),
                Err(e) => {
                    assert!(matches!(e, EstimationError::NumericalBreakdown { .. }), "{e}");
                    assert_eq!(rls, before);
                    refused = Some(k);
                    break;
                }
            }
        }
        // D = 1e6 / 0.9^k reaches f64::MAX / 2 after about 6600 steps.
        let k = refused.expect("never refused");
        assert!((6000..7000).contains(&k), "{k}");
        // With a trace bound the same data are fine for ever.
        let mut bounded =
            RlsParams::<2> { forgetting: 0.9, max_trace: Some(1e6), ..RlsParams::default() }
                .check()
                .unwrap();
        for _ in 0..10_000 {
            bounded.update(&zero, 1.0).unwrap();
        }
        assert!(bounded.trace() <= 1e6 * (1.0 + 1e-12));
    }

    #[test]
    fn wind_up_without_bound() {
        let mut rls =
            RlsParams::<2> { forgetting: 0.9, initial_covariance: 1.0, ..Default::default() }
                .check()
                .unwrap();
        for _ in 0..100 {
            rls.update(&nalgebra::Vector2::new(1.0, 0.0), 1.0).unwrap();
        }
        // The unexcited direction grows like 0.9^-100 ≈ 3.8e4.
        let p = rls.covariance();
        assert!((p[(1, 1)] - 0.9f64.powi(-100)).abs() < 1e-6 * p[(1, 1)]);
        rls.reset_covariance();
        assert_eq!(rls.covariance(), nalgebra::Matrix2::identity());
    }

    #[test]
    fn forgetting_tracks_a_parameter_change() {
        let mut rls = RlsParams::<2> { forgetting: 0.95, ..Default::default() }.check().unwrap();
        let mut s = 7;
        for k in 0..600 {
            let a = if k < 300 { 1.0 } else { -2.0 };
            let phi = nalgebra::Vector2::new(1.0, lcg(&mut s));
            rls.update(&phi, a + 0.5 * phi[1]).unwrap();
        }
        // Old data keep a weight of 0.95^300 ≈ 2e-7.
        assert!((rls.estimate() - nalgebra::Vector2::new(-2.0, 0.5)).amax() < 1e-5);
    }

    #[test]
    fn rejects_bad_settings_and_data() {
        assert!(matches!(
            RlsParams::<2> { forgetting: 1.5, ..Default::default() }.check(),
            Err(EstimationError::InvalidParameter { name: "forgetting", .. })
        ));
        assert!(matches!(
            RlsParams::<2> { initial_covariance: -1.0, ..Default::default() }.check(),
            Err(EstimationError::InvalidParameter { name: "initial_covariance", .. })
        ));
        let mut rls = RlsParams::<2>::default().check().unwrap();
        let before = rls.clone();
        assert!(matches!(
            rls.update(&nalgebra::Vector2::new(f64::NAN, 1.0), 1.0),
            Err(EstimationError::NonFiniteData { what: "regressor", .. })
        ));
        assert!(matches!(
            rls.update(&nalgebra::Vector2::new(1.0, 1.0), f64::INFINITY),
            Err(EstimationError::NonFiniteData { what: "observation", .. })
        ));
        assert_eq!(rls, before);
        // φᵀPφ overflows: a typed breakdown, state unchanged.
        assert!(matches!(
            rls.update(&nalgebra::Vector2::new(1e200, 1.0), 1.0),
            Err(EstimationError::NumericalBreakdown { .. })
        ));
        assert_eq!(rls, before);
    }
}
