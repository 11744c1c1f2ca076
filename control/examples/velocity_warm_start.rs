//! A 20 s velocity-tracking run along the thesis's reference `φ̇_ref(t) = sin(−πt/10)`
//! (SPEC §5) with cold and warm-started per-sample designs: design statistics, the largest
//! gain difference between the two, and the wall time of each run.
//!
//! Run with `cargo run --release -p control --example velocity_warm_start`.

use control::Controller;
use control::thesis::{Design, VelocityTracking};
use furuta_dynamics::{FurutaParams, linearize_velocity};
use nalgebra::{Matrix3, Vector3};
use std::time::Instant;

fn velocity_model(w0: f64) -> (Matrix3<f64>, Vector3<f64>) {
    let m = linearize_velocity(&FurutaParams::lund_2002(), w0);
    (m.a, m.b)
}

fn sine(t: f64) -> f64 {
    (-std::f64::consts::PI * t / 10.0).sin()
}

fn main() -> Result<(), control::ControlError> {
    for (name, design, h) in [
        ("continuous, h = 1 ms", Design::Continuous, 1e-3),
        ("ZOH + DARE, h = 10 ms", Design::Discrete { h: 1e-2 }, 1e-2),
    ] {
        let samples = (20.0 / h) as u32;
        let mut gains = Vec::with_capacity(samples as usize);
        let mut stats = Vec::new();
        for warm in [false, true] {
            let mut c = VelocityTracking::new(sine, velocity_model, design)?.with_warm_start(warm);
            let start = Instant::now();
            for k in 0..samples {
                let t = f64::from(k) * h;
                c.control(t, &Vector3::new(0.01, 0.0, sine(t)))?;
                if let Some((_, gain)) = c.last_gain() {
                    if warm {
                        let cold: &nalgebra::RowVector3<f64> = &gains[k as usize];
                        stats.push((gain - cold).norm() / cold.norm());
                    } else {
                        gains.push(gain);
                    }
                }
            }
            let elapsed = start.elapsed();
            let s = c.design_stats();
            println!(
                "{name}, warm start {warm}: {:.1} ms for {samples} samples; cold {}, warm {}, \
                 fallbacks {}, steps/warm design {:.2}",
                elapsed.as_secs_f64() * 1e3,
                s.cold,
                s.warm,
                s.fallbacks,
                if s.warm > 0 { s.warm_steps as f64 / s.warm as f64 } else { 0.0 },
            );
        }
        let worst = stats.iter().copied().fold(0.0, f64::max);
        println!("{name}: largest relative gain difference warm vs cold {worst:.1e}");
    }
    Ok(())
}
