//! The thesis's position-mode Riccati solution (SPEC §1.2), entry by entry.
#![allow(clippy::unwrap_used, clippy::needless_range_loop)]

mod common;

use control::lq::{Solver, lqr, lqr_static};
use nalgebra::{DMatrix, Matrix4};

const THESIS_S: [[f64; 4]; 4] = [
    [40.5946, 6.4988, 8.3659, 4.0333],
    [6.4988, 1.4414, 1.7638, 0.9111],
    [8.3659, 1.7638, 3.4648, 1.1505],
    [4.0333, 0.9111, 1.1505, 0.5883],
];
const THESIS_L: [f64; 4] = [-2.6042, -0.44718, -0.26726, -0.18520];

fn position_weights() -> Matrix4<f64> {
    Matrix4::from_diagonal(&nalgebra::Vector4::new(100.0, 1.0, 5.0, 0.1))
}

#[test]
fn static_path_reproduces_thesis_riccati_solution() {
    let (a, b) = common::position_model(0.0);
    let design = lqr_static(&a, &b, &position_weights(), 70.0).unwrap();
    assert_eq!(design.solver, Solver::Doubling);
    for i in 0..4 {
        for j in 0..4 {
            assert!(
                (design.s[(i, j)] - THESIS_S[i][j]).abs() < 1e-4,
                "S[{i}][{j}] = {} vs thesis {}",
                design.s[(i, j)],
                THESIS_S[i][j]
            );
        }
        assert!((design.gain[i] - THESIS_L[i]).abs() < 5e-5, "L[{i}] = {}", design.gain[i]);
    }
    assert!(design.residual <= 1e-10);
    println!("{:?} iterations {} residual {:e}", design.solver, design.iterations, design.residual);
}

#[test]
fn reference_path_reproduces_thesis_riccati_solution_and_poles() {
    let (a, b) = common::position_model(0.0);
    let a = DMatrix::from_fn(4, 4, |i, j| a[(i, j)]);
    let b = DMatrix::from_fn(4, 1, |i, _| b[i]);
    let q = DMatrix::from_fn(4, 4, |i, j| position_weights()[(i, j)]);
    let r = DMatrix::from_element(1, 1, 70.0);
    let design = lqr(&a, &b, &q, &r).unwrap();
    for i in 0..4 {
        for j in 0..4 {
            assert!((design.s[(i, j)] - THESIS_S[i][j]).abs() < 1e-4);
        }
        assert!((design.gain[(0, i)] - THESIS_L[i]).abs() < 5e-5);
    }
    let mut poles = design.closed_loop_poles.clone();
    poles.sort_by(|x, y| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im)));
    let expected = [(-48.97, 0.0), (-9.78, 0.0), (-2.36, -1.65), (-2.36, 1.65)];
    for (p, (re, im)) in poles.iter().zip(expected) {
        assert!((p.re - re).abs() < 0.01 && (p.im - im).abs() < 0.01, "pole {p}");
    }
    println!("iterations {} residual {:e}", design.iterations, design.residual);
}
