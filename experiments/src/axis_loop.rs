//! The closed loop of a single-axis scenario (`[plant] kind = "axis"`, issue 27): the axis
//! behind its actuator and sensors as the loop's [`ArmPlant`], an LQ position controller
//! (hold or tracking) and its cost.
//!
//! The loop is the pendulum's ([`crate::sim::ClosedLoop`]) with the axis's position and
//! velocity in the `phi`, `phi_dot` slots of its state and measurement (the pendulum's
//! `theta`, `theta_dot` stay 0): every compensator (static map, PI, friction feedback with
//! the axis's `F̂ = u − J â`, observer) and observer (Dahl, LuGre, disturbance, adaptive)
//! runs on it unchanged.
//!
//! # Modes
//!
//! - `position`: hold `x = 0` (from the axis spec's initial position).
//! - `velocity` with `A`, `ω`: track the position whose velocity is the thesis's reference
//!   `v_ref(t) = A sin(−ω t)`, `x_ref(t) = (A/ω)(cos ω t − 1)` (starting at rest at 0;
//!   it reverses every `π/ω`, where friction bites).
//!
//! The controller is `u = J a_ref − factor · L (x − x_ref, v − v_ref)` with the LQ gain `L`
//! of the double integrator `J a = u` (CARE, or ZOH and DARE), the acceleration feedforward
//! `J a_ref` from the controller's model. Default weights [`AXIS_Q`] and `R = 1/J²`: closed-loop
//! poles at `10 e^{±3iπ/4}` rad/s (natural frequency 10 rad/s, damping 0.71 up to the
//! velocity weight) for any `J`. `[design] q, r` change them; the cost `J` of SPEC §6 is
//! always measured with `Q = diag(AXIS_Q)` and `R = 1/J²` on `(x − x_ref, v − v_ref)`.

use control::ControlError;
use control::compensator::Compensator;
use control::controller::Controller;
use control::discretize::zoh_static;
use control::lq::{dlqr_static, lqr_static};
use control::weights::Weights;
use friction_models::{AnyFriction, FrictionModel};
use furuta_dynamics::{
    Actuator, Axis, AxisParams, AxisSensorParams, AxisSensors, AxisState, DynamicsError,
    FurutaState, Measurement, SampledPlant,
};
use nalgebra::{Matrix2, RowVector2, SVector, Vector2};
use observers::FrictionObserver;

use crate::axis_spec::AxisSpec;
use crate::error::{ExperimentError, Result};
use crate::estimate::LoopEstimator;
use crate::lq_weights;
use crate::sim::{
    ArmPlant, ClosedLoop, CostMetric, EstimateSource, Identifier, LoopSettings, MeasurementModel,
    Recorder, RunOutcome,
};
use crate::spec::{
    CompensatorSpec, DesignKind, LugreSource, ModeSpec, PlantSpec, ScenarioSpec, SensorSpec,
};

/// The plant named by [`ExperimentError::WrongPlant`] for an axis.
pub const AXIS: &str = "single axis (`[plant] kind = \"axis\"`)";
/// The plant named by [`ExperimentError::WrongPlant`] for the pendulum.
pub const PENDULUM: &str = "Furuta pendulum";

/// Default diagonal state weight of an axis design and of its cost, on
/// `(x − x_ref, v − v_ref)`; with `R = 1/J²` the poles sit at 10 rad/s.
pub const AXIS_Q: [f64; 2] = [1e4, 1.0];

/// The default input weight `R = 1/J²` of an axis with inertia `J`: the cost of the
/// commanded acceleration `u/J`, so that the design does not depend on the units of `J`.
pub fn axis_r(inertia: f64) -> f64 {
    1.0 / (inertia * inertia)
}

/// The axis's reference: hold 0, or the sinusoidal track of the [module docs](self).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AxisReference {
    /// `x_ref = 0`.
    Hold,
    /// `v_ref = A sin(−ω t)`, `x_ref = (A/ω)(cos ω t − 1)`.
    Sine {
        /// `A` (rad/s or m/s).
        amplitude: f64,
        /// `ω` (rad/s).
        angular_frequency: f64,
    },
}

impl AxisReference {
    /// The reference of a mode.
    ///
    /// # Errors
    /// A non-finite amplitude or frequency.
    pub fn of(mode: &ModeSpec) -> Result<Self> {
        match *mode {
            ModeSpec::Position => Ok(Self::Hold),
            ModeSpec::Velocity { amplitude, angular_frequency } => {
                for (name, value) in
                    [("mode.amplitude", amplitude), ("mode.angular_frequency", angular_frequency)]
                {
                    if !value.is_finite() {
                        return Err(ExperimentError::InvalidParameter {
                            name,
                            value,
                            reason: "must be finite",
                        });
                    }
                }
                Ok(Self::Sine { amplitude, angular_frequency })
            }
        }
    }

    /// `(x_ref, v_ref, a_ref)` at `t`.
    #[inline]
    pub fn at(&self, t: f64) -> (f64, f64, f64) {
        match *self {
            Self::Hold => (0.0, 0.0, 0.0),
            Self::Sine { amplitude: a, angular_frequency: w } => {
                let (s, c) = (w * t).sin_cos();
                // (cos ωt − 1)/ω = −2 sin²(ωt/2)/ω, finite (→ 0) as ω → 0.
                let x = if w == 0.0 { 0.0 } else { -2.0 * a * (0.5 * w * t).sin().powi(2) / w };
                (x, -a * s, -a * w * c)
            }
        }
    }
}

/// `u = J a_ref − factor · L (x − x_ref, v − v_ref)` on the measured `(phi, phi_dot)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisController {
    gain: RowVector2<f64>,
    factor: f64,
    inertia: f64,
    reference: AxisReference,
}

impl AxisController {
    /// The LQ design for the model inertia `inertia` with `weights`, times `factor`.
    ///
    /// # Errors
    /// A non-positive factor or inertia, or a failed Riccati solve.
    pub fn design(
        inertia: f64,
        weights: &Weights<2>,
        kind: DesignKind,
        h: f64,
        factor: f64,
        reference: AxisReference,
    ) -> Result<Self> {
        for (name, value) in [("design.factor", factor), ("plant.inertia", inertia)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(ExperimentError::InvalidParameter {
                    name,
                    value,
                    reason: "must be finite and positive",
                });
            }
        }
        let a = Matrix2::new(0.0, 1.0, 0.0, 0.0);
        let b = Vector2::new(0.0, 1.0 / inertia);
        let design = match kind {
            DesignKind::Continuous => lqr_static(&a, &b, &weights.q, weights.r)?,
            DesignKind::Discrete => {
                let (ad, bd) = zoh_static::<2, 1>(&a, &b, h)?;
                dlqr_static(&ad, &Vector2::from(bd), &weights.q, weights.r)?
            }
        };
        Ok(Self { gain: design.gain, factor, inertia, reference })
    }

    /// The gain `L` (without the factor).
    pub fn gain(&self) -> &RowVector2<f64> {
        &self.gain
    }
}

impl Controller for AxisController {
    type Measurement = Measurement;
    #[inline]
    fn control(&mut self, t: f64, y: &Measurement) -> std::result::Result<f64, ControlError> {
        let (x, v, a) = self.reference.at(t);
        let e = Vector2::new(y.phi - x, y.phi_dot - v);
        Ok(self.inertia * a - self.factor * (self.gain * e)[0])
    }
    fn reset(&mut self) {}
}

/// The cost of an axis run: `Q = diag(AXIS_Q)`, `R = 1/J²` on the true `(x − x_ref, v − v_ref)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisMetric {
    /// The reference.
    pub reference: AxisReference,
    /// `R`.
    pub r: f64,
}

impl CostMetric<2> for AxisMetric {
    #[inline]
    fn cost_state(&self, t: f64, x: &FurutaState) -> SVector<f64, 2> {
        let (xr, vr, _) = self.reference.at(t);
        Vector2::new(x.phi - xr, x.phi_dot - vr)
    }
    fn reference(&self, t: f64) -> f64 {
        self.reference.at(t).0
    }
    fn weights(&self) -> (SVector<f64, 2>, f64) {
        (SVector::from(AXIS_Q), self.r)
    }
}

/// An axis behind an actuator, with a fixed number of sub-steps per sample, as the loop's
/// plant (position and velocity in the `phi`, `phi_dot` slots).
#[derive(Debug, Clone, Copy)]
pub struct AxisRig<'p, F> {
    /// The axis with its friction.
    pub axis: &'p Axis<F>,
    /// Command → delivered force.
    pub actuator: Actuator,
    /// Sub-steps per sample.
    pub substeps: usize,
}

impl<F: FrictionModel> SampledPlant for AxisRig<'_, F> {
    type State = FurutaState;

    #[inline]
    fn step_sample(
        &self,
        state: &mut FurutaState,
        input: f64,
        h: f64,
    ) -> std::result::Result<(), DynamicsError> {
        let mut x = AxisState {
            position: state.phi,
            velocity: state.phi_dot,
            friction_state: state.friction_state,
        };
        self.axis.step(&mut x, self.actuator.apply(input), h, self.substeps)?;
        state.phi = x.position;
        state.phi_dot = x.velocity;
        state.friction_state = x.friction_state;
        Ok(())
    }
}

impl<F: FrictionModel> ArmPlant for AxisRig<'_, F> {
    fn arm_friction(&self, x: &FurutaState) -> f64 {
        self.axis.friction().force(x.phi_dot, x.friction_state)
    }
}

/// The axis's sensors as the loop's measurement model.
#[derive(Debug, Clone)]
pub struct AxisMeasurements(pub AxisSensors);

impl MeasurementModel for AxisMeasurements {
    #[inline]
    fn measure(&mut self, x: &FurutaState) -> Measurement {
        let m = self.0.measure(&AxisState {
            position: x.phi,
            velocity: x.phi_dot,
            friction_state: x.friction_state,
        });
        Measurement { theta: 0.0, theta_dot: 0.0, phi: m.position, phi_dot: m.velocity }
    }
}

fn axis_of(spec: &ScenarioSpec) -> Result<&AxisSpec> {
    spec.plant.axis().ok_or(ExperimentError::WrongPlant { option: "plant", plant: PENDULUM })
}

/// The inertia the controller knows: the `model` axis's, else the plant's.
///
/// # Errors
/// Not an axis scenario, or an invalid inertia.
pub fn model_inertia(spec: &ScenarioSpec) -> Result<f64> {
    match &spec.model {
        Some(PlantSpec::Axis(m)) => m.inertia(),
        Some(_) => Err(ExperimentError::WrongPlant { option: "model", plant: AXIS }),
        None => axis_of(spec)?.inertia(),
    }
}

/// The design weights of an axis scenario: `[design] q, r`, else [`AXIS_Q`] and `R = 1/J²`.
///
/// # Errors
/// Invalid weights or inertia.
pub fn weights(spec: &ScenarioSpec) -> Result<Weights<2>> {
    let j = model_inertia(spec)?;
    lq_weights::resolve(spec.design.q.as_ref(), spec.design.r, Weights::diagonal(AXIS_Q, axis_r(j)))
}

/// The controller of an axis scenario.
///
/// # Errors
/// Invalid weights, inertia, factor or reference, or a failed design.
pub fn controller(spec: &ScenarioSpec) -> Result<AxisController> {
    AxisController::design(
        model_inertia(spec)?,
        &weights(spec)?,
        spec.design.kind,
        spec.sample_period,
        spec.design.factor,
        AxisReference::of(&spec.mode)?,
    )
}

/// Checks the axis-specific parts of a spec, with the table each belongs to: the inertia,
/// the sensors, and that no option of the pendulum is set (`sensors`, `rig`,
/// `initial_theta`, a pendulum `model`, the staged LuGre identification, which runs the
/// pendulum's experiments).
///
/// # Errors
/// The table and the first error.
pub fn check(spec: &ScenarioSpec) -> std::result::Result<(), Box<(&'static str, ExperimentError)>> {
    let at = |context: &'static str| move |e: ExperimentError| Box::new((context, e));
    let not = |option: &'static str| {
        Box::new((option, ExperimentError::WrongPlant { option, plant: AXIS }))
    };
    let axis = axis_of(spec).map_err(at("plant"))?;
    axis.inertia().map_err(at("plant"))?;
    if spec.sensors != SensorSpec::default() {
        return Err(not("sensors"));
    }
    if spec.rig.is_some() {
        return Err(not("rig"));
    }
    if spec.initial_theta != crate::spec::ScenarioSpec::DEFAULT_INITIAL_THETA {
        return Err(not("initial_theta"));
    }
    model_inertia(spec).map_err(at("model"))?;
    let staged = |p: &LugreSource| *p == LugreSource::Identified;
    let staged_lugre = match &spec.compensator {
        CompensatorSpec::LugreObserver(o) => staged(&o.parameters),
        CompensatorSpec::AdaptiveLugreObserver(o) => staged(&o.parameters),
        _ => false,
    };
    if staged_lugre {
        return Err(Box::new((
            "compensator",
            ExperimentError::WrongPlant { option: "compensator.parameters", plant: AXIS },
        )));
    }
    sensors(spec, axis).map_err(at("plant.sensors"))?;
    if !axis.initial_position.is_finite() {
        return Err(Box::new((
            "plant",
            ExperimentError::InvalidParameter {
                name: "plant.initial_position",
                value: axis.initial_position,
                reason: "must be finite",
            },
        )));
    }
    controller(spec).map_err(at("design"))?;
    Ok(())
}

fn sensors(spec: &ScenarioSpec, axis: &AxisSpec) -> Result<AxisSensors> {
    Ok(AxisSensorParams {
        resolution: axis.sensors.resolution,
        noise_std: axis.sensors.noise_std,
        delay_samples: axis.sensors.delay_samples,
        seed: spec.seed,
    }
    .check()?)
}

/// The loop's parts chosen by the later stages (the axis's copy of `build::LoopChoice`,
/// which this module cannot name: `build` dispatches here).
#[derive(Debug)]
pub struct AxisParts<K, O> {
    /// The compensator.
    pub compensator: K,
    /// The observer.
    pub observer: O,
    /// Which estimate the compensator receives.
    pub estimate_source: EstimateSource,
    /// The identifier fed during the run.
    pub identifier: Identifier,
}

/// The axis of a spec with its sub-steps: the spec's `substeps` or the axis's default.
///
/// # Errors
/// An invalid inertia.
pub fn axis<F: FrictionModel>(spec: &ScenarioSpec, friction: F) -> Result<(Axis<F>, usize)> {
    let j = axis_of(spec)?.inertia()?;
    let axis = Axis::new(AxisParams { inertia: j }.check()?, friction);
    let substeps = spec.substeps.unwrap_or_else(|| axis.substeps_for(spec.sample_period));
    Ok((axis, substeps))
}

/// Runs one closed loop of the axis scenario `spec` over `horizon` (`build::simulate`
/// dispatches here).
///
/// # Errors
/// Invalid parameters, a failed design, or those of [`ClosedLoop::run`].
pub fn simulate<K, O, R>(
    spec: &ScenarioSpec,
    friction: AnyFriction,
    actuator: Actuator,
    horizon: f64,
    parts: AxisParts<K, O>,
    recorder: &mut R,
) -> Result<RunOutcome>
where
    K: Compensator,
    O: FrictionObserver,
    R: Recorder,
{
    // The stiff bristle models get their own monomorphic loop; the rest run through the enum.
    match friction {
        AnyFriction::LuGre(m) => run_on(spec, m, actuator, horizon, parts, recorder),
        AnyFriction::Dahl(m) => run_on(spec, m, actuator, horizon, parts, recorder),
        other => run_on(spec, other, actuator, horizon, parts, recorder),
    }
}

fn run_on<F, K, O, R>(
    spec: &ScenarioSpec,
    friction: F,
    actuator: Actuator,
    horizon: f64,
    parts: AxisParts<K, O>,
    recorder: &mut R,
) -> Result<RunOutcome>
where
    F: FrictionModel,
    K: Compensator,
    O: FrictionObserver,
    R: Recorder,
{
    let axis_spec = axis_of(spec)?;
    let (axis, substeps) = axis(spec, friction)?;
    let rig = AxisRig { axis: &axis, actuator, substeps };
    let controller = controller(spec)?;
    // The cost is the plant's (a model error changes the controller, not the criterion).
    let metric =
        AxisMetric { reference: AxisReference::of(&spec.mode)?, r: axis_r(axis_spec.inertia()?) };
    let estimator = LoopEstimator::axis(model_inertia(spec)?, spec.sample_period)?;
    let initial = FurutaState {
        theta: 0.0,
        theta_dot: 0.0,
        phi: axis_spec.initial_position,
        phi_dot: 0.0,
        friction_state: 0.0,
    };
    ClosedLoop::new(&rig, controller)
        .with_compensator(parts.compensator)
        .with_observer(parts.observer, parts.estimate_source)
        .with_sensors(AxisMeasurements(sensors(spec, axis_spec)?))
        .with_estimator(estimator)
        .with_identifier(parts.identifier)
        .run(&metric, &LoopSettings::new(spec.sample_period, horizon, initial), recorder)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_design_puts_the_poles_at_ten_rad_per_second() {
        for j in [1e-4, 1.0, 30.0] {
            let c = AxisController::design(
                j,
                &Weights::diagonal(AXIS_Q, axis_r(j)),
                DesignKind::Continuous,
                1e-3,
                1.0,
                AxisReference::Hold,
            )
            .unwrap();
            // In the acceleration u/J the design is the double integrator's with R = 1:
            // L/J = (√q1, √(q2 + 2√q1)), closed loop s² + (L2/J) s + L1/J, ω² = √q1 = 100.
            let (l1, l2) = (c.gain()[0] / j, c.gain()[1] / j);
            assert!((l1 - 100.0).abs() < 1e-6 * 100.0, "{l1}");
            let expected = (2.0 * 100.0 + AXIS_Q[1]).sqrt();
            assert!((l2 - expected).abs() < 1e-6 * expected, "{l2} vs {expected}");
        }
    }

    #[test]
    fn sine_reference_is_consistent() {
        let r = AxisReference::Sine { amplitude: 0.3, angular_frequency: 2.0 };
        let h = 1e-6;
        for t in [0.0, 0.4, 1.7] {
            let (x0, v0, a0) = r.at(t);
            let (x1, v1, _) = r.at(t + h);
            assert!(((x1 - x0) / h - v0).abs() < 1e-5);
            assert!(((v1 - v0) / h - a0).abs() < 1e-5);
        }
        assert_eq!(r.at(0.0).0, 0.0);
    }
}
