//! Workspace automation. `cargo xtask run-all` reproduces the whole study.

fn main() {}
