//! The exact bristle update shared by Dahl, LuGre and the observers built on them.

/// `sgn` with `sgn(0) = 0` (SPEC §2).
#[inline]
pub fn sgn(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// Exact solution over `dt` of `ż = v − σ0 |v| z / g + k` with `v`, `g` and the correction `k`
/// held: `z(dt) = z_ss + (z(0) − z_ss) e^{−a dt}` with `a = σ0|v|/g`, `z_ss = (v + k)/a`;
/// `z(dt) = z(0) + (v + k) dt` when `a = 0`.
///
/// Stable for any `dt ≥ 0` and any stiffness: the result always lies between `z(0)` and `z_ss`.
/// `1 − e^{−a dt}` is evaluated without cancellation when `a dt` is tiny.
#[inline]
pub fn advance_exact_with_correction(
    velocity: f64,
    state: f64,
    dt: f64,
    sigma0: f64,
    g: f64,
    correction: f64,
) -> f64 {
    let rate = sigma0 * velocity.abs() / g;
    let drive = velocity + correction;
    let x = rate * dt;
    if x < 1e-12 {
        return state + (drive - rate * state) * dt;
    }
    // Without a correction `z_ss = g sgn(v)/σ0` exactly; forming it as `v/rate` could land one
    // ulp outside the bristle bound.
    let z_ss = if correction == 0.0 { g * sgn(velocity) / sigma0 } else { drive / rate };
    // z_ss + (z0 − z_ss) e^{−x}  ==  z0 + (z_ss − z0)(1 − e^{−x})
    let next = state + (z_ss - state) * one_minus_exp_neg(x);
    // Rounding may overshoot `z_ss` by an ulp; keep the result in the exact solution's range.
    // Comparisons (not `min`/`max`) so that a NaN input stays visible.
    let (lo, hi) = if state <= z_ss { (state, z_ss) } else { (z_ss, state) };
    if next < lo {
        lo
    } else if next > hi {
        hi
    } else {
        next
    }
}

/// Exact update of the bristle equation `ż = v − σ0 |v| z / g` with `v` and `g` held
/// (SPEC §2): `z(dt) = z_ss + (z(0) − z_ss) exp(−σ0|v|dt/g)`, `z_ss = g sgn(v)/σ0`.
#[inline]
pub fn advance_exact(velocity: f64, state: f64, dt: f64, sigma0: f64, g: f64) -> f64 {
    advance_exact_with_correction(velocity, state, dt, sigma0, g, 0.0)
}

/// `1 − e^{−x}` for `x ≥ 0`, accurate to a few ulps also for tiny `x`.
///
/// A Taylor polynomial below `1e-3` (truncation `x⁶/720 < 2e-21` relative), `exp` above, where
/// the cancellation costs at most three digits of the result's relative accuracy — that is
/// still an absolute error of `1e-16`; `exp` is cheaper than `f64::exp_m1` on glibc.
#[inline]
pub fn one_minus_exp_neg(x: f64) -> f64 {
    if x < 1e-3 {
        x * (1.0 - x / 2.0 * (1.0 - x / 3.0 * (1.0 - x / 4.0 * (1.0 - x / 5.0))))
    } else {
        1.0 - (-x).exp()
    }
}
