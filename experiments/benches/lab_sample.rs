//! The virtual lab's plant sample: the calibrated [`LabRig`] at
//! [`experiments::lab::SUBSTEPS`] = 10 plant sub-steps per 10 ms sample
//! (`lab_sample/10_substeps/2000`) and at the plant's own default of 40
//! (`lab_sample/40_substeps/2000`), 2000 samples (a 20 s run) each under the lab's LQ gain
//! with a ±0.05 N·m square-wave disturbance every 0.5 s, so that the arm sticks and slips
//! as in the lab's runs.
//!
//! # The floor, beside the measured cost
//!
//! Counted over this very run (`tests/lab_pinned.rs` counts the friction evaluations with a
//! counting wrapper and asserts them), per plant sub-step at 10 sub-steps:
//!
//! | | needed (floor) | done |
//! | --- | --- | --- |
//! | held mean force `F̄(v̄)` (Stribeck `exp` + bristle-relaxation `exp`) | 1 | 4.26 (slope probe 2, secant 2.26) |
//! | bristle update at the RK4 end velocity (2 `exp`) | 1 | 0.96 (4 % of the sub-steps are explicit RK4) |
//! | force and rate for the explicit path's probes and stages (1 `exp`) | 0 | 2.60 |
//! | pendulum `sin_cos` (the four RK4 stages by angle addition, ≈ 25 flops each) | 1 | 1 |
//! | rig chunk: ripple and cogging `sin`, warm-up `exp` | 2 `sin` + 1 `exp` | the same |
//! | motor lag `e^{−Δ/τ_m}` | 0.1 (once per sample) | 0.1 (was 1: once per chunk) |
//! | flops: four `accel_terms` (≈ 20 flops and a division each), RK4, the solve | ≈ 250 | ≈ 250 + ≈ 30 per evaluation |
//!
//! So the floor of one sub-step is 5 `exp`, 2 `sin`, 1 `sin_cos` and ≈ 250 flops
//! (≈ 8 calls of ≈ 10–20 ns and ≈ 100 ns of dependent arithmetic: ≈ 0.2 µs), and of one
//! sample ten times that, ≈ 2 µs; the code does at most 14.0 `exp` per sub-step (17.6
//! before the level wrapper passed `force_and_rate` on and the lag's `exp` was hoisted),
//! fewer where the curve or the relaxation has saturated. The gap to the floor is the
//! held-force solve (3.26 evaluations beyond the one needed) and the explicit path's
//! probing: closing it changes the floating-point evaluation, and the lab is chaotic (a
//! rounding-level change moves single runs' J by −11 … +6 %), so it moves every stored lab
//! number (experiments README, "Cost"). The measured cost is in that table.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use experiments::lab::LabRig;
use furuta_dynamics::friction_models::{AnyFriction, FrictionModel};
use furuta_dynamics::{FurutaState, SampledPlant};
use std::hint::black_box;

/// The lab's delivered gain at h = 10 ms: DARE gain × 2 × 0.6 (furuta-dynamics' benches).
const GAIN: [f64; 4] = [-2.363_895, -0.404_771, -0.234_072, -0.163_531];
const SAMPLES: usize = 2000;

/// `SAMPLES` samples of `rig` from a 0.05 rad pendulum offset; the final arm angle.
fn run<F: FrictionModel>(rig: &LabRig<F>) -> f64 {
    let mut x = FurutaState::at_rest(0.05);
    for k in 0..SAMPLES {
        let m = x.mechanical();
        let u = -(GAIN[0] * m[0] + GAIN[1] * m[1] + GAIN[2] * m[2] + GAIN[3] * m[3]);
        let d = if (k / 50) % 2 == 0 { 0.05 } else { -0.05 };
        rig.step_sample(&mut x, black_box(u + d), 0.01).unwrap();
    }
    x.phi
}

fn bench(c: &mut Criterion) {
    let spec = experiments::registry::find("lab-none-pos").unwrap();
    let (plant, _) = experiments::build::plant(&spec).unwrap();
    // The monomorphic friction, as `experiments::build::simulate` runs the lab's.
    let AnyFriction::AsymmetricLuGre(friction) = *plant.friction() else {
        panic!("the calibrated lab's friction is asymmetric LuGre")
    };
    let actuator = experiments::build::actuator(&spec).unwrap();
    let rig_spec = spec.rig.unwrap();
    let mut g = c.benchmark_group("lab_sample");
    g.sample_size(20);
    // The lab's count, and the plant's own default (its 0.25 ms rule for stiff friction).
    for substeps in [experiments::lab::SUBSTEPS, 40] {
        g.bench_function(format!("{substeps}_substeps/{SAMPLES}"), |b| {
            b.iter(|| {
                // A fresh rig per run: its delay line and clock are per-run state.
                let rig = LabRig::new(*plant.params(), friction, rig_spec, actuator, substeps, 0.0)
                    .unwrap();
                black_box(run(&rig))
            });
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
