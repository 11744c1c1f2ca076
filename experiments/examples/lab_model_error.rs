//! Does an error in the pendulum model separate friction feedback from PI? The thesis lists
//! "model error in the pendulum itself" among the lab's imperfections (§7.5). Here the rig's
//! true pendulum differs from the `lund-2002` model that the design, the friction estimate
//! and the observer use (`ScenarioSpec::model`): the arm inertia or the pendulum's mass
//! (rod and tip, through `PhysicalParams`: it moves `Jp`, `γ`, `δ` and the arm inertia's
//! share of the pendulum) 20 % off. Each line gives the five methods' mean
//! `J` ± standard error on the calibrated member (family version 3's best, stored again by version 4) over 16 noise seeds (300–315, disjoint from
//! the calibration's and the report's), the observer at the calibrated gain, and the ratio
//! friction feedback / PI ± its first-order standard error (thesis 0.735).
//!
//! `cargo run --release -p experiments --example lab_model_error`

use experiments::calibration::evidence::mean_se;
use experiments::calibration::member_specs;
use experiments::lab::THESIS_J;
use experiments::lab::family::Member;
use experiments::spec::PlantSpec;
use furuta_dynamics::{FurutaParams, LumpedParams, PhysicalParams};

const SEEDS: std::ops::Range<u64> = 300..316;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let member = Member(experiments::lab::calibrated::BEST);
    let k = experiments::lab::calibrated::OBSERVER_GAIN;
    let n = FurutaParams::lund_2002().lumped();
    // The pendulum's mass enters Jp, γ, δ and, through the mass at the arm's tip, Ja.
    let mass = |f: f64| {
        let p = PhysicalParams::lund_2002();
        PhysicalParams { tip_mass: f * p.tip_mass, rod_mass: f * p.rod_mass, ..p }.lumped()
    };
    let cases: [(&str, LumpedParams); 5] = [
        ("no model error", n),
        ("arm inertia −20 %", LumpedParams { ja: 0.8 * n.ja, ..n }),
        ("arm inertia +20 %", LumpedParams { ja: 1.2 * n.ja, ..n }),
        ("pendulum mass −20 %", mass(0.8)),
        ("pendulum mass +20 %", mass(1.2)),
    ];
    print!("| true pendulum |");
    for (stem, t) in THESIS_J {
        print!(" {} ({t}) |", stem.trim_start_matches("lab-"));
    }
    println!(" ffb / PI |");
    println!("| --- |{}", " --- |".repeat(THESIS_J.len() + 1));
    for (label, plant) in cases {
        let mut js: Vec<Vec<f64>> = vec![Vec::new(); THESIS_J.len()];
        let mut fell = vec![0usize; THESIS_J.len()];
        for seed in SEEDS {
            let specs = member_specs(&member, seed, 20.0, k)?;
            for (i, mut spec) in specs.into_iter().take(THESIS_J.len()).enumerate() {
                spec.plant = PlantSpec::Lumped(plant);
                spec.model = Some(PlantSpec::Lund2002);
                match experiments::scenario::run(&spec)?.summary.j {
                    Some(j) => js[i].push(j),
                    None => fell[i] += 1,
                }
            }
        }
        print!("| {label} |");
        let mut means = Vec::new();
        for (i, v) in js.iter().enumerate() {
            match mean_se(v) {
                Some((m, se)) if fell[i] == 0 => {
                    means.push((m, se));
                    print!(" {m:.3} ± {se:.3} |");
                }
                _ => {
                    means.push((f64::NAN, f64::NAN));
                    print!(" fell in {} of {} |", fell[i], SEEDS.end - SEEDS.start);
                }
            }
        }
        // The ratio's standard error from the two means' (first order, errors taken as
        // independent: with the seeds paired, a positive correlation makes it an upper bound).
        let ((f, sf), (p, sp)) = (means[3], means[2]);
        let r = f / p;
        println!(" {r:.3} ± {:.3} |", r * ((sf / f).powi(2) + (sp / p).powi(2)).sqrt());
    }
    Ok(())
}
