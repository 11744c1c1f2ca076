//! Is friction feedback's miss on the calibrated lab an artefact of the two numbers the
//! thesis leaves to us or fixes by hand? The saturation level of the estimate is not given
//! (SPEC §3.2 fixes 0.3 N·m), and the filter's time constant is the thesis's 0.05 s, which it
//! says could be chosen better (§7.4). This example runs `lab-ffb-pos` on the calibrated
//! member over a grid of both and prints the mean `J` ± standard error over 16 noise seeds
//! (300–315, disjoint from the calibration's and the report's), beside the thesis's 0.512.
//!
//! `cargo run --release -p experiments --example ffb_saturation`

use experiments::calibration::evidence::mean_se;
use experiments::calibration::member_specs;
use experiments::lab::family::Member;
use experiments::spec::CompensatorSpec;

const SEEDS: std::ops::Range<u64> = 300..316;
const SATURATIONS: [f64; 6] = [0.05, 0.1, 0.2, 0.3, 0.5, 1.0];
const TIME_CONSTANTS: [f64; 3] = [0.025, 0.05, 0.1];
const THESIS_FFB: f64 = 0.512;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let member = Member(experiments::lab::calibrated::BEST);
    let k = experiments::lab::calibrated::OBSERVER_GAIN;
    print!("| saturation (N·m) |");
    for tc in TIME_CONSTANTS {
        print!(" τ = {tc} s |");
    }
    println!("\n| --- |{}", " --- |".repeat(TIME_CONSTANTS.len()));
    for sat in SATURATIONS {
        print!("| {sat} |");
        for tc in TIME_CONSTANTS {
            let mut js = Vec::new();
            let mut fell = 0;
            for seed in SEEDS {
                // Index 3 of `member_specs` is `lab-ffb-pos`.
                let mut spec = member_specs(&member, seed, 20.0, k)?.swap_remove(3);
                let CompensatorSpec::FrictionFeedback { saturation, time_constant } =
                    &mut spec.compensator
                else {
                    return Err(format!("{} is not friction feedback", spec.id).into());
                };
                *saturation = sat;
                *time_constant = tc;
                match experiments::scenario::run(&spec)?.summary.j {
                    Some(j) => js.push(j),
                    None => fell += 1,
                }
            }
            match mean_se(&js) {
                Some((m, se)) if fell == 0 => {
                    print!(" {m:.3} ± {se:.3} ({:+.0} %) |", 100.0 * (m / THESIS_FFB - 1.0));
                }
                _ => print!(" fell in {fell} of {} |", SEEDS.end - SEEDS.start),
            }
        }
        println!();
    }
    Ok(())
}
