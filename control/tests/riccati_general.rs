//! The generalised solvers `solve_care` / `solve_dare` on random problems: well-posed ones
//! (descriptor `E`, cross term `S`, up to 10 states) must give a checked, symmetric,
//! stabilising solution; ill-posed ones (unstabilisable, eigenvalues on the boundary)
//! must give an error, never a matrix. Also option validation and the size check.
#![allow(
    clippy::unwrap_used,
    clippy::cast_precision_loss,
    clippy::many_single_char_names,
    clippy::collapsible_match
)]

use control::riccati::{RiccatiOptions, RiccatiProblem, RiccatiSolution, solve_care, solve_dare};
use control::{ControlError, Equation};
use faer::linalg::solvers::DenseSolveCore;
use faer::{Mat, MatRef};
use proptest::prelude::*;

fn config() -> ProptestConfig {
    ProptestConfig {
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x0014_cafe),
        ..ProptestConfig::with_cases(48)
    }
}

fn mat(rows: usize, cols: usize, v: &[f64]) -> Mat<f64> {
    Mat::from_fn(rows, cols, |i, j| v[i + j * rows])
}

fn solve(eq: Equation, p: &RiccatiProblem<'_>) -> Result<RiccatiSolution, ControlError> {
    match eq {
        Equation::Continuous => solve_care(p, &RiccatiOptions::default()),
        Equation::Discrete => solve_dare(p, &RiccatiOptions::default()),
    }
}

/// Random data `(A, B, Q, R, S, E)` with `Q − SR⁻¹Sᵀ = CᵀC + 0.1 I ≻ 0`, generic `B`,
/// `E = I + 0.3 U` (well conditioned) and `A` shifted to at most mildly unstable modes
/// (measured on `E⁻¹A`), so that a stabilising solution exists.
#[allow(clippy::type_complexity)]
fn well_posed(
    discrete: bool,
) -> impl Strategy<Value = (Mat<f64>, Mat<f64>, Mat<f64>, Mat<f64>, Mat<f64>, Mat<f64>)> {
    (1usize..=10)
        .prop_flat_map(|n| (Just(n), n.div_ceil(4)..=3))
        .prop_flat_map(|(n, m)| {
            (
                Just((n, m)),
                proptest::collection::vec(-1.0..1.0f64, n * n),
                proptest::collection::vec(-1.0..1.0f64, n * m),
                proptest::collection::vec(-1.0..1.0f64, n * n),
                proptest::collection::vec(-1.0..1.0f64, m * m),
                proptest::collection::vec(-0.3..0.3f64, n * m),
                proptest::collection::vec(-1.0..1.0f64, n * n),
                0.0..1.0f64,
            )
        })
        .prop_map(move |((n, m), a, b, c, d, s, e, t)| {
            let e =
                &Mat::<f64>::identity(n, n) + faer::Scale(0.3 / (n as f64).sqrt()) * mat(n, n, &e);
            let a0 = mat(n, n, &a);
            let e_inv = e.partial_piv_lu().inverse();
            let eig = (&e_inv * &a0).eigenvalues().unwrap();
            let a = if discrete {
                let rho = eig.iter().map(|x| x.norm()).fold(1e-3, f64::max);
                faer::Scale((0.5 + 0.7 * t) / rho) * &a0
            } else {
                let abscissa = eig.iter().map(|x| x.re).fold(f64::NEG_INFINITY, f64::max);
                // E⁻¹(A − σE) = E⁻¹A − σI.
                &a0 - faer::Scale(abscissa - (-1.0 + 1.5 * t)) * &e
            };
            let b = Mat::from_fn(n, m, |i, j| {
                let x = b[i + j * n];
                x.signum() * (0.2 + 0.8 * x.abs())
            });
            let c = mat(n, n, &c);
            let d = mat(m, m, &d);
            let r = d.transpose() * &d + faer::Scale(0.5) * Mat::<f64>::identity(m, m);
            let s = mat(n, m, &s);
            let r_inv = r.partial_piv_lu().inverse();
            let srs = &s * &r_inv * s.transpose();
            let q = c.transpose() * &c + faer::Scale(0.1) * Mat::<f64>::identity(n, n) + &srs;
            let q = Mat::from_fn(n, n, |i, j| f64::midpoint(q[(i, j)], q[(j, i)]));
            (a, b, q, r, s, e)
        })
}

fn check_solution(
    eq: Equation,
    p: &RiccatiProblem<'_>,
    sol: &RiccatiSolution,
) -> Result<(), TestCaseError> {
    let x = &sol.x;
    prop_assert!(sol.residual <= 1e-10, "residual {:e}", sol.residual);
    let res = match eq {
        Equation::Continuous => p.care_residual(x.as_ref()).unwrap(),
        Equation::Discrete => p.dare_residual(x.as_ref()).unwrap(),
    };
    prop_assert!(res <= 1e-10, "recomputed residual {res:e}");
    prop_assert!((x - x.transpose()).norm_l2() <= 1e-14 * x.norm_l2());
    // The closed loop E⁻¹(A − BL), recomputed from the returned gain.
    let e_inv =
        p.e.map_or_else(|| Mat::identity(x.nrows(), x.nrows()), |e| e.partial_piv_lu().inverse());
    let acl = &e_inv * (p.a - p.b * &sol.g);
    let poles = acl.eigenvalues().unwrap();
    match eq {
        Equation::Continuous => prop_assert!(poles.iter().all(|z| z.re < 0.0)),
        Equation::Discrete => prop_assert!(poles.iter().all(|z| z.norm() < 1.0)),
    }
    prop_assert!(sol.condition_estimate.is_some_and(|k| k.is_finite() && k >= 0.0));
    Ok(())
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn generalized_care_is_solved_and_checked((a, b, q, r, s, e) in well_posed(false)) {
        let p = RiccatiProblem::new(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref())
            .with_cross(s.as_ref())
            .with_descriptor(e.as_ref());
        let sol = solve(Equation::Continuous, &p).unwrap();
        check_solution(Equation::Continuous, &p, &sol)?;
    }

    #[test]
    fn generalized_dare_is_solved_and_checked((a, b, q, r, s, e) in well_posed(true)) {
        let p = RiccatiProblem::new(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref())
            .with_cross(s.as_ref())
            .with_descriptor(e.as_ref());
        let sol = solve(Equation::Discrete, &p).unwrap();
        check_solution(Equation::Discrete, &p, &sol)?;
    }

    /// Without `E` and `S` the generalised solvers agree with the LQ ones.
    #[test]
    fn standard_problems_match_care_and_dare((a, b, q, r, _s, _e) in well_posed(false)) {
        let opts = RiccatiOptions::default();
        let p = RiccatiProblem::new(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref());
        let general = solve_care(&p, &opts).unwrap();
        let lq = control::riccati::care_with(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref(), &opts).unwrap();
        prop_assert!((&general.x - &lq.x).norm_l2() <= 1e-12 * lq.x.norm_l2());
    }

    /// A singular `R` in the DARE: `R = 0` with `B` of full column rank (so `BᵀXB ≻ 0` at
    /// the solution when `X ≻ 0`).
    #[test]
    fn dare_with_zero_r((a, b, q, r, _s, _e) in well_posed(true)) {
        let zero = Mat::<f64>::zeros(r.nrows(), r.ncols());
        let p = RiccatiProblem::new(a.as_ref(), b.as_ref(), q.as_ref(), zero.as_ref());
        match solve(Equation::Discrete, &p) {
            Ok(sol) => check_solution(Equation::Discrete, &p, &sol)?,
            // m > n leaves BᵀXB singular: then refusing is the right answer.
            Err(e) => prop_assert!(b.ncols() > b.nrows(), "{e}"),
        }
    }
}

/// A random similarity `T = I + 0.3 U` hiding the structure of an ill-posed problem.
fn hide(a: &Mat<f64>, b: &Mat<f64>, q: &Mat<f64>, t: &[f64]) -> (Mat<f64>, Mat<f64>, Mat<f64>) {
    let n = a.nrows();
    let t = &Mat::<f64>::identity(n, n) + faer::Scale(0.3 / (n as f64).sqrt()) * mat(n, n, t);
    let t_inv = t.partial_piv_lu().inverse();
    let a = &t * a * &t_inv;
    let b = &t * b;
    let q = t_inv.transpose() * q * &t_inv;
    let q = Mat::from_fn(n, n, |i, j| f64::midpoint(q[(i, j)], q[(j, i)]));
    (a, b, q)
}

fn is_error_not_matrix(result: Result<RiccatiSolution, ControlError>) -> Result<(), TestCaseError> {
    match result {
        Ok(sol) => Err(TestCaseError::fail(format!(
            "ill-posed problem returned a matrix (residual {:e}, poles {:?})",
            sol.residual, sol.l
        ))),
        Err(ControlError::NoStabilisingSolution { .. } | ControlError::NoConvergence { .. }) => {
            Ok(())
        }
        Err(e) => Err(TestCaseError::fail(format!("unexpected error kind: {e}"))),
    }
}

proptest! {
    #![proptest_config(config())]

    /// An unstable (continuous) / outside-the-unit-circle (discrete) mode that `B` cannot
    /// reach: no stabilising solution.
    #[test]
    fn unstabilisable_problems_are_errors(
        n in 2usize..=6,
        lambda in 0.05..2.0f64,
        a in proptest::collection::vec(-1.0..1.0f64, 36),
        b in proptest::collection::vec(-1.0..1.0f64, 6),
        t in proptest::collection::vec(-1.0..1.0f64, 36),
        discrete in any::<bool>(),
    ) {
        // A = [[A₁₁, a₁₂], [0, λ]], B = [b₁; 0].
        let a0 = Mat::from_fn(n, n, |i, j| {
            if i == n - 1 {
                if j == n - 1 { if discrete { 1.0 + lambda } else { lambda } } else { 0.0 }
            } else {
                a[i + j * 6] * if discrete { 0.5 / (n as f64).sqrt() } else { 1.0 }
            }
        });
        let b0 = Mat::from_fn(n, 1, |i, _| if i == n - 1 { 0.0 } else { b[i] });
        let q0 = Mat::<f64>::identity(n, n);
        let (a, b, q) = hide(&a0, &b0, &q0, &t);
        let r = Mat::<f64>::identity(1, 1);
        let p = RiccatiProblem::new(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref());
        let eq = if discrete { Equation::Discrete } else { Equation::Continuous };
        is_error_not_matrix(solve(eq, &p))?;
    }

    /// An unreachable, unweighted oscillator `±iω` (continuous) or rotation on the unit
    /// circle (discrete): the Hamiltonian (pencil) has eigenvalues on the boundary.
    #[test]
    fn boundary_eigenvalues_are_errors(
        omega in 0.1..3.0f64,
        a in proptest::collection::vec(-1.0..1.0f64, 4),
        t in proptest::collection::vec(-1.0..1.0f64, 16),
        discrete in any::<bool>(),
    ) {
        let n = 4;
        let (c, s) = (omega.cos(), omega.sin());
        let a0 = Mat::from_fn(n, n, |i, j| match (i, j) {
            (0 | 1, 0 | 1) => a[i + 2 * j] * 0.3 - if i == j && !discrete { 1.0 } else { 0.0 },
            (2, 3) => if discrete { -s } else { omega },
            (3, 2) => if discrete { s } else { -omega },
            (2, 2) | (3, 3) => if discrete { c } else { 0.0 },
            _ => 0.0,
        });
        let b0 = Mat::from_fn(n, 1, |i, _| if i < 2 { 1.0 } else { 0.0 });
        let q0 = Mat::from_fn(n, n, |i, j| if i == j && i < 2 { 1.0 } else { 0.0 });
        let (a, b, q) = hide(&a0, &b0, &q0, &t);
        let r = Mat::<f64>::identity(1, 1);
        let p = RiccatiProblem::new(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref());
        let eq = if discrete { Equation::Discrete } else { Equation::Continuous };
        is_error_not_matrix(solve(eq, &p))?;
    }
}

fn small() -> (Mat<f64>, Mat<f64>, Mat<f64>, Mat<f64>) {
    (
        faer::mat![[0.0, 1.0], [0.0, 0.0]],
        faer::mat![[0.0], [1.0]],
        Mat::identity(2, 2),
        Mat::identity(1, 1),
    )
}

#[test]
fn invalid_options_are_typed_errors() {
    let (a, b, q, r) = small();
    let p = RiccatiProblem::new(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref());
    let d = RiccatiOptions::default();
    let cases = [
        (RiccatiOptions { residual_tolerance: f64::NAN, ..d }, "residual_tolerance"),
        (RiccatiOptions { residual_tolerance: -1e-10, ..d }, "residual_tolerance"),
        (RiccatiOptions { residual_tolerance: f64::INFINITY, ..d }, "residual_tolerance"),
        (RiccatiOptions { convergence_tolerance: f64::NAN, ..d }, "convergence_tolerance"),
        (RiccatiOptions { convergence_tolerance: -1.0, ..d }, "convergence_tolerance"),
        (RiccatiOptions { stability_margin: f64::NAN, ..d }, "stability_margin"),
        (RiccatiOptions { stability_margin: 1.0, ..d }, "stability_margin"),
        (RiccatiOptions { max_iterations: 0, ..d }, "max_iterations"),
        (RiccatiOptions { max_workspace_bytes: 0, ..d }, "max_workspace_bytes"),
    ];
    for (opts, field) in cases {
        for result in [
            solve_care(&p, &opts),
            solve_dare(&p, &opts),
            control::riccati::care_with(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref(), &opts),
            control::riccati::dare_with(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref(), &opts),
        ] {
            match result {
                Err(ControlError::InvalidParameter { name, .. }) => assert_eq!(name, field),
                other => panic!("{field}: expected InvalidParameter, got {other:?}"),
            }
        }
    }
    assert!(d.validate().is_ok());
    // Zero refinement steps are a valid choice (refinement off).
    let no_refinement = RiccatiOptions { max_refinement_steps: 0, ..d };
    assert!(solve_care(&p, &no_refinement).is_ok());
}

#[test]
fn huge_problems_are_refused_before_allocating() {
    // A 10⁵-state problem as zero-stride views: nothing of size n² exists, and the solver
    // must refuse it from the dimensions alone.
    let n = 100_000;
    let zero = 0.0;
    let a = MatRef::from_repeated_ref(&zero, n, n);
    let b = MatRef::from_repeated_ref(&zero, n, 1);
    let r = Mat::<f64>::identity(1, 1);
    let p = RiccatiProblem::new(a, b, a, r.as_ref());
    for result in
        [solve_care(&p, &RiccatiOptions::default()), solve_dare(&p, &RiccatiOptions::default())]
    {
        match result {
            Err(ControlError::ProblemTooLarge { states, inputs, required_bytes, limit_bytes }) => {
                assert_eq!((states, inputs), (n, 1));
                assert!(required_bytes > limit_bytes);
            }
            other => panic!("expected ProblemTooLarge, got {other:?}"),
        }
    }
    // The bound is an option: a small problem under a tiny bound is refused too.
    let (a, b, q, r) = small();
    let p = RiccatiProblem::new(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref());
    let tiny = RiccatiOptions { max_workspace_bytes: 100, ..RiccatiOptions::default() };
    assert!(matches!(solve_care(&p, &tiny), Err(ControlError::ProblemTooLarge { .. })));
    assert_eq!(control::riccati::workspace_bytes(2, 1), 8 * (32 * 4 + 8 * 2 + 4));
}

#[test]
fn bad_generalized_data_is_rejected() {
    let (a, b, q, r) = small();
    let base = RiccatiProblem::new(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref());
    let opts = RiccatiOptions::default();
    // Singular descriptor.
    let e = faer::mat![[1.0, 1.0], [1.0, 1.0]];
    for result in [
        solve_care(&base.with_descriptor(e.as_ref()), &opts),
        solve_dare(&base.with_descriptor(e.as_ref()), &opts),
    ] {
        assert!(matches!(result, Err(ControlError::SingularDescriptor { .. })), "{result:?}");
    }
    // Wrong shapes of S and E.
    let s = Mat::<f64>::zeros(3, 1);
    assert!(matches!(
        solve_care(&base.with_cross(s.as_ref()), &opts),
        Err(ControlError::DimensionMismatch { name: "S", .. })
    ));
    let e3 = Mat::<f64>::identity(3, 3);
    assert!(matches!(
        solve_dare(&base.with_descriptor(e3.as_ref()), &opts),
        Err(ControlError::DimensionMismatch { name: "E", .. })
    ));
    // Non-finite S and E.
    let s = faer::mat![[0.0], [f64::NAN]];
    assert!(matches!(
        solve_care(&base.with_cross(s.as_ref()), &opts),
        Err(ControlError::NonFinite { name: "S", row: 1, col: 0 })
    ));
    let e = faer::mat![[1.0, 0.0], [0.0, f64::INFINITY]];
    assert!(matches!(
        solve_dare(&base.with_descriptor(e.as_ref()), &opts),
        Err(ControlError::NonFinite { name: "E", .. })
    ));
    // The CARE needs R ≻ 0; a singular DARE R is fine here (X ≻ 0 makes R + BᵀXB ≻ 0).
    let zero = Mat::<f64>::zeros(1, 1);
    let singular_r = RiccatiProblem::new(a.as_ref(), b.as_ref(), q.as_ref(), zero.as_ref());
    assert!(matches!(
        solve_care(&singular_r, &opts),
        Err(ControlError::NotPositiveDefinite { name: "R", .. })
    ));
    assert!(solve_dare(&singular_r, &opts).is_ok());
    // An indefinite R + BᵀXB at the solution is refused: R = −10 with B = 1, X ≈ q.
    let one = faer::mat![[1.0]];
    let half = faer::mat![[0.5]];
    let minus = faer::mat![[-10.0]];
    let p = RiccatiProblem::new(half.as_ref(), one.as_ref(), one.as_ref(), minus.as_ref());
    assert!(solve_dare(&p, &opts).is_err());
}

/// The descriptor form equals the standard form of `(E⁻¹A, E⁻¹B)` with `X = E⁻ᵀX̃E⁻¹`.
#[test]
fn descriptor_matches_transformed_standard_problem() {
    let a = faer::mat![[0.2, 1.0, 0.0], [-0.5, -0.3, 1.0], [0.1, 0.0, 0.4]];
    let b = faer::mat![[0.0, 1.0], [1.0, 0.0], [0.5, 0.5]];
    let q = Mat::<f64>::identity(3, 3);
    let r = faer::mat![[1.0, 0.2], [0.2, 2.0]];
    let e = faer::mat![[2.0, 0.1, 0.0], [0.0, 1.0, 0.3], [0.2, 0.0, 1.5]];
    let e_inv = e.partial_piv_lu().inverse();
    let opts = RiccatiOptions::default();
    for eq in [Equation::Continuous, Equation::Discrete] {
        let general = solve(
            eq,
            &RiccatiProblem::new(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref())
                .with_descriptor(e.as_ref()),
        )
        .unwrap();
        let (ah, bh) = (&e_inv * &a, &e_inv * &b);
        let standard = match eq {
            Equation::Continuous => {
                control::riccati::care_with(ah.as_ref(), bh.as_ref(), q.as_ref(), r.as_ref(), &opts)
            }
            Equation::Discrete => {
                control::riccati::dare_with(ah.as_ref(), bh.as_ref(), q.as_ref(), r.as_ref(), &opts)
            }
        }
        .unwrap();
        let x = e_inv.transpose() * &standard.x * &e_inv;
        assert!((&general.x - &x).norm_l2() <= 1e-12 * x.norm_l2(), "{eq:?}");
        assert!((&general.g - &standard.g).norm_l2() <= 1e-11 * standard.g.norm_l2());
    }
}

/// The fixed-size and warm-started nalgebra paths validate the options too (a NaN
/// residual tolerance must not switch their residual check off).
#[test]
fn static_paths_validate_options() {
    use control::lq::{dlqr_static_with, lqr_static_with, lqr_warm_static};
    use nalgebra::{Matrix2, Vector2};
    let a = Matrix2::new(0.0, 1.0, 0.0, 0.0);
    let b = Vector2::new(0.0, 1.0);
    let q = Matrix2::identity();
    let bad = RiccatiOptions { residual_tolerance: f64::NAN, ..RiccatiOptions::default() };
    let is_invalid = |e: ControlError| {
        matches!(e, ControlError::InvalidParameter { name: "residual_tolerance", .. })
    };
    assert!(is_invalid(lqr_static_with(&a, &b, &q, 1.0, &bad).unwrap_err()));
    assert!(is_invalid(dlqr_static_with(&a, &b, &q, 1.0, &bad).unwrap_err()));
    assert!(is_invalid(lqr_warm_static::<2, 3>(&a, &b, &q, 1.0, &q, &bad).unwrap_err()));
}

proptest! {
    #![proptest_config(config())]

    /// Indefinite `Q = CᵀC + 0.1 I − δI` (and `S`, `E`): a stabilising solution may or may
    /// not exist; the answer is either a checked solution or a typed "no solution" error.
    #[test]
    fn indefinite_q_gives_checked_solution_or_error(
        (a, b, q, r, s, e) in well_posed(false),
        delta in 0.0..3.0f64,
        discrete in any::<bool>(),
    ) {
        let n = q.nrows();
        let q = &q - faer::Scale(delta) * Mat::<f64>::identity(n, n);
        // For the discrete case rescale A to the unit disc's neighbourhood.
        let a = if discrete {
            let rho = a.eigenvalues().unwrap().iter().map(|z| z.norm()).fold(1e-3, f64::max);
            faer::Scale(1.1 / rho) * &a
        } else {
            a
        };
        let p = RiccatiProblem::new(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref())
            .with_cross(s.as_ref())
            .with_descriptor(e.as_ref());
        let eq = if discrete { Equation::Discrete } else { Equation::Continuous };
        match solve(eq, &p) {
            Ok(sol) => check_solution(eq, &p, &sol)?,
            Err(ControlError::NoStabilisingSolution { .. } | ControlError::NoConvergence { .. }) => {}
            Err(e) => prop_assert!(false, "unexpected error kind: {e}"),
        }
    }
}

/// Issue 26's messages: an empty problem says so; a descriptor or cross term scaled beyond
/// double precision names the overflow, not `R` (which is 1 and positive definite).
#[test]
fn empty_and_overflowing_problems_say_why() {
    let opts = RiccatiOptions::default();
    let empty = Mat::<f64>::zeros(0, 0);
    let e = solve_care(
        &RiccatiProblem::new(empty.as_ref(), empty.as_ref(), empty.as_ref(), empty.as_ref()),
        &opts,
    )
    .unwrap_err();
    assert!(matches!(e, ControlError::EmptyProblem { .. }), "{e}");
    assert!(e.to_string().contains("empty"), "{e}");

    let a = Mat::from_fn(2, 2, |i, j| [[0.0, 1.0], [-1.0, -1.0]][i][j]);
    let b = Mat::from_fn(2, 1, |i, _| [0.0, 1.0][i]);
    let q = Mat::<f64>::identity(2, 2);
    let r = Mat::<f64>::identity(1, 1);
    let tiny_e = Mat::<f64>::identity(2, 2) * faer::Scale(1e-200);
    let huge_s = Mat::from_fn(2, 1, |_, _| 1e200);
    let base = RiccatiProblem::new(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref());
    for (problem, cause) in [
        (base.with_descriptor(tiny_e.as_ref()), "descriptor"),
        (base.with_cross(huge_s.as_ref()), "cross term"),
    ] {
        let e = solve_care(&problem, &opts).unwrap_err();
        assert!(matches!(e, ControlError::ReductionOverflow { .. }), "{e}");
        assert!(e.to_string().contains(cause), "{e}");
        assert!(!e.to_string().contains("not positive definite"), "{e}");
    }
}
