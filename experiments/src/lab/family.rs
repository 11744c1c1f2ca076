//! The virtual-lab family as a bounded parameter vector: [`PARAMETERS`] (name, bounds,
//! justification) and [`Member`], which turns a vector into the friction, sensors, actuator
//! and [`RigSpec`] of a lab scenario. The table of the parameters, with their calibrated
//! values and spreads, is in the [`crate::lab`] docs and the experiments README.

use serde::{Deserialize, Serialize};

use crate::spec::RigSpec;
use crate::spec::{ActuatorSpec, FrictionSpec, SensorSpec, StribeckSpec};

/// Version of the family (bump when a parameter, a bound or the model changes: a stored
/// calibration of another version is stale).
pub const FAMILY_VERSION: u32 = 4;

/// One parameter of the family.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Parameter {
    /// Its name.
    pub name: &'static str,
    /// Lower bound.
    pub lower: f64,
    /// Upper bound.
    pub upper: f64,
    /// Whether the value is rounded to an integer.
    pub integer: bool,
    /// Whether the unit coordinate maps to the range logarithmically (a scale parameter
    /// spanning decades).
    pub log: bool,
    /// Today's lab's value (the member without rig effects, where it has one).
    pub today: f64,
    /// Why a 2004 rig plausibly had it, and why these bounds.
    pub justification: &'static str,
}

const fn p(
    name: &'static str,
    lower: f64,
    upper: f64,
    integer: bool,
    today: f64,
    justification: &'static str,
) -> Parameter {
    Parameter { name, lower, upper, integer, log: false, today, justification }
}

const fn log_p(
    name: &'static str,
    lower: f64,
    upper: f64,
    today: f64,
    justification: &'static str,
) -> Parameter {
    Parameter { name, lower, upper, integer: false, log: true, today, justification }
}

/// Number of parameters.
pub const DIM: usize = 25;

/// The family's parameters, in vector order.
pub const PARAMETERS: [Parameter; DIM] = [
    p(
        "friction_scale",
        0.2,
        1.2,
        false,
        0.5375,
        "common factor on the arm's Coulomb, stiction and viscous levels (the one number of the old calibration)",
    ),
    p(
        "asymmetry",
        0.5,
        1.0,
        false,
        0.75,
        "negative- over positive-direction friction level: brushes and bearings are rarely symmetric",
    ),
    p(
        "stiction_ratio",
        1.0,
        2.0,
        false,
        1.5,
        "fs/fc of the Stribeck curve (greased bearings: 1–2)",
    ),
    p("stribeck_velocity", 0.02, 0.3, false, 0.1, "Stribeck velocity (rad/s)"),
    p(
        "ripple_amplitude",
        0.0,
        0.6,
        false,
        0.0,
        "relative friction variation with arm angle (eccentric bearing, brush/commutator contact)",
    ),
    p(
        "ripple_periods",
        1.0,
        32.0,
        true,
        1.0,
        "periods of that variation per arm revolution (commutator segments × gearing)",
    ),
    p(
        "ripple_phase",
        0.0,
        std::f64::consts::TAU,
        false,
        0.0,
        "its phase relative to the arm's zero",
    ),
    p(
        "warmup_drift",
        -0.5,
        0.3,
        false,
        0.0,
        "relative change of friction as the grease and motor warm over a run (typically a decrease)",
    ),
    p("warmup_time_constant", 5.0, 120.0, false, 60.0, "time constant of the warm-up (s)"),
    p(
        "actuator_gain",
        0.4,
        1.0,
        false,
        0.6,
        "delivered per commanded torque: motor constant and amplifier gain below nominal (why the factor 2 was needed)",
    ),
    p(
        "dead_zone",
        0.0,
        0.05,
        false,
        0.0,
        "amplifier/motor dead zone (N·m): brush friction and the amplifier's offset",
    ),
    p(
        "dac_step",
        0.0,
        0.01,
        false,
        0.0,
        "D/A quantisation of the command (N·m): a 12-bit converter over ±10 V maps to a few mN·m",
    ),
    p(
        "delay_fraction",
        0.0,
        0.99,
        false,
        0.0,
        "computation time of the 2004 Simulink real-time target, as a fraction of the 10 ms sample",
    ),
    p("delay_samples", 0.0, 2.0, true, 0.0, "whole samples of transport delay (I/O buffering)"),
    p(
        "motor_time_constant",
        0.0,
        0.02,
        false,
        0.0,
        "current-loop and motor electrical time constant (s)",
    ),
    p("cogging_amplitude", 0.0, 0.03, false, 0.0, "cogging torque of the DC motor's magnets (N·m)"),
    p(
        "cogging_periods",
        1.0,
        64.0,
        true,
        1.0,
        "cogging periods per arm revolution (slots × gearing)",
    ),
    p(
        "pendulum_offset",
        0.0,
        0.035,
        false,
        0.004,
        "the bent pendulum (rad): thesis §7.1; up to 2°, still \"slightly bent\"",
    ),
    p(
        "velocity_filter",
        0.0,
        0.05,
        false,
        0.0,
        "first-order filter on the velocity signals, differentiated or analog (s): anti-aliasing or a filter block in the controller",
    ),
    p(
        "velocity_noise",
        0.0,
        0.03,
        false,
        0.01,
        "white noise on the velocity channels (rad/s): electrical noise",
    ),
    p(
        "backlash",
        0.0,
        0.005,
        false,
        0.0,
        "gear play between the motor's encoder and the arm (rad)",
    ),
    log_p(
        "bristle_stiffness",
        20.0,
        3000.0,
        20.0,
        "LuGre σ0 at unit friction level (N·m/rad): the presliding range fs/σ0, 10 mrad at 20 (six encoder counts, soft) down to 0.1 mrad at 3000 (a stiff bearing, below one count)",
    ),
    p(
        "disturbance_torque",
        -0.05,
        0.05,
        false,
        0.0,
        "constant torque on the arm (N·m): the pendulum's signal cables wound on the arm's axis, a base slightly off level, an amplifier offset",
    ),
    Parameter {
        integer: true,
        ..log_p(
            "encoder_counts",
            1024.0,
            16384.0,
            4096.0,
            "counts per revolution of the θ and φ encoders after quadrature decoding (256- to 4096-line disks read ×4); the thesis does not give the Lund rig's, and a count is the quantum of every differentiated velocity (2π/(counts·h) rad/s)",
        )
    },
    p(
        "analog_velocity",
        0.0,
        1.0,
        true,
        1.0,
        "1: velocities measured as analog signals (tachometers or analog differentiating circuits, read by the A/D converter with its electrical noise), as many teaching rigs of the time had; 0: 10 ms backward differences of the encoder angles",
    ),
];

/// Index of `encoder_counts` in [`PARAMETERS`].
pub const ENCODER_COUNTS_INDEX: usize = DIM - 2;

/// Index of `analog_velocity` in [`PARAMETERS`]: the family's one discrete switch of sensing,
/// which the calibration treats as two branches ([`Member::analog_velocity`]).
pub const ANALOG_VELOCITY: usize = DIM - 1;

/// Today's lab's values (the start of the scan).
pub const TODAY: [f64; DIM] = {
    let mut v = [0.0; DIM];
    let mut i = 0;
    while i < DIM {
        v[i] = PARAMETERS[i].today;
        i += 1;
    }
    v
};

/// Fixed start points of the calibration's search besides [`TODAY`] (SPEC §5.2), in
/// [`PARAMETERS`] order: the best member of family version 1 (which had neither bristle
/// stiffness nor disturbance torque: today's values), and the point of a manual
/// one-effect-at-a-time exploration around it with the `lab_sensitivity` example (at b372d16) (stiff
/// bristles, a constant torque, fine cogging, a larger pendulum offset, a lower level).
/// The third is the best member of family version 2 calibrated at the plant's default 40
/// sub-steps per sample, before the lab moved to [`crate::lab::SUBSTEPS`] (4 significant
/// digits); the fourth the best of family version 2 at [`crate::lab::SUBSTEPS`], and the
/// fifth that member with analog velocities (family version 3 added `analog_velocity`; the
/// earlier members differentiate encoder angles), the sixth the best member of family
/// version 3 (full precision). Family version 4 added `encoder_counts`; every earlier member
/// had 4096. They are where the search starts, not results: the calibration evaluates them
/// like any scan point.
pub const START_POINTS: [[f64; DIM]; 6] = {
    const V1: [f64; DIM] = [
        0.5139, 0.7743, 1.5671, 0.08753, 0.0306, 2.0, 0.0665, 0.0601, 50.17, 0.5219, 0.00505, 0.0,
        0.0, 0.0, 0.0, 0.0, 1.0, 0.005785, 0.00291, 0.01248, 0.0008, 20.0, 0.0, 4096.0, 0.0,
    ];
    const V2_AT_40: [f64; DIM] = [
        0.2465, 0.7822, 1.583, 0.09193, 0.04004, 2.0, 0.1653, 0.07268, 42.60, 0.6070, 0.005156,
        0.0001573, 0.01557, 0.0, 0.0003146, 0.02953, 25.0, 0.01523, 0.003696, 0.01295, 0.0008786,
        1848.0, 0.03028, 4096.0, 0.0,
    ];
    const V2: [f64; DIM] = [
        0.2462, 0.7834, 1.584, 0.09225, 0.03847, 2.0, 0.1637, 0.07827, 42.74, 0.6072, 0.005125,
        0.0002736, 0.01581, 0.0, 0.0003161, 0.02947, 25.0, 0.01523, 0.003692, 0.01524, 0.0008655,
        1864.0, 0.03026, 4096.0, 0.0,
    ];
    const V3: [f64; DIM] = [
        0.24907492151477162,
        0.7818778893505816,
        1.5866308067364787,
        0.09213385815759494,
        0.03754754563493269,
        2.0,
        0.17566096221752303,
        0.07855510800981413,
        43.14654753112477,
        0.6082957468892729,
        0.004925553157235822,
        0.00030895195922823896,
        0.018867382033741643,
        0.0,
        0.00038370159524355477,
        0.029378699040116852,
        25.0,
        0.015211693692647563,
        0.0037308364318472975,
        0.017033555877684705,
        0.0008831759796141189,
        1315.2838217226426,
        0.030222019561372188,
        4096.0,
        0.0,
    ];
    let mut v2_analog = V2;
    v2_analog[ANALOG_VELOCITY] = 1.0;
    let mut explored = V1;
    explored[0] = 0.33; // friction_scale
    explored[9] = 0.6; // actuator_gain
    explored[15] = 0.03; // cogging_amplitude
    explored[16] = 24.0; // cogging_periods
    explored[17] = 0.015; // pendulum_offset
    explored[21] = 2000.0; // bristle_stiffness
    explored[22] = 0.03; // disturbance_torque
    [V1, explored, V2_AT_40, V2, v2_analog, V3]
};

impl Parameter {
    /// The unit coordinate of value `x` (clamped to `[0, 1]`).
    pub fn unit(&self, x: f64) -> f64 {
        let t = if self.log {
            (x / self.lower).ln() / (self.upper / self.lower).ln()
        } else {
            (x - self.lower) / (self.upper - self.lower)
        };
        if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.0 }
    }
}

/// A member of the family: one value per [`PARAMETERS`] entry.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Member(pub [f64; DIM]);

impl Member {
    /// The member at unit coordinates `u ∈ [0, 1]^DIM` (clamped; integers rounded).
    pub fn from_unit(u: &[f64]) -> Self {
        let mut v = [0.0; DIM];
        for (i, (x, par)) in v.iter_mut().zip(PARAMETERS.iter()).enumerate() {
            let t = u.get(i).copied().unwrap_or(0.5);
            let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.5 };
            let val = if par.log {
                par.lower * (par.upper / par.lower).powf(t)
            } else {
                par.lower + t * (par.upper - par.lower)
            };
            *x = if par.integer { val.round() } else { val };
        }
        Self(v)
    }

    /// The unit coordinates of this member.
    pub fn to_unit(&self) -> Vec<f64> {
        self.0.iter().zip(PARAMETERS.iter()).map(|(x, par)| par.unit(*x)).collect()
    }

    /// Whether this member measures velocities as analog signals (`analog_velocity` = 1)
    /// rather than differentiating the encoder angles.
    pub fn analog_velocity(&self) -> bool {
        self.0[ANALOG_VELOCITY] >= 0.5
    }

    /// The value of parameter `name` (`NaN` if there is none).
    pub fn get(&self, name: &str) -> f64 {
        PARAMETERS.iter().position(|p| p.name == name).map_or(f64::NAN, |i| self.0[i])
    }

    /// The arm friction: the asymmetric LuGre of today's lab with this member's level,
    /// asymmetry, stiction ratio, Stribeck velocity and bristle stiffness. The bristle
    /// damping stays today's `σ1 = 0.02` (the lab's `J` does not depend on it: a change by
    /// 100× moved no `J` by more than its spread over seeds).
    pub fn friction(&self) -> FrictionSpec {
        let s = self.get("friction_scale");
        let a = self.get("asymmetry");
        let r = self.get("stiction_ratio");
        let vs = self.get("stribeck_velocity");
        FrictionSpec::AsymmetricLugre {
            sigma0: self.get("bristle_stiffness"),
            sigma1: 0.02,
            positive: StribeckSpec {
                coulomb: 0.12 * s,
                stiction: 0.12 * s * r,
                stribeck_velocity: vs,
                viscous: 0.04 * s,
            },
            negative: StribeckSpec {
                coulomb: 0.12 * s * a,
                stiction: 0.12 * s * a * r,
                stribeck_velocity: vs,
                viscous: 0.05 * s,
            },
        }
    }

    /// The sensors: the member's encoder resolution, the bent pendulum, velocity noise.
    pub fn sensors(&self) -> SensorSpec {
        let n = self.get("velocity_noise");
        // Rounded by `from_unit`; the clamp keeps a hand-made vector in range.
        let p = &PARAMETERS[ENCODER_COUNTS_INDEX];
        let counts = self.0[ENCODER_COUNTS_INDEX].round().clamp(p.lower, p.upper) as u32;
        SensorSpec {
            encoder_counts_per_rev: Some(counts),
            noise_std: [0.0, n, 0.0, n],
            pendulum_angle_offset: self.get("pendulum_offset"),
        }
    }

    /// The actuator.
    pub fn actuator(&self) -> ActuatorSpec {
        ActuatorSpec { gain: self.get("actuator_gain"), saturation: None }
    }

    /// The rig: velocities differentiated from the encoders, the actuator chain, cogging,
    /// ripple and drift.
    pub fn rig(&self) -> RigSpec {
        RigSpec {
            dead_zone: self.get("dead_zone"),
            dac_step: self.get("dac_step"),
            delay_fraction: self.get("delay_fraction"),
            delay_samples: self.get("delay_samples").round().clamp(0.0, 2.0) as u32,
            motor_time_constant: self.get("motor_time_constant"),
            cogging_amplitude: self.get("cogging_amplitude"),
            cogging_periods: self.get("cogging_periods").round().clamp(1.0, 64.0) as u32,
            cogging_phase: 0.0,
            ripple_amplitude: self.get("ripple_amplitude"),
            ripple_periods: self.get("ripple_periods").round().clamp(1.0, 64.0) as u32,
            ripple_phase: self.get("ripple_phase"),
            warmup_drift: self.get("warmup_drift"),
            warmup_time_constant: self.get("warmup_time_constant"),
            differentiate: !self.analog_velocity(),
            velocity_filter: self.get("velocity_filter"),
            backlash: self.get("backlash"),
            disturbance_torque: self.get("disturbance_torque"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_velocity_switch_index_names_it() {
        assert_eq!(PARAMETERS[ANALOG_VELOCITY].name, "analog_velocity");
        assert!(PARAMETERS[ANALOG_VELOCITY].integer);
        let mut m = Member(TODAY);
        assert!(m.analog_velocity() && !m.rig().differentiate);
        m.0[ANALOG_VELOCITY] = 0.0;
        assert!(!m.analog_velocity() && m.rig().differentiate);
    }

    #[test]
    fn the_encoder_resolution_is_a_whole_count_on_a_logarithmic_scale() {
        let p = PARAMETERS[ENCODER_COUNTS_INDEX];
        assert_eq!(p.name, "encoder_counts");
        assert!(p.integer && p.log);
        assert_eq!(Member(TODAY).sensors().encoder_counts_per_rev, Some(4096));
        let mut u = Member(TODAY).to_unit();
        // The logarithmic midpoint of 1024 … 16384 is 4096; a quarter is 2048.
        assert!((u[ENCODER_COUNTS_INDEX] - 0.5).abs() < 1e-12);
        u[ENCODER_COUNTS_INDEX] = 0.25;
        let m = Member::from_unit(&u);
        assert_eq!(m.sensors().encoder_counts_per_rev, Some(2048));
        u[ENCODER_COUNTS_INDEX] = 0.2501;
        assert_eq!(Member::from_unit(&u).0[ENCODER_COUNTS_INDEX].fract(), 0.0);
        // A hand-made vector out of range is clamped.
        let mut v = Member(TODAY);
        v.0[ENCODER_COUNTS_INDEX] = 1e9;
        assert_eq!(v.sensors().encoder_counts_per_rev, Some(16384));
    }
}
