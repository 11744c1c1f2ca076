//! Fits of the LuGre model's parameters to data (SPEC §4.4), usable on user data: the
//! steady-state Stribeck curve, the presliding stiffness, and the dynamic parameters by
//! output-error least squares. Nonlinear fits use Levenberg–Marquardt (crate
//! `levenberg-marquardt`), and every fit reports how well the data determine each parameter.

use friction_models::bristle::{advance_exact, sgn};
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt, TerminationReason};
use nalgebra::{DMatrix, DVector, Dyn, Matrix3, OMatrix, OVector, U2, U4, Vector3, storage::Owned};

use crate::error::{EstimationError, Result, finite_data};

/// How well one fitted parameter is determined.
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterConfidence {
    /// The parameter's name.
    pub name: &'static str,
    /// The fitted value.
    pub value: f64,
    /// Standard error `σ̂ √((JᵀJ)⁻¹)_jj` with `σ̂² = RSS/(m − n)` (≈ 0 for exact data that
    /// fit; ∞ for a parameter the data do not determine at all).
    pub std_error: f64,
}

impl ParameterConfidence {
    /// `std_error / |value|`.
    pub fn relative_std_error(&self) -> f64 {
        self.std_error / self.value.abs()
    }
}

/// The quality of a least-squares fit.
///
/// `singular_values` are those of the Jacobian with each column scaled by its parameter
/// (`∂r/∂ln p`), so they measure how strongly a *relative* change of the parameters moves the
/// residuals, largest first. A small last singular value (relative to the first) means a
/// combination of parameters the data cannot pin down, whatever the noise;
/// `weakest_direction` is that combination (in relative changes of the parameters).
#[derive(Debug, Clone, PartialEq)]
pub struct FitReport {
    /// Per-parameter values and standard errors.
    pub parameters: Vec<ParameterConfidence>,
    /// Root mean square of the residuals at the solution.
    pub rms_residual: f64,
    /// Singular values of the relative-sensitivity Jacobian, largest first.
    pub singular_values: Vec<f64>,
    /// The right singular vector of the smallest singular value.
    pub weakest_direction: Vec<f64>,
    /// Number of residual evaluations of the solver (0 for a linear fit).
    pub evaluations: usize,
}

impl FitReport {
    /// Ratio of the largest to the smallest singular value (∞ if the smallest is 0).
    pub fn condition_number(&self) -> f64 {
        match (self.singular_values.first(), self.singular_values.last()) {
            (Some(&a), Some(&b)) if b > 0.0 => a / b,
            _ => f64::INFINITY,
        }
    }

    fn from_jacobian(
        names: &[&'static str],
        values: &[f64],
        jacobian: &DMatrix<f64>,
        residuals: &DVector<f64>,
        evaluations: usize,
    ) -> Self {
        let (m, n) = jacobian.shape();
        let rss = residuals.norm_squared();
        let noise_variance = if m > n { rss / (m - n) as f64 } else { 0.0 };
        let mut scaled = jacobian.clone();
        for (j, mut col) in scaled.column_iter_mut().enumerate() {
            col *= values.get(j).copied().unwrap_or(1.0).abs();
        }
        let svd = scaled.svd(false, true);
        let mut order: Vec<usize> = (0..svd.singular_values.len()).collect();
        order.sort_by(|&a, &b| svd.singular_values[b].total_cmp(&svd.singular_values[a]));
        let singular_values: Vec<f64> = order.iter().map(|&i| svd.singular_values[i]).collect();
        let weakest_direction = match (order.last(), svd.v_t.as_ref()) {
            (Some(&i), Some(vt)) => vt.row(i).iter().copied().collect(),
            _ => Vec::new(),
        };
        // Covariance from the SVD of the scaled Jacobian, not from JᵀJ, whose smallest
        // eigenvalues drown in rounding: cov(p_j, p_j) = p_j² Σ_i V_ji² / s_i².
        let parameters = names
            .iter()
            .zip(values)
            .enumerate()
            .map(|(j, (&name, &value))| {
                let mut var = 0.0;
                if let Some(vt) = svd.v_t.as_ref() {
                    for (i, &s) in svd.singular_values.iter().enumerate() {
                        let vji = vt[(i, j)];
                        var += if s > 0.0 { vji * vji / (s * s) } else { f64::INFINITY };
                    }
                }
                let std_error = value.abs() * (noise_variance * var).sqrt();
                ParameterConfidence {
                    name,
                    value,
                    std_error: if std_error.is_nan() { f64::INFINITY } else { std_error },
                }
            })
            .collect();
        Self {
            parameters,
            rms_residual: (rss / m.max(1) as f64).sqrt(),
            singular_values,
            weakest_direction,
            evaluations,
        }
    }
}

fn reason(t: &TerminationReason) -> &'static str {
    match t {
        TerminationReason::User(s)
        | TerminationReason::Numerical(s)
        | TerminationReason::NoImprovementPossible(s)
        | TerminationReason::WrongDimensions(s) => s,
        TerminationReason::LostPatience => "too many evaluations",
        TerminationReason::NoParameters => "no parameters",
        TerminationReason::NoResiduals => "no residuals",
        _ => "unsuccessful termination",
    }
}

fn check_pairs(what: &'static str, a: &[f64], b: &[f64], needed: usize) -> Result<()> {
    if a.len() != b.len() {
        return Err(EstimationError::LengthMismatch { what, left: a.len(), right: b.len() });
    }
    if a.len() < needed {
        return Err(EstimationError::InsufficientData { what, needed, got: a.len() });
    }
    for &x in a {
        finite_data("velocity/displacement", x)?;
    }
    for &x in b {
        finite_data("force", x)?;
    }
    Ok(())
}

/// The steady-state friction of LuGre (and of the static Stribeck map):
/// `F_ss(v) = sgn(v) (fc + (fs − fc) e^{−(v/vs)²}) + σ2 v` (SPEC §2).
#[derive(Debug, Clone, PartialEq)]
pub struct StribeckFit {
    /// Coulomb level `fc`.
    pub coulomb: f64,
    /// Stiction level `fs`.
    pub stiction: f64,
    /// Stribeck velocity `vs`.
    pub stribeck_velocity: f64,
    /// Viscous coefficient `σ2`.
    pub viscous: f64,
    /// Fit quality (parameters `fc, fs, vs, σ2`).
    pub report: FitReport,
}

impl StribeckFit {
    /// The fitted curve at `velocity`.
    pub fn force(&self, velocity: f64) -> f64 {
        stribeck(self.coulomb, self.stiction, self.stribeck_velocity, self.viscous, velocity)
    }
}

#[inline]
fn stribeck(fc: f64, fs: f64, vs: f64, s2: f64, v: f64) -> f64 {
    let r = v / vs;
    sgn(v) * (fc + (fs - fc) * (-r * r).exp()) + s2 * v
}

/// Parameters `(fc, fs, ln vs, σ2)`: the log keeps `vs > 0` and makes its column scale-free.
struct StribeckProblem<'a> {
    v: &'a [f64],
    f: &'a [f64],
    p: OVector<f64, U4>,
}

impl LeastSquaresProblem<f64, Dyn, U4> for StribeckProblem<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, U4>;
    type ParameterStorage = Owned<f64, U4>;

    fn set_params(&mut self, x: &OVector<f64, U4>) {
        self.p = *x;
    }
    fn params(&self) -> OVector<f64, U4> {
        self.p
    }
    fn residuals(&self) -> Option<DVector<f64>> {
        let (fc, fs, vs, s2) = (self.p[0], self.p[1], self.p[2].exp(), self.p[3]);
        Some(DVector::from_iterator(
            self.v.len(),
            self.v.iter().zip(self.f).map(|(&v, &f)| stribeck(fc, fs, vs, s2, v) - f),
        ))
    }
    fn jacobian(&self) -> Option<OMatrix<f64, Dyn, U4>> {
        let (fc, fs, vs) = (self.p[0], self.p[1], self.p[2].exp());
        let mut j = OMatrix::<f64, Dyn, U4>::zeros(self.v.len());
        for (i, &v) in self.v.iter().enumerate() {
            let r2 = (v / vs) * (v / vs);
            let e = (-r2).exp();
            let s = sgn(v);
            j[(i, 0)] = s * (1.0 - e);
            j[(i, 1)] = s * e;
            j[(i, 2)] = s * (fs - fc) * e * 2.0 * r2;
            j[(i, 3)] = v;
        }
        Some(j)
    }
}

/// Linear LS for `(fc, fs, σ2)` at a fixed `vs` (the model is linear in them): returns the
/// parameters and the residual sum of squares.
fn stribeck_linear(v: &[f64], f: &[f64], vs: f64) -> Option<(Vector3<f64>, f64)> {
    let mut a = Matrix3::zeros();
    let mut b = Vector3::zeros();
    let row = |v: f64| {
        let e = (-(v / vs) * (v / vs)).exp();
        Vector3::new(sgn(v) * (1.0 - e), sgn(v) * e, v)
    };
    for (&vi, &fi) in v.iter().zip(f) {
        let r = row(vi);
        a += r * r.transpose();
        b += r * fi;
    }
    let x = a.cholesky()?.solve(&b);
    let rss = v.iter().zip(f).map(|(&vi, &fi)| (row(vi).dot(&x) - fi).powi(2)).sum();
    Some((x, rss))
}

/// Fits the steady-state Stribeck curve to `(velocity, friction)` pairs from constant-velocity
/// runs (stage 1 of the staged LuGre identification, SPEC §4.4).
///
/// The model is linear in `(fc, fs, σ2)` for a fixed `vs`, so the start is the best of a
/// log-spaced scan of `vs` over the range of the data with those three solved by linear least
/// squares (variable projection); Levenberg–Marquardt then refines all four. Data should
/// cover speeds well below and well above `vs`; zero velocities are rejected.
///
/// ```
/// use estimation::nls::fit_stribeck;
///
/// let v: Vec<f64> = (0..20).map(|k| 0.01 * 1.35f64.powi(k)).collect();
/// let f: Vec<f64> = v.iter().map(|&v| 0.1 + 0.05 * (-(v / 0.1f64).powi(2)).exp() + 0.04 * v).collect();
/// let fit = fit_stribeck(&v, &f)?;
/// assert!((fit.stribeck_velocity - 0.1).abs() < 1e-6);
/// # Ok::<(), estimation::EstimationError>(())
/// ```
///
/// The fit refuses what the data cannot determine: fewer than [`MIN_STRIBECK_SPEEDS`]
/// distinct speeds (two speed levels once gave `fc = −0.21`, `fs = 1406` with `Ok`), a
/// singular design, and a result that is not a Stribeck curve (`fc ≤ 0`, `fs < fc`, `σ2 < 0`,
/// non-finite).
///
/// # Errors
/// [`EstimationError::LengthMismatch`], [`EstimationError::InsufficientData`] (fewer than 5
/// points), [`EstimationError::NonFiniteData`], [`EstimationError::InvalidParameter`] for a
/// zero velocity, [`EstimationError::NotIdentifiable`] for too few distinct speeds,
/// [`EstimationError::SingularDesign`], [`EstimationError::Unphysical`],
/// [`EstimationError::FitFailed`].
pub fn fit_stribeck(velocities: &[f64], forces: &[f64]) -> Result<StribeckFit> {
    const WHAT: &str = "Stribeck fit";
    check_pairs(WHAT, velocities, forces, 5)?;
    let distinct = distinct_speeds(velocities);
    if distinct < MIN_STRIBECK_SPEEDS {
        return Err(EstimationError::NotIdentifiable {
            what: WHAT,
            reason: format!(
                "{distinct} distinct speeds in the data; the curve's four parameters need at least                  {MIN_STRIBECK_SPEEDS} (well below and well above the Stribeck velocity)"
            ),
        });
    }
    let (mut lo, mut hi) = (f64::INFINITY, 0.0_f64);
    for &v in velocities {
        if v == 0.0 {
            return Err(EstimationError::InvalidParameter {
                name: "velocities",
                value: v,
                reason: "the steady-state curve is undefined at zero velocity",
            });
        }
        lo = lo.min(v.abs());
        hi = hi.max(v.abs());
    }
    let mut best: Option<(Vector3<f64>, f64, f64)> = None;
    let steps = 60;
    for k in 0..=steps {
        let vs = (0.3 * lo) * ((3.0 * hi) / (0.3 * lo)).powf(f64::from(k) / f64::from(steps));
        if let Some((x, rss)) = stribeck_linear(velocities, forces, vs)
            && best.as_ref().is_none_or(|b| rss < b.1)
        {
            best = Some((x, rss, vs));
        }
    }
    let Some((x0, _, vs0)) = best else {
        return Err(EstimationError::SingularDesign {
            what: WHAT,
            condition: f64::INFINITY,
            reason: "no Stribeck velocity in the data's range separates fc, fs and σ2",
        });
    };
    let problem = StribeckProblem {
        v: velocities,
        f: forces,
        p: OVector::<f64, U4>::new(x0[0], x0[1], vs0.ln(), x0[2]),
    };
    let (problem, report) = LevenbergMarquardt::new().with_patience(200).minimize(problem);
    if !report.termination.was_successful() {
        return Err(EstimationError::FitFailed { what: WHAT, reason: reason(&report.termination) });
    }
    let p = problem.p;
    let (coulomb, stiction, stribeck_velocity, viscous) = (p[0], p[1], p[2].exp(), p[3]);
    let residuals = problem.residuals().unwrap_or_else(|| DVector::zeros(velocities.len()));
    // Report in (fc, fs, vs, σ2): the ln vs column is ∂r/∂ln vs = vs ∂r/∂vs.
    let mut j = problem.jacobian().map_or_else(
        || DMatrix::zeros(velocities.len(), 4),
        |j| DMatrix::from_iterator(j.nrows(), 4, j.iter().copied()),
    );
    j.column_mut(2).scale_mut(1.0 / stribeck_velocity);
    let report = FitReport::from_jacobian(
        &["coulomb", "stiction", "stribeck_velocity", "viscous"],
        &[coulomb, stiction, stribeck_velocity, viscous],
        &j,
        &residuals,
        report.number_of_evaluations,
    );
    for (name, value) in [
        ("coulomb", coulomb),
        ("stiction", stiction),
        ("stribeck_velocity", stribeck_velocity),
        ("viscous", viscous),
    ] {
        if !value.is_finite() {
            return Err(EstimationError::Unphysical { name, value, reason: "non-finite fit" });
        }
    }
    if coulomb <= 0.0 {
        return Err(EstimationError::Unphysical {
            name: "coulomb",
            value: coulomb,
            reason: "the Coulomb level must be positive",
        });
    }
    if stiction < coulomb {
        return Err(EstimationError::Unphysical {
            name: "stiction",
            value: stiction,
            reason: "the stiction level must be at least the Coulomb level",
        });
    }
    if viscous < 0.0 {
        return Err(EstimationError::Unphysical {
            name: "viscous",
            value: viscous,
            reason: "the viscous coefficient must be non-negative",
        });
    }
    let condition = report.condition_number();
    if condition.is_nan() || condition >= MAX_CONDITION {
        return Err(EstimationError::SingularDesign {
            what: WHAT,
            condition,
            reason: "the data do not separate the curve's parameters (e.g. vs on a flat curve)",
        });
    }
    Ok(StribeckFit { coulomb, stiction, stribeck_velocity, viscous, report })
}

/// Fewest distinct speeds [`fit_stribeck`] accepts (one more than its four parameters).
pub const MIN_STRIBECK_SPEEDS: usize = 5;

/// Largest condition number of a fit's relative-sensitivity Jacobian that is still solved.
pub const MAX_CONDITION: f64 = 1e10;

/// Distinct `|v|` (closer than 1e-3 of the largest count once).
fn distinct_speeds(velocities: &[f64]) -> usize {
    let mut v: Vec<f64> = velocities.iter().map(|v| v.abs()).collect();
    v.sort_by(f64::total_cmp);
    let resolution = 1e-3 * v.last().copied().unwrap_or(0.0);
    let mut count = 0;
    let mut last = f64::NEG_INFINITY;
    for x in v {
        if x - last > resolution {
            count += 1;
            last = x;
        }
    }
    count
}

/// The presliding stiffness `σ0` from a slow monotone loading that starts at rest with an
/// unloaded contact (`z = 0`) and stays below break-away (stage 2, SPEC §4.4).
///
/// For `|v| ≪ vs` the bristle equation gives `dz/dx = 1 − σ0 z/fs` along the displacement
/// `x`, so the bristle force is `σ0 z = fs (1 − e^{−σ0 x/fs})`: a spring of stiffness `σ0` at
/// small `x` that softens towards `fs`. Linearised, `−fs ln(1 − F/fs) = σ0 x`, which is fitted
/// through the origin by least squares (exact for the model, not only the initial slope).
/// `forces` are the friction forces with the viscous part `σ2 v` (and, for slow loading, the
/// negligible `σ1 ż`) removed; `stiction` is `fs` from the Stribeck fit. Points with
/// `|F| ≥ fs` (sliding) are rejected.
///
/// # Errors
/// [`EstimationError::LengthMismatch`], [`EstimationError::InsufficientData`],
/// [`EstimationError::NonFiniteData`], [`EstimationError::InvalidParameter`] for a bad
/// `stiction`, [`EstimationError::SingularDesign`] when every displacement is zero,
/// [`EstimationError::Unphysical`] for a force at or beyond `fs` or a non-positive slope.
pub fn fit_presliding_stiffness(
    displacements: &[f64],
    forces: &[f64],
    stiction: f64,
) -> Result<(f64, FitReport)> {
    const WHAT: &str = "presliding stiffness";
    check_pairs(WHAT, displacements, forces, 2)?;
    crate::error::positive("stiction", stiction)?;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    let mut ys = Vec::with_capacity(forces.len());
    for (&x, &f) in displacements.iter().zip(forces) {
        let ratio = f / stiction;
        if ratio.abs() >= 1.0 {
            return Err(EstimationError::Unphysical {
                name: "force",
                value: f,
                reason: "presliding data must stay below the stiction level",
            });
        }
        // Odd extension for unloading in the negative direction.
        let y = -stiction * sgn(ratio) * (-ratio.abs()).ln_1p();
        sxy += x * y;
        sxx += x * x;
        ys.push(y);
    }
    if sxx == 0.0 {
        return Err(EstimationError::SingularDesign {
            what: WHAT,
            condition: f64::INFINITY,
            reason: "every displacement is zero: the slope is undetermined",
        });
    }
    let sigma0 = sxy / sxx;
    if !(sigma0.is_finite() && sigma0 > 0.0) {
        return Err(EstimationError::Unphysical {
            name: "sigma0",
            value: sigma0,
            reason: "presliding slope must be positive",
        });
    }
    let j = DMatrix::from_column_slice(displacements.len(), 1, displacements);
    let r = DVector::from_iterator(
        ys.len(),
        displacements.iter().zip(&ys).map(|(&x, &y)| sigma0 * x - y),
    );
    Ok((sigma0, FitReport::from_jacobian(&["sigma0"], &[sigma0], &j, &r, 0)))
}

/// The static part of a LuGre model, known from the Stribeck fit, for
/// [`fit_lugre_dynamics`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteadyStateParams {
    /// Coulomb level `fc`.
    pub coulomb: f64,
    /// Stiction level `fs`.
    pub stiction: f64,
    /// Stribeck velocity `vs`.
    pub stribeck_velocity: f64,
    /// Viscous coefficient `σ2`.
    pub viscous: f64,
}

/// `ss` must be a Stribeck curve: `fc > 0`, `fs ≥ fc`, `vs > 0`, `σ2 ≥ 0`, all finite.
fn check_steady_state(ss: &SteadyStateParams) -> Result<()> {
    crate::error::positive("coulomb", ss.coulomb)?;
    crate::error::positive("stribeck_velocity", ss.stribeck_velocity)?;
    for (name, value, ok) in [
        ("stiction", ss.stiction, ss.stiction >= ss.coulomb),
        ("viscous", ss.viscous, ss.viscous >= 0.0),
    ] {
        if !(value.is_finite() && ok) {
            return Err(EstimationError::InvalidParameter {
                name,
                value,
                reason: "the steady state needs fs ≥ fc and σ2 ≥ 0, finite",
            });
        }
    }
    Ok(())
}

/// Predicted LuGre friction along a measured velocity record sampled every `h`, starting from
/// `z = 0`. The bristle is advanced exactly (SPEC §2) over each interval with the mean of the
/// interval's two velocity samples held, which is second-order accurate.
pub fn lugre_force_along(
    ss: &SteadyStateParams,
    sigma0: f64,
    sigma1: f64,
    velocities: &[f64],
    h: f64,
    out: &mut Vec<f64>,
) {
    out.clear();
    let g = |v: f64| {
        let r = v / ss.stribeck_velocity;
        ss.coulomb + (ss.stiction - ss.coulomb) * (-r * r).exp()
    };
    let mut z = 0.0;
    let mut v_prev = velocities.first().copied().unwrap_or(0.0);
    for &v in velocities {
        let vm = f64::midpoint(v, v_prev);
        z = advance_exact(vm, z, h, sigma0, g(vm));
        let zdot = v - sigma0 * v.abs() * z / g(v);
        out.push(sigma0 * z + sigma1 * zdot + ss.viscous * v);
        v_prev = v;
    }
}

/// Parameters `(ln σ0, ln σ1)`.
struct DynamicProblem<'a> {
    ss: SteadyStateParams,
    v: &'a [f64],
    f: &'a [f64],
    h: f64,
    p: OVector<f64, U2>,
}

impl DynamicProblem<'_> {
    fn residuals_at(&self, p: &OVector<f64, U2>) -> DVector<f64> {
        let mut pred = Vec::with_capacity(self.v.len());
        lugre_force_along(&self.ss, p[0].exp(), p[1].exp(), self.v, self.h, &mut pred);
        DVector::from_iterator(pred.len(), pred.iter().zip(self.f).map(|(a, b)| a - b))
    }
}

impl LeastSquaresProblem<f64, Dyn, U2> for DynamicProblem<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, U2>;
    type ParameterStorage = Owned<f64, U2>;

    fn set_params(&mut self, x: &OVector<f64, U2>) {
        self.p = *x;
    }
    fn params(&self) -> OVector<f64, U2> {
        self.p
    }
    fn residuals(&self) -> Option<DVector<f64>> {
        Some(self.residuals_at(&self.p))
    }
    fn jacobian(&self) -> Option<OMatrix<f64, Dyn, U2>> {
        // Central differences in the log parameters.
        let step = 1e-6;
        let mut j = OMatrix::<f64, Dyn, U2>::zeros(self.v.len());
        for k in 0..2 {
            let mut plus = self.p;
            let mut minus = self.p;
            plus[k] += step;
            minus[k] -= step;
            let d = (self.residuals_at(&plus) - self.residuals_at(&minus)) / (2.0 * step);
            j.set_column(k, &d);
        }
        Some(j)
    }
}

/// Fits the dynamic LuGre parameters `σ0`, `σ1` to a velocity/friction record by output-error
/// least squares with the steady-state part `ss` held fixed (stage 3, SPEC §4.4): the
/// measured velocity drives the LuGre model ([`lugre_force_along`], from `z = 0`: the record
/// must start at rest with an unloaded contact) and the predicted friction is compared with
/// the measured one. Small-amplitude (presliding) records determine `σ0` and `σ1`; in gross
/// sliding they hardly matter. `sigma0_start` is typically the presliding-slope estimate;
/// `σ1` is started from a log-spaced scan.
///
/// # Errors
/// [`EstimationError::LengthMismatch`], [`EstimationError::InsufficientData`] (fewer than 10
/// samples), [`EstimationError::NonFiniteData`], [`EstimationError::InvalidParameter`] (also
/// for an `ss` that is not a Stribeck curve), [`EstimationError::NotIdentifiable`] for a
/// record without motion, [`EstimationError::FitFailed`], [`EstimationError::Unphysical`] for
/// a non-finite result, [`EstimationError::SingularDesign`] when the record does not separate
/// `σ0` and `σ1` (condition number ≥ [`MAX_CONDITION`]).
pub fn fit_lugre_dynamics(
    ss: &SteadyStateParams,
    velocities: &[f64],
    forces: &[f64],
    h: f64,
    sigma0_start: f64,
) -> Result<(f64, f64, FitReport)> {
    const WHAT: &str = "LuGre dynamic fit";
    check_pairs(WHAT, velocities, forces, 10)?;
    crate::error::positive("h", h)?;
    crate::error::positive("sigma0_start", sigma0_start)?;
    check_steady_state(ss)?;
    if velocities.iter().all(|&v| v == 0.0) {
        return Err(EstimationError::NotIdentifiable {
            what: WHAT,
            reason: "the velocity record never moves: the bristle is never loaded".into(),
        });
    }
    let mut problem = DynamicProblem {
        ss: *ss,
        v: velocities,
        f: forces,
        h,
        p: OVector::<f64, U2>::new(sigma0_start.ln(), 0.0),
    };
    // Scan σ1 over six decades around the critical damping 2√σ0 scale of a unit inertia.
    let mut best = f64::INFINITY;
    let mut start = problem.p;
    for k in -8..=4 {
        let p = OVector::<f64, U2>::new(
            sigma0_start.ln(),
            f64::from(k) * std::f64::consts::LN_10 * 0.5,
        );
        let rss = problem.residuals_at(&p).norm_squared();
        if rss < best {
            best = rss;
            start = p;
        }
    }
    problem.p = start;
    let (problem, report) = LevenbergMarquardt::new().with_patience(200).minimize(problem);
    if !report.termination.was_successful() {
        return Err(EstimationError::FitFailed { what: WHAT, reason: reason(&report.termination) });
    }
    let (sigma0, sigma1) = (problem.p[0].exp(), problem.p[1].exp());
    let r = problem.residuals_at(&problem.p);
    let jl = problem.jacobian().unwrap_or_else(|| OMatrix::<f64, Dyn, U2>::zeros(velocities.len()));
    // ∂r/∂p = ∂r/∂ln p / p.
    let mut j = DMatrix::from_iterator(jl.nrows(), 2, jl.iter().copied());
    j.column_mut(0).scale_mut(1.0 / sigma0);
    j.column_mut(1).scale_mut(1.0 / sigma1);
    let rep = FitReport::from_jacobian(
        &["sigma0", "sigma1"],
        &[sigma0, sigma1],
        &j,
        &r,
        report.number_of_evaluations,
    );
    for (name, value) in [("sigma0", sigma0), ("sigma1", sigma1)] {
        if !(value.is_finite() && value > 0.0) {
            return Err(EstimationError::Unphysical {
                name,
                value,
                reason: "the dynamic fit left the positive finite range",
            });
        }
    }
    let condition = rep.condition_number();
    if condition.is_nan() || condition >= MAX_CONDITION {
        return Err(EstimationError::SingularDesign {
            what: WHAT,
            condition,
            reason: "the record does not separate σ0 and σ1 (no presliding content?)",
        });
    }
    Ok((sigma0, sigma1, rep))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn speeds() -> Vec<f64> {
        let pos: Vec<f64> = (0..16).map(|k| 0.005 * 1.45f64.powi(k)).collect();
        pos.iter().copied().chain(pos.iter().map(|v| -v)).collect()
    }

    proptest! {
        #![proptest_config(ProptestConfig {
            rng_seed: proptest::test_runner::RngSeed::Fixed(2004),
            ..ProptestConfig::with_cases(24)
        })]

        #[test]
        fn stribeck_fit_recovers_exact_curves(
            fc in 0.05f64..0.5, ratio in 1.2f64..2.0, vs in 0.02f64..0.3, s2 in 0.0f64..0.1,
        ) {
            let v = speeds();
            let f: Vec<f64> = v.iter().map(|&v| stribeck(fc, fc * ratio, vs, s2, v)).collect();
            let fit = fit_stribeck(&v, &f).unwrap();
            prop_assert!((fit.coulomb / fc - 1.0).abs() < 1e-6, "{fit:?}");
            prop_assert!((fit.stiction / (fc * ratio) - 1.0).abs() < 1e-6, "{fit:?}");
            prop_assert!((fit.stribeck_velocity / vs - 1.0).abs() < 1e-6, "{fit:?}");
            prop_assert!((fit.viscous - s2).abs() < 1e-6, "{fit:?}");
            prop_assert!(fit.report.rms_residual < 1e-9);
            prop_assert!(fit.report.singular_values.windows(2).all(|w| w[0] >= w[1]));
        }

        #[test]
        fn presliding_stiffness_is_exact_for_the_model(
            sigma0 in 1.0f64..1e5, fs in 0.05f64..2.0, fraction in 0.1f64..0.9,
        ) {
            // x at which the force reaches `fraction · fs`, sampled monotonically.
            let x_end = -fs / sigma0 * (1.0 - fraction).ln();
            let x: Vec<f64> = (1..=50).map(|k| x_end * f64::from(k) / 50.0).collect();
            let f: Vec<f64> = x.iter().map(|&x| fs * (1.0 - (-sigma0 * x / fs).exp())).collect();
            let (s, _) = fit_presliding_stiffness(&x, &f, fs).unwrap();
            prop_assert!((s / sigma0 - 1.0).abs() < 1e-9);
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig {
            rng_seed: proptest::test_runner::RngSeed::Fixed(2004),
            ..ProptestConfig::with_cases(16)
        })]

        #[test]
        fn dynamic_fit_recovers_exact_records(
            sigma0 in 5.0f64..500.0, sigma1 in 0.005f64..0.5, amplitude in 0.005f64..0.05,
        ) {
            let ss = SteadyStateParams { coulomb: 0.1, stiction: 0.15, stribeck_velocity: 0.1, viscous: 0.04 };
            let h = 2.5e-4;
            let w = (sigma0 / 0.002).sqrt();
            let v: Vec<f64> = (0..2000)
                .map(|k| {
                    let t = f64::from(k) * h;
                    amplitude * (-3.0 * t).exp() * (w * t).sin()
                })
                .collect();
            let mut f = Vec::new();
            lugre_force_along(&ss, sigma0, sigma1, &v, h, &mut f);
            // Start 30 % off in stiffness.
            let (s0, s1, _) = fit_lugre_dynamics(&ss, &v, &f, h, 0.7 * sigma0).unwrap();
            prop_assert!((s0 / sigma0 - 1.0).abs() < 1e-5, "{s0} vs {sigma0}");
            prop_assert!((s1 / sigma1 - 1.0).abs() < 1e-4, "{s1} vs {sigma1}");
        }
    }

    #[test]
    fn dynamic_fit_recovers_sigma0_and_sigma1() {
        let ss = SteadyStateParams {
            coulomb: 0.1,
            stiction: 0.15,
            stribeck_velocity: 0.1,
            viscous: 0.04,
        };
        let h = 1e-3;
        // A decaying presliding oscillation as velocity record.
        let v: Vec<f64> = (0..800)
            .map(|k| {
                let t = f64::from(k) * h;
                0.05 * (-5.0 * t).exp() * (75.0 * t).sin()
            })
            .collect();
        let mut f = Vec::new();
        lugre_force_along(&ss, 20.0, 0.05, &v, h, &mut f);
        let (s0, s1, rep) = fit_lugre_dynamics(&ss, &v, &f, h, 15.0).unwrap();
        assert!((s0 / 20.0 - 1.0).abs() < 1e-6, "{s0} {rep:?}");
        assert!((s1 / 0.05 - 1.0).abs() < 1e-6, "{s1} {rep:?}");
        assert!(rep.condition_number().is_finite());
    }

    #[test]
    fn fits_refuse_what_the_data_cannot_determine() {
        // Two speed levels, repeated: the issue's case (fc = −0.21, fs = 1406 with Ok before).
        let v = [0.5, 0.5, 0.5, 1.0, 1.0, 1.0, -0.5, -1.0];
        let f: Vec<f64> = v.iter().map(|&v| stribeck(0.1, 0.15, 0.1, 0.04, v)).collect();
        let e = fit_stribeck(&v, &f).unwrap_err();
        assert!(matches!(e, EstimationError::NotIdentifiable { .. }), "{e}");
        assert!(e.to_string().contains("2 distinct speeds"), "{e}");
        // A curve that rises with falling speed has no positive Coulomb level... a negative
        // friction (the force along the motion) is refused as unphysical.
        let v = speeds();
        let f: Vec<f64> = v.iter().map(|&v| -stribeck(0.1, 0.15, 0.1, 0.04, v)).collect();
        assert!(matches!(fit_stribeck(&v, &f), Err(EstimationError::Unphysical { .. })));
        // fs < fc (a curve rising towards its Coulomb level) is refused too.
        let f: Vec<f64> = v.iter().map(|&v| stribeck(0.15, 0.1, 0.1, 0.04, v)).collect();
        assert!(matches!(
            fit_stribeck(&v, &f),
            Err(EstimationError::Unphysical { name: "stiction", .. })
        ));
    }

    #[test]
    fn dynamic_and_presliding_fits_refuse_what_the_record_cannot_determine() {
        let ss = SteadyStateParams {
            coulomb: 0.1,
            stiction: 0.15,
            stribeck_velocity: 0.1,
            viscous: 0.04,
        };
        let h = 1e-3;
        let f = vec![0.0; 50];
        // No motion: nothing loads the bristle.
        let e = fit_lugre_dynamics(&ss, &[0.0; 50], &f, h, 10.0).unwrap_err();
        assert!(matches!(e, EstimationError::NotIdentifiable { .. }), "{e}");
        // Steady sliding far above vs: σ0 and σ1 do not change the predicted force.
        let v = vec![5.0; 400];
        let mut forces = Vec::new();
        lugre_force_along(&ss, 1e4, 10.0, &v, h, &mut forces);
        let e = fit_lugre_dynamics(&ss, &v, &forces, h, 1e4).unwrap_err();
        assert!(
            matches!(
                e,
                EstimationError::SingularDesign { .. }
                    | EstimationError::FitFailed { .. }
                    | EstimationError::Unphysical { .. }
            ),
            "{e}"
        );
        // A steady state that is not a Stribeck curve.
        let moving: Vec<f64> = (0..50).map(|k| 1e-3 * f64::from(k)).collect();
        for bad in [
            SteadyStateParams { stribeck_velocity: 0.0, ..ss },
            SteadyStateParams { stiction: 0.05, ..ss },
            SteadyStateParams { viscous: f64::NAN, ..ss },
            SteadyStateParams { coulomb: -0.1, ..ss },
        ] {
            let e = fit_lugre_dynamics(&bad, &moving, &f, h, 10.0).unwrap_err();
            assert!(matches!(e, EstimationError::InvalidParameter { .. }), "{bad:?}: {e}");
        }
        // Presliding data without displacement.
        let e = fit_presliding_stiffness(&[0.0; 5], &[0.0; 5], 0.15).unwrap_err();
        assert!(matches!(e, EstimationError::SingularDesign { .. }), "{e}");
    }

    #[test]
    fn bad_data_is_rejected() {
        assert!(matches!(
            fit_stribeck(&[1.0, 2.0], &[1.0]),
            Err(EstimationError::LengthMismatch { .. })
        ));
        assert!(matches!(
            fit_stribeck(&[1.0, 2.0, 0.0, 3.0, 4.0], &[1.0; 5]),
            Err(EstimationError::InvalidParameter { .. })
        ));
        assert!(matches!(
            fit_presliding_stiffness(&[1e-3, 2e-3], &[0.1, 0.2], 0.15),
            Err(EstimationError::Unphysical { .. })
        ));
    }
}
