//! The compensators of SPEC §3.2, chosen at run time: one enum over the control crate's
//! compensators, so the simulation loop stays monomorphic.

use control::compensator::{
    Compensator, CompensatorInput, DeadZone, LowPass, NoCompensation, ObserverCompensation, Pi,
    PiParams, Saturation, StaticMapCompensation,
};
use control::thesis::FrictionFeedback;

use crate::error::Result;

/// Coulomb + viscous levels of one direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoulombViscousLevels {
    /// Coulomb level `fc` (a positive magnitude, N·m).
    pub coulomb: f64,
    /// Viscous coefficient `fv` (N·m·s/rad).
    pub viscous: f64,
}

/// The per-direction static map `F̂(φ̇) = fc± sgn(φ̇) + fv± φ̇`.
pub type StaticMap = Box<dyn Fn(f64) -> f64 + Send + Sync>;

/// A static map with levels per direction.
pub fn directional_map(
    positive: CoulombViscousLevels,
    negative: CoulombViscousLevels,
) -> StaticMap {
    Box::new(move |w: f64| {
        if w > 0.0 {
            positive.coulomb + positive.viscous * w
        } else if w < 0.0 {
            -negative.coulomb + negative.viscous * w
        } else {
            0.0
        }
    })
}

/// The compensators of SPEC §3.2.
#[derive(Debug)]
pub enum AnyCompensator {
    /// `u = v`.
    None(NoCompensation),
    /// `u = v + F̂(φ̇)` with a dead zone.
    StaticMap(StaticMapCompensation<StaticMap>),
    /// PI `1 + Ki/s` (optionally ramped in).
    Pi(Pi),
    /// Saturated, low-passed §4.1 estimate added to `v`.
    FrictionFeedback(FrictionFeedback),
    /// `u = v + F̂` from an observer.
    Observer(ObserverCompensation),
}

impl AnyCompensator {
    /// No compensation.
    pub fn none() -> Self {
        Self::None(NoCompensation)
    }

    /// Static map with per-direction levels and a dead zone (rad/s).
    ///
    /// # Errors
    /// A negative or non-finite dead zone, or non-finite levels.
    pub fn static_map(
        positive: CoulombViscousLevels,
        negative: CoulombViscousLevels,
        dead_zone: f64,
    ) -> Result<Self> {
        for (name, value) in [
            ("compensator.parameters.coulomb", positive.coulomb),
            ("compensator.parameters.coulomb", negative.coulomb),
            ("compensator.parameters.viscous", positive.viscous),
            ("compensator.parameters.viscous", negative.viscous),
        ] {
            // (an identified level may come out negative on short runs: only finiteness is
            // required)
            if !value.is_finite() {
                return Err(crate::ExperimentError::InvalidParameter {
                    name,
                    value,
                    reason: "static-map levels must be finite",
                });
            }
        }
        Ok(Self::StaticMap(StaticMapCompensation::new(
            directional_map(positive, negative),
            DeadZone::new(dead_zone)?,
        )))
    }

    /// PI with `Ki` ramped in over `ramp_time` (0: none).
    ///
    /// # Errors
    /// Invalid gains.
    pub fn pi(ki: f64, ramp_time: f64) -> Result<Self> {
        Ok(Self::Pi(PiParams { ki, ramp_time, integral_limit: f64::INFINITY }.check()?))
    }

    /// Friction feedback: saturation `±saturation`, then `1/(τ s + 1)`.
    ///
    /// # Errors
    /// Invalid saturation or time constant.
    pub fn friction_feedback(time_constant: f64, saturation: f64) -> Result<Self> {
        Ok(Self::FrictionFeedback(FrictionFeedback::new(
            Saturation::symmetric(saturation)?,
            LowPass::new(time_constant)?,
        )))
    }

    /// Observer compensation.
    pub fn observer() -> Self {
        Self::Observer(ObserverCompensation)
    }
}

impl Compensator for AnyCompensator {
    #[inline]
    fn compensate(&mut self, v: f64, input: &CompensatorInput) -> f64 {
        match self {
            Self::None(c) => c.compensate(v, input),
            Self::StaticMap(c) => c.compensate(v, input),
            Self::Pi(c) => c.compensate(v, input),
            Self::FrictionFeedback(c) => c.compensate(v, input),
            Self::Observer(c) => c.compensate(v, input),
        }
    }

    fn reset(&mut self) {
        match self {
            Self::None(c) => c.reset(),
            Self::StaticMap(c) => c.reset(),
            Self::Pi(c) => c.reset(),
            Self::FrictionFeedback(c) => c.reset(),
            Self::Observer(c) => c.reset(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn input(t: f64, velocity: f64, est: f64) -> CompensatorInput {
        CompensatorInput { t, h: 0.01, velocity, friction_estimate: est }
    }

    #[test]
    fn static_map_per_direction_with_dead_zone() {
        let mut c = AnyCompensator::static_map(
            CoulombViscousLevels { coulomb: 0.1, viscous: 0.04 },
            CoulombViscousLevels { coulomb: 0.2, viscous: 0.05 },
            0.01,
        )
        .unwrap();
        assert_eq!(c.compensate(1.0, &input(0.0, 0.005, 0.0)), 1.0);
        assert!((c.compensate(0.0, &input(0.0, 1.0, 0.0)) - 0.14).abs() < 1e-12);
        assert!((c.compensate(0.0, &input(0.0, -1.0, 0.0)) + 0.25).abs() < 1e-12);
    }

    #[test]
    fn pi_sequence_and_ramp() {
        let mut pi = AnyCompensator::pi(30.0, 0.0).unwrap();
        for k in 0..5 {
            let u = pi.compensate(1.0, &input(0.0, 0.0, 0.0));
            assert!((u - (1.0 + 30.0 * 0.01 * f64::from(k))).abs() < 1e-12);
        }
        pi.reset();
        assert_eq!(pi.compensate(2.0, &input(0.0, 0.0, 0.0)), 2.0);
        let mut ramped = AnyCompensator::pi(60.0, 4.0).unwrap();
        ramped.compensate(100.0, &input(0.0, 0.0, 0.0)); // I = 1 after this sample
        assert!((ramped.compensate(0.0, &input(2.0, 0.0, 0.0)) - 30.0).abs() < 1e-9);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn friction_feedback_is_bounded_by_the_saturation(est in prop::collection::vec(-10.0..10.0f64, 1..50), sat in 0.01..1.0f64) {
            let mut c = AnyCompensator::friction_feedback(0.01, sat).unwrap();
            for e in est {
                let u = c.compensate(0.0, &input(0.0, 0.0, e));
                prop_assert!(u.abs() <= sat * (1.0 + 1e-12));
            }
        }
    }
}
