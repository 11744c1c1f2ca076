//! The LuGre model (Canudas de Wit et al. 1995; thesis eq. 3–5 in standard form, SPEC §2).

use crate::check::{non_negative, positive};
use crate::error::{FrictionError, Result};
use crate::static_map::StribeckParams;
use crate::traits::FrictionModel;

/// How the micro-damping `σ1` depends on velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub enum MicroDamping {
    /// Constant `σ1`.
    Constant,
    /// `σ1(v) = σ1 exp(−(v/vd)²)`: damping only near zero velocity. SPEC §2 says this removes
    /// the passivity restriction on `σ2`; it relaxes it by a factor that tends to 0 as
    /// `vd/vs → 0` but not for every `vd` (see [`LuGre::dissipative_viscous_threshold`]).
    VelocityDependent {
        /// The velocity scale `vd` (> 0).
        vd: f64,
    },
}

impl MicroDamping {
    /// `σ1(v)` for the nominal `σ1`: `σ1`, or `σ1 exp(−(v/vd)²)`.
    #[inline]
    pub fn at(self, sigma1: f64, velocity: f64) -> f64 {
        match self {
            MicroDamping::Constant => sigma1,
            MicroDamping::VelocityDependent { vd } => {
                let r = velocity / vd;
                sigma1 * (-r * r).exp()
            }
        }
    }

    /// `dσ1/dv` given `σ1(v)` ([`MicroDamping::at`]): 0, or `−2 v/vd² σ1(v)`.
    #[inline]
    pub(crate) fn slope(self, sigma1_at: f64, velocity: f64) -> f64 {
        match self {
            MicroDamping::Constant => 0.0,
            MicroDamping::VelocityDependent { vd } => -2.0 * velocity / (vd * vd) * sigma1_at,
        }
    }
}

/// `dg/dv` of the Stribeck curve `g(v) = fc + (fs − fc) exp(−|v/vs|^δ)` given `g = g(v)`:
/// `−δ (g − fc) |v/vs|^δ / v` (the exponential is recovered from `g`, so no second `exp`; its
/// cancellation only costs accuracy where the slope is negligible anyway). 0 at `v = 0` and
/// where the curve has saturated to `fc`.
#[inline]
pub(crate) fn stribeck_slope(p: &StribeckParams, velocity: f64, g: f64) -> f64 {
    let excess = g - p.coulomb;
    if excess == 0.0 || velocity == 0.0 {
        return 0.0;
    }
    let r = velocity.abs() / p.stribeck_velocity;
    let e = if p.exponent == 2.0 { r * r } else { r.powf(p.exponent) };
    -p.exponent * excess * e / velocity
}

/// Unchecked LuGre parameters; [`LuGreParams::check`] turns them into a [`LuGre`] model.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct LuGreParams {
    /// Bristle stiffness `σ0`, > 0.
    pub sigma0: f64,
    /// Micro-damping `σ1`, ≥ 0.
    pub sigma1: f64,
    /// Viscous coefficient `σ2` (thesis §2.3.2, the third term of `F = σ0 z + σ1 ż + σ2 v`),
    /// ≥ 0. The same physical parameter as `fv` of the Coulomb–viscous map (thesis §5.2), the
    /// Stribeck map and Dahl (thesis eq. 2), so it has the same name, `viscous`, in every
    /// model, fit and config; the former name `sigma2` is still accepted on input.
    #[cfg_attr(feature = "serde", serde(alias = "sigma2"))]
    pub viscous: f64,
    /// Coulomb level `fc`, > 0.
    pub coulomb: f64,
    /// Stiction (break-away) level `fs ≥ fc`.
    pub stiction: f64,
    /// Stribeck velocity `vs`, > 0.
    pub stribeck_velocity: f64,
    /// Velocity dependence of `σ1`.
    pub micro_damping: MicroDamping,
}

impl LuGreParams {
    /// The parameters of Canudas de Wit, Olsson, Åström and Lischinsky (1995) used by the
    /// golden experiments of SPEC §2.1 (unit mass, SI units).
    pub fn canudas_1995() -> Self {
        Self {
            sigma0: 1e5,
            sigma1: 1e5_f64.sqrt(),
            viscous: 0.4,
            coulomb: 1.0,
            stiction: 1.5,
            stribeck_velocity: 1e-3,
            micro_damping: MicroDamping::Constant,
        }
    }

    /// Validates the parameters. A set that violates the passivity condition is accepted; ask
    /// [`LuGre::is_dissipative`].
    ///
    /// # Errors
    /// [`FrictionError::InvalidParameter`] naming the first bad field.
    pub fn check(self) -> Result<LuGre> {
        const M: &str = "LuGre";
        positive(M, "sigma0", self.sigma0)?;
        non_negative(M, "sigma1", self.sigma1)?;
        non_negative(M, "viscous", self.viscous)?;
        let stribeck = StribeckParams {
            coulomb: self.coulomb,
            stiction: self.stiction,
            stribeck_velocity: self.stribeck_velocity,
            exponent: 2.0,
            viscous: 0.0,
        }
        .check()
        .map_err(|e| match e {
            FrictionError::InvalidParameter { name, value, reason, .. } => {
                FrictionError::InvalidParameter { model: M, name, value, reason }
            }
        })?;
        if let MicroDamping::VelocityDependent { vd } = self.micro_damping {
            positive(M, "vd", vd)?;
        }
        Ok(LuGre { p: self, stribeck })
    }
}

/// The LuGre model: `ż = v − σ0 |v| z / g(v)`, `F = σ0 z + σ1(v) ż + σ2 v`,
/// `g(v) = fc + (fs − fc) exp(−(v/vs)²)`.
///
/// The state is the bristle deflection `z`; with `|z(0)| ≤ fs/σ0` it stays in that bound.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LuGre {
    p: LuGreParams,
    stribeck: crate::static_map::Stribeck,
}

impl LuGre {
    /// The model with [`LuGreParams::canudas_1995`], which is known to be valid (a test checks
    /// that it equals the checked set).
    pub fn canudas_1995() -> Self {
        let p = LuGreParams::canudas_1995();
        let stribeck = crate::static_map::Stribeck::from_valid(StribeckParams {
            coulomb: p.coulomb,
            stiction: p.stiction,
            stribeck_velocity: p.stribeck_velocity,
            exponent: 2.0,
            viscous: 0.0,
        });
        Self { p, stribeck }
    }

    /// The validated parameters.
    pub fn params(&self) -> &LuGreParams {
        &self.p
    }

    /// The Stribeck curve `g(v)` (without the viscous term).
    #[inline]
    pub fn stribeck_curve(&self, velocity: f64) -> f64 {
        self.stribeck.curve(velocity)
    }

    /// The coefficients at one velocity, for a step with it held.
    #[inline]
    fn held(&self, velocity: f64) -> HeldVelocity {
        HeldVelocity {
            sigma0: self.p.sigma0,
            sigma1: self.micro_damping(velocity),
            viscous: self.p.viscous,
            g: self.stribeck_curve(velocity),
        }
    }

    /// The micro-damping `σ1(v)`.
    #[inline]
    pub fn micro_damping(&self, velocity: f64) -> f64 {
        self.p.micro_damping.at(self.p.sigma1, velocity)
    }

    /// The smallest viscous coefficient `σ2` for which [`LuGre::is_dissipative`] holds.
    ///
    /// Constant `σ1`: `σ1 (fs − fc)/fc` (SPEC §2). Velocity-dependent `σ1(v)`: that bound times
    /// `max_v e^{−(v/vd)²}(1 − e^{−(v/vs)²}) = (ρ/(1+ρ))^ρ /(1+ρ)`, `ρ = vs²/vd²`, which tends
    /// to 0 as `vd/vs → 0` (the restriction disappears) and to 1 as `vd → ∞`.
    pub fn dissipative_viscous_threshold(&self) -> f64 {
        dissipative_viscous_threshold(
            self.p.sigma1,
            self.p.coulomb,
            self.p.stiction,
            2.0,
            self.p.stribeck_velocity,
            self.p.micro_damping,
        )
    }

    /// Whether the map `v ↦ F` is dissipative, `∫₀ᵀ F v dt ≥ −σ0 z(0)²/2` for every velocity
    /// signal, by a sufficient condition: `σ2 ≥` [`LuGre::dissipative_viscous_threshold`].
    ///
    /// Why: with `V = σ0 z²/2`, `F v = dV/dt + Q` and, writing `w = σ0 z sgn(v)/g(v)`,
    /// `Q = g|v| w² + v² (σ1(v)(1 − w) + σ2)`. The bristle bound gives `w ≤ fs/g(v)`, so
    /// `Q ≥ 0` whenever `σ2 ≥ σ1(v)(fs − g(v))/g(v)` for all `v`; bounding that supremum gives
    /// the threshold. For constant `σ1` this is the SPEC §2 condition `σ2 > σ1 (fs − fc)/fc`
    /// (equality suffices too). Velocity-dependent damping relaxes it but does not remove it
    /// for every `vd`: with `σ2 = 0` and a large `vd` the model can generate energy (see the
    /// crate's tests). The condition is sufficient, not necessary.
    pub fn is_dissipative(&self) -> bool {
        self.p.viscous >= self.dissipative_viscous_threshold()
    }
}

/// See [`LuGre::dissipative_viscous_threshold`]; `exponent` is the Stribeck exponent. The
/// closed-form relaxation for velocity-dependent damping is derived for exponent 2; other
/// exponents fall back to the constant-`σ1` bound, which is always sufficient.
pub(crate) fn dissipative_viscous_threshold(
    sigma1: f64,
    coulomb: f64,
    stiction: f64,
    exponent: f64,
    stribeck_velocity: f64,
    micro_damping: MicroDamping,
) -> f64 {
    let constant = sigma1 * (stiction - coulomb) / coulomb;
    match micro_damping {
        MicroDamping::VelocityDependent { vd } if exponent == 2.0 => {
            let rho = (stribeck_velocity / vd).powi(2);
            constant * (rho / (1.0 + rho)).powf(rho) / (1.0 + rho)
        }
        _ => constant,
    }
}

impl FrictionModel for LuGre {
    #[inline]
    fn force(&self, velocity: f64, state: f64) -> f64 {
        self.force_and_rate(velocity, state).0
    }

    /// One Stribeck curve for both.
    #[inline]
    fn force_and_rate(&self, velocity: f64, state: f64) -> (f64, f64) {
        self.held(velocity).force_and_rate(velocity, state)
    }

    /// Closed form from one Stribeck curve (`dg/dv` from `g`).
    #[inline]
    fn linearise(&self, velocity: f64, state: f64) -> ((f64, f64), Option<[[f64; 2]; 2]>) {
        let held = self.held(velocity);
        let dg = stribeck_slope(self.stribeck.params(), velocity, held.g);
        let dsigma1 = self.p.micro_damping.slope(held.sigma1, velocity);
        held.linearise(velocity, state, dg, dsigma1)
    }

    #[inline]
    fn state_derivative(&self, velocity: f64, state: f64) -> f64 {
        velocity - self.p.sigma0 * velocity.abs() * state / self.stribeck_curve(velocity)
    }

    #[inline]
    fn advance(&self, velocity: f64, state: f64, dt: f64) -> f64 {
        crate::bristle::advance_exact(
            velocity,
            state,
            dt,
            self.p.sigma0,
            self.stribeck_curve(velocity),
        )
    }

    fn steady_state(&self, velocity: f64) -> f64 {
        crate::bristle::sgn(velocity) * self.stribeck_curve(velocity) / self.p.sigma0
    }

    #[inline]
    fn advance_with_force(&self, velocity: f64, state: f64, dt: f64) -> (f64, f64) {
        self.held(velocity).advance_with_force(velocity, state, dt)
    }

    /// Closed form: `F̄ = σ0 z̄ + σ1(v) (z(dt) − z(0))/dt + σ2 v` with `z̄` the mean of the
    /// exact relaxation.
    #[inline]
    fn advance_with_mean_force(&self, velocity: f64, state: f64, dt: f64) -> (f64, f64) {
        self.held(velocity).advance_with_mean_force(velocity, state, dt)
    }

    fn is_dynamic(&self) -> bool {
        true
    }
}

/// A LuGre contact's coefficients at one held velocity `v`: `σ0`, `σ1(v)`, `σ2` and `g(v)`
/// (shared by [`LuGre`] and [`crate::AsymmetricLuGre`], which differ only in where these come
/// from).
#[derive(Debug, Clone, Copy)]
pub(crate) struct HeldVelocity {
    pub sigma0: f64,
    pub sigma1: f64,
    pub viscous: f64,
    pub g: f64,
}

impl HeldVelocity {
    /// `(F, ż)` at `(v, z)`: `ż = v − σ0|v| z/g`, `F = σ0 z + σ1 ż + σ2 v` (the arithmetic of
    /// the models' `force` and `state_derivative`).
    #[inline]
    pub fn force_and_rate(self, velocity: f64, state: f64) -> (f64, f64) {
        let zdot = velocity - self.sigma0 * velocity.abs() * state / self.g;
        (self.sigma0 * state + self.sigma1 * zdot + self.viscous * velocity, zdot)
    }

    /// [`HeldVelocity::force_and_rate`] and its Jacobian in `(v, z)` given `dg/dv` and
    /// `dσ1/dv`. The model is affine in `z`: `∂ż/∂z = −σ0|v|/g`, `∂F/∂z = σ0 + σ1 ∂ż/∂z`;
    /// `∂ż/∂v = 1 − σ0 z (sgn v − |v| g'/g)/g`, `∂F/∂v = σ1' ż + σ1 ∂ż/∂v + σ2` (`sgn 0` taken
    /// as 1: the side of `v > 0`).
    #[inline]
    pub fn linearise(
        self,
        velocity: f64,
        state: f64,
        dg: f64,
        dsigma1: f64,
    ) -> ((f64, f64), Option<[[f64; 2]; 2]>) {
        let (force, zdot) = self.force_and_rate(velocity, state);
        let side = if velocity < 0.0 { -1.0 } else { 1.0 };
        // One division for the derivatives (their rounding only feeds a stiffness estimate).
        let inv_g = 1.0 / self.g;
        let dzdot_dz = -self.sigma0 * velocity.abs() * inv_g;
        let dzdot_dv = 1.0 - self.sigma0 * state * inv_g * (side - velocity.abs() * dg * inv_g);
        let dforce_dv = dsigma1 * zdot + self.sigma1 * dzdot_dv + self.viscous;
        let dforce_dz = self.sigma0 + self.sigma1 * dzdot_dz;
        ((force, zdot), Some([[dforce_dv, dforce_dz], [dzdot_dv, dzdot_dz]]))
    }

    /// The exact bristle update and the force at its end (see
    /// [`FrictionModel::advance_with_force`]).
    #[inline]
    pub fn advance_with_force(self, velocity: f64, state: f64, dt: f64) -> (f64, f64) {
        let rate = self.sigma0 * velocity.abs() / self.g;
        let target = self.g * crate::bristle::sgn(velocity) / self.sigma0;
        let next = crate::bristle::relax(state, target, rate * dt);
        let zdot = velocity - rate * next;
        (next, self.sigma0 * next + self.sigma1 * zdot + self.viscous * velocity)
    }

    /// The exact bristle update and the mean force over the step (see
    /// [`FrictionModel::advance_with_mean_force`]).
    #[inline]
    pub fn advance_with_mean_force(self, velocity: f64, state: f64, dt: f64) -> (f64, f64) {
        let rate = self.sigma0 * velocity.abs() / self.g;
        let target = self.g * crate::bristle::sgn(velocity) / self.sigma0;
        let (next, mean) = crate::bristle::relax_with_mean(state, target, rate * dt);
        let mean_rate = if dt > 0.0 { (next - state) / dt } else { velocity - rate * state };
        (next, self.sigma0 * mean + self.sigma1 * mean_rate + self.viscous * velocity)
    }
}
