//! One 1 ms sample of the plant (SPEC §5.1 sample period) with Dahl and with LuGre friction,
//! one 10 ms sample of the virtual lab's plant (SPEC §5.2: asymmetric LuGre), and a whole
//! 20 s `sim-dahl` closed loop. The names carry the sub-step or sample count.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use friction_models::{
    AsymmetricLuGreParams, DahlParams, LuGreParams, MicroDamping, NoFriction, StribeckParams,
};
use furuta_dynamics::{Furuta, FurutaParams, FurutaState, SampledPlant};
use std::hint::black_box;

const L_POS: [f64; 4] = [-2.6042, -0.44718, -0.26726, -0.18520];
/// The lab's delivered position-mode gain: the ZOH + DARE design at h = 10 ms
/// (`experiments::modes::PositionMode`, `[-1.96991, -0.337309, -0.195060, -0.136276]`) times
/// the feedback factor 2 and the actuator gain 0.6 (`experiments::lab`).
const L_LAB: [f64; 4] = [-2.363_895, -0.404_771, -0.234_072, -0.163_531];

fn bench_sample<F: friction_models::FrictionModel>(
    c: &mut Criterion,
    name: &str,
    plant: &Furuta<F>,
    substeps: usize,
) {
    bench_sample_at(c, name, plant, substeps, 1e-3, &L_POS);
}

/// One sample of period `h` in the loop `u = −L x` with a ±0.05 N·m disturbance switching
/// every 0.5 s, so that the arm passes through stick and slip.
fn bench_sample_at<F: friction_models::FrictionModel>(
    c: &mut Criterion,
    name: &str,
    plant: &Furuta<F>,
    substeps: usize,
    h: f64,
    gain: &[f64; 4],
) {
    // Samples per half period of the disturbance, and per 20 s run.
    let half = (0.5 / h).round() as usize;
    let run = (20.0 / h).round() as usize;
    c.bench_function(&format!("{name}/{substeps}"), |b| {
        let mut x = FurutaState::at_rest(0.1);
        let mut k = 0usize;
        b.iter(|| {
            let m = x.mechanical();
            let u = -(gain[0] * m[0] + gain[1] * m[1] + gain[2] * m[2] + gain[3] * m[3]);
            let d = if (k / half) % 2 == 0 { 0.05 } else { -0.05 };
            k += 1;
            if plant.step(&mut x, black_box(u + d), h, substeps).is_err() || k % run == 0 {
                x = FurutaState::at_rest(0.1);
            }
            black_box(x.phi_dot)
        });
    });
}

/// The virtual lab's arm friction (`experiments::lab::friction` at the calibrated level
/// 0.5375): asymmetric LuGre, `σ0 = 20`, `σ1 = 0.02`, Stribeck curve per direction.
fn lab_friction() -> Option<friction_models::AsymmetricLuGre> {
    let s = 0.5375;
    let side = |fc: f64, fs: f64, fv: f64| StribeckParams {
        coulomb: fc * s,
        stiction: fs * s,
        stribeck_velocity: 0.1,
        exponent: 2.0,
        viscous: fv * s,
    };
    AsymmetricLuGreParams {
        sigma0: 20.0,
        sigma1: 0.02,
        micro_damping: MicroDamping::Constant,
        positive: side(0.12, 0.18, 0.04),
        negative: side(0.09, 0.14, 0.05),
    }
    .check()
    .ok()
}

/// The SPEC §5.1 `sim-dahl` run: 20 s of 1 ms samples under the LQ gain from θ = 0.1, at the
/// plant's default sub-step count ([`SampledPlant::step_sample`]), controller included.
fn scenario<F: friction_models::FrictionModel>(c: &mut Criterion, name: &str, plant: &Furuta<F>) {
    c.bench_function(&format!("{name}/20000"), |b| {
        b.iter(|| {
            let mut x = FurutaState::at_rest(0.1);
            for _ in 0..20_000 {
                let m = x.mechanical();
                let u = -(L_POS[0] * m[0] + L_POS[1] * m[1] + L_POS[2] * m[2] + L_POS[3] * m[3]);
                if plant.step_sample(&mut x, black_box(u), 1e-3).is_err() {
                    break;
                }
            }
            black_box(x.phi)
        });
    });
}

fn samples(c: &mut Criterion) {
    let params = FurutaParams::lund_2002();
    let Ok(dahl) = (DahlParams { sigma0: 2.0, coulomb: 0.1, viscous: 0.04 }).check() else {
        return;
    };
    let Ok(lugre) = (LuGreParams {
        sigma0: 1e5,
        sigma1: 0.1 * 1e5_f64.sqrt(),
        viscous: 0.04,
        coulomb: 0.05,
        stiction: 0.07,
        stribeck_velocity: 0.05,
        micro_damping: MicroDamping::Constant,
    })
    .check() else {
        return;
    };
    let none = Furuta::new(params, NoFriction);
    let dahl = Furuta::new(params, dahl);
    let lugre = Furuta::new(params, lugre);
    scenario(c, "sim_dahl_20s", &dahl);
    if let Some(lab) = lab_friction() {
        // The lab's default sub-step count at h = 10 ms (40: the bristle is not smooth
        // enough for 1 ms sub-steps).
        let lab = Furuta::new(params, lab);
        let n = lab.substeps_for(1e-2);
        bench_sample_at(c, "sample_10ms_lab_asym_lugre", &lab, n, 1e-2, &L_LAB);
        // As `experiments` runs it: the model behind `AnyFriction`.
        let any = Furuta::new(params, friction_models::AnyFriction::from(*lab.friction()));
        bench_sample_at(c, "sample_10ms_lab_asym_lugre_any", &any, n, 1e-2, &L_LAB);
    }
    for n in [1, 4] {
        bench_sample(c, "sample_1ms_nofriction", &none, n);
        bench_sample(c, "sample_1ms_dahl", &dahl, n);
        bench_sample(c, "sample_1ms_lugre_1e5", &lugre, n);
    }
}

criterion_group!(benches, samples);
criterion_main!(benches);
