//! Convergence of the closed-loop cost `J` (SPEC §6, position mode, the LQ gain of SPEC §1.2)
//! with the number of sub-steps per sample, for the simulation scenarios' Dahl friction at
//! `h = 1 ms` and a stiff LuGre friction at the lab's `h = 10 ms`.
//!
//! Run with `cargo run --release -p furuta-dynamics --example convergence_study`.

use friction_models::{
    CoulombViscousParams, DahlParams, FilteredParams, FrictionModel, LuGreParams, MicroDamping,
};
use furuta_dynamics::{DoPriOptions, DynamicsError, Furuta, FurutaParams, FurutaState};

const L_POS: [f64; 4] = [-2.6042, -0.44718, -0.26726, -0.18520];

fn cost<F: FrictionModel>(
    p: &Furuta<F>,
    h: f64,
    n: usize,
    horizon: f64,
) -> Result<f64, DynamicsError> {
    let q = [100.0, 1.0, 5.0, 0.1];
    let mut x = FurutaState::at_rest(0.1);
    let mut j = 0.0;
    for _ in 0..(horizon / h).round() as usize {
        let m = x.mechanical();
        let u: f64 = -(0..4).map(|i| L_POS[i] * m[i]).sum::<f64>();
        j += h * ((0..4).map(|i| q[i] * m[i] * m[i]).sum::<f64>() + 70.0 * u * u);
        p.step(&mut x, u, h, n)?;
    }
    Ok(j / horizon)
}

fn study<F: FrictionModel>(
    name: &str,
    p: &Furuta<F>,
    h: f64,
    counts: &[usize],
) -> Result<(), DynamicsError> {
    let reference = cost(p, h, 400, 20.0)?;
    println!("{name}, h = {h} s, reference J (400 sub-steps) = {reference:.10}");
    for &n in counts {
        let j = cost(p, h, n, 20.0)?;
        println!(
            "  {n:4} sub-steps: J = {j:.10}, relative error {:.2e}",
            (j - reference).abs() / reference
        );
    }
    Ok(())
}

/// `J` over 20 s of 1 ms samples with a ±0.05 N·m disturbance switching every 0.5 s (stick and
/// slip), each sample advanced by `step`.
fn disturbed_cost(
    mut step: impl FnMut(&mut FurutaState, f64) -> Result<(), DynamicsError>,
) -> Result<f64, DynamicsError> {
    let (h, horizon) = (1e-3, 20.0);
    let q = [100.0, 1.0, 5.0, 0.1];
    let mut x = FurutaState::at_rest(0.1);
    let mut j = 0.0;
    for k in 0..20_000usize {
        let m = x.mechanical();
        let u: f64 = -(0..4).map(|i| L_POS[i] * m[i]).sum::<f64>();
        j += h * ((0..4).map(|i| q[i] * m[i] * m[i]).sum::<f64>() + 70.0 * u * u);
        let d = if (k / 500) % 2 == 0 { 0.05 } else { -0.05 };
        step(&mut x, u + d)?;
    }
    Ok(j / horizon)
}

/// The stiff LuGre benchmark case against the adaptive integrator (DOPRI5, rtol 1e-10).
fn against_adaptive<F: FrictionModel>(
    name: &str,
    p: &Furuta<F>,
    counts: &[usize],
) -> Result<(), DynamicsError> {
    let opts = DoPriOptions {
        rtol: 1e-10,
        atol: 1e-13,
        max_steps: 100_000_000,
        ..DoPriOptions::default()
    };
    let reference = disturbed_cost(|x, u| p.step_adaptive(x, u, 1e-3, &opts).map(drop))?;
    println!("{name}, stick-slip, h = 0.001 s, 20 s, DOPRI5 reference J = {reference:.10}");
    for &n in counts {
        let j = disturbed_cost(|x, u| p.step(x, u, 1e-3, n))?;
        println!(
            "  {n:4} sub-steps: J = {j:.10}, relative error {:.2e}",
            (j - reference).abs() / reference
        );
    }
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let params = FurutaParams::lund_2002();
    let dahl = DahlParams { sigma0: 2.0, coulomb: 0.1, viscous: 0.04 }.check()?;
    study("Dahl (SPEC §5.1)", &Furuta::new(params, dahl), 1e-3, &[1, 2, 4, 8, 16])?;
    let map = CoulombViscousParams { coulomb: 0.1, viscous: 0.04 }.check()?;
    let filtered = FilteredParams { map, time_constant: 0.01 }.check()?;
    study(
        "filtered static map (SPEC §5.1 sim-static)",
        &Furuta::new(params, filtered),
        1e-3,
        &[1, 4, 16, 64],
    )?;
    for sigma0 in [1e5, 1e6] {
        let lugre = LuGreParams {
            sigma0,
            sigma1: 0.1 * sigma0.sqrt(),
            viscous: 0.04,
            coulomb: 0.05,
            stiction: 0.07,
            stribeck_velocity: 0.05,
            micro_damping: MicroDamping::Constant,
        }
        .check()?;
        let p = Furuta::new(params, lugre);
        study(&format!("LuGre sigma0 = {sigma0:e}"), &p, 1e-2, &[1, 10, 40, 80])?;
        study(&format!("LuGre sigma0 = {sigma0:e}"), &p, 1e-3, &[1, 4, 16])?;
        against_adaptive(&format!("LuGre sigma0 = {sigma0:e}"), &p, &[1, 2, 4, 16, 64])?;
    }
    Ok(())
}
