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
    if correction == 0.0 {
        // `z_ss = g sgn(v)/σ0` exactly: `v/rate` could land one ulp outside the bristle bound.
        return relax(state, g * sgn(velocity) / sigma0, rate * dt);
    }
    let drive = velocity + correction;
    let x = rate * dt;
    if x < 1e-12 {
        // Also covers `v = 0`, where the correction alone drives the state.
        return state + (drive - rate * state) * dt;
    }
    relax(state, drive / rate, x)
}

/// Exact update of the bristle equation `ż = v − σ0 |v| z / g` with `v` and `g` held
/// (SPEC §2): `z(dt) = z_ss + (z(0) − z_ss) exp(−σ0|v|dt/g)`, `z_ss = g sgn(v)/σ0`
/// (`z(dt) = z(0)` at `v = 0`).
#[inline]
pub fn advance_exact(velocity: f64, state: f64, dt: f64, sigma0: f64, g: f64) -> f64 {
    relax(state, g * sgn(velocity) / sigma0, sigma0 * velocity.abs() / g * dt)
}

/// `target + (state − target) e^{−x}` for `x ≥ 0`: the exact solution of a first-order
/// relaxation after `x` time constants, kept between `state` and `target` (rounding could
/// otherwise overshoot `target` by an ulp). A NaN input gives NaN.
#[inline]
pub fn relax(state: f64, target: f64, x: f64) -> f64 {
    // Comparisons, not `min`/`max`, so that NaN stays visible.
    clamp_between(state + (target - state) * one_minus_exp_neg(x), state, target)
}

/// [`relax`] and the mean of the relaxation over the interval: `(z(x), (1/x)∫₀ˣ z)` with
/// `z(s) = target + (state − target) e^{−s}`, i.e. `mean = target + (state − target)(1 −
/// e^{−x})/x` (`state` at `x = 0`). One `exp` serves both. The mean lies between `state`
/// and `target`.
#[inline]
pub fn relax_with_mean(state: f64, target: f64, x: f64) -> (f64, f64) {
    let decayed = one_minus_exp_neg(x);
    let next = clamp_between(state + (target - state) * decayed, state, target);
    let mean = if x > 0.0 {
        clamp_between(target + (state - target) * (decayed / x), state, target)
    } else {
        state
    };
    (next, mean)
}

/// `value` kept between `a` and `b` (either order); NaN stays NaN.
#[inline]
fn clamp_between(value: f64, a: f64, b: f64) -> f64 {
    let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
    if value < lo {
        lo
    } else if value > hi {
        hi
    } else {
        value
    }
}

/// `1 − e^{−x}` for `x ≥ 0`, accurate to a few ulps also for tiny `x`.
///
/// A Taylor polynomial below `1e-3` (truncation `x⁶/720 < 2e-21` relative), `exp` above, where
/// the cancellation costs at most three digits of the result's relative accuracy — that is
/// still an absolute error of `1e-16`; `exp` is cheaper than `f64::exp_m1` on glibc. Beyond
/// [`SATURATED_EXPONENT`] the result is `1.0` without calling `exp`: the same value `1 − e^{−x}`
/// rounds to, and the common case of a stiff bristle that reaches its steady state within
/// one step.
#[inline]
pub fn one_minus_exp_neg(x: f64) -> f64 {
    if x < 1e-3 {
        x * (1.0 - x / 2.0 * (1.0 - x / 3.0 * (1.0 - x / 4.0 * (1.0 - x / 5.0))))
    } else if x > SATURATED_EXPONENT {
        1.0
    } else {
        1.0 - (-x).exp()
    }
}

/// `x` beyond which `e^{−x} < 2⁻⁵⁴` (`54 ln 2 = 37.43`): there `1 − e^{−x}` rounds to `1.0`
/// and `c + d e^{−x}` rounds to `c` whenever `|d| ≤ |c|`, so the `exp` call can be skipped
/// without changing a bit of the result.
pub const SATURATED_EXPONENT: f64 = 37.5;
