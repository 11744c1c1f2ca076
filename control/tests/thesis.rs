//! The thesis's position-mode Riccati solution (SPEC §1.2), entry by entry, on the
//! lund-2002 linearisation of furuta-dynamics (SPEC §1.4).
#![allow(clippy::unwrap_used, clippy::needless_range_loop)]

use control::lq::{Solver, lqr, lqr_static};
use control::thesis::Weights;
use furuta_dynamics::{FurutaParams, linearize_position};
use nalgebra::DMatrix;

const THESIS_S: [[f64; 4]; 4] = [
    [40.5946, 6.4988, 8.3659, 4.0333],
    [6.4988, 1.4414, 1.7638, 0.9111],
    [8.3659, 1.7638, 3.4648, 1.1505],
    [4.0333, 0.9111, 1.1505, 0.5883],
];
const THESIS_L: [f64; 4] = [-2.6042, -0.44718, -0.26726, -0.18520];

#[test]
fn static_path_reproduces_thesis_riccati_solution() {
    let model = linearize_position(&FurutaParams::lund_2002(), 0.0);
    let w = Weights::position();
    let design = lqr_static(&model.a, &model.b, &w.q, w.r).unwrap();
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
}

#[test]
fn reference_path_reproduces_thesis_riccati_solution_and_poles() {
    let model = linearize_position(&FurutaParams::lund_2002(), 0.0);
    let w = Weights::position();
    let a = DMatrix::from_fn(4, 4, |i, j| model.a[(i, j)]);
    let b = DMatrix::from_fn(4, 1, |i, _| model.b[i]);
    let q = DMatrix::from_fn(4, 4, |i, j| w.q[(i, j)]);
    let r = DMatrix::from_element(1, 1, w.r);
    let design = lqr(&a, &b, &q, &r).unwrap();
    for i in 0..4 {
        for j in 0..4 {
            assert!((design.s[(i, j)] - THESIS_S[i][j]).abs() < 1e-4);
        }
        assert!((design.k[(0, i)] - THESIS_L[i]).abs() < 5e-5);
    }
    assert!(design.residual <= 1e-12);
    let mut poles = design.e.clone();
    poles.sort_by(|x, y| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im)));
    let expected = [(-48.97, 0.0), (-9.78, 0.0), (-2.36, -1.65), (-2.36, 1.65)];
    for (p, (re, im)) in poles.iter().zip(expected) {
        assert!((p.re - re).abs() < 0.01 && (p.im - im).abs() < 0.01, "pole {p}");
    }
}

/// With the same Q, R per sample, the discrete design converges to the continuous one as
/// h → 0 (the per-sample cost is the integral cost divided by h).
#[test]
fn discrete_design_converges_to_continuous_as_h_shrinks() {
    let model = linearize_position(&FurutaParams::lund_2002(), 0.0);
    let w = Weights::position();
    let cont = lqr_static(&model.a, &model.b, &w.q, w.r).unwrap().gain;
    let mut errors = Vec::new();
    for h in [1e-2, 1e-3, 1e-4] {
        let (ad, bd) = control::discretize::zoh_static(&model.a, &model.b, h).unwrap();
        let disc = control::lq::dlqr_static(&ad, &bd, &w.q, w.r).unwrap().gain;
        errors.push((disc - cont).norm() / cont.norm());
    }
    assert!(errors[0] > errors[1] && errors[1] > errors[2], "{errors:?}");
    assert!(errors[2] < 1e-2, "{errors:?}");
}
