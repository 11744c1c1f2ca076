//! The parameter types (de)serialise, reject unknown fields, and `FurutaParams` is checked on
//! the way in (feature `serde`).
#![cfg(feature = "serde")]
#![allow(clippy::unwrap_used)] // tests may unwrap

use furuta_dynamics::friction_models::{DahlParams, LuGreParams};
use furuta_dynamics::{ActuatorParams, FurutaParams, LumpedParams, SensorParams};

#[test]
fn parameter_sets_round_trip() {
    let plant = FurutaParams::lund_2002();
    let text = toml::to_string(&plant).unwrap();
    let back: FurutaParams = toml::from_str(&text).unwrap();
    assert_eq!(back, plant);
    let lumped: LumpedParams = toml::from_str(&text).unwrap();
    assert_eq!(lumped.check().unwrap(), plant);

    let sensors = SensorParams { encoder_counts_per_rev: Some(4096), ..SensorParams::ideal() };
    let back: SensorParams = toml::from_str(&toml::to_string(&sensors).unwrap()).unwrap();
    assert_eq!(back, sensors);
    let actuator = ActuatorParams { gain: 2.0, saturation: None };
    let back: ActuatorParams = toml::from_str(&toml::to_string(&actuator).unwrap()).unwrap();
    assert_eq!(back, actuator);

    let lugre = LuGreParams::canudas_1995();
    let text = toml::to_string(&lugre).unwrap();
    let back: LuGreParams = toml::from_str(&text).unwrap();
    assert_eq!(back, lugre);
    // σ2 is `viscous` (as in every other model); the former key `sigma2` still parses.
    assert!(text.contains("viscous = 0.4") && !text.contains("sigma2"), "{text}");
    let old: LuGreParams = toml::from_str(&text.replace("viscous", "sigma2")).unwrap();
    assert_eq!(old, lugre);
}

#[test]
fn unknown_fields_and_invalid_plants_are_rejected() {
    let typo = "sigma0 = 2.0\ncoulomb = 0.1\nviscous = 0.04\nsigma_1 = 0.0\n";
    assert!(toml::from_str::<DahlParams>(typo).is_err());
    let ok = "sigma0 = 2.0\ncoulomb = 0.1\nviscous = 0.04\n";
    assert_eq!(
        toml::from_str::<DahlParams>(ok).unwrap(),
        DahlParams { sigma0: 2.0, coulomb: 0.1, viscous: 0.04 }
    );
    // γ² ≥ Jp·Ja: not a plant, so not a `FurutaParams`.
    let singular = "jp = 1.0\nja = 1.0\ngamma = 2.0\ndelta = 0.1\n";
    let err = toml::from_str::<FurutaParams>(singular).unwrap_err().to_string();
    assert!(err.contains("inertia matrix not positive definite"), "{err}");
    assert!(
        toml::from_str::<FurutaParams>("jp = 1.0\nja = 1.0\ngamma = 0.1\ndelta = 0.1\nextra = 1\n")
            .is_err()
    );
}
