//! The crate's integration tests, one test binary (issue 29: the generics are instantiated
//! and the binary linked once, not once per file). Each file of `tests/` is a module here,
//! named as the file (`cargo test -p control --test integration FILE::`); the files stay
//! where they are, and `#[path]` keeps their own `mod common;` resolving in `tests/`.
//! xtask's unit test `every_test_file_is_in_its_crates_integration_binary` fails if a
//! file of `tests/` is missing here (Cargo.toml has `autotests = false`).
// The shared helpers (`tests/common/`) are a module of each file that uses them, as when
// every file was its own binary: duplicated code, no change to the files.
#![allow(clippy::duplicate_mod)]

#[path = "compensators.rs"]
mod compensators;
#[path = "controllers.rs"]
mod controllers;
#[path = "lq_cross.rs"]
mod lq_cross;
#[path = "lyapunov.rs"]
mod lyapunov;
#[path = "riccati.rs"]
mod riccati;
#[path = "riccati_benchmarks.rs"]
mod riccati_benchmarks;
#[path = "riccati_general.rs"]
mod riccati_general;
#[path = "scipy_thresholds.rs"]
mod scipy_thresholds;
#[path = "thesis.rs"]
mod thesis;
#[path = "warm_start.rs"]
mod warm_start;
#[path = "zoh.rs"]
mod zoh;
