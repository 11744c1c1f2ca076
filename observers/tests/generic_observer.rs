//! The generic bristle observer: Dahl and LuGre as its instances give bit for bit the numbers
//! of the former dedicated observers (re-implemented here from their formulas), user models
//! plug in, and non-finite states are typed errors (issue 15).
#![allow(clippy::unwrap_used)] // tests may unwrap

use friction_models::bristle::advance_exact_with_correction;
use friction_models::{BristleModel, DahlParams, LuGreParams, MicroDamping};
use observers::{
    BristleObserver, DahlObserver, DahlObserverParams, FrictionObserver, Gain, LuGreObserver,
    LuGreObserverParams, ObserverError, ObserverInput,
};

fn gains() -> [Gain; 3] {
    [Gain::None, Gain::PassiveOutput { rho: 0.7 }, Gain::Control { k: 15.0 }]
}

fn inputs() -> impl Iterator<Item = ObserverInput> {
    (0..4000).map(|k| {
        let t = f64::from(k) * 1e-3;
        ObserverInput {
            velocity: 0.3 * (2.0 * t).sin()
                + if k % 97 == 0 { 0.0 } else { 1e-4 * (37.0 * t).cos() },
            control: 0.02 * (3.0 * t).cos(),
            passive_output: -0.05 * (1.3 * t).sin(),
            applied: 0.0,
        }
    })
}

/// The former `DahlObserver`: `F̂ = σ0 ẑ + fv v`, `K = gain.correction(σ0, 1)`.
#[test]
fn dahl_instance_is_bit_identical_to_the_former_observer() {
    let friction = DahlParams { sigma0: 2.0, coulomb: 0.1, viscous: 0.04 };
    for gain in gains() {
        let mut obs: DahlObserver = DahlObserverParams { friction, gain }.check().unwrap();
        let mut z = 0.0_f64;
        for input in inputs() {
            let v = input.velocity;
            let expected = friction.sigma0 * z + friction.viscous * v;
            assert_eq!(obs.estimate(&input).to_bits(), expected.to_bits(), "{gain:?} {input:?}");
            let k = gain.correction(&input, friction.sigma0, 1.0);
            assert_eq!(obs.correction(&input).to_bits(), k.to_bits());
            z = advance_exact_with_correction(v, z, 1e-3, friction.sigma0, friction.coulomb, k);
            obs.update(&input, 1e-3).unwrap();
            assert_eq!(obs.state().to_bits(), z.to_bits(), "{gain:?} {input:?}");
        }
    }
}

/// The former `LuGreObserver`: `F̂ = σ0 ẑ + σ1(v)(v − σ0|v|ẑ/g + K) + σ2 v`,
/// `K = gain.correction(σ0, 1 − σ1|v|/g)`.
#[test]
fn lugre_instance_is_bit_identical_to_the_former_observer() {
    let sets = [
        LuGreParams::canudas_1995(),
        LuGreParams {
            sigma0: 30.0,
            sigma1: 0.05,
            viscous: 0.04,
            coulomb: 0.1,
            stiction: 0.15,
            stribeck_velocity: 0.1,
            micro_damping: MicroDamping::VelocityDependent { vd: 0.05 },
        },
    ];
    for friction in sets {
        let model = friction.check().unwrap();
        for gain in gains() {
            let mut obs: LuGreObserver = LuGreObserverParams { friction, gain }.check().unwrap();
            let mut z = 0.0_f64;
            for input in inputs() {
                let v = input.velocity;
                let g = model.stribeck_curve(v);
                let sigma1 = model.micro_damping(v);
                let speed_over_g = v.abs() / g;
                let rate = friction.sigma0 * speed_over_g;
                let factor = 1.0 - sigma1 * speed_over_g;
                let k = gain.correction(&input, friction.sigma0, factor);
                let zdot = v - rate * z + k;
                let expected = friction.sigma0 * z + sigma1 * zdot + friction.viscous * v;
                assert_eq!(obs.estimate(&input).to_bits(), expected.to_bits(), "{input:?}");
                assert_eq!(obs.correction(&input).to_bits(), k.to_bits());
                z = advance_exact_with_correction(v, z, 1e-3, friction.sigma0, g, k);
                obs.update(&input, 1e-3).unwrap();
                assert_eq!(obs.state().to_bits(), z.to_bits(), "{input:?}");
            }
        }
    }
}

/// A user's bristle model (Dahl with a level that depends on the direction) gets the
/// observer; with `K = 0` and exact parameters it copies the model, and its estimate at the
/// steady state is the model's force.
#[test]
fn a_user_bristle_model_plugs_in() {
    struct DirectionalDahl {
        sigma0: f64,
        up: f64,
        down: f64,
    }
    impl BristleModel for DirectionalDahl {
        fn stiffness(&self) -> f64 {
            self.sigma0
        }
        fn level(&self, velocity: f64) -> f64 {
            if velocity < 0.0 { self.down } else { self.up }
        }
        fn viscous_force(&self, velocity: f64) -> f64 {
            0.01 * velocity
        }
    }
    let model = DirectionalDahl { sigma0: 5.0, up: 0.1, down: 0.2 };
    let mut obs = BristleObserver::new(model, Gain::None).unwrap();
    for (v, level) in [(0.5, 0.1), (-0.5, -0.2)] {
        let input = ObserverInput { velocity: v, ..ObserverInput::default() };
        for _ in 0..5000 {
            obs.update(&input, 1e-3).unwrap();
        }
        let expected = level + 0.01 * v;
        assert!((obs.estimate(&input) - expected).abs() < 1e-9, "{v}");
        assert_eq!(obs.model().bristle_force(v, obs.state()), obs.estimate(&input));
    }
    assert!(matches!(
        BristleObserver::new(
            DirectionalDahl { sigma0: 1.0, up: 1.0, down: 1.0 },
            Gain::Control { k: -1.0 }
        ),
        Err(ObserverError::InvalidParameter { observer: "BristleObserver", name: "k", .. })
    ));
}

/// Issue 15: `set_state(NaN)` was accepted, and finite but huge inputs gave `Ok` with an
/// infinite state. Both are typed errors now, and the state is kept.
#[test]
fn non_finite_states_are_errors() {
    let friction = DahlParams { sigma0: 2.0, coulomb: 0.1, viscous: 0.04 };
    let mut dahl =
        DahlObserverParams { friction, gain: Gain::Control { k: 1e10 } }.check().unwrap();
    for z in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert!(matches!(
            dahl.set_state(z),
            Err(ObserverError::NonFiniteState { observer: "DahlObserver", .. })
        ));
    }
    dahl.set_state(0.01).unwrap();
    let huge = ObserverInput { velocity: 1.0, control: 1e300, ..ObserverInput::default() };
    assert!(matches!(
        dahl.update(&huge, 1e-3),
        Err(ObserverError::NonFiniteState { observer: "DahlObserver", .. })
    ));
    assert_eq!(dahl.state(), 0.01);
    let huge_velocity =
        ObserverInput { velocity: f64::MAX, control: f64::MAX, ..ObserverInput::default() };
    let r = dahl.update(&huge_velocity, 1e-3);
    assert!(r.is_err() || dahl.state().is_finite(), "{r:?} {}", dahl.state());

    let mut lugre = LuGreObserverParams {
        friction: LuGreParams::canudas_1995(),
        gain: Gain::PassiveOutput { rho: 1e-95 },
    }
    .check()
    .unwrap();
    assert!(matches!(
        lugre.set_state(f64::NAN),
        Err(ObserverError::NonFiniteState { observer: "LuGreObserver", .. })
    ));
    let huge = ObserverInput { velocity: 1e-9, passive_output: 1e300, ..ObserverInput::default() };
    assert!(matches!(lugre.update(&huge, 1.0), Err(ObserverError::NonFiniteState { .. })));
    assert_eq!(lugre.state(), 0.0);
}

/// Issue 26: a Dahl observer gain of 1e300 was accepted. Gains whose update overflows for
/// ordinary inputs (k, ρ or the rates σ0·k, σ0/ρ beyond 1e100) are refused by `check()`;
/// the thesis's gains are far inside.
#[test]
fn gains_whose_update_overflows_are_refused() {
    let friction = DahlParams { sigma0: 2.0, coulomb: 0.1, viscous: 0.04 };
    for gain in [
        Gain::Control { k: 1e300 },
        Gain::Control { k: 1e99 }, // σ0 k = 2e99 is fine, but …
        Gain::PassiveOutput { rho: 1e-300 },
        Gain::Control { k: 1e-200 },
    ] {
        let r = DahlObserverParams { friction, gain }.check();
        match gain {
            Gain::Control { k: 1e99 } => assert!(r.is_ok(), "{r:?}"),
            _ => assert!(
                matches!(r, Err(ObserverError::InvalidParameter { observer: "DahlObserver", .. })),
                "{gain:?}: {r:?}"
            ),
        }
    }
    // … at σ0 = 1e5 (Canudas) the rate σ0 k = 1e104 overflows the bound.
    let r = LuGreObserverParams {
        friction: LuGreParams::canudas_1995(),
        gain: Gain::Control { k: 1e99 },
    }
    .check();
    assert!(matches!(r, Err(ObserverError::InvalidParameter { name: "k", .. })), "{r:?}");
    assert!(DahlObserverParams { friction, gain: Gain::Control { k: 50.0 } }.check().is_ok());
}
