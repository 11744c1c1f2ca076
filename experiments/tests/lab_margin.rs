//! The linear margin of the velocity-mode PI loop (`calibration::margin`): a known answer, the shape
//! of the stable set, and the experiments README's claims about the calibrated lab.
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests may unwrap.

use experiments::calibration::margin::{PiVelocityLoop, VelocitySource};
use experiments::lab::{FEEDBACK_FACTOR, SAMPLE_PERIOD, calibrated};
use experiments::modes::{VELOCITY_Q, VELOCITY_R};
use experiments::{registry, scenario};
use furuta_dynamics::nalgebra::{SMatrix, SVector};
use furuta_dynamics::{FurutaParams, linearize_velocity};

fn lab_loop(velocities: VelocitySource) -> PiVelocityLoop {
    PiVelocityLoop {
        params: FurutaParams::lund_2002(),
        sample_period: SAMPLE_PERIOD,
        factor: FEEDBACK_FACTOR,
        actuator_gain: calibrated().actuator().gain,
        velocities,
    }
}

#[test]
fn without_integral_action_and_with_exact_velocities_the_poles_are_the_designs() {
    // f g = 1 and Ki = 0: the loop is the LQ design's A − bL, plus the delayed θ and the
    // angle difference (two eigenvalues at 0) and the idle integrator (one at 1).
    let lp = PiVelocityLoop { factor: 2.0, actuator_gain: 0.5, ..lab_loop(VelocitySource::Exact) };
    let w = 0.5;
    let m = lp.transition(w, 0.0).unwrap();
    let v = linearize_velocity(&lp.params, w);
    let (ad, bd) =
        control::discretize::zoh_static(&v.a, &SMatrix::from(v.b), SAMPLE_PERIOD).unwrap();
    let q = SMatrix::<f64, 3, 3>::from_diagonal(&SVector::from(VELOCITY_Q));
    let design = control::lq::dlqr_static(&ad, &SVector::from(bd), &q, VELOCITY_R).unwrap();
    assert_same_moduli(&m, &design.closed_loop_poles().unwrap(), &[0.0, 0.0, 1.0]);
}

/// The eigenvalue moduli of `m` are those of `poles` and `extra`.
fn assert_same_moduli(
    m: &SMatrix<f64, 6, 6>,
    poles: &[furuta_dynamics::nalgebra::Complex<f64>],
    extra: &[f64],
) {
    let mut got: Vec<f64> = m.complex_eigenvalues().iter().map(|z| z.norm()).collect();
    let mut want: Vec<f64> = poles.iter().map(|z| z.norm()).chain(extra.iter().copied()).collect();
    got.sort_by(f64::total_cmp);
    want.sort_by(f64::total_cmp);
    assert_eq!(got.len(), want.len());
    for (a, b) in got.iter().zip(&want) {
        assert!((a - b).abs() < 1e-9, "{got:?} vs {want:?}");
    }
}

#[test]
fn the_stable_integral_gains_form_one_interval_from_zero() {
    for source in [VelocitySource::Exact, VelocitySource::BackwardDifference] {
        let lp = lab_loop(source);
        let k = lp.critical_ki(0.5, 1000.0).unwrap().expect("stable for a small Ki");
        for i in 1..=200 {
            let ki = 2.0 * f64::from(i);
            let rho = lp.spectral_radius(0.5, ki).unwrap();
            assert_eq!(rho < 1.0, ki <= k, "{source:?}: Ki = {ki}, ρ = {rho}, critical {k}");
        }
    }
}

#[test]
fn backward_differences_leave_less_integral_gain_than_the_thesis_uses() {
    // README (velocity signals): at the calibrated lab's actuator gain, the thesis's Ki = 60
    // is stable with exact velocities and unstable with backward differences, at every arm
    // speed of the velocity reference (|φ̇_ref| ≤ 1 rad/s).
    for w in [0.0, 0.5, 1.0] {
        let exact = lab_loop(VelocitySource::Exact).critical_ki(w, 1000.0).unwrap().unwrap();
        let diff =
            lab_loop(VelocitySource::BackwardDifference).critical_ki(w, 1000.0).unwrap().unwrap();
        println!("φ̇0 = {w}: Ki max {exact:.1} exact, {diff:.1} backward differences");
        assert!(diff < 50.0 && exact > 80.0, "{diff} {exact}");
    }
}

#[test]
fn the_lab_pi_tracks_in_velocity_mode_with_analog_velocities() {
    // The registry's lab-pi-vel falls (tests/scenarios.rs); the same run with the true
    // velocities (analog signals) stays up.
    let mut spec = registry::find("lab-pi-vel").unwrap();
    let mut rig = spec.rig.expect("a family rig");
    rig.differentiate = false;
    spec.rig = Some(rig);
    let r = scenario::run(&spec).unwrap();
    assert!(r.summary.j.is_some(), "{:?}", r.summary.reason);
}

#[test]
fn bad_loop_parameters_are_errors() {
    let lp = PiVelocityLoop { actuator_gain: f64::NAN, ..lab_loop(VelocitySource::Exact) };
    assert!(lp.transition(0.0, 1.0).is_err());
    let lp = PiVelocityLoop { sample_period: 0.0, ..lab_loop(VelocitySource::Exact) };
    assert!(lp.spectral_radius(0.0, 1.0).is_err());
    assert!(lab_loop(VelocitySource::Exact).critical_ki(0.0, 0.0).is_err());
    assert!(lab_loop(VelocitySource::Exact).transition(f64::INFINITY, 1.0).is_err());
}

#[test]
fn the_transition_is_one_sample_of_the_sampled_loop() {
    // One sample computed directly on the four-state position model (θ, θ̇, φ, φ̇), with the
    // velocities measured as differences of the sampled angles, against the transition.
    use furuta_dynamics::linearize_position;
    let lp = lab_loop(VelocitySource::BackwardDifference);
    let (w, ki, h) = (0.7, 37.0, SAMPLE_PERIOD);
    let m = lp.transition(w, ki).unwrap();
    let p = linearize_position(&lp.params, w);
    let (ad4, bd4) = control::discretize::zoh_static(&p.a, &SMatrix::from(p.b), h).unwrap();
    let vm = linearize_velocity(&lp.params, w);
    let (ad, bd) = control::discretize::zoh_static(&vm.a, &SMatrix::from(vm.b), h).unwrap();
    let q = SMatrix::<f64, 3, 3>::from_diagonal(&SVector::from(VELOCITY_Q));
    let l =
        control::lq::dlqr_static(&ad, &SVector::from(bd), &q, VELOCITY_R).unwrap().gain * lp.factor;
    // A state: x = (θ, θ̇, φ, φ̇ − φ̇0), the previous angles and the integrator.
    let x = SVector::<f64, 4>::new(0.02, -0.1, 0.3, 0.05);
    let (theta_prev, phi_prev, integral) = (0.015, 0.2995, 0.004);
    let theta_dot_m = (x[0] - theta_prev) / h;
    let phi_dot_m = (x[2] - phi_prev) / h;
    let v = -(l[0] * x[0] + l[1] * theta_dot_m + l[2] * phi_dot_m);
    let u = v + ki * integral;
    let next = ad4 * x + bd4 * (lp.actuator_gain * u);
    let want = [next[0], next[1], next[3], x[0], next[2] - x[2], integral + h * v];
    let z = SVector::<f64, 6>::from([x[0], x[1], x[3], theta_prev, x[2] - phi_prev, integral]);
    let got = m * z;
    for (i, (a, b)) in got.iter().zip(want).enumerate() {
        assert!((a - b).abs() < 1e-12 * (1.0 + b.abs()), "component {i}: {a} vs {b}");
    }
}

fn position_loop(velocities: VelocitySource) -> experiments::calibration::margin::PositionLoop {
    experiments::calibration::margin::PositionLoop {
        params: FurutaParams::lund_2002(),
        sample_period: SAMPLE_PERIOD,
        velocities,
    }
}

#[test]
fn at_unit_loop_gain_with_exact_velocities_the_position_poles_are_the_designs() {
    use experiments::modes::{POSITION_Q, POSITION_R};
    use furuta_dynamics::linearize_position;
    let m = position_loop(VelocitySource::Exact).transition(1.0).unwrap();
    let p = linearize_position(&FurutaParams::lund_2002(), 0.0);
    let (ad, bd) =
        control::discretize::zoh_static(&p.a, &SMatrix::from(p.b), SAMPLE_PERIOD).unwrap();
    let q = SMatrix::<f64, 4, 4>::from_diagonal(&SVector::from(POSITION_Q));
    let design = control::lq::dlqr_static(&ad, &SVector::from(bd), &q, POSITION_R).unwrap();
    assert_same_moduli(&m, &design.closed_loop_poles().unwrap(), &[0.0, 0.0]);
}

#[test]
fn the_bare_position_feedback_is_stable_on_one_interval_of_loop_gains() {
    // README (factor 2): the interval is about 0.17 … 4 with exact velocities and 0.17 … 3.6
    // with backward differences, so factor 1 loses the pendulum (linearly) only where the
    // rig delivers less than about a sixth of the commanded torque.
    for source in [VelocitySource::Exact, VelocitySource::BackwardDifference] {
        let lp = position_loop(source);
        let (a, b) = lp.stable_loop_gains(0.01, 100.0).unwrap().expect("a stable range");
        println!("{source:?}: stable for f g in {a:.4} … {b:.4}");
        assert!((0.15..0.2).contains(&a) && (3.0..4.5).contains(&b), "{a} … {b}");
        for i in 1..400 {
            let g = 0.01 * f64::from(i);
            let stable = lp.spectral_radius(g).unwrap() < 1.0;
            assert_eq!(stable, (a..=b).contains(&g), "{source:?}: f g = {g}");
        }
    }
    assert!(position_loop(VelocitySource::Exact).stable_loop_gains(1.0, 0.5).is_err());
    assert!(position_loop(VelocitySource::Exact).transition(f64::NAN).is_err());
}
