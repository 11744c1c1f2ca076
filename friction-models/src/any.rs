//! One enum over every model, for configurations that pick the model at run time.

use crate::asymmetric::AsymmetricLuGre;
use crate::dahl::Dahl;
use crate::directional::Directional;
use crate::filtered::Filtered;
use crate::karnopp::Karnopp;
use crate::lugre::LuGre;
use crate::regularised::Regularised;
use crate::static_map::{CoulombViscous, Stribeck};
use crate::traits::{FrictionModel, NoFriction};

/// Every friction model of the crate behind one type. It implements [`FrictionModel`] by a
/// `match`, so a scenario chosen at run time still runs a monomorphic inner loop without `dyn`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum AnyFriction {
    /// No friction.
    None(NoFriction),
    /// Coulomb, viscous, or Coulomb + viscous.
    CoulombViscous(CoulombViscous),
    /// Stiction with the Stribeck curve.
    Stribeck(Stribeck),
    /// Smooth Coulomb + viscous.
    SmoothCoulombViscous(Regularised<CoulombViscous>),
    /// Smooth Stribeck map.
    SmoothStribeck(Regularised<Stribeck>),
    /// Karnopp stick/slip on Coulomb + viscous.
    KarnoppCoulombViscous(Karnopp<CoulombViscous>),
    /// Karnopp stick/slip on the Stribeck map.
    KarnoppStribeck(Karnopp<Stribeck>),
    /// Coulomb + viscous with parameters per direction.
    DirectionalCoulombViscous(Directional<CoulombViscous>),
    /// Stribeck map with parameters per direction.
    DirectionalStribeck(Directional<Stribeck>),
    /// Coulomb + viscous through a first-order low pass (`sim-static`).
    FilteredCoulombViscous(Filtered<CoulombViscous>),
    /// Dahl.
    Dahl(Dahl),
    /// LuGre.
    LuGre(LuGre),
    /// LuGre with direction-dependent Stribeck curves.
    AsymmetricLuGre(AsymmetricLuGre),
}

macro_rules! dispatch {
    ($self:ident, $m:ident => $body:expr) => {
        match $self {
            AnyFriction::None($m) => $body,
            AnyFriction::CoulombViscous($m) => $body,
            AnyFriction::Stribeck($m) => $body,
            AnyFriction::SmoothCoulombViscous($m) => $body,
            AnyFriction::SmoothStribeck($m) => $body,
            AnyFriction::KarnoppCoulombViscous($m) => $body,
            AnyFriction::KarnoppStribeck($m) => $body,
            AnyFriction::DirectionalCoulombViscous($m) => $body,
            AnyFriction::DirectionalStribeck($m) => $body,
            AnyFriction::FilteredCoulombViscous($m) => $body,
            AnyFriction::Dahl($m) => $body,
            AnyFriction::LuGre($m) => $body,
            AnyFriction::AsymmetricLuGre($m) => $body,
        }
    };
}

impl FrictionModel for AnyFriction {
    #[inline]
    fn force(&self, velocity: f64, state: f64) -> f64 {
        dispatch!(self, m => m.force(velocity, state))
    }
    #[inline]
    fn force_with_applied(&self, velocity: f64, state: f64, applied: f64) -> f64 {
        dispatch!(self, m => m.force_with_applied(velocity, state, applied))
    }
    #[inline]
    fn state_derivative(&self, velocity: f64, state: f64) -> f64 {
        dispatch!(self, m => m.state_derivative(velocity, state))
    }
    #[inline]
    fn advance(&self, velocity: f64, state: f64, dt: f64) -> f64 {
        dispatch!(self, m => m.advance(velocity, state, dt))
    }
    fn steady_state(&self, velocity: f64) -> f64 {
        dispatch!(self, m => m.steady_state(velocity))
    }
    #[inline]
    fn advance_with_force(&self, velocity: f64, state: f64, dt: f64) -> (f64, f64) {
        dispatch!(self, m => m.advance_with_force(velocity, state, dt))
    }
    #[inline]
    fn advance_with_mean_force(&self, velocity: f64, state: f64, dt: f64) -> (f64, f64) {
        dispatch!(self, m => m.advance_with_mean_force(velocity, state, dt))
    }
    #[inline]
    fn force_and_rate(&self, velocity: f64, state: f64) -> (f64, f64) {
        dispatch!(self, m => m.force_and_rate(velocity, state))
    }
    #[inline]
    fn linearise(&self, velocity: f64, state: f64) -> ((f64, f64), Option<[[f64; 2]; 2]>) {
        dispatch!(self, m => m.linearise(velocity, state))
    }
    fn is_dynamic(&self) -> bool {
        dispatch!(self, m => m.is_dynamic())
    }
}

macro_rules! from_model {
    ($($variant:ident($ty:ty)),* $(,)?) => {
        $(impl From<$ty> for AnyFriction {
            fn from(model: $ty) -> Self {
                Self::$variant(model)
            }
        })*
    };
}

from_model!(
    None(NoFriction),
    CoulombViscous(CoulombViscous),
    Stribeck(Stribeck),
    SmoothCoulombViscous(Regularised<CoulombViscous>),
    SmoothStribeck(Regularised<Stribeck>),
    KarnoppCoulombViscous(Karnopp<CoulombViscous>),
    KarnoppStribeck(Karnopp<Stribeck>),
    DirectionalCoulombViscous(Directional<CoulombViscous>),
    DirectionalStribeck(Directional<Stribeck>),
    FilteredCoulombViscous(Filtered<CoulombViscous>),
    Dahl(Dahl),
    LuGre(LuGre),
    AsymmetricLuGre(AsymmetricLuGre),
);
