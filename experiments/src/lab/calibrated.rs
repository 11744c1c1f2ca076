//! The stored calibration's best vector, written by `cargo xtask calibrate-lab` together
//! with `experiments/data/lab-calibration.json` (a test checks that they agree).

use crate::lab::family::DIM;

/// The calibrated family member (in [`crate::lab::family::PARAMETERS`] order).
pub const BEST: [f64; DIM] = [
    // friction_scale
    0.24907492151477162,
    // asymmetry
    0.7818778893505816,
    // stiction_ratio
    1.5866308067364787,
    // stribeck_velocity
    0.09213385815759494,
    // ripple_amplitude
    0.03754754563493269,
    // ripple_periods
    2.0,
    // ripple_phase
    0.17566096221752303,
    // warmup_drift
    0.07855510800981413,
    // warmup_time_constant
    43.14654753112477,
    // actuator_gain
    0.6082957468892729,
    // dead_zone
    0.004925553157235822,
    // dac_step
    0.00030895195922823896,
    // delay_fraction
    0.018867382033741643,
    // delay_samples
    0.0,
    // motor_time_constant
    0.00038370159524355477,
    // cogging_amplitude
    0.029378699040116852,
    // cogging_periods
    25.0,
    // pendulum_offset
    0.015211693692647563,
    // velocity_filter
    0.0037308364318472975,
    // velocity_noise
    0.017033555877684705,
    // backlash
    0.0008831759796141189,
    // bristle_stiffness
    1315.2838217226426,
    // disturbance_torque
    0.030222019561372188,
    // encoder_counts
    4096.0,
    // analog_velocity
    0.0,
];

/// Its Dahl observer gain `k` (rad/(s·N·m)), tuned over
/// [`crate::calibration::OBSERVER_K_GRID`] on the calibration seeds.
pub const OBSERVER_GAIN: f64 = 15.0;
