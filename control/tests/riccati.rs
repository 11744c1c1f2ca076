//! Riccati solvers: closed forms, properties on random stabilisable systems, errors.
#![allow(clippy::unwrap_used)]

use control::lq::{Solver, dlqr_static, lqr_static};
use control::matrix::to_nalgebra;
use control::riccati::{RiccatiOptions, care_residual, care_with, dare_residual, dare_with};
use control::{ControlError, NoSolutionReason};
use faer::{Mat, mat};
use nalgebra::{DMatrix, Matrix2, SMatrix, SVector, Vector2};
use proptest::prelude::*;

/// 64 cases from a fixed seed: the suite is reproducible.
fn config() -> ProptestConfig {
    ProptestConfig {
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x5eed_1a2b),
        ..ProptestConfig::with_cases(64)
    }
}

fn opts() -> RiccatiOptions {
    RiccatiOptions::default()
}

/// An LQ design with nalgebra matrices, for the nalgebra-based checks below.
struct NaDesign {
    s: DMatrix<f64>,
    k: DMatrix<f64>,
    e: Vec<faer::c64>,
    residual: f64,
}

fn na_design(d: control::Lqr) -> NaDesign {
    NaDesign { s: to_nalgebra(&d.s), k: to_nalgebra(&d.k), e: d.e, residual: d.residual }
}

fn lqr(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<NaDesign, ControlError> {
    control::lqr(a, b, q, r).map(na_design)
}

fn dlqr(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<NaDesign, ControlError> {
    control::dlqr(a, b, q, r).map(na_design)
}

fn to_faer(m: &DMatrix<f64>) -> Mat<f64> {
    Mat::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)])
}

#[test]
fn scalar_care_closed_form() {
    for &(a, b, q, r) in &[(1.0_f64, 1.0, 1.0, 1.0), (-3.0, 0.5, 2.0, 0.1), (0.0, 2.0, 3.0, 4.0)] {
        let s_exact = r * (a + (a * a + b * b * q / r).sqrt()) / (b * b);
        let sol = care_with(
            mat![[a]].as_ref(),
            mat![[b]].as_ref(),
            mat![[q]].as_ref(),
            mat![[r]].as_ref(),
            &opts(),
        )
        .unwrap();
        assert!((sol.x[(0, 0)] - s_exact).abs() <= 1e-12 * s_exact.abs().max(1.0));
        let pole = a - b * b * s_exact / r;
        assert!((sol.l[0].re - pole).abs() < 1e-10);
    }
}

#[test]
fn scalar_dare_closed_form() {
    for &(a, b, q, r) in &[(2.0_f64, 1.0, 1.0, 1.0), (0.5, 0.3, 2.0, 0.1), (-1.5, 2.0, 0.5, 4.0)] {
        let c = r - a * a * r - q * b * b;
        let s_exact = (-c + (c * c + 4.0 * b * b * q * r).sqrt()) / (2.0 * b * b);
        let sol = dare_with(
            mat![[a]].as_ref(),
            mat![[b]].as_ref(),
            mat![[q]].as_ref(),
            mat![[r]].as_ref(),
            &opts(),
        )
        .unwrap();
        assert!((sol.x[(0, 0)] - s_exact).abs() <= 1e-12 * s_exact.max(1.0));
        let gain = b * s_exact * a / (r + b * b * s_exact);
        assert!((sol.g[(0, 0)] - gain).abs() < 1e-12 * gain.abs().max(1.0));
        let st = dlqr_static(
            &SMatrix::<f64, 1, 1>::new(a),
            &SVector::<f64, 1>::new(b),
            &SMatrix::<f64, 1, 1>::new(q),
            r,
        )
        .unwrap();
        assert!((st.s[(0, 0)] - s_exact).abs() <= 1e-10 * s_exact.max(1.0));
    }
}

proptest! {
    #![proptest_config(config())]

    /// Double integrator, Q = diag(q1, q2), R = r: s12 = √(q1 r), s22 = √(r(q2 + 2 s12)),
    /// s11 = s12 s22 / r.
    #[test]
    fn double_integrator_closed_form(q1 in 0.01..100.0f64, q2 in 0.0..100.0f64, r in 0.01..100.0f64) {
        let s12 = (q1 * r).sqrt();
        let s22 = (r * (q2 + 2.0 * s12)).sqrt();
        let s11 = s12 * s22 / r;
        let a = Matrix2::new(0.0, 1.0, 0.0, 0.0);
        let b = Vector2::new(0.0, 1.0);
        let q = Matrix2::new(q1, 0.0, 0.0, q2);
        let d = lqr_static(&a, &b, &q, r).unwrap();
        let exact = Matrix2::new(s11, s12, s12, s22);
        prop_assert!((d.s - exact).norm() <= 1e-9 * exact.norm());
        let reference = lqr(
            &DMatrix::from_fn(2, 2, |i, j| a[(i, j)]),
            &DMatrix::from_fn(2, 1, |i, _| b[i]),
            &DMatrix::from_fn(2, 2, |i, j| q[(i, j)]),
            &DMatrix::from_element(1, 1, r),
        ).unwrap();
        let s_ref = Matrix2::from_fn(|i, j| reference.s[(i, j)]);
        prop_assert!((s_ref - exact).norm() <= 1e-9 * exact.norm());
    }
}

/// A random stabilisable and detectable problem with at most mildly unstable modes (so
/// that a nearly unreachable unstable mode cannot make it arbitrarily ill-conditioned):
/// `A = A₀ − (max Re λ(A₀) − c) I` with `c ∈ [−1, 0.5]` (continuous) or
/// `A = c A₀ / ρ(A₀)` with `c ∈ [0.5, 1.2]` (discrete), generic `B` (entries of magnitude ≥ 0.2),
/// `Q = CᵀC + 0.1 I`, `R = DᵀD + 0.5 I`.
fn problem(
    n: usize,
    m: usize,
    discrete: bool,
) -> impl Strategy<Value = (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, DMatrix<f64>)> {
    (
        proptest::collection::vec(-1.0..1.0f64, n * n),
        proptest::collection::vec(-1.0..1.0f64, n * m),
        proptest::collection::vec(-1.0..1.0f64, n * n),
        proptest::collection::vec(-1.0..1.0f64, m * m),
        0.0..1.0f64,
    )
        .prop_map(move |(a, b, c, d, t)| {
            let a0 = DMatrix::from_vec(n, n, a);
            let eig = a0.complex_eigenvalues();
            let a = if discrete {
                let rho = eig.iter().map(|x| x.norm()).fold(1e-3, f64::max);
                a0 * ((0.5 + 0.7 * t) / rho)
            } else {
                let abscissa = eig.iter().map(|x| x.re).fold(f64::NEG_INFINITY, f64::max);
                let shift = abscissa - (-1.0 + 1.5 * t);
                a0 - DMatrix::identity(n, n) * shift
            };
            // Entries bounded away from 0 so that shrinking cannot make B unreachable.
            let b = DMatrix::from_vec(n, m, b).map(|x| x.signum() * (0.2 + 0.8 * x.abs()));
            let c = DMatrix::from_vec(n, n, c);
            let d = DMatrix::from_vec(m, m, d);
            let q = c.transpose() * &c + DMatrix::identity(n, n) * 0.1;
            let r = d.transpose() * &d + DMatrix::identity(m, m) * 0.5;
            (a, b, q, r)
        })
}

fn sized_problem(
    discrete: bool,
) -> impl Strategy<Value = (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, DMatrix<f64>)> {
    // Single-input systems of high order are intrinsically ill-conditioned (‖S‖ ~ 1e7 for
    // random 8-state ones), so the input count grows with the order.
    (1usize..=8)
        .prop_flat_map(|n| (Just(n), n.div_ceil(4)..=3))
        .prop_flat_map(move |(n, m)| problem(n, m, discrete))
}

fn min_symmetric_eigenvalue(s: &DMatrix<f64>) -> f64 {
    s.clone().symmetric_eigen().eigenvalues.min()
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn care_solution_is_checked_and_stabilising((a, b, q, r) in sized_problem(false)) {
        let d = lqr(&a, &b, &q, &r).unwrap();
        let residual = care_residual(to_faer(&a).as_ref(), to_faer(&b).as_ref(),
            to_faer(&q).as_ref(), to_faer(&r).as_ref(), to_faer(&d.s).as_ref()).unwrap();
        prop_assert!(residual <= 1e-10, "residual {residual:e}");
        prop_assert!(d.residual <= 1e-10);
        prop_assert!((&d.s - d.s.transpose()).norm() <= 1e-12 * d.s.norm());
        prop_assert!(min_symmetric_eigenvalue(&d.s) >= -1e-9 * d.s.norm());
        let acl = &a - &b * &d.k;
        let poles = acl.complex_eigenvalues();
        prop_assert!(poles.iter().all(|p| p.re < 0.0));
        // L = R⁻¹BᵀS.
        let gain = r.clone().lu().solve(&(b.transpose() * &d.s)).unwrap();
        prop_assert!((gain - &d.k).norm() <= 1e-9 * d.k.norm().max(1.0));
    }

    #[test]
    fn dare_solution_is_checked_and_stabilising((a, b, q, r) in sized_problem(true)) {
        let d = dlqr(&a, &b, &q, &r).unwrap();
        let residual = dare_residual(to_faer(&a).as_ref(), to_faer(&b).as_ref(),
            to_faer(&q).as_ref(), to_faer(&r).as_ref(), to_faer(&d.s).as_ref()).unwrap();
        prop_assert!(residual <= 1e-10, "residual {residual:e}");
        prop_assert!(min_symmetric_eigenvalue(&d.s) >= -1e-9 * d.s.norm());
        let acl = &a - &b * &d.k;
        prop_assert!(acl.complex_eigenvalues().iter().all(|p| p.norm() < 1.0));
        // L = (R + BᵀSB)⁻¹BᵀSA.
        let gain = (&r + b.transpose() * &d.s * &b).lu().solve(&(b.transpose() * &d.s * &a)).unwrap();
        prop_assert!((gain - &d.k).norm() <= 1e-9 * d.k.norm().max(1.0));
    }

    #[test]
    fn static_fast_path_matches_reference_4((a, b, q, r) in problem(4, 1, false)) {
        compare_static::<4>(&a, &b, &q, r[(0, 0)])?;
    }

    #[test]
    fn static_fast_path_matches_reference_6((a, b, q, r) in problem(6, 1, false)) {
        compare_static::<6>(&a, &b, &q, r[(0, 0)])?;
    }

    #[test]
    fn static_fast_path_matches_reference_3((a, b, q, r) in problem(3, 1, false)) {
        compare_static::<3>(&a, &b, &q, r[(0, 0)])?;
    }
}

fn compare_static<const N: usize>(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: f64,
) -> Result<(), TestCaseError> {
    let rr = DMatrix::from_element(1, 1, r);
    let sa = SMatrix::<f64, N, N>::from_fn(|i, j| a[(i, j)]);
    let sb = SVector::<f64, N>::from_fn(|i, _| b[(i, 0)]);
    let sq = SMatrix::<f64, N, N>::from_fn(|i, j| q[(i, j)]);
    let cont = lqr(a, b, q, &rr).unwrap();
    let cont_static = lqr_static(&sa, &sb, &sq, r).unwrap();
    let s_ref = SMatrix::<f64, N, N>::from_fn(|i, j| cont.s[(i, j)]);
    prop_assert!((cont_static.s - s_ref).norm() <= 1e-8 * s_ref.norm());
    prop_assert!(cont_static.residual <= 1e-10);
    // The fast path itself must be what answered (not its fallback).
    prop_assert_eq!(cont_static.solver, Solver::Doubling);
    // A discrete problem from the same data: scale to spectral radius 0.9.
    let rho = a.complex_eigenvalues().iter().map(|x| x.norm()).fold(1e-3, f64::max);
    let ad = sa * (0.9 / rho);
    let adyn = DMatrix::from_fn(N, N, |i, j| ad[(i, j)]);
    let disc = dlqr(&adyn, b, q, &rr).unwrap();
    let disc_static = dlqr_static(&ad, &sb, &sq, r).unwrap();
    let s_ref = SMatrix::<f64, N, N>::from_fn(|i, j| disc.s[(i, j)]);
    prop_assert!((disc_static.s - s_ref).norm() <= 1e-8 * s_ref.norm());
    prop_assert_eq!(disc_static.solver, Solver::Doubling);
    Ok(())
}

fn is_no_solution(e: &ControlError) -> bool {
    matches!(e, ControlError::NoStabilisingSolution { .. })
}

#[test]
fn unstabilisable_pair_is_an_error() {
    // The unstable mode x1 is not reachable from u.
    let a = mat![[1.0, 0.0], [0.0, -1.0]];
    let b = mat![[0.0], [1.0]];
    let q = mat![[1.0, 0.0], [0.0, 1.0]];
    let r = mat![[1.0]];
    let e = care_with(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref(), &opts()).unwrap_err();
    assert!(is_no_solution(&e), "{e}");
    let ad = mat![[2.0, 0.0], [0.0, 0.5]];
    let e = dare_with(ad.as_ref(), b.as_ref(), q.as_ref(), r.as_ref(), &opts()).unwrap_err();
    assert!(is_no_solution(&e), "{e}");
    // The static paths fall back to the reference solver and report the same.
    let sa = Matrix2::new(1.0, 0.0, 0.0, -1.0);
    let sb = Vector2::new(0.0, 1.0);
    assert!(is_no_solution(&lqr_static(&sa, &sb, &Matrix2::identity(), 1.0).unwrap_err()));
    let sa = Matrix2::new(2.0, 0.0, 0.0, 0.5);
    assert!(is_no_solution(&dlqr_static(&sa, &sb, &Matrix2::identity(), 1.0).unwrap_err()));
}

#[test]
fn eigenvalues_on_the_stability_boundary_are_an_error() {
    // ẋ = u with no state weight: S = 0 solves the CARE but leaves the pole at 0.
    let zero = mat![[0.0]];
    let one = mat![[1.0]];
    let e =
        care_with(zero.as_ref(), one.as_ref(), zero.as_ref(), one.as_ref(), &opts()).unwrap_err();
    assert!(is_no_solution(&e), "{e}");
    // Undamped, unactuated oscillator: Hamiltonian eigenvalues ±i.
    let a = mat![[0.0, 1.0], [-1.0, 0.0]];
    let b = mat![[0.0], [0.0]];
    let q = mat![[1.0, 0.0], [0.0, 1.0]];
    let e = care_with(a.as_ref(), b.as_ref(), q.as_ref(), one.as_ref(), &opts()).unwrap_err();
    assert!(is_no_solution(&e), "{e}");
    // x_{k+1} = x_k + u_k with no state weight: the pole stays on the unit circle.
    let e =
        dare_with(one.as_ref(), one.as_ref(), zero.as_ref(), one.as_ref(), &opts()).unwrap_err();
    assert!(is_no_solution(&e) || matches!(e, ControlError::NoConvergence { .. }), "{e}");
}

#[test]
fn ill_posed_data_is_rejected() {
    let a = mat![[0.0, 1.0], [0.0, 0.0]];
    let b = mat![[0.0], [1.0]];
    let q = mat![[1.0, 0.0], [0.0, 1.0]];
    let r = mat![[1.0]];
    let run = |a: &Mat<f64>, b: &Mat<f64>, q: &Mat<f64>, r: &Mat<f64>| {
        (
            care_with(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref(), &opts()).unwrap_err(),
            dare_with(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref(), &opts()).unwrap_err(),
        )
    };
    let (c, d) = run(&a, &b, &mat![[1.0, 0.5], [0.0, 1.0]], &r);
    assert!(matches!(c, ControlError::NotSymmetric { name: "Q", .. }));
    assert!(matches!(d, ControlError::NotSymmetric { name: "Q", .. }));
    let (c, _) = run(&a, &b, &mat![[1.0, 0.0], [0.0, -1.0]], &r);
    assert!(matches!(c, ControlError::NotPositiveSemidefinite { name: "Q", .. }));
    let (c, d) = run(&a, &b, &q, &mat![[0.0]]);
    assert!(matches!(c, ControlError::NotPositiveDefinite { name: "R", .. }));
    assert!(matches!(d, ControlError::NotPositiveDefinite { name: "R", .. }));
    let (c, _) = run(&a, &b, &q, &mat![[-2.0]]);
    assert!(matches!(c, ControlError::NotPositiveDefinite { name: "R", .. }));
    let (c, _) = run(&a, &mat![[0.0], [1.0], [2.0]], &q, &r);
    assert!(matches!(c, ControlError::DimensionMismatch { name: "B", .. }));
    let (c, _) = run(&a, &b, &q, &mat![[1.0, 0.0], [0.0, 1.0]]);
    assert!(matches!(c, ControlError::DimensionMismatch { name: "R", .. }));
    let (c, _) = run(&mat![[0.0, f64::NAN], [0.0, 0.0]], &b, &q, &r);
    assert!(matches!(c, ControlError::NonFinite { name: "A", row: 0, col: 1 }));
    // Static entry points report the same errors.
    let sa = Matrix2::new(0.0, 1.0, 0.0, 0.0);
    let sb = Vector2::new(0.0, 1.0);
    assert!(matches!(
        lqr_static(&sa, &sb, &Matrix2::identity(), 0.0).unwrap_err(),
        ControlError::NotPositiveDefinite { .. }
    ));
    assert!(matches!(
        lqr_static(&sa, &sb, &Matrix2::new(1.0, 0.0, 0.0, -1.0), 1.0).unwrap_err(),
        ControlError::NotPositiveSemidefinite { .. }
    ));
}

#[test]
fn singular_q_is_accepted_when_detectable() {
    // Q = diag(1, 0) on the double integrator: (A, Q^½) is detectable.
    let sa = Matrix2::new(0.0, 1.0, 0.0, 0.0);
    let sb = Vector2::new(0.0, 1.0);
    let d = lqr_static(&sa, &sb, &Matrix2::new(1.0, 0.0, 0.0, 0.0), 1.0).unwrap();
    // s12 = 1, s22 = √2, s11 = √2.
    let exact = Matrix2::new(2f64.sqrt(), 1.0, 1.0, 2f64.sqrt());
    assert!((d.s - exact).norm() < 1e-9);
}

#[test]
fn residual_tolerance_is_enforced() {
    let tight = RiccatiOptions {
        residual_tolerance: 0.0,
        max_refinement_steps: 0,
        ..RiccatiOptions::default()
    };
    // A non-trivial 3-state problem whose sign-function answer has a non-zero residual.
    let a = mat![[0.1, 1.0, 0.3], [-2.0, -0.4, 1.0], [0.5, 0.2, -1.0]];
    let b = mat![[0.0], [1.0], [0.5]];
    let q = mat![[2.0, 0.1, 0.0], [0.1, 1.0, 0.0], [0.0, 0.0, 3.0]];
    let r = mat![[0.7]];
    match care_with(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref(), &tight) {
        Err(ControlError::NoStabilisingSolution {
            reason: NoSolutionReason::ResidualTooLarge { residual, .. },
            ..
        }) => assert!(residual > 0.0),
        Ok(sol) => assert_eq!(sol.residual, 0.0),
        Err(e) => panic!("unexpected error {e}"),
    }
}

/// 20 states, 2 inputs: a lightly coupled chain with unstable modes.
#[test]
fn twenty_state_problems_are_solved_and_checked() {
    let n = 20;
    let a = DMatrix::from_fn(n, n, |i, j| {
        if j == i + 1 {
            1.0
        } else if i == j {
            0.3 * ((i as f64) - 9.5) / 9.5
        } else if i == j + 1 {
            -0.2
        } else {
            0.0
        }
    });
    let b = DMatrix::from_fn(n, 2, |i, j| if (i + j) % 3 == 0 { 1.0 } else { 0.2 });
    let q = DMatrix::identity(n, n);
    let r = DMatrix::from_row_slice(2, 2, &[1.0, 0.2, 0.2, 2.0]);
    let d = lqr(&a, &b, &q, &r).unwrap();
    assert!(d.residual <= 1e-10, "{:e}", d.residual);
    assert!(d.e.iter().all(|p| p.re < 0.0));
    let ad = &a * 0.05 + DMatrix::identity(n, n);
    let d = dlqr(&ad, &b, &q, &r).unwrap();
    assert!(d.residual <= 1e-10, "{:e}", d.residual);
    assert!(d.e.iter().all(|p| p.norm() < 1.0));
}

/// A deterministic random single-input problem: `A` dense with unstable modes, `Q`
/// positive definite, `r > 0`.
fn lcg_problem(n: usize, seed: u64, discrete: bool) -> (Mat<f64>, Mat<f64>, Mat<f64>, Mat<f64>) {
    let mut state = seed;
    let mut next = move || {
        state = (state * 1_664_525 + 1_013_904_223) % (1 << 32);
        state as f64 / 4_294_967_296.0 - 0.5
    };
    let c = if discrete { 4.0 } else { 3.0 } / (n as f64).sqrt();
    let a = Mat::from_fn(n, n, |_, _| c * next());
    let b = Mat::from_fn(n, 1, |_, _| next());
    let l = Mat::from_fn(n, n, |i, j| if i >= j { next() } else { 0.0 });
    let q = &l * l.transpose() + Mat::<f64>::identity(n, n) * faer::Scale(0.1);
    let q = Mat::from_fn(n, n, |i, j| if i <= j { q[(i, j)] } else { q[(j, i)] });
    let r = Mat::from_fn(1, 1, |_, _| 0.5 + next().abs());
    (a, b, q, r)
}

#[test]
fn small_single_input_problems_take_the_fixed_size_path_with_the_same_diagnostics() {
    use control::riccati::{FIXED_SIZE_MAX_STATES, Method, RiccatiProblem, solve_care, solve_dare};
    for n in 1..=FIXED_SIZE_MAX_STATES {
        for seed in 1..4 {
            for discrete in [false, true] {
                let (a, b, q, r) = lcg_problem(n, seed, discrete);
                let (a, b, q, r) = (a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref());
                let fixed = if discrete {
                    dare_with(a, b, q, r, &opts())
                } else {
                    care_with(a, b, q, r, &opts())
                }
                .unwrap();
                // A zero cross term is the same equation on the reference path.
                let zero = Mat::<f64>::zeros(n, 1);
                let p = RiccatiProblem::new(a, b, q, r).with_cross(zero.as_ref());
                let reference =
                    if discrete { solve_dare(&p, &opts()) } else { solve_care(&p, &opts()) }
                        .unwrap();
                let general = RiccatiProblem::new(a, b, q, r);
                let via_problem = if discrete {
                    solve_dare(&general, &opts())
                } else {
                    solve_care(&general, &opts())
                }
                .unwrap();
                let label = format!("n = {n}, seed {seed}, discrete {discrete}");
                let expected = if discrete { Method::Doubling } else { Method::CayleyDoubling };
                assert_eq!(fixed.method, expected, "{label}");
                assert_eq!(via_problem.method, expected, "{label}");
                assert_ne!(reference.method, Method::CayleyDoubling, "{label}");
                assert_eq!(fixed.refinement_steps, 0, "{label}");
                assert!(fixed.iterations >= 1 && fixed.iterations <= opts().max_iterations);
                // The reported residual is the solution's, by the same definition and
                // evaluation as the reference path's.
                let reported = if discrete {
                    general.dare_residual(fixed.x.as_ref())
                } else {
                    general.care_residual(fixed.x.as_ref())
                }
                .unwrap();
                assert_eq!(fixed.residual, reported, "{label}");
                let recomputed = if discrete {
                    dare_residual(a, b, q, r, fixed.x.as_ref())
                } else {
                    care_residual(a, b, q, r, fixed.x.as_ref())
                }
                .unwrap();
                assert!(fixed.residual <= 1e-10 && recomputed <= 1e-10, "{label}");
                let scale = reference.x.norm_l2();
                let condition = reference.condition_estimate.unwrap();
                let bound = 1e-12_f64.max(condition * 1e-14);
                assert!((&fixed.x - &reference.x).norm_l2() <= bound * scale, "{label}");
                assert!(
                    (&fixed.g - &reference.g).norm_l2() <= bound * 10.0 * reference.g.norm_l2(),
                    "{label}"
                );
                // The same condition estimate (same formula, same closed loop).
                let kappa = fixed.condition_estimate.unwrap();
                assert!(
                    (kappa - condition).abs() <= 1e-6 * condition,
                    "{label}: {kappa:e} vs {condition:e}"
                );
                assert_eq!(fixed.l.len(), n);
                // The same closed-loop eigenvalues as the reference path's.
                let pole_scale = reference.l.iter().map(|p| p.norm()).sum::<f64>();
                for p in &fixed.l {
                    let nearest =
                        reference.l.iter().map(|r| (p - r).norm()).fold(f64::INFINITY, f64::min);
                    assert!(nearest <= 1e-8 * pole_scale, "{label}: pole {p} off by {nearest:e}");
                }
                assert!(fixed.l.iter().all(|p| if discrete { p.norm() < 1.0 } else { p.re < 0.0 }));
                // Without the condition estimate, none is reported.
                let no_kappa = RiccatiOptions { estimate_condition: false, ..opts() };
                let plain = if discrete {
                    dare_with(a, b, q, r, &no_kappa)
                } else {
                    care_with(a, b, q, r, &no_kappa)
                }
                .unwrap();
                assert!(plain.condition_estimate.is_none());
                assert_eq!(plain.method, expected);
            }
        }
    }
}

#[test]
fn problems_outside_the_fixed_size_class_take_the_reference_path() {
    use control::riccati::{Method, RiccatiProblem, solve_care};
    let (a, b, q, r) = lcg_problem(4, 9, false);
    // Two inputs.
    let b2 = Mat::from_fn(4, 2, |i, j| b[(i, 0)] + j as f64 * 0.3 * (i as f64 - 1.5));
    let r2 = Mat::<f64>::identity(2, 2);
    let sol = care_with(a.as_ref(), b2.as_ref(), q.as_ref(), r2.as_ref(), &opts()).unwrap();
    assert_eq!(sol.method, Method::SignFunction);
    // Eleven states.
    let (a11, b11, q11, r11) = lcg_problem(11, 9, false);
    let sol = care_with(a11.as_ref(), b11.as_ref(), q11.as_ref(), r11.as_ref(), &opts()).unwrap();
    assert_eq!(sol.method, Method::SignFunction);
    // A descriptor (even E = I) and a singular Q.
    let e = Mat::<f64>::identity(4, 4);
    let p = RiccatiProblem::new(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref())
        .with_descriptor(e.as_ref());
    assert_eq!(solve_care(&p, &opts()).unwrap().method, Method::SignFunction);
    let q0 = Mat::from_fn(4, 4, |i, j| if i == j && i < 2 { 1.0 } else { 0.0 });
    let a0 = mat![
        [0.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, 0.0, 1.0],
        [-1.0, -2.0, -3.0, -2.0]
    ];
    if let Ok(sol) = care_with(a0.as_ref(), b.as_ref(), q0.as_ref(), r.as_ref(), &opts()) {
        assert_eq!(sol.method, Method::SignFunction);
    }
}
