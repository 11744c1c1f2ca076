//! The lab's J pinned bit for bit: every registered `lab-*` scenario at its seed and two
//! scenarios at two other seeds, against the values of the code before the plant sub-step's
//! speed work (experiments README, "Cost"). That work changes no floating-point operation
//! of the lab's sample (the lag's `e^{−Δ/τ}` once per sample instead of once per chunk, the
//! same value; the level wrapper's `force_and_rate` one Stribeck curve instead of two, the
//! same values), so the tolerance is zero. It has to be: the lab is chaotic, and a change at
//! rounding level (the held-force solve's residual tolerance 1e-13 → 1e-14) moved these J
//! by −11 … +6 % (README), so a per-run tolerance would test nothing.
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests may unwrap.

use experiments::registry;
use experiments::runs::run_specs;
use furuta_dynamics::friction_models::FrictionModel;

/// `(id, seed, J's bits)`; the seed `None` is the registry's.
const PINNED: &[(&str, Option<u64>, u64)] = &[
    ("lab-none-pos", None, 0x3ff4d14c34597d5a),
    ("lab-static-pos", None, 0x3fefe9432488da47),
    ("lab-pi-pos", None, 0x3fe791be53537607),
    ("lab-ffb-pos", None, 0x3fe56e05480a6d10),
    ("lab-dahl-observer-pos", None, 0x3fec06ac855c85ae),
    ("lab-none-vel", None, 0x401312f5e5597856),
    ("lab-static-vel", None, 0x400510056e3c7669),
    ("lab-pi-vel", None, 0x7ff8000000000000),
    ("lab-ffb-vel", None, 0x40053eec16f7d2a6),
    ("lab-dahl-observer-vel", None, 0x4004084f0b5a3d89),
    ("lab-none-pos", Some(1017), 0x3ff2f7502c9a6ce2),
    ("lab-none-pos", Some(2026), 0x3ff5c36cb8c1ed5a),
    ("lab-dahl-observer-pos", Some(1017), 0x3fec100c751e0356),
    ("lab-dahl-observer-pos", Some(2026), 0x3fec2141694c59ea),
];

#[test]
fn lab_j_is_bit_identical_to_the_pinned_values() {
    let specs: Vec<_> = PINNED
        .iter()
        .map(|&(id, seed, _)| {
            let mut s = registry::find(id).unwrap();
            if let Some(seed) = seed {
                s.seed = seed;
                s.id = format!("{id}-seed{seed}");
            }
            s
        })
        .collect();
    let results = run_specs(&specs, true).unwrap();
    let mut stale = Vec::new();
    for ((id, seed, bits), r) in PINNED.iter().zip(&results) {
        let j = r.summary.j.unwrap_or(f64::NAN);
        println!("(\"{id}\", {seed:?}, {:#018x}), // J = {j}", j.to_bits());
        if j.to_bits() != *bits {
            stale.push(format!("{id} seed {seed:?}: J = {j} ({:#018x})", j.to_bits()));
        }
    }
    assert!(stale.is_empty(), "J moved: {stale:?}");
}

/// Counts the friction evaluations of the plant's sub-steps (the transcendental calls are
/// in these: one Stribeck curve each, one bristle relaxation in each update and mean force).
#[derive(Debug)]
struct Counting<F> {
    inner: F,
    /// `advance_with_mean_force` (the implicit path's held force), `advance` (the bristle
    /// update), `linearise`, `force_and_rate` (the explicit path's stiffness probes and
    /// stages), and the separate `force`, `force_with_applied`, `state_derivative`,
    /// `advance_with_force`.
    calls: [std::cell::Cell<u64>; 8],
}

impl<F> Counting<F> {
    fn tick(&self, i: usize) {
        self.calls[i].set(self.calls[i].get() + 1);
    }
    fn counts(&self) -> [u64; 8] {
        std::array::from_fn(|i| self.calls[i].get())
    }
}

impl<F: FrictionModel> FrictionModel for Counting<F> {
    fn force(&self, v: f64, z: f64) -> f64 {
        self.tick(4);
        self.inner.force(v, z)
    }
    fn force_with_applied(&self, v: f64, z: f64, applied: f64) -> f64 {
        self.tick(5);
        self.inner.force_with_applied(v, z, applied)
    }
    fn state_derivative(&self, v: f64, z: f64) -> f64 {
        self.tick(6);
        self.inner.state_derivative(v, z)
    }
    fn advance(&self, v: f64, z: f64, dt: f64) -> f64 {
        self.tick(1);
        self.inner.advance(v, z, dt)
    }
    fn steady_state(&self, v: f64) -> f64 {
        self.inner.steady_state(v)
    }
    fn advance_with_force(&self, v: f64, z: f64, dt: f64) -> (f64, f64) {
        self.tick(7);
        self.inner.advance_with_force(v, z, dt)
    }
    fn force_and_rate(&self, v: f64, z: f64) -> (f64, f64) {
        self.tick(3);
        self.inner.force_and_rate(v, z)
    }
    fn linearise(&self, v: f64, z: f64) -> ((f64, f64), Option<[[f64; 2]; 2]>) {
        self.tick(2);
        self.inner.linearise(v, z)
    }
    fn advance_with_mean_force(&self, v: f64, z: f64, dt: f64) -> (f64, f64) {
        self.tick(0);
        self.inner.advance_with_mean_force(v, z, dt)
    }
    fn is_dynamic(&self) -> bool {
        self.inner.is_dynamic()
    }
}

/// The operation count behind the `lab_sample` bench's floor (experiments README, "Cost"):
/// the friction evaluations per plant sub-step of the calibrated rig over the bench's 20 s
/// stick–slip run, each bounded by what the scheme needs.
#[test]
fn the_lab_sub_step_evaluates_its_friction_as_counted() {
    use furuta_dynamics::friction_models::AnyFriction;
    use furuta_dynamics::{FurutaState, SampledPlant};
    let spec = registry::find("lab-none-pos").unwrap();
    let (plant, _) = experiments::build::plant(&spec).unwrap();
    let AnyFriction::AsymmetricLuGre(friction) = *plant.friction() else {
        panic!("the calibrated lab's friction is asymmetric LuGre")
    };
    let counting = Counting { inner: friction, calls: Default::default() };
    let substeps = experiments::lab::SUBSTEPS;
    let rig = experiments::lab::LabRig::new(
        *plant.params(),
        counting,
        spec.rig.unwrap(),
        experiments::build::actuator(&spec).unwrap(),
        substeps,
        0.0,
    )
    .unwrap();
    // The plant's survey at construction evaluated the friction too: count from here.
    let before = rig.plant().friction().inner().counts();
    let gain = [-2.363_895, -0.404_771, -0.234_072, -0.163_531];
    let mut x = FurutaState::at_rest(0.05);
    let samples = 2000;
    for k in 0..samples {
        let m = x.mechanical();
        let u = -(gain[0] * m[0] + gain[1] * m[1] + gain[2] * m[2] + gain[3] * m[3]);
        let d = if (k / 50) % 2 == 0 { 0.05 } else { -0.05 };
        rig.step_sample(&mut x, u + d, 0.01).unwrap();
    }
    let after = rig.plant().friction().inner().counts();
    let per: Vec<f64> = after
        .iter()
        .zip(before)
        .map(|(a, b)| (a - b) as f64 / (samples * substeps) as f64)
        .collect();
    println!(
        "per sub-step: {:.3} mean forces, {:.3} updates, {:.3} linearisations, {:.3} force and \
         rate pairs, {:.3} forces, {:.3} forces with applied, {:.3} rates, {:.3} others",
        per[0], per[1], per[2], per[3], per[4], per[5], per[6], per[7]
    );
    // At most one bristle update per sub-step (the explicit path integrates the state), at
    // least two held-force evaluations (the slope probe) per implicit one.
    assert!(per[1] <= 1.0 && per[0] >= 2.0 * per[1], "{per:?}");
    // Every probe and stage gets force and rate from one Stribeck curve: the rig's level
    // wrapper passes `force_and_rate` on instead of calling `force` and `state_derivative`.
    // (`force_with_applied` is the held-force solve's jump test near v = 0: rare.)
    assert_eq!([per[4], per[6], per[7]], [0.0; 3], "{per:?}");
    assert!(per[5] < 1e-3, "{per:?}");
    assert!(per.iter().all(|p| p.is_finite()));
}
