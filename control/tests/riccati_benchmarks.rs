//! The CAREX / DAREX collections (Abels & Benner 1999) and SciPy's generalised examples
//! through `solve_care` / `solve_dare`: every solvable case must give a checked,
//! symmetric, stabilising solution (matching the published one where there is one);
//! every case without a stabilising solution must be an error.
#![allow(clippy::unwrap_used, clippy::cast_precision_loss)]

#[path = "common/riccati_problems.rs"]
mod riccati_problems;

use control::riccati::{RiccatiOptions, RiccatiSolution, solve_care, solve_dare};
use control::{ControlError, Equation, NoSolutionReason};
use faer::Mat;
use riccati_problems::{Benchmark, Expect, carex, carex11, carex14, darex, generalized};

fn solve(bm: &Benchmark) -> Result<RiccatiSolution, ControlError> {
    let opts = RiccatiOptions::default();
    match bm.equation {
        Equation::Continuous => solve_care(&bm.problem(), &opts),
        Equation::Discrete => solve_dare(&bm.problem(), &opts),
    }
}

fn relative_error(x: &Mat<f64>, exact: &Mat<f64>) -> f64 {
    (x - exact).norm_l2() / exact.norm_l2()
}

/// `Ok(summary)` or `Err(reason)` for one benchmark.
fn check(bm: &Benchmark) -> Result<String, String> {
    let result = solve(bm);
    match (bm.expect, result) {
        (Expect::Solvable, Ok(sol)) => {
            let x = &sol.x;
            let asym = (x - x.transpose()).norm_l2() / x.norm_l2().max(f64::MIN_POSITIVE);
            if asym > 1e-14 {
                return Err(format!("X not symmetric ({asym:e})"));
            }
            if sol.residual > 1e-10 {
                return Err(format!("residual {:e}", sol.residual));
            }
            // Recompute the residual independently of the solver's own report.
            let res = match bm.equation {
                Equation::Continuous => bm.problem().care_residual(x.as_ref()),
                Equation::Discrete => bm.problem().dare_residual(x.as_ref()),
            }
            .unwrap();
            if res > 1e-10 {
                return Err(format!("recomputed residual {res:e}"));
            }
            let stable = match bm.equation {
                Equation::Continuous => sol.l.iter().all(|p| p.re < 0.0),
                Equation::Discrete => sol.l.iter().all(|p| p.norm() < 1.0),
            };
            if !stable {
                return Err("closed loop not stable".into());
            }
            let mut summary = format!(
                "residual {:.1e}, cond ≈ {:.1e}, {:?}, {} it + {} ref",
                sol.residual,
                sol.condition_estimate.unwrap_or(f64::NAN),
                sol.method,
                sol.iterations,
                sol.refinement_steps
            );
            if let Some(exact) = &bm.solution {
                let err = relative_error(x, exact);
                // Forward error ≲ condition × rounding; the published closed forms of the
                // ill-conditioned cases (CAREX 7, 9) are themselves rounded.
                let bound = 1e-8_f64.max(sol.condition_estimate.unwrap_or(1.0) * 1e-14);
                if err > bound {
                    return Err(format!("relative error {err:e} > {bound:e} vs published X"));
                }
                summary = format!("{summary}, error vs published X {err:.1e}");
            }
            Ok(summary)
        }
        (Expect::Solvable, Err(e)) => Err(format!("error: {e}")),
        (Expect::NoStabilisingSolution, Err(e @ ControlError::NoStabilisingSolution { .. })) => {
            Ok(format!("refused as expected: {e}"))
        }
        (
            Expect::IndefiniteGain,
            Err(
                e @ ControlError::NoStabilisingSolution {
                    reason: NoSolutionReason::IndefiniteGainMatrix,
                    ..
                },
            ),
        ) => Ok(format!("refused as expected: {e}")),
        (Expect::NoStabilisingSolution | Expect::IndefiniteGain, Err(e)) => {
            Err(format!("wrong error: {e}"))
        }
        (Expect::NoStabilisingSolution | Expect::IndefiniteGain, Ok(sol)) => {
            Err(format!("returned a matrix (residual {:e})", sol.residual))
        }
    }
}

fn run(collection: &[Benchmark], max_n: usize) -> usize {
    let mut failures = Vec::new();
    let mut checked = 0;
    for bm in collection.iter().filter(|bm| bm.n() <= max_n) {
        checked += 1;
        let start = std::time::Instant::now();
        let outcome = check(bm);
        let elapsed = start.elapsed();
        match outcome {
            Ok(s) => eprintln!("{:<28} n = {:>3}: ok, {s} ({elapsed:.2?})", bm.name, bm.n()),
            Err(e) => {
                eprintln!("{:<28} n = {:>3}: FAILED, {e}", bm.name, bm.n());
                failures.push(format!("{}: {e}", bm.name));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {checked} failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
    checked
}

/// All of CAREX except CAREX 20 (n = 421, benched instead).
#[test]
fn carex_collection() {
    assert_eq!(run(&carex(), 100), 19);
}

#[test]
fn darex_collection() {
    assert_eq!(run(&darex(), 100), 16);
}

#[test]
fn generalized_examples() {
    assert_eq!(run(&generalized(), 100), 5);
}

/// CAREX 11 is stabilisable for every ε > 0 with the published X = [[2, 1], [1, 1]];
/// its closed-loop poles −ε ± i approach the axis as ε → 0.
#[test]
fn carex11_for_positive_epsilon() {
    for eps in [1e-1, 1e-3, 1e-6] {
        let bm = carex11(eps);
        let summary = check(&bm).unwrap_or_else(|e| panic!("ε = {eps}: {e}"));
        eprintln!("CAREX 11, ε = {eps}: {summary}");
    }
}

/// CAREX 14: the closed-loop pole near −ε²/2 is accepted down to ε = 1e-6 (pole
/// −5e-13 at ‖A_cl‖ ≈ 2), because the stability margin is relative to the data's scale;
/// the whole problem scaled by 1e6 gives the same verdict.
#[test]
fn carex14_margin_is_scale_invariant() {
    for eps in [1e-2, 1e-4, 1e-6] {
        let bm = carex14(eps);
        check(&bm).unwrap_or_else(|e| panic!("ε = {eps}: {e}"));
        let scaled =
            Benchmark { a: &bm.a * faer::Scale(1e6), b: &bm.b * faer::Scale(1e3), ..carex14(eps) };
        check(&scaled).unwrap_or_else(|e| panic!("scaled, ε = {eps}: {e}"));
    }
}

/// CAREX 20 (n = 421, the size that made the Kronecker refinement request 251 GB): run
/// with `cargo test --release -p control --test riccati_benchmarks -- --ignored`; too slow
/// for the debug CI budget, and benched as `scaling/care/carex20_n=421`.
#[test]
#[ignore = "n = 421: release builds only"]
fn carex20() {
    let bm = carex().pop().unwrap();
    assert_eq!(bm.n(), 421);
    let t = std::time::Instant::now();
    let summary = check(&bm).unwrap();
    eprintln!("CAREX 20: {summary} in {:?}", t.elapsed());
}

/// The scalable problems of the SciPy comparison: residual, condition estimate and
/// iterations per size (`cargo test --release -p control --test riccati_benchmarks --
/// --ignored scalable --nocapture`); n = 50 runs in the normal suite.
#[test]
fn scalable_problems_are_solved() {
    scalable_report(&[4, 10, 50]);
}

#[test]
#[ignore = "n up to 400: release builds only"]
fn scalable_problems_up_to_400() {
    scalable_report(&[100, 200, 400]);
}

fn scalable_report(sizes: &[usize]) {
    for &n in sizes {
        for discrete in [false, true] {
            let (a, b, q, r) = riccati_problems::scalable(n, discrete);
            let mut bm = Benchmark::carex_like(a, b, q, r);
            if discrete {
                bm.equation = Equation::Discrete;
            }
            let summary = check(&bm).unwrap_or_else(|e| panic!("n = {n}: {e}"));
            eprintln!("{} n = {n}: {summary}", if discrete { "dare" } else { "care" });
        }
    }
}
