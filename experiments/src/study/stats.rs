//! Means, standard errors and 95 % t-intervals over noise seeds.
//!
//! Every number the study reports is an [`Estimate`]: the mean of `n` per-seed values, its
//! standard error `s/√n` and the two-sided 95 % Student-t interval `mean ± t(0.975, n−1)·se`.
//! Differences (gaps, effects) are estimated from per-seed differences, paired by seed. An
//! estimate is *significant* only when its interval excludes 0. Where several tests are read
//! together (the factorial's effects), their two-sided t-test p-values ([`Estimate::p_value`])
//! are adjusted by Holm's step-down method ([`holm`]), which controls the family-wise error
//! rate at the nominal level for any dependence between the tests.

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

    /// The two-sided p-value of the one-sample t-test of mean 0 (`None` for one value; 1 for
    /// a rounding-level mean, see [`ROUNDING`]; 0 for a non-zero mean with zero spread).
    pub fn p_value(&self) -> Option<f64> {
        let se = self.se?;
        if self.mean.abs() <= ROUNDING {
            return Some(1.0);
        }
        if se == 0.0 {
            return Some(0.0);
        }
        Some(t_two_sided_p(self.mean / se, (self.n - 1) as f64))
    }

    /// `mean ± se` with `digits` decimals (for tables).
    pub fn mean_se(&self, digits: usize) -> String {
        match self.se {
            Some(se) => format!("{:.digits$} ± {se:.digits$}", self.mean),
            None => format!("{:.digits$}", self.mean),
        }
    }
}

/// Two-sided p-value `P(|T| ≥ |t|)` of Student's t with `df` degrees of freedom:
/// `I_{df/(df+t²)}(df/2, 1/2)` (regularised incomplete beta function).
pub fn t_two_sided_p(t: f64, df: f64) -> f64 {
    if !(t.is_finite() && df > 0.0) {
        return if t.is_infinite() { 0.0 } else { f64::NAN };
    }
    incomplete_beta(df / (df + t * t), 0.5 * df, 0.5).clamp(0.0, 1.0)
}

fn ln_gamma(x: f64) -> f64 {
    // Lanczos approximation (g = 7, n = 9), relative error below 1e-13 for x > 0.
    const G: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = G[0];
    let t = x + 7.5;
    for (i, g) in G.iter().enumerate().skip(1) {
        a += g / (x + i as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// The regularised incomplete beta function `I_x(a, b)` (continued fraction, modified Lentz).
fn incomplete_beta(x: f64, a: f64, b: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let front =
        (ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln()).exp();
    // The fraction converges fast for x < (a + 1)/(a + b + 2); use the symmetry otherwise.
    if x > (a + 1.0) / (a + b + 2.0) {
        return 1.0 - incomplete_beta(1.0 - x, b, a);
    }
    let tiny = 1e-300;
    let (mut c, mut d) = (1.0, 1.0 - (a + b) * x / (a + 1.0));
    d = 1.0 / if d.abs() < tiny { tiny } else { d };
    let mut f = d;
    for m in 1..300 {
        let m = f64::from(m);
        let num = m * (b - m) * x / ((a + 2.0 * m - 1.0) * (a + 2.0 * m));
        for numerator in [num, -(a + m) * (a + b + m) * x / ((a + 2.0 * m) * (a + 2.0 * m + 1.0))] {
            d = 1.0 + numerator * d;
            d = 1.0 / if d.abs() < tiny { tiny } else { d };
            c = 1.0 + numerator / c;
            if c.abs() < tiny {
                c = tiny;
            }
            f *= c * d;
        }
        if (c * d - 1.0).abs() < 1e-15 {
            break;
        }
    }
    front * f / a
}

/// Holm's step-down adjustment of the p-values `p` (same order; `None` stays `None`): the
/// `i`-th smallest of the `m` present values becomes `max_{j ≤ i} min(1, (m − j + 1) p_(j))`.
/// Rejecting where the adjusted value is below α controls the family-wise error rate at α.
pub fn holm(p: &[Option<f64>]) -> Vec<Option<f64>> {
    let mut order: Vec<(usize, f64)> =
        p.iter().enumerate().filter_map(|(i, x)| x.map(|x| (i, x))).collect();
    order.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
    let m = order.len();
    let mut out = vec![None; p.len()];
    let mut running: f64 = 0.0;
    for (rank, (i, x)) in order.into_iter().enumerate() {
        running = running.max(((m - rank) as f64 * x).min(1.0));
        out[i] = Some(running);
    }
    out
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

    #[test]
    fn t_test_p_values_match_the_tables() {
        // t(0.975, ν) from the table gives p = 0.05; t(0.995, 8) = 3.355 gives 0.01.
        for df in [1usize, 4, 7, 15, 30] {
            let p = t_two_sided_p(t975(df), df as f64);
            assert!((p - 0.05).abs() < 2e-4, "df {df}: {p}");
        }
        assert!((t_two_sided_p(3.355, 8.0) - 0.01).abs() < 1e-4);
        assert!((t_two_sided_p(0.0, 5.0) - 1.0).abs() < 1e-12);
        // Cauchy (ν = 1): p = 1 − 2 atan(t)/π.
        let p = t_two_sided_p(2.0, 1.0);
        assert!((p - (1.0 - 2.0 * 2f64.atan() / std::f64::consts::PI)).abs() < 1e-10);
        let e = Estimate::of(&[1.0, 2.0, 3.0, 4.0]).unwrap();
        let t = e.mean / e.se.unwrap();
        assert!((e.p_value().unwrap() - t_two_sided_p(t, 3.0)).abs() < 1e-15);
    }

    #[test]
    fn holm_adjusts_a_known_example() {
        // p = (0.01, 0.04, 0.03, 0.005): sorted 0.005·4, 0.01·3, 0.03·2, 0.04·1
        // = 0.02, 0.03, 0.06, 0.06 (the running maximum).
        let adj = holm(&[Some(0.01), Some(0.04), Some(0.03), Some(0.005), None]);
        let want = [0.03, 0.06, 0.06, 0.02];
        for (a, w) in adj.iter().zip(want) {
            assert!((a.unwrap() - w).abs() < 1e-12);
        }
        assert_eq!(adj[4], None);
    }

    proptest::proptest! {
        #[test]
        fn holm_is_at_least_the_raw_p_keeps_the_order_and_stays_below_one(
            p in proptest::collection::vec(0.0f64..=1.0, 1..30)
        ) {
            let raw: Vec<Option<f64>> = p.iter().copied().map(Some).collect();
            let adj: Vec<f64> = holm(&raw).into_iter().map(Option::unwrap).collect();
            for (i, (a, r)) in adj.iter().zip(&p).enumerate() {
                proptest::prop_assert!(*a >= *r && *a <= 1.0);
                for (b, q) in adj.iter().zip(&p).skip(i + 1) {
                    if r < q { proptest::prop_assert!(a <= b); }
                }
            }
        }

        #[test]
        fn p_values_fall_as_t_grows(t in 0.0f64..20.0, dt in 0.01f64..5.0, df in 1.0f64..40.0) {
            let (a, b) = (t_two_sided_p(t, df), t_two_sided_p(t + dt, df));
            proptest::prop_assert!((0.0..=1.0).contains(&a) && b <= a + 1e-12);
        }
    }
}
