//! Staged LuGre identification on the simulated pendulum (SPEC §4.4), noise-free.
#![cfg(feature = "furuta")]
#![allow(clippy::unwrap_used, clippy::expect_used)]

use estimation::{IdentificationPlan, LuGreIdentification};
use friction_models::{LuGreParams, MicroDamping};
use furuta_dynamics::{FurutaParams, SensorParams};

fn truth() -> LuGreParams {
    LuGreParams {
        sigma0: 30.0,
        sigma1: 0.05,
        viscous: 0.04,
        coulomb: 0.1,
        stiction: 0.15,
        stribeck_velocity: 0.1,
        micro_damping: MicroDamping::Constant,
    }
}

#[test]
fn staged_identification_recovers_the_plant_friction() {
    let truth = truth();
    let plant_friction = truth.check().unwrap();
    let est = LuGreIdentification::run(
        FurutaParams::lund_2002(),
        plant_friction,
        &IdentificationPlan::default(),
    )
    .unwrap();
    let e = est.relative_errors(&truth);
    eprintln!("identified {:?}", est.params);
    eprintln!("relative errors {e:?}");
    eprintln!("presliding-slope sigma0 {}", est.presliding_stiffness);
    eprintln!("stribeck singular values {:?}", est.stribeck.report.singular_values);
    eprintln!("dynamic singular values {:?}", est.dynamic_report.singular_values);
    for (name, err) in
        [("fc", e.coulomb), ("fs", e.stiction), ("vs", e.stribeck_velocity), ("viscous", e.viscous)]
    {
        assert!(err.abs() < 0.10, "{name}: {err}");
    }
    // Measured: the steady-state parameters to ≈ 2e-5; σ0 to 0.2 % (presliding slope) and
    // ≈ 0.1 % (dynamic fit), σ1 to ≈ 0.2 %, with the torque runs sampled at 0.25 ms (the
    // O((ωh)²) bias of the 130 rad/s presliding oscillation is 1.6 % / 3 % at 1 ms).
    for (name, err) in
        [("fc", e.coulomb), ("fs", e.stiction), ("vs", e.stribeck_velocity), ("viscous", e.viscous)]
    {
        assert!(err.abs() < 1e-3, "{name}: {err}");
    }
    assert!((est.presliding_stiffness / truth.sigma0 - 1.0).abs() < 0.01);
    assert!(e.sigma0.abs() < 0.01, "sigma0: {}", e.sigma0);
    assert!(e.sigma1.abs() < 0.02, "sigma1: {}", e.sigma1);
    // The points cover the curve: the speed loop held every set point.
    assert!(est.steady_points.iter().all(|p| p.velocity_std < 0.05 * p.set_point.abs()));
}

/// A plant whose Stribeck curve is flat (`fs = fc`, a Dahl-like contact): `vs` is then not
/// identifiable, and the fit report says so.
#[test]
fn flat_curve_leaves_the_stribeck_velocity_undetermined() {
    let truth = LuGreParams { stiction: 0.1, ..truth() };
    let plan = IdentificationPlan {
        speeds: vec![0.02, 0.05, 0.1, 0.3, 1.0, -0.02, -0.05, -0.1, -0.3, -1.0],
        ..IdentificationPlan::default()
    };
    match LuGreIdentification::run(FurutaParams::lund_2002(), truth.check().unwrap(), &plan) {
        Ok(est) => {
            let e = est.relative_errors(&truth);
            eprintln!("flat: {:?} {e:?} {:?}", est.params, est.stribeck.report);
            assert!(e.coulomb.abs() < 0.01 && e.viscous.abs() < 0.01, "{e:?}");
            let sv = &est.stribeck.report.singular_values;
            assert!(sv[3] < 1e-3 * sv[0], "{sv:?}");
            // The weakest direction is the Stribeck velocity, and its standard error says the
            // value is arbitrary, while the others are pinned down.
            let w = &est.stribeck.report.weakest_direction;
            assert!(w[2].abs() > 0.99, "{w:?}");
            let p = &est.stribeck.report.parameters;
            assert!(p[2].relative_std_error() > 1e-2, "{:?}", p[2]);
            assert!(p[0].relative_std_error() < 1e-6, "{:?}", p[0]);
        }
        Err(err) => panic!("{err}"),
    }
}

/// Strong stiction, fs/fc = 5: the default loop (kp = 1) stick-slips below the Stribeck
/// velocity, and the run doubles its gains until it holds every speed.
#[test]
fn strong_stiction_is_identified() {
    let truth = LuGreParams { stiction: 0.5, ..truth() };
    let est = LuGreIdentification::run(
        FurutaParams::lund_2002(),
        truth.check().unwrap(),
        &IdentificationPlan::default(),
    )
    .unwrap();
    let e = est.relative_errors(&truth);
    eprintln!("fs/fc = 5: {:?} {e:?}", est.params);
    // Measured: fc, fs, vs, σ2 within 0.35 %, σ0 +0.55 %, σ1 −1.1 % (without the retries
    // the 0.01 rad/s run fails: "the speed loop did not hold a steady velocity").
    for (name, err) in
        [("fc", e.coulomb), ("fs", e.stiction), ("vs", e.stribeck_velocity), ("viscous", e.viscous)]
    {
        assert!(err.abs() < 1e-2, "{name}: {err}");
    }
    assert!(e.sigma0.abs() < 0.02, "sigma0: {}", e.sigma0);
    assert!(e.sigma1.abs() < 0.05, "sigma1: {}", e.sigma1);
}

/// The same plan with measurement noise (1e-4 rad on the angles, 1e-3 rad/s on the
/// velocities, seeded).
#[test]
fn staged_identification_with_measurement_noise() {
    let truth = truth();
    let plan = IdentificationPlan {
        sensors: SensorParams {
            noise_std: [1e-4, 1e-3, 1e-4, 1e-3],
            seed: 5,
            ..SensorParams::ideal()
        },
        ..IdentificationPlan::default()
    };
    let est =
        LuGreIdentification::run(FurutaParams::lund_2002(), truth.check().unwrap(), &plan).unwrap();
    let e = est.relative_errors(&truth);
    eprintln!("noisy: identified {:?}", est.params);
    eprintln!("noisy: relative errors {e:?}, presliding slope {}", est.presliding_stiffness);
    eprintln!("noisy: stribeck {:?}", est.stribeck.report.parameters);
    eprintln!("noisy: dynamic {:?}", est.dynamic_report.parameters);
    // Averaging over each constant-velocity window keeps stage 1 accurate (measured ≤ 2e-4).
    for (name, err) in
        [("fc", e.coulomb), ("fs", e.stiction), ("vs", e.stribeck_velocity), ("viscous", e.viscous)]
    {
        assert!(err.abs() < 0.01, "{name}: {err}");
    }
    // Measured: presliding slope −1.9 %; dynamic fit σ0 +4.3 % (std error 4.6 %), σ1 −16 %
    // (std error 28 %): the report flags σ1 as poorly determined, and both errors lie within
    // three standard errors.
    assert!((est.presliding_stiffness / truth.sigma0 - 1.0).abs() < 0.05);
    let p = &est.dynamic_report.parameters;
    assert!((p[0].value - truth.sigma0).abs() < 3.0 * p[0].std_error, "{:?}", p[0]);
    assert!((p[1].value - truth.sigma1).abs() < 3.0 * p[1].std_error, "{:?}", p[1]);
    assert!(p[1].relative_std_error() > 0.1, "{:?}", p[1]);
    assert!(p[0].relative_std_error() < p[1].relative_std_error());
}

#[test]
fn bad_plans_are_rejected() {
    let params = FurutaParams::lund_2002();
    let too_fast = IdentificationPlan { speeds: vec![6.0], ..IdentificationPlan::default() };
    assert!(matches!(
        too_fast.validate(&params),
        Err(estimation::EstimationError::InvalidParameter { name: "speeds", .. })
    ));
    let breakaway = IdentificationPlan { step_fraction: 1.2, ..IdentificationPlan::default() };
    assert!(matches!(
        breakaway.validate(&params),
        Err(estimation::EstimationError::InvalidParameter { name: "step_fraction", .. })
    ));
    assert!(IdentificationPlan::default().validate(&params).is_ok());
}
