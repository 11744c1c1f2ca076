//! The evidence of the thesis's §7, item by item, each with a statistic computed from run
//! outputs (trace columns and summaries) and a weight from how accurately the thesis's text
//! can be read.
//!
//! | id | thesis §7 | statistic | met when | weight (σ) | in the cost |
//! | --- | --- | --- | --- | --- | --- |
//! | `j-none` … `j-dahl-observer` | the five `J` (§7.1–7.5) | mean `J` over the seeds | within 20 % | σ = 0.05 on `ln J` | yes |
//! | `ordering` | none > observer > static > PI > ffb (the five `J`) | pairs in order (of 10) | 10 | σ = 0.05 on each pair's `ln J` gap | yes |
//! | `limit-cycles` | "the same type of limit cycles … appear" (§7.1) | half peak-to-peak of `φ` over the last 10 s, no compensation | ≥ 5 mrad (3 counts) | σ = 0.3 on the log | yes |
//! | `asymmetric` | "no symmetry in the limit-cycles around φ = 0 … haunt all of the experiments" | min over the five runs of `|mean φ| / amplitude` | ≥ 0.2 | σ = 0.3 on the log | yes |
//! | `smaller-than-sim` | "amplitude of the arm oscillations is smaller than in the simulations" | amplitude ratio to `sim-dahl-pos` | < 1 | σ = 0.3 on the log | yes |
//! | `pi-offset` | "the arm … constantly \[has\] an offset from its zero value" (§7.3) | `|mean φ| / amplitude` of the PI run | ≥ 1 | σ = 0.3 on the log | yes |
//! | `ffb-cutoff-pos` | "smaller amplitude when a filter with a higher cut-off frequency is used" (§7.4) | amplitude with `1/(0.025 s + 1)` over that with `1/(0.05 s + 1)` | < 1 | σ = 0.2 on the log | yes |
//! | `ffb-cutoff-vel` | "the opposite applies to the velocity tracking situation" | velocity-mode `J` with `1/(0.1 s + 1)` over `1/(0.05 s + 1)` | < 1 | σ = 0.2 on the log | yes |
//! | `dahl-spread` | "parameter estimates do not converge to the same values for every experiment" (§7.5) | largest coefficient of variation of the identified Dahl `σ0`, `fc` over the seeds | ≥ 0.1 | σ = 0.5 on the log | yes |
//! | `velocity-upright` | figures 13–18 (right): every method tracks `φ̇_ref` on the rig | share of the five velocity-mode runs that fell | 0 | σ = 0.05 on the share | yes (`Settings::velocity_upright_in_cost`; the velocity-mode runs are made only then) |
//! | `observer-drift` | "while inactivated the observer tends to drift away from the estimated friction" | `rms(F̂_obs − F̂)/rms(F̂)` with compensation off | ≥ 0.5 | — | checked only (one more identification per seed) |
//! | `observer-k` | "the optimal correction term … K = 0.2u" | — | — | — | skipped: the thesis's `K = 0.2u` is in its Simulink units; our Theorem 3.2 gain `k` (rad/(s·N·m)) has no stated conversion |
//! | `velocity-offset` | "an offset between the desired and measured angular velocity" | — | — | — | skipped: every friction model with a Coulomb level gives it; it discriminates nothing |

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::lab::THESIS_J;
use crate::output::TimeSeries;

/// The five methods, in the thesis's order of `J` (largest first).
pub const ORDER: [&str; 5] = ["lab-none", "lab-dahl-observer", "lab-static", "lab-pi", "lab-ffb"];

/// Window at the end of a run over which the oscillation statistics are taken (s).
pub const WINDOW: f64 = 10.0;

/// The statistics of one run's position trace.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TraceStats {
    /// Mean of `φ` over the window (rad).
    pub phi_mean: f64,
    /// Half peak-to-peak of `φ` about its mean over the window (rad).
    pub phi_amplitude: f64,
}

impl TraceStats {
    /// The statistics of the last [`WINDOW`] seconds of `trace` (or the whole trace if it is
    /// shorter); `None` if it has no `t`/`phi` columns or no rows.
    pub fn of(trace: &TimeSeries) -> Option<Self> {
        let t = trace.column("t")?;
        let phi = trace.column("phi")?;
        let end = *t.last()?;
        let from = (end - WINDOW).max(0.0);
        let w: Vec<f64> = t.iter().zip(phi).filter(|(t, _)| **t >= from).map(|(_, p)| *p).collect();
        if w.is_empty() {
            return None;
        }
        let mean = w.iter().sum::<f64>() / w.len() as f64;
        let (lo, hi) =
            w.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
        Some(Self { phi_mean: mean, phi_amplitude: 0.5 * (hi - lo) })
    }

    /// `|mean φ| / amplitude` (∞ for a still arm off zero).
    pub fn offset_ratio(&self) -> f64 {
        if self.phi_amplitude > 0.0 {
            self.phi_mean.abs() / self.phi_amplitude
        } else if self.phi_mean != 0.0 {
            f64::INFINITY
        } else {
            0.0
        }
    }
}

/// What one seed of a family member produced: everything the evidence reads.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SeedRuns {
    /// `J` of the five methods in [`THESIS_J`] order (`None`: diverged).
    pub j: [Option<f64>; 5],
    /// Trace statistics of the five methods, same order.
    pub stats: [Option<TraceStats>; 5],
    /// The identified Dahl parameters (`sigma0`, `coulomb`, `viscous`).
    pub dahl: BTreeMap<String, f64>,
    /// Amplitude of the friction-feedback run with the faster filter `1/(0.025 s + 1)`.
    pub ffb_fast_amplitude: Option<f64>,
    /// Velocity-mode `J` of friction feedback with `1/(0.05 s + 1)` and `1/(0.1 s + 1)`.
    pub ffb_vel_j: [Option<f64>; 2],
    /// Of the five velocity-mode runs, how many fell (`None`: not run; see
    /// `calibrate::run_member_with`).
    #[serde(default)]
    pub velocity_fell: Option<usize>,
}

/// Largest identification share of [`with_identification_share`]: half the window.
pub const MAX_IDENTIFICATION_SHARE: f64 = 0.5;

/// The runs read as penalties over a window whose first share `w` is the identification
/// phase of the model-based methods (static map, Dahl observer).
///
/// The thesis ran those methods as one experiment each: estimation without compensation
/// until the estimates settled, then compensation (§7.2, §7.5); it does not say whether its
/// 20 s penalty window (§7) starts at the switch. The workspace's reading (SPEC §5.2) is that
/// it does (`w = 0`, the runs as they are). Read the other way, the method's `J` is
/// `w J_id + (1 − w) J`, with `J_id` the identification run's and `J` the compensated run's,
/// each the mean rate over its own run (the initial transient then counts once). The
/// identification run is the scenario without compensation on the same seed, so `J_id` is the
/// no-compensation run's `J` (tested). A seed where either run diverged keeps no `J`.
/// `w` is clamped to `0 ..= MAX_IDENTIFICATION_SHARE`.
pub fn with_identification_share(mut runs: Vec<SeedRuns>, w: f64) -> Vec<SeedRuns> {
    let w = if w.is_finite() { w.clamp(0.0, MAX_IDENTIFICATION_SHARE) } else { 0.0 };
    if w == 0.0 {
        return runs;
    }
    let none = thesis_index("lab-none");
    for r in &mut runs {
        for i in [thesis_index("lab-static"), thesis_index("lab-dahl-observer")] {
            r.j[i] = match (r.j[none], r.j[i]) {
                (Some(id), Some(j)) => Some(w * id + (1.0 - w) * j),
                _ => None,
            };
        }
    }
    runs
}

/// One evidence item's outcome.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ItemOutcome {
    /// The item's id (module docs).
    pub id: String,
    /// The statistic's value.
    pub value: f64,
    /// The target or threshold it is compared with.
    pub target: f64,
    /// Signed margin in the item's unit (log ratio, or pairs): `≥ 0` met.
    pub margin: f64,
    /// Whether the item is met.
    pub met: bool,
    /// Its cost contribution.
    pub cost: f64,
    /// Whether it is part of the calibration cost.
    pub in_cost: bool,
}

/// Mean and standard error of the finite values of `xs` (`None` if there are none).
pub fn mean_se(xs: &[f64]) -> Option<(f64, f64)> {
    let v: Vec<f64> = xs.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let se = if v.len() > 1 {
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt() / n.sqrt()
    } else {
        0.0
    };
    Some((m, se))
}

/// Cost of a diverged method (per item): far above any fit.
pub const DIVERGED_COST: f64 = 1e4;

fn hinge(id: &str, value: f64, target: f64, margin: f64, sigma: f64) -> ItemOutcome {
    let met = margin >= 0.0;
    let cost = if margin.is_finite() {
        if met { 0.0 } else { (margin / sigma).powi(2) }
    } else {
        DIVERGED_COST
    };
    ItemOutcome { id: id.to_owned(), value, target, margin, met, cost, in_cost: true }
}

/// Which `J` items enter the cost: all five, or all but one (held-out check).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Held {
    /// Every item.
    None,
    /// Leave this method (index in [`THESIS_J`]) out: its `J` and the ordering pairs it is in.
    Out(usize),
}

/// The mean `J` per method (`NaN` if any seed diverged).
pub fn mean_j(runs: &[SeedRuns]) -> [(f64, f64); 5] {
    let mut out = [(f64::NAN, f64::NAN); 5];
    for (i, o) in out.iter_mut().enumerate() {
        let js: Vec<f64> = runs.iter().map(|r| r.j[i].unwrap_or(f64::NAN)).collect();
        if js.iter().all(|j| j.is_finite()) {
            if let Some(ms) = mean_se(&js) {
                *o = ms;
            }
        }
    }
    out
}

/// Index of method `stem` in [`THESIS_J`] (0 for an unknown stem).
fn thesis_index(stem: &str) -> usize {
    THESIS_J.iter().position(|(t, _)| *t == stem).unwrap_or(0)
}

/// Pairs of `means` (indexed as [`THESIS_J`]) in the thesis's order [`ORDER`], of 10: the
/// upper method's `J` strictly above the lower's (a missing or NaN mean is in no pair's
/// order).
pub fn pairs_in_order(means: &[f64]) -> usize {
    let at = |s: &str| means.get(thesis_index(s)).copied().unwrap_or(f64::NAN);
    ORDER
        .iter()
        .enumerate()
        .map(|(a, upper)| ORDER[a + 1..].iter().filter(|lower| at(upper) > at(lower)).count())
        .sum()
}

/// The evidence items of the [module docs](self) for the runs of one member over seeds;
/// `sim_amplitude` is the arm amplitude of the simulation (`sim-dahl-pos`).
pub fn evaluate(runs: &[SeedRuns], sim_amplitude: f64, held: Held) -> Vec<ItemOutcome> {
    const SIGMA_J: f64 = 0.05;
    let js = mean_j(runs);
    let mut out = Vec::new();
    for (i, ((stem, thesis), (j, _))) in THESIS_J.iter().zip(js).enumerate() {
        let r = (j / thesis).ln();
        let margin = 0.2 - (j / thesis - 1.0).abs();
        let met = margin >= 0.0;
        let cost = if r.is_finite() { (r / SIGMA_J).powi(2) } else { DIVERGED_COST };
        out.push(ItemOutcome {
            id: format!("j-{}", stem.trim_start_matches("lab-")),
            value: j,
            target: *thesis,
            margin,
            met,
            cost,
            in_cost: held != Held::Out(i),
        });
    }
    // Ordering: pairs (a, b) with a above b in ORDER must have J_a > J_b.
    let in_order = pairs_in_order(&js.map(|j| j.0));
    let mut cost = 0.0;
    for (a, upper) in ORDER.iter().enumerate() {
        for lower in &ORDER[a + 1..] {
            let (ia, ib) = (thesis_index(upper), thesis_index(lower));
            let gap = (js[ia].0 / js[ib].0).ln();
            if held == Held::Out(ia) || held == Held::Out(ib) {
                continue;
            }
            cost += if gap.is_finite() {
                if gap > 0.0 { 0.0 } else { (gap / SIGMA_J).powi(2) }
            } else {
                DIVERGED_COST
            };
        }
    }
    out.push(ItemOutcome {
        id: "ordering".into(),
        value: in_order as f64,
        target: 10.0,
        margin: in_order as f64 - 10.0,
        met: in_order == 10,
        cost,
        in_cost: true,
    });
    let per_seed = |f: &dyn Fn(&SeedRuns) -> Option<f64>| -> f64 {
        let v: Vec<f64> = runs.iter().map(|r| f(r).unwrap_or(f64::NAN)).collect();
        if v.iter().any(|x| !x.is_finite()) {
            return f64::NAN;
        }
        mean_se(&v).map_or(f64::NAN, |m| m.0)
    };
    let none = thesis_index("lab-none");
    let pi = thesis_index("lab-pi");
    let ffb = thesis_index("lab-ffb");
    let amp_none = per_seed(&|r| r.stats[none].map(|s| s.phi_amplitude));
    out.push(hinge("limit-cycles", amp_none, 0.005, (amp_none / 0.005).ln(), 0.3));
    let asym = (0..5)
        .map(|i| per_seed(&|r| r.stats[i].map(|s| s.offset_ratio())))
        .fold(f64::INFINITY, f64::min);
    out.push(hinge("asymmetric", asym, 0.2, (asym / 0.2).ln(), 0.3));
    out.push(hinge(
        "smaller-than-sim",
        amp_none / sim_amplitude,
        1.0,
        -(amp_none / sim_amplitude).ln(),
        0.3,
    ));
    let pi_off = per_seed(&|r| r.stats[pi].map(|s| s.offset_ratio()));
    out.push(hinge("pi-offset", pi_off, 1.0, pi_off.ln(), 0.3));
    let ffb_ratio = per_seed(&|r| {
        let slow = r.stats[ffb]?.phi_amplitude;
        Some(r.ffb_fast_amplitude? / slow)
    });
    out.push(hinge("ffb-cutoff-pos", ffb_ratio, 1.0, -ffb_ratio.ln(), 0.2));
    let vel_ratio = per_seed(&|r| Some(r.ffb_vel_j[1]? / r.ffb_vel_j[0]?));
    out.push(hinge("ffb-cutoff-vel", vel_ratio, 1.0, -vel_ratio.ln(), 0.2));
    let cv = |key: &str| {
        let v: Vec<f64> =
            runs.iter().map(|r| r.dahl.get(key).copied().unwrap_or(f64::NAN)).collect();
        match mean_se(&v) {
            Some((m, se)) if v.len() > 1 && m != 0.0 => se * (v.len() as f64).sqrt() / m.abs(),
            _ => f64::NAN,
        }
    };
    let spread = cv("sigma0").max(cv("coulomb"));
    let mut item = hinge("dahl-spread", spread, 0.1, (spread / 0.1).ln(), 0.5);
    if runs.len() < 2 {
        item.cost = 0.0;
        item.in_cost = false;
    }
    out.push(item);
    // Only when the velocity-mode runs were made.
    if !runs.is_empty() && runs.iter().all(|r| r.velocity_fell.is_some()) {
        let fell: usize = runs.iter().filter_map(|r| r.velocity_fell).sum();
        let share = fell as f64 / (THESIS_J.len() * runs.len()) as f64;
        out.push(ItemOutcome {
            id: "velocity-upright".into(),
            value: share,
            target: 0.0,
            margin: -share,
            met: fell == 0,
            cost: (share / SIGMA_VELOCITY_UPRIGHT).powi(2),
            in_cost: true,
        });
    }
    out
}

/// Weight of `velocity-upright` on the share of velocity-mode runs that fell: the figure
/// captions are read as certain as a `J`, so one method falling on every seed (a share of
/// 0.2) costs as much as a `J` off by a factor e^{0.2} (22 %).
pub const SIGMA_VELOCITY_UPRIGHT: f64 = 0.05;

/// The calibration cost of `items`: the sum of the costs of the items in the cost.
pub fn cost(items: &[ItemOutcome]) -> f64 {
    items.iter().filter(|i| i.in_cost).map(|i| i.cost).sum()
}

/// Whether every item in the cost is met.
pub fn consistent(items: &[ItemOutcome]) -> bool {
    items.iter().filter(|i| i.in_cost).all(|i| i.met)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seed(velocity_fell: Option<usize>) -> SeedRuns {
        SeedRuns {
            j: [Some(1.255), Some(0.934), Some(0.697), Some(0.512), Some(1.055)],
            stats: [None; 5],
            dahl: BTreeMap::new(),
            ffb_fast_amplitude: None,
            ffb_vel_j: [None; 2],
            velocity_fell,
        }
    }

    #[test]
    fn velocity_upright_is_scored_only_when_its_runs_were_made() {
        let ids = |runs: &[SeedRuns]| -> Vec<String> {
            evaluate(runs, 1.0, Held::None).into_iter().map(|i| i.id).collect()
        };
        assert!(!ids(&[seed(None), seed(None)]).contains(&"velocity-upright".to_owned()));
        assert!(!ids(&[seed(Some(0)), seed(None)]).contains(&"velocity-upright".to_owned()));
        let items = evaluate(&[seed(Some(1)), seed(Some(1))], 1.0, Held::None);
        let v = items.iter().find(|i| i.id == "velocity-upright").unwrap();
        // One method falling on both seeds: a share of 0.2, cost (0.2 / 0.05)².
        assert!((v.value - 0.2).abs() < 1e-15 && !v.met && v.in_cost);
        assert!((v.cost - 16.0).abs() < 1e-9);
        let up = evaluate(&[seed(Some(0)), seed(Some(0))], 1.0, Held::None);
        let v = up.iter().find(|i| i.id == "velocity-upright").unwrap();
        assert!(v.met && v.cost == 0.0);
        // The J items are exactly the thesis's, so they cost nothing either way.
        assert!(up.iter().filter(|i| i.id.starts_with("j-")).all(|i| i.cost < 1e-20));
    }

    #[test]
    fn identification_share_blends_only_the_identified_methods() {
        let mut r = seed(None);
        r.j[1] = Some(0.5);
        r.j[4] = None;
        let out = with_identification_share(vec![r.clone()], 0.25);
        let j = out[0].j;
        assert!((j[1].unwrap() - (0.25 * 1.255 + 0.75 * 0.5)).abs() < 1e-15);
        // A diverged compensated run stays diverged; the model-free methods are untouched.
        assert_eq!(j[4], None);
        assert_eq!((j[0], j[2], j[3]), (r.j[0], r.j[2], r.j[3]));
        // w = 0 is the identity, and w is clamped to the half window.
        assert_eq!(with_identification_share(vec![r.clone()], 0.0)[0], r);
        let half = with_identification_share(vec![r.clone()], 0.9)[0].j[1].unwrap();
        assert!((half - 0.5 * (1.255 + 0.5)).abs() < 1e-15);
        assert_eq!(with_identification_share(vec![r.clone()], f64::NAN)[0], r);
        let mut gone = r.clone();
        gone.j[0] = None;
        assert_eq!(with_identification_share(vec![gone], 0.5)[0].j[1], None);
    }

    proptest::proptest! {
        /// The blend is the convex combination it claims: the model-based methods' J lies
        /// between the no-compensation J and its own, moves linearly in `w`, and the
        /// model-free methods never change.
        #[test]
        fn identification_share_is_a_convex_blend(
            js in proptest::array::uniform5(0.01f64..10.0),
            w in 0.0f64..=MAX_IDENTIFICATION_SHARE,
        ) {
            let mut r = seed(None);
            r.j = js.map(Some);
            let out = with_identification_share(vec![r.clone()], w);
            let b = out[0].j;
            for i in [thesis_index("lab-static"), thesis_index("lab-dahl-observer")] {
                let (lo, hi) = (js[0].min(js[i]), js[0].max(js[i]));
                let got = b[i].unwrap();
                proptest::prop_assert!(got >= lo - 1e-12 && got <= hi + 1e-12);
                let want = js[i] + w * (js[0] - js[i]);
                proptest::prop_assert!((got - want).abs() <= 1e-12 * want.abs().max(1.0));
            }
            for i in [0, thesis_index("lab-pi"), thesis_index("lab-ffb")] {
                proptest::prop_assert_eq!(b[i], r.j[i]);
            }
        }
    }
}
