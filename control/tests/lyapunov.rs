//! The public Lyapunov / Stein / Sylvester solvers (`control::lyapunov`): closed forms
//! (scalar, diagonal, scaled rotations), the hand-checked 2 × 2 cases, SciPy's test cases
//! (`scipy/linalg/tests/test_solvers.py`) against an independent Kronecker solve, Gramians,
//! the error paths, and seeded proptests (random well-posed problems: residual ≤ 1e-10,
//! exact symmetry, agreement with the Kronecker solve; stable `A` with `Q ⪰ 0`: PSD `X`;
//! equations made singular by construction: an error, never a matrix).
#![allow(clippy::unwrap_used, clippy::cast_precision_loss, clippy::too_many_arguments)]

use control::lyapunov::{
    LyapunovOptions, LyapunovSolution, controllability_gramian, discrete_controllability_gramian,
    discrete_observability_gramian, dlyap_descriptor, dlyap_with, lyap_descriptor, lyap_with,
    observability_gramian, solve_continuous_lyapunov, solve_discrete_lyapunov, solve_stein,
    solve_sylvester, workspace_bytes,
};
use control::{ControlError, MatrixEquation};
use faer::linalg::solvers::Solve;
use faer::{Mat, MatRef, Side};
use proptest::prelude::*;

fn config() -> ProptestConfig {
    ProptestConfig {
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x1a9_0bad),
        ..ProptestConfig::with_cases(64)
    }
}

fn opts() -> LyapunovOptions {
    LyapunovOptions::default()
}

/// Row-major literal.
fn rows<const C: usize>(r: &[[f64; C]]) -> Mat<f64> {
    Mat::from_fn(r.len(), C, |i, j| r[i][j])
}

/// Column-major data.
fn mat(rows: usize, cols: usize, v: &[f64]) -> Mat<f64> {
    Mat::from_fn(rows, cols, |i, j| v[i + j * rows])
}

fn max_abs_diff(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> f64 {
    assert_eq!((a.nrows(), a.ncols()), (b.nrows(), b.ncols()));
    (a - b).norm_max()
}

/// Independent reference: the Kronecker system of `AX + XB = C` (continuous) or
/// `AXB − X = C` (discrete), `(I ⊗ A + Bᵀ ⊗ I) vec X = vec C` or `(Bᵀ ⊗ A − I) vec X = vec C`.
fn kronecker(
    discrete: bool,
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
) -> Mat<f64> {
    let (n, m) = (a.nrows(), b.nrows());
    let k = Mat::from_fn(n * m, n * m, |row, col| {
        let (i, j) = (row % n, row / n);
        let (ii, jj) = (col % n, col / n);
        if discrete {
            b[(jj, j)] * a[(i, ii)] - if row == col { 1.0 } else { 0.0 }
        } else {
            (if j == jj { a[(i, ii)] } else { 0.0 }) + if i == ii { b[(jj, j)] } else { 0.0 }
        }
    });
    let rhs = Mat::from_fn(n * m, 1, |row, _| c[(row % n, row / n)]);
    let v = k.partial_piv_lu().solve(&rhs);
    Mat::from_fn(n, m, |i, j| v[(i + j * n, 0)])
}

/// `‖AX + XAᵀ + Q‖_F / (2‖A‖‖X‖ + ‖Q‖)`, computed here rather than by the crate.
fn lyap_residual(a: MatRef<'_, f64>, x: MatRef<'_, f64>, q: MatRef<'_, f64>) -> f64 {
    let r = a * x + x * a.transpose() + q;
    r.norm_l2() / (2.0 * a.norm_l2() * x.norm_l2() + q.norm_l2())
}

/// `‖AXAᵀ − X + Q‖_F / (‖A‖²‖X‖ + ‖X‖ + ‖Q‖)`.
fn dlyap_residual(a: MatRef<'_, f64>, x: MatRef<'_, f64>, q: MatRef<'_, f64>) -> f64 {
    let r = a * x * a.transpose() - x + q;
    let an = a.norm_l2();
    r.norm_l2() / (an * an * x.norm_l2() + x.norm_l2() + q.norm_l2())
}

fn is_exactly_symmetric(x: MatRef<'_, f64>) -> bool {
    (0..x.nrows()).all(|i| (0..x.ncols()).all(|j| x[(i, j)] == x[(j, i)]))
}

fn min_eigenvalue(x: MatRef<'_, f64>) -> f64 {
    x.self_adjoint_eigenvalues(Side::Lower).unwrap().into_iter().fold(f64::INFINITY, f64::min)
}

fn singular_equation(result: &Result<LyapunovSolution, ControlError>) -> Option<MatrixEquation> {
    match result {
        Err(ControlError::SingularMatrixEquation { equation, .. }) => Some(*equation),
        _ => None,
    }
}

// ----------------------------------------------------------------------------------------
// Closed forms
// ----------------------------------------------------------------------------------------

#[test]
fn scalar_closed_forms() {
    // 2ax + q = 0: x = −q/(2a), for stable and unstable a.
    for (a, q) in [(-2.0, 3.0), (2.0, 3.0), (-0.5, -1.0), (1e-3, 1.0)] {
        let (am, qm) = (rows(&[[a]]), rows(&[[q]]));
        let x = lyap_with(am.as_ref(), qm.as_ref(), &opts()).unwrap();
        assert!((x.x[(0, 0)] + q / (2.0 * a)).abs() <= 1e-15 * (q / a).abs());
        assert_eq!(x.equation, MatrixEquation::ContinuousLyapunov);
        // SciPy's sign: 2ax = q.
        let s = solve_continuous_lyapunov(am.as_ref(), qm.as_ref(), &opts()).unwrap();
        assert!((s.x[(0, 0)] - q / (2.0 * a)).abs() <= 1e-15 * (q / a).abs());
        // a²x − x + q = 0: x = q/(1 − a²).
        let d = dlyap_with(am.as_ref(), qm.as_ref(), &opts()).unwrap();
        let expected = q / (1.0 - a * a);
        assert!((d.x[(0, 0)] - expected).abs() <= 1e-14 * expected.abs());
        assert_eq!(d.equation, MatrixEquation::DiscreteLyapunov);
    }
}

#[test]
fn diagonal_closed_forms_with_nonsymmetric_q() {
    // x_ij = −q_ij/(a_i + a_j) and q_ij/(1 − a_i a_j); general signs, Q not symmetric.
    let d = [-3.0, 0.5, 2.5, -0.25];
    let a = Mat::from_fn(4, 4, |i, j| if i == j { d[i] } else { 0.0 });
    let q = Mat::from_fn(4, 4, |i, j| 1.0 + i as f64 - 0.7 * j as f64);
    let x = lyap_with(a.as_ref(), q.as_ref(), &opts()).unwrap();
    let xd = dlyap_with(a.as_ref(), q.as_ref(), &opts()).unwrap();
    for i in 0..4 {
        for j in 0..4 {
            let e = -q[(i, j)] / (d[i] + d[j]);
            assert!((x.x[(i, j)] - e).abs() <= 1e-14 * e.abs().max(1.0), "({i}, {j})");
            let e = q[(i, j)] / (1.0 - d[i] * d[j]);
            assert!((xd.x[(i, j)] - e).abs() <= 1e-14 * e.abs().max(1.0), "({i}, {j})");
        }
    }
}

#[test]
fn scaled_rotations_give_multiples_of_identity() {
    // A = [[σ, ω], [−ω, σ]] (eigenvalues σ ± iω, one 2 × 2 Schur block): A + Aᵀ = 2σI, so
    // AX + XAᵀ + I = 0 has X = −I/(2σ); A = r·rotation has AAᵀ = r²I, so X = I/(1 − r²).
    for (sigma, omega) in [(-0.5, 3.0), (0.25, -1.0), (-2.0, 0.1)] {
        let a = rows(&[[sigma, omega], [-omega, sigma]]);
        let i2 = Mat::<f64>::identity(2, 2);
        let x = lyap_with(a.as_ref(), i2.as_ref(), &opts()).unwrap();
        assert!(max_abs_diff(x.x.as_ref(), (&i2 * faer::Scale(-0.5 / sigma)).as_ref()) < 1e-14);
        assert!(is_exactly_symmetric(x.x.as_ref()));
    }
    for (r, theta) in [(0.9_f64, 0.3_f64), (1.5, 2.0), (0.1, -1.0)] {
        let a = rows(&[[r * theta.cos(), -r * theta.sin()], [r * theta.sin(), r * theta.cos()]]);
        let i2 = Mat::<f64>::identity(2, 2);
        let x = dlyap_with(a.as_ref(), i2.as_ref(), &opts()).unwrap();
        let expected = &i2 * faer::Scale(1.0 / (1.0 - r * r));
        assert!(max_abs_diff(x.x.as_ref(), expected.as_ref()) < 1e-13);
    }
}

#[test]
fn hand_checked_two_by_two() {
    // A = [[0.5, 1], [−1, −1]] (eigenvalues −0.25 ± 0.66i), Q = diag(2, 0.5):
    // X = [[7, −4.5], [−4.5, 4.75]] (AX = [[−1, 2.5], [−2.5, −0.25]], AX + (AX)ᵀ = −Q).
    let a = rows(&[[0.5, 1.0], [-1.0, -1.0]]);
    let q = rows(&[[2.0, 0.0], [0.0, 0.5]]);
    let x = lyap_with(a.as_ref(), q.as_ref(), &opts()).unwrap();
    let expected = rows(&[[7.0, -4.5], [-4.5, 4.75]]);
    assert!(max_abs_diff(x.x.as_ref(), expected.as_ref()) < 1e-13);
    assert!(x.residual < 1e-15);
    // Unstable A = [[3, 4], [5, 6]], Q = [[1, 1], [1, 2]]: X = [[0.5, −0.5], [−0.5, 0.25]]
    // (AX = [[−0.5, −0.5], [−0.5, −1]]).
    let a = rows(&[[3.0, 4.0], [5.0, 6.0]]);
    let q = rows(&[[1.0, 1.0], [1.0, 2.0]]);
    let x = lyap_with(a.as_ref(), q.as_ref(), &opts()).unwrap();
    let expected = rows(&[[0.5, -0.5], [-0.5, 0.25]]);
    assert!(max_abs_diff(x.x.as_ref(), expected.as_ref()) < 1e-13);
    assert!(is_exactly_symmetric(x.x.as_ref()));
}

#[test]
fn sylvester_closed_forms() {
    // 4x + xB = c, B = [[2, 1], [2, 1]], c = [3, 2]: 6x₁ + 2x₂ = 3, x₁ + 5x₂ = 2.
    let s = solve_sylvester(
        rows(&[[4.0]]).as_ref(),
        rows(&[[2.0, 1.0], [2.0, 1.0]]).as_ref(),
        rows(&[[3.0, 2.0]]).as_ref(),
        &opts(),
    )
    .unwrap();
    assert!((s.x[(0, 0)] - 11.0 / 28.0).abs() < 1e-15);
    assert!((s.x[(0, 1)] - 9.0 / 28.0).abs() < 1e-15);
    assert_eq!(s.equation, MatrixEquation::Sylvester);
    // SciPy's trivial case: A = I₂, B = [1], C = [2, 2]ᵀ: X = [1, 1]ᵀ.
    let s = solve_sylvester(
        Mat::<f64>::identity(2, 2).as_ref(),
        rows(&[[1.0]]).as_ref(),
        rows(&[[2.0], [2.0]]).as_ref(),
        &opts(),
    )
    .unwrap();
    assert!(max_abs_diff(s.x.as_ref(), rows(&[[1.0], [1.0]]).as_ref()) < 1e-15);
    // Diagonal: x_ij = c_ij/(a_i + b_j); Stein: x_ij = c_ij/(1 − a_i b_j).
    let (da, db) = ([1.0, -3.0, 0.5], [2.5, 0.25]);
    let a = Mat::from_fn(3, 3, |i, j| if i == j { da[i] } else { 0.0 });
    let b = Mat::from_fn(2, 2, |i, j| if i == j { db[i] } else { 0.0 });
    let c = Mat::from_fn(3, 2, |i, j| (i + 2 * j) as f64 - 1.5);
    let s = solve_sylvester(a.as_ref(), b.as_ref(), c.as_ref(), &opts()).unwrap();
    let st = solve_stein(a.as_ref(), b.as_ref(), c.as_ref(), &opts()).unwrap();
    for i in 0..3 {
        for j in 0..2 {
            assert!((s.x[(i, j)] - c[(i, j)] / (da[i] + db[j])).abs() < 1e-15);
            assert!((st.x[(i, j)] - c[(i, j)] / (1.0 - da[i] * db[j])).abs() < 1e-14);
        }
    }
    assert_eq!(st.equation, MatrixEquation::Stein);
}

// ----------------------------------------------------------------------------------------
// SciPy's test cases (scipy/linalg/tests/test_solvers.py, real ones), against the
// Kronecker reference and with an independently computed residual.
// ----------------------------------------------------------------------------------------

/// `TestSolveLyapunov.cases` with real data (the complex ones have no real counterpart).
fn scipy_lyapunov_cases() -> Vec<(Mat<f64>, Mat<f64>)> {
    let companion = Mat::from_fn(11, 11, |i, j| {
        if i == 0 {
            0.1 - 0.009 * j as f64
        } else if i == j + 1 {
            1.0
        } else {
            0.0
        }
    });
    vec![
        (rows(&[[1.0, 2.0], [3.0, 4.0]]), rows(&[[9.0, 10.0], [11.0, 12.0]])),
        // Kitagawa 1977.
        (
            rows(&[
                [3.0, 9.0, 5.0, 1.0, 4.0],
                [1.0, 2.0, 3.0, 8.0, 4.0],
                [4.0, 6.0, 6.0, 6.0, 3.0],
                [1.0, 5.0, 2.0, 0.0, 7.0],
                [5.0, 3.0, 3.0, 1.0, 5.0],
            ]),
            rows(&[
                [2.0, 4.0, 1.0, 0.0, 1.0],
                [4.0, 1.0, 0.0, 2.0, 0.0],
                [1.0, 0.0, 3.0, 0.0, 3.0],
                [0.0, 2.0, 0.0, 1.0, 0.0],
                [1.0, 0.0, 3.0, 0.0, 4.0],
            ]),
        ),
        // Companion matrix, Q = I.
        (companion, Mat::identity(11, 11)),
        // gh-4176: Q = [0, 3]ᵀ[0, 3].
        (rows(&[[0.0, 1.0], [-0.5, -1.0]]), rows(&[[0.0, 0.0], [0.0, 9.0]])),
    ]
}

#[test]
fn scipy_lyapunov_cases_continuous_and_discrete() {
    for (k, (a, q)) in scipy_lyapunov_cases().into_iter().enumerate() {
        let n = a.nrows();
        // SciPy's check: AX + XAᵀ = Q.
        let x = solve_continuous_lyapunov(a.as_ref(), q.as_ref(), &opts()).unwrap();
        let r = &a * &x.x + &x.x * a.transpose() - &q;
        assert!(r.norm_max() < 1e-10 * q.norm_max(), "case {k}: {}", r.norm_max());
        let reference = kronecker(false, a.as_ref(), a.transpose(), q.as_ref());
        let scale = reference.norm_max();
        assert!(max_abs_diff(x.x.as_ref(), reference.as_ref()) < 1e-11 * scale, "case {k}");
        assert!(x.residual < 1e-13, "case {k}: {:e}", x.residual);
        // And MATLAB's sign gives the negative.
        let xl = lyap_with(a.as_ref(), q.as_ref(), &opts()).unwrap();
        assert!(max_abs_diff(xl.x.as_ref(), (&x.x * faer::Scale(-1.0)).as_ref()) < 1e-12 * scale);
        // SciPy's discrete check: AXAᵀ − X = −Q.
        let d = solve_discrete_lyapunov(a.as_ref(), q.as_ref(), &opts()).unwrap();
        assert!(dlyap_residual(a.as_ref(), d.x.as_ref(), q.as_ref()) < 1e-13, "case {k}");
        let reference =
            kronecker(true, a.as_ref(), a.transpose(), (&q * faer::Scale(-1.0)).as_ref());
        let scale = reference.norm_max();
        assert!(max_abs_diff(d.x.as_ref(), reference.as_ref()) < 1e-10 * scale, "case {k}");
        let same = dlyap_with(a.as_ref(), q.as_ref(), &opts()).unwrap();
        assert_eq!(same.x, d.x);
        if k >= 1 {
            assert!(is_exactly_symmetric(x.x.as_ref()) && is_exactly_symmetric(d.x.as_ref()));
        }
        assert_eq!(x.x.nrows(), n);
    }
}

#[test]
fn scipy_sylvester_cases() {
    let cases = [
        (
            rows(&[[1.0, 2.0], [0.0, 4.0]]),
            rows(&[[5.0, 6.0], [0.0, 8.0]]),
            rows(&[[9.0, 10.0], [11.0, 12.0]]),
        ),
        // Non-trivial 2 × 2 blocks in both quasi-triangular forms.
        (
            rows(&[
                [1.0, 0.0, 0.0, 0.0],
                [0.0, 1.0, 2.0, 0.0],
                [0.0, 0.0, 3.0, -4.0],
                [0.0, 0.0, 2.0, 5.0],
            ]),
            rows(&[
                [2.0, 0.0, 0.0, 1.0],
                [0.0, 1.0, 0.0, 0.0],
                [0.0, 0.0, 1.0, -1.0],
                [0.0, 0.0, 1.0, 1.0],
            ]),
            Mat::identity(4, 4),
        ),
        // Not square.
        (
            rows(&[[8.0, 1.0, 6.0], [3.0, 5.0, 7.0], [4.0, 9.0, 2.0]]),
            rows(&[[2.0, 3.0], [4.0, 5.0]]),
            rows(&[[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]]),
        ),
    ];
    for (k, (a, b, c)) in cases.iter().enumerate() {
        let x = solve_sylvester(a.as_ref(), b.as_ref(), c.as_ref(), &opts()).unwrap();
        let r = a * &x.x + &x.x * b - c;
        assert!(r.norm_max() < 1e-12 * c.norm_max(), "case {k}");
        let reference = kronecker(false, a.as_ref(), b.as_ref(), c.as_ref());
        assert!(max_abs_diff(x.x.as_ref(), reference.as_ref()) < 1e-12 * reference.norm_max());
        // The discrete counterpart AXB − X + C = 0 on the same data; singular for the
        // second case (both A and B have the eigenvalue 1).
        let s = solve_stein(a.as_ref(), b.as_ref(), c.as_ref(), &opts());
        if k == 1 {
            assert_eq!(singular_equation(&s), Some(MatrixEquation::Stein));
            continue;
        }
        let s = s.unwrap();
        let reference = kronecker(true, a.as_ref(), b.as_ref(), (c * faer::Scale(-1.0)).as_ref());
        assert!(max_abs_diff(s.x.as_ref(), reference.as_ref()) < 1e-11 * reference.norm_max());
        assert!(s.residual < 1e-13 && x.residual < 1e-13);
    }
}

#[test]
fn empty_problems() {
    let e = Mat::<f64>::zeros(0, 0);
    let x = lyap_with(e.as_ref(), e.as_ref(), &opts()).unwrap();
    assert_eq!((x.x.nrows(), x.x.ncols()), (0, 0));
    assert_eq!(x.residual, 0.0);
    let x = dlyap_with(e.as_ref(), e.as_ref(), &opts()).unwrap();
    assert_eq!((x.x.nrows(), x.x.ncols()), (0, 0));
    // SciPy: A 0 × 0, B 2 × 2, C 0 × 2 and the transpose.
    let b = Mat::<f64>::identity(2, 2);
    let x = solve_sylvester(e.as_ref(), b.as_ref(), Mat::zeros(0, 2).as_ref(), &opts()).unwrap();
    assert_eq!((x.x.nrows(), x.x.ncols()), (0, 2));
    let x = solve_sylvester(b.as_ref(), e.as_ref(), Mat::zeros(2, 0).as_ref(), &opts()).unwrap();
    assert_eq!((x.x.nrows(), x.x.ncols()), (2, 0));
}

#[test]
fn cyclic_permutation_and_other_hard_schur_inputs() {
    // The cyclic permutation (eigenvalues the cube roots of unity) stalls Francis QR
    // without exceptional shifts; the continuous equation is well posed (λᵢ + λⱼ ≠ 0).
    for n in [3, 4, 5, 8] {
        let p = Mat::from_fn(n, n, |i, j| if i == (j + 1) % n { 1.0 } else { 0.0 });
        let q = Mat::from_fn(n, n, |i, j| 1.0 / (1.0 + i as f64 + j as f64));
        match lyap_with(p.as_ref(), q.as_ref(), &opts()) {
            Ok(x) => {
                assert!(lyap_residual(p.as_ref(), x.x.as_ref(), q.as_ref()) < 1e-12, "n = {n}");
                let reference =
                    kronecker(false, p.as_ref(), p.transpose(), (&q * faer::Scale(-1.0)).as_ref());
                assert!(
                    max_abs_diff(x.x.as_ref(), reference.as_ref()) < 1e-10 * reference.norm_max()
                );
            }
            // Even n: −1 is an eigenvalue with 1, so the equation is singular.
            Err(e) => {
                assert!(n % 2 == 0, "n = {n}: {e}");
                assert!(matches!(e, ControlError::SingularMatrixEquation { .. }), "{e}");
            }
        }
    }
    // Jordan block (defective), stable: A = −I + N.
    let a = Mat::from_fn(6, 6, |i, j| {
        if i == j {
            -1.0
        } else if j == i + 1 {
            1.0
        } else {
            0.0
        }
    });
    let q = Mat::<f64>::identity(6, 6);
    let x = lyap_with(a.as_ref(), q.as_ref(), &opts()).unwrap();
    assert!(lyap_residual(a.as_ref(), x.x.as_ref(), q.as_ref()) < 1e-14);
    assert!(min_eigenvalue(x.x.as_ref()) > 0.0);
}

/// A deterministic pseudo-random n × m matrix in [−1, 1] (64-bit LCG).
fn lcg_matrix(n: usize, m: usize, seed: u64) -> Mat<f64> {
    let mut state = seed;
    Mat::from_fn(n, m, |_, _| {
        state =
            state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    })
}

#[test]
fn larger_general_problems() {
    // Dense A with unstable modes, many 2 × 2 Schur blocks; symmetric and general Q.
    for (n, seed) in [(60, 1u64), (120, 2)] {
        let a = lcg_matrix(n, n, seed);
        let g = lcg_matrix(n, n, seed + 100);
        let q = &g + g.transpose();
        let x = lyap_with(a.as_ref(), q.as_ref(), &opts()).unwrap();
        assert!(lyap_residual(a.as_ref(), x.x.as_ref(), q.as_ref()) < 1e-13, "n = {n}");
        assert!(is_exactly_symmetric(x.x.as_ref()));
        let x = lyap_with(a.as_ref(), g.as_ref(), &opts()).unwrap();
        assert!(lyap_residual(a.as_ref(), x.x.as_ref(), g.as_ref()) < 1e-13, "n = {n}");
        let ad = &a * faer::Scale(1.2 / (n as f64).sqrt());
        let x = dlyap_with(ad.as_ref(), q.as_ref(), &opts()).unwrap();
        assert!(dlyap_residual(ad.as_ref(), x.x.as_ref(), q.as_ref()) < 1e-13, "n = {n}");
        assert!(is_exactly_symmetric(x.x.as_ref()));
    }
    // Sylvester / Stein with different orders.
    let (a, b, c) = (lcg_matrix(40, 40, 7), lcg_matrix(25, 25, 8), lcg_matrix(40, 25, 9));
    let x = solve_sylvester(a.as_ref(), b.as_ref(), c.as_ref(), &opts()).unwrap();
    let r = &a * &x.x + &x.x * &b - &c;
    assert!(r.norm_l2() < 1e-13 * ((a.norm_l2() + b.norm_l2()) * x.x.norm_l2() + c.norm_l2()));
    let (a4, b4) = (&a * faer::Scale(0.25), &b * faer::Scale(0.3));
    let x = solve_stein(a4.as_ref(), b4.as_ref(), c.as_ref(), &opts()).unwrap();
    let r = &a4 * &x.x * &b4 - &x.x + &c;
    assert!(r.norm_l2() < 1e-13 * (x.x.norm_l2() + c.norm_l2()));
}

#[test]
fn extreme_scales() {
    // lyap_with(cA, Q) = X/c and lyap_with(A, cQ) = cX: no overflow of the norms' squares.
    let a = rows(&[[0.5, 1.0, 0.0], [-1.0, -1.0, 2.0], [0.0, 0.3, -2.0]]);
    let q = rows(&[[2.0, 0.1, 0.0], [0.1, 0.5, 0.0], [0.0, 0.0, 1.0]]);
    let x = lyap_with(a.as_ref(), q.as_ref(), &opts()).unwrap();
    for c in [1e200, 1e-200, 1e150, 1e-150] {
        let ac = &a * faer::Scale(c);
        let xc = lyap_with(ac.as_ref(), q.as_ref(), &opts()).unwrap();
        let expected = &x.x * faer::Scale(1.0 / c);
        assert!(
            max_abs_diff(xc.x.as_ref(), expected.as_ref()) < 1e-13 * expected.norm_max(),
            "c = {c:e}"
        );
        assert!(
            xc.residual < 1e-14 && (xc.eigenvalue_gap - x.eigenvalue_gap).abs() < 1e-12,
            "{c:e}: {:e} {:e} {:e}",
            xc.residual,
            xc.eigenvalue_gap,
            x.eigenvalue_gap
        );
        let qc = &q * faer::Scale(c);
        let xq = lyap_with(a.as_ref(), qc.as_ref(), &opts()).unwrap();
        let expected = &x.x * faer::Scale(c);
        assert!(
            max_abs_diff(xq.x.as_ref(), expected.as_ref()) < 1e-13 * expected.norm_max(),
            "c = {c:e}"
        );
    }
}

// ----------------------------------------------------------------------------------------
// Gramians
// ----------------------------------------------------------------------------------------

#[test]
fn gramians() {
    // Scalar: ẋ = ax + bu: W = −b²/(2a); xₖ₊₁ = axₖ + buₖ: W = b²/(1 − a²).
    let w = controllability_gramian(rows(&[[-2.0]]).as_ref(), rows(&[[3.0]]).as_ref(), &opts());
    assert!((w.unwrap().x[(0, 0)] - 2.25).abs() < 1e-15);
    let w =
        discrete_controllability_gramian(rows(&[[0.5]]).as_ref(), rows(&[[1.0]]).as_ref(), &opts());
    assert!((w.unwrap().x[(0, 0)] - 4.0 / 3.0).abs() < 1e-15);
    // A damped oscillator, two inputs / outputs: the Gramians are lyap_with(A, BBᵀ) and
    // lyap_with(Aᵀ, CᵀC), PSD, and duality Wo(A, C) = Wc(Aᵀ, Cᵀ).
    let a = rows(&[[0.0, 1.0, 0.0], [-2.0, -0.3, 1.0], [0.0, 0.0, -1.5]]);
    let b = rows(&[[0.0, 1.0], [1.0, 0.0], [0.5, 1.0]]);
    let c = rows(&[[1.0, 0.0, 0.0], [0.0, 0.0, 2.0]]);
    let wc = controllability_gramian(a.as_ref(), b.as_ref(), &opts()).unwrap();
    let bbt = &b * b.transpose();
    assert!(
        max_abs_diff(
            wc.x.as_ref(),
            lyap_with(a.as_ref(), bbt.as_ref(), &opts()).unwrap().x.as_ref()
        ) < 1e-15
    );
    assert!(lyap_residual(a.as_ref(), wc.x.as_ref(), bbt.as_ref()) < 1e-14);
    assert!(min_eigenvalue(wc.x.as_ref()) > 0.0 && is_exactly_symmetric(wc.x.as_ref()));
    let wo = observability_gramian(a.as_ref(), c.as_ref(), &opts()).unwrap();
    let dual = controllability_gramian(a.transpose(), c.transpose(), &opts()).unwrap();
    assert!(max_abs_diff(wo.x.as_ref(), dual.x.as_ref()) < 1e-14 * wo.x.norm_max());
    let ctc = c.transpose() * &c;
    assert!(lyap_residual(a.transpose(), wo.x.as_ref(), ctc.as_ref()) < 1e-14);
    // Discrete: the same system scaled into the unit disc.
    let ad = &a * faer::Scale(0.3);
    let wd = discrete_controllability_gramian(ad.as_ref(), b.as_ref(), &opts()).unwrap();
    assert!(dlyap_residual(ad.as_ref(), wd.x.as_ref(), bbt.as_ref()) < 1e-14);
    let wdo = discrete_observability_gramian(ad.as_ref(), c.as_ref(), &opts()).unwrap();
    assert!(dlyap_residual(ad.transpose(), wdo.x.as_ref(), ctc.as_ref()) < 1e-14);
    // Unstable systems have no Gramian (while lyap / dlyap still solve the equation).
    let unstable = rows(&[[0.5, 1.0], [0.0, -1.0]]);
    let b2 = rows(&[[1.0], [1.0]]);
    let err = controllability_gramian(unstable.as_ref(), b2.as_ref(), &opts()).unwrap_err();
    assert!(
        matches!(err, ControlError::NotStable { name: "A", equation: MatrixEquation::ContinuousLyapunov, spectral_bound } if (spectral_bound - 0.5).abs() < 1e-15),
        "{err}"
    );
    let big = &unstable * faer::Scale(3.0);
    let err = discrete_controllability_gramian(big.as_ref(), b2.as_ref(), &opts()).unwrap_err();
    assert!(
        matches!(err, ControlError::NotStable { spectral_bound, .. } if (spectral_bound - 3.0).abs() < 1e-14),
        "{err}"
    );
    // Eigenvalues on the boundary (±i, or a zero mode; e^{±iθ} in discrete time) make the
    // equation singular; the Gramian reports the instability.
    for a in [rows(&[[0.0, 1.0], [-1.0, 0.0]]), rows(&[[0.0, 1.0], [0.0, -1.0]])] {
        let err = controllability_gramian(a.as_ref(), b2.as_ref(), &opts()).unwrap_err();
        assert!(
            matches!(err, ControlError::NotStable { spectral_bound, .. } if spectral_bound.abs() < 1e-14),
            "{err}"
        );
        let err = observability_gramian(a.as_ref(), b2.transpose(), &opts()).unwrap_err();
        assert!(matches!(err, ControlError::NotStable { .. }), "{err}");
    }
    let rot = rows(&[[0.6, -0.8], [0.8, 0.6]]);
    let err = discrete_controllability_gramian(rot.as_ref(), b2.as_ref(), &opts()).unwrap_err();
    assert!(
        matches!(err, ControlError::NotStable { spectral_bound, .. } if (spectral_bound - 1.0).abs() < 1e-14),
        "{err}"
    );
    // Shapes: B needs n rows, C n columns.
    let err = controllability_gramian(a.as_ref(), c.as_ref(), &opts()).unwrap_err();
    assert!(matches!(err, ControlError::DimensionMismatch { name: "B", .. }), "{err}");
    let err = observability_gramian(a.as_ref(), b.as_ref(), &opts()).unwrap_err();
    assert!(matches!(err, ControlError::DimensionMismatch { name: "C", .. }), "{err}");
}

// ----------------------------------------------------------------------------------------
// Errors
// ----------------------------------------------------------------------------------------

#[test]
fn shape_finiteness_options_and_size_errors() {
    let sq = Mat::<f64>::identity(3, 3);
    let nsq = Mat::<f64>::zeros(3, 2);
    let err = lyap_with(nsq.as_ref(), sq.as_ref(), &opts()).unwrap_err();
    assert!(matches!(err, ControlError::DimensionMismatch { name: "A", .. }), "{err}");
    let err = lyap_with(sq.as_ref(), nsq.as_ref(), &opts()).unwrap_err();
    assert!(matches!(err, ControlError::DimensionMismatch { name: "Q", .. }), "{err}");
    let err = dlyap_with(sq.as_ref(), Mat::<f64>::identity(2, 2).as_ref(), &opts()).unwrap_err();
    assert!(matches!(err, ControlError::DimensionMismatch { name: "Q", expected_rows: 3, .. }));
    let err = solve_sylvester(sq.as_ref(), nsq.as_ref(), nsq.as_ref(), &opts()).unwrap_err();
    assert!(matches!(err, ControlError::DimensionMismatch { name: "B", .. }), "{err}");
    let b2 = Mat::<f64>::identity(2, 2);
    let err = solve_stein(sq.as_ref(), b2.as_ref(), sq.as_ref(), &opts()).unwrap_err();
    assert!(matches!(err, ControlError::DimensionMismatch { name: "C", .. }), "{err}");

    let mut bad = Mat::<f64>::identity(3, 3);
    bad[(1, 2)] = f64::NAN;
    let err = lyap_with(bad.as_ref(), sq.as_ref(), &opts()).unwrap_err();
    assert_eq!(err, ControlError::NonFinite { name: "A", row: 1, col: 2 });
    bad[(1, 2)] = f64::INFINITY;
    let err = dlyap_with(sq.as_ref(), bad.as_ref(), &opts()).unwrap_err();
    assert_eq!(err, ControlError::NonFinite { name: "Q", row: 1, col: 2 });
    let err = solve_sylvester(sq.as_ref(), bad.as_ref(), sq.as_ref(), &opts()).unwrap_err();
    assert_eq!(err, ControlError::NonFinite { name: "B", row: 1, col: 2 });

    for (singularity_tolerance, residual_tolerance) in
        [(f64::NAN, 1e-10), (-1.0, 1e-10), (1e-10, f64::INFINITY), (1e-10, 1.0)]
    {
        let o = LyapunovOptions { singularity_tolerance, residual_tolerance, ..opts() };
        let err = lyap_with(sq.as_ref(), sq.as_ref(), &o).unwrap_err();
        assert!(matches!(err, ControlError::InvalidParameter { .. }), "{err}");
    }

    // The size check comes before any allocation: a 100 000-state problem is refused
    // from its dimensions alone (the views below are zero-stride, not allocated).
    let huge_n = 100_000;
    let zero = 0.0_f64;
    let huge = faer::MatRef::from_repeated_ref(&zero, huge_n, huge_n);
    let err = lyap_with(huge, huge, &opts()).unwrap_err();
    assert_eq!(
        err,
        ControlError::MatrixEquationTooLarge {
            equation: MatrixEquation::ContinuousLyapunov,
            rows: huge_n,
            cols: huge_n,
            required_bytes: workspace_bytes(huge_n, huge_n),
            limit_bytes: 1 << 30,
        }
    );
    let small = LyapunovOptions { max_workspace_bytes: 500, ..opts() };
    let err = dlyap_with(sq.as_ref(), sq.as_ref(), &small).unwrap_err();
    assert!(matches!(err, ControlError::MatrixEquationTooLarge { rows: 3, cols: 3, .. }));
    assert_eq!(workspace_bytes(3, 3), 8 * (27 + 27 + 54));
    assert_eq!(workspace_bytes(usize::MAX, usize::MAX), usize::MAX);
}

#[test]
fn singular_equations_are_refused() {
    let c = MatrixEquation::ContinuousLyapunov;
    let d = MatrixEquation::DiscreteLyapunov;
    let i2 = Mat::<f64>::identity(2, 2);
    // λ₁ + λ₂ = 0.
    let a = rows(&[[1.0, 5.0], [0.0, -1.0]]);
    assert_eq!(singular_equation(&lyap_with(a.as_ref(), i2.as_ref(), &opts())), Some(c));
    assert_eq!(
        singular_equation(&solve_continuous_lyapunov(a.as_ref(), i2.as_ref(), &opts())),
        Some(c)
    );
    // A zero eigenvalue: 0 + 0 = 0; the zero matrix.
    let a = rows(&[[0.0, 1.0], [0.0, -3.0]]);
    assert_eq!(singular_equation(&lyap_with(a.as_ref(), i2.as_ref(), &opts())), Some(c));
    let z = Mat::<f64>::zeros(2, 2);
    assert_eq!(singular_equation(&lyap_with(z.as_ref(), i2.as_ref(), &opts())), Some(c));
    // Eigenvalues ±iω (λ + λ̄ = 0).
    let a = rows(&[[0.0, 2.0], [-2.0, 0.0]]);
    assert_eq!(singular_equation(&lyap_with(a.as_ref(), i2.as_ref(), &opts())), Some(c));
    // Discrete: λ₁λ₂ = 1, |λ| = 1, A = I.
    let a = rows(&[[2.0, 1.0], [0.0, 0.5]]);
    assert_eq!(singular_equation(&dlyap_with(a.as_ref(), i2.as_ref(), &opts())), Some(d));
    let a = rows(&[[0.6, -0.8], [0.8, 0.6]]);
    assert_eq!(singular_equation(&dlyap_with(a.as_ref(), i2.as_ref(), &opts())), Some(d));
    assert_eq!(singular_equation(&dlyap_with(i2.as_ref(), i2.as_ref(), &opts())), Some(d));
    // Sylvester with B = −A and Stein with B = A⁻¹.
    let a = rows(&[[1.0, 2.0], [0.5, 3.0]]);
    let minus_a = &a * faer::Scale(-1.0);
    let r = solve_sylvester(a.as_ref(), minus_a.as_ref(), i2.as_ref(), &opts());
    assert_eq!(singular_equation(&r), Some(MatrixEquation::Sylvester));
    let inv = rows(&[[3.0, -2.0], [-0.5, 1.0]]) * faer::Scale(0.5);
    let r = solve_stein(a.as_ref(), inv.as_ref(), i2.as_ref(), &opts());
    assert_eq!(singular_equation(&r), Some(MatrixEquation::Stein));
    // Nearly singular relative to the scale: λ = 1e6 and −1e6 + 1e-6.
    let a = rows(&[[1e6, 1.0], [0.0, -1e6 + 1e-6]]);
    assert_eq!(singular_equation(&lyap_with(a.as_ref(), i2.as_ref(), &opts())), Some(c));
    // The same is solvable once the tolerance allows it.
    let loose =
        LyapunovOptions { singularity_tolerance: 1e-14, residual_tolerance: 1e-8, ..opts() };
    let a = rows(&[[1e3, 1.0], [0.0, -1e3 + 1e-7]]);
    assert_eq!(singular_equation(&lyap_with(a.as_ref(), i2.as_ref(), &opts())), Some(c));
    let x = lyap_with(a.as_ref(), i2.as_ref(), &loose).unwrap();
    assert!(x.eigenvalue_gap < 1e-10 && x.eigenvalue_gap > 1e-11, "{:e}", x.eigenvalue_gap);
    assert!(lyap_residual(a.as_ref(), x.x.as_ref(), i2.as_ref()) < 1e-12);
    // The error's display names the equation.
    let err = dlyap_with(i2.as_ref(), i2.as_ref(), &opts()).unwrap_err().to_string();
    assert!(err.contains("discrete Lyapunov equation AXAᵀ − X + Q = 0"), "{err}");
}

// ----------------------------------------------------------------------------------------
// Proptests
// ----------------------------------------------------------------------------------------

fn eigenvalues(a: MatRef<'_, f64>) -> Vec<faer::c64> {
    a.eigenvalues().unwrap()
}

/// Random `(A, Q)`: A dense in [−1, 1] (any stability), Q symmetric, n ≤ 12.
fn general_problem() -> impl Strategy<Value = (Mat<f64>, Mat<f64>)> {
    (1usize..=12)
        .prop_flat_map(|n| {
            (
                Just(n),
                proptest::collection::vec(-1.0..1.0f64, n * n),
                proptest::collection::vec(-1.0..1.0f64, n * n),
                -1.0..1.0f64,
            )
        })
        .prop_map(|(n, a, q, shift)| {
            let a = &mat(n, n, &a) + &(Mat::<f64>::identity(n, n) * faer::Scale(shift));
            let q = mat(n, n, &q);
            let q = &q + q.transpose();
            (a, q)
        })
}

fn continuous_gap(a: MatRef<'_, f64>) -> f64 {
    let e = eigenvalues(a);
    let mut g = f64::INFINITY;
    for l in &e {
        for m in &e {
            g = g.min((l + m).norm());
        }
    }
    g / a.norm_l2()
}

fn discrete_gap(a: MatRef<'_, f64>) -> f64 {
    let e = eigenvalues(a);
    let mut g = f64::INFINITY;
    for l in &e {
        for m in &e {
            g = g.min((l * m - faer::c64::new(1.0, 0.0)).norm());
        }
    }
    g
}

/// A random well-conditioned similarity `V = I + 0.3 R/√n` and its inverse.
fn similarity(n: usize, r: &[f64]) -> (Mat<f64>, Mat<f64>) {
    use faer::linalg::solvers::DenseSolveCore;
    let v = &Mat::<f64>::identity(n, n) + &(mat(n, n, r) * faer::Scale(0.3 / (n as f64).sqrt()));
    let inv = v.partial_piv_lu().inverse();
    (v, inv)
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn random_continuous_problems((a, q) in general_problem()) {
        prop_assume!(continuous_gap(a.as_ref()) > 1e-3);
        let x = lyap_with(a.as_ref(), q.as_ref(), &opts()).unwrap();
        prop_assert!(x.residual <= 1e-10, "{:e}", x.residual);
        prop_assert!(lyap_residual(a.as_ref(), x.x.as_ref(), q.as_ref()) <= 1e-10);
        prop_assert!(is_exactly_symmetric(x.x.as_ref()));
        let n = a.nrows();
        if n <= 8 {
            let reference = kronecker(false, a.as_ref(), a.transpose(), (&q * faer::Scale(-1.0)).as_ref());
            let scale = reference.norm_max();
            // Forward error ≲ condition × rounding; the gap bounds the condition here.
            let tol = 1e-13 / continuous_gap(a.as_ref()) * 1e2;
            prop_assert!(max_abs_diff(x.x.as_ref(), reference.as_ref()) <= tol * scale);
        }
    }

    #[test]
    fn random_discrete_problems((a, q) in general_problem()) {
        prop_assume!(discrete_gap(a.as_ref()) > 1e-3);
        let x = dlyap_with(a.as_ref(), q.as_ref(), &opts()).unwrap();
        prop_assert!(x.residual <= 1e-10, "{:e}", x.residual);
        prop_assert!(dlyap_residual(a.as_ref(), x.x.as_ref(), q.as_ref()) <= 1e-10);
        prop_assert!(is_exactly_symmetric(x.x.as_ref()));
        if a.nrows() <= 8 {
            let reference = kronecker(true, a.as_ref(), a.transpose(), (&q * faer::Scale(-1.0)).as_ref());
            let tol = 1e-13 / discrete_gap(a.as_ref()) * 1e2;
            prop_assert!(max_abs_diff(x.x.as_ref(), reference.as_ref()) <= tol * reference.norm_max());
        }
    }

    #[test]
    fn random_sylvester_and_stein(
        (n, m, a, b, c) in (1usize..=9, 1usize..=9).prop_flat_map(|(n, m)| (
            Just(n), Just(m),
            proptest::collection::vec(-1.0..1.0f64, n * n),
            proptest::collection::vec(-1.0..1.0f64, m * m),
            proptest::collection::vec(-1.0..1.0f64, n * m),
        ))
    ) {
        let (a, b, c) = (mat(n, n, &a), mat(m, m, &b), mat(n, m, &c));
        let (la, lb) = (eigenvalues(a.as_ref()), eigenvalues(b.as_ref()));
        let scale = a.norm_l2() + b.norm_l2();
        let gap_c = la.iter().flat_map(|l| lb.iter().map(move |u| (l + u).norm())).fold(f64::INFINITY, f64::min) / scale;
        let gap_d = la.iter().flat_map(|l| lb.iter().map(move |u| (l * u - faer::c64::new(1.0, 0.0)).norm())).fold(f64::INFINITY, f64::min);
        if gap_c > 1e-3 {
            let x = solve_sylvester(a.as_ref(), b.as_ref(), c.as_ref(), &opts()).unwrap();
            prop_assert!(x.residual <= 1e-10);
            let r = &a * &x.x + &x.x * &b - &c;
            prop_assert!(r.norm_l2() <= 1e-10 * (scale * x.x.norm_l2() + c.norm_l2()));
            let reference = kronecker(false, a.as_ref(), b.as_ref(), c.as_ref());
            prop_assert!(max_abs_diff(x.x.as_ref(), reference.as_ref()) <= 1e-11 / gap_c * reference.norm_max());
        }
        if gap_d > 1e-3 {
            let x = solve_stein(a.as_ref(), b.as_ref(), c.as_ref(), &opts()).unwrap();
            prop_assert!(x.residual <= 1e-10);
            let r = &a * &x.x * &b - &x.x + &c;
            prop_assert!(r.norm_l2() <= 1e-10 * (a.norm_l2() * b.norm_l2() * x.x.norm_l2() + x.x.norm_l2() + c.norm_l2()));
        }
    }

    /// Stable A (shifted / scaled to a random margin) and Q = CᵀC ⪰ 0 (possibly rank
    /// deficient): X ⪰ 0 up to rounding, and the Gramian agrees with lyap.
    #[test]
    fn stable_a_and_psd_q_give_psd_x(
        (n, k, a, cf, margin) in (1usize..=12).prop_flat_map(|n| (1..=n).prop_flat_map(move |k| (
            Just(n), Just(k),
            proptest::collection::vec(-1.0..1.0f64, n * n),
            proptest::collection::vec(-1.0..1.0f64, k * n),
            0.02..1.0f64,
        )))
    ) {
        let m = mat(n, n, &a);
        let cf = mat(k, n, &cf);
        let q = cf.transpose() * &cf;
        let abscissa = eigenvalues(m.as_ref()).iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
        let a = &m - &(Mat::<f64>::identity(n, n) * faer::Scale(abscissa + margin));
        let x = lyap_with(a.as_ref(), q.as_ref(), &opts()).unwrap();
        prop_assert!(is_exactly_symmetric(x.x.as_ref()));
        prop_assert!(min_eigenvalue(x.x.as_ref()) >= -1e-12 * x.x.norm_l2());
        let w = observability_gramian(a.transpose(), cf.as_ref(), &opts());
        // observability_gramian(Aᵀ, C) solves A W + W Aᵀ + CᵀC = 0 = lyap_with(A, Q).
        let w = w.unwrap();
        prop_assert!(max_abs_diff(w.x.as_ref(), x.x.as_ref()) <= 1e-12 * x.x.norm_max().max(1e-300) * 1e2);
        // Discrete: A scaled to spectral radius 1 − margin/2.
        let radius = eigenvalues(m.as_ref()).iter().map(|z| z.norm()).fold(0.0, f64::max);
        let ad = &m * faer::Scale((1.0 - 0.5 * margin) / radius);
        let xd = dlyap_with(ad.as_ref(), q.as_ref(), &opts()).unwrap();
        prop_assert!(is_exactly_symmetric(xd.x.as_ref()));
        prop_assert!(min_eigenvalue(xd.x.as_ref()) >= -1e-12 * xd.x.norm_l2());
        prop_assert!(xd.residual <= 1e-10);
    }

    /// A = V diag(…, μ, −μ, …) V⁻¹ (or ±iω, or μ and 1/μ, e^{±iθ} for the discrete equation):
    /// singular by construction, hidden by a random similarity. An error, never a matrix.
    #[test]
    fn constructed_singular_equations_are_errors(
        (n, d, r, q, mu, kind) in (2usize..=10).prop_flat_map(|n| (
            Just(n),
            proptest::collection::vec(-2.0..2.0f64, n),
            proptest::collection::vec(-1.0..1.0f64, n * n),
            proptest::collection::vec(-1.0..1.0f64, n * n),
            0.2..3.0f64,
            0usize..4,
        ))
    ) {
        // Block-diagonal core: the singular pair in the leading 2 × 2 block.
        let mut core = Mat::from_fn(n, n, |i, j| if i == j { d[i] } else { 0.0 });
        let (discrete, pair) = match kind {
            0 => (false, [[mu, 0.0], [0.0, -mu]]),
            1 => (false, [[0.0, mu], [-mu, 0.0]]),
            2 => (true, [[mu, 0.0], [0.0, 1.0 / mu]]),
            _ => { let (s, c) = mu.sin_cos(); (true, [[c, -s], [s, c]]) }
        };
        for i in 0..2 { for j in 0..2 { core[(i, j)] = pair[i][j]; } }
        let (v, vinv) = similarity(n, &r);
        let a = &v * &core * &vinv;
        let q = mat(n, n, &q);
        let q = &q + q.transpose();
        let result = if discrete {
            dlyap_with(a.as_ref(), q.as_ref(), &opts())
        } else {
            lyap_with(a.as_ref(), q.as_ref(), &opts())
        };
        let expected = if discrete { MatrixEquation::DiscreteLyapunov } else { MatrixEquation::ContinuousLyapunov };
        prop_assert_eq!(singular_equation(&result), Some(expected), "{:?}", result.map(|s| s.residual));
        // The Sylvester form AX + X(−A) = C of the same A is singular for every A.
        if !discrete {
            let minus_a = &a * faer::Scale(-1.0);
            let r = solve_sylvester(a.as_ref(), minus_a.as_ref(), q.as_ref(), &opts());
            prop_assert_eq!(singular_equation(&r), Some(MatrixEquation::Sylvester));
        }
    }
}

/// The generalised forms against closed forms: diagonal `A`, `E` give
/// `x_ij = −q_ij / (a_i e_j + e_i a_j)` and `x_ij = −q_ij / (a_i a_j − e_i e_j)`; a random
/// `E` passes its residual check on the original equation; a singular `E` is an error.
#[test]
fn descriptor_lyapunov_equations() {
    let (ad, ed) = ([-1.0, -3.0, 0.5], [2.0, 0.5, -1.5]);
    let diag = |d: [f64; 3]| Mat::from_fn(3, 3, |i, j| if i == j { d[i] } else { 0.0 });
    let q = Mat::from_fn(3, 3, |i, j| 1.0 + (i + j) as f64 * 0.25);
    let c = lyap_descriptor(diag(ad).as_ref(), q.as_ref(), diag(ed).as_ref(), &opts()).unwrap();
    let d = dlyap_descriptor(diag(ad).as_ref(), q.as_ref(), diag(ed).as_ref(), &opts()).unwrap();
    for i in 0..3 {
        for j in 0..3 {
            let xc = -q[(i, j)] / (ad[i] * ed[j] + ed[i] * ad[j]);
            let xd = -q[(i, j)] / (ad[i] * ad[j] - ed[i] * ed[j]);
            assert!((c.x[(i, j)] - xc).abs() < 1e-14 * xc.abs().max(1.0), "{i}{j}");
            assert!((d.x[(i, j)] - xd).abs() < 1e-14 * xd.abs().max(1.0), "{i}{j}");
        }
    }
    assert_eq!(c.x[(0, 2)], c.x[(2, 0)]);
    let a =
        Mat::from_fn(3, 3, |i, j| [[-2.0, 1.0, 0.3], [0.4, -1.0, 0.2], [0.1, -0.5, -3.0]][i][j]);
    let e = Mat::from_fn(3, 3, |i, j| [[1.0, 0.2, 0.0], [0.3, 2.0, 0.1], [0.0, 0.4, 0.7]][i][j]);
    let sol = lyap_descriptor(a.as_ref(), q.as_ref(), e.as_ref(), &opts()).unwrap();
    let axe = &a * &sol.x * e.transpose();
    let res = (&axe + axe.transpose() + &q).norm_l2() / q.norm_l2();
    assert!(res < 1e-14 && sol.residual < 1e-15, "{res:e} {:e}", sol.residual);
    let sol = dlyap_descriptor(faer::Scale(0.3) * &a, q.as_ref(), e.as_ref(), &opts()).unwrap();
    let a3 = faer::Scale(0.3) * &a;
    let res = (&a3 * &sol.x * a3.transpose() - &e * &sol.x * e.transpose() + &q).norm_l2();
    assert!(res < 1e-13 * q.norm_l2(), "{res:e}");
    let singular = Mat::from_fn(3, 3, |i, j| if i == j && i < 2 { 1.0 } else { 0.0 });
    assert!(matches!(
        lyap_descriptor(a.as_ref(), q.as_ref(), singular.as_ref(), &opts()),
        Err(ControlError::SingularDescriptor { .. })
    ));
    assert!(matches!(
        dlyap_descriptor(a.as_ref(), q.as_ref(), Mat::<f64>::identity(2, 2).as_ref(), &opts()),
        Err(ControlError::DimensionMismatch { name: "E", .. })
    ));
}
