//! The crate's integration tests, one test binary (issue 29: the generics are instantiated
//! and the binary linked once, not once per file). Each file of `tests/` is a module here,
//! named as the file (`cargo test -p experiments --test integration FILE::`); the files stay
//! where they are, and `#[path]` keeps their own `mod common;` resolving in `tests/`.
//! xtask's unit test `every_test_file_is_in_its_crates_integration_binary` fails if a
//! file of `tests/` is missing here (Cargo.toml has `autotests = false`).

#[path = "axis.rs"]
mod axis;
#[cfg(feature = "cli")]
#[path = "axis_round_trip.rs"]
mod axis_round_trip;
#[cfg(feature = "cli")]
#[path = "cli.rs"]
mod cli;
#[path = "config_fuzz.rs"]
mod config_fuzz;
#[cfg(feature = "cli")]
#[path = "file_safety.rs"]
mod file_safety;
#[cfg(feature = "cli")]
#[path = "identify_cli.rs"]
mod identify_cli;
#[path = "lab_calibration.rs"]
mod lab_calibration;
#[path = "lab_margin.rs"]
mod lab_margin;
#[path = "lab_pinned.rs"]
mod lab_pinned;
#[path = "lugre_track.rs"]
mod lugre_track;
#[path = "observer_gain_sweep.rs"]
mod observer_gain_sweep;
#[path = "scenarios.rs"]
mod scenarios;
#[cfg(feature = "plot")]
#[path = "study.rs"]
mod study;
#[cfg(feature = "cli")]
#[path = "sweep.rs"]
mod sweep;
