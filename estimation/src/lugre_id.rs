//! Staged identification of the LuGre model on the simulated pendulum (SPEC §4.4; the thesis
//! §5.4 found no method). Following Canudas de Wit et al. (1995), the parameters are split by
//! the regime that reveals them:
//!
//! 1. **Steady state** (`fc, fs, vs, σ2`). A PI speed loop holds the arm at a sequence of
//!    constant speeds; at each, after the bristle transient has died out, the means of the
//!    measured velocity and of the [`FrictionEstimator`] estimate give one point of the
//!    steady-state curve `F_ss(v) = sgn(v) g(v) + σ2 v`, fitted by [`fit_stribeck`].
//! 2. **Presliding stiffness** (`σ0`). From rest, a torque ramped slowly to a fraction of the
//!    identified `fs` deflects the contact without gross sliding; the displacement/force
//!    relation is fitted by [`fit_presliding_stiffness`].
//! 3. **Dynamics** (`σ0`, `σ1`). A torque step below break-away excites the presliding
//!    oscillation; its damping carries `σ1`. [`fit_lugre_dynamics`] fits both by output error,
//!    started from the stage-2 stiffness.
//!
//! The pendulum hangs down during all experiments (θ = π is stable for arm speeds
//! `|φ̇| < √(δ/Jp)`, ≈ 5.2 rad/s for the Lund pendulum), so no balancing controller is needed;
//! the pendulum's coupling is accounted for by the friction estimate.
//!
//! Each experiment is generic over the plant's friction model, so the same plan can be run on
//! a plant whose friction is not LuGre (to see how the method copes with model mismatch).

use friction_models::{FrictionModel, LuGre, LuGreParams, MicroDamping};
use furuta_dynamics::{Furuta, FurutaParams, FurutaState, SensorParams, Sensors};

use crate::error::{EstimationError, Result};
use crate::friction_estimate::FrictionEstimator;
use crate::nls::{
    FitReport, SteadyStateParams, StribeckFit, fit_lugre_dynamics, fit_presliding_stiffness,
    fit_stribeck,
};

/// PI speed loop on the arm velocity, `u = kp e + ki ∫e`, `e = φ̇_ref − φ̇`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct SpeedLoop {
    /// Proportional gain (N·m·s/rad). It must dominate the negative slope of the Stribeck
    /// curve, `max|g'| ≈ 0.86 (fs − fc)/vs`, or the loop stick-slips at low speed.
    pub kp: f64,
    /// Integral gain (N·m/rad).
    pub ki: f64,
}

/// The experiments of a staged LuGre identification.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct IdentificationPlan {
    /// Sample period of controller and measurements (s).
    pub h: f64,
    /// Sample period of the open-loop torque runs (stages 2 and 3), s. The presliding
    /// oscillation is fast (`ω = √(σ0/J)`, ≈ 130 rad/s for `σ0 = 30` on the Lund arm), and the
    /// sampled friction estimate and the output-error predictor both carry an `O((ωh)²)`
    /// error: measured `σ0` bias 1.6 % at 1 ms, 0.4 % at 0.5 ms, 0.1 % at 0.25 ms.
    pub torque_run_h: f64,
    /// Plant integration sub-steps per sample.
    pub substeps: usize,
    /// Set points of the constant-velocity runs (rad/s, signed, nonzero). They should reach
    /// well below and well above the Stribeck velocity.
    pub speeds: Vec<f64>,
    /// Duration of the smooth set-point ramp at the start of each run (s).
    pub ramp_time: f64,
    /// Arm travel after the ramp before averaging starts (rad): many bristle lengths
    /// `fs/σ0`, so the bristle state has settled.
    pub settle_distance: f64,
    /// Minimum settling time (s).
    pub min_settle_time: f64,
    /// Averaging window (s).
    pub average_time: f64,
    /// The speed loop.
    pub speed_loop: SpeedLoop,
    /// Largest torque of the presliding ramp, as a fraction of the identified `fs` (< 1).
    pub presliding_fraction: f64,
    /// Duration of the presliding ramp (s).
    pub presliding_ramp_time: f64,
    /// Torque of the step run, as a fraction of the identified `fs` (< 1).
    pub step_fraction: f64,
    /// Duration of the step run (s).
    pub step_duration: f64,
    /// The sensors the experiments measure with (noise, quantisation; seeded). The speed
    /// loop and the friction estimate see only these measurements.
    pub sensors: SensorParams,
}

impl Default for IdentificationPlan {
    /// 1 ms samples (0.25 ms for the torque runs), 13 speeds per direction from 0.01 to
    /// 2 rad/s, a stiff speed loop (`kp = 1`, `ki = 20`), a 2 s presliding ramp to 0.5 `fs`,
    /// a 1 s step of 0.5 `fs`, exact sensors.
    fn default() -> Self {
        let pos = [0.01, 0.02, 0.035, 0.05, 0.075, 0.1, 0.15, 0.2, 0.3, 0.5, 0.8, 1.2, 2.0];
        Self {
            h: 1e-3,
            torque_run_h: 2.5e-4,
            substeps: 10,
            speeds: pos.iter().copied().chain(pos.iter().map(|v| -v)).collect(),
            ramp_time: 1.0,
            settle_distance: 0.1,
            min_settle_time: 1.0,
            average_time: 1.0,
            speed_loop: SpeedLoop { kp: 1.0, ki: 20.0 },
            presliding_fraction: 0.5,
            presliding_ramp_time: 2.0,
            step_fraction: 0.5,
            step_duration: 1.0,
            sensors: SensorParams::ideal(),
        }
    }
}

impl IdentificationPlan {
    /// Checks the plan against the pendulum it will run on.
    ///
    /// # Errors
    /// [`EstimationError::InvalidParameter`] naming the first bad field (non-positive times
    /// or gains, fractions outside (0, 1), zero sub-steps, a zero speed or one that would
    /// destabilise the hanging pendulum).
    pub fn validate(&self, params: &FurutaParams) -> Result<()> {
        let positive = crate::error::positive;
        positive("h", self.h)?;
        positive("torque_run_h", self.torque_run_h)?;
        positive("ramp_time", self.ramp_time)?;
        positive("settle_distance", self.settle_distance)?;
        positive("min_settle_time", self.min_settle_time)?;
        positive("average_time", self.average_time)?;
        positive("kp", self.speed_loop.kp)?;
        positive("presliding_ramp_time", self.presliding_ramp_time)?;
        positive("step_duration", self.step_duration)?;
        if !(self.speed_loop.ki.is_finite() && self.speed_loop.ki >= 0.0) {
            return Err(EstimationError::InvalidParameter {
                name: "ki",
                value: self.speed_loop.ki,
                reason: "must be finite and non-negative",
            });
        }
        for (name, x) in [
            ("presliding_fraction", self.presliding_fraction),
            ("step_fraction", self.step_fraction),
        ] {
            if !(x > 0.0 && x < 1.0) {
                return Err(EstimationError::InvalidParameter {
                    name,
                    value: x,
                    reason: "must lie in (0, 1): the experiment must stay below break-away",
                });
            }
        }
        if self.substeps == 0 {
            return Err(EstimationError::InvalidParameter {
                name: "substeps",
                value: 0.0,
                reason: "must be at least 1",
            });
        }
        let limit = (params.delta() / params.jp()).sqrt();
        for &v in &self.speeds {
            if !(v.is_finite() && v != 0.0 && v.abs() < limit) {
                return Err(EstimationError::InvalidParameter {
                    name: "speeds",
                    value: v,
                    reason: "must be nonzero and below sqrt(delta/jp) (hanging pendulum stable)",
                });
            }
        }
        Ok(())
    }
}

/// Why a constant-velocity run failed when its loop did not hold the speed.
const STICK_SLIP: &str = "the speed loop did not hold a steady velocity (stick-slip?)";

/// How often [`LuGreIdentification::run`] doubles the speed loop's gains for a set point the
/// loop did not hold (up to 2⁴ = 16 times the plan's gains).
pub const SPEED_LOOP_RETRIES: usize = 4;

/// One point of the steady-state friction curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteadyPoint {
    /// The set point.
    pub set_point: f64,
    /// Mean measured velocity over the averaging window.
    pub velocity: f64,
    /// Standard deviation of the velocity over the window.
    pub velocity_std: f64,
    /// Mean friction estimate over the window.
    pub friction: f64,
}

/// A sampled record of an open-loop torque experiment, at the friction estimate's instants.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Record {
    /// Arm displacement from the start (rad).
    pub displacement: Vec<f64>,
    /// Arm velocity (rad/s).
    pub velocity: Vec<f64>,
    /// Friction estimate (N·m).
    pub friction: Vec<f64>,
}

fn smoothstep(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

fn hanging() -> FurutaState {
    FurutaState::at_rest(std::f64::consts::PI)
}

/// Holds the arm at `speed` with the plan's speed loop (pendulum hanging, from rest),
/// measuring with `sensors`, and returns the averaged steady-state point.
///
/// # Errors
/// [`EstimationError::InvalidParameter`] for a bad plan;
/// [`EstimationError::ExperimentFailed`] if the loop does not hold a steady velocity of the
/// right sign (velocity spread above 5 % of the set point plus three times the velocity
/// noise) or the estimate is unavailable; plant errors as [`EstimationError::Dynamics`].
pub fn constant_velocity_run<F: FrictionModel>(
    plant: &Furuta<F>,
    plan: &IdentificationPlan,
    speed: f64,
    sensors: &mut Sensors,
) -> Result<SteadyPoint> {
    const EXPERIMENT: &str = "constant velocity";
    plan.validate(plant.params())?;
    let h = plan.h;
    let settle = plan.min_settle_time.max(plan.settle_distance / speed.abs());
    let n_total = ((plan.ramp_time + settle + plan.average_time) / h).ceil() as usize;
    let n_avg = (plan.average_time / h).ceil() as usize;
    let mut est = FrictionEstimator::new(*plant.params(), h)?;
    let mut x = hanging();
    let (mut integral, mut u_prev) = (0.0, 0.0);
    let (mut sv, mut svv, mut sf, mut count) = (0.0, 0.0, 0.0, 0usize);
    for k in 0..n_total {
        let t = k as f64 * h;
        let y = sensors.measure(&x).as_vector();
        let f_hat = est.update(&y, u_prev);
        if k + n_avg >= n_total {
            let Some(f) = f_hat else {
                return Err(EstimationError::ExperimentFailed {
                    experiment: EXPERIMENT,
                    time: t,
                    reason: "no friction estimate (pendulum near horizontal)",
                });
            };
            let v = est.velocity();
            sv += v;
            svv += v * v;
            sf += f;
            count += 1;
        }
        let reference = speed * smoothstep(t / plan.ramp_time);
        let e = reference - y[3];
        let u = plan.speed_loop.kp * e + plan.speed_loop.ki * integral;
        integral += h * e;
        plant.step(&mut x, u, h, plan.substeps)?;
        u_prev = u;
    }
    let n = count.max(1) as f64;
    let velocity = sv / n;
    let velocity_std = (svv / n - velocity * velocity).max(0.0).sqrt();
    let allowed = 0.05 * speed.abs() + 3.0 * sensors.params().noise_std[3];
    if velocity * speed <= 0.0 || velocity_std > allowed {
        return Err(EstimationError::ExperimentFailed {
            experiment: EXPERIMENT,
            time: n_total as f64 * h,
            reason: STICK_SLIP,
        });
    }
    Ok(SteadyPoint { set_point: speed, velocity, velocity_std, friction: sf / n })
}

/// Applies the open-loop torque `torque(t)` for `duration` from rest (pendulum hanging,
/// contact unloaded) and records displacement, velocity and friction estimate as measured by
/// `sensors`, sampled every `plan.torque_run_h`.
///
/// # Errors
/// [`EstimationError::InvalidParameter`] for a bad plan or duration; plant errors as
/// [`EstimationError::Dynamics`]; [`EstimationError::ExperimentFailed`] if the estimate is
/// unavailable.
pub fn torque_run<F: FrictionModel>(
    plant: &Furuta<F>,
    plan: &IdentificationPlan,
    duration: f64,
    torque: impl Fn(f64) -> f64,
    sensors: &mut Sensors,
) -> Result<Record> {
    plan.validate(plant.params())?;
    crate::error::positive("duration", duration)?;
    let h = plan.torque_run_h;
    let n = (duration / h).ceil() as usize;
    let mut est = FrictionEstimator::new(*plant.params(), h)?;
    let mut x = hanging();
    let mut y = sensors.measure(&x).as_vector();
    let phi0 = y[2];
    let mut phi_prev = y[2];
    let mut u_prev = 0.0;
    let mut rec = Record::default();
    for k in 0..=n {
        let t = k as f64 * h;
        if k > 0 {
            y = sensors.measure(&x).as_vector();
        }
        match est.update(&y, u_prev) {
            Some(f) => {
                // The estimate refers to the midpoint of the last sample; so does this.
                rec.displacement.push(f64::midpoint(y[2], phi_prev) - phi0);
                rec.velocity.push(est.velocity());
                rec.friction.push(f);
            }
            None if k > 0 => {
                return Err(EstimationError::ExperimentFailed {
                    experiment: "torque run",
                    time: t,
                    reason: "no friction estimate (pendulum near horizontal)",
                });
            }
            None => {}
        }
        if k == n {
            break;
        }
        let u = torque(t);
        phi_prev = y[2];
        plant.step(&mut x, u, h, plan.substeps)?;
        u_prev = u;
    }
    Ok(rec)
}

/// The result of a staged LuGre identification.
#[derive(Debug, Clone, PartialEq)]
pub struct LuGreEstimate {
    /// The identified model (constant micro-damping).
    pub params: LuGreParams,
    /// Stage 1: the steady-state points.
    pub steady_points: Vec<SteadyPoint>,
    /// Stage 1: the Stribeck fit and its report.
    pub stribeck: StribeckFit,
    /// Stage 2: `σ0` from the presliding ramp.
    pub presliding_stiffness: f64,
    /// Stage 2: its fit report.
    pub presliding_report: FitReport,
    /// Stage 3: the dynamic fit report (`σ0`, `σ1`).
    pub dynamic_report: FitReport,
}

/// Relative errors `estimate/true − 1` of an identified LuGre model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LuGreErrors {
    /// Of `σ0`.
    pub sigma0: f64,
    /// Of `σ1`.
    pub sigma1: f64,
    /// Of `σ2`.
    pub viscous: f64,
    /// Of `fc`.
    pub coulomb: f64,
    /// Of `fs`.
    pub stiction: f64,
    /// Of `vs`.
    pub stribeck_velocity: f64,
}

impl From<&LuGreEstimate> for LuGreParams {
    fn from(estimate: &LuGreEstimate) -> Self {
        estimate.params
    }
}

impl From<LuGreEstimate> for LuGreParams {
    fn from(estimate: LuGreEstimate) -> Self {
        estimate.params
    }
}

impl LuGreEstimate {
    /// The identified model, checked.
    ///
    /// # Errors
    /// [`EstimationError::Friction`] when the fits gave a non-physical parameter.
    pub fn model(&self) -> Result<LuGre> {
        Ok(self.params.check()?)
    }

    /// Relative errors against the true parameters (for simulated plants).
    pub fn relative_errors(&self, truth: &LuGreParams) -> LuGreErrors {
        let r = |a: f64, b: f64| a / b - 1.0;
        let p = &self.params;
        LuGreErrors {
            sigma0: r(p.sigma0, truth.sigma0),
            sigma1: r(p.sigma1, truth.sigma1),
            viscous: r(p.viscous, truth.viscous),
            coulomb: r(p.coulomb, truth.coulomb),
            stiction: r(p.stiction, truth.stiction),
            stribeck_velocity: r(p.stribeck_velocity, truth.stribeck_velocity),
        }
    }
}

/// The staged LuGre identification (module docs).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct LuGreIdentification;

impl LuGreIdentification {
    /// Runs the plan's experiments on the pendulum `plant_params` whose arm friction is
    /// `friction` (the simulated plant's true friction, of any model) and fits a LuGre model.
    ///
    /// # Errors
    /// [`EstimationError::InvalidParameter`] for a bad plan, the errors of the experiments
    /// and fits, and [`EstimationError::Friction`] if the identified parameters do not form a
    /// valid LuGre model.
    pub fn run<F: FrictionModel>(
        plant_params: FurutaParams,
        friction: F,
        plan: &IdentificationPlan,
    ) -> Result<LuGreEstimate> {
        plan.validate(&plant_params)?;
        let plant = Furuta::new(plant_params, friction);
        let mut sensors = plan.sensors.check()?;

        // Stage 1: steady-state curve. A speed loop too soft for the curve's negative slope
        // stick-slips at low speed (kp must exceed about 0.86 (fs − fc)/vs: 3.4 for
        // fs/fc = 5, vs = 0.1); the plan cannot know the slope before this stage, so a run
        // that did not hold its speed is repeated with the gains doubled, up to
        // `SPEED_LOOP_RETRIES` times.
        let steady_points = plan
            .speeds
            .iter()
            .map(|&v| {
                let mut stiffer = plan.clone();
                let mut attempt = 0;
                loop {
                    match constant_velocity_run(&plant, &stiffer, v, &mut sensors) {
                        Err(EstimationError::ExperimentFailed { reason, .. })
                            if reason == STICK_SLIP && attempt < SPEED_LOOP_RETRIES =>
                        {
                            attempt += 1;
                            stiffer.speed_loop.kp *= 2.0;
                            stiffer.speed_loop.ki *= 2.0;
                        }
                        other => break other,
                    }
                }
            })
            .collect::<Result<Vec<_>>>()?;
        let v: Vec<f64> = steady_points.iter().map(|p| p.velocity).collect();
        let f: Vec<f64> = steady_points.iter().map(|p| p.friction).collect();
        let stribeck = fit_stribeck(&v, &f)?;
        let ss = SteadyStateParams {
            coulomb: stribeck.coulomb,
            stiction: stribeck.stiction,
            stribeck_velocity: stribeck.stribeck_velocity,
            viscous: stribeck.viscous,
        };

        // Stage 2: presliding ramp.
        let top = plan.presliding_fraction * ss.stiction;
        let ramp = plan.presliding_ramp_time;
        let rec = torque_run(&plant, plan, ramp, |t| top * t / ramp, &mut sensors)?;
        let bristle: Vec<f64> =
            rec.friction.iter().zip(&rec.velocity).map(|(f, v)| f - ss.viscous * v).collect();
        let (presliding_stiffness, presliding_report) =
            fit_presliding_stiffness(&rec.displacement, &bristle, ss.stiction)?;

        // Stage 3: torque step, output-error fit of σ0 and σ1.
        let step = plan.step_fraction * ss.stiction;
        let rec = torque_run(&plant, plan, plan.step_duration, |_| step, &mut sensors)?;
        let (sigma0, sigma1, dynamic_report) = fit_lugre_dynamics(
            &ss,
            &rec.velocity,
            &rec.friction,
            plan.torque_run_h,
            presliding_stiffness,
        )?;

        let params = LuGreParams {
            sigma0,
            sigma1,
            viscous: ss.viscous,
            coulomb: ss.coulomb,
            stiction: ss.stiction,
            stribeck_velocity: ss.stribeck_velocity,
            micro_damping: MicroDamping::Constant,
        };
        params.check()?;
        Ok(LuGreEstimate {
            params,
            steady_points,
            stribeck,
            presliding_stiffness,
            presliding_report,
            dynamic_report,
        })
    }
}
