//! Local sensitivity of the virtual lab's five `J` to each family parameter, around the
//! calibrated member (or a member given as `DIM` comma-separated values): for each parameter,
//! the change of `ln J` per method when its unit coordinate moves by ±`STEP`, averaged over
//! noise seeds. Shows which effects can move which method, i.e. what the evidence can
//! determine.
//!
//! `cargo run --release -p experiments --features parallel --example lab_sensitivity [v1,…,v21]`

use experiments::calibration::evidence::mean_j;
use experiments::calibration::{ObserverGain, run_member};
use experiments::lab::THESIS_J;
use experiments::lab::family::{DIM, Member, PARAMETERS};

const STEP: f64 = 0.15;
const SEEDS: [u64; 4] = [0, 1, 2, 3];

fn js(m: &Member) -> Result<[f64; 5], experiments::ExperimentError> {
    // The observer tuned over its grid at every point, as in the calibration's cost.
    let (runs, _) = run_member(m, &SEEDS, 20.0, cfg!(feature = "parallel"), ObserverGain::Tuned)?;
    Ok(mean_j(&runs).map(|x| x.0))
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let base = match std::env::args().nth(1) {
        Some(s) => {
            let v: Vec<f64> = s.split(',').map(str::parse).collect::<Result<_, _>>()?;
            let arr: [f64; DIM] = v.try_into().map_err(|_| format!("need {DIM} values"))?;
            Member(arr)
        }
        None => Member(experiments::lab::calibrated::BEST),
    };
    let j0 = js(&base)?;
    print!("{:<22}", "base J");
    for j in j0 {
        print!(" {j:>8.3}");
    }
    println!();
    print!("{:<22}", "thesis");
    for (_, t) in THESIS_J {
        print!(" {t:>8.3}");
    }
    println!();
    print!("{:<22}", "needed dlnJ");
    for ((_, t), j) in THESIS_J.iter().zip(j0) {
        print!(" {:>8.3}", (t / j).ln());
    }
    println!();
    let u0 = base.to_unit();
    for (i, p) in PARAMETERS.iter().enumerate() {
        for dir in [-1.0, 1.0] {
            let mut u = u0.clone();
            u[i] = (u[i] + dir * STEP).clamp(0.0, 1.0);
            if (u[i] - u0[i]).abs() < 1e-12 {
                continue;
            }
            let m = Member::from_unit(&u);
            let j = js(&m)?;
            print!("{:<18}{:>+4.2}", p.name, u[i] - u0[i]);
            for (a, b) in j.iter().zip(j0) {
                print!(" {:>+8.3}", (a / b).ln());
            }
            println!("   ({:.4})", m.0[i]);
        }
    }
    Ok(())
}
