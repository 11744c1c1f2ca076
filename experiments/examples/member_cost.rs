//! The calibration's evidence for one family member: mean `J` ± s.e. per method beside the
//! thesis, and every cost item (value, target, met, cost), with the observer gain tuned on
//! the same seeds as in the calibration's cost, and the §7 procedure checks. The member is the calibrated one, changed
//! by `name=value` arguments (parameter names of `lab::family::PARAMETERS`); `seeds=a..b`
//! picks the noise seeds (default `0..4`, the calibration's).
//!
//! `cargo run --release -p experiments --features parallel --example member_cost -- analog_velocity=1`

use experiments::calibration::evidence::{Held, cost, evaluate, mean_j};
use experiments::calibration::{ObserverGain, procedure_checks, run_member_with, sim_amplitude};
use experiments::lab::THESIS_J;
use experiments::lab::family::{Member, PARAMETERS};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut member = Member(experiments::lab::calibrated::BEST);
    let mut seeds: Vec<u64> = (0..4).collect();
    for arg in std::env::args().skip(1) {
        let (name, value) = arg.split_once('=').ok_or("arguments are name=value")?;
        if name == "seeds" {
            let (a, b) = value.split_once("..").ok_or("seeds=a..b")?;
            seeds = (a.parse()?..b.parse()?).collect();
            continue;
        }
        let i = PARAMETERS
            .iter()
            .position(|p| p.name == name)
            .ok_or_else(|| format!("no parameter {name}"))?;
        member.0[i] = value.parse()?;
    }
    let horizon = 20.0;
    let (runs, k) = run_member_with(
        &member,
        &seeds,
        horizon,
        cfg!(feature = "parallel"),
        ObserverGain::Tuned,
        true,
    )?;
    println!("observer gain k = {k} (tuned on seeds {seeds:?})");
    for (s, r) in seeds.iter().zip(&runs) {
        println!("seed {s}: identified Dahl parameters {:?}", r.dahl);
    }
    for ((stem, thesis), (m, se)) in THESIS_J.iter().zip(mean_j(&runs)) {
        let dev = 100.0 * (m - thesis) / thesis;
        println!("{stem:<20} J {m:.3} ± {se:.3}   thesis {thesis:.3}   {dev:+.0} %");
    }
    let items = evaluate(&runs, sim_amplitude(horizon)?, Held::None);
    for i in &items {
        println!(
            "{:<18} value {:>9.4}  target {:>7.3}  {}  cost {:>8.3}",
            i.id,
            i.value,
            i.target,
            if i.met { "met   " } else { "missed" },
            i.cost
        );
    }
    println!("total cost {:.3}", cost(&items));
    for c in procedure_checks(&member, k, &seeds, horizon, cfg!(feature = "parallel"))? {
        let verdict = if c.met() { "met" } else { "missed" };
        println!("check {:<17} fell {} ({verdict})", c.id, c.fell_text());
    }
    Ok(())
}
