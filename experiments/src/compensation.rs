//! The compensators of SPEC §3.2 as one run-time-selected enum.
//!
//! `v` is the state-feedback output, `u` the command the loop applies. The interface mirrors
//! the control crate's compensator trait (`compensate(v, input) -> u`, `reset`), so that a
//! scenario can use either.

/// What a compensator sees at `t_k` besides `v_k`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CompensatorInput {
    /// Sample time `t_k` (s).
    pub t: f64,
    /// Sample period `h` (s).
    pub h: f64,
    /// Measured arm speed `φ̇_k` (rad/s).
    pub velocity: f64,
    /// The friction estimate the compensator is wired to (estimator or observer, N·m).
    pub friction_estimate: f64,
}

/// A friction compensator: `u_k = compensate(v_k, input_k)`.
pub trait Compensator {
    /// The command `u_k` for the state-feedback output `v_k`; advances internal state.
    fn compensate(&mut self, v: f64, input: &CompensatorInput) -> f64;
    /// Back to the state at `t = 0`.
    fn reset(&mut self);
}

/// Coulomb + viscous levels of one direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoulombViscousLevels {
    /// Coulomb level `fc` (≥ 0 magnitude, N·m).
    pub coulomb: f64,
    /// Viscous coefficient `fv` (N·m·s/rad).
    pub viscous: f64,
}

/// The compensators of SPEC §3.2.
#[derive(Debug, Clone, PartialEq)]
pub enum AnyCompensator {
    /// `u = v`.
    None,
    /// `u = v + F̂(φ̇)`, `F̂ = fc± sgn(φ̇) + fv± φ̇` per direction, `F̂ = 0` for
    /// `|φ̇| < dead_zone`.
    StaticMap {
        /// Levels for `φ̇ > 0`.
        positive: CoulombViscousLevels,
        /// Levels for `φ̇ < 0` (Coulomb as a positive magnitude).
        negative: CoulombViscousLevels,
        /// Dead zone (rad/s).
        dead_zone: f64,
    },
    /// PI `u_k = v_k + Ki(t_k) I_k`, `I_{k+1} = I_k + h v_k`, `I_0 = 0`; `Ki(t)` ramps
    /// linearly from 0 to `ki` over `ramp_time` (lab), or is `ki` from the start.
    Pi {
        /// Final integral gain (1/s).
        ki: f64,
        /// Ramp duration (s), 0 for none.
        ramp_time: f64,
        /// The integral `I_k`.
        integral: f64,
    },
    /// Friction feedback: the estimate through a saturation `±saturation`, then the low pass
    /// `1/(τ s + 1)` discretised exactly for an input held over the sample
    /// (`y_k = a y_{k−1} + (1 − a) sat(F̂_k)`, `a = exp(−h/τ)`), added to `v`.
    FrictionFeedback {
        /// Low-pass time constant `τ` (s).
        time_constant: f64,
        /// Saturation level (N·m).
        saturation: f64,
        /// Filter output.
        filtered: f64,
    },
    /// `u = v + F̂` with `F̂` from an observer.
    Observer,
}

impl Compensator for AnyCompensator {
    fn compensate(&mut self, v: f64, input: &CompensatorInput) -> f64 {
        match self {
            Self::None => v,
            Self::StaticMap { positive, negative, dead_zone } => {
                let w = input.velocity;
                let f = if w.abs() < *dead_zone {
                    0.0
                } else if w > 0.0 {
                    positive.coulomb + positive.viscous * w
                } else {
                    -negative.coulomb + negative.viscous * w
                };
                v + f
            }
            Self::Pi { ki, ramp_time, integral } => {
                let gain =
                    if *ramp_time > 0.0 { *ki * (input.t / *ramp_time).min(1.0) } else { *ki };
                let u = v + gain * *integral;
                *integral += input.h * v;
                u
            }
            Self::FrictionFeedback { time_constant, saturation, filtered } => {
                let a = (-input.h / *time_constant).exp();
                let x = input.friction_estimate.clamp(-*saturation, *saturation);
                *filtered = a * *filtered + (1.0 - a) * x;
                v + *filtered
            }
            Self::Observer => v + input.friction_estimate,
        }
    }

    fn reset(&mut self) {
        match self {
            Self::Pi { integral, .. } => *integral = 0.0,
            Self::FrictionFeedback { filtered, .. } => *filtered = 0.0,
            Self::None | Self::StaticMap { .. } | Self::Observer => {}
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
    fn pi_sequence() {
        // u_k = v_k + Ki I_k, I_{k+1} = I_k + h v_k: with v = 1, u = 1 + Ki h k.
        let mut pi = AnyCompensator::Pi { ki: 30.0, ramp_time: 0.0, integral: 0.0 };
        for k in 0..5 {
            let u = pi.compensate(1.0, &input(0.0, 0.0, 0.0));
            assert!((u - (1.0 + 30.0 * 0.01 * f64::from(k))).abs() < 1e-12);
        }
        pi.reset();
        assert_eq!(pi.compensate(2.0, &input(0.0, 0.0, 0.0)), 2.0);
        // Ramp: at half the ramp time the gain is half.
        let mut ramped = AnyCompensator::Pi { ki: 60.0, ramp_time: 4.0, integral: 1.0 };
        assert!((ramped.compensate(0.0, &input(2.0, 0.0, 0.0)) - 30.0).abs() < 1e-12);
    }

    #[test]
    fn static_map_with_dead_zone() {
        let mut c = AnyCompensator::StaticMap {
            positive: CoulombViscousLevels { coulomb: 0.1, viscous: 0.04 },
            negative: CoulombViscousLevels { coulomb: 0.2, viscous: 0.05 },
            dead_zone: 0.01,
        };
        assert_eq!(c.compensate(1.0, &input(0.0, 0.005, 0.0)), 1.0);
        assert!((c.compensate(0.0, &input(0.0, 1.0, 0.0)) - 0.14).abs() < 1e-12);
        assert!((c.compensate(0.0, &input(0.0, -1.0, 0.0)) + 0.25).abs() < 1e-12);
    }

    #[test]
    fn friction_feedback_step_response() {
        // Constant input 0.1: y_k = 0.1 (1 − a^k), a = exp(−h/τ).
        let mut c = AnyCompensator::FrictionFeedback {
            time_constant: 0.05,
            saturation: 1.0,
            filtered: 0.0,
        };
        let a = (-0.01_f64 / 0.05).exp();
        for k in 1..=20 {
            let u = c.compensate(0.0, &input(0.0, 0.0, 0.1));
            assert!((u - 0.1 * (1.0 - a.powi(k))).abs() < 1e-12);
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn friction_feedback_is_bounded_by_the_saturation(est in prop::collection::vec(-10.0..10.0f64, 1..50), sat in 0.01..1.0f64) {
            let mut c = AnyCompensator::FrictionFeedback { time_constant: 0.01, saturation: sat, filtered: 0.0 };
            for e in est {
                let u = c.compensate(0.0, &input(0.0, 0.0, e));
                prop_assert!(u.abs() <= sat * (1.0 + 1e-12));
            }
        }
    }
}
