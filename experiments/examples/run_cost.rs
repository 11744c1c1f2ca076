//! On-CPU time of one 20 s run of `sim-dahl-pos` and `sim-dahl-vel` (and of the serial
//! 28-scenario set), read from `/proc/thread-self/schedstat`. It excludes the time spent
//! waiting for a core, which criterion's wall-clock numbers include, but it still depends on
//! load: at a load of about 7 on the 2-core machine it was 1.5–1.8x the idle figure (shared
//! cores and caches). On an idle machine it equals criterion's wall time.
//!
//! `cargo run --release -p experiments --example run_cost`

use std::time::Instant;

fn on_cpu_ns() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    s.split_whitespace().next()?.parse().ok()
}

fn main() -> Result<(), experiments::ExperimentError> {
    for id in ["sim-dahl-pos", "sim-dahl-vel"] {
        let spec = experiments::registry::find(id)?;
        let reps = 20;
        let (c0, w0) = (on_cpu_ns(), Instant::now());
        for _ in 0..reps {
            std::hint::black_box(experiments::scenario::run(&spec)?);
        }
        let wall = w0.elapsed().as_secs_f64() / f64::from(reps);
        match (c0, on_cpu_ns()) {
            (Some(a), Some(b)) => println!(
                "{id}: {:.2} ms on-CPU per 20 s run ({:.0} ns per sample), wall {:.2} ms",
                (b - a) as f64 / f64::from(reps) / 1e6,
                (b - a) as f64 / f64::from(reps) / 20000.0,
                wall * 1e3
            ),
            _ => println!("{id}: wall {:.2} ms per run", wall * 1e3),
        }
    }
    let specs = experiments::registry::thesis();
    let (c0, w0) = (on_cpu_ns(), Instant::now());
    experiments::runs::run_specs(&specs, false)?;
    let wall = w0.elapsed().as_secs_f64();
    if let (Some(a), Some(b)) = (c0, on_cpu_ns()) {
        println!(
            "28 thesis scenarios, serial: {:.2} s on-CPU, {wall:.2} s wall",
            (b - a) as f64 / 1e9
        );
    }
    Ok(())
}
