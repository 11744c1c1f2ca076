//! Why the lab's PI loses the pendulum in velocity tracking: the largest integral gain `Ki`
//! for which the linearised velocity-mode PI loop is stable (`calibration::margin`), with exact
//! (analog) velocities and with backward differences of the sampled angles, at arm speeds
//! 0 … 1 rad/s (the reference's range), and the spectral radius at the thesis's `Ki = 60`;
//! then the loop gains `f g` at which the bare position-mode state feedback is stable.
//!
//! `cargo run --release -p experiments --example pi_velocity_margin [g]` (default: the
//! calibrated lab's actuator gain)

use experiments::calibration::margin::{PiVelocityLoop, PositionLoop, VelocitySource};
use experiments::lab::{FEEDBACK_FACTOR, SAMPLE_PERIOD, calibrated};
use furuta_dynamics::FurutaParams;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let g = match std::env::args().nth(1) {
        Some(s) => s.parse()?,
        None => calibrated().actuator().gain,
    };
    let lp = |velocities| PiVelocityLoop {
        params: FurutaParams::lund_2002(),
        sample_period: SAMPLE_PERIOD,
        factor: FEEDBACK_FACTOR,
        actuator_gain: g,
        velocities,
    };
    println!("actuator gain g = {g:.4}, factor f = {FEEDBACK_FACTOR}, h = {SAMPLE_PERIOD} s\n");
    println!(
        "| φ̇0 (rad/s) | exact: Ki max | exact: ρ at Ki = 60 | differences: Ki max | differences: ρ at Ki = 60 |"
    );
    println!("| --- | --- | --- | --- | --- |");
    for w in [0.0, 0.25, 0.5, 0.75, 1.0] {
        let mut cells = Vec::new();
        for source in [VelocitySource::Exact, VelocitySource::BackwardDifference] {
            let k = lp(source).critical_ki(w, 1000.0)?;
            cells.push(k.map_or_else(|| "unstable at any Ki".to_owned(), |k| format!("{k:.1}")));
            cells.push(format!("{:.4}", lp(source).spectral_radius(w, 60.0)?));
        }
        println!("| {w:.2} | {} |", cells.join(" | "));
    }
    // The bare position-mode feedback (the thesis's factor 2): its stable loop gains f g.
    println!("\nbare position-mode state feedback, stable loop gains f g:");
    for source in [VelocitySource::Exact, VelocitySource::BackwardDifference] {
        let lp = PositionLoop {
            params: FurutaParams::lund_2002(),
            sample_period: SAMPLE_PERIOD,
            velocities: source,
        };
        match lp.stable_loop_gains(0.01, 100.0)? {
            Some((a, b)) => println!(
                "{source:?}: {a:.4} … {b:.4} (factor 1 needs g > {a:.4}; factor 2 needs g in {:.4} … {:.4})",
                a / 2.0,
                b / 2.0
            ),
            None => println!("{source:?}: none in 0.01 … 100"),
        }
    }
    Ok(())
}
