//! The stored calibration's best vector, written by `cargo xtask calibrate-lab` together
//! with `experiments/data/lab-calibration.json` (a test checks that they agree).

use crate::lab::family::DIM;

/// The calibrated family member (in [`crate::lab::family::PARAMETERS`] order).
pub const BEST: [f64; DIM] = [
    // friction_scale
    0.562157736523793,
    // asymmetry
    0.7623288682618963,
    // stiction_ratio
    1.5246577365237926,
    // stribeck_velocity
    0.09685082425495252,
    // ripple_amplitude
    0.014794641914275548,
    // ripple_periods
    2.0,
    // ripple_phase
    0.154929127834599,
    // warmup_drift
    0.019726189219034018,
    // warmup_time_constant
    62.83563970023614,
    // actuator_gain
    0.5889529611415141,
    // dead_zone
    0.0012328868261896292,
    // dac_step
    0.0,
    // delay_fraction
    0.0,
    // delay_samples
    0.0,
    // motor_time_constant
    0.0,
    // cogging_amplitude
    0.0,
    // cogging_periods
    1.0,
    // pendulum_offset
    0.004493154730475856,
    // velocity_filter
    0.0012328868261896292,
    // velocity_noise
    0.010739732095713763,
    // backlash
    0.00012328868261896292,
];
