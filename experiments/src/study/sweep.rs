//! The study as a sweep (issue 17): the sweep file of the study's sweepable grid, generated from
//! its design in code ([`observer_sweep_toml`], written to
//! `experiments/sweeps/observer-study.toml` by `cargo xtask write-observer-sweep`), and the
//! mapping from the study's runs to that sweep's cells ([`Job`]), with which the study's
//! analysis reads a merged sweep's `cells.csv` ([`super::cells`]).
//!
//! # The grid
//!
//! A sweep is a full factorial of independent scenario fields, so the file holds the study's
//! *sweepable* design ([`StudyDesign::sweepable`]): `h` × `noise` × `plant` × `method` ×
//! `mode` × seeds at the lab's sample period, encoder resolution and torques. The study's
//! `h` factor moves the sample period and the encoder counts together, and its torques
//! factor three fields of two tables; as independent factors their product with the rest
//! would be hundreds of times the runs the study needs and over a sweep's size limit, so
//! those factors run in code only ([`super::run_study`]).
//!
//! - `h` sets `sample_period` (one level: the lab's);
//! - `noise` sets `sensors.noise_std` = the member's × level (the encoders' quantisation
//!   and the bent pendulum stay);
//! - `plant` sets `friction`: the member's (the template's), or its Dahl equivalent
//!   ([`super::dahl_equivalent`]);
//! - `method` sets `compensator`: `none`, `ffb`, then the Dahl observer for every parameter
//!   level × every gain level;
//! - `mode` sets `mode`: position (`pos`) or the lab's velocity reference (`vel`);
//! - the seeds are [`crate::lab::SEED`] plus the design's seed indices (0, the baseline
//!   identification's, and the selection and report seeds).
//!
//! Every cell's scenario is the run the study itself makes ([`Job::spec`] is
//! [`super::wiring::run_spec`]): an identified observer is the registered two-run
//! procedure with `k = gain · k_lab` in its own mode, the study's run exactly (the study
//! shares one identification between such cells; identifications are deterministic, so the
//! numbers are the same), and observers with given parameters use `k = gain · κ_lab / σ0`,
//! `κ_lab` from the baseline identification run in code when the file is generated.

use std::fmt::Write as _;

use toml::Value;

use super::{Cell, Method, Mode, ParameterError, StudyDesign};
use crate::error::{ExperimentError, Result};
use crate::spec::ScenarioSpec;

/// The sweep's name.
pub const NAME: &str = "observer-study";

/// The sweep's template scenario.
pub const TEMPLATE: &str = "lab-dahl-observer-pos";

/// The outputs the sweep collects (the analysis needs `J`, `status` and the identified
/// `σ̂0`).
pub const OUTPUTS: [&str; 6] =
    ["status", "J", "diverged_at", "identified.sigma0", "identified.coulomb", "identified.viscous"];

/// One run of the study as a cell of the sweep: a study cell, a method, a mode and a seed
/// index (added to [`crate::lab::SEED`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Job {
    /// The study cell (for `none` and `ffb` only its `h`, noise and plant matter).
    pub cell: Cell,
    /// The method.
    pub method: Method,
    /// The mode.
    pub mode: Mode,
    /// The seed index.
    pub seed: u64,
}

/// `3^j` for a gain that is a power of 3, else the number.
pub fn gain_label(gain: f64) -> String {
    let j = (gain.ln() / 3f64.ln()).round();
    if j.is_finite() && (3f64.powi(j as i32) - gain).abs() <= 1e-12 * gain {
        format!("3^{j}")
    } else {
        gain.to_string()
    }
}

/// `identified` or `e=+15%`.
pub fn parameter_label(p: ParameterError) -> String {
    match p {
        ParameterError::Identified => "identified".to_owned(),
        ParameterError::Relative { error } => format!("e={:+.0}%", error * 100.0),
    }
}

impl Job {
    /// The `method` factor's label of this job.
    pub fn method_label(&self) -> String {
        match self.method {
            Method::None => "none".to_owned(),
            Method::FrictionFeedback => "ffb".to_owned(),
            Method::Observer => format!(
                "observer {} rate {}",
                parameter_label(self.cell.parameters),
                gain_label(self.cell.gain)
            ),
        }
    }

    /// The labels of the sweep's factors (`h`, `noise`, `plant`, `method`, `mode`) and the
    /// seed: the key fields of its cell after the cell index.
    pub fn key(&self) -> Vec<String> {
        vec![
            self.cell.sample_period.to_string(),
            self.cell.noise.to_string(),
            self.cell.plant.name().to_owned(),
            self.method_label(),
            self.mode.suffix().to_owned(),
            (crate::lab::SEED + self.seed).to_string(),
        ]
    }

    /// The scenario of this cell of the sweep: the study's own run (module docs).
    /// `lab_rate` is `κ_lab`.
    ///
    /// # Errors
    /// As [`super::cell_spec`].
    pub fn spec(&self, horizon: f64, lab_rate: f64) -> Result<ScenarioSpec> {
        super::wiring::run_spec(&self.cell, self.method, self.seed, horizon, self.mode, lab_rate)
    }
}

/// The seed indices of the sweep: 0 (the baseline identification), the selection and the
/// report seeds, ascending, without repeats.
pub fn seed_indices(design: &StudyDesign) -> Vec<u64> {
    let mut seeds: Vec<u64> = std::iter::once(0)
        .chain(design.selection_seeds.iter().copied())
        .chain(design.report_seeds.iter().copied())
        .collect();
    seeds.sort_unstable();
    seeds.dedup();
    seeds
}

/// The `method` levels: `none`, `ffb`, then the observer for every parameter level (outer)
/// and gain level (inner), as `(method, parameters, gain)`.
pub fn method_levels(design: &StudyDesign) -> Vec<(Method, ParameterError, f64)> {
    let b = design.baseline;
    let mut out = vec![
        (Method::None, b.parameters, b.gain),
        (Method::FrictionFeedback, b.parameters, b.gain),
    ];
    for &p in &design.parameter_errors {
        for &g in &design.gains {
            out.push((Method::Observer, p, g));
        }
    }
    out
}

/// Every cell of the sweep of `design` as a [`Job`], in the sweep's cell order (factors
/// `h`, `noise`, `plant`, `method`, `mode`, the first slowest, the seed innermost): the grid
/// of `design`'s sweepable part ([`StudyDesign::sweepable`]).
pub fn jobs(design: &StudyDesign) -> Vec<Job> {
    let design = &design.sweepable();
    let b = design.baseline;
    let seeds = seed_indices(design);
    let methods = method_levels(design);
    let mut out = Vec::new();
    for &sample_period in &design.sample_periods {
        for &noise in &design.noise_levels {
            for &plant in &design.plants {
                for &(method, parameters, gain) in &methods {
                    for mode in [Mode::Position, Mode::Velocity] {
                        for &seed in &seeds {
                            let cell = Cell { sample_period, noise, plant, parameters, gain, ..b };
                            out.push(Job { cell, method, mode, seed });
                        }
                    }
                }
            }
        }
    }
    out
}

/// One factor of the generated file.
struct FactorText {
    name: &'static str,
    path: &'static str,
    labels: Vec<String>,
    levels: Vec<Value>,
}

fn to_value<T: serde::Serialize>(what: &'static str, x: &T) -> Result<Value> {
    Value::try_from(x).map_err(|e| ExperimentError::Serialise { what, reason: e.to_string() })
}

/// The factors, each level read off the scenario the study builds for it ([`Job::spec`]).
fn factors(design: &StudyDesign, lab_rate: f64) -> Result<Vec<FactorText>> {
    let design = &design.sweepable();
    let b = design.baseline;
    let job = |cell: Cell, method: Method, mode: Mode| Job { cell, method, mode, seed: 0 };
    let spec = |j: Job| j.spec(design.horizon, lab_rate);
    let mut h = FactorText { name: "h", path: "sample_period", labels: vec![], levels: vec![] };
    for &x in &design.sample_periods {
        let s = spec(job(Cell { sample_period: x, ..b }, Method::None, Mode::Position))?;
        h.labels.push(x.to_string());
        h.levels.push(Value::Float(s.sample_period));
    }
    let mut noise =
        FactorText { name: "noise", path: "sensors.noise_std", labels: vec![], levels: vec![] };
    for &x in &design.noise_levels {
        let s = spec(job(Cell { noise: x, ..b }, Method::None, Mode::Position))?;
        noise.labels.push(x.to_string());
        noise.levels.push(to_value("noise level", &s.sensors.noise_std)?);
    }
    let mut plant = FactorText { name: "plant", path: "friction", labels: vec![], levels: vec![] };
    for &p in &design.plants {
        let s = spec(job(Cell { plant: p, ..b }, Method::None, Mode::Position))?;
        plant.labels.push(p.name().to_owned());
        plant.levels.push(to_value("plant level", &s.friction)?);
    }
    let mut method =
        FactorText { name: "method", path: "compensator", labels: vec![], levels: vec![] };
    for (m, parameters, gain) in method_levels(design) {
        let j = job(Cell { parameters, gain, ..b }, m, Mode::Position);
        method.labels.push(j.method_label());
        method.levels.push(to_value("method level", &spec(j)?.compensator)?);
    }
    let mut mode = FactorText { name: "mode", path: "mode", labels: vec![], levels: vec![] };
    for m in [Mode::Position, Mode::Velocity] {
        mode.labels.push(m.suffix().to_owned());
        mode.levels.push(to_value("mode level", &spec(job(b, Method::None, m))?.mode)?);
    }
    Ok(vec![h, noise, plant, method, mode])
}

/// `κ_lab`: the lab's `k` times the `σ̂0` of the baseline identification (seed index 0), as
/// [`super::run_study`] computes it (one identification run).
///
/// # Errors
/// A scenario error.
pub fn lab_rate(design: &StudyDesign) -> Result<f64> {
    let id =
        super::identify(&super::cell_spec(&design.baseline, Method::Observer, 0, design.horizon)?)?;
    let sigma0 = match id {
        Some(m) => m.0,
        None => super::dahl_equivalent()?.0,
    };
    Ok(crate::registry::LAB_OBSERVER_GAIN * sigma0)
}

fn seeds_text(seeds: &[u64]) -> String {
    let first = seeds.first().copied().unwrap_or(0);
    let contiguous = seeds.iter().zip(first..).all(|(&s, i)| s == i);
    if contiguous {
        format!("{{ first = {}, count = {} }}", crate::lab::SEED + first, seeds.len())
    } else {
        let list: Vec<String> = seeds.iter().map(|s| (crate::lab::SEED + s).to_string()).collect();
        format!("[{}]", list.join(", "))
    }
}

fn quoted(items: &[String]) -> String {
    let q: Vec<String> = items.iter().map(|s| Value::String(s.clone()).to_string()).collect();
    q.join(", ")
}

/// The sweep file of `design`'s sweepable grid (module docs), with `κ_lab` = `lab_rate`
/// ([`lab_rate`]): the text `cargo xtask write-observer-sweep` writes.
///
/// # Errors
/// As [`Job::spec`], or a level that cannot be written as TOML.
pub fn observer_sweep_toml_with(design: &StudyDesign, lab_rate: f64) -> Result<String> {
    let design = &design.sweepable();
    let factors = factors(design, lab_rate)?;
    let seeds = seed_indices(design);
    let cells: usize = factors.iter().map(|f| f.levels.len()).product::<usize>() * seeds.len();
    let mut t = String::new();
    let _ = writeln!(
        t,
        "# GENERATED by `cargo xtask write-observer-sweep` from the study's design in code\n\
         # (experiments::study::sweep::observer_sweep_toml, StudyDesign::full()); do not edit:\n\
         # regenerate it when the lab's calibration or the registry change (a test compares).\n\
         #\n\
         # `study-observer` (experiments/src/study/mod.rs) as a sweep: its sweepable grid at the\n\
         # lab's h, encoder counts and torques, h x noise x plant x method (none, ffb, observer\n\
         # parameters x gain) x mode x seeds = {cells} cells. Every cell is the study's own run\n\
         # (module docs of experiments::study::sweep). kappa_lab = {lab_rate} 1/s.\n\
         # `furuta study --cells DIR` analyses a merged run of it."
    );
    let _ = writeln!(t, "\n[sweep]\nname = \"{NAME}\"");
    let _ = writeln!(
        t,
        "description = \"study-observer's sweepable grid: h x noise x plant x method x mode x seeds, {} s\"",
        design.horizon
    );
    let _ = writeln!(t, "seeds = {}", seeds_text(&seeds));
    let _ = writeln!(t, "horizon = {}", Value::Float(design.horizon));
    let _ = writeln!(t, "identification_horizon = {}", Value::Float(design.horizon));
    let outputs: Vec<String> = OUTPUTS.iter().map(|s| (*s).to_owned()).collect();
    let _ = writeln!(t, "outputs = [{}]", quoted(&outputs));
    let _ = writeln!(t, "\n[template]\nscenario = \"{TEMPLATE}\"");
    for f in &factors {
        let _ = writeln!(t, "\n[[factor]]\nname = \"{}\"\npath = \"{}\"", f.name, f.path);
        let _ = writeln!(
            t,
            "labels = [\n{}]",
            lines(f.labels.iter().map(|l| Value::String(l.clone()).to_string()))
        );
        let _ = writeln!(t, "levels = [\n{}]", lines(f.levels.iter().map(Value::to_string)));
    }
    Ok(t)
}

fn lines(items: impl Iterator<Item = String>) -> String {
    items.fold(String::new(), |mut out, s| {
        let _ = writeln!(out, "    {s},");
        out
    })
}

/// [`observer_sweep_toml_with`] with `κ_lab` from the baseline identification
/// ([`lab_rate`]).
///
/// # Errors
/// As [`observer_sweep_toml_with`] and [`lab_rate`].
pub fn observer_sweep_toml(design: &StudyDesign) -> Result<String> {
    observer_sweep_toml_with(design, lab_rate(design)?)
}
