//! The crate's integration tests, one test binary (issue 29: the generics are instantiated
//! and the binary linked once, not once per file). Each file of `tests/` is a module here,
//! named as the file (`cargo test -p estimation --test integration FILE::`); the files stay
//! where they are, and `#[path]` keeps their own `mod common;` resolving in `tests/`.
//! xtask's unit test `every_test_file_is_in_its_crates_integration_binary` fails if a
//! file of `tests/` is missing here (Cargo.toml has `autotests = false`).

#[path = "closed_loop.rs"]
mod closed_loop;
#[path = "identify.rs"]
mod identify;
#[path = "lugre_identification.rs"]
mod lugre_identification;
