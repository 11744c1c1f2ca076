//! The penalty function `J` of SPEC §6 (thesis §7) and the divergence rule.
//!
//! `J = (1/T) Σ_{k=0}^{N−1} h (x_kᵀ Q x_k + R u_k²)`, `N = T/h`: a left Riemann sum of the
//! LQ cost over the samples, with the true state of the mode at `t_k` and the torque command
//! `u_k` held over `[t_k, t_{k+1})`. `Q` is diagonal for both of the thesis's designs, so the
//! accumulator stores its diagonal.

use nalgebra::SVector;

use crate::error::{ExperimentError, Result};

/// Running sum of the LQ cost of SPEC §6 for an `N`-state mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CostAccumulator<const N: usize> {
    q_diagonal: SVector<f64, N>,
    r: f64,
    h: f64,
    state_sum: f64,
    control_sum: f64,
    samples: usize,
}

/// `J` split into its state part `(1/T) Σ h xᵀQx` and its control part `(1/T) Σ h R u²`;
/// `J = J_state + J_control`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CostParts {
    /// `J` of SPEC §6.
    pub j: f64,
    /// The state part.
    pub state: f64,
    /// The control part.
    pub control: f64,
}

impl<const N: usize> CostAccumulator<N> {
    /// A zeroed accumulator for the weights `Q = diag(q_diagonal)`, `R = r` at sample period `h`.
    ///
    /// # Errors
    /// [`ExperimentError::InvalidParameter`] for a negative or non-finite weight, `r ≤ 0` or
    /// `h ≤ 0`.
    pub fn new(q_diagonal: SVector<f64, N>, r: f64, h: f64) -> Result<Self> {
        if let Some(&q) = q_diagonal.iter().find(|q| !(q.is_finite() && **q >= 0.0)) {
            return Err(ExperimentError::InvalidParameter {
                name: "Q",
                value: q,
                reason: "diagonal weights must be finite and non-negative",
            });
        }
        if !(r.is_finite() && r > 0.0) {
            return Err(ExperimentError::InvalidParameter {
                name: "R",
                value: r,
                reason: "must be finite and positive",
            });
        }
        if !(h.is_finite() && h > 0.0) {
            return Err(ExperimentError::InvalidParameter {
                name: "h",
                value: h,
                reason: "must be finite and positive",
            });
        }
        Ok(Self { q_diagonal, r, h, state_sum: 0.0, control_sum: 0.0, samples: 0 })
    }

    /// The stage cost `xᵀQx + R u²` of one sample.
    #[inline]
    pub fn stage_cost(&self, x: &SVector<f64, N>, u: f64) -> f64 {
        x.component_mul(x).dot(&self.q_diagonal) + self.r * u * u
    }

    /// Adds sample `k`: the true mode state `x_k` and the applied command `u_k`.
    #[inline]
    pub fn add(&mut self, x: &SVector<f64, N>, u: f64) {
        self.state_sum += self.h * x.component_mul(x).dot(&self.q_diagonal);
        self.control_sum += self.h * self.r * u * u;
        self.samples += 1;
    }

    /// Number of samples added.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// `J` over the horizon `T = samples · h`, or `None` before the first sample.
    pub fn value(&self) -> Option<f64> {
        self.parts().map(|p| p.j)
    }

    /// `J` with its state and control parts, or `None` before the first sample.
    pub fn parts(&self) -> Option<CostParts> {
        if self.samples == 0 {
            return None;
        }
        let t = self.samples as f64 * self.h;
        let (state, control) = (self.state_sum / t, self.control_sum / t);
        Some(CostParts { j: state + control, state, control })
    }
}

/// Why a run stopped early (SPEC §6): it has no `J`.
#[derive(Debug, Clone, PartialEq)]
pub struct Divergence {
    /// The sample time at which the run was stopped (s).
    pub time: f64,
    /// What happened, in words.
    pub reason: String,
}

/// The pendulum counts as fallen beyond this angle from upright (rad, SPEC §6).
pub const FALL_ANGLE: f64 = 1.0;

/// Checks the divergence rule of SPEC §6 on the true mechanical state `(θ, θ̇, φ, φ̇)`
/// and the friction state at time `t`.
pub fn check_divergence(t: f64, mechanical: &[f64; 4], friction_state: f64) -> Option<Divergence> {
    const NAMES: [&str; 4] = ["theta", "theta_dot", "phi", "phi_dot"];
    if let Some((name, x)) = NAMES.iter().zip(mechanical).find(|(_, x)| !x.is_finite()) {
        return Some(Divergence { time: t, reason: format!("state {name} = {x} is not finite") });
    }
    if !friction_state.is_finite() {
        return Some(Divergence {
            time: t,
            reason: format!("friction state = {friction_state} is not finite"),
        });
    }
    let theta = mechanical[0];
    if theta.abs() > FALL_ANGLE {
        return Some(Divergence {
            time: t,
            reason: format!("pendulum fell: |theta| = {:.4} rad > {FALL_ANGLE} rad", theta.abs()),
        });
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;
    use proptest::prelude::*;

    #[test]
    fn constant_state_gives_stage_cost() {
        // x = (1, 2), Q = diag(3, 4), R = 5, u = 0.5: stage = 3 + 16 + 1.25 = 20.25.
        let mut acc = CostAccumulator::new(Vector2::new(3.0, 4.0), 5.0, 0.01).unwrap();
        for _ in 0..100 {
            acc.add(&Vector2::new(1.0, 2.0), 0.5);
        }
        assert!((acc.value().unwrap() - 20.25).abs() < 1e-12);
        assert_eq!(acc.samples(), 100);
    }

    #[test]
    fn left_riemann_sum_of_a_ramp() {
        // x(t) = t on [0, 1), Q = 1, R small: J = (1/T) Σ h (k h)² = h² (N−1) N (2N−1) / 6.
        let h = 0.01;
        let n = 100;
        let mut acc = CostAccumulator::new(nalgebra::Vector1::new(1.0), 1.0, h).unwrap();
        for k in 0..n {
            acc.add(&nalgebra::Vector1::new(f64::from(k) * h), 0.0);
        }
        let nf = f64::from(n);
        let expected = h * h * (nf - 1.0) * nf * (2.0 * nf - 1.0) / 6.0 / nf;
        assert!((acc.value().unwrap() - expected).abs() < 1e-12);
    }

    #[test]
    fn rejects_bad_weights() {
        assert!(CostAccumulator::new(Vector2::new(-1.0, 0.0), 1.0, 0.1).is_err());
        assert!(CostAccumulator::new(Vector2::new(1.0, 0.0), 0.0, 0.1).is_err());
        assert!(CostAccumulator::new(Vector2::new(1.0, 0.0), 1.0, f64::NAN).is_err());
        assert!(CostAccumulator::<2>::new(Vector2::zeros(), 1.0, 0.1).unwrap().value().is_none());
    }

    #[test]
    fn divergence_rule() {
        assert!(check_divergence(0.0, &[0.1, 0.0, 0.0, 0.0], 0.0).is_none());
        let d = check_divergence(2.5, &[1.2, 0.0, 0.0, 0.0], 0.0).unwrap();
        assert_eq!(d.time, 2.5);
        assert!(d.reason.contains("fell"));
        assert!(
            check_divergence(0.0, &[0.0, f64::NAN, 0.0, 0.0], 0.0)
                .unwrap()
                .reason
                .contains("theta_dot")
        );
        assert!(check_divergence(0.0, &[0.0; 4], f64::INFINITY).is_some());
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn cost_is_non_negative_and_scales(x0 in -10.0..10.0f64, x1 in -10.0..10.0f64,
                                           u in -5.0..5.0f64, c in 0.1..10.0f64) {
            let mut a = CostAccumulator::new(Vector2::new(100.0, 1.0), 70.0, 0.001).unwrap();
            let mut b = a;
            a.add(&Vector2::new(x0, x1), u);
            b.add(&Vector2::new(c * x0, c * x1), c * u);
            let ja = a.value().unwrap();
            prop_assert!(ja >= 0.0);
            // J is a quadratic form: scaling state and input by c scales J by c².
            prop_assert!((b.value().unwrap() - c * c * ja).abs() <= 1e-9 * (1.0 + c * c * ja));
        }
    }
}
