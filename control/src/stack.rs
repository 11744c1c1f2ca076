//! Riccati equations of single-input problems on stack matrices (nalgebra `SMatrix`): the
//! structure-preserving doubling (Chu, Fan & Lin 2005; the CARE after a Cayley transform of
//! the Hamiltonian), its residual check and Lyapunov stability certificate, and the
//! closed-loop Gramian of the condition estimate. The fast path of [`crate::lq`]'s static
//! designs and of [`crate::riccati`]'s small problems; it uses neither of them.

use faer::Mat;
use nalgebra::{Complex, RowSVector, SMatrix, SVector};

use crate::error::{ControlError, Equation};
use crate::riccati::options::RiccatiOptions;

/// Which algorithm produced a static-size design.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Solver {
    /// Structure-preserving doubling on stack matrices (the fast path).
    Doubling,
    /// The faer reference solver (after the fast path's check failed).
    Reference,
    /// Newton–Kleinman (continuous) / Hewer (discrete) steps from a previous solution
    /// ([`lqr_warm_static`](crate::lq::lqr_warm_static), [`dlqr_warm_static`](crate::lq::dlqr_warm_static)); `iterations` counts the steps.
    WarmStart,
}

/// A single-input LQ design for static sizes.
#[derive(Debug, Clone)]
pub struct LqDesignN<const N: usize> {
    /// Stabilising Riccati solution `S`.
    pub s: SMatrix<f64, N, N>,
    /// Gain `L`, `u = −Lx`.
    pub gain: RowSVector<f64, N>,
    /// Closed-loop matrix `A − bL` (its eigenvalues: [`LqDesignN::closed_loop_poles`]).
    pub closed_loop: SMatrix<f64, N, N>,
    /// Doubling (or sign-function) iterations.
    pub iterations: usize,
    /// Relative residual of `S`.
    pub residual: f64,
    /// Which algorithm produced the design.
    pub solver: Solver,
}

impl<const N: usize> LqDesignN<N> {
    /// Eigenvalues of `A − bL` (computed on request: the per-sample designs of the
    /// controllers do not need them, their stability is certified without them).
    ///
    /// # Errors
    /// [`ControlError::EigenvalueFailure`] if the eigenvalue iteration fails.
    pub fn closed_loop_poles(&self) -> Result<Vec<Complex<f64>>, ControlError> {
        let acl = &self.closed_loop;
        Mat::from_fn(N, N, |i, j| acl[(i, j)])
            .eigenvalues()
            .map_err(|_| ControlError::EigenvalueFailure { name: "A − bL" })
    }
}

/// The fast path alone: the quick validation, the doubling and its check; `None` if any
/// of them fails (the caller then asks the reference solver). `options` must be valid.
/// Shared with [`riccati`]'s dispatch of small single-input problems.
pub(crate) fn fast_design<const N: usize>(
    equation: Equation,
    a: &SMatrix<f64, N, N>,
    b: &SVector<f64, N>,
    q: &SMatrix<f64, N, N>,
    r: f64,
    options: &RiccatiOptions,
) -> Option<LqDesignN<N>> {
    if N == 0 || !quick_valid(a, b, q, r) {
        return None;
    }
    // G = bbᵀ/r = ũũᵀ: the doubling keeps G as a low-rank factor while it can.
    let u = b / r.sqrt();
    let start = match equation {
        Equation::Continuous => cayley_start(a, &u, q),
        Equation::Discrete => Some((*a, u, *q)),
    };
    start.and_then(|(e, u0, h0)| doubled_design(equation, a, b, q, r, e, u0, h0, options))
}

/// `H = Ω⁻¹(I)` for the closed loop `A_cl` of a static design: `A_clᵀH + HA_cl + I = 0`
/// (continuous, `A_cl` Hurwitz) or `A_clᵀHA_cl − H + I = 0` (discrete, `A_cl` Schur), the
/// stack counterpart of the reference solvers' Lyapunov / Stein solves for the condition
/// estimate. Both by the squared Smith iteration (Smith 1968)
/// `X ← X + CₖᵀXCₖ`, `Cₖ₊₁ = Cₖ²`, `X = Σₖ (Cᵀ)ᵏ W Cᵏ`: discrete with `C = A_cl`,
/// `W = I`; continuous after the Cayley transform `C = (γI + A_cl)(γI − A_cl)⁻¹`,
/// `W = 2γ (γI − A_cl)⁻ᵀ(γI − A_cl)⁻¹` (as `(γ + A)ᵀX(γ + A) − (γ − A)ᵀX(γ − A)
/// = 2γ(AᵀX + XA)`), `γ = ‖A_cl‖_F/√n`. `None` if the iteration fails (`C` not Schur
/// stable, not finite, not converged within `max_iterations`).
pub(crate) fn closed_loop_gramian<const N: usize>(
    equation: Equation,
    acl: &SMatrix<f64, N, N>,
    max_iterations: usize,
) -> Option<SMatrix<f64, N, N>> {
    let identity = SMatrix::<f64, N, N>::identity();
    let (mut ck, mut x) = match equation {
        Equation::Continuous => {
            let gamma = acl.norm() / (N as f64).sqrt();
            let gamma = if gamma > 0.0 && gamma.is_finite() { gamma } else { 1.0 };
            let m_inv = static_inverse(identity * gamma - acl)?;
            ((identity * gamma + acl) * m_inv, m_inv.tr_mul(&m_inv) * (2.0 * gamma))
        }
        Equation::Discrete => (*acl, identity),
    };
    for _ in 0..max_iterations {
        x += ck.tr_mul(&(x * ck));
        symmetrize_in_place(&mut x);
        ck = ck * ck;
        let c_norm = ck.norm();
        if !(c_norm.is_finite() && c_norm <= 1e150 && all_finite(&x)) {
            return None;
        }
        // The next term is at most ‖C_k‖²‖X‖: stop once it is below rounding.
        if c_norm * c_norm <= f64::EPSILON {
            return Some(x);
        }
    }
    None
}

/// The cheap part of the validation: finite data, exactly symmetric `Q`, `r > 0` and `Q`
/// positive definite by Cholesky. Anything else goes to the reference solver, which
/// validates fully and reports the precise error.
pub(crate) fn quick_valid<const N: usize>(
    a: &SMatrix<f64, N, N>,
    b: &SVector<f64, N>,
    q: &SMatrix<f64, N, N>,
    r: f64,
) -> bool {
    r.is_finite()
        && r > 0.0
        && all_finite(a)
        && all_finite(b)
        && all_finite(q)
        && *q == q.transpose()
        && q.cholesky().is_some()
}

pub(crate) fn symmetric_part<const N: usize>(m: &SMatrix<f64, N, N>) -> SMatrix<f64, N, N> {
    (m + m.transpose()) * 0.5
}

/// The Cayley shift on the scale of the Hamiltonian's eigenvalues: their root mean
/// square modulus `√((‖A‖² + ‖G‖‖Q‖)/n)` (`|λ|² = a² + gq` in the scalar case), with
/// `‖G‖ = ‖u‖²`; 1 if that is zero. (The geometric mean `|det H|^(1/2n)` converges in
/// fewer steps on average, but it costs two Cholesky factorisations, and it can fall
/// next to an eigenvalue of `A`, where `A − γI` is nearly singular and the result loses
/// digits: on the n = 10 scalable CARE a residual of 9e-13 instead of 2e-14 for one step
/// fewer. Guarding against that took as long as the step saved.)
pub(crate) fn cayley_gamma<const N: usize>(
    a: &SMatrix<f64, N, N>,
    u: &SVector<f64, N>,
    q: &SMatrix<f64, N, N>,
) -> f64 {
    let gamma = (a.norm_squared() + u.norm_squared() * q.norm()).sqrt() / (N as f64).sqrt();
    if gamma > 0.0 && gamma.is_finite() { gamma } else { 1.0 }
}

/// Cayley transform of the Hamiltonian `H = [[A, −G], [−Q, −Aᵀ]]`, `G = uuᵀ`, into the
/// first standard symplectic form: with `A_γ = A − γI` and `W_γ = A_γ + G A_γ⁻ᵀ Q`,
/// `E₀ = I + 2γ W_γ⁻¹`, `G₀ = 2γ W_γ⁻¹ G A_γ⁻ᵀ`, `H₀ = 2γ W_γ⁻ᵀ Q A_γ⁻¹`.
/// The pencil's eigenvalues are `(λ + γ)/(λ − γ)`, so the Hamiltonian's stable
/// eigenvalues land inside the unit circle and doubling converges to the CARE solution;
/// `γ` from [`cayley_gamma`].
///
/// `W_γ = A_γ + u(vᵀQ)` with `v = A_γ⁻¹u` is a rank-one update of `A_γ`, so one inverse
/// suffices (Sherman–Morrison, with the denominator `δ = 1 + vᵀQv ≥ 1`):
/// `W_γ⁻¹ = A_γ⁻¹ − v wᵀ/δ`, `w = A_γ⁻ᵀQv`; then `G₀ = u₀u₀ᵀ` with `u₀ = v √(2γ/δ)`
/// (as `W_γ⁻¹u = v/δ`) and `H₀ = 2γ (A_γ⁻ᵀQA_γ⁻¹ − wwᵀ/δ)`. Returns `(E₀, u₀, H₀)`.
#[allow(clippy::type_complexity)]
pub(crate) fn cayley_start<const N: usize>(
    a: &SMatrix<f64, N, N>,
    u: &SVector<f64, N>,
    q: &SMatrix<f64, N, N>,
) -> Option<(SMatrix<f64, N, N>, SVector<f64, N>, SMatrix<f64, N, N>)> {
    let gamma = cayley_gamma(a, u, q);
    let identity = SMatrix::<f64, N, N>::identity();
    let a_gamma_inv = static_inverse(a - identity * gamma)?;
    let v = a_gamma_inv * u;
    let qv = q * v;
    let delta = 1.0 + v.dot(&qv);
    if !(delta.is_finite() && delta > 0.0) {
        return None;
    }
    let w = a_gamma_inv.tr_mul(&qv);
    let two_gamma = 2.0 * gamma;
    let e0 = identity + (a_gamma_inv - v * (w.transpose() / delta)) * two_gamma;
    let mut h0 = (a_gamma_inv.tr_mul(&(q * a_gamma_inv)) - w * (w.transpose() / delta)) * two_gamma;
    symmetrize_in_place(&mut h0);
    let u0 = v * (two_gamma / delta).sqrt();
    (all_finite(&e0) && all_finite(&h0) && all_finite(&u0)).then_some((e0, u0, h0))
}

/// `(M + Mᵀ)/2` in place.
pub(crate) fn symmetrize_in_place<const N: usize>(m: &mut SMatrix<f64, N, N>) {
    for j in 0..N {
        for i in 0..j {
            let v = 0.5 * (m[(i, j)] + m[(j, i)]);
            m[(i, j)] = v;
            m[(j, i)] = v;
        }
    }
}

/// `Σ|xᵢ|` with four independent partial sums: a single running sum is a chain of
/// dependent additions, several times slower than the arithmetic it checks. Not finite
/// if any entry is not finite (or the sum overflows).
pub(crate) fn abs_sum(xs: &[f64]) -> f64 {
    let mut partial = [0.0_f64; 4];
    let mut chunks = xs.chunks_exact(4);
    for chunk in &mut chunks {
        for (p, x) in partial.iter_mut().zip(chunk) {
            *p += x.abs();
        }
    }
    let rest: f64 = chunks.remainder().iter().map(|x| x.abs()).sum();
    (partial[0] + partial[1]) + (partial[2] + partial[3]) + rest
}

/// Whether every entry is finite, by [`abs_sum`] (an overflowing sum also counts as not
/// finite, which only sends such data to the reference solver).
pub(crate) fn all_finite<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> bool {
    abs_sum(m.as_slice()).is_finite()
}

/// Relative change `‖ΔH‖₁ / ‖H_{k+1}‖₁` (entrywise; 0 when `ΔH = 0`).
pub(crate) fn relative_step<const N: usize>(
    delta: &SMatrix<f64, N, N>,
    next: &SMatrix<f64, N, N>,
) -> f64 {
    let diff = abs_sum(delta.as_slice());
    if diff == 0.0 { 0.0 } else { diff / abs_sum(next.as_slice()) }
}

/// The structure-preserving doubling iteration on stack matrices (Chu, Fan & Lin 2005):
/// `E ← E W⁻¹ E`, `G ← G + E W⁻¹ G Eᵀ`, `H ← H + Eᵀ H W⁻¹ E`, `W = I + GH`; `H_k → S`.
pub(crate) struct Doubling<const N: usize> {
    e: SMatrix<f64, N, N>,
    g: SMatrix<f64, N, N>,
    h: SMatrix<f64, N, N>,
}

impl<const N: usize> Doubling<N> {
    /// One doubling step; the relative change of `H` ([`relative_step`]), `None` if `W` is
    /// singular or the step is not finite. `W⁻¹` is formed explicitly (one Gauss–Jordan
    /// sweep), so that everything else is a matrix product.
    fn step(&mut self) -> Option<f64> {
        let (e, g, h) = (&self.e, &self.g, &self.h);
        let w_inv = static_inverse(SMatrix::<f64, N, N>::identity() + g * h)?;
        let v1 = w_inv * e;
        let v2 = w_inv * g;
        let e_next = e * v1;
        let mut g_next = g + e * v2 * e.transpose();
        let mut dh = e.tr_mul(&(h * v1));
        symmetrize_in_place(&mut g_next);
        symmetrize_in_place(&mut dh);
        let h_next = h + dh;
        let change = relative_step(&dh, &h_next);
        if !(change.is_finite() && all_finite(&e_next) && all_finite(&g_next)) {
            return None;
        }
        self.e = e_next;
        self.g = g_next;
        self.h = h_next;
        Some(change)
    }

    /// The next `H` alone, for a step predicted to be the last (`E` and `G` are only
    /// needed by the steps after it): four products and the inverse instead of eight.
    /// Returns `(H_{k+1}, change)` and leaves the state as it is.
    fn last_h(&self) -> Option<(SMatrix<f64, N, N>, f64)> {
        let (e, g, h) = (&self.e, &self.g, &self.h);
        let w_inv = static_inverse(SMatrix::<f64, N, N>::identity() + g * h)?;
        let mut dh = e.tr_mul(&(h * (w_inv * e)));
        symmetrize_in_place(&mut dh);
        let h_next = h + dh;
        let change = relative_step(&dh, &h_next);
        change.is_finite().then_some((h_next, change))
    }
}

/// One doubling step with `G = UUᵀ` given by its factor `U` (n × p): by Woodbury,
/// `W⁻¹ = I − U K⁻¹ UᵀH` with `K = I + UᵀHU` (p × p, positive definite for `H ⪰ 0`), so
/// with `F = HE`: `E ← E² − (EU) K⁻¹ (UᵀF)`, `H ← H + EᵀF − (UᵀF)ᵀ K⁻¹ (UᵀF)` and, as
/// `W⁻¹U = UK⁻¹`, `G ← UUᵀ + (EU) K⁻¹ (EU)ᵀ = [U, Y][U, Y]ᵀ` with `Y = EU L⁻ᵀ`,
/// `K = LLᵀ`. Three n × n products instead of eight and an inverse: the single-input
/// problems start with rank one, which doubles per step. Returns `(E, H, Y, change)`;
/// `None` if `K` is not positive definite or the step is not finite.
#[allow(clippy::type_complexity)]
pub(crate) fn low_rank_doubling<const N: usize, const P: usize>(
    e: &SMatrix<f64, N, N>,
    h: &SMatrix<f64, N, N>,
    u: &SMatrix<f64, N, P>,
) -> Option<(SMatrix<f64, N, N>, SMatrix<f64, N, N>, SMatrix<f64, N, P>, f64)> {
    let f = h * e;
    let hu = h * u;
    let k = symmetric_part(&(SMatrix::<f64, P, P>::identity() + u.tr_mul(&hu)));
    let chol = k.cholesky()?;
    let utf = u.tr_mul(&f);
    let z = chol.solve(&utf);
    let eu = e * u;
    let e_next = e * e - eu * z;
    let mut dh = e.tr_mul(&f) - utf.tr_mul(&z);
    symmetrize_in_place(&mut dh);
    let h_next = h + dh;
    let y = chol.l_dirty().solve_lower_triangular(&eu.transpose())?.transpose();
    let change = relative_step(&dh, &h_next);
    (change.is_finite() && all_finite(&e_next) && all_finite(&y))
        .then_some((e_next, h_next, y, change))
}

/// The stopping rule and the checks of the doubling, shared by its low-rank and full
/// steps.
///
/// The iteration converges quadratically, `e_k ≈ C ρ^(2^k)`, so the error of the newest
/// iterate is predicted from the last two changes as `c_k³ / c_{k−1}²`. Once that
/// prediction is below `options.convergence_tolerance` (and `c_k ≤ 1e-6`, inside the
/// quadratic regime) the iterate is checked at once instead of after one more step that
/// would only confirm it; should the check fail, the iteration simply goes on to the
/// usual stopping rule (change below the tolerance, or small and no longer decreasing)
/// and the final iterate is checked.
pub(crate) struct Progress<'a, const N: usize> {
    equation: Equation,
    a: &'a SMatrix<f64, N, N>,
    b: &'a SVector<f64, N>,
    q: &'a SMatrix<f64, N, N>,
    r: f64,
    options: &'a RiccatiOptions,
    iteration: usize,
    previous: f64,
    /// The change before `previous`.
    earlier: f64,
    checked_early: bool,
    /// The checked design, once the iteration has stopped with one.
    design: Option<LqDesignN<N>>,
}

impl<const N: usize> Progress<'_, N> {
    /// Book-keeping after a step that changed `H` by `change`; `true` when the iteration
    /// stops (with [`Progress::design`] set if the check passed).
    fn stop_after(&mut self, change: f64, h: &SMatrix<f64, N, N>) -> bool {
        self.iteration += 1;
        let tolerance = self.options.convergence_tolerance;
        let converged = change <= tolerance || (change < 1e-8 && change >= self.previous);
        let predicted = if change <= 1e-6 && self.previous.is_finite() && self.previous > 0.0 {
            let ratio = change / self.previous;
            change * ratio * ratio
        } else {
            f64::INFINITY
        };
        self.earlier = self.previous;
        self.previous = change;
        if converged || (!self.checked_early && predicted <= tolerance) {
            let (equation, a, b, q, r) = (self.equation, self.a, self.b, self.q, self.r);
            self.design = finish_static(equation, a, b, q, r, h, self.iteration, self.options);
            if self.design.is_some() || converged {
                return true;
            }
            self.checked_early = true;
        }
        self.iteration >= self.options.max_iterations
    }

    /// Whether the next step is predicted to be the last one: with the newest iterate's
    /// error `e_k ≈ c_k³/c_{k−1}²`, the next one's is `e_{k+1} ≈ e_k³/c_k²`; it must be
    /// below the convergence tolerance, inside the quadratic regime (`c_k ≤ 10⁻³` and at
    /// least ten times below `c_{k−1}`).
    fn next_is_last(&self) -> bool {
        let (c, c_before) = (self.previous, self.earlier);
        if !(c > 0.0 && c <= 1e-3 && c_before.is_finite() && c <= 0.1 * c_before) {
            return false;
        }
        let ratio = c / c_before;
        let error = c * ratio * ratio;
        let ratio = error / c;
        error * ratio * ratio <= self.options.convergence_tolerance
    }

    /// Checks the `H` of a predicted last step ([`Doubling::last_h`]) if its change
    /// confirms the prediction (the early-check rule of [`Progress::stop_after`]); the
    /// design if it passes. Otherwise the caller takes the full step, and the same `H`
    /// is only checked again by the usual stopping rule.
    fn check_last(&mut self, change: f64, h: &SMatrix<f64, N, N>) -> Option<LqDesignN<N>> {
        let ratio = change / self.previous;
        let tolerance = self.options.convergence_tolerance;
        if !(change <= tolerance || (change <= 1e-6 && change * ratio * ratio <= tolerance)) {
            return None;
        }
        let (equation, a, b, q, r) = (self.equation, self.a, self.b, self.q, self.r);
        let design = finish_static(equation, a, b, q, r, h, self.iteration + 1, self.options);
        self.checked_early = true;
        design
    }

    /// A low-rank step from `U` (p columns) to `[U, Y]` (`P2 = 2p` columns); `None` when the
    /// iteration stops (breakdown, or see [`Progress::stop_after`]).
    fn low_rank<const P: usize, const P2: usize>(
        &mut self,
        e: &mut SMatrix<f64, N, N>,
        h: &mut SMatrix<f64, N, N>,
        u: &SMatrix<f64, N, P>,
    ) -> Option<SMatrix<f64, N, P2>> {
        const { assert!(P2 == 2 * P, "P2 must be 2P") };
        let (e_next, h_next, y, change) = low_rank_doubling(e, h, u)?;
        *e = e_next;
        *h = h_next;
        if self.stop_after(change, h) {
            return None;
        }
        Some(SMatrix::from_fn(|i, j| if j < P { u[(i, j)] } else { y[(i, j - P)] }))
    }
}

/// Runs the doubling from `(E₀, G₀ = u₀u₀ᵀ, H₀)` and checks the result with
/// [`finish_static`]: low-rank steps ([`low_rank_doubling`], `G` of rank 1, 2, 4 while the
/// doubled rank fits into n), then full ones ([`Doubling`]); the stopping rule of
/// [`Progress`]. A full step that is predicted to be the last
/// ([`Progress::next_is_last`]) computes only its `H` ([`Doubling::last_h`]), which is
/// checked at once; should the prediction or the check fail, the full step is taken
/// after all. `None` when the iteration breaks down, does not converge within
/// `options.max_iterations` or the final check fails.
#[allow(clippy::too_many_arguments)]
pub(crate) fn doubled_design<const N: usize>(
    equation: Equation,
    a: &SMatrix<f64, N, N>,
    b: &SVector<f64, N>,
    q: &SMatrix<f64, N, N>,
    r: f64,
    mut e: SMatrix<f64, N, N>,
    u0: SVector<f64, N>,
    mut h: SMatrix<f64, N, N>,
    options: &RiccatiOptions,
) -> Option<LqDesignN<N>> {
    let mut progress = Progress {
        equation,
        a,
        b,
        q,
        r,
        options,
        iteration: 0,
        previous: f64::INFINITY,
        earlier: f64::INFINITY,
        checked_early: false,
        design: None,
    };
    let low_rank_phase = |p: &mut Progress<'_, N>,
                          e: &mut SMatrix<f64, N, N>,
                          h: &mut SMatrix<f64, N, N>|
     -> Option<SMatrix<f64, N, N>> {
        if N < 2 {
            return Some(u0 * u0.transpose());
        }
        let u2 = p.low_rank::<1, 2>(e, h, &u0)?;
        if N < 4 {
            return Some(u2 * u2.transpose());
        }
        let u4 = p.low_rank::<2, 4>(e, h, &u2)?;
        if N < 8 {
            return Some(u4 * u4.transpose());
        }
        let u8 = p.low_rank::<4, 8>(e, h, &u4)?;
        Some(u8 * u8.transpose())
    };
    let Some(g) = low_rank_phase(&mut progress, &mut e, &mut h) else {
        return progress.design;
    };
    let mut doubling = Doubling { e, g, h };
    let mut tried_last = false;
    while progress.iteration < options.max_iterations {
        if !tried_last && progress.next_is_last() {
            tried_last = true;
            let last = doubling.last_h();
            if let Some(design) = last.and_then(|(h, change)| progress.check_last(change, &h)) {
                return Some(design);
            }
        }
        let change = doubling.step()?;
        if progress.stop_after(change, &doubling.h) {
            return progress.design;
        }
    }
    None
}

/// Inverse by Gauss–Jordan elimination with partial pivoting, in place on the
/// column-major storage (every inner loop an axpy on a whole column); `None` when a pivot
/// is zero or not finite.
pub(crate) fn static_inverse<const N: usize>(
    mut m: SMatrix<f64, N, N>,
) -> Option<SMatrix<f64, N, N>> {
    let mut swaps = [0_usize; N];
    let mut multipliers = [0.0_f64; N];
    let data = m.as_mut_slice();
    for k in 0..N {
        let mut pivot_row = k;
        let mut pivot = data[k * N + k].abs();
        for (i, v) in data[k * N..(k + 1) * N].iter().enumerate().skip(k + 1) {
            if v.abs() > pivot {
                pivot = v.abs();
                pivot_row = i;
            }
        }
        if !pivot.is_finite() || pivot <= 0.0 {
            return None;
        }
        swaps[k] = pivot_row;
        if pivot_row != k {
            for column in data.chunks_exact_mut(N) {
                column.swap(k, pivot_row);
            }
        }
        let inv = 1.0 / data[k * N + k];
        multipliers.copy_from_slice(&data[k * N..(k + 1) * N]);
        multipliers[k] = 0.0;
        for column in data.chunks_exact_mut(N) {
            let factor = column[k] * inv;
            for (y, mu) in column.iter_mut().zip(&multipliers) {
                *y -= factor * mu;
            }
            column[k] = factor;
        }
        // Column k itself: the loop above is the generic update; its proper entries are
        // −(column k)/pivot off the pivot and 1/pivot on it.
        let column_k = &mut data[k * N..(k + 1) * N];
        for (y, mu) in column_k.iter_mut().zip(&multipliers) {
            *y = -mu * inv;
        }
        column_k[k] = inv;
    }
    for k in (0..N).rev() {
        if swaps[k] != k {
            m.swap_columns(k, swaps[k]);
        }
    }
    all_finite(&m).then_some(m)
}

/// Residual, gain and closed-loop check of a static candidate; `None` if any check fails.
#[allow(clippy::too_many_arguments)]
pub(crate) fn finish_static<const N: usize>(
    equation: Equation,
    a: &SMatrix<f64, N, N>,
    b: &SVector<f64, N>,
    q: &SMatrix<f64, N, N>,
    r: f64,
    s: &SMatrix<f64, N, N>,
    iterations: usize,
    options: &RiccatiOptions,
) -> Option<LqDesignN<N>> {
    let (residual, gain, res) = match equation {
        Equation::Continuous => {
            let ats = a.tr_mul(s);
            let sb = s * b;
            let sgs = sb * sb.transpose() / r;
            let res = ats + ats.transpose() - sgs + q;
            let scale = q.norm() + 2.0 * ats.norm() + sgs.norm();
            let norm = res.norm();
            let rel = if norm == 0.0 { 0.0 } else { norm / scale };
            (rel, sb.transpose() / r, res)
        }
        Equation::Discrete => {
            let sa = s * a;
            let bt_sa = b.transpose() * sa;
            let m = r + (b.transpose() * s * b)[(0, 0)];
            if m <= 0.0 || m.is_nan() {
                return None;
            }
            let gain = bt_sa / m;
            let correction = bt_sa.transpose() * gain;
            let atsa = a.tr_mul(&sa);
            let res = atsa - s - correction + q;
            let scale = q.norm() + s.norm() + atsa.norm() + correction.norm();
            let norm = res.norm();
            let rel = if norm == 0.0 { 0.0 } else { norm / scale };
            (rel, gain, res)
        }
    };
    if residual > options.residual_tolerance || residual.is_nan() {
        return None;
    }
    let acl = a - b * gain;
    // Lyapunov certificate instead of an eigenvalue solve. With Res the residual matrix,
    // continuous: A_clᵀS + SA_cl = −(Q − Res + LᵀrL); discrete:
    // A_clᵀSA_cl − S = −(Q − Res + LᵀrL). So S ≻ 0 and Q − Res ≻ 0 prove that A_cl is
    // Hurwitz (Schur). The margin is then at least λ_min(Q − Res)/(2λ_max(S))
    // (continuous); a failed certificate sends the problem to the reference solver, which
    // checks the eigenvalues.
    symmetric_part(s).cholesky()?;
    symmetric_part(&(q - res)).cholesky()?;
    Some(LqDesignN {
        s: *s,
        gain,
        closed_loop: acl,
        iterations,
        residual,
        solver: Solver::Doubling,
    })
}

/// LU factorisation with partial pivoting on a stack matrix (nalgebra's own `LU` needs
/// type-level dimension bounds that a `const N` cannot satisfy).
pub(crate) struct StaticLu<const N: usize> {
    lu: SMatrix<f64, N, N>,
    permutation: [usize; N],
}

impl<const N: usize> StaticLu<N> {
    /// `None` when a pivot is zero or not finite.
    pub(crate) fn new(mut lu: SMatrix<f64, N, N>) -> Option<Self> {
        let mut permutation = [0; N];
        for (i, p) in permutation.iter_mut().enumerate() {
            *p = i;
        }
        for k in 0..N {
            let mut pivot_row = k;
            let mut pivot = lu[(k, k)].abs();
            for i in k + 1..N {
                if lu[(i, k)].abs() > pivot {
                    pivot = lu[(i, k)].abs();
                    pivot_row = i;
                }
            }
            if !pivot.is_finite() || pivot <= 0.0 {
                return None;
            }
            if pivot_row != k {
                lu.swap_rows(k, pivot_row);
                permutation.swap(k, pivot_row);
            }
            let inv = 1.0 / lu[(k, k)];
            for i in k + 1..N {
                let factor = lu[(i, k)] * inv;
                lu[(i, k)] = factor;
                for j in k + 1..N {
                    lu[(i, j)] -= factor * lu[(k, j)];
                }
            }
        }
        Some(Self { lu, permutation })
    }

    pub(crate) fn solve<const M: usize>(&self, rhs: &SMatrix<f64, N, M>) -> SMatrix<f64, N, M> {
        let mut x = SMatrix::<f64, N, M>::from_fn(|i, j| rhs[(self.permutation[i], j)]);
        for c in 0..M {
            for i in 0..N {
                let mut v = x[(i, c)];
                for k in 0..i {
                    v -= self.lu[(i, k)] * x[(k, c)];
                }
                x[(i, c)] = v;
            }
            for i in (0..N).rev() {
                let mut v = x[(i, c)];
                for k in i + 1..N {
                    v -= self.lu[(i, k)] * x[(k, c)];
                }
                x[(i, c)] = v / self.lu[(i, i)];
            }
        }
        x
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::lyapunov::{lyapunov_stable, stein_stable};

    /// Deterministic entries in [−0.5, 0.5).
    fn lcg(state: &mut u64) -> f64 {
        *state = (*state * 1_664_525 + 1_013_904_223) % (1 << 32);
        *state as f64 / 4_294_967_296.0 - 0.5
    }

    fn random<const R: usize, const C: usize>(state: &mut u64, scale: f64) -> SMatrix<f64, R, C> {
        SMatrix::from_fn(|_, _| scale * lcg(state))
    }

    fn relative(x: &SMatrix<f64, 6, 6>, y: &SMatrix<f64, 6, 6>) -> f64 {
        (x - y).norm() / y.norm()
    }

    #[test]
    fn gauss_jordan_inverse() {
        let mut st = 7;
        for _ in 0..20 {
            let m: SMatrix<f64, 6, 6> = random(&mut st, 1.0);
            let inv = static_inverse(m).unwrap();
            assert!((inv * m - SMatrix::<f64, 6, 6>::identity()).norm() < 1e-12);
            assert!((inv - m.try_inverse().unwrap()).norm() < 1e-10 * inv.norm());
        }
        let mut rank_one = SMatrix::<f64, 3, 3>::zeros();
        rank_one.fill(1.0);
        assert!(static_inverse(rank_one).is_none());
        assert!(static_inverse(SMatrix::<f64, 3, 3>::zeros()).is_none());
    }

    #[test]
    fn low_rank_step_equals_full_step() {
        let mut st = 11;
        let e: SMatrix<f64, 6, 6> = random(&mut st, 0.8);
        let c: SMatrix<f64, 6, 6> = random(&mut st, 1.0);
        let h = c * c.transpose() + SMatrix::identity();
        let u: SMatrix<f64, 6, 2> = random(&mut st, 1.0);
        let (e_lr, h_lr, y, change_lr) = low_rank_doubling(&e, &h, &u).unwrap();
        let mut full = Doubling { e, g: u * u.transpose(), h };
        let change = full.step().unwrap();
        assert!(relative(&e_lr, &full.e) < 1e-12);
        assert!(relative(&h_lr, &full.h) < 1e-12);
        let g_lr = u * u.transpose() + y * y.transpose();
        assert!(relative(&g_lr, &full.g) < 1e-12);
        assert!((change_lr - change).abs() <= 1e-12 * change);
    }

    #[test]
    fn last_step_gives_the_full_steps_h() {
        let mut st = 19;
        let e: SMatrix<f64, 6, 6> = random(&mut st, 0.8);
        let c: SMatrix<f64, 6, 6> = random(&mut st, 1.0);
        let u: SMatrix<f64, 6, 3> = random(&mut st, 1.0);
        let mut full = Doubling { e, g: u * u.transpose(), h: c * c.transpose() };
        let (h, change) = full.last_h().unwrap();
        let full_change = full.step().unwrap();
        assert!(relative(&h, &full.h) < 1e-14 && (change - full_change).abs() < 1e-14);
    }

    #[test]
    fn rank_one_cayley_start_equals_explicit_transform() {
        let mut st = 5;
        let a: SMatrix<f64, 6, 6> = random(&mut st, 1.0);
        let b: SVector<f64, 6> = random(&mut st, 1.0);
        let c: SMatrix<f64, 6, 6> = random(&mut st, 1.0);
        let q = c * c.transpose() + SMatrix::identity() * 0.1;
        let r: f64 = 0.3;
        let u = b / r.sqrt();
        let (e0, u0, h0) = cayley_start(&a, &u, &q).unwrap();
        // The transform as written in its definition, with both inverses explicit.
        let g = b * b.transpose() / r;
        let gamma = cayley_gamma(&a, &u, &q);
        let i = SMatrix::<f64, 6, 6>::identity();
        let ag_inv = (a - i * gamma).try_inverse().unwrap();
        let w_inv = (a - i * gamma + g * ag_inv.transpose() * q).try_inverse().unwrap();
        let e_ref = i + w_inv * (2.0 * gamma);
        let g_ref = w_inv * g * ag_inv.transpose() * (2.0 * gamma);
        let h_ref = w_inv.transpose() * q * ag_inv * (2.0 * gamma);
        assert!(relative(&e0, &e_ref) < 1e-12);
        assert!(relative(&(u0 * u0.transpose()), &g_ref) < 1e-12);
        assert!(relative(&h0, &h_ref) < 1e-12);
    }

    #[test]
    fn cayley_shift_is_the_rms_eigenvalue_modulus() {
        // Scalar: H = [[a, −g], [−q, −a]] has eigenvalues ±√(a² + gq) = ±5.
        let a = SMatrix::<f64, 1, 1>::new(3.0);
        let u = SVector::<f64, 1>::new(2f64.sqrt());
        let q = SMatrix::<f64, 1, 1>::new(8.0);
        assert!((cayley_gamma(&a, &u, &q) - 5.0).abs() < 1e-14);
        let zero = SMatrix::<f64, 2, 2>::zeros();
        assert_eq!(cayley_gamma(&zero, &SVector::zeros(), &zero), 1.0);
    }

    #[test]
    fn early_checked_stop_agrees_with_the_usual_stopping_rule() {
        // convergence_tolerance = 0 switches the early check and the predicted last step
        // off (no prediction is ≤ 0).
        let mut st = 3;
        let mut solved = 0;
        for equation in [Equation::Continuous, Equation::Discrete] {
            for _ in 0..10 {
                let a: SMatrix<f64, 6, 6> = random(&mut st, 1.0);
                let b: SVector<f64, 6> = random(&mut st, 1.0);
                let q = SMatrix::<f64, 6, 6>::identity();
                let early = fast_design(equation, &a, &b, &q, 1.0, &RiccatiOptions::default());
                let usual = fast_design(
                    equation,
                    &a,
                    &b,
                    &q,
                    1.0,
                    &RiccatiOptions { convergence_tolerance: 0.0, ..RiccatiOptions::default() },
                );
                // An early check that fails falls through to the usual rule, so both
                // succeed or both fail (an ill-conditioned draw goes to the reference
                // solver).
                assert_eq!(early.is_some(), usual.is_some(), "{equation:?}");
                let (Some(early), Some(usual)) = (early, usual) else {
                    continue;
                };
                solved += 1;
                assert!(early.iterations < usual.iterations);
                assert!(relative(&early.s, &usual.s) < 1e-12, "{equation:?}");
            }
        }
        assert!(solved >= 16, "{solved} of 20 on the fast path");
    }

    #[test]
    fn closed_loop_gramians_match_the_reference_solvers() {
        let mut st = 13;
        for equation in [Equation::Continuous, Equation::Discrete] {
            let a: SMatrix<f64, 6, 6> = random(&mut st, 1.0);
            let b: SVector<f64, 6> = random(&mut st, 1.0);
            let q = SMatrix::<f64, 6, 6>::identity();
            let d = fast_design(equation, &a, &b, &q, 1.0, &RiccatiOptions::default()).unwrap();
            let h = closed_loop_gramian(equation, &d.closed_loop, 100).unwrap();
            let acl = Mat::from_fn(6, 6, |i, j| d.closed_loop[(i, j)]);
            let id = Mat::<f64>::identity(6, 6);
            let reference = match equation {
                Equation::Continuous => lyapunov_stable(acl.as_ref(), &[id.as_ref()], 100),
                Equation::Discrete => stein_stable(acl.as_ref(), &[id.as_ref()], 100),
            }
            .unwrap();
            let reference = SMatrix::<f64, 6, 6>::from_fn(|i, j| reference[0][(i, j)]);
            assert!(relative(&h, &reference) < 1e-10, "{equation:?}");
            // Unstable closed loops are refused.
            let unstable = match equation {
                Equation::Continuous => -d.closed_loop,
                Equation::Discrete => SMatrix::<f64, 6, 6>::identity() * 1.5,
            };
            assert!(closed_loop_gramian(equation, &unstable, 100).is_none());
        }
    }
}
