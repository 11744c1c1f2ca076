//! The thesis's friction feedback (SPEC §3.2, thesis §6.3.3, §7.4).

use crate::compensator::{Compensator, CompensatorInput, LowPass, Saturation};

/// Friction feedback (SPEC §3.2, thesis §6.3.3, §7.4): the friction estimate through a
/// saturation and the low pass `1/(τs + 1)`, added to `v`.
#[derive(Debug, Clone, PartialEq)]
pub struct FrictionFeedback {
    saturation: Saturation,
    low_pass: LowPass,
}

impl FrictionFeedback {
    /// Friction feedback with the given blocks.
    pub fn new(saturation: Saturation, low_pass: LowPass) -> Self {
        Self { saturation, low_pass }
    }

    /// The filtered compensation currently applied.
    pub fn compensation(&self) -> f64 {
        self.low_pass.output()
    }
}

impl Compensator for FrictionFeedback {
    /// `v` plus the filtered, saturated estimate. An invalid sample period or a non-finite
    /// estimate gives a NaN torque (the filter state is kept) for the loop to stop on;
    /// [`Compensator::try_compensate`] returns the typed error instead.
    fn compensate(&mut self, v: f64, input: &CompensatorInput) -> f64 {
        let limited = self.saturation.apply(input.friction_estimate);
        match self.low_pass.update(limited, input.h) {
            Ok(y) => v + y,
            Err(_) => f64::NAN,
        }
    }

    fn reset(&mut self) {
        self.low_pass.reset();
    }
}
