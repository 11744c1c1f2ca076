//! One call from a measured log to a checked friction parameter set with its report:
//! [`identify_friction`].
//!
//! The friction of any axis is reconstructed as `F̂ = u − J â` ([`crate::axis_estimate`]):
//! per sample interval it is exactly the mean friction over the interval. Noise on the
//! velocity is amplified by `J/h`, so the static parts are fitted to **block means**: over a
//! block of `B` consecutive intervals the mean of `F̂` is `ū − J (w_end − w_start)/T`, which
//! needs only the velocities at the block's ends (the noise falls by `B`), paired with the
//! block's mean velocity. Only blocks whose velocity keeps one sign and stays outside the dead
//! band are used for the static curve.
//!
//! | model | stage | parameters |
//! | --- | --- | --- |
//! | coulomb-viscous | linear least squares on block means, symmetric and per direction | `coulomb`, `viscous` (with two speed levels in each direction: the means of the two directions' levels), and, as comments, `positive.coulomb`, `positive.viscous`, `negative.coulomb`, `negative.viscous` |
//! | stribeck | variable-projection start, Levenberg–Marquardt on block means | `coulomb`, `stiction`, `stribeck_velocity`, `viscous` |
//! | dahl | Coulomb–viscous start on block means, then output error on every interval (model driven by the measured velocity) | `sigma0`, `coulomb`, `viscous` |
//! | lugre | Stribeck stage, then output error on every interval for the dynamics | `sigma0`, `sigma1`, `coulomb`, `stiction`, `stribeck_velocity`, `viscous` |
//!
//! The names are the keys of the `[friction]` table of a scenario config (crate
//! `experiments`), and [`FrictionIdentification::to_toml`] renders that table. With
//! [`Inertia::Identify`] the inertia is one more unknown of the static stage (a column
//! `ā` of the block design); it needs acceleration content in the log.
//!
//! A parameter whose relative standard error exceeds
//! [`IdentifyOptions::max_relative_std_error`] is **not identified**: its value is `None`
//! with the reason (e.g. no presliding content → `sigma0`), never a number. Too few distinct
//! velocity levels for a static curve, a singular design, a non-finite or non-physical result
//! are typed errors.
//!
//! ```
//! use estimation::{AxisLog, FrictionModelKind, Inertia, identify_friction};
//!
//! // An axis J = 0.01 with Coulomb 0.1 and viscous 0.05 in both directions, driven by a
//! // slow sinusoid: simulated finely, logged every 1 ms.
//! let (j, h) = (0.01, 1e-3);
//! let (mut t, mut u, mut v) = (Vec::new(), Vec::new(), Vec::new());
//! let mut w: f64 = 0.0;
//! for k in 0..20_000 {
//!     let tk = f64::from(k) * h;
//!     let uk = 0.4 * (2.0 * tk).sin();
//!     t.push(tk);
//!     u.push(uk);
//!     v.push(w);
//!     for _ in 0..20 {
//!         let f = if w.abs() < 1e-9 && uk.abs() <= 0.1 { uk } else { 0.1 * w.signum() + 0.05 * w };
//!         let next = w + h / 20.0 * (uk - f) / j;
//!         w = if next * w < 0.0 { 0.0 } else { next };
//!     }
//! }
//! let log = AxisLog { t: &t, u: &u, x: None, v: Some(&v) };
//! let id = identify_friction(&log, Inertia::Known(j), FrictionModelKind::CoulombViscous)?;
//! let fc = id.value("positive.coulomb").unwrap();
//! assert!((fc - 0.1).abs() < 2e-3, "{fc}");
//! assert!(id.to_toml().contains("[friction]"));
//! # Ok::<(), estimation::EstimationError>(())
//! ```

use friction_models::bristle::sgn;
use friction_models::{DahlParams, FrictionModel, LuGreParams, MicroDamping};
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::{DMatrix, DVector, Dyn, storage::Owned};

use crate::axis_estimate::AxisFrictionEstimator;
use crate::axis_log::AxisLog;
use crate::error::{EstimationError, Result};

/// The axis's inertia (or mass): given, or identified from the log.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Inertia {
    /// Known inertia `J` (kg·m² or kg), > 0.
    Known(f64),
    /// Identified with the static stage (needs acceleration content).
    Identify,
}

/// The friction model to fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FrictionModelKind {
    /// `fc sgn(v) + fv v`, symmetric, with the levels per direction of motion in the report.
    CoulombViscous,
    /// `sgn(v) (fc + (fs − fc) e^{−(v/vs)²}) + fv v`.
    Stribeck,
    /// Dahl (thesis eq. 1–2).
    Dahl,
    /// LuGre with constant micro-damping.
    LuGre,
}

impl FrictionModelKind {
    /// The name of the model on the command line (`furuta identify --model`).
    pub fn name(self) -> &'static str {
        match self {
            Self::CoulombViscous => "coulomb-viscous",
            Self::Stribeck => "stribeck",
            Self::Dahl => "dahl",
            Self::LuGre => "lugre",
        }
    }

    /// The model's `model = "…"` value in a scenario's `[friction]` table.
    pub fn toml_model(self) -> &'static str {
        self.name()
    }

    /// All kinds, in the order of the table in the module docs.
    pub const ALL: [Self; 4] = [Self::CoulombViscous, Self::Stribeck, Self::Dahl, Self::LuGre];
}

impl core::str::FromStr for FrictionModelKind {
    type Err = EstimationError;
    fn from_str(s: &str) -> Result<Self> {
        Self::ALL.into_iter().find(|k| k.name() == s).ok_or_else(|| {
            EstimationError::NotIdentifiable {
                what: "friction model",
                reason: format!(
                    "unknown model `{s}` (expected one of coulomb-viscous, stribeck, dahl, lugre)"
                ),
            }
        })
    }
}

/// Settings of [`identify_friction_with`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IdentifyOptions {
    /// Sample intervals per block of the static stage (≥ 1).
    pub block: usize,
    /// Blocks with a velocity inside `±dead_band` anywhere are left out of the static stage;
    /// `None`: 1 % of the largest logged speed.
    pub dead_band: Option<f64>,
    /// A parameter whose standard error exceeds this fraction of its value is not identified.
    pub max_relative_std_error: f64,
    /// The Stribeck curve (four parameters) needs `2 × min_levels` distinct speed levels the
    /// log dwells at (5 % apart, see `levels`); the Coulomb–viscous line needs 2.
    pub min_levels: usize,
}

impl Default for IdentifyOptions {
    /// Blocks of 10 intervals, dead band 1 % of the largest speed, 25 % relative standard
    /// error, 3 velocity levels per fitted shape parameter (see [`identify_friction`]).
    fn default() -> Self {
        Self { block: 10, dead_band: None, max_relative_std_error: 0.25, min_levels: 3 }
    }
}

/// One identified parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct IdentifiedParameter {
    /// The `[friction]` TOML key (dotted for per-direction parameters).
    pub name: &'static str,
    /// The value, or `None` when the log does not pin it down.
    pub value: Option<f64>,
    /// The fitted value's standard error (from the Gauss–Newton covariance with the residual
    /// variance; ∞ when undetermined).
    pub std_error: f64,
    /// Why the parameter is not identified (set exactly when `value` is `None`).
    pub not_identified: Option<String>,
}

/// How well the final stage fits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitQuality {
    /// Root mean square of the friction residuals (N·m or N).
    pub rms_residual: f64,
    /// `1 − RSS/TSS` of the friction points fitted.
    pub r_squared: f64,
    /// Number of points fitted.
    pub points: usize,
    /// What the points are (`"block means"` or `"sample intervals"`).
    pub points_are: &'static str,
}

/// The result of [`identify_friction`].
#[derive(Debug, Clone, PartialEq)]
pub struct FrictionIdentification {
    /// The model fitted.
    pub model: FrictionModelKind,
    /// The inertia used: given (`std_error` 0) or identified.
    pub inertia: IdentifiedParameter,
    /// Whether the inertia was identified.
    pub inertia_identified: bool,
    /// The parameters, named as the `[friction]` TOML keys.
    pub parameters: Vec<IdentifiedParameter>,
    /// Fit quality of the final stage.
    pub fit: FitQuality,
    /// Coulomb–viscous only: the levels per direction of motion (`positive.coulomb`,
    /// `positive.viscous`, `negative.coulomb`, `negative.viscous`, magnitudes), rendered as
    /// comments (a scenario's `coulomb-viscous` friction is symmetric).
    pub per_direction: Vec<IdentifiedParameter>,
    /// Samples of the log.
    pub samples: usize,
}

impl FrictionIdentification {
    /// The parameter named `name`.
    pub fn parameter(&self, name: &str) -> Option<&IdentifiedParameter> {
        self.parameters.iter().chain(&self.per_direction).find(|p| p.name == name)
    }

    /// The identified value of `name` (`None` if unknown or not identified).
    pub fn value(&self, name: &str) -> Option<f64> {
        self.parameter(name).and_then(|p| p.value)
    }

    /// Whether every parameter is identified (the table is then a complete config table).
    pub fn is_complete(&self) -> bool {
        self.parameters.iter().all(|p| p.value.is_some())
    }

    /// The parameters not identified.
    pub fn not_identified(&self) -> impl Iterator<Item = &IdentifiedParameter> {
        self.parameters.iter().filter(|p| p.value.is_none())
    }

    /// The identified LuGre parameters, checked (LuGre fits with every parameter identified).
    ///
    /// # Errors
    /// [`EstimationError::NotIdentifiable`] for another model or a missing parameter;
    /// [`EstimationError::Friction`] if the set is not a valid model.
    pub fn lugre(&self) -> Result<LuGreParams> {
        let get = |name: &'static str| {
            self.value(name).ok_or_else(|| EstimationError::NotIdentifiable {
                what: "LuGre parameters",
                reason: format!("`{name}` was not identified"),
            })
        };
        if self.model != FrictionModelKind::LuGre {
            return Err(EstimationError::NotIdentifiable {
                what: "LuGre parameters",
                reason: format!("the fitted model is {}", self.model.name()),
            });
        }
        let p = LuGreParams {
            sigma0: get("sigma0")?,
            sigma1: get("sigma1")?,
            viscous: get("viscous")?,
            coulomb: get("coulomb")?,
            stiction: get("stiction")?,
            stribeck_velocity: get("stribeck_velocity")?,
            micro_damping: MicroDamping::Constant,
        };
        p.check()?;
        Ok(p)
    }

    /// The `[friction]` table of a scenario config: each parameter with its standard error as
    /// a comment, the fit quality and the inertia as comments above, and a parameter the log
    /// does not pin down as a comment saying why (the table then does not parse until the user
    /// supplies it).
    pub fn to_toml(&self) -> String {
        use core::fmt::Write as _;
        let mut s = String::new();
        let _ = writeln!(
            s,
            "# friction identified from {} log samples, model {}",
            self.samples,
            self.model.name()
        );
        match (self.inertia_identified, self.inertia.value) {
            (true, Some(j)) => {
                let _ = writeln!(
                    s,
                    "# inertia identified: {} ± {:.2e}",
                    num(j),
                    self.inertia.std_error
                );
            }
            (_, Some(j)) => {
                let _ = writeln!(s, "# inertia given: {}", num(j));
            }
            (_, None) => {}
        }
        let _ = writeln!(
            s,
            "# fit: rms residual {:.3e}, R² = {:.4} over {} {}",
            self.fit.rms_residual, self.fit.r_squared, self.fit.points, self.fit.points_are
        );
        s.push_str("[friction]\n");
        let _ = writeln!(s, "model = \"{}\"", self.model.toml_model());
        for p in &self.parameters {
            match (p.value, &p.not_identified) {
                (Some(v), _) => {
                    let rel = if v == 0.0 { f64::INFINITY } else { p.std_error / v.abs() };
                    let _ = writeln!(
                        s,
                        "{} = {}  # ± {:.2e} ({:.1} %)",
                        p.name,
                        num(v),
                        p.std_error,
                        100.0 * rel
                    );
                }
                (None, reason) => {
                    let _ = writeln!(
                        s,
                        "# {} = ?  # not identified: {}",
                        p.name,
                        reason.as_deref().unwrap_or("undetermined")
                    );
                }
            }
        }
        for p in &self.per_direction {
            match (p.value, &p.not_identified) {
                (Some(v), _) => {
                    let _ = writeln!(s, "# {} = {}  # ± {:.2e}", p.name, num(v), p.std_error);
                }
                (None, reason) => {
                    let _ = writeln!(
                        s,
                        "# {} = ?  # not identified: {}",
                        p.name,
                        reason.as_deref().unwrap_or("undetermined")
                    );
                }
            }
        }
        s
    }
}

/// Seven significant digits, always a TOML float.
fn num(v: f64) -> String {
    format!("{v:.6e}")
}

/// Identifies `model` from `log` with the default [`IdentifyOptions`].
///
/// # Errors
/// See [`identify_friction_with`].
pub fn identify_friction(
    log: &AxisLog<'_>,
    inertia: Inertia,
    model: FrictionModelKind,
) -> Result<FrictionIdentification> {
    identify_friction_with(log, inertia, model, &IdentifyOptions::default())
}

/// Identifies `model` from `log` (module docs).
///
/// # Errors
/// The log's [`AxisLog::validate`] errors; [`EstimationError::InvalidParameter`] for a bad
/// inertia or option; [`EstimationError::NotIdentifiable`] when the log cannot determine the
/// model (too few distinct velocity levels, no motion in a direction, an inertia without
/// acceleration content); [`EstimationError::SingularDesign`];
/// [`EstimationError::Unphysical`] for a fitted value that is not physical (negative levels,
/// `fs < fc`, non-finite); [`EstimationError::FitFailed`].
pub fn identify_friction_with(
    log: &AxisLog<'_>,
    inertia: Inertia,
    model: FrictionModelKind,
    options: &IdentifyOptions,
) -> Result<FrictionIdentification> {
    log.validate()?;
    if let Inertia::Known(j) = inertia {
        crate::error::positive("inertia", j)?;
    }
    if options.block == 0 || options.min_levels < 2 {
        return Err(EstimationError::InvalidParameter {
            name: if options.block == 0 { "block" } else { "min_levels" },
            value: 0.0,
            reason: "block must be ≥ 1 and min_levels ≥ 2",
        });
    }
    if !(options.max_relative_std_error.is_finite() && options.max_relative_std_error > 0.0) {
        return Err(EstimationError::InvalidParameter {
            name: "max_relative_std_error",
            value: options.max_relative_std_error,
            reason: "must be positive and finite",
        });
    }
    let gaps = intervals(log);
    let vmax = gaps.iter().map(|g| g.v0.abs().max(g.v1.abs())).fold(0.0, f64::max);
    if vmax == 0.0 {
        return Err(EstimationError::NotIdentifiable {
            what: "friction",
            reason: "the axis never moves in the log".into(),
        });
    }
    let dead_band = match options.dead_band {
        Some(d) if d.is_finite() && d >= 0.0 => d,
        Some(d) => {
            return Err(EstimationError::InvalidParameter {
                name: "dead_band",
                value: d,
                reason: "must be finite and non-negative",
            });
        }
        None => 0.01 * vmax,
    };
    let all = blocks(&gaps, options.block, dead_band);
    let ctx = Context { options, samples: log.len() };
    // The inertia from every block that keeps its sign (the accelerations carry it), with the
    // model's static curve as the friction; then the curve from the steady blocks alone (off
    // the steady state, during accelerations, a dynamic model's friction is not on it).
    let (j_param, known) = match inertia {
        Inertia::Known(j) => (known_inertia(j), Inertia::Known(j)),
        Inertia::Identify => {
            let p = match model {
                FrictionModelKind::CoulombViscous | FrictionModelKind::Dahl => {
                    coulomb_viscous(&ctx, &all, Inertia::Identify)?.inertia
                }
                FrictionModelKind::Stribeck | FrictionModelKind::LuGre => {
                    stribeck_stage(&ctx, &all, Inertia::Identify)?.1
                }
            };
            let j = p.value.ok_or(EstimationError::NumericalBreakdown { what: "inertia" })?;
            (p, Inertia::Known(j))
        }
    };
    let steady: Vec<Block> = all.iter().copied().filter(|b| b.steady).collect();
    let mut result = match model {
        FrictionModelKind::CoulombViscous => coulomb_viscous(&ctx, &steady, known)?,
        FrictionModelKind::Stribeck => {
            let (stat, j) = stribeck_stage(&ctx, &steady, known)?;
            ctx.finish(model, j, stat.params, stat.fit)
        }
        FrictionModelKind::Dahl => dahl(&ctx, &gaps, &steady, known)?,
        FrictionModelKind::LuGre => lugre(&ctx, &gaps, &steady, known)?,
    };
    result.inertia_identified = inertia == Inertia::Identify;
    result.inertia = j_param;
    Ok(result)
}

struct Context<'a> {
    options: &'a IdentifyOptions,
    samples: usize,
}

impl Context<'_> {
    /// A parameter, refused when its relative standard error is too large.
    fn parameter(&self, name: &'static str, value: f64, std_error: f64) -> IdentifiedParameter {
        self.parameter_because(name, value, std_error, "")
    }

    fn parameter_because(
        &self,
        name: &'static str,
        value: f64,
        std_error: f64,
        hint: &str,
    ) -> IdentifiedParameter {
        let limit = self.options.max_relative_std_error;
        if std_error.is_finite() && std_error <= limit * value.abs() {
            IdentifiedParameter { name, value: Some(value), std_error, not_identified: None }
        } else {
            let rel = 100.0 * std_error / value.abs();
            IdentifiedParameter {
                name,
                value: None,
                std_error,
                not_identified: Some(format!(
                    "relative standard error {rel:.0} % exceeds {:.0} %{hint}",
                    100.0 * limit
                )),
            }
        }
    }

    fn finish(
        &self,
        model: FrictionModelKind,
        inertia: IdentifiedParameter,
        parameters: Vec<IdentifiedParameter>,
        fit: FitQuality,
    ) -> FrictionIdentification {
        FrictionIdentification {
            model,
            inertia_identified: inertia.std_error > 0.0,
            inertia,
            parameters,
            fit,
            per_direction: Vec::new(),
            samples: self.samples,
        }
    }
}

/// One interval between two velocity nodes: duration, end velocities, mean command.
#[derive(Debug, Clone, Copy)]
struct Gap {
    d: f64,
    v0: f64,
    v1: f64,
    u: f64,
}

impl Gap {
    fn velocity(&self) -> f64 {
        f64::midpoint(self.v0, self.v1)
    }
}

/// The intervals of the log. With a velocity column the nodes are the samples and the
/// command over an interval is the held `u_{k−1}`; with positions only the nodes are the
/// interval midpoints (where `Δx/Δt` is the exact mean velocity) and the command between two
/// midpoints is the time-weighted mean of the two held values.
///
/// With both columns, the source whose velocity is less noisy (by [`noise_std`]) is used: an
/// exact position gives exact interval means, a coarse encoder at a fast rate gives
/// quantisation steps of `q/h`, and the model of a dynamic fit is driven by this velocity, so
/// its noise biases the stiffness (errors in the variables).
fn intervals(log: &AxisLog<'_>) -> Vec<Gap> {
    let (t, u) = (log.t, log.u);
    let from_velocity = |v: &[f64]| -> Vec<Gap> {
        (1..t.len())
            .map(|k| Gap { d: t[k] - t[k - 1], v0: v[k - 1], v1: v[k], u: u[k - 1] })
            .collect()
    };
    let Some(x) = log.x else {
        return from_velocity(log.v.unwrap_or(&[]));
    };
    let w: Vec<f64> = (1..t.len()).map(|k| (x[k] - x[k - 1]) / (t[k] - t[k - 1])).collect();
    if let Some(v) = log.v
        && noise_std(v) < noise_std(&w)
    {
        return from_velocity(v);
    }
    (1..t.len() - 1)
        .map(|k| {
            let (h0, h1) = (t[k] - t[k - 1], t[k + 1] - t[k]);
            let d = 0.5 * (h0 + h1);
            Gap { d, v0: w[k - 1], v1: w[k], u: (u[k - 1] * h0 + u[k] * h1) / (h0 + h1) }
        })
        .collect()
}

/// `F̂ = u − J â` on every interval: the library's single-axis estimate
/// ([`AxisFrictionEstimator`], unfiltered) stepped over the intervals' nodes (contiguous: each
/// interval starts at the previous one's end velocity).
fn friction_estimates(gaps: &[Gap], j: f64) -> Result<DVector<f64>> {
    let mut est = AxisFrictionEstimator::new(j)?;
    let mut out = Vec::with_capacity(gaps.len());
    for (i, g) in gaps.iter().enumerate() {
        if i == 0 {
            est.update_after(g.d, g.v0, 0.0)?;
        }
        let f = est.update_after(g.d, g.v1, g.u)?;
        out.push(f.ok_or(EstimationError::NumericalBreakdown { what: "friction estimate" })?);
    }
    Ok(DVector::from_vec(out))
}

/// Robust standard deviation of a signal's white noise: from the median absolute second
/// difference (`6σ²` is the variance of `n_k − 2 n_{k−1} + n_{k−2}` for white noise; a smooth
/// signal sampled fast contributes almost nothing).
fn noise_std(w: &[f64]) -> f64 {
    let mut d: Vec<f64> = w.windows(3).map(|s| (s[2] - 2.0 * s[1] + s[0]).abs()).collect();
    if d.is_empty() {
        return 0.0;
    }
    let mid = d.len() / 2;
    let (_, median, _) = d.select_nth_unstable_by(mid, f64::total_cmp);
    *median / 0.6745 / 6f64.sqrt()
}

/// A block mean of the static stage.
#[derive(Debug, Clone, Copy)]
struct Block {
    /// Whether the velocity changed by less than 5 % (plus the noise) over the block: a point
    /// of the steady-state curve.
    steady: bool,
    /// Mean velocity (time-weighted).
    v: f64,
    /// Mean command.
    u: f64,
    /// Mean acceleration `(w_end − w_start)/T`.
    a: f64,
}

fn blocks(gaps: &[Gap], size: usize, dead_band: f64) -> Vec<Block> {
    let nodes: Vec<f64> = gaps.iter().map(|g| g.v0).collect();
    let noise = noise_std(&nodes);
    gaps.chunks_exact(size)
        .filter_map(|c| {
            let s = sgn(c[0].v0);
            let steady = c.iter().all(|g| {
                sgn(g.v0) == s && sgn(g.v1) == s && g.v0.abs() > dead_band && g.v1.abs() > dead_band
            });
            if !steady || s == 0.0 {
                return None;
            }
            let t: f64 = c.iter().map(|g| g.d).sum();
            let v = c.iter().map(|g| g.velocity() * g.d).sum::<f64>() / t;
            let u = c.iter().map(|g| g.u * g.d).sum::<f64>() / t;
            let dv = c[c.len() - 1].v1 - c[0].v0;
            let steady = dv.abs() <= 0.05 * v.abs() + 6.0 * noise;
            Some(Block { steady, v, u, a: dv / t })
        })
        .collect()
}

/// Blocks a velocity level must hold to count as one the axis dwelt at.
const DWELL_BLOCKS: usize = 3;

/// Relative width of a velocity level: speeds closer than 5 % are one level.
const LEVEL_WIDTH: f64 = 0.05;

/// Distinct velocity levels the log dwells at: the steady block means `v` binned
/// logarithmically (bins [`LEVEL_WIDTH`] wide, per sign), counting the bins that hold at
/// least [`DWELL_BLOCKS`] blocks. A step's settling tail falls into its level's bin and a
/// fast sweep through a speed leaves fewer blocks in each bin, so neither makes levels of its
/// own; a slow sweep is many levels.
fn levels(v: impl Iterator<Item = f64>) -> usize {
    let width = LEVEL_WIDTH.ln_1p();
    let mut bins: Vec<(bool, i64)> =
        v.filter(|v| *v != 0.0).map(|v| (v < 0.0, (v.abs().ln() / width).floor() as i64)).collect();
    bins.sort_unstable();
    bins.chunk_by(|a, b| a == b).filter(|c| c.len() >= DWELL_BLOCKS).count()
}

/// Least squares `A x ≈ b` with columns scaled to unit norm: solution, standard errors
/// `σ̂ √diag((AᵀA)⁻¹)` and the scaled design's condition number.
pub(crate) struct LinearFit {
    pub x: DVector<f64>,
    pub std: DVector<f64>,
    pub rss: f64,
}

pub(crate) fn linear_ls(
    what: &'static str,
    a: &DMatrix<f64>,
    b: &DVector<f64>,
) -> Result<LinearFit> {
    let (m, n) = a.shape();
    if m <= n {
        return Err(EstimationError::InsufficientData { what, needed: n + 1, got: m });
    }
    let norms: Vec<f64> = a.column_iter().map(|c| c.norm()).collect();
    if norms.iter().any(|&c| !(c > 0.0 && c.is_finite())) {
        return Err(EstimationError::SingularDesign {
            what,
            condition: f64::INFINITY,
            reason: "a regressor is zero over all the data",
        });
    }
    let mut scaled = a.clone();
    for (j, mut c) in scaled.column_iter_mut().enumerate() {
        c /= norms[j];
    }
    let svd = scaled.clone().svd(true, true);
    let smax = svd.singular_values.max();
    let smin = svd.singular_values.min();
    let condition = smax / smin;
    if !(condition.is_finite() && condition < 1e10) {
        return Err(EstimationError::SingularDesign {
            what,
            condition,
            reason: "the regressors are (nearly) collinear over the data",
        });
    }
    let y = svd.solve(b, 0.0).map_err(|_| EstimationError::SingularDesign {
        what,
        condition,
        reason: "no solution",
    })?;
    let r = &scaled * &y - b;
    let rss = r.norm_squared();
    let noise_variance = rss / (m - n) as f64;
    let vt = svd.v_t.as_ref().ok_or(EstimationError::NumericalBreakdown { what })?;
    let mut x = DVector::zeros(n);
    let mut std = DVector::zeros(n);
    for j in 0..n {
        x[j] = y[j] / norms[j];
        let var: f64 = (0..n).map(|i| (vt[(i, j)] / svd.singular_values[i]).powi(2)).sum();
        std[j] = (noise_variance * var).sqrt() / norms[j];
    }
    if x.iter().any(|v| !v.is_finite()) {
        return Err(EstimationError::NumericalBreakdown { what });
    }
    Ok(LinearFit { x, std, rss })
}

fn quality(residuals: &[f64], targets: &[f64], points_are: &'static str) -> FitQuality {
    let n = targets.len().max(1) as f64;
    let mean = targets.iter().sum::<f64>() / n;
    let tss: f64 = targets.iter().map(|y| (y - mean).powi(2)).sum();
    let rss: f64 = residuals.iter().map(|r| r * r).sum();
    FitQuality {
        rms_residual: (rss / n).sqrt(),
        r_squared: if tss > 0.0 { 1.0 - rss / tss } else { f64::NAN },
        points: targets.len(),
        points_are,
    }
}

fn known_inertia(j: f64) -> IdentifiedParameter {
    IdentifiedParameter { name: "inertia", value: Some(j), std_error: 0.0, not_identified: None }
}

/// The identified inertia, refused (an error: every other parameter depends on it) when the
/// log has too little acceleration content.
fn identified_inertia(ctx: &Context<'_>, j: f64, std: f64) -> Result<IdentifiedParameter> {
    if !(j > 0.0 && j.is_finite()) {
        return Err(EstimationError::Unphysical {
            name: "inertia",
            value: j,
            reason: "the identified inertia must be positive; give it (--inertia)",
        });
    }
    let p = ctx.parameter_because("inertia", j, std, " (too little acceleration content)");
    match p.not_identified {
        None => Ok(p),
        Some(reason) => Err(EstimationError::NotIdentifiable {
            what: "inertia",
            reason: format!("{reason}; give the inertia instead"),
        }),
    }
}

fn unphysical(name: &'static str, value: f64, reason: &'static str) -> EstimationError {
    EstimationError::Unphysical { name, value, reason }
}

fn coulomb_viscous(
    ctx: &Context<'_>,
    blocks: &[Block],
    inertia: Inertia,
) -> Result<FrictionIdentification> {
    const WHAT: &str = "Coulomb–viscous fit";
    let got = levels(blocks.iter().map(|b| b.v.abs()));
    if got < 2 {
        return Err(EstimationError::NotIdentifiable {
            what: WHAT,
            reason: format!(
                "{got} distinct steady speed level(s) in the log; fc and fv need at least 2"
            ),
        });
    }
    // Symmetric: columns (sgn v, v [, ā]) when one direction cannot carry a line of its own.
    // With two levels in each direction, (sgn v, v, 1, |v| [, ā]): the per-direction lines
    // `±fc± + fv± v` written as a symmetric part `fc sgn v + fv v` (the means of the two
    // directions' levels) plus an asymmetric part `Δc + Δv |v|`. Without it, directional
    // friction (fc± = 0.12/0.08, fv± = 0.05/0.03) fitted by the symmetric line alone gave
    // fc = 0.243: the line's least-squares compromise between two lines of different slopes
    // over different speed ranges, which depends on where the log dwells, not on the friction.
    let directional = [1.0, -1.0]
        .into_iter()
        .all(|s| levels(blocks.iter().filter(|b| sgn(b.v) == s).map(|b| b.v)) >= 2);
    let with_j = inertia == Inertia::Identify;
    let j_known = if let Inertia::Known(j) = inertia { j } else { 0.0 };
    let design = |rows: &[&Block], columns: &dyn Fn(&Block) -> Vec<f64>| {
        let n = columns(rows[0]).len() + usize::from(with_j);
        let a = DMatrix::from_row_iterator(
            rows.len(),
            n,
            rows.iter().flat_map(|b| {
                let mut r = columns(b);
                if with_j {
                    r.push(b.a);
                }
                r
            }),
        );
        let y = DVector::from_iterator(rows.len(), rows.iter().map(|b| b.u - j_known * b.a));
        (a, y)
    };
    let all: Vec<&Block> = blocks.iter().collect();
    let (a, y) = if directional {
        design(&all, &|b| vec![sgn(b.v), b.v, 1.0, b.v.abs()])
    } else {
        design(&all, &|b| vec![sgn(b.v), b.v])
    };
    let fit = linear_ls(WHAT, &a, &y)?;
    let jcol = a.ncols() - 1;
    let j = if with_j {
        identified_inertia(ctx, fit.x[jcol], fit.std[jcol])?
    } else {
        known_inertia(j_known)
    };
    let mut parameters = Vec::new();
    for (k, name) in ["coulomb", "viscous"].into_iter().enumerate() {
        if fit.x[k] < 0.0 {
            return Err(unphysical(name, fit.x[k], "friction levels and coefficients must be ≥ 0"));
        }
        parameters.push(ctx.parameter(name, fit.x[k], fit.std[k]));
    }
    let jv = j.value.unwrap_or(j_known);
    let targets: Vec<f64> = all.iter().map(|b| b.u - jv * b.a).collect();
    let residuals: Vec<f64> = (0..all.len()).map(|i| (a.row(i) * &fit.x)[0] - y[i]).collect();
    let quality = quality(&residuals, &targets, "block means");
    // Per direction, with the inertia held: `F = ±fc± + fv± v`.
    let mut per_direction = Vec::new();
    for (s, dir) in [(1.0, "positive"), (-1.0, "negative")] {
        let rows: Vec<&Block> = blocks.iter().filter(|b| sgn(b.v) == s).collect();
        let names: [&'static str; 2] = if s > 0.0 {
            ["positive.coulomb", "positive.viscous"]
        } else {
            ["negative.coulomb", "negative.viscous"]
        };
        let dir_levels = levels(rows.iter().map(|b| b.v));
        let fitted = (dir_levels >= 2)
            .then(|| {
                let a =
                    DMatrix::from_row_iterator(rows.len(), 2, rows.iter().flat_map(|b| [s, b.v]));
                let y = DVector::from_iterator(rows.len(), rows.iter().map(|b| b.u - jv * b.a));
                linear_ls(WHAT, &a, &y).ok()
            })
            .flatten();
        for (k, name) in names.into_iter().enumerate() {
            per_direction.push(match &fitted {
                Some(f) if f.x[k] >= 0.0 => ctx.parameter(name, f.x[k], f.std[k]),
                Some(f) => IdentifiedParameter {
                    name,
                    value: None,
                    std_error: f.std[k],
                    not_identified: Some(format!("fitted {:.3e} < 0: not physical", f.x[k])),
                },
                None => IdentifiedParameter {
                    name,
                    value: None,
                    std_error: f64::INFINITY,
                    not_identified: Some(format!(
                        "{dir_levels} distinct steady velocity level(s) in the {dir} direction; \
                         needs at least 2"
                    )),
                },
            });
        }
    }
    let mut id = ctx.finish(FrictionModelKind::CoulombViscous, j, parameters, quality);
    id.per_direction = per_direction;
    Ok(id)
}

/// A Levenberg–Marquardt problem over a dynamic parameter vector with a residual closure and
/// a central-difference Jacobian (the fits here are small and their models not differentiable
/// in closed form).
struct Nls<'a> {
    p: DVector<f64>,
    m: usize,
    residual: &'a dyn Fn(&DVector<f64>) -> Option<DVector<f64>>,
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Nls<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, x: &DVector<f64>) {
        self.p.copy_from(x);
    }
    fn params(&self) -> DVector<f64> {
        self.p.clone()
    }
    fn residuals(&self) -> Option<DVector<f64>> {
        (self.residual)(&self.p)
    }
    fn jacobian(&self) -> Option<DMatrix<f64>> {
        let n = self.p.len();
        let mut j = DMatrix::zeros(self.m, n);
        for k in 0..n {
            let step = 1e-6 * self.p[k].abs().max(1e-3);
            let mut plus = self.p.clone();
            let mut minus = self.p.clone();
            plus[k] += step;
            minus[k] -= step;
            let d = ((self.residual)(&plus)? - (self.residual)(&minus)?) / (2.0 * step);
            j.set_column(k, &d);
        }
        Some(j)
    }
}

/// Minimises `‖residual(p)‖²` from `start`; returns the solution, its residuals and the
/// standard errors of `p` (Gauss–Newton covariance, undetermined directions ∞).
fn minimise(
    what: &'static str,
    start: DVector<f64>,
    m: usize,
    residual: &dyn Fn(&DVector<f64>) -> Option<DVector<f64>>,
) -> Result<Fitted> {
    let problem = Nls { p: start, m, residual };
    let (problem, report) = LevenbergMarquardt::new().with_patience(100).minimize(problem);
    if !report.termination.was_successful() {
        return Err(EstimationError::FitFailed { what, reason: "no convergence" });
    }
    let r = problem.residuals().ok_or(EstimationError::NumericalBreakdown { what })?;
    let j = problem.jacobian().ok_or(EstimationError::NumericalBreakdown { what })?;
    let n = problem.p.len();
    let std = match linear_ls(what, &j, &r) {
        // The residual variance of the linearised problem at the optimum is that of `r`.
        Ok(fit) => {
            let scale = (r.norm_squared() / fit.rss.max(f64::MIN_POSITIVE)).sqrt();
            fit.std * scale
        }
        Err(EstimationError::SingularDesign { .. }) => DVector::from_element(n, f64::INFINITY),
        Err(e) => return Err(e),
    };
    let sensitivity = DVector::from_iterator(
        n,
        j.column_iter().map(|c| (c.norm_squared() / m.max(1) as f64).sqrt()),
    );
    Ok(Fitted { p: problem.p, r, std, sensitivity })
}

/// A solution of [`minimise`].
struct Fitted {
    p: DVector<f64>,
    r: DVector<f64>,
    std: DVector<f64>,
    /// Root mean square over the points of `∂r/∂p_j`: how much the parameter moves the fit.
    sensitivity: DVector<f64>,
}

/// Stage result: parameters in TOML order and the fit quality.
struct Stage {
    params: Vec<IdentifiedParameter>,
    fit: FitQuality,
    /// `(fc, fs, vs, fv)` or `(fc, fv)`.
    values: Vec<f64>,
}

/// The Stribeck curve on the block means (optionally with the inertia); shared by the
/// `stribeck` and `lugre` models.
fn stribeck_stage(
    ctx: &Context<'_>,
    blocks: &[Block],
    inertia: Inertia,
) -> Result<(Stage, IdentifiedParameter)> {
    const WHAT: &str = "Stribeck fit";
    let got = levels(blocks.iter().map(|b| b.v.abs()));
    let needed = 2 * ctx.options.min_levels;
    if got < needed {
        return Err(EstimationError::NotIdentifiable {
            what: WHAT,
            reason: format!(
                "{got} distinct steady speed levels in the log; the curve's four parameters need \
                 at least {needed} (speeds well below and well above the Stribeck velocity)"
            ),
        });
    }
    let with_j = inertia == Inertia::Identify;
    let target = |b: &Block, j: f64| b.u - j * b.a;
    let j_known = if let Inertia::Known(j) = inertia { j } else { 0.0 };
    // Variable-projection start: linear in (fc, fs, fv [, J]) at fixed vs.
    let row = |b: &Block, vs: f64| {
        let e = (-(b.v / vs).powi(2)).exp();
        let s = sgn(b.v);
        let mut r = vec![s * (1.0 - e), s * e, b.v];
        if with_j {
            r.push(b.a);
        }
        r
    };
    let (lo, hi) = blocks
        .iter()
        .fold((f64::INFINITY, 0.0_f64), |(lo, hi), b| (lo.min(b.v.abs()), hi.max(b.v.abs())));
    let mut best: Option<(f64, DVector<f64>, f64)> = None;
    let n = 3 + usize::from(with_j);
    let y = DVector::from_iterator(blocks.len(), blocks.iter().map(|b| target(b, j_known)));
    for k in 0..=60 {
        let vs = 0.3 * lo * ((3.0 * hi) / (0.3 * lo)).powf(f64::from(k) / 60.0);
        let a = DMatrix::from_row_iterator(blocks.len(), n, blocks.iter().flat_map(|b| row(b, vs)));
        if let Ok(fit) = linear_ls(WHAT, &a, &y)
            && best.as_ref().is_none_or(|b| fit.rss < b.2)
        {
            best = Some((vs, fit.x, fit.rss));
        }
    }
    let Some((vs0, x0, _)) = best else {
        return Err(EstimationError::SingularDesign {
            what: WHAT,
            condition: f64::INFINITY,
            reason: "no Stribeck velocity gives a solvable linear start",
        });
    };
    // Parameters (fc, fs, ln vs, fv [, J]).
    let mut start = DVector::from_vec(vec![x0[0], x0[1], vs0.ln(), x0[2]]);
    if with_j {
        start = start.push(x0[3]);
    }
    let residual = |p: &DVector<f64>| {
        let (fc, fs, vs, fv) = (p[0], p[1], p[2].exp(), p[3]);
        let j = if with_j { p[4] } else { j_known };
        Some(DVector::from_iterator(
            blocks.len(),
            blocks.iter().map(|b| {
                let r = b.v / vs;
                sgn(b.v) * (fc + (fs - fc) * (-r * r).exp()) + fv * b.v - target(b, j)
            }),
        ))
    };
    let Fitted { p, r, std, .. } = minimise(WHAT, start, blocks.len(), &residual)?;
    let (fc, fs, vs, fv) = (p[0], p[1], p[2].exp(), p[3]);
    for (name, v) in [("coulomb", fc), ("stiction", fs), ("stribeck_velocity", vs), ("viscous", fv)]
    {
        if !v.is_finite() {
            return Err(unphysical(name, v, "the fit gave a non-finite value"));
        }
    }
    if fc <= 0.0 {
        return Err(unphysical("coulomb", fc, "the Coulomb level must be positive"));
    }
    if fs < fc {
        return Err(unphysical(
            "stiction",
            fs,
            "the stiction level must be at least the Coulomb level",
        ));
    }
    if fv < 0.0 {
        return Err(unphysical("viscous", fv, "the viscous coefficient must be ≥ 0"));
    }
    if vs > 3.0 * hi || vs < 0.3 * lo {
        return Err(EstimationError::NotIdentifiable {
            what: WHAT,
            reason: format!(
                "the fitted Stribeck velocity {vs:.3e} lies outside the logged speeds \
                 ({lo:.3e} … {hi:.3e}): the log does not show the Stribeck effect"
            ),
        });
    }
    let j = if with_j { identified_inertia(ctx, p[4], std[4])? } else { known_inertia(j_known) };
    let params = vec![
        ctx.parameter("coulomb", fc, std[0]),
        ctx.parameter("stiction", fs, std[1]),
        ctx.parameter("stribeck_velocity", vs, vs * std[2]),
        ctx.parameter("viscous", fv, std[3]),
    ];
    let jv = j.value.unwrap_or(j_known);
    let targets: Vec<f64> = blocks.iter().map(|b| target(b, jv)).collect();
    let fit = quality(r.as_slice(), &targets, "block means");
    Ok((Stage { params, fit, values: vec![fc, fs, vs, fv] }, j))
}

/// The friction the model predicts per interval, driven by the measured velocity: the bristle
/// advanced exactly with the interval's mean velocity held, from its steady state at the first
/// velocity.
fn output_error<M: FrictionModel>(model: &M, gaps: &[Gap]) -> DVector<f64> {
    let mut z = model.steady_state(gaps.first().map_or(0.0, |g| g.v0));
    DVector::from_iterator(
        gaps.len(),
        gaps.iter().map(|g| {
            let (next, mean) = model.advance_with_mean_force(g.velocity(), z, g.d);
            z = next;
            mean
        }),
    )
}

/// The log-spaced value of `candidates` with the smallest residual.
fn scan(candidates: impl Iterator<Item = f64>, rss: impl Fn(f64) -> f64) -> Option<f64> {
    candidates
        .map(|c| (c, rss(c)))
        .filter(|(_, r)| r.is_finite())
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(c, _)| c)
}

/// A dynamic parameter is pinned down only if an e-fold change of it moves the predicted
/// friction by at least this fraction of the Coulomb level (root mean square over the log).
/// Below, the fit "determines" it from the predictor's own discretisation error and the
/// formal standard error means nothing: on a log of slow gross sliding (no presliding) the
/// LuGre `σ0` moved the friction by 0.6 % of `fc` and came out 20 % off with a formal 0.3 %
/// standard error; with presliding excitation it moved it by 18 % (`σ1`: 2.3 %).
pub const MIN_SENSITIVITY: f64 = 0.01;

/// The dynamic parameter `name`, refused below [`MIN_SENSITIVITY`] or above the relative
/// standard-error limit.
fn dynamic_parameter(
    ctx: &Context<'_>,
    name: &'static str,
    value: f64,
    fitted: &Fitted,
    k: usize,
    coulomb: f64,
) -> IdentifiedParameter {
    let moved = fitted.sensitivity[k] / coulomb;
    if moved < MIN_SENSITIVITY {
        return IdentifiedParameter {
            name,
            value: None,
            std_error: value * fitted.std[k],
            not_identified: Some(format!(
                "an e-fold change moves the predicted friction by only {:.2} % of the Coulomb level (needs {:.0} %){PRESLIDING_HINT}",
                100.0 * moved,
                100.0 * MIN_SENSITIVITY
            )),
        };
    }
    ctx.parameter_because(name, value, value * fitted.std[k], PRESLIDING_HINT)
}

const PRESLIDING_HINT: &str =
    " (the log has too little presliding content: small motions and reversals below break-away)";

fn dahl(
    ctx: &Context<'_>,
    gaps: &[Gap],
    blocks: &[Block],
    inertia: Inertia,
) -> Result<FrictionIdentification> {
    const WHAT: &str = "Dahl fit";
    // Static start and inertia: symmetric Coulomb–viscous on the block means.
    let extra = usize::from(inertia == Inertia::Identify);
    let mut a = DMatrix::zeros(blocks.len(), 2 + extra);
    let mut y = DVector::zeros(blocks.len());
    for (i, b) in blocks.iter().enumerate() {
        a[(i, 0)] = sgn(b.v);
        a[(i, 1)] = b.v;
        match inertia {
            Inertia::Known(j) => y[i] = b.u - j * b.a,
            Inertia::Identify => {
                a[(i, 2)] = b.a;
                y[i] = b.u;
            }
        }
    }
    let start = linear_ls(WHAT, &a, &y)?;
    let j = match inertia {
        Inertia::Known(j) => known_inertia(j),
        Inertia::Identify => identified_inertia(ctx, start.x[2], start.std[2])?,
    };
    let jv = j.value.unwrap_or(0.0);
    let (fc0, fv0) = (start.x[0], start.x[1].max(0.0));
    if fc0.is_nan() || fc0 <= 0.0 {
        return Err(unphysical("coulomb", fc0, "the Coulomb level must be positive"));
    }
    let measured = friction_estimates(gaps, jv)?;
    let predict = |s0: f64, fc: f64, fv: f64| {
        DahlParams { sigma0: s0, coulomb: fc, viscous: fv.max(0.0) }
            .check()
            .ok()
            .map(|m| output_error(&m, gaps) - &measured)
    };
    // σ0 start: the best of a scan over fourteen decades around fc per unit displacement.
    let s0 = scan((-6..=22).map(|k| fc0 * 10f64.powf(f64::from(k) * 0.5)), |s| {
        predict(s, fc0, fv0).map_or(f64::INFINITY, |r| r.norm_squared())
    })
    .ok_or(EstimationError::FitFailed { what: WHAT, reason: "no stiffness gives a finite fit" })?;
    let residual = |p: &DVector<f64>| predict(p[0].exp(), p[1].exp(), p[2]);
    let fitted =
        minimise(WHAT, DVector::from_vec(vec![s0.ln(), fc0.ln(), fv0]), gaps.len(), &residual)?;
    let (p, std) = (&fitted.p, &fitted.std);
    let (sigma0, fc, fv) = (p[0].exp(), p[1].exp(), p[2]);
    if fv < 0.0 {
        return Err(unphysical("viscous", fv, "the viscous coefficient must be ≥ 0"));
    }
    DahlParams { sigma0, coulomb: fc, viscous: fv }.check()?;
    let params = vec![
        dynamic_parameter(ctx, "sigma0", sigma0, &fitted, 0, fc),
        ctx.parameter("coulomb", fc, fc * std[1]),
        ctx.parameter("viscous", fv, std[2]),
    ];
    let fit = quality(fitted.r.as_slice(), measured.as_slice(), "sample intervals");
    Ok(ctx.finish(FrictionModelKind::Dahl, j, params, fit))
}

fn lugre(
    ctx: &Context<'_>,
    gaps: &[Gap],
    blocks: &[Block],
    inertia: Inertia,
) -> Result<FrictionIdentification> {
    const WHAT: &str = "LuGre dynamic fit";
    let (stat, j) = stribeck_stage(ctx, blocks, inertia)?;
    let (fc, fs, vs, fv) = (stat.values[0], stat.values[1], stat.values[2], stat.values[3]);
    let jv = j.value.unwrap_or(0.0);
    let measured = friction_estimates(gaps, jv)?;
    let predict = |s0: f64, s1: f64| {
        LuGreParams {
            sigma0: s0,
            sigma1: s1,
            viscous: fv,
            coulomb: fc,
            stiction: fs,
            stribeck_velocity: vs,
            micro_damping: MicroDamping::Constant,
        }
        .check()
        .ok()
        .map(|m| output_error(&m, gaps) - &measured)
    };
    let rss = |s0: f64, s1: f64| predict(s0, s1).map_or(f64::INFINITY, |r| r.norm_squared());
    // Start: σ0 over fourteen decades of fs per unit displacement, then σ1 over the damping
    // scale √(σ0 J) (critical damping of the presliding resonance is 2√(σ0 J)).
    let s0 = scan((-6..=22).map(|k| fs * 10f64.powf(f64::from(k) * 0.5)), |s| {
        rss(s, 2.0 * (s * jv.max(f64::MIN_POSITIVE)).sqrt())
    })
    .ok_or(EstimationError::FitFailed { what: WHAT, reason: "no stiffness gives a finite fit" })?;
    let s1 =
        scan((-8..=4).map(|k| (s0 * jv).sqrt() * 10f64.powf(f64::from(k) * 0.5)), |s| rss(s0, s))
            .ok_or(EstimationError::FitFailed {
            what: WHAT,
            reason: "no damping gives a finite fit",
        })?;
    let residual = |p: &DVector<f64>| predict(p[0].exp(), p[1].exp());
    let fitted = minimise(WHAT, DVector::from_vec(vec![s0.ln(), s1.ln()]), gaps.len(), &residual)?;
    let (sigma0, sigma1) = (fitted.p[0].exp(), fitted.p[1].exp());
    let mut params = vec![
        dynamic_parameter(ctx, "sigma0", sigma0, &fitted, 0, fc),
        dynamic_parameter(ctx, "sigma1", sigma1, &fitted, 1, fc),
    ];
    if params[0].value.is_none() && params[1].value.is_some() {
        // σ1 is only meaningful with σ0: its estimate rests on the fitted stiffness.
        params[1] = IdentifiedParameter {
            value: None,
            not_identified: Some("depends on sigma0, which is not identified".into()),
            ..params[1].clone()
        };
    }
    params.extend(stat.params);
    let fit = quality(fitted.r.as_slice(), measured.as_slice(), "sample intervals");
    Ok(ctx.finish(FrictionModelKind::LuGre, j, params, fit))
}
