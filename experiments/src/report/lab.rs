//! The report's lab sections: the lab over noise seeds beside the thesis, the held-out
//! predictions, the static map's flag (one run, and over the report seeds), and the §6.3.3
//! raw friction-feedback run.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use super::comparison_sentences;
use crate::error::{ExperimentError, Result};
use crate::spec::CompensatorSpec;

/// The lab's five methods over noise seeds (the calibrated member on the calibration's
/// report seeds, its observer gain `k`), beside the thesis: mean ± s.e., deviation, and the
/// sentences of [`comparison_sentences`] on the means, then the §7 procedure `checks`.
pub fn lab_seeds_markdown(
    rep: &crate::calibration::Report,
    checks: &[crate::calibration::ProcedureCheck],
    k: f64,
    seeds: usize,
) -> String {
    let mut md = String::new();
    let _ = writeln!(
        md,
        "**Over {seeds} noise seeds** (the calibration's report seeds, none of which it was chosen on; observer gain k = {k}, tuned by the calibration):\n\n{}",
        crate::calibration::j_table(&rep.j).trim_end()
    );
    let means: Vec<(&str, f64, f64)> =
        rep.j.iter().map(|m| (m.method.as_str(), m.thesis, m.mean)).collect();
    let _ = writeln!(md);
    for sentence in comparison_sentences(&means) {
        let _ = writeln!(md, "- Mean over the seeds: {sentence}");
    }
    let spread: Vec<String> = rep
        .j
        .iter()
        .filter(|m| m.mean.is_finite() && m.se.is_finite() && m.mean != 0.0)
        .map(|m| {
            #[allow(clippy::cast_precision_loss)] // A seed count.
            let sd = m.se * (seeds as f64).sqrt();
            format!("{} {:.0} %", m.method, 100.0 * sd / m.mean)
        })
        .collect();
    if !spread.is_empty() {
        let _ = writeln!(
            md,
            "- Spread of a single run: the standard deviation of one run's J between these seeds (s.e. × √{seeds}), relative to the mean: {}.",
            spread.join(", ")
        );
    }
    let missed: Vec<&str> = rep.evidence.iter().filter(|i| !i.met).map(|i| i.id.as_str()).collect();
    let _ = writeln!(
        md,
        "- §7 evidence items missed on these seeds: {} (the experiments README lists every item with its margin).",
        if missed.is_empty() { "none".to_owned() } else { missed.join(", ") }
    );
    for c in checks {
        let in_cost = rep.evidence.iter().any(|i| i.id == c.id && i.in_cost);
        let _ = writeln!(
            md,
            "- §7 check `{}` ({} the calibration's cost): {}: expected: {}; fell: {}; {}.",
            c.id,
            if in_cost { "also in" } else { "not in" },
            c.observation,
            crate::calibration::expectation_words(c.expectation),
            c.fell_text(),
            if c.met() { "met" } else { "missed" }
        );
    }
    md
}

/// The held-out predictions beside the fitted `J` (issue 25): every `J` of the table of means
/// was in the calibration's cost, so its agreement with the thesis is a fit; the held-out
/// column is the `J` of a member calibrated without that one number, a prediction.
pub fn held_out_markdown(
    rep: &crate::calibration::Report,
    held: &[crate::calibration::HeldOut],
) -> String {
    let mut md = String::from(
        "**Fitted and held-out** (the table above and the deviations below it are fit residuals: each J was in the calibration's cost; a held-out prediction is the J of the member calibrated without that number, on the report seeds):\n\n| method | thesis J | fitted J ± s.e. | deviation | held-out prediction ± s.e. | deviation |\n| --- | --- | --- | --- | --- | --- |\n",
    );
    for h in held {
        let fit = rep.j.iter().find(|m| m.method == h.method);
        let (f, fd) = fit.map_or(("-".to_owned(), "-".to_owned()), |m| {
            (
                format!("{:.3} ± {:.3}", m.mean, m.se),
                format!("{:+.1} %", 100.0 * (m.mean - m.thesis) / m.thesis),
            )
        });
        let _ = writeln!(
            md,
            "| {} | {} | {f} | {fd} | {:.3} ± {:.3} | {:+.1} % |",
            h.method, h.thesis, h.predicted, h.se, h.error_pct
        );
    }
    md
}

/// The flag on the static map's identified levels (issue 25): a Coulomb or viscous level
/// below 0 is not friction. The thesis's procedure fits them unconstrained by RLS, and the
/// lab keeps that procedure and its numbers; the report says which levels are negative and
/// why instead of constraining the fit (which would change the method the thesis ran).
pub fn static_map_flag(identified: &BTreeMap<String, f64>, scenario: &str) -> Option<String> {
    let negative: Vec<String> = identified
        .iter()
        .filter(|(k, v)| (k.starts_with("coulomb") || k.starts_with("viscous")) && **v < 0.0)
        .map(|(k, v)| format!("{k} = {v:.4}"))
        .collect();
    (!negative.is_empty()).then(|| {
        format!(
            "**Flag: non-physical static map.** `{scenario}` identified {} (negative Coulomb or viscous levels are not friction): on the lab the per-direction RLS fit absorbs the rig's constant torque and cogging, which a friction map cannot represent. The thesis's unconstrained procedure and its numbers are kept (constraining the fit would change the method being reproduced); read the static map's J as that of this fit, not of a friction model.",
            negative.join(", ")
        )
    })
}

/// The thesis's §6.3.3 observation, that friction feedback without the saturation and the
/// filter makes the simulated loop unstable, against our run of it: `raw` is `J` of
/// `sim-dahl-ffb-pos` with neither (`None`: it diverged), `with` the registered scenario's.
pub fn raw_ffb_sentence(raw: Option<f64>, with: Option<f64>) -> String {
    let w = with.map_or("diverged".to_owned(), |j| format!("J = {j:.3}"));
    match raw {
        None => format!(
            "Thesis §6.3.3: friction feedback without saturation and filter destabilises the simulated loop. Reproduced: `sim-dahl-ffb-pos` with neither diverges (with them: {w})."
        ),
        Some(j) => format!(
            "Thesis §6.3.3: friction feedback without saturation and filter destabilises the simulated loop. Not reproduced: `sim-dahl-ffb-pos` with neither (a 1 ns low-pass and a 10⁹ N·m limit, which act on nothing) stays stable in our simulation, J = {j:.3} (with them: {w}); the instability the thesis saw needs something our model of its simulation lacks."
        ),
    }
}

/// Runs `sim-dahl-ffb-pos` without saturation and filter for [`raw_ffb_sentence`].
///
/// # Errors
/// An unregistered scenario or a scenario error.
pub fn raw_ffb_run() -> Result<Option<f64>> {
    let mut spec = crate::registry::find("sim-dahl-ffb-pos")?;
    "sim-dahl-ffb-raw-pos".clone_into(&mut spec.id);
    spec.compensator =
        // The compensator needs a positive time constant and a finite limit: 1 ns and 10⁹ N·m
        // act on nothing (the filter passes every sample through, the limit is never met).
        CompensatorSpec::FrictionFeedback { time_constant: 1e-9, saturation: 1e9 };
    Ok(crate::scenario::run(&spec)?.summary.j)
}

/// One level of the lab's identified static map over noise seeds.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StaticLevel {
    /// The level (`coulomb_positive`, `viscous_positive`, `coulomb_negative`,
    /// `viscous_negative`).
    pub level: String,
    /// Seeds on which it is below 0.
    pub negative: usize,
    /// Seeds with an identified map.
    pub seeds: usize,
    /// Mean over those seeds.
    pub mean: f64,
    /// Its standard error (`NaN` for one seed).
    pub se: f64,
}

/// The names of the static map's levels, in table order.
pub const STATIC_LEVELS: [&str; 4] =
    ["coulomb_positive", "viscous_positive", "coulomb_negative", "viscous_negative"];

/// Per level of [`STATIC_LEVELS`]: how many of the identified maps `maps` have it below 0,
/// and its mean ± s.e. over them (a map without the level does not count).
pub fn static_levels(maps: &[BTreeMap<String, f64>]) -> Vec<StaticLevel> {
    STATIC_LEVELS
        .iter()
        .map(|&level| {
            let v: Vec<f64> = maps.iter().filter_map(|m| m.get(level).copied()).collect();
            #[allow(clippy::cast_precision_loss)] // A seed count.
            let n = v.len() as f64;
            let mean = v.iter().sum::<f64>() / n;
            let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
            StaticLevel {
                level: level.to_owned(),
                negative: v.iter().filter(|x| **x < 0.0).count(),
                seeds: v.len(),
                mean,
                se: if v.len() > 1 { (var / n).sqrt() } else { f64::NAN },
            }
        })
        .collect()
}

/// The flag over noise seeds (issue 25): how many seeds give a negative Coulomb or viscous
/// level, per level, with each level's mean ± s.e.; `maps` are the identified maps of
/// `lab-static-pos` on those seeds (`seeds` of them were run; a seed whose identification
/// failed has no map).
pub fn static_map_seeds_markdown(maps: &[BTreeMap<String, f64>], seeds: usize) -> String {
    let levels = static_levels(maps);
    let any = maps
        .iter()
        .filter(|m| STATIC_LEVELS.iter().any(|l| m.get(*l).is_some_and(|v| *v < 0.0)))
        .count();
    let per: Vec<String> = levels
        .iter()
        .map(|l| {
            let se = if l.se.is_finite() { format!(" ± {:.4}", l.se) } else { String::new() };
            format!("`{}` negative on {} of {} ({:.4}{se})", l.level, l.negative, l.seeds, l.mean)
        })
        .collect();
    let head = if any == 0 {
        format!(
            "**Static map over the {seeds} report seeds:** no identified Coulomb or viscous level is negative on any of the {} seeds with a map",
            maps.len()
        )
    } else {
        format!(
            "**Flag: non-physical static map over the {seeds} report seeds.** The identified map of `lab-static-pos` has a negative Coulomb or viscous level on {any} of the {} seeds with a map: on the lab the per-direction RLS fit absorbs the rig's constant torque and cogging, which a friction map cannot represent (the thesis's unconstrained fit is kept)",
            maps.len()
        )
    };
    format!("{head}. Per level (mean ± s.e.): {}.\n", per.join("; "))
}

/// The identified static maps of `lab-static-pos` on `member`'s rig on `seeds` (offsets from
/// [`crate::lab::SEED`]) at `horizon`: the identification runs alone, in seed order; a seed
/// whose identification diverged or failed gives no map.
///
/// # Errors
/// An unregistered scenario or a scenario error.
pub fn static_maps(
    member: &crate::lab::family::Member,
    seeds: &[u64],
    horizon: f64,
    parallel: bool,
) -> Result<Vec<(u64, BTreeMap<String, f64>)>> {
    static_maps_in(member, seeds, horizon, parallel, None)
}

/// [`static_maps`], with `runs` from the whole runs of `lab-static-pos` in it (computed there
/// if missing): the map identified in a run is the one its identification alone gives, so a
/// report that also runs `lab-static-pos` on these seeds makes each identification once. A
/// run whose identification diverged has no identified parameters (an empty map: none).
///
/// # Errors
/// As [`static_maps`].
pub fn static_maps_in(
    member: &crate::lab::family::Member,
    seeds: &[u64],
    horizon: f64,
    parallel: bool,
    runs: Option<&crate::calibration::LabRuns>,
) -> Result<Vec<(u64, BTreeMap<String, f64>)>> {
    let found = crate::runs::map_ordered(seeds, parallel, |&s| {
        if let Some(runs) = runs {
            let spec = crate::calibration::member_spec(member, "lab-static-pos", s, horizon)?;
            let kept = crate::calibration::kept_run(runs, &spec)?;
            return Ok(kept.map(|k| k.identified).filter(|m| !m.is_empty()).map(|m| (s, m)));
        }
        let mut spec = crate::registry::find("lab-static-pos")?;
        crate::lab::apply(member, &mut spec);
        spec.seed = crate::lab::SEED + s;
        spec.horizon = horizon;
        spec.identification_horizon = horizon;
        let id = match crate::identify::identify(&spec) {
            Ok(id) => id,
            Err(
                ExperimentError::Estimation(_)
                | ExperimentError::Observer(_)
                | ExperimentError::Friction(_),
            ) => None,
            Err(e) => return Err(e),
        };
        Ok(id.and_then(|i| i.identified).map(|i| (s, i.to_map())))
    })?;
    Ok(found.into_iter().flatten().collect())
}

/// `lab-static-map.csv`: one row per seed with a map, its four levels.
pub fn static_maps_csv(maps: &[(u64, BTreeMap<String, f64>)]) -> String {
    let mut out = format!("seed,{}\n", STATIC_LEVELS.join(","));
    for (s, m) in maps {
        let v: Vec<String> = STATIC_LEVELS
            .iter()
            .map(|l| m.get(*l).map_or(String::new(), |x| format!("{x:e}")))
            .collect();
        let _ = writeln!(out, "{s},{}", v.join(","));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calibration::{MethodJ, ProcedureCheck, Report};

    #[test]
    fn static_map_flag_names_exactly_the_negative_levels() {
        let m: BTreeMap<String, f64> = [
            ("coulomb_positive", -0.01),
            ("viscous_positive", 0.02),
            ("coulomb_negative", 0.03),
            ("viscous_negative", -0.004),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_owned(), v))
        .collect();
        let f = static_map_flag(&m, "lab-static-pos").unwrap();
        assert!(f.contains("coulomb_positive = -0.0100, viscous_negative = -0.0040"), "{f}");
        assert!(!f.contains("viscous_positive") && !f.contains("coulomb_negative ="), "{f}");
        let ok: BTreeMap<String, f64> = m.into_iter().map(|(k, v)| (k, v.abs())).collect();
        assert!(static_map_flag(&ok, "lab-static-pos").is_none());
    }

    #[test]
    fn raw_friction_feedback_sentence_follows_the_run() {
        let s = raw_ffb_sentence(Some(0.5612), Some(0.4));
        assert!(s.contains("Not reproduced") && s.contains("J = 0.561 (with them: J = 0.400)"));
        let s = raw_ffb_sentence(None, Some(0.4));
        assert!(s.contains("Reproduced: `sim-dahl-ffb-pos` with neither diverges"), "{s}");
        // The run itself is accepted by the compensator's checks.
        let r = raw_ffb_run();
        assert!(r.is_ok(), "{r:?}");
    }

    #[test]
    fn lab_seeds_markdown_states_the_single_run_spread_and_the_checks() {
        let row = |method: &str, mean: f64, se: f64| MethodJ {
            method: method.to_owned(),
            thesis: 1.0,
            mean,
            se,
            deviation: mean - 1.0,
            deviation_pct: 100.0 * (mean - 1.0),
        };
        let rep = Report {
            j: vec![row("lab-none", 1.0, 0.05), row("lab-static", 0.5, 0.1)],
            pairs_in_order: 1,
            evidence: Vec::new(),
        };
        let check = ProcedureCheck {
            id: "pi-ramp".into(),
            observation: "ramped".into(),
            expectation: crate::calibration::Expectation::Falls,
            fallen: 3,
            runs: 4,
            fallen_by_method: vec!["lab-pi-pos 3 of 4".into()],
        };
        let md = lab_seeds_markdown(&rep, &[check], 30.0, 4);
        // sd = se × √4: 0.1 of 1.0 and 0.2 of 0.5.
        assert!(md.contains("relative to the mean: lab-none 10 %, lab-static 40 %."), "{md}");
        assert!(
            md.contains(
                "`pi-ramp` (not in the calibration's cost): ramped: expected: falls in at least half the runs; fell: 3 of 4 (lab-pi-pos 3 of 4); met."
            ),
            "{md}"
        );
    }

    #[test]
    fn static_map_sentence_over_seeds_follows_the_numbers() {
        let map = |cp: f64, vn: f64| -> BTreeMap<String, f64> {
            [
                ("coulomb_positive", cp),
                ("viscous_positive", 0.01),
                ("coulomb_negative", 0.02),
                ("viscous_negative", vn),
            ]
            .into_iter()
            .map(|(k, v)| (k.to_owned(), v))
            .collect()
        };
        let maps = vec![map(-0.01, -0.002), map(-0.03, 0.004), map(0.01, -0.006)];
        let l = static_levels(&maps);
        assert_eq!((l[0].negative, l[0].seeds), (2, 3));
        assert!((l[0].mean + 0.01).abs() < 1e-15);
        // s.e. of (-0.01, -0.03, 0.01): sd 0.02, / √3.
        assert!((l[0].se - 0.02 / 3f64.sqrt()).abs() < 1e-15, "{}", l[0].se);
        assert_eq!((l[1].negative, l[3].negative), (0, 2));
        let md = static_map_seeds_markdown(&maps, 4);
        assert!(
            md.starts_with("**Flag: non-physical static map over the 4 report seeds.**"),
            "{md}"
        );
        assert!(
            md.contains("negative Coulomb or viscous level on 3 of the 3 seeds with a map"),
            "{md}"
        );
        assert!(md.contains("`coulomb_positive` negative on 2 of 3 (-0.0100 ± 0.0115)"), "{md}");
        assert!(md.contains("`viscous_positive` negative on 0 of 3 (0.0100 ± 0.0000)"), "{md}");
        assert!(md.contains("`viscous_negative` negative on 2 of 3 (-0.0013 ± 0.0029)"), "{md}");
        let ok = vec![map(0.01, 0.002)];
        let md = static_map_seeds_markdown(&ok, 1);
        assert!(
            md.contains("no identified Coulomb or viscous level is negative on any of the 1 seeds"),
            "{md}"
        );
        assert!(md.contains("`coulomb_positive` negative on 0 of 1 (0.0100)"), "{md}");
        let csv = static_maps_csv(&[(100, map(-0.01, 0.5))]);
        assert_eq!(
            csv,
            "seed,coulomb_positive,viscous_positive,coulomb_negative,viscous_negative\n100,-1e-2,1e-2,2e-2,5e-1\n"
        );
    }

    /// The lab section's shared runs change no byte: the calibrated member's report, its
    /// checks and its static maps through one cache equal each computed alone, and the
    /// cache answers the runs they share (the five velocity runs per seed of the report and
    /// `velocity-upright`, the `lab-static-pos` run per seed of the report and the maps).
    #[test]
    fn shared_lab_runs_change_no_byte_and_are_hit() {
        use crate::calibration::{self, LabRuns, Settings};
        fn json<T: serde::Serialize>(v: &T) -> String {
            serde_json::to_string(v).unwrap()
        }
        let member = crate::lab::calibrated();
        let k = crate::lab::calibrated::OBSERVER_GAIN;
        let s = Settings::reduced();
        let seeds = &s.report_seeds;
        let runs = LabRuns::new();
        let shared = (
            calibration::report_in(&member, k, &s, 1.0, false, &runs).unwrap(),
            calibration::procedure_checks_in(&member, k, seeds, s.horizon, false, &runs).unwrap(),
            static_maps_in(&member, seeds, s.horizon, false, Some(&runs)).unwrap(),
        );
        let alone = (
            calibration::report(&member, k, &s, 1.0, false).unwrap(),
            calibration::procedure_checks(&member, k, seeds, s.horizon, false).unwrap(),
            static_maps(&member, seeds, s.horizon, false).unwrap(),
        );
        assert_eq!(json(&shared.0), json(&alone.0));
        assert_eq!(json(&shared.1), json(&alone.1));
        assert_eq!(json(&shared.2), json(&alone.2));
        assert!(!shared.2.is_empty(), "the static map was identified");
        // Per seed, answered from the cache: the report's `lab-ffb-vel` run (its own
        // friction-feedback variant at the registry's time constant 0.05 s), the checks' five
        // velocity runs and the maps' `lab-static-pos` run.
        assert_eq!(runs.hits(), 7 * seeds.len() as u64);
        // The report's 8 + 5 runs less the shared one, and the checks' 2 position-mode runs.
        assert_eq!(runs.len(), 14 * seeds.len());
    }
}
