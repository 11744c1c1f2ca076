//! SciPy's own CAREX / DAREX tests (`scipy/linalg/tests/test_solvers.py`) at SciPy's
//! thresholds: the largest absolute entry of the residual matrix, computed as SciPy
//! computes it, must stay below `1.5·10^(−d)` with SciPy's `min_decimal` `d` (or SciPy's
//! `max_tol` for the discrete cases). All 31 real cases SciPy checks (it marks CAREX 7,
//! 12, 17, 19, 20 as known failures and the first three DAREX cases are complex) meet
//! SciPy's threshold. CAREX 14, whose closed-loop poles are −5·10⁻¹³ ± i, gets there by
//! the ordered Schur form (`Method::OrderedSchur`); the sign function with Newton
//! refinement stalled at 4.8e-13 against SciPy's 1.5e-14.
//!
//! CAREX 11 is SciPy's with ε = 0: the Hamiltonian has the double eigenvalues ±i, so no
//! stabilising solution exists; `X = [[2, 1], [1, 1]]` is the maximal (almost
//! stabilising) solution with closed-loop poles ±i. The default options refuse it; with
//! `require_stabilising: false` it is returned to SciPy's threshold (both below). SciPy's
//! own answer is that maximal solution perturbed by about √ε (its closed-loop poles
//! −3.8e-8 ± i; `python/tests/test_control.py` compares it).
#![allow(clippy::unwrap_used, clippy::cast_precision_loss)]

#[path = "common/riccati_problems.rs"]
mod riccati_problems;

use control::riccati::{Method, RiccatiOptions, RiccatiSolution, solve_care, solve_dare};
use control::{ControlError, Equation, NoSolutionReason};
use faer::Mat;
use faer::linalg::solvers::Solve;
use riccati_problems::{Benchmark, carex, carex11, darex};

/// SciPy's residual matrix, `XA + AᵀX + Q − XBR⁻¹BᵀX` or
/// `AᵀXA − X + Q − AᵀXB(R + BᵀXB)⁻¹BᵀXA`, largest absolute entry.
fn scipy_residual(bm: &Benchmark, x: &Mat<f64>) -> f64 {
    let (a, b, q, r) = (&bm.a, &bm.b, &bm.q, &bm.r);
    let res = match bm.equation {
        Equation::Continuous => {
            let xb = x * b;
            let corr = &xb * r.partial_piv_lu().solve(xb.transpose());
            x * a + a.transpose() * x + q - corr
        }
        Equation::Discrete => {
            let (xa, xb) = (x * a, x * b);
            let denom = r + b.transpose() * &xb;
            let corr = a.transpose() * &xb * (denom.partial_piv_lu().solve(b.transpose()) * &xa);
            a.transpose() * &xa - x + q - corr
        }
    };
    let mut worst = 0.0_f64;
    for j in 0..res.ncols() {
        for i in 0..res.nrows() {
            worst = worst.max(res[(i, j)].abs());
        }
    }
    worst
}

fn solve(bm: &Benchmark, opts: &RiccatiOptions) -> RiccatiSolution {
    let sol = match bm.equation {
        Equation::Continuous => solve_care(&bm.problem(), opts),
        Equation::Discrete => solve_dare(&bm.problem(), opts),
    };
    sol.unwrap_or_else(|e| panic!("{}: {e}", bm.name))
}

/// `(benchmark, SciPy's tolerance)`; fails listing every case above its tolerance.
fn check(cases: &[(Benchmark, f64)], opts: &RiccatiOptions) {
    let mut failures = Vec::new();
    for (bm, tol) in cases {
        let sol = solve(bm, opts);
        let res = scipy_residual(bm, &sol.x);
        eprintln!(
            "{:<12} residual {res:.2e} (SciPy's threshold {tol:.1e}); relative {:.1e}, {:?}, {} + {} steps",
            bm.name, sol.residual, sol.method, sol.iterations, sol.refinement_steps
        );
        if res >= *tol || res.is_nan() {
            failures.push(format!("{}: {res:e} ≥ {tol:e}", bm.name));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

fn decimal(d: i32) -> f64 {
    1.5 * 10f64.powi(-d)
}

/// CAREX 1–20 except SciPy's known failures (7, 12, 17, 19, 20) and CAREX 11 (below).
#[test]
fn carex_at_scipy_thresholds() {
    // SciPy's `min_decimal`, CAREX 1 … 20 (`None` for its known failures).
    let min_decimal = [
        Some(14),
        Some(12),
        Some(13),
        Some(14),
        Some(11),
        Some(6),
        None,
        Some(5),
        Some(7),
        Some(14),
        Some(14),
        None,
        Some(9),
        Some(14),
        Some(13),
        Some(14),
        None,
        Some(12),
        None,
        None,
    ];
    let cases: Vec<_> = carex()
        .into_iter()
        .zip(min_decimal)
        .filter(|(bm, _)| bm.name != "CAREX 11")
        .filter_map(|(bm, d)| d.map(|d| (bm, decimal(d))))
        .collect();
    assert_eq!(cases.len(), 14);
    check(&cases, &RiccatiOptions::default());
}

/// CAREX 14 (closed-loop poles −5·10⁻¹³ ± i, where the sign function's candidate stalls
/// under Newton refinement) is answered by the ordered Schur form. Over its parameter,
/// the closed-loop pole nearest the axis is −ε²/2 (to first order): every ε is solved to
/// SciPy's threshold with that pole; below ε ≈ 4·10⁻⁷ the pole is inside the default
/// stability margin (`1e-14·‖A_cl‖_F`), and the answer is refused by default but given
/// with `stability_margin: 0`.
#[test]
fn carex14_by_the_ordered_schur_form() {
    let bm = carex().into_iter().find(|bm| bm.name == "CAREX 14").unwrap();
    assert_eq!(solve(&bm, &RiccatiOptions::default()).method, Method::OrderedSchur);
    let no_margin = RiccatiOptions { stability_margin: 0.0, ..RiccatiOptions::default() };
    for (eps, refused_by_default) in
        [(1e-2, false), (1e-4, false), (1e-5, false), (1e-6, false), (3e-7, true), (1e-7, true)]
    {
        let bm = riccati_problems::carex14(eps);
        let by_default = solve_care(&bm.problem(), &RiccatiOptions::default());
        assert_eq!(
            matches!(
                by_default,
                Err(ControlError::NoStabilisingSolution {
                    reason: NoSolutionReason::UnstableClosedLoop { .. },
                    ..
                })
            ),
            refused_by_default,
            "ε = {eps:e}: {by_default:?}"
        );
        let sol = solve(&bm, &no_margin);
        let res = scipy_residual(&bm, &sol.x);
        let bound = sol.l.iter().map(|p| p.re).fold(f64::NEG_INFINITY, f64::max);
        let expected = -0.5 * eps * eps;
        assert!(res < decimal(14), "ε = {eps:e}: residual {res:e}");
        assert!(((bound - expected) / expected).abs() < 0.15, "ε = {eps:e}: pole {bound:e}");
    }
}

/// CAREX 11 (ε = 0, no stabilising solution): refused by default; with
/// `require_stabilising: false`, the maximal solution to 14 decimals, its closed-loop
/// poles ±i.
#[test]
fn carex11_maximal_solution_at_scipy_threshold() {
    let bm = carex11(0.0);
    // Exactly (small integers): X₊ = [[2, 1], [1, 1]] solves the equation with the closed
    // loop A − BBᵀX₊ = [[0, −1], [1, 0]], poles ±i. The Hamiltonian's eigenvalues are the
    // closed-loop poles of any solution and their negatives, so they are ±i twice and no
    // solution has its closed loop in the open left half plane.
    let exact = bm.solution.as_ref().unwrap();
    assert_eq!(scipy_residual(&bm, exact), 0.0);
    let acl = &bm.a - &bm.b * (bm.b.transpose() * exact);
    assert_eq!([acl[(0, 0)], acl[(0, 1)], acl[(1, 0)], acl[(1, 1)]], [0.0, -1.0, 1.0, 0.0]);
    assert!(matches!(
        solve_care(&bm.problem(), &RiccatiOptions::default()),
        Err(ControlError::NoStabilisingSolution { .. })
    ));
    let opts = RiccatiOptions { require_stabilising: false, ..RiccatiOptions::default() };
    check(&[(carex11(0.0), decimal(14))], &opts);
    let sol = solve(&bm, &opts);
    assert_eq!(sol.method, Method::NewtonMaximal);
    let err = (&sol.x - exact).norm_l2() / exact.norm_l2();
    // At a double eigenvalue on the axis the residual is quadratic in the error.
    assert!(err < 1e-6, "relative error {err:e}");
    for p in &sol.l {
        assert!((p.re).abs() < 1e-6 && (p.im.abs() - 1.0).abs() < 1e-6, "pole {p}");
    }
}

/// DAREX as SciPy runs it: its case 3 (gh-2251) and DAREX 1–15, DAREX 4 without `S`.
#[test]
fn darex_at_scipy_thresholds() {
    let gh2251 = Benchmark::discrete(
        "gh-2251",
        Mat::from_fn(3, 3, |i, j| {
            [
                [0.63399379, 0.54906824, 0.76253406],
                [0.5404729, 0.53745766, 0.08731853],
                [0.27524045, 0.84922129, 0.4681622],
            ][i][j]
        }),
        Mat::from_fn(3, 1, |i, _| [0.96861695, 0.05532739, 0.78934047][i]),
        Mat::identity(3, 3),
        Mat::identity(1, 1),
    );
    // SciPy's `max_tol`, its cases 3 … 18 (with its relaxations of cases 11, 15, 16).
    let tolerances = [
        ("DAREX 1", decimal(13)),
        ("DAREX 2", decimal(16)),
        ("DAREX 3", decimal(18)),
        ("DAREX 4", decimal(14)),
        ("DAREX 5", decimal(14)),
        ("DAREX 6", decimal(13)),
        ("DAREX 7", decimal(14)),
        ("DAREX 8", 2.5e-13),
        ("DAREX 9", decimal(13)),
        ("DAREX 10", decimal(14)),
        ("DAREX 11", decimal(12)),
        ("DAREX 12", 2.0e-2),
        ("DAREX 13", 2.0e-4),
        ("DAREX 14", decimal(6)),
        ("DAREX 15", decimal(10)),
    ];
    let mut all = darex();
    let mut cases = vec![(gh2251, decimal(14))];
    for (name, tol) in tolerances {
        let i = all.iter().position(|bm| bm.name == name).unwrap();
        cases.push((all.swap_remove(i), tol));
    }
    assert_eq!(cases.len(), 16);
    check(&cases, &RiccatiOptions::default());
}
