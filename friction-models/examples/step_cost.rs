//! On-CPU cost of one LuGre and one Dahl step.
//!
//! Criterion measures wall-clock time, which on a shared machine includes time the thread
//! waits for a core. This program reads the thread's on-CPU time from Linux's
//! `/proc/thread-self/schedstat` around a long loop of steps, which excludes that wait. It
//! does not remove the effect of load altogether: at a load of about 10 on the 2-vCPU machine
//! the on-CPU time was still 2.4–2.8x the idle figure (shared cores and caches). On an idle
//! machine it equals criterion's wall time. Linux only.
//!
//! `cargo run --release -p friction-models --example step_cost`

use std::hint::black_box;

use friction_models::{DahlParams, FrictionError, FrictionModel, LuGre};

fn cpu_ns() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    text.split_whitespace().next()?.parse().ok()
}

fn per_step<M: FrictionModel>(model: &M, v0: f64, z0: f64, n: u32) -> Option<f64> {
    let start = cpu_ns()?;
    let mut z = z0;
    let mut sum = 0.0;
    for k in 0..n {
        // Vary the velocity a little so nothing is hoisted out of the loop.
        let v = black_box(v0 * (1.0 + 1e-9 * f64::from(k & 1023)));
        let (next, f) = model.advance_with_force(v, z, 1e-4);
        z = next;
        sum += f;
    }
    black_box(sum);
    Some((cpu_ns()? - start) / f64::from(n))
}

fn main() -> Result<(), FrictionError> {
    let lugre = LuGre::canudas_1995();
    let dahl = DahlParams { sigma0: 2.0, coulomb: 0.1, viscous: 0.04 }.check()?;
    let n = 20_000_000;
    match (per_step(&lugre, 1.2e-3, 1.1e-5, n), per_step(&dahl, 0.3, 0.01, n)) {
        (Some(l), Some(d)) => println!("on-CPU time per step: LuGre {l:.1} ns, Dahl {d:.1} ns"),
        _ => println!("/proc/thread-self/schedstat not readable: no figure"),
    }
    Ok(())
}
