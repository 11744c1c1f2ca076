//! [`RigSpec`]: the plain data of a virtual-lab rig, part of a [`ScenarioSpec`](super::ScenarioSpec)
//! (what each field does to a sample: [`crate::lab::rig`], which turns it into a plant).

use serde::{Deserialize, Serialize};

use crate::error::{ExperimentError, Result};

/// Largest whole-sample delay.
pub const MAX_DELAY_SAMPLES: u32 = 4;

/// The non-idealities of a rig of the virtual-lab family ([`crate::lab::rig`]'s docs, the table in
/// [`crate::lab`]). Every field defaults to "absent"; a spec without a `rig` is today's lab
/// (white velocity noise, no rig dynamics).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigSpec {
    /// Amplifier dead zone on the motor torque (N·m), `0 ..= 0.05`.
    #[serde(default)]
    pub dead_zone: f64,
    /// D/A converter step of the command (N·m), `0 ..= 0.02` (0: exact).
    #[serde(default)]
    pub dac_step: f64,
    /// Fraction of a sample during which the previous command is still applied (computation
    /// time), `0 ..= 0.99`.
    #[serde(default)]
    pub delay_fraction: f64,
    /// Whole samples of transport delay, `0 ..= 4`.
    #[serde(default)]
    pub delay_samples: u32,
    /// Time constant of the current loop and motor (s), `0 ..= 0.05` (0: instantaneous).
    #[serde(default)]
    pub motor_time_constant: f64,
    /// Cogging torque amplitude `a` (N·m), `0 ..= 0.05`.
    #[serde(default)]
    pub cogging_amplitude: f64,
    /// Cogging periods per arm revolution `n`, `1 ..= 64`.
    #[serde(default = "default_periods")]
    pub cogging_periods: u32,
    /// Cogging phase `ψ` (rad), finite.
    #[serde(default)]
    pub cogging_phase: f64,
    /// Relative friction ripple with arm position `r`, `0 ..= 0.6`.
    #[serde(default)]
    pub ripple_amplitude: f64,
    /// Ripple periods per arm revolution `m`, `1 ..= 64`.
    #[serde(default = "default_periods")]
    pub ripple_periods: u32,
    /// Ripple phase `χ` (rad), finite.
    #[serde(default)]
    pub ripple_phase: f64,
    /// Relative friction drift at warm-up `d` (final level `1 + d`), `−0.6 ..= 0.6`.
    #[serde(default)]
    pub warmup_drift: f64,
    /// Warm-up time constant `τ_w` (s), `1 ..= 3600`.
    #[serde(default = "default_warmup_time")]
    pub warmup_time_constant: f64,
    /// Velocities from backward differences of the quantised angles instead of the true
    /// (analog) velocities with the white noise of the sensor spec (see
    /// [`crate::lab::sensors`](mod@crate::lab::sensors)).
    #[serde(default)]
    pub differentiate: bool,
    /// Time constant of the first-order filter on the velocities, differentiated or analog
    /// (s), `0 ..= 0.1` (0: unfiltered).
    #[serde(default)]
    pub velocity_filter: f64,
    /// Gear play between motor (encoder) and arm (rad), `0 ..= 0.02`.
    #[serde(default)]
    pub backlash: f64,
    /// Constant torque on the arm (N·m), `−0.1 ..= 0.1`: cables, a base off level.
    #[serde(default)]
    pub disturbance_torque: f64,
}

impl Default for RigSpec {
    /// Every effect absent (the serde defaults).
    fn default() -> Self {
        Self {
            dead_zone: 0.0,
            dac_step: 0.0,
            delay_fraction: 0.0,
            delay_samples: 0,
            motor_time_constant: 0.0,
            cogging_amplitude: 0.0,
            cogging_periods: default_periods(),
            cogging_phase: 0.0,
            ripple_amplitude: 0.0,
            ripple_periods: default_periods(),
            ripple_phase: 0.0,
            warmup_drift: 0.0,
            warmup_time_constant: default_warmup_time(),
            differentiate: false,
            velocity_filter: 0.0,
            backlash: 0.0,
            disturbance_torque: 0.0,
        }
    }
}

fn default_periods() -> u32 {
    1
}
fn default_warmup_time() -> f64 {
    60.0
}

impl RigSpec {
    /// Checks every field against its bounds.
    ///
    /// # Errors
    /// [`ExperimentError::InvalidParameter`] naming the first field outside its bounds.
    pub fn check(&self) -> Result<()> {
        let range = |name: &'static str, v: f64, lo: f64, hi: f64, reason: &'static str| {
            if v.is_finite() && (lo..=hi).contains(&v) {
                Ok(())
            } else {
                Err(ExperimentError::InvalidParameter { name, value: v, reason })
            }
        };
        range("rig.dead_zone", self.dead_zone, 0.0, 0.05, "must be in 0 ..= 0.05 N·m")?;
        range("rig.dac_step", self.dac_step, 0.0, 0.02, "must be in 0 ..= 0.02 N·m")?;
        range("rig.delay_fraction", self.delay_fraction, 0.0, 0.99, "must be in 0 ..= 0.99")?;
        range(
            "rig.delay_samples",
            f64::from(self.delay_samples),
            0.0,
            f64::from(MAX_DELAY_SAMPLES),
            "must be in 0 ..= 4",
        )?;
        range(
            "rig.motor_time_constant",
            self.motor_time_constant,
            0.0,
            0.05,
            "must be in 0 ..= 0.05 s",
        )?;
        range(
            "rig.cogging_amplitude",
            self.cogging_amplitude,
            0.0,
            0.05,
            "must be in 0 ..= 0.05 N·m",
        )?;
        range(
            "rig.cogging_periods",
            f64::from(self.cogging_periods),
            1.0,
            64.0,
            "must be in 1 ..= 64",
        )?;
        range("rig.cogging_phase", self.cogging_phase, -1e3, 1e3, "must be finite (|ψ| ≤ 1000)")?;
        range("rig.ripple_amplitude", self.ripple_amplitude, 0.0, 0.6, "must be in 0 ..= 0.6")?;
        range(
            "rig.ripple_periods",
            f64::from(self.ripple_periods),
            1.0,
            64.0,
            "must be in 1 ..= 64",
        )?;
        range("rig.ripple_phase", self.ripple_phase, -1e3, 1e3, "must be finite (|χ| ≤ 1000)")?;
        range("rig.warmup_drift", self.warmup_drift, -0.6, 0.6, "must be in −0.6 ..= 0.6")?;
        range(
            "rig.warmup_time_constant",
            self.warmup_time_constant,
            1.0,
            3600.0,
            "must be in 1 ..= 3600 s",
        )?;
        range("rig.velocity_filter", self.velocity_filter, 0.0, 0.1, "must be in 0 ..= 0.1 s")?;
        range("rig.backlash", self.backlash, 0.0, 0.02, "must be in 0 ..= 0.02 rad")?;
        range(
            "rig.disturbance_torque",
            self.disturbance_torque,
            -0.1,
            0.1,
            "must be in −0.1 ..= 0.1 N·m",
        )?;
        Ok(())
    }

    /// The largest friction level the rig reaches (for the plant's sub-step survey).
    pub fn max_level(&self) -> f64 {
        (1.0 + self.ripple_amplitude) * (1.0 + self.warmup_drift.max(0.0))
    }
}
