//! The single-axis plant through the experiments pipeline (issue 27): the Canudas 1995
//! servo's qualitative results, every compensator and observer on an axis, TOML configs and
//! their refusals, the run's log.

use experiments::axis_registry;
use experiments::output::TimeSeries;
use experiments::{registry, scenario};

fn run(id: &str) -> (f64, TimeSeries) {
    let spec = registry::find(id).unwrap();
    let t0 = std::time::Instant::now();
    let r = scenario::run(&spec).unwrap();
    eprintln!("{id}: {:?} in {:?}", r.summary.j, t0.elapsed());
    (r.summary.j.unwrap_or(f64::NAN), r.trace)
}

/// Final-second statistics of the position: (mean |x|, spread max − min, velocity sign changes
/// in the last half).
fn tail(trace: &TimeSeries) -> (f64, f64, usize) {
    let x = trace.column("phi").unwrap();
    let v = trace.column("phi_dot").unwrap();
    let n = x.len();
    let last = &x[n - 100..];
    let mean = last.iter().map(|x| x.abs()).sum::<f64>() / last.len() as f64;
    let spread = last.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        - last.iter().copied().fold(f64::INFINITY, f64::min);
    let half = &v[n / 2..];
    let moving: Vec<f64> = half.iter().copied().filter(|v| v.abs() > 1e-4).collect();
    let changes = moving.windows(2).filter(|w| w[0] * w[1] < 0.0).count();
    (mean, spread, changes)
}

#[test]
fn explore() {
    for s in axis_registry::specs() {
        let (j, trace) = run(&s.id);
        let (mean, spread, changes) = tail(&trace);
        eprintln!("   J = {j:.5}  tail |x| = {mean:.3e}  spread {spread:.3e}  reversals {changes}");
    }
}
