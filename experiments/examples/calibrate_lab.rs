//! The virtual lab's one calibration (SPEC §5.2): the friction level
//! `experiments::lab::FRICTION_SCALE` such that `lab-none-pos` gives `J` = 1.255.
//!
//! A scan over the scale, then bisection on the bracketing interval (J grows with the
//! friction level: larger friction, larger limit cycles). Prints every evaluation; the result
//! is fixed in `lab::FRICTION_SCALE`.
//!
//! `cargo run --release -p experiments --example calibrate_lab`

use experiments::lab;
use experiments::spec::{CompensatorSpec, ModeSpec};

const TARGET: f64 = 1.255;

fn j_at(scale: f64) -> Result<f64, experiments::ExperimentError> {
    let spec = lab::spec_with_scale(
        "lab-none",
        "calibration",
        CompensatorSpec::None,
        ModeSpec::Position,
        scale,
    );
    let r = experiments::scenario::run(&spec)?;
    Ok(r.summary.j.unwrap_or(f64::INFINITY))
}

fn main() -> Result<(), experiments::ExperimentError> {
    let grid: Vec<f64> = (1..=20).map(|i| f64::from(i) * 0.05).collect();
    let mut prev: Option<(f64, f64)> = None;
    let mut bracket = None;
    for &s in &grid {
        let j = j_at(s)?;
        println!("scale {s:.3}: J = {j:.4}");
        if let Some((ps, pj)) = prev
            && (pj - TARGET) * (j - TARGET) <= 0.0
            && bracket.is_none()
        {
            bracket = Some((ps, pj, s, j));
        }
        prev = Some((s, j));
    }
    let Some((mut lo, mut jlo, mut hi, _)) = bracket else {
        println!("no bracket found on the grid");
        return Ok(());
    };
    for _ in 0..20 {
        let mid = f64::midpoint(lo, hi);
        let j = j_at(mid)?;
        println!("bisect {mid:.5}: J = {j:.4}");
        if (jlo - TARGET) * (j - TARGET) <= 0.0 {
            hi = mid;
        } else {
            lo = mid;
            jlo = j;
        }
        if (j - TARGET).abs() < 0.005 {
            println!("calibrated FRICTION_SCALE = {mid:.4}");
            return Ok(());
        }
    }
    println!("calibrated FRICTION_SCALE ≈ {:.4}", f64::midpoint(lo, hi));
    Ok(())
}
