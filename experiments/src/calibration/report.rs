//! What a calibration gives ([`Calibration`]) and its report on the report seeds: each
//! method's `J` beside the thesis's, the evidence met or missed, the observer-drift check.

use serde::{Deserialize, Serialize};

use crate::calibration::checks::ProcedureCheck;
use crate::calibration::evidence::{self, Held, ItemOutcome};
use crate::calibration::member::{
    LabRuns, ObserverGain, member_spec, set_observer_gain, settings_runs,
};
use crate::calibration::numerics::NumericsCheck;
use crate::calibration::settings::Settings;
use crate::error::{ExperimentError, Result};
use crate::lab::THESIS_J;
use crate::lab::family::Member;
use crate::runs::map_ordered;

/// One parameter's spread over the ensemble and its profile.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Spread {
    /// The parameter.
    pub name: String,
    /// Best-fit value.
    pub best: f64,
    /// Smallest ensemble value.
    pub min: f64,
    /// Largest ensemble value.
    pub max: f64,
    /// Ensemble mean.
    pub mean: f64,
    /// Ensemble standard deviation.
    pub sd: f64,
    /// Ensemble sd of the unit coordinate (the value over the bound width, logarithmic for a
    /// scale parameter; 1/√12 ≈ 0.29: not determined at all).
    pub relative_sd: f64,
    /// Best cost over all evaluations in each fifth of the parameter's range.
    pub profile: [Option<f64>; 5],
}

/// One method's report-seed result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MethodJ {
    /// The scenario stem.
    pub method: String,
    /// The thesis's `J`.
    pub thesis: f64,
    /// Mean `J` over the report seeds.
    pub mean: f64,
    /// Its standard error.
    pub se: f64,
    /// `mean − thesis`.
    pub deviation: f64,
    /// `(mean − thesis)/thesis` in %.
    pub deviation_pct: f64,
}

/// A member's evaluation on the report seeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// `J` per method.
    pub j: Vec<MethodJ>,
    /// Pairs in the thesis's order (of 10).
    pub pairs_in_order: usize,
    /// Every evidence item with its margin.
    pub evidence: Vec<ItemOutcome>,
}

/// One held-out prediction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HeldOut {
    /// The held-out method.
    pub method: String,
    /// The thesis's `J`.
    pub thesis: f64,
    /// Predicted mean `J` on the report seeds.
    pub predicted: f64,
    /// Its standard error.
    pub se: f64,
    /// `(predicted − thesis)/thesis` in %.
    pub error_pct: f64,
    /// The member calibrated without it.
    pub member: Member,
}

/// The best evaluated member of one velocity source (`analog_velocity`), the family's one
/// discrete switch of sensing, re-run on the report seeds: how far the branch the search
/// did not pick is from the evidence.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BranchBest {
    /// `analog_velocity` of the branch (0: encoder differences, 1: analog signals).
    pub analog_velocity: f64,
    /// Its best member.
    pub member: Member,
    /// That member's cost on the calibration seeds.
    pub cost: f64,
    /// Its observer gain, tuned on the calibration seeds.
    pub observer_gain: f64,
    /// The member on the report seeds.
    pub report: Report,
}

/// The stored result of a calibration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Calibration {
    /// [`FORMAT_VERSION`](super::FORMAT_VERSION).
    pub format_version: u32,
    /// [`FAMILY_VERSION`](crate::lab::family::FAMILY_VERSION).
    pub family_version: u32,
    /// The settings.
    pub settings: Settings,
    /// Evaluations made (search and held-out refinements).
    pub evaluations: usize,
    /// Parameter names, in vector order.
    pub parameters: Vec<String>,
    /// The best vector: the lowest-cost member that passed the numerics check.
    pub best: Member,
    /// Its observer gain, tuned on the calibration seeds ([`OBSERVER_K_GRID`](super::OBSERVER_K_GRID)).
    pub observer_gain: f64,
    /// Its cost on the calibration seeds.
    pub best_cost: f64,
    /// Whether the ensemble is the consistent set (true) or the near-best set (false); either
    /// without the members the numerics check rejected and their near copies.
    pub ensemble_consistent: bool,
    /// The ensemble's vectors with their costs.
    pub ensemble: Vec<(Member, f64)>,
    /// Per-parameter spread and profile.
    pub spreads: Vec<Spread>,
    /// The best vector on the report seeds.
    pub report: Report,
    /// The five held-out predictions.
    pub held_out: Vec<HeldOut>,
    /// The observer-drift check on the report seeds: `rms(F̂_obs − F̂)/rms(F̂)` with
    /// compensation off (met when ≥ 0.5).
    pub observer_drift: f64,
    /// The other §7 observations checked on the report seeds but not in the cost
    /// ([`procedure_checks`](super::procedure_checks)).
    pub checks: Vec<ProcedureCheck>,
    /// The best member of each velocity source that was evaluated ([`BranchBest`]), members
    /// the numerics check rejected left out.
    pub branches: Vec<BranchBest>,
    /// The numerics checks made, in cost order; the last is the best's unless every
    /// candidate failed (then the best is the lowest-cost member).
    pub numerics: Vec<NumericsCheck>,
    /// FNV-1a of every evaluated cost's bits, in order.
    pub fingerprint: String,
    /// [`reduced_fingerprint`](super::reduced_fingerprint) of this code (a test checks it is what the code produces).
    pub fingerprint_reduced: String,
}

/// FNV-1a of the bits of `xs`.
pub fn fingerprint(xs: impl IntoIterator<Item = f64>) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for x in xs {
        for b in x.to_bits().to_le_bytes() {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    format!("{h:016x}")
}

/// Evaluates `member` on the report seeds.
///
/// # Errors
/// As [`run_member`](super::run_member).
pub fn report(
    member: &Member,
    observer_k: f64,
    settings: &Settings,
    sim_amp: f64,
    parallel: bool,
) -> Result<Report> {
    report_in(member, observer_k, settings, sim_amp, parallel, &LabRuns::new())
}

/// [`report`] through `runs`: a run already in `runs` is not made again (the same bytes).
///
/// # Errors
/// As [`report`].
pub fn report_in(
    member: &Member,
    observer_k: f64,
    settings: &Settings,
    sim_amp: f64,
    parallel: bool,
    cache: &LabRuns,
) -> Result<Report> {
    let (runs, _) = settings_runs(
        member,
        &settings.report_seeds,
        settings,
        parallel,
        ObserverGain::Fixed(observer_k),
        settings.velocity_upright_in_cost,
        cache,
    )?;
    let items = evidence::evaluate(&runs, sim_amp, Held::None);
    let js = evidence::mean_j(&runs);
    let j = THESIS_J
        .iter()
        .zip(js)
        .map(|((stem, thesis), (mean, se))| MethodJ {
            method: (*stem).to_owned(),
            thesis: *thesis,
            mean,
            se,
            deviation: mean - thesis,
            deviation_pct: 100.0 * (mean - thesis) / thesis,
        })
        .collect();
    let pairs = items.iter().find(|i| i.id == "ordering").map_or(0, |i| i.value as usize);
    Ok(Report { j, pairs_in_order: pairs, evidence: items })
}

/// The observer-drift statistic of `member` with observer gain `k` on `seeds`: mean over seeds of
/// `rms(F̂_obs − F̂)/rms(F̂)` in a run with the identified Dahl observer running alongside and
/// compensation off.
///
/// # Errors
/// As [`crate::scenario::run_passive_observer`].
pub fn observer_drift(
    member: &Member,
    k: f64,
    seeds: &[u64],
    horizon: f64,
    parallel: bool,
) -> Result<f64> {
    let one = |s: &u64| -> Result<f64> {
        let mut spec = member_spec(member, "lab-dahl-observer-pos", *s, horizon)?;
        set_observer_gain(&mut spec, k);
        let trace = match crate::scenario::run_passive_observer(&spec) {
            Ok((_, trace)) => trace,
            Err(
                ExperimentError::Estimation(_)
                | ExperimentError::Observer(_)
                | ExperimentError::Friction(_),
            ) => return Ok(f64::NAN),
            Err(e) => return Err(e),
        };
        let (Some(obs), Some(est)) =
            (trace.column("observer_estimate"), trace.column("friction_estimate"))
        else {
            return Ok(f64::NAN);
        };
        let (mut d2, mut e2) = (0.0, 0.0);
        for (o, e) in obs.iter().zip(est) {
            if o.is_finite() && e.is_finite() {
                d2 += (o - e).powi(2);
                e2 += e * e;
            }
        }
        Ok(if e2 > 0.0 { (d2 / e2).sqrt() } else { f64::NAN })
    };
    let v = map_ordered(seeds, parallel, one)?;
    Ok(evidence::mean_se(&v).map_or(f64::NAN, |m| m.0))
}
