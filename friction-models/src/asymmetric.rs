//! LuGre with direction-dependent Stribeck curves and viscous terms (the virtual lab's plant
//! friction, SPEC §5.2).

use crate::bristle::{advance_exact, sgn};
use crate::check::{non_negative, positive};
use crate::error::{FrictionError, Result};
use crate::lugre::{MicroDamping, dissipative_viscous_threshold, stribeck_slope};
use crate::static_map::{Stribeck, StribeckParams};
use crate::traits::FrictionModel;

/// Unchecked parameters of [`AsymmetricLuGre`].
///
/// The bristle (`σ0`, `σ1`) is shared by both directions so that the force stays continuous
/// when the velocity reverses; the Stribeck curve (`fc`, `fs`, `vs`, exponent) and the viscous
/// term (`σ2`, the Stribeck map's `viscous` field) are given per direction, as positive levels.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct AsymmetricLuGreParams {
    /// Bristle stiffness `σ0`, > 0.
    pub sigma0: f64,
    /// Micro-damping `σ1`, ≥ 0.
    pub sigma1: f64,
    /// Velocity dependence of `σ1`.
    pub micro_damping: MicroDamping,
    /// Stribeck curve and viscous coefficient `σ2⁺` for `v > 0`.
    pub positive: StribeckParams,
    /// Stribeck curve and viscous coefficient `σ2⁻` for `v < 0`.
    pub negative: StribeckParams,
}

impl AsymmetricLuGreParams {
    /// Validates the parameters. Field names in errors carry the direction, e.g.
    /// `negative.stiction`.
    ///
    /// # Errors
    /// [`FrictionError::InvalidParameter`] naming the first bad field.
    pub fn check(self) -> Result<AsymmetricLuGre> {
        const M: &str = "AsymmetricLuGre";
        positive(M, "sigma0", self.sigma0)?;
        non_negative(M, "sigma1", self.sigma1)?;
        if let MicroDamping::VelocityDependent { vd } = self.micro_damping {
            positive(M, "vd", vd)?;
        }
        let positive_curve = self.positive.check().map_err(|e| rename(&e, true))?;
        let negative_curve = self.negative.check().map_err(|e| rename(&e, false))?;
        Ok(AsymmetricLuGre { p: self, positive: positive_curve, negative: negative_curve })
    }
}

fn rename(error: &FrictionError, is_positive: bool) -> FrictionError {
    match error {
        &FrictionError::InvalidParameter { name, value, reason, .. } => {
            let name = match (is_positive, name) {
                (true, "coulomb") => "positive.coulomb",
                (true, "stiction") => "positive.stiction",
                (true, "stribeck_velocity") => "positive.stribeck_velocity",
                (true, "exponent") => "positive.exponent",
                (true, "viscous") => "positive.viscous",
                (false, "coulomb") => "negative.coulomb",
                (false, "stiction") => "negative.stiction",
                (false, "stribeck_velocity") => "negative.stribeck_velocity",
                (false, "exponent") => "negative.exponent",
                (false, "viscous") => "negative.viscous",
                (_, other) => other,
            };
            FrictionError::InvalidParameter { model: "AsymmetricLuGre", name, value, reason }
        }
    }
}

/// LuGre friction with direction-dependent levels:
/// `ż = v − σ0 |v| z / g±(v)`, `F = σ0 z + σ1(v) ż + σ2± v`, with `g⁺`, `σ2⁺` for `v > 0` and
/// `g⁻`, `σ2⁻` for `v < 0` (SPEC §2 per direction).
///
/// With `−fs⁻/σ0 ≤ z(0) ≤ fs⁺/σ0` the bristle stays in that interval. The steady state at a
/// constant velocity is the direction's static map `g±(v) sgn(v) + σ2± v`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AsymmetricLuGre {
    p: AsymmetricLuGreParams,
    positive: Stribeck,
    negative: Stribeck,
}

impl AsymmetricLuGre {
    /// The validated parameters.
    pub fn params(&self) -> &AsymmetricLuGreParams {
        &self.p
    }

    #[inline]
    fn side(&self, velocity: f64) -> &Stribeck {
        if velocity < 0.0 { &self.negative } else { &self.positive }
    }

    /// The Stribeck curve `g±(v)` of the direction of `velocity`.
    #[inline]
    pub fn stribeck_curve(&self, velocity: f64) -> f64 {
        self.side(velocity).curve(velocity)
    }

    /// The coefficients of the direction of `velocity`, for a step with it held.
    #[inline]
    fn held(&self, velocity: f64) -> crate::lugre::HeldVelocity {
        let side = self.side(velocity);
        crate::lugre::HeldVelocity {
            sigma0: self.p.sigma0,
            sigma1: self.micro_damping(velocity),
            viscous: side.params().viscous,
            g: side.curve(velocity),
        }
    }

    /// The micro-damping `σ1(v)`.
    #[inline]
    pub fn micro_damping(&self, velocity: f64) -> f64 {
        self.p.micro_damping.at(self.p.sigma1, velocity)
    }

    /// Whether both directions satisfy the sufficient passivity condition of
    /// [`crate::LuGre::is_dissipative`].
    pub fn is_dissipative(&self) -> bool {
        [&self.p.positive, &self.p.negative].iter().all(|d| {
            d.viscous
                >= dissipative_viscous_threshold(
                    self.p.sigma1,
                    d.coulomb,
                    d.stiction,
                    d.exponent,
                    d.stribeck_velocity,
                    self.p.micro_damping,
                )
        })
    }
}

impl FrictionModel for AsymmetricLuGre {
    #[inline]
    fn force(&self, velocity: f64, state: f64) -> f64 {
        self.force_and_rate(velocity, state).0
    }

    /// One Stribeck curve for both.
    #[inline]
    fn force_and_rate(&self, velocity: f64, state: f64) -> (f64, f64) {
        self.held(velocity).force_and_rate(velocity, state)
    }

    /// Closed form from one Stribeck curve, as [`crate::LuGre`]'s.
    #[inline]
    fn linearise(&self, velocity: f64, state: f64) -> ((f64, f64), Option<[[f64; 2]; 2]>) {
        let held = self.held(velocity);
        let dg = stribeck_slope(self.side(velocity).params(), velocity, held.g);
        let dsigma1 = self.p.micro_damping.slope(held.sigma1, velocity);
        held.linearise(velocity, state, dg, dsigma1)
    }

    #[inline]
    fn state_derivative(&self, velocity: f64, state: f64) -> f64 {
        velocity - self.p.sigma0 * velocity.abs() * state / self.stribeck_curve(velocity)
    }

    #[inline]
    fn advance(&self, velocity: f64, state: f64, dt: f64) -> f64 {
        advance_exact(velocity, state, dt, self.p.sigma0, self.stribeck_curve(velocity))
    }

    fn steady_state(&self, velocity: f64) -> f64 {
        sgn(velocity) * self.stribeck_curve(velocity) / self.p.sigma0
    }

    #[inline]
    fn advance_with_force(&self, velocity: f64, state: f64, dt: f64) -> (f64, f64) {
        self.held(velocity).advance_with_force(velocity, state, dt)
    }

    /// Closed form, as [`crate::LuGre`]'s, with the direction's curve and `σ2`.
    #[inline]
    fn advance_with_mean_force(&self, velocity: f64, state: f64, dt: f64) -> (f64, f64) {
        self.held(velocity).advance_with_mean_force(velocity, state, dt)
    }

    fn is_dynamic(&self) -> bool {
        true
    }
}
