//! The rig of the virtual-lab family: [`RigSpec`] (plain data, part of a
//! [`crate::spec::ScenarioSpec`]) and [`LabRig`], the [`ArmPlant`] it describes.
//!
//! One sample `[t_k, t_k + h)` of [`LabRig`], from the controller's command `u_k` to the
//! arm:
//!
//! 1. **D/A converter**: `u_k` rounded to a multiple of `dac_step` (N·m);
//! 2. **transport delay**: `delay_samples` whole samples (a FIFO), then a fraction
//!    `delay_fraction` of the sample during which the previous command is still held;
//! 3. **current loop / motor**: a first-order lag `τ_m Ṫ = c − T` on the command;
//! 4. **amplifier**: the dead zone `|T| ≤ dead_zone` delivers nothing, beyond it
//!    `T ∓ dead_zone`, times the actuator gain of the scenario (and its saturation);
//! 5. **cogging and disturbance**: `a sin(n φ + ψ) + d_0` added to the delivered torque;
//! 6. **friction level**: the plant friction times
//!    `(1 + r sin(m φ + χ)) · (1 + d (1 − e^{−t/τ_w}))` (position-dependent ripple and
//!    warm-up drift; `t` counts from the rig's switch-on, so an evaluation run after an
//!    identification run starts at `t = identification_horizon`).
//!
//! The sample is integrated in [`CHUNKS`] equal chunks (each with the plant's own sub-steps),
//! the lag, the delay's switch, the cogging torque and the friction level updated between
//! chunks (the lag's torque is its exact mean over the chunk).
//!
//! Scaling a LuGre force by a level `l` is the LuGre model with `σ0`, `σ1`, `σ2` and the
//! Stribeck curve all scaled by `l` (the bristle state's dynamics do not change), so the
//! level is exact for the lab's friction, not a correction torque.

use std::cell::Cell;

use friction_models::FrictionModel;
use furuta_dynamics::{Actuator, DynamicsError, Furuta, FurutaState, SampledPlant};
use serde::{Deserialize, Serialize};

use crate::error::{ExperimentError, Result};
use crate::sim::ArmPlant;

/// Chunks per sample in which [`LabRig`] integrates (at most; fewer if the plant takes fewer
/// sub-steps).
pub const CHUNKS: usize = 10;
/// Largest whole-sample delay.
pub const MAX_DELAY_SAMPLES: u32 = 4;

/// The non-idealities of a rig of the virtual-lab family ([module docs](self), the table in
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

/// A friction model whose force is scaled by a level set between chunks (see the
/// [module docs](self)).
#[derive(Debug, Clone, PartialEq)]
pub struct Leveled<F> {
    inner: F,
    level: Cell<f64>,
}

impl<F> Leveled<F> {
    /// `inner` at level `level`.
    pub fn new(inner: F, level: f64) -> Self {
        Self { inner, level: Cell::new(level) }
    }
    /// The unscaled model.
    pub fn inner(&self) -> &F {
        &self.inner
    }
    /// The current level.
    pub fn level(&self) -> f64 {
        self.level.get()
    }
    fn set(&self, level: f64) {
        self.level.set(level);
    }
}

impl<F: FrictionModel> FrictionModel for Leveled<F> {
    #[inline]
    fn force(&self, velocity: f64, state: f64) -> f64 {
        self.level.get() * self.inner.force(velocity, state)
    }
    #[inline]
    fn force_with_applied(&self, velocity: f64, state: f64, applied: f64) -> f64 {
        let l = self.level.get();
        l * self.inner.force_with_applied(velocity, state, applied / l)
    }
    #[inline]
    fn state_derivative(&self, velocity: f64, state: f64) -> f64 {
        self.inner.state_derivative(velocity, state)
    }
    /// The inner model's pair (one Stribeck curve for LuGre, where the provided method's
    /// separate `force` and `state_derivative` evaluated it twice), the same values.
    #[inline]
    fn force_and_rate(&self, velocity: f64, state: f64) -> (f64, f64) {
        let (f, rate) = self.inner.force_and_rate(velocity, state);
        (self.level.get() * f, rate)
    }
    #[inline]
    fn advance(&self, velocity: f64, state: f64, dt: f64) -> f64 {
        self.inner.advance(velocity, state, dt)
    }
    #[inline]
    fn steady_state(&self, velocity: f64) -> f64 {
        self.inner.steady_state(velocity)
    }
    #[inline]
    fn advance_with_force(&self, velocity: f64, state: f64, dt: f64) -> (f64, f64) {
        let (z, f) = self.inner.advance_with_force(velocity, state, dt);
        (z, self.level.get() * f)
    }
    #[inline]
    fn advance_with_mean_force(&self, velocity: f64, state: f64, dt: f64) -> (f64, f64) {
        let (z, f) = self.inner.advance_with_mean_force(velocity, state, dt);
        (z, self.level.get() * f)
    }
    fn is_dynamic(&self) -> bool {
        self.inner.is_dynamic()
    }
}

/// The rig's own state between samples.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct RigState {
    /// Samples taken since the rig's clock started.
    samples: u64,
    /// Commands waiting in the whole-sample delay line (oldest first).
    fifo: [f64; MAX_DELAY_SAMPLES as usize],
    /// The command that reached the motor over the previous sample.
    held: f64,
    /// Motor torque (output of the lag).
    torque: f64,
}

/// A pendulum of the virtual-lab family: the [`Furuta`] plant with its friction behind the
/// [`RigSpec`]'s actuator chain, cogging and friction level. Its between-sample state (delay
/// line, motor torque, clock) lives in cells, so a `LabRig` serves one run at a time.
#[derive(Debug)]
pub struct LabRig<F: FrictionModel> {
    plant: Furuta<Leveled<F>>,
    spec: RigSpec,
    actuator: Actuator,
    substeps: usize,
    start_time: f64,
    state: Cell<RigState>,
}

impl<F: FrictionModel> LabRig<F> {
    /// A rig of `plant` (`substeps` plant sub-steps per sample), `actuator` after the
    /// amplifier's dead zone, its clock starting at `start_time` (s).
    ///
    /// # Errors
    /// A `spec` outside its bounds, `substeps = 0` or a negative or non-finite `start_time`.
    pub fn new(
        params: furuta_dynamics::FurutaParams,
        friction: F,
        spec: RigSpec,
        actuator: Actuator,
        substeps: usize,
        start_time: f64,
    ) -> Result<Self> {
        spec.check()?;
        if substeps == 0 {
            return Err(ExperimentError::InvalidParameter {
                name: "substeps",
                value: 0.0,
                reason: "must be at least 1",
            });
        }
        if !(start_time.is_finite() && start_time >= 0.0) {
            return Err(ExperimentError::InvalidParameter {
                name: "rig.start_time",
                value: start_time,
                reason: "must be finite and non-negative",
            });
        }
        // Survey the plant's stiffness at the largest level the rig will reach.
        let plant = Furuta::new(params, Leveled::new(friction, spec.max_level()));
        plant.friction().set(1.0);
        Ok(Self {
            plant,
            spec,
            actuator,
            substeps,
            start_time,
            state: Cell::new(RigState::default()),
        })
    }

    /// The plant (its friction at the current level).
    pub fn plant(&self) -> &Furuta<Leveled<F>> {
        &self.plant
    }

    /// The friction level at arm angle `phi` and rig time `t`.
    pub fn level(&self, phi: f64, t: f64) -> f64 {
        let s = &self.spec;
        if s.ripple_amplitude == 0.0 && s.warmup_drift == 0.0 {
            // Exactly what the product below gives, without its `sin` and `exp`.
            return 1.0;
        }
        let ripple =
            1.0 + s.ripple_amplitude * (f64::from(s.ripple_periods) * phi + s.ripple_phase).sin();
        let warm = 1.0 + s.warmup_drift * (1.0 - (-t / s.warmup_time_constant).exp());
        ripple * warm
    }

    fn dead_zone(&self, torque: f64) -> f64 {
        let d = self.spec.dead_zone;
        if torque > d {
            torque - d
        } else if torque < -d {
            torque + d
        } else {
            0.0
        }
    }

    fn cogging(&self, phi: f64) -> f64 {
        let s = &self.spec;
        if s.cogging_amplitude == 0.0 {
            return 0.0;
        }
        s.cogging_amplitude * (f64::from(s.cogging_periods) * phi + s.cogging_phase).sin()
    }
}

impl<F: FrictionModel> SampledPlant for LabRig<F> {
    type State = FurutaState;

    fn step_sample(
        &self,
        state: &mut FurutaState,
        input: f64,
        h: f64,
    ) -> std::result::Result<(), DynamicsError> {
        if !input.is_finite() {
            return Err(DynamicsError::InvalidParameter {
                name: "u",
                value: input,
                reason: "input torque must be finite",
            });
        }
        let s = self.spec;
        let mut rs = self.state.get();
        // 1. D/A converter.
        let dac = if s.dac_step > 0.0 { (input / s.dac_step).round() * s.dac_step } else { input };
        // 2. Whole-sample delay: the FIFO's oldest entry leaves, `dac` enters.
        let n = s.delay_samples as usize;
        let new = if n == 0 {
            dac
        } else {
            let out = rs.fifo[0];
            rs.fifo.copy_within(1..n, 0);
            rs.fifo[n - 1] = dac;
            out
        };
        let old = rs.held;
        let chunks = CHUNKS.min(self.substeps).max(1);
        let sub = self.substeps.div_ceil(chunks);
        let dt = h / chunks as f64;
        let switch = s.delay_fraction * h;
        let t0 = self.start_time + rs.samples as f64 * h;
        // The lag's decay over a chunk is the same for every chunk: one `exp` per sample.
        let tau = s.motor_time_constant;
        let decay = if tau > 0.0 { (-dt / tau).exp() } else { 0.0 };
        let mut x = *state;
        for j in 0..chunks {
            let (a, b) = (j as f64 * dt, (j + 1) as f64 * dt);
            // 2'. Fractional delay: the command over the chunk (mean, if the switch is in it).
            let c = if switch <= a {
                new
            } else if switch >= b {
                old
            } else {
                (old * (switch - a) + new * (b - switch)) / dt
            };
            // 3. Lag: exact end value and mean over the chunk for a held `c`.
            let mean = if tau > 0.0 {
                let e = decay;
                let m = c + (rs.torque - c) * tau / dt * (1.0 - e);
                rs.torque = c + (rs.torque - c) * e;
                m
            } else {
                rs.torque = c;
                c
            };
            // 4–6. Amplifier, cogging, friction level.
            let torque = self.actuator.apply(self.dead_zone(mean))
                + self.cogging(x.phi)
                + s.disturbance_torque;
            self.plant.friction().set(self.level(x.phi, t0 + a));
            self.plant.step(&mut x, torque, dt, sub)?;
        }
        rs.held = new;
        rs.samples += 1;
        self.state.set(rs);
        *state = x;
        Ok(())
    }
}

impl<F: FrictionModel> ArmPlant for LabRig<F> {
    /// The friction at the level of the sample's last chunk (the trace's column).
    fn arm_friction(&self, x: &FurutaState) -> f64 {
        self.plant.friction().force(x.phi_dot, x.friction_state)
    }
}
