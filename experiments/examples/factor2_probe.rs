//! Can a weak actuator explain the thesis's factor 2 on this family? Around the calibrated
//! member, the actuator gain is lowered below the family's bound (0.4) and the friction level
//! and the disturbance torque re-set, and each point is scored on the two things the thesis
//! says at once: the bare state feedback (no compensation) falls without the factor
//! (`calibration::procedure_checks`, `factor-2`), and with it the five J are the thesis's.
//!
//! `cargo run --release -p experiments --features parallel --example factor2_probe`
//!
//! Prints, per point: the runs that fell at factor 1, then each method's mean J ± standard
//! error over the seeds at factor 2 with its deviation from the thesis, and the method pairs
//! in the thesis's order. The observer's gain is tuned over its grid at every point, as in the calibration.

use experiments::calibration::evidence::{mean_j, pairs_in_order};
use experiments::calibration::{ObserverGain, procedure_checks, run_member};
use experiments::lab::THESIS_J;
use experiments::lab::family::{Member, PARAMETERS};

const SEEDS: [u64; 4] = [0, 1, 2, 3];
const GAINS: [f64; 3] = [0.2, 0.25, 0.3];
/// Multiples of the calibrated member's friction level.
const FRICTION: [f64; 4] = [0.5, 0.75, 1.0, 1.5];
/// Constant torque on the arm (N·m); the calibrated member has about 0.03.
const TORQUE: [f64; 3] = [0.0, 0.015, 0.03];

fn index(name: &str) -> Result<usize, String> {
    PARAMETERS.iter().position(|p| p.name == name).ok_or_else(|| format!("no parameter {name}"))
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let parallel = cfg!(feature = "parallel");
    let base = Member(experiments::lab::calibrated::BEST);
    let (gain, scale, torque) =
        (index("actuator_gain")?, index("friction_scale")?, index("disturbance_torque")?);
    print!("{:<6} {:<9} {:<7} {:<9}", "gain", "friction", "torque", "f=1 fell");
    for (stem, t) in THESIS_J {
        print!(" {:>24}", format!("{} ({t})", stem.trim_start_matches("lab-")));
    }
    println!(" pairs");
    let mut both = 0;
    for g in GAINS {
        for f in FRICTION {
            for d in TORQUE {
                let mut m = base;
                m.0[gain] = g;
                m.0[scale] = base.0[scale] * f;
                m.0[torque] = d;
                let (runs, k) = run_member(&m, &SEEDS, 20.0, parallel, ObserverGain::Tuned)?;
                let checks = procedure_checks(&m, k, &SEEDS, 20.0, parallel)?;
                let fell = checks.iter().find(|c| c.id == "factor-2").map_or(0, |c| c.fallen);
                let js = mean_j(&runs);
                let means: Vec<f64> = js.iter().map(|x| x.0).collect();
                print!("{g:<6} {f:<9} {d:<7} {:<9}", format!("{fell}/{}", SEEDS.len()));
                let mut within = 0;
                for ((_, t), (j, se)) in THESIS_J.iter().zip(js) {
                    let dev = 100.0 * (j - t) / t;
                    if dev.abs() <= 20.0 {
                        within += 1;
                    }
                    print!(" {:>24}", format!("{j:.2} ± {se:.2} ({dev:+.0} %)"));
                }
                println!(" {}", pairs_in_order(&means));
                if 2 * fell >= SEEDS.len() && within == THESIS_J.len() {
                    both += 1;
                }
            }
        }
    }
    println!(
        "points where the bare feedback falls at factor 1 in at least half the runs and every J is within 20 %: {both} of {}",
        GAINS.len() * FRICTION.len() * TORQUE.len()
    );
    Ok(())
}
