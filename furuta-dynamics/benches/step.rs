//! One 1 ms sample of the plant (SPEC §5.1 sample period) with Dahl and with LuGre friction,
//! and a whole 20 s `sim-dahl` closed loop. The names carry the sub-step or sample count.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use friction_models::{DahlParams, LuGreParams, MicroDamping, NoFriction};
use furuta_dynamics::{Furuta, FurutaParams, FurutaState, SampledPlant};
use std::hint::black_box;

const L_POS: [f64; 4] = [-2.6042, -0.44718, -0.26726, -0.18520];

fn bench_sample<F: friction_models::FrictionModel>(
    c: &mut Criterion,
    name: &str,
    plant: &Furuta<F>,
    substeps: usize,
) {
    c.bench_function(&format!("{name}/{substeps}"), |b| {
        // A closed-loop trajectory so that the arm passes through stick and slip.
        let mut x = FurutaState::at_rest(0.1);
        let mut k = 0usize;
        b.iter(|| {
            let m = x.mechanical();
            let u = -(L_POS[0] * m[0] + L_POS[1] * m[1] + L_POS[2] * m[2] + L_POS[3] * m[3]);
            let d = if (k / 500) % 2 == 0 { 0.05 } else { -0.05 };
            k += 1;
            if plant.step(&mut x, black_box(u + d), 1e-3, substeps).is_err() || k % 20_000 == 0 {
                x = FurutaState::at_rest(0.1);
            }
            black_box(x.phi_dot)
        });
    });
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
        sigma2: 0.04,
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
    for n in [1, 4] {
        bench_sample(c, "sample_1ms_nofriction", &none, n);
        bench_sample(c, "sample_1ms_dahl", &dahl, n);
        bench_sample(c, "sample_1ms_lugre_1e5", &lugre, n);
    }
}

criterion_group!(benches, samples);
criterion_main!(benches);
