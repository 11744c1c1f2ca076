//! The thesis's position-mode LQ design (SPEC §1.2, §3.1) and a discrete lab design.
//!
//! Run with `cargo run -p control --example position_design`.

use control::discretize::zoh_static;
use control::lq::{dlqr_static, lqr_static};
use control::thesis::Weights;
use nalgebra::{Matrix4, Vector4};

fn main() -> Result<(), control::ControlError> {
    // lund-2002 lumped parameters (SPEC §1.2) and the linearisation of SPEC §1.4 at φ̇0 = 0.
    let (jp, ja, gamma, delta) = (0.003840221667, 0.003544330092, 0.002578625, 0.10325025);
    let d = jp * ja - gamma * gamma;
    #[rustfmt::skip]
    let a = Matrix4::new(
        0.0, 1.0, 0.0, 0.0,
        ja * delta / d, 0.0, 0.0, 0.0,
        0.0, 0.0, 0.0, 1.0,
        -gamma * delta / d, 0.0, 0.0, 0.0,
    );
    let b = Vector4::new(0.0, -gamma / d, 0.0, jp / d);
    let w = Weights::position();

    let design = lqr_static(&a, &b, &w.q, w.r)?;
    println!(
        "continuous design ({:?}, {} iterations, residual {:.1e})",
        design.solver, design.iterations, design.residual
    );
    println!("S = {:.4}", design.s);
    println!("L = {:.5}", design.gain);
    for p in &design.closed_loop_poles()? {
        println!("pole {:.3} {:+.3}i", p.re, p.im);
    }

    let (ad, bd) = zoh_static(&a, &b, 0.01)?;
    let lab = dlqr_static(&ad, &bd, &w.q, w.r)?;
    println!("discrete design at h = 10 ms: L = {:.5}", lab.gain);
    Ok(())
}
