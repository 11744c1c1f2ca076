//! The stored calibration's best vector, written by `cargo xtask calibrate-lab` together
//! with `experiments/data/lab-calibration.json` (a test checks that they agree).

use crate::lab::family::DIM;

/// The calibrated family member (in [`crate::lab::family::PARAMETERS`] order).
pub const BEST: [f64; DIM] = [
    // friction_scale
    0.5139243884752103,
    // asymmetry
    0.7742542244976804,
    // stiction_ratio
    1.567058239694286,
    // stribeck_velocity
    0.08753478584970603,
    // ripple_amplitude
    0.0306093800468782,
    // ripple_periods
    2.0,
    // ripple_phase
    0.06651091823790231,
    // warmup_drift
    0.06011335673426321,
    // warmup_time_constant
    50.170010088398726,
    // actuator_gain
    0.5218613145428767,
    // dead_zone
    0.005051577051143088,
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
    0.005785220063935199,
    // velocity_filter
    0.0029102465248536033,
    // velocity_noise
    0.012475667287136205,
    // backlash
    0.0008000899313251689,
];
