//! Identification walk-through: the thesis's Dahl scenario in closed loop (position mode,
//! h = 1 ms, LQ gain of SPEC §1.2), then the staged LuGre identification on the hanging
//! pendulum. Run with `cargo run --release -p estimation --example identify`.

use estimation::{
    DahlIdentifier, FrictionEstimator, IdentificationPlan, LuGreIdentification, RecursiveEstimator,
};
use friction_models::{DahlParams, LuGreParams, MicroDamping};
use furuta_dynamics::{Furuta, FurutaParams, FurutaState};

const L: [f64; 4] = [-2.6042, -0.44718, -0.26726, -0.18520];

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let h = 1e-3;
    let params = FurutaParams::lund_2002();

    // 1. Dahl identification from the limit cycle of the upright pendulum.
    let truth = DahlParams { sigma0: 2.0, coulomb: 0.1, viscous: 0.04 };
    let plant = Furuta::new(params, truth.check()?);
    let mut x = FurutaState::at_rest(0.1);
    let mut estimator = FrictionEstimator::new(params, h)?;
    let mut dahl = DahlIdentifier::new(h, true)?;
    let mut u_prev = 0.0;
    for _ in 0..20_000 {
        if let Some(f) = estimator.update(&x.mechanical(), u_prev) {
            dahl.update(&estimator.velocity(), f)?;
        }
        let m = x.mechanical();
        let u = -(L[0] * m[0] + L[1] * m[1] + L[2] * m[2] + L[3] * m[3]);
        plant.step(&mut x, u, h, 10)?;
        u_prev = u;
    }
    let id = dahl.try_estimate()?;
    println!("Dahl (true sigma0 = 2, fc = 0.1, fv = 0.04), position-mode limit cycle, 20 s:");
    println!("  symmetric: {:?}", id.symmetric);
    println!("  per direction: {:?}", dahl.try_estimate_directions()?);

    // 2. Staged LuGre identification.
    let lugre = LuGreParams {
        sigma0: 30.0,
        sigma1: 0.05,
        viscous: 0.04,
        coulomb: 0.1,
        stiction: 0.15,
        stribeck_velocity: 0.1,
        micro_damping: MicroDamping::Constant,
    };
    let est = LuGreIdentification::run(params, lugre.check()?, &IdentificationPlan::default())?;
    let e = est.relative_errors(&lugre);
    println!("\nLuGre staged identification ({} constant-velocity runs):", est.steady_points.len());
    println!(
        "  {:<18} {:>12} {:>12} {:>10} {:>12}",
        "parameter", "true", "estimate", "error", "std error"
    );
    let rows = [
        ("fc", lugre.coulomb, est.params.coulomb, e.coulomb),
        ("fs", lugre.stiction, est.params.stiction, e.stiction),
        ("vs", lugre.stribeck_velocity, est.params.stribeck_velocity, e.stribeck_velocity),
        ("viscous", lugre.viscous, est.params.viscous, e.viscous),
        ("sigma0", lugre.sigma0, est.params.sigma0, e.sigma0),
        ("sigma1", lugre.sigma1, est.params.sigma1, e.sigma1),
    ];
    let stderr = est
        .stribeck
        .report
        .parameters
        .iter()
        .chain(&est.dynamic_report.parameters)
        .map(|p| p.std_error)
        .collect::<Vec<_>>();
    for ((name, t, v, err), s) in rows.iter().zip(stderr) {
        println!("  {name:<18} {t:>12.6} {v:>12.6} {:>9.4}% {s:>12.2e}", 100.0 * err);
    }
    println!("  sigma0 from the presliding slope: {:.4}", est.presliding_stiffness);
    println!(
        "  Stribeck fit: singular values {:.3?}, weakest direction (fc, fs, vs, viscous) {:.3?}",
        est.stribeck.report.singular_values, est.stribeck.report.weakest_direction
    );
    println!(
        "  dynamic fit: singular values {:.3?}, condition {:.1}",
        est.dynamic_report.singular_values,
        est.dynamic_report.condition_number()
    );
    Ok(())
}
