//! The study's levels ([`StudyDesign`]): the full design, the reduced one of the tests, the
//! sweepable one, and the cells each part of the study runs.

use serde::{Deserialize, Serialize};

use super::cell::{Cell, Factor, ParameterError, PlantFriction};
use crate::error::{ExperimentError, Result};

/// The study's levels and settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudyDesign {
    /// Sample-period levels (s).
    pub sample_periods: Vec<f64>,
    /// Noise levels (multiples of the member's).
    pub noise_levels: Vec<f64>,
    /// Encoder-resolution levels (counts per revolution at 10 ms).
    pub encoder_counts: Vec<u32>,
    /// Plant levels.
    pub plants: Vec<PlantFriction>,
    /// Observer-parameter levels.
    pub parameter_errors: Vec<ParameterError>,
    /// Observer-gain levels (multiples of the lab's).
    pub gains: Vec<f64>,
    /// Whether to move the non-friction torques (the level "removed").
    pub torques: bool,
    /// The lab baseline: the registered scenarios.
    pub baseline: Cell,
    /// Ideal levels of the sensors, plant, parameters and torques (the ideal `h` and gain are
    /// chosen on the selection seeds; the values here are what is used if no level is
    /// stable there).
    pub ideal: Cell,
    /// Noise seeds (indices added to [`crate::lab::SEED`]) on which the ideal `h` and gain
    /// are chosen; no reported number uses them.
    pub selection_seeds: Vec<u64>,
    /// Noise seeds on which every reported number is computed; disjoint from the selection
    /// seeds.
    pub report_seeds: Vec<u64>,
    /// Horizon of every run (s).
    pub horizon: f64,
    /// Run the factorial after the one-factor-at-a-time sweeps.
    pub factorial: bool,
}

impl StudyDesign {
    /// The study of the module docs: every level, selection seeds 0–3, report seeds 8–15,
    /// 20 s; the baseline's resolution is the calibrated member's.
    pub fn full() -> Self {
        let member = crate::lab::calibrated();
        let counts = member.0[crate::lab::family::ENCODER_COUNTS_INDEX].round() as u32;
        let baseline = Cell {
            sample_period: crate::lab::SAMPLE_PERIOD,
            noise: 1.0,
            encoder_counts: counts,
            plant: PlantFriction::Lugre,
            parameters: ParameterError::Identified,
            gain: 1.0,
            torques: true,
        };
        let resolution = crate::lab::family::PARAMETERS[crate::lab::family::ENCODER_COUNTS_INDEX];
        let finest = resolution.upper as u32;
        Self {
            sample_periods: vec![1e-3, 2e-3, 5e-3, 1e-2, 2e-2],
            noise_levels: vec![0.0, 1.0, 2.0],
            encoder_counts: vec![1024, 2048, 4096, 8192, finest],
            plants: vec![PlantFriction::Dahl, PlantFriction::Lugre],
            parameter_errors: std::iter::once(ParameterError::Identified)
                .chain([-0.3, 0.0, 0.3].map(|error| ParameterError::Relative { error }))
                .collect(),
            gains: (-2..=2).map(|j| 3f64.powi(j)).collect(),
            torques: true,
            baseline,
            ideal: Cell {
                noise: 0.0,
                encoder_counts: finest,
                plant: PlantFriction::Dahl,
                parameters: ParameterError::Relative { error: 0.0 },
                torques: false,
                ..baseline
            },
            selection_seeds: (0..4).collect(),
            report_seeds: (8..16).collect(),
            horizon: 20.0,
            factorial: true,
        }
    }

    /// A reduced study for the test suite: two levels per factor, one selection seed, two
    /// report seeds, a short horizon.
    pub fn reduced(horizon: f64) -> Self {
        let full = Self::full();
        Self {
            sample_periods: vec![5e-3, 1e-2],
            noise_levels: vec![0.0, 1.0],
            encoder_counts: vec![full.baseline.encoder_counts, full.ideal.encoder_counts],
            plants: vec![PlantFriction::Dahl, PlantFriction::Lugre],
            parameter_errors: vec![
                ParameterError::Identified,
                ParameterError::Relative { error: 0.0 },
            ],
            gains: vec![1.0 / 3.0, 1.0],
            selection_seeds: vec![0],
            report_seeds: vec![1, 2],
            horizon,
            factorial: true,
            ..full
        }
    }

    /// This design restricted to what the study's sweep file can express ([`super::sweep`]): a
    /// sweep is a full factorial of independent fields, while the study's `h` factor moves
    /// the sample period and the encoder counts together and the torques factor three fields
    /// of two tables, whose products would far exceed a sweep's size limit. The sweepable
    /// design keeps the lab's `h`, resolution and torques (their factorial factors then have
    /// one level) and every other level.
    #[must_use]
    pub fn sweepable(&self) -> Self {
        let b = self.baseline;
        Self {
            sample_periods: vec![b.sample_period],
            encoder_counts: vec![b.encoder_counts],
            torques: false,
            ideal: Cell {
                sample_period: b.sample_period,
                encoder_counts: b.encoder_counts,
                torques: b.torques,
                ..self.ideal
            },
            ..self.clone()
        }
    }

    pub(crate) fn check(&self) -> Result<()> {
        let bad =
            |name, value, reason| Err(ExperimentError::InvalidParameter { name, value, reason });
        if self.selection_seeds.is_empty() || self.report_seeds.is_empty() {
            return bad("study.seeds", 0.0, "at least one selection and one report seed");
        }
        if let Some(s) = self.selection_seeds.iter().find(|s| self.report_seeds.contains(s)) {
            return bad("study.report_seeds", *s as f64, "must not be a selection seed");
        }
        if !(self.horizon.is_finite() && self.horizon > 0.0) {
            return bad("study.horizon", self.horizon, "must be finite and positive");
        }
        for &h in self.sample_periods.iter().chain([&self.baseline.sample_period]) {
            if !(h.is_finite() && h > 0.0) {
                return bad("study.sample_periods", h, "must be finite and positive");
            }
        }
        for &n in self.noise_levels.iter().chain([&self.baseline.noise, &self.ideal.noise]) {
            if !(n.is_finite() && n >= 0.0) {
                return bad("study.noise_levels", n, "must be finite and non-negative");
            }
        }
        for &c in self.encoder_counts.iter().chain([&self.ideal.encoder_counts]) {
            if c == 0 {
                return bad("study.encoder_counts", 0.0, "must be at least one count");
            }
        }
        for &k in &self.gains {
            if !(k.is_finite() && k > 0.0) {
                return bad("study.gains", k, "must be finite and positive");
            }
        }
        for p in &self.parameter_errors {
            if let ParameterError::Relative { error } = p {
                if !(error.is_finite() && *error > -1.0) {
                    return bad(
                        "study.parameter_errors",
                        *error,
                        "must be finite and above −100 %",
                    );
                }
            }
        }
        Ok(())
    }

    /// The one-factor-at-a-time cells: the baseline with one factor moved to each of its
    /// levels, tagged with the factor (the baseline itself is tagged `None`).
    pub fn one_factor_cells(&self) -> Vec<(Option<Factor>, Cell)> {
        let b = self.baseline;
        let mut out = vec![(None, b)];
        let mut push = |f: Factor, c: Cell| {
            if !c.same(&b) {
                out.push((Some(f), c));
            }
        };
        for &h in &self.sample_periods {
            push(Factor::SamplePeriod, Cell { sample_period: h, ..b });
        }
        for &n in &self.noise_levels {
            push(Factor::Noise, Cell { noise: n, ..b });
        }
        for &c in &self.encoder_counts {
            push(Factor::EncoderCounts, Cell { encoder_counts: c, ..b });
        }
        for &p in &self.plants {
            push(Factor::PlantFriction, Cell { plant: p, ..b });
        }
        for &p in &self.parameter_errors {
            push(Factor::ParameterError, Cell { parameters: p, ..b });
        }
        for &k in &self.gains {
            push(Factor::Gain, Cell { gain: k, ..b });
        }
        if self.torques {
            push(Factor::Torques, Cell { torques: false, ..b });
        }
        out
    }

    /// The selection cells: the baseline, then the `h` sweep and the gain sweep around it.
    pub fn selection_cells(&self) -> Vec<Cell> {
        self.one_factor_cells()
            .into_iter()
            .filter(|(f, _)| matches!(f, None | Some(Factor::SamplePeriod | Factor::Gain)))
            .map(|(_, c)| c)
            .collect()
    }

    /// The gain sweep's cells: the baseline with every gain level (the baseline first).
    pub fn gain_cells(&self) -> Vec<Cell> {
        self.one_factor_cells()
            .into_iter()
            .filter(|(f, _)| matches!(f, None | Some(Factor::Gain)))
            .map(|(_, c)| c)
            .collect()
    }

    /// Whether a one-factor cell belongs to the gain sweep (run in velocity mode too).
    pub fn in_gain_sweep(&self, c: &Cell) -> bool {
        let b = self.baseline;
        Cell { gain: b.gain, ..*c }.same(&b)
    }

    /// The masks of the half fraction `2⁶⁻¹` with `I = ABCDEF`: the 32 masks with an even
    /// number of factors at their ideal level.
    pub fn factorial_masks() -> Vec<u32> {
        (0..64u32).filter(|m| m.count_ones() % 2 == 0).collect()
    }

    /// The factorial cells with `ideal` (its `h` and gain chosen on the selection seeds),
    /// by mask (bit `i`: [`Factor::FACTORIAL`]`[i]` ideal).
    pub fn factorial_cells(&self, ideal: &Cell) -> Vec<(u32, Cell)> {
        let b = self.baseline;
        Self::factorial_masks()
            .into_iter()
            .map(|mask| {
                let pick = |i: u32| mask & (1 << i) != 0;
                let (noise, encoder_counts) = if pick(1) {
                    (ideal.noise, ideal.encoder_counts)
                } else {
                    (b.noise, b.encoder_counts)
                };
                (
                    mask,
                    Cell {
                        sample_period: if pick(0) { ideal.sample_period } else { b.sample_period },
                        noise,
                        encoder_counts,
                        plant: if pick(2) { ideal.plant } else { b.plant },
                        parameters: if pick(3) { ideal.parameters } else { b.parameters },
                        gain: if pick(4) { ideal.gain } else { b.gain },
                        torques: if pick(5) { ideal.torques } else { b.torques },
                    },
                )
            })
            .collect()
    }
}
