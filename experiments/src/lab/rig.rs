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

use crate::error::{ExperimentError, Result};
use crate::sim::ArmPlant;
pub use crate::spec::rig::{MAX_DELAY_SAMPLES, RigSpec};

/// Chunks per sample in which [`LabRig`] integrates (at most; fewer if the plant takes fewer
/// sub-steps).
pub const CHUNKS: usize = 10;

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
