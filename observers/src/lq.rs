//! The passive output `y` and the signal `u` of the observer gains for an LQ-controlled plant
//! such as the Furuta pendulum, with the derivation, and helpers to compute them.
//!
//! # Setting
//!
//! Linearised plant (SPEC §1.4) with the friction torque entering at the input:
//! `ẋ = A x + B τ`, `τ = u − F`. LQ design (SPEC §3.1): `S` solves the CARE
//! `AᵀS + SA − S B R⁻¹ Bᵀ S + Q = 0`, `L = R⁻¹ Bᵀ S`, state feedback `v = −L x`. The
//! compensated loop applies `u = v + F̂`, so the plant sees `τ = v + w` with the input
//! disturbance `w = F̂ − F = −F̃`.
//!
//! # The closed loop is passive from `w` to `y = 2 Bᵀ S x`
//!
//! With `V = xᵀ S x` (the Lyapunov function of the design, thesis §4.3):
//!
//! ```text
//! V̇ = xᵀ(AᵀS + SA)x + 2 (BᵀS x) τ
//!   = −xᵀQx + R v² − 2 R v τ          (CARE: xᵀ(AᵀS+SA)x = −xᵀQx + xᵀSBR⁻¹BᵀSx,
//!                                      and BᵀS x = R L x = −R v)
//!   = −xᵀQx − R v² − 2 R v w          (τ = v + w)
//! ```
//!
//! So `V̇ ≤ y w` with `y = −2 R v = 2 Bᵀ S x`: the LQ loop is (strictly) passive from `w` to
//! `y` — the hypothesis of Theorem 3.1 — and `V̇ = −[x; v]ᵀ diag(Q, R) [x; v]` for `w = 0`,
//! the hypothesis of Theorem 3.2 with `Q2 = R` and the theorem's `u` the state-feedback
//! output `v` (not the compensated `u = v + F̂`).
//!
//! # Why the gains work (Dahl; LuGre below)
//!
//! Dahl: `F̃ = σ0 e`, `e = z − ẑ`, `ė = −(σ0|φ̇|/fc) e − K`. With `W = V + (ρ/2) e²`:
//!
//! ```text
//! Ẇ = −xᵀQx − R v² + 2 R σ0 v e − ρ (σ0|φ̇|/fc) e² − ρ e K .
//! ```
//!
//! The cross term `2Rσ0 v e` has unknown sign; `K = (2 R σ0/ρ) v` cancels it, leaving
//! `Ẇ = −xᵀQx − R v² − ρ(σ0|φ̇|/fc) e² ≤ 0`. Written with `y` this is Theorem 3.1,
//! `K = −(σ0/ρ) y`; written with `v` it is Theorem 3.2, `K = k u`, `k = 2 Q2 σ0/ρ`. For an
//! LQ loop the two theorems give the same observer; [`Gain::PassiveOutput`] and
//! [`Gain::Control`] differ only in the signal the caller provides.
//!
//! LuGre: `F̃ = (σ0 − σ1 a) e − σ1 K` with `a = σ0|φ̇|/g(φ̇)` (the `σ1 dẑ/dt` term of `F̂`
//! contains `K`). Cancelling the cross term needs `K = (2R/ρ)(σ0 − σ1 a) v
//! = (2Rσ0/ρ)(1 − σ1|φ̇|/g) v`, and then
//! `Ẇ = −xᵀQx − R(1 + 2σ1 k (1 − σ1|φ̇|/g)) v² − ρ a e²`: the guarantee holds while
//! `1 + 2σ1k(1 − σ1|φ̇|/g) ≥ 0`, always for `|φ̇| ≤ g/σ1`. The thesis prints the factor as
//! `1 + σ1|q̇|/g_fr` in a mixed notation that is not dimensionless; the derivation above
//! gives `1 − σ1|v|/g`, which is what the observers implement. The thesis's LuGre Theorem
//! 3.2 gain `2Q2(σ0 + σ1σ0|q̇|/g)/(ρ − 4Q2σ1σ0)` (printed for a general `Q`, in the same
//! mixed notation) is not used: for the LQ loop, where the identity above is exact, the
//! derivation gives `K = (2Rσ0/ρ)(1 − σ1|v|/g) v`, the same observer as Theorem 3.1.
//!
//! Velocity mode (SPEC §1.4, §5): the state is the tracking error `(θ, θ̇, φ̇ − φ̇_ref)` and
//! the design is recomputed each sample; the identity `y = −2Rv` holds pointwise for the
//! current design, so `K = k v` with `v` the current state-feedback output still applies
//! (the time variation of `S` is outside the theorem).
//!
//! What the theorems do *not* give by themselves: `V → 0` needs the closed loop *with the
//! observer* to be zero-state detectable through `y`. For the LQ output `y ∝ v` it is (at
//! rest `K = 0` forces `v = 0`, hence `x = 0` for a controllable pair), but for a
//! velocity-only passive output (a PD loop with `y = ẋ`) every rest point with
//! `kp x = −σ0 e` is an equilibrium, and `W` stalls above zero (tested in
//! `tests/passive_loop.rs`).
//!
//! # Discrete designs
//!
//! For a DARE design (`L = (R + BdᵀSBd)⁻¹BdᵀSAd`) the same identity holds one sample ahead:
//! `BdᵀS(Ad − BdL)x = R L x = −R v`, so
//! `ΔV = −xᵀQx − R v² − 2Rvw + BdᵀSBd w²` and `y = 2 BdᵀS(Ad − BdL) x = −2 R v`
//! ([`passive_output_discrete`]). Again `K = k v`.
//!
//! # What `k` means physically, and how to pick it
//!
//! `K` is a bristle velocity (rad/s) and `v` a torque, so `k` is in rad/(s·N·m). While the
//! arm sticks (`φ̇ ≈ 0`) the observer reduces to `dẑ/dt = k v`, i.e.
//! `dF̂/dt = σ0 k v`: the estimate integrates the state-feedback output with the rate
//! `σ0 k` (1/s) — exactly what the integral part of the PI compensator `u = v + Ki ∫ v` does
//! with `Ki`. A first choice is therefore `k = Ki/σ0` with `Ki` from a working PI
//! (SPEC §5.1: `Ki = 30` 1/s with `σ0 = 2` gives `k = 15`), and `ρ = 2Rσ0/k`
//! ([`rho_for_control_gain`]). The sampled loop adds a limit: the correction moves `F̂` by
//! `σ0 k h v` per sample, so `σ0 k h` well below 1 keeps the injection from overshooting
//! (`h = 1 ms`: `σ0 k ≲ 100` 1/s). The thesis's `k = 1.5e4` (simulation) and `k = 0.2`
//! (lab) are in its Simulink units of `u`, which the thesis does not state; read literally
//! in N·m, `σ0 k = 3e4` 1/s would be 30 per 1 ms sample. The scenario crate chooses `k` by a
//! documented sweep.
//!
//! [`Gain::PassiveOutput`]: crate::Gain::PassiveOutput
//! [`Gain::Control`]: crate::Gain::Control

use nalgebra::{SMatrix, SVector};

use crate::error::{Result, positive};

/// The passive output `y = 2 Bᵀ S x` of a continuous LQ loop with Lyapunov function
/// `V = xᵀ S x` (equal to `−2 R v` when `S` solves the CARE and `v = −R⁻¹BᵀS x`).
#[inline]
pub fn passive_output<const N: usize>(
    s: &SMatrix<f64, N, N>,
    b: &SVector<f64, N>,
    x: &SVector<f64, N>,
) -> f64 {
    2.0 * b.dot(&(s * x))
}

/// The passive output `y = 2 BdᵀS (Ad − Bd L) x` of a discrete (DARE) LQ loop
/// (equal to `−2 R v` for the DARE solution `S` and its gain `L`).
#[inline]
pub fn passive_output_discrete<const N: usize>(
    s: &SMatrix<f64, N, N>,
    ad: &SMatrix<f64, N, N>,
    bd: &SVector<f64, N>,
    l: &SVector<f64, N>,
    x: &SVector<f64, N>,
) -> f64 {
    let next = ad * x - bd * l.dot(x);
    2.0 * bd.dot(&(s * next))
}

/// The passive output from the state-feedback output, `y = −2 R v` (valid for the Riccati
/// solution of either design).
#[inline]
pub fn passive_output_from_control(r: f64, control: f64) -> f64 {
    -2.0 * r * control
}

/// The Theorem 3.2 gain `k = 2 R σ0 / ρ` (rad/(s·N·m)) equivalent to a storage weight `ρ`.
///
/// # Errors
/// [`crate::ObserverError::InvalidParameter`] unless `r`, `sigma0`, `rho` are finite and > 0.
pub fn control_gain(r: f64, sigma0: f64, rho: f64) -> Result<f64> {
    positive("lq::control_gain", "r", r)?;
    positive("lq::control_gain", "sigma0", sigma0)?;
    positive("lq::control_gain", "rho", rho)?;
    Ok(2.0 * r * sigma0 / rho)
}

/// The storage weight `ρ = 2 R σ0 / k` for which Theorem 3.1 gives the same observer as
/// Theorem 3.2 with gain `k`.
///
/// # Errors
/// [`crate::ObserverError::InvalidParameter`] unless `r`, `sigma0`, `k` are finite and > 0.
pub fn rho_for_control_gain(r: f64, sigma0: f64, k: f64) -> Result<f64> {
    positive("lq::rho_for_control_gain", "r", r)?;
    positive("lq::rho_for_control_gain", "sigma0", sigma0)?;
    positive("lq::rho_for_control_gain", "k", k)?;
    Ok(2.0 * r * sigma0 / k)
}

/// The gain `k = Ki/σ0` whose sticking-phase integral rate `σ0 k` equals the integral gain
/// `Ki` (1/s) of a PI compensator.
///
/// # Errors
/// [`crate::ObserverError::InvalidParameter`] unless both are finite and > 0.
pub fn control_gain_from_integral_rate(integral_rate: f64, sigma0: f64) -> Result<f64> {
    positive("lq::control_gain_from_integral_rate", "integral_rate", integral_rate)?;
    positive("lq::control_gain_from_integral_rate", "sigma0", sigma0)?;
    Ok(integral_rate / sigma0)
}
