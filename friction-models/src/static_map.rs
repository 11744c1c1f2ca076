//! Static friction maps (SPEC §2, thesis §2.2).

use crate::bristle::sgn;
use crate::check::{non_negative, positive};
use crate::error::{FrictionError, Result};
use crate::traits::StaticFriction;

/// Unchecked Coulomb + viscous parameters, `F = fc sgn(v) + fv v`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct CoulombViscousParams {
    /// Coulomb level `fc`, ≥ 0 (0 gives pure viscous friction).
    pub coulomb: f64,
    /// Viscous coefficient `fv`, ≥ 0 (0 gives pure Coulomb friction).
    pub viscous: f64,
}

impl CoulombViscousParams {
    /// Pure Coulomb friction `F = fc sgn(v)`.
    pub fn coulomb_only(coulomb: f64) -> Self {
        Self { coulomb, viscous: 0.0 }
    }

    /// Pure viscous friction `F = fv v`.
    pub fn viscous_only(viscous: f64) -> Self {
        Self { coulomb: 0.0, viscous }
    }

    /// Validates the parameters.
    ///
    /// # Errors
    /// [`FrictionError::InvalidParameter`] naming the first bad field.
    pub fn check(self) -> Result<CoulombViscous> {
        non_negative("CoulombViscous", "coulomb", self.coulomb)?;
        non_negative("CoulombViscous", "viscous", self.viscous)?;
        Ok(CoulombViscous { p: self })
    }
}

/// `F = fc sgn(v) + fv v` with `sgn(0) = 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoulombViscous {
    p: CoulombViscousParams,
}

impl CoulombViscous {
    /// The validated parameters.
    pub fn params(&self) -> &CoulombViscousParams {
        &self.p
    }
}

crate::traits::memoryless_friction_model!(CoulombViscous);

/// Unchecked Stribeck parameters,
/// `F = g(v) sgn(v) + fv v`, `g(v) = fc + (fs − fc) exp(−|v/vs|^δ)`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct StribeckParams {
    /// Coulomb level `fc`, > 0.
    pub coulomb: f64,
    /// Stiction level `fs ≥ fc`.
    pub stiction: f64,
    /// Stribeck velocity `vs`, > 0.
    pub stribeck_velocity: f64,
    /// Stribeck exponent `δ` (2 in SPEC §2), > 0.
    pub exponent: f64,
    /// Viscous coefficient `fv`, ≥ 0.
    pub viscous: f64,
}

impl StribeckParams {
    /// Validates the parameters.
    ///
    /// # Errors
    /// [`FrictionError::InvalidParameter`] naming the first bad field.
    pub fn check(self) -> Result<Stribeck> {
        const M: &str = "Stribeck";
        positive(M, "coulomb", self.coulomb)?;
        positive(M, "stiction", self.stiction)?;
        if self.stiction < self.coulomb {
            return Err(FrictionError::InvalidParameter {
                model: M,
                name: "stiction",
                value: self.stiction,
                reason: "must be at least the Coulomb level",
            });
        }
        positive(M, "stribeck_velocity", self.stribeck_velocity)?;
        positive(M, "exponent", self.exponent)?;
        non_negative(M, "viscous", self.viscous)?;
        Ok(Stribeck::from_valid(self))
    }
}

/// Stiction with the Stribeck curve: `F = g(v) sgn(v) + fv v`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stribeck {
    p: StribeckParams,
    /// `1/vs`: the curve is evaluated every step, a multiplication is cheaper than a division.
    inverse_stribeck_velocity: f64,
    /// `|v/vs|^δ` beyond which `(fs − fc) e^{−|v/vs|^δ}` is below half an ulp of `fc`, so
    /// that `g(v)` rounds to `fc` and [`Stribeck::curve`] skips the `exp` call (see
    /// [`crate::bristle::SATURATED_EXPONENT`]).
    saturated_exponent: f64,
}

impl Stribeck {
    /// For parameter sets known to be valid at compile time (crate presets).
    pub(crate) fn from_valid(p: StribeckParams) -> Self {
        // e^{−e} (fs − fc) < 2⁻⁵⁴ fc ≤ ulp(fc)/2 once e > 54 ln 2 + ln((fs − fc)/fc); never
        // below SATURATED_EXPONENT, and infinite (never skip) for a non-finite ratio.
        let ratio = (p.stiction - p.coulomb) / p.coulomb;
        let extra = if ratio > 1.0 { ratio.ln() } else { 0.0 };
        let saturated_exponent = crate::bristle::SATURATED_EXPONENT + extra;
        Self {
            p,
            inverse_stribeck_velocity: 1.0 / p.stribeck_velocity,
            saturated_exponent: if saturated_exponent.is_finite() {
                saturated_exponent
            } else {
                f64::INFINITY
            },
        }
    }

    /// The validated parameters.
    pub fn params(&self) -> &StribeckParams {
        &self.p
    }

    /// The Stribeck curve `g(v) = fc + (fs − fc) exp(−|v/vs|^δ)`.
    #[inline]
    pub fn curve(&self, velocity: f64) -> f64 {
        let r = (velocity * self.inverse_stribeck_velocity).abs();
        // The default exponent 2 avoids `powf` in the inner loop.
        let e = if self.p.exponent == 2.0 { r * r } else { r.powf(self.p.exponent) };
        if e > self.saturated_exponent {
            // Far above the Stribeck velocity: exactly what the formula rounds to.
            return self.p.coulomb;
        }
        self.p.coulomb + (self.p.stiction - self.p.coulomb) * (-e).exp()
    }
}

impl StaticFriction for CoulombViscous {
    #[inline]
    fn static_force(&self, velocity: f64) -> f64 {
        self.p.coulomb * sgn(velocity) + self.p.viscous * velocity
    }
    #[inline]
    fn level(&self, _velocity: f64) -> f64 {
        self.p.coulomb
    }
    #[inline]
    fn viscous_force(&self, velocity: f64) -> f64 {
        self.p.viscous * velocity
    }
    fn breakaway_force(&self, _direction: f64) -> f64 {
        self.p.coulomb
    }
}

crate::traits::memoryless_friction_model!(Stribeck);

impl StaticFriction for Stribeck {
    #[inline]
    fn static_force(&self, velocity: f64) -> f64 {
        self.curve(velocity) * sgn(velocity) + self.p.viscous * velocity
    }
    #[inline]
    fn level(&self, velocity: f64) -> f64 {
        self.curve(velocity)
    }
    #[inline]
    fn viscous_force(&self, velocity: f64) -> f64 {
        self.p.viscous * velocity
    }
    fn breakaway_force(&self, _direction: f64) -> f64 {
        self.p.stiction
    }
}
