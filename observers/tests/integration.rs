//! The crate's integration tests, one test binary (issue 29: the generics are instantiated
//! and the binary linked once, not once per file). Each file of `tests/` is a module here,
//! named as the file (`cargo test -p observers --test integration FILE::`); the files stay
//! where they are, and `#[path]` keeps their own `mod common;` resolving in `tests/`.
//! xtask's unit test `every_test_file_is_in_its_crates_integration_binary` fails if a
//! file of `tests/` is missing here (Cargo.toml has `autotests = false`).
// The shared helpers (`tests/common/`) are a module of each file that uses them, as when
// every file was its own binary: duplicated code, no change to the files.
#![allow(clippy::duplicate_mod)]

#[path = "adaptive.rs"]
mod adaptive;
#[path = "disturbance.rs"]
mod disturbance;
#[path = "furuta_lq.rs"]
mod furuta_lq;
#[path = "generic_observer.rs"]
mod generic_observer;
#[path = "lq_loop.rs"]
mod lq_loop;
#[path = "model_copy.rs"]
mod model_copy;
#[path = "passive_loop.rs"]
mod passive_loop;
#[path = "robustness.rs"]
mod robustness;
