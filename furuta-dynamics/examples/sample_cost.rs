//! On-CPU cost of one 1 ms sample under the SPEC §1.2 LQ loop, and of one 10 ms sample of the
//! virtual lab's plant (SPEC §5.2, asymmetric LuGre), independent of machine load.
//!
//! Criterion measures wall-clock time, which on a shared machine includes time the thread
//! waits for a core. This program reads the thread's on-CPU time from Linux's
//! `/proc/thread-self/schedstat` around 20 s closed-loop runs (20 000 samples of 1 ms, the
//! SPEC §5.1 scenario length), so the figure stays meaningful under load. Linux only.
//!
//! `cargo run --release -p furuta-dynamics --example sample_cost`

use std::hint::black_box;

use friction_models::{
    AnyFriction, AsymmetricLuGreParams, DahlParams, FrictionModel, LuGreParams, MicroDamping,
    NoFriction, StribeckParams,
};
use furuta_dynamics::{Furuta, FurutaParams, FurutaState, SampledPlant};

const L_POS: [f64; 4] = [-2.6042, -0.44718, -0.26726, -0.18520];
/// The lab's delivered gain at h = 10 ms (as in `benches/step.rs`: DARE gain × 2 × 0.6).
const L_LAB: [f64; 4] = [-2.363_895, -0.404_771, -0.234_072, -0.163_531];

fn cpu_ns() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    text.split_whitespace().next()?.parse().ok()
}

/// On-CPU nanoseconds per 1 ms sample over `runs` closed-loop runs of 20 s at the default
/// sub-step count (with a ±0.05 N·m disturbance every 0.5 s so that the arm sticks and slips).
fn per_sample<F: FrictionModel>(plant: &Furuta<F>, runs: u32) -> Option<f64> {
    per_sample_at(plant, runs, 1e-3, &L_POS)
}

/// [`per_sample`] at the sample period `h` under the gain `gain`.
fn per_sample_at<F: FrictionModel>(
    plant: &Furuta<F>,
    runs: u32,
    h: f64,
    gain: &[f64; 4],
) -> Option<f64> {
    let half = (0.5 / h).round() as usize;
    let samples = (20.0 / h).round() as usize;
    let start = cpu_ns()?;
    let mut sum = 0.0;
    for _ in 0..runs {
        let mut x = FurutaState::at_rest(0.1);
        for k in 0..samples {
            let m = x.mechanical();
            let u = -(gain[0] * m[0] + gain[1] * m[1] + gain[2] * m[2] + gain[3] * m[3]);
            let d = if (k / half) % 2 == 0 { 0.05 } else { -0.05 };
            plant.step_sample(&mut x, black_box(u + d), h).ok()?;
        }
        sum += x.phi;
    }
    black_box(sum);
    Some((cpu_ns()? - start) / (f64::from(runs) * samples as f64))
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let params = FurutaParams::lund_2002();
    let dahl = DahlParams { sigma0: 2.0, coulomb: 0.1, viscous: 0.04 }.check()?;
    let lugre = LuGreParams {
        sigma0: 1e5,
        sigma1: 0.1 * 1e5_f64.sqrt(),
        viscous: 0.04,
        coulomb: 0.05,
        stiction: 0.07,
        stribeck_velocity: 0.05,
        micro_damping: MicroDamping::Constant,
    }
    .check()?;
    let s = 0.5375;
    let side = |fc: f64, fs: f64, fv: f64| StribeckParams {
        coulomb: fc * s,
        stiction: fs * s,
        stribeck_velocity: 0.1,
        exponent: 2.0,
        viscous: fv * s,
    };
    // The lab's arm friction (`experiments::lab::friction` at the calibrated level).
    let lab = AsymmetricLuGreParams {
        sigma0: 20.0,
        sigma1: 0.02,
        micro_damping: MicroDamping::Constant,
        positive: side(0.12, 0.18, 0.04),
        negative: side(0.09, 0.14, 0.05),
    }
    .check()?;
    let none = Furuta::new(params, NoFriction);
    let lab = Furuta::new(params, lab);
    let dahl = Furuta::new(params, dahl);
    let lugre = Furuta::new(params, lugre);
    // Optional arguments: which cases to run (`none`, `dahl`, `lugre`, `lab`) and the run
    // count.
    let only = std::env::args().nth(1).unwrap_or_default();
    let runs = std::env::args().nth(2).and_then(|r| r.parse().ok()).unwrap_or(20);
    let wanted = |case: &str| only.is_empty() || only == "all" || only == case;
    let report = |name: &str, n: usize, t: Option<f64>| match t {
        Some(t) => println!("{name:>22} ({n} sub-steps): {t:7.1} ns per sample on-CPU"),
        None => println!("{name:>22}: no figure (schedstat unreadable or step failed)"),
    };
    if wanted("none") {
        report("frictionless", none.substeps_for(1e-3), per_sample(&none, runs));
    }
    if wanted("dahl") {
        report("Dahl sigma0 = 2", dahl.substeps_for(1e-3), per_sample(&dahl, runs));
    }
    if wanted("lugre") {
        report("LuGre sigma0 = 1e5", lugre.substeps_for(1e-3), per_sample(&lugre, runs));
        // One sub-step per 1 ms sample: J within 1e-4 of DOPRI5 for this friction (see
        // `convergence_study` and tests/integrator.rs).
        let one = lugre.clone().with_max_substep(1e-3)?;
        report("LuGre sigma0 = 1e5", one.substeps_for(1e-3), per_sample(&one, runs));
    }
    if wanted("lab") {
        let name = "lab, 10 ms sample";
        report(name, lab.substeps_for(1e-2), per_sample_at(&lab, runs, 1e-2, &L_LAB));
        // As `experiments` runs it: the model behind `AnyFriction`.
        let any = Furuta::new(params, AnyFriction::from(*lab.friction()));
        let name = "lab via AnyFriction";
        report(name, any.substeps_for(1e-2), per_sample_at(&any, runs, 1e-2, &L_LAB));
    }
    Ok(())
}
