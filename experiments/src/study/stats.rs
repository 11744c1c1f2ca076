//! Means, standard errors and 95 % t-intervals over noise seeds.
//!
//! Every number the study reports is an [`Estimate`]: the mean of `n` per-seed values, its
//! standard error `s/√n` and the two-sided 95 % Student-t interval `mean ± t(0.975, n−1)·se`.
//! Differences (gaps, effects) are estimated from per-seed differences, paired by seed. An
//! estimate is *significant* only when its interval excludes 0.

use serde::{Deserialize, Serialize};

/// `t(0.975, ν)` for ν = 1 … 30 (two-sided 95 %; standard tables).
const T975: [f64; 30] = [
    12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
    2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
    2.052, 2.048, 2.045, 2.042,
];

/// The 0.975 quantile of Student's t with `df` degrees of freedom (`df` ≥ 1): the table for
/// `df` ≤ 30, the Cornish–Fisher expansion (error < 1e-4) above. `NaN` for `df` = 0.
pub fn t975(df: usize) -> f64 {
    if df == 0 {
        return f64::NAN;
    }
    if let Some(t) = T975.get(df - 1) {
        return *t;
    }
    let z: f64 = 1.959_963_984_540_054;
    let v = df as f64;
    z + (z.powi(3) + z) / (4.0 * v)
        + (5.0 * z.powi(5) + 16.0 * z.powi(3) + 3.0 * z) / (96.0 * v * v)
}

/// An interval that excludes 0 by less than this is rounding, not a finding: the study's
/// `J` are of order 1, and an effect that is exactly 0 in exact arithmetic (e.g. two cells
/// whose runs are identical) comes out as ±1e-16 with a zero-width interval.
pub const ROUNDING: f64 = 1e-9;

/// Mean, standard error and 95 % interval of per-seed values.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    /// Number of values.
    pub n: usize,
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation (`None` for one value).
    pub sd: Option<f64>,
    /// Standard error of the mean `sd/√n` (`None` for one value).
    pub se: Option<f64>,
    /// Lower end of the 95 % t-interval (`None` for one value).
    pub lo: Option<f64>,
    /// Upper end of the 95 % t-interval (`None` for one value).
    pub hi: Option<f64>,
}

impl Estimate {
    /// The estimate from `values` (non-finite values are left out); `None` if none is left.
    pub fn of(values: &[f64]) -> Option<Self> {
        let ok: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
        let n = ok.len();
        if n == 0 {
            return None;
        }
        let mean = ok.iter().sum::<f64>() / n as f64;
        let (sd, se, lo, hi) = if n > 1 {
            let sd = (ok.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt();
            let se = sd / (n as f64).sqrt();
            let t = t975(n - 1);
            (Some(sd), Some(se), Some(mean - t * se), Some(mean + t * se))
        } else {
            (None, None, None, None)
        };
        Some(Self { n, mean, sd, se, lo, hi })
    }

    /// The interval excludes 0 by more than [`ROUNDING`] (never for fewer than two values).
    pub fn significant(&self) -> bool {
        self.positive() || self.negative()
    }

    /// Significantly above 0.
    pub fn positive(&self) -> bool {
        self.lo.is_some_and(|lo| lo > ROUNDING)
    }

    /// Significantly below 0.
    pub fn negative(&self) -> bool {
        self.hi.is_some_and(|hi| hi < -ROUNDING)
    }

    /// Half-width of the 95 % interval.
    pub fn half_width(&self) -> Option<f64> {
        Some(self.hi? - self.mean)
    }

    /// `mean ± half-width (95 %, n = …)` with `digits` decimals, signed if `signed`.
    pub fn text(&self, digits: usize, signed: bool) -> String {
        let m = if signed {
            format!("{:+.digits$}", self.mean)
        } else {
            format!("{:.digits$}", self.mean)
        };
        match self.half_width() {
            Some(h) => format!("{m} ± {h:.digits$} (95 %, n = {})", self.n),
            None => format!("{m} (n = {}, no interval)", self.n),
        }
    }

    /// `mean ± se` with `digits` decimals (for tables).
    pub fn mean_se(&self, digits: usize) -> String {
        match self.se {
            Some(se) => format!("{:.digits$} ± {se:.digits$}", self.mean),
            None => format!("{:.digits$}", self.mean),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn t_quantiles() {
        assert_eq!(t975(1), 12.706);
        assert_eq!(t975(7), 2.365);
        // Tabulated: t(0.975, 40) = 2.021, 60: 2.000, 120: 1.980.
        assert!((t975(40) - 2.021).abs() < 1e-3);
        assert!((t975(60) - 2.000).abs() < 1e-3);
        assert!((t975(120) - 1.980).abs() < 1e-3);
        // Continuous at the end of the table.
        assert!((t975(31) - 2.040).abs() < 1e-3);
    }

    #[test]
    fn estimate_of_known_values() {
        let e = Estimate::of(&[1.0, 2.0, 3.0, 4.0]).unwrap();
        assert_eq!(e.n, 4);
        assert!((e.mean - 2.5).abs() < 1e-12);
        let sd = (5.0f64 / 3.0).sqrt();
        assert!((e.sd.unwrap() - sd).abs() < 1e-12);
        assert!((e.se.unwrap() - sd / 2.0).abs() < 1e-12);
        assert!((e.hi.unwrap() - (2.5 + 3.182 * sd / 2.0)).abs() < 1e-12);
        assert!(e.significant() && e.positive() && !e.negative());
        let z = Estimate::of(&[-1.0, 1.0, -0.5, 0.6]).unwrap();
        assert!(!z.significant());
        // Rounding-level "effects" with a zero-width interval are not significant.
        let r = Estimate::of(&[-1e-17, -1e-17, -1e-17]).unwrap();
        assert!(!r.significant());
        let one = Estimate::of(&[5.0]).unwrap();
        assert!(one.se.is_none() && !one.significant());
        assert!(Estimate::of(&[f64::NAN]).is_none());
    }
}
