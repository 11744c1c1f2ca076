//! One 20 s closed-loop run (20 000 samples at h = 1 ms) of `sim-dahl-pos` and of
//! `sim-dahl-vel` (velocity design recomputed every sample), as `experiments::scenario::run`
//! does it (build, simulate, record the trace). Targets: ≤ 5 ms and ≤ 20 ms.
//!
//! The calibrated lab: one 20 s run of `lab-none-pos` (2000 samples of 10 ms, through
//! `scenario::run`), and the rig's sample alone (`lab_sample`: 2000 samples of the
//! calibrated `LabRig` under the lab's LQ gain with a ±0.05 N·m square-wave disturbance
//! every 0.5 s, so that the arm sticks and slips), each at [`experiments::lab::SUBSTEPS`]
//! plant sub-steps per sample and at the plant's default of 40, side by side (issue 12,
//! item 6: the lab's sample 2× cheaper).
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use furuta_dynamics::friction_models::AnyFriction;
use furuta_dynamics::{FurutaState, SampledPlant};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("closed_loop");
    g.sample_size(10);
    for id in ["sim-dahl-pos", "sim-dahl-vel"] {
        let spec = experiments::registry::find(id).unwrap();
        g.bench_function(format!("{id}/20000"), |b| {
            b.iter(|| black_box(experiments::scenario::run(black_box(&spec)).unwrap().summary.j));
        });
    }
    for substeps in [40, experiments::lab::SUBSTEPS] {
        let mut spec = experiments::registry::find("lab-none-pos").unwrap();
        spec.substeps = Some(substeps);
        g.bench_function(format!("lab-none-pos/substeps={substeps}"), |b| {
            b.iter(|| black_box(experiments::scenario::run(black_box(&spec)).unwrap().summary.j));
        });
    }
    g.finish();

    let mut g = c.benchmark_group("lab_sample");
    g.sample_size(20);
    let spec = experiments::registry::find("lab-none-pos").unwrap();
    let (plant, _) = experiments::build::plant(&spec).unwrap();
    // The monomorphic friction, as `experiments::build::simulate` runs the lab's.
    let AnyFriction::AsymmetricLuGre(friction) = *plant.friction() else {
        panic!("the calibrated lab's friction is asymmetric LuGre")
    };
    let actuator = experiments::build::actuator(&spec).unwrap();
    let rig_spec = spec.rig.unwrap();
    // The lab's delivered gain at h = 10 ms: DARE gain × 2 × 0.6 (furuta-dynamics' benches).
    let gain = [-2.363_895, -0.404_771, -0.234_072, -0.163_531];
    for substeps in [40, 20, 10] {
        g.bench_function(format!("calibrated/substeps={substeps}/2000"), |b| {
            b.iter(|| {
                // A fresh rig per run: its delay line and clock are per-run state.
                let rig = experiments::lab::LabRig::new(
                    *plant.params(),
                    friction,
                    rig_spec,
                    actuator,
                    substeps,
                    0.0,
                )
                .unwrap();
                let mut x = FurutaState::at_rest(0.05);
                for k in 0..2000 {
                    let m = x.mechanical();
                    let u = -(gain[0] * m[0] + gain[1] * m[1] + gain[2] * m[2] + gain[3] * m[3]);
                    let d = if (k / 50) % 2 == 0 { 0.05 } else { -0.05 };
                    rig.step_sample(&mut x, black_box(u + d), 0.01).unwrap();
                }
                black_box(x.phi)
            });
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
