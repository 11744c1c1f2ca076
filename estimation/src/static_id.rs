//! Identification of the static Coulomb + viscous map (thesis §5.2, SPEC §4.2).
//!
//! `F = fc sgn(φ̇) + fv φ̇` is linear in `(fc, fv)` with regressor `(sgn φ̇, φ̇)`. Friction need
//! not be symmetric, so one RLS runs on positive and one on negative velocities; a third runs
//! on all samples and gives the symmetric fit. Samples with `|φ̇|` below the dead band (SPEC:
//! 0.01 rad/s) are left out: near zero velocity the map is discontinuous, the friction
//! estimate is dominated by the bristle/low-pass transient, and the measured velocity is least
//! reliable.

use friction_models::{CoulombViscous, CoulombViscousParams, Directional};
use nalgebra::Vector2;

use crate::error::{EstimationError, Result, finite_data};
use crate::rls::{RecursiveEstimator, Rls, RlsParams};

/// The SPEC §4.2 dead band, rad/s.
pub const DEFAULT_DEAD_BAND: f64 = 0.01;

/// Coulomb level and viscous coefficient of one direction.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct CoulombViscousEstimate {
    /// Coulomb level `fc` (a magnitude: for negative velocities the force is `−fc + fv φ̇`).
    pub coulomb: f64,
    /// Viscous coefficient `fv`.
    pub viscous: f64,
    /// Samples that went into the estimate.
    pub samples: usize,
}

impl CoulombViscousEstimate {
    /// The estimate as the model's parameters (the sample count dropped).
    pub fn params(&self) -> CoulombViscousParams {
        CoulombViscousParams { coulomb: self.coulomb, viscous: self.viscous }
    }

    /// The estimate as a checked model `fc sgn(v) + fv v`.
    ///
    /// # Errors
    /// [`EstimationError::Friction`] when the data gave a non-physical (negative or
    /// non-finite) level or coefficient.
    pub fn model(&self) -> Result<CoulombViscous> {
        Ok(self.params().check()?)
    }
}

impl From<CoulombViscousEstimate> for CoulombViscousParams {
    fn from(estimate: CoulombViscousEstimate) -> Self {
        estimate.params()
    }
}

/// The result of [`StaticIdentifier`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct StaticEstimate {
    /// Fit on `φ̇ > dead band`.
    pub positive: CoulombViscousEstimate,
    /// Fit on `φ̇ < −dead band`.
    pub negative: CoulombViscousEstimate,
    /// One fit on all samples outside the dead band (the symmetric model).
    pub symmetric: CoulombViscousEstimate,
}

impl StaticEstimate {
    /// The four-parameter map as a model: a [`Directional`] pair of Coulomb + viscous maps
    /// (the `lab-static` compensator's map, without the dead band).
    ///
    /// ```
    /// use estimation::friction_models::StaticFriction;
    /// use estimation::{CoulombViscousEstimate, StaticEstimate};
    ///
    /// let side = |coulomb, viscous| CoulombViscousEstimate { coulomb, viscous, samples: 100 };
    /// let estimate = StaticEstimate {
    ///     positive: side(0.1, 0.04),
    ///     negative: side(0.12, 0.05),
    ///     symmetric: side(0.11, 0.045),
    /// };
    /// let model = estimate.model()?;
    /// assert_eq!(model.static_force(0.5), estimate.force(0.5, 0.01));
    /// assert_eq!(model.static_force(-0.5), estimate.force(-0.5, 0.01));
    /// # Ok::<(), estimation::EstimationError>(())
    /// ```
    ///
    /// # Errors
    /// [`EstimationError::Friction`] for a non-physical estimate.
    pub fn model(&self) -> Result<Directional<CoulombViscous>> {
        Ok(Directional::new(self.positive.model()?, self.negative.model()?))
    }

    /// The symmetric fit as a model.
    ///
    /// # Errors
    /// [`EstimationError::Friction`] for a non-physical estimate.
    pub fn symmetric_model(&self) -> Result<CoulombViscous> {
        self.symmetric.model()
    }

    /// The friction the four-parameter map predicts at `velocity` (0 inside `dead_band`, the
    /// compensator convention of SPEC §3.2).
    pub fn force(&self, velocity: f64, dead_band: f64) -> f64 {
        if velocity > dead_band {
            self.positive.coulomb + self.positive.viscous * velocity
        } else if velocity < -dead_band {
            -self.negative.coulomb + self.negative.viscous * velocity
        } else {
            0.0
        }
    }
}

/// Recursive identification of the static map, fed `(φ̇, F̂)` pairs.
///
/// ```
/// use estimation::{RecursiveEstimator, StaticIdentifier};
///
/// let mut id = StaticIdentifier::new(0.01)?;
/// for k in -100..=100 {
///     let v = f64::from(k) * 0.02;
///     let f = if v > 0.0 { 0.1 + 0.04 * v } else { -0.12 + 0.05 * v };
///     id.update(&v, f)?;
/// }
/// let est = id.estimate();
/// assert!((est.positive.coulomb - 0.1).abs() < 1e-9);
/// assert!((est.negative.viscous - 0.05).abs() < 1e-9);
/// # Ok::<(), estimation::EstimationError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct StaticIdentifier {
    positive: Rls<2>,
    negative: Rls<2>,
    symmetric: Rls<2>,
    dead_band: f64,
}

impl StaticIdentifier {
    /// Ordinary least squares (`λ = 1`, `P(0) = 1e8 I`) with the given dead band.
    ///
    /// # Errors
    /// [`EstimationError::InvalidParameter`] for a negative or non-finite dead band.
    pub fn new(dead_band: f64) -> Result<Self> {
        Self::with_rls(dead_band, RlsParams { initial_covariance: 1e8, ..Default::default() })
    }

    /// With explicit RLS settings (e.g. forgetting for slowly varying friction).
    ///
    /// # Errors
    /// [`EstimationError::InvalidParameter`] for a bad dead band or RLS setting.
    pub fn with_rls(dead_band: f64, rls: RlsParams<2>) -> Result<Self> {
        if !(dead_band.is_finite() && dead_band >= 0.0) {
            return Err(EstimationError::InvalidParameter {
                name: "dead_band",
                value: dead_band,
                reason: "must be finite and non-negative",
            });
        }
        let r = rls.check()?;
        Ok(Self { positive: r.clone(), negative: r.clone(), symmetric: r, dead_band })
    }

    /// The dead band.
    pub fn dead_band(&self) -> f64 {
        self.dead_band
    }

    /// The estimate, or [`EstimationError::InsufficientData`] unless each direction has at
    /// least two samples (two parameters per direction).
    ///
    /// # Errors
    /// See above.
    pub fn try_estimate(&self) -> Result<StaticEstimate> {
        let got = self.positive.samples().min(self.negative.samples());
        if got < 2 {
            return Err(EstimationError::InsufficientData {
                what: "static friction map (per direction)",
                needed: 2,
                got,
            });
        }
        Ok(self.estimate())
    }
}

fn unpack(r: &Rls<2>) -> CoulombViscousEstimate {
    let p = r.estimate();
    // With regressor (sgn v, v) the first parameter is the Coulomb magnitude in both
    // directions.
    CoulombViscousEstimate { coulomb: p[0], viscous: p[1], samples: r.samples() }
}

impl RecursiveEstimator for StaticIdentifier {
    /// The arm velocity `φ̇`.
    type Regressor = f64;
    type Param = StaticEstimate;

    /// Feeds one `(φ̇, F̂)` pair; samples inside the dead band are ignored.
    fn update(&mut self, velocity: &f64, force: f64) -> Result<()> {
        let v = finite_data("velocity", *velocity)?;
        finite_data("friction estimate", force)?;
        if v.abs() <= self.dead_band {
            return Ok(());
        }
        let phi = Vector2::new(v.signum(), v);
        if v > 0.0 {
            self.positive.update(&phi, force)?;
        } else {
            self.negative.update(&phi, force)?;
        }
        self.symmetric.update(&phi, force)
    }

    fn estimate(&self) -> StaticEstimate {
        StaticEstimate {
            positive: unpack(&self.positive),
            negative: unpack(&self.negative),
            symmetric: unpack(&self.symmetric),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig {
            rng_seed: proptest::test_runner::RngSeed::Fixed(2004),
            ..ProptestConfig::with_cases(64)
        })]

        #[test]
        fn recovers_asymmetric_map(
            fcp in 0.01f64..1.0, fvp in 0.0f64..0.5, fcn in 0.01f64..1.0, fvn in 0.0f64..0.5,
        ) {
            let mut id = StaticIdentifier::new(0.01).unwrap();
            for k in 0..400 {
                let v = 2.0 * (f64::from(k) * 0.37).sin();
                let f = if v > 0.0 { fcp + fvp * v } else if v < 0.0 { -fcn + fvn * v } else { 0.0 };
                id.update(&v, f).unwrap();
            }
            let e = id.try_estimate().unwrap();
            prop_assert!((e.positive.coulomb - fcp).abs() < 1e-9);
            prop_assert!((e.positive.viscous - fvp).abs() < 1e-9);
            prop_assert!((e.negative.coulomb - fcn).abs() < 1e-9);
            prop_assert!((e.negative.viscous - fvn).abs() < 1e-9);
            prop_assert!(e.positive.samples + e.negative.samples == e.symmetric.samples);
            // The map reproduces the data outside the dead band.
            prop_assert!((e.force(0.5, 0.01) - (fcp + 0.5 * fvp)).abs() < 1e-9);
        }
    }

    #[test]
    fn dead_band_is_left_out_and_symmetric_fit() {
        let mut id = StaticIdentifier::new(0.01).unwrap();
        for k in -50..=50 {
            let v = f64::from(k) * 0.01;
            // Garbage inside the dead band must not matter.
            let f = if v.abs() <= 0.01 { 99.0 } else { 0.2 * v.signum() + 0.03 * v };
            id.update(&v, f).unwrap();
        }
        let e = id.try_estimate().unwrap();
        assert!((e.symmetric.coulomb - 0.2).abs() < 1e-9);
        assert!((e.symmetric.viscous - 0.03).abs() < 1e-9);
        assert_eq!(e.symmetric.samples, 98);
        assert_eq!(e.force(0.005, 0.01), 0.0);
    }

    #[test]
    fn insufficient_data_and_bad_input() {
        let mut id = StaticIdentifier::new(0.01).unwrap();
        id.update(&0.5, 0.1).unwrap();
        assert!(matches!(id.try_estimate(), Err(EstimationError::InsufficientData { .. })));
        assert!(id.update(&f64::NAN, 0.1).is_err());
        assert!(StaticIdentifier::new(-1.0).is_err());
    }
}
