//! Issue 16: every library crate builds and runs alone in a downstream crate that uses a
//! different nalgebra version than the workspace's (through the crates' re-exports).
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests may unwrap.

#[test]
fn each_library_crate_stands_alone_with_another_nalgebra() {
    let dir = std::env::temp_dir().join(format!("downstream-check-{}", std::process::id()));
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_xtask"))
        .args(["downstream-check", "--dir", dir.to_str().unwrap()])
        .output()
        .unwrap();
    let text =
        format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "{text}");
    for krate in ["friction-models", "furuta-dynamics", "estimation", "observers", "control"] {
        assert!(text.contains(&format!("downstream-{krate}: built and ran")), "{text}");
    }
    // Two nalgebra versions in one build: the user's and the crate's own.
    assert!(text.contains("nalgebra v0.35") && text.contains("nalgebra v0.34"), "{text}");
    let _ = std::fs::remove_dir_all(&dir);
}
