//! Sub-step convergence of the calibrated virtual lab: each method's position-mode `J`, mean
//! ± standard error over noise seeds, at several plant sub-step counts per 10 ms sample.
//!
//! The lab is chaotic (stick–slip under quantised, noisy sensors): one seed's `J` moves with
//! any change of the numerics, so the sub-step count is judged by seed means, against the
//! finest count. This is the study behind [`experiments::lab::SUBSTEPS`].
//!
//! `cargo run --release -p experiments --features parallel --example lab_substeps [SEEDS [N …]]`
//! (default: 64 seeds from 300 (disjoint from the calibration, report and test seeds), N = 10 20 40 80 160 320; a markdown table).

use experiments::calibration::member_specs;
use experiments::lab::{THESIS_J, calibrated};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1).map(|a| a.parse::<u64>());
    let seeds = args.next().transpose()?.unwrap_or(64);
    let counts: Vec<u64> = args.collect::<Result<_, _>>()?;
    let counts = if counts.is_empty() { vec![10, 20, 40, 80, 160, 320] } else { counts };
    let member = calibrated();
    let k = calibrated::OBSERVER_GAIN;
    let header: Vec<&str> = THESIS_J.iter().map(|(stem, _)| *stem).collect();
    println!("| sub-steps | {} | wall |", header.join(" | "));
    println!("| --- |{} --- |", " --- |".repeat(header.len()));
    for n in counts {
        let mut specs = Vec::new();
        for seed in 300..300 + seeds {
            for mut s in member_specs(&member, seed, 20.0, k)?.into_iter().take(THESIS_J.len()) {
                s.substeps = Some(usize::try_from(n)?);
                specs.push(s);
            }
        }
        let t0 = std::time::Instant::now();
        let js = experiments::runs::map_ordered(&specs, cfg!(feature = "parallel"), |s| {
            Ok(experiments::scenario::run(s).ok().and_then(|r| r.summary.j))
        })?;
        let wall = t0.elapsed().as_secs_f64();
        let cells: Vec<String> = (0..THESIS_J.len())
            .map(|i| {
                let v: Vec<f64> =
                    js.iter().skip(i).step_by(THESIS_J.len()).flatten().copied().collect();
                let len = v.len() as f64;
                let m = v.iter().sum::<f64>() / len;
                let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (len - 1.0);
                let fell = if v.len() < seeds as usize {
                    format!(" ({} fell)", seeds as usize - v.len())
                } else {
                    String::new()
                };
                format!("{m:.3} ± {:.3}{fell}", (var / len).sqrt())
            })
            .collect();
        println!("| {n} | {} | {wall:.1} s |", cells.join(" | "));
    }
    Ok(())
}
