//! The stored calibration's best vector, written by `cargo xtask calibrate-lab` together
//! with `experiments/data/lab-calibration.json` (a test checks that they agree).

use crate::lab::family::DIM;

/// The calibrated family member (in [`crate::lab::family::PARAMETERS`] order).
pub const BEST: [f64; DIM] = [
    // friction_scale
    0.24617921741638568,
    // asymmetry
    0.7834120906859414,
    // stiction_ratio
    1.584175478514932,
    // stribeck_velocity
    0.09225232688805264,
    // ripple_amplitude
    0.03847160456928967,
    // ripple_periods
    2.0,
    // ripple_phase
    0.16374405972048384,
    // warmup_drift
    0.07827460288842736,
    // warmup_time_constant
    42.739458312027,
    // actuator_gain
    0.6072231453989845,
    // dead_zone
    0.005125149211999876,
    // dac_step
    0.0002735690562058565,
    // delay_fraction
    0.015805316690171618,
    // delay_samples
    0.0,
    // motor_time_constant
    0.0003161178648908449,
    // cogging_amplitude
    0.029468722171182453,
    // cogging_periods
    25.0,
    // pendulum_offset
    0.015225893436840672,
    // velocity_filter
    0.0036916682940817055,
    // velocity_noise
    0.015242085890392795,
    // backlash
    0.0008654979480116386,
    // bristle_stiffness
    1864.460493164472,
    // disturbance_torque
    0.030257982695248084,
];

/// Its Dahl observer gain `k` (rad/(s·N·m)), tuned over
/// [`crate::lab::calibrate::OBSERVER_K_GRID`] on the calibration seeds.
pub const OBSERVER_GAIN: f64 = 30.0;
