//! The four LuGre experiments of Canudas de Wit, Olsson, Åström and Lischinsky (IEEE TAC
//! 40(3), 1995), SPEC §2.1: presliding, frictional lag, varying break-away force and stick-slip.
//!
//! Pure numerics: each function runs one experiment and returns its time series in SI units
//! (s, m, m/s, N). The defaults use [`LuGre::canudas_1995`] (unit mass, `σ0 = 1e5 N/m`,
//! `σ1 = √1e5 N·s/m`, `σ2 = 0.4 N·s/m`, `fc = 1 N`, `fs = 1.5 N`, `vs = 1e-3 m/s`); the
//! `*_with` variants take any [`FrictionModel`] and a configuration.
//!
//! # Integration method
//!
//! The mass obeys `ẋ = v`, `v̇ = u(t, x, v) − F` (unit mass). [`unit_mass_step`] advances it by a
//! fixed step `h` with an explicit midpoint (predictor–corrector) scheme in which the friction
//! state is never stepped explicitly: over each step the bristle is advanced by the model's
//! exact update [`FrictionModel::advance`] with the velocity held at the step's midpoint
//! estimate, and the friction force is the model's force at the step-mean bristle deflection
//! (exact for models linear in `z` such as Dahl and LuGre when the mean is exact; here the
//! trapezoidal mean). The scheme is second-order accurate and stable for any bristle
//! stiffness; the remaining step limits are the mechanical ones, `h ≪ 1/√σ0` (the presliding
//! spring, 3 ms here) and `h σ1 ≪ 1` (the micro-damping acts explicitly, 3 ms here), which the
//! default `h = 10 µs` satisfies by a factor 300. The tests check convergence by halving `h`
//! and compare with a classical RK4 at a 100× smaller step.

use crate::error::{FrictionError, Result};
use crate::lugre::LuGre;
use crate::traits::FrictionModel;

/// Position, velocity and friction state of the unit mass.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct UnitMassState {
    /// Position `x` (m).
    pub position: f64,
    /// Velocity `v = ẋ` (m/s).
    pub velocity: f64,
    /// The friction model's state (the bristle deflection `z`, m, for Dahl and LuGre).
    pub bristle: f64,
}

/// One step of `ẍ = u(t, x, v) − F` for a unit mass (see the module docs for the scheme).
///
/// `applied(t, x, v)` is the driving force. Returns the new state and the mean friction force
/// over the step.
#[inline]
pub fn unit_mass_step<M, A>(
    model: &M,
    state: UnitMassState,
    time: f64,
    step: f64,
    applied: &A,
) -> (UnitMassState, f64)
where
    M: FrictionModel + ?Sized,
    A: Fn(f64, f64, f64) -> f64,
{
    let UnitMassState { position: x0, velocity: v0, bristle: z0 } = state;
    let h = step;
    // Predictor: velocity held at its initial value.
    let u0 = applied(time, x0, v0);
    let z_pred = model.advance(v0, z0, h);
    let f_pred = model.force_with_applied(v0, f64::midpoint(z0, z_pred), u0);
    let v_pred = v0 + h * (u0 - f_pred);
    let x_pred = x0 + 0.5 * h * (v0 + v_pred);
    // Corrector: everything at the midpoint.
    let v_mid = f64::midpoint(v0, v_pred);
    let u_mid = applied(time + 0.5 * h, f64::midpoint(x0, x_pred), v_mid);
    let z1 = model.advance(v_mid, z0, h);
    let friction = model.force_with_applied(v_mid, f64::midpoint(z0, z1), u_mid);
    let v1 = v0 + h * (u_mid - friction);
    let x1 = x0 + 0.5 * h * (v0 + v1);
    (UnitMassState { position: x1, velocity: v1, bristle: z1 }, friction)
}

/// The largest number of integration steps a configuration may ask for.
const MAX_STEPS: f64 = 1e9;

fn invalid(name: &'static str, value: f64, reason: &'static str) -> FrictionError {
    FrictionError::InvalidParameter { model: "golden", name, value, reason }
}

fn check_positive(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(invalid(name, value, "must be positive and finite"))
    }
}

/// Number of steps of length `step` in `duration`, validated.
fn step_count(duration: f64, step: f64) -> Result<usize> {
    check_positive("step", step)?;
    check_positive("duration", duration)?;
    let n = (duration / step).round();
    if n > MAX_STEPS {
        return Err(invalid("step", step, "too many steps for the duration"));
    }
    Ok((n as usize).max(1))
}

fn check_record_every(record_every: usize) -> Result<()> {
    if record_every == 0 { Err(invalid("record_every", 0.0, "must be at least 1")) } else { Ok(()) }
}

// ---------------------------------------------------------------------------------------------
// 1. Presliding

/// Configuration of [`presliding_with`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PreslidingConfig {
    /// Peak applied force `P` (N); 1.425 N, below `fs`, in SPEC §2.1.
    pub peak_force: f64,
    /// Duration of one ramp between 0 and `±P` (s).
    pub ramp_time: f64,
    /// Integration step (s).
    pub step: f64,
    /// Record every `n`-th step.
    pub record_every: usize,
}

impl Default for PreslidingConfig {
    fn default() -> Self {
        Self { peak_force: 1.425, ramp_time: 2.0, step: 1e-5, record_every: 100 }
    }
}

/// Presliding displacement under a slow force cycle.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Presliding {
    /// Time (s).
    pub time: Vec<f64>,
    /// Applied force `u` (N).
    pub applied_force: Vec<f64>,
    /// Friction force `F` (N).
    pub friction_force: Vec<f64>,
    /// Displacement of the mass from its start `x` (m).
    pub displacement: Vec<f64>,
    /// Velocity `v` (m/s).
    pub velocity: Vec<f64>,
    /// Bristle deflection `z` (m).
    pub bristle: Vec<f64>,
}

/// The presliding force profile: piecewise linear through `0 → P → −P → P → 0`, each
/// segment between 0 and ±P lasting `ramp_time` (so `P → −P` lasts `2 ramp_time`); total
/// `6 ramp_time`. The last rise from `−P` to `P` closes the hysteresis loop of the fall.
pub fn presliding_force(config: &PreslidingConfig, time: f64) -> f64 {
    let p = config.peak_force;
    let s = time / config.ramp_time;
    if s <= 0.0 {
        0.0
    } else if s <= 1.0 {
        p * s
    } else if s <= 3.0 {
        p * (2.0 - s)
    } else if s <= 5.0 {
        p * (s - 4.0)
    } else if s <= 6.0 {
        p * (6.0 - s)
    } else {
        0.0
    }
}

/// Presliding (SPEC §2.1, experiment 1) with [`LuGre::canudas_1995`] and the default config.
pub fn presliding() -> Presliding {
    run_presliding(&LuGre::canudas_1995(), &PreslidingConfig::default())
}

/// Presliding with any model and configuration; the mass starts at rest with `z = 0`.
///
/// # Errors
/// [`FrictionError::InvalidParameter`] for a non-positive step, ramp time, peak force or
/// `record_every`.
pub fn presliding_with<M: FrictionModel + ?Sized>(
    model: &M,
    config: &PreslidingConfig,
) -> Result<Presliding> {
    check_positive("peak_force", config.peak_force)?;
    check_positive("ramp_time", config.ramp_time)?;
    step_count(6.0 * config.ramp_time, config.step)?;
    check_record_every(config.record_every)?;
    Ok(run_presliding(model, config))
}

fn run_presliding<M: FrictionModel + ?Sized>(model: &M, config: &PreslidingConfig) -> Presliding {
    let h = config.step;
    let n = (6.0 * config.ramp_time / h).round() as usize;
    let applied = |t: f64, _x: f64, _v: f64| presliding_force(config, t);
    let mut out = Presliding::default();
    let mut state = UnitMassState::default();
    for k in 0..=n {
        let t = k as f64 * h;
        let (next, _) = unit_mass_step(model, state, t, h, &applied);
        if k % config.record_every == 0 || k == n {
            let u = presliding_force(config, t);
            out.time.push(t);
            out.applied_force.push(u);
            out.friction_force.push(model.force_with_applied(state.velocity, state.bristle, u));
            out.displacement.push(state.position);
            out.velocity.push(state.velocity);
            out.bristle.push(state.bristle);
        }
        state = next;
    }
    out
}

// ---------------------------------------------------------------------------------------------
// 2. Frictional lag

/// Configuration of [`frictional_lag_with`]: imposed velocity `v(t) = a (cos ωt + b/a)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LagConfig {
    /// Amplitude `a` of the velocity oscillation (m/s); 1e-3 in SPEC §2.1.
    pub amplitude: f64,
    /// Mean velocity (m/s); 1.5e-3 in SPEC §2.1.
    pub mean_velocity: f64,
    /// Integration steps per period `2π/ω`.
    pub steps_per_period: usize,
    /// Periods run before the recorded one, to let the start transient die out.
    pub settle_periods: usize,
    /// Record every `n`-th step of the recorded period.
    pub record_every: usize,
}

impl Default for LagConfig {
    fn default() -> Self {
        Self {
            amplitude: 1e-3,
            mean_velocity: 1.5e-3,
            steps_per_period: 20_000,
            settle_periods: 2,
            record_every: 20,
        }
    }
}

/// One friction–velocity loop of the frictional-lag experiment.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LagLoop {
    /// Angular frequency `ω` of the imposed velocity (rad/s).
    pub omega: f64,
    /// Time within the recorded (last) period, from its start (s).
    pub time: Vec<f64>,
    /// Imposed velocity (m/s).
    pub velocity: Vec<f64>,
    /// Friction force (N).
    pub friction: Vec<f64>,
    /// Signed loop area `∮ F dv` over the recorded period (N·m/s), by the trapezoidal rule
    /// over every integration step. Positive when the friction on the accelerating branch
    /// exceeds that on the decelerating branch (friction lags the velocity); it measures how
    /// wide the hysteresis loop is.
    pub loop_area: f64,
}

/// Frictional lag (SPEC §2.1, experiment 2) with [`LuGre::canudas_1995`], default config.
///
/// # Errors
/// [`FrictionError::InvalidParameter`] (`name: "omega"`) for an `ω` that is not positive and
/// finite: at `ω = 0` the loop has no period (the area came out NaN).
pub fn frictional_lag(omegas: &[f64]) -> Result<Vec<LagLoop>> {
    frictional_lag_with(&LuGre::canudas_1995(), omegas, &LagConfig::default())
}

/// Frictional lag with any model. The bristle starts at the steady state of `v(0)` and is
/// advanced by the exact update with `v` held at each step's midpoint.
///
/// # Errors
/// [`FrictionError::InvalidParameter`] for a non-positive `ω`, amplitude, step or record
/// count.
pub fn frictional_lag_with<M: FrictionModel + ?Sized>(
    model: &M,
    omegas: &[f64],
    config: &LagConfig,
) -> Result<Vec<LagLoop>> {
    check_positive("amplitude", config.amplitude)?;
    if !config.mean_velocity.is_finite() {
        return Err(invalid("mean_velocity", config.mean_velocity, "must be finite"));
    }
    if config.steps_per_period < 8 {
        return Err(invalid(
            "steps_per_period",
            config.steps_per_period as f64,
            "must be at least 8",
        ));
    }
    if (config.steps_per_period as f64) * (config.settle_periods as f64 + 1.0) > MAX_STEPS {
        return Err(invalid("steps_per_period", config.steps_per_period as f64, "too many steps"));
    }
    check_record_every(config.record_every)?;
    for &w in omegas {
        check_positive("omega", w)?;
    }
    Ok(omegas.iter().map(|&w| run_lag(model, w, config)).collect())
}

fn run_lag<M: FrictionModel + ?Sized>(model: &M, omega: f64, config: &LagConfig) -> LagLoop {
    let velocity = |t: f64| config.amplitude * (omega * t).cos() + config.mean_velocity;
    let period = core::f64::consts::TAU / omega;
    let per = config.steps_per_period;
    let h = period / per as f64;
    let mut z = model.steady_state(velocity(0.0));
    let mut out = LagLoop { omega, ..LagLoop::default() };
    let start = config.settle_periods * per;
    let mut previous: Option<(f64, f64)> = None;
    for k in 0..=start + per {
        let t = k as f64 * h;
        let v = velocity(t);
        let f = model.force(v, z);
        if k >= start {
            if let Some((v_prev, f_prev)) = previous {
                out.loop_area += f64::midpoint(f, f_prev) * (v - v_prev);
            }
            previous = Some((v, f));
            if (k - start) % config.record_every == 0 {
                out.time.push(t - start as f64 * h);
                out.velocity.push(v);
                out.friction.push(f);
            }
        }
        z = model.advance(velocity(t + 0.5 * h), z, h);
    }
    out
}

// ---------------------------------------------------------------------------------------------
// 3. Varying break-away force

/// Configuration of [`breakaway_with`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BreakawayConfig {
    /// The velocity (m/s) whose first crossing gives [`Breakaway::sliding_onset_force`];
    /// default `vs = 1e-3 m/s`, where the friction leaves the stiction regime.
    pub sliding_velocity: f64,
    /// The ramp `u = rate · t` runs until it reaches this force (N).
    pub final_force: f64,
    /// Integration step (s).
    pub step: f64,
    /// Record every `n`-th step.
    pub record_every: usize,
}

impl Default for BreakawayConfig {
    fn default() -> Self {
        Self { sliding_velocity: 1e-3, final_force: 2.0, step: 1e-5, record_every: 100 }
    }
}

/// One force ramp of the break-away experiment.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Breakaway {
    /// Force rate `du/dt` (N/s).
    pub rate: f64,
    /// Break-away force (N): the peak of the friction force over the ramp, i.e. the largest
    /// force the contact resists before it gives way and the friction falls towards the
    /// Coulomb level. `None` if the friction is still at its maximum at the end of the ramp
    /// (no break-away seen).
    pub breakaway_force: Option<f64>,
    /// The applied force (N) when the velocity first reaches
    /// [`BreakawayConfig::sliding_velocity`] (an alternative marker of gross sliding; at high
    /// rates the presliding velocity `u̇/σ0` alone approaches it), `None` if it never does.
    pub sliding_onset_force: Option<f64>,
    /// Time (s).
    pub time: Vec<f64>,
    /// Applied force `u = rate · t` (N).
    pub applied_force: Vec<f64>,
    /// Friction force (N).
    pub friction: Vec<f64>,
    /// Displacement from the start (m).
    pub displacement: Vec<f64>,
    /// Velocity (m/s).
    pub velocity: Vec<f64>,
}

/// Varying break-away force (SPEC §2.1, experiment 3) with [`LuGre::canudas_1995`].
/// A rate that is not positive and finite (or so small that the ramp would need more than
/// 1e9 steps) gives an entry with empty series and no break-away.
pub fn breakaway(rates: &[f64]) -> Vec<Breakaway> {
    let config = BreakawayConfig::default();
    rates
        .iter()
        .map(|&r| {
            if r.is_finite() && r > 0.0 && step_count(config.final_force / r, config.step).is_ok() {
                run_breakaway(&LuGre::canudas_1995(), r, &config)
            } else {
                Breakaway { rate: r, ..Breakaway::default() }
            }
        })
        .collect()
}

/// Break-away experiment with any model: the mass starts at rest with `z = 0` and is pushed
/// by `u = rate · t` until `u = final_force`.
///
/// # Errors
/// [`FrictionError::InvalidParameter`] for a non-positive rate, threshold, force or step.
pub fn breakaway_with<M: FrictionModel + ?Sized>(
    model: &M,
    rates: &[f64],
    config: &BreakawayConfig,
) -> Result<Vec<Breakaway>> {
    check_positive("sliding_velocity", config.sliding_velocity)?;
    check_positive("final_force", config.final_force)?;
    check_record_every(config.record_every)?;
    for &r in rates {
        check_positive("rate", r)?;
        step_count(config.final_force / r, config.step)?;
    }
    Ok(rates.iter().map(|&r| run_breakaway(model, r, config)).collect())
}

fn run_breakaway<M: FrictionModel + ?Sized>(
    model: &M,
    rate: f64,
    config: &BreakawayConfig,
) -> Breakaway {
    let h = config.step;
    let n = (config.final_force / rate / h).round() as usize;
    let applied = |t: f64, _x: f64, _v: f64| rate * t;
    let mut out = Breakaway { rate, ..Breakaway::default() };
    let mut state = UnitMassState::default();
    let mut peak: Option<(usize, f64)> = None;
    for k in 0..=n {
        let t = k as f64 * h;
        let u = rate * t;
        let f = model.force_with_applied(state.velocity, state.bristle, u);
        if peak.is_none_or(|(_, p)| f > p) {
            peak = Some((k, f));
        }
        if out.sliding_onset_force.is_none() && state.velocity >= config.sliding_velocity {
            out.sliding_onset_force = Some(u);
        }
        if k % config.record_every == 0 || k == n {
            out.time.push(t);
            out.applied_force.push(u);
            out.friction.push(f);
            out.displacement.push(state.position);
            out.velocity.push(state.velocity);
        }
        state = unit_mass_step(model, state, t, h, &applied).0;
    }
    out.breakaway_force = peak.and_then(|(k, p)| (k < n).then_some(p));
    out
}

// ---------------------------------------------------------------------------------------------
// 4. Stick-slip

/// Configuration of [`stick_slip_with`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StickSlipConfig {
    /// Spring stiffness `k` (N/m); 2 in SPEC §2.1.
    pub spring_stiffness: f64,
    /// Velocity of the spring's free end (m/s); 0.1 in SPEC §2.1.
    pub puller_velocity: f64,
    /// Simulated time (s).
    pub duration: f64,
    /// Integration step (s).
    pub step: f64,
    /// Record every `n`-th step.
    pub record_every: usize,
}

impl Default for StickSlipConfig {
    fn default() -> Self {
        Self {
            spring_stiffness: 2.0,
            puller_velocity: 0.1,
            duration: 40.0,
            step: 1e-5,
            record_every: 100,
        }
    }
}

/// The stick-slip experiment's series.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StickSlip {
    /// Time (s).
    pub time: Vec<f64>,
    /// Position of the mass `x` (m); the spring's end is at `puller_velocity · t`.
    pub position: Vec<f64>,
    /// Velocity of the mass (m/s).
    pub velocity: Vec<f64>,
    /// Friction force (N).
    pub friction: Vec<f64>,
    /// Spring force `k (puller_velocity · t − x)` (N).
    pub spring_force: Vec<f64>,
    /// Slip onsets (s): the instants the mass velocity crosses half the puller velocity
    /// upwards, found over every integration step and interpolated linearly.
    pub slip_onsets: Vec<f64>,
    /// Stick-slip period (s): the mean interval between consecutive slip onsets, leaving out
    /// the first interval (the first stick starts from an unloaded spring). `None` with fewer
    /// than three onsets.
    pub period: Option<f64>,
}

/// Stick-slip (SPEC §2.1, experiment 4) with [`LuGre::canudas_1995`] and the default config.
pub fn stick_slip() -> StickSlip {
    run_stick_slip(&LuGre::canudas_1995(), &StickSlipConfig::default())
}

/// Stick-slip with any model: the mass starts at rest, spring relaxed, `z = 0`.
///
/// # Errors
/// [`FrictionError::InvalidParameter`] for a non-positive stiffness, velocity, duration, step
/// or record count.
pub fn stick_slip_with<M: FrictionModel + ?Sized>(
    model: &M,
    config: &StickSlipConfig,
) -> Result<StickSlip> {
    check_positive("spring_stiffness", config.spring_stiffness)?;
    check_positive("puller_velocity", config.puller_velocity)?;
    step_count(config.duration, config.step)?;
    check_record_every(config.record_every)?;
    Ok(run_stick_slip(model, config))
}

fn run_stick_slip<M: FrictionModel + ?Sized>(model: &M, config: &StickSlipConfig) -> StickSlip {
    let h = config.step;
    let n = (config.duration / h).round() as usize;
    let k_spring = config.spring_stiffness;
    let vp = config.puller_velocity;
    let spring = move |t: f64, x: f64, _v: f64| k_spring * (vp * t - x);
    let threshold = 0.5 * vp;
    let mut out = StickSlip::default();
    let mut state = UnitMassState::default();
    for k in 0..=n {
        let t = k as f64 * h;
        let u = spring(t, state.position, state.velocity);
        if k % config.record_every == 0 || k == n {
            out.time.push(t);
            out.position.push(state.position);
            out.velocity.push(state.velocity);
            out.friction.push(model.force_with_applied(state.velocity, state.bristle, u));
            out.spring_force.push(u);
        }
        if k == n {
            break;
        }
        let next = unit_mass_step(model, state, t, h, &spring).0;
        if state.velocity < threshold && next.velocity >= threshold {
            let s = (threshold - state.velocity) / (next.velocity - state.velocity);
            out.slip_onsets.push(t + s * h);
        }
        state = next;
    }
    out.period = period_of(&out.slip_onsets);
    out
}

fn period_of(onsets: &[f64]) -> Option<f64> {
    // The first interval is left out, so a period needs three onsets.
    let steady = onsets.get(1..)?;
    if steady.len() < 2 {
        return None;
    }
    let first = steady.first()?;
    let last = steady.last()?;
    Some((last - first) / (steady.len() - 1) as f64)
}
