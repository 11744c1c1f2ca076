//! An arm inertia with Dahl friction under LQ position control, compensated by the Dahl
//! observer with the Theorem 3.2 gain `K = k v`; prints the LQ cost and the final arm error
//! for a sweep of `k` (as the integral rate `σ0 k`) against no compensation.
//!
//! Run with `cargo run -p observers --example arm_compensation`.

use friction_models::{DahlParams, FrictionModel};
use observers::{DahlObserverParams, FrictionObserver, Gain, ObserverError, ObserverInput, lq};

/// Closed-form LQ gains of `J φ̈ = u` with `Q = diag(q1, q2)`, `R = r`: `(S, L)` as arrays.
fn lq_design(inertia: f64, q1: f64, q2: f64, r: f64) -> ([[f64; 2]; 2], [f64; 2]) {
    let b = 1.0 / inertia;
    let s2 = (q1 * r).sqrt() / b;
    let s3 = (r * (2.0 * s2 + q2)).sqrt() / b;
    let s1 = b * b * s2 * s3 / r;
    ([[s1, s2], [s2, s3]], [b * s2 / r, b * s3 / r])
}

fn main() -> Result<(), ObserverError> {
    let inertia = 3.544330092e-3; // Ja of lund-2002 (SPEC §1.2)
    let friction = DahlParams { sigma0: 2.0, coulomb: 0.1, viscous: 0.04 };
    let plant = friction.check()?;
    let (q1, q2, r) = (5.0, 0.1, 70.0);
    let (_s, l) = lq_design(inertia, q1, q2, r);
    let h = 1e-3;
    let substeps: u32 = 20;

    let run = |gain: Gain| -> Result<(f64, f64), ObserverError> {
        let mut obs = DahlObserverParams { friction, gain }.check()?;
        let (mut phi, mut dphi, mut z) = (0.5, 0.0, 0.0);
        let mut cost = 0.0;
        let seconds = 10.0;
        for _ in 0..(seconds / h) as usize {
            let v = -(l[0] * phi + l[1] * dphi);
            let input = ObserverInput { velocity: dphi, control: v, ..ObserverInput::default() };
            let u = match gain {
                Gain::None => v,
                _ => v + obs.estimate(&input),
            };
            cost += h * (q1 * phi * phi + q2 * dphi * dphi + r * u * u) / seconds;
            obs.update(&input, h)?;
            // Plant: semi-implicit Euler for the arm, exact bristle update, fine sub-steps.
            let dt = h / f64::from(substeps);
            for _ in 0..substeps {
                let force = plant.force(dphi, z);
                z = plant.advance(dphi, z, dt);
                dphi += dt * (u - force) / inertia;
                phi += dt * dphi;
            }
        }
        Ok((cost, phi))
    };

    let (j0, phi0) = run(Gain::None)?;
    println!("{:>22} {:>12} {:>14}", "compensation", "J", "phi(10 s)");
    println!("{:>22} {j0:>12.6} {phi0:>14.3e}", "none");
    for rate in [1.0, 3.0, 10.0, 30.0, 100.0] {
        let k = lq::control_gain_from_integral_rate(rate, friction.sigma0)?;
        let (j, phi) = run(Gain::Control { k })?;
        println!("{:>22} {j:>12.6} {phi:>14.3e}", format!("sigma0 k = {rate} 1/s"));
    }
    Ok(())
}
