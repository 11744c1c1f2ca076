//! Issue 16: every library crate builds alone in a downstream crate that uses a different
//! nalgebra version than the workspace's (through the crates' re-exports). The test runs the
//! check at its small size (issue 29: `cargo check` of furuta-dynamics' README example, whose
//! state vector is the crate's nalgebra type, plus the negative control that names the
//! user's nalgebra instead and must fail); `cargo xtask downstream-check` without flags
//! builds and runs every crate's example.
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests may unwrap.

#[test]
fn a_library_crate_stands_alone_with_another_nalgebra_and_a_broken_reexport_fails() {
    let dir = std::env::temp_dir().join(format!("downstream-check-{}", std::process::id()));
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_xtask"))
        .args(["downstream-check", "--check", "--crates", "furuta-dynamics", "--negative-control"])
        .args(["--dir", dir.to_str().unwrap()])
        .output()
        .unwrap();
    let text =
        format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "{text}");
    assert!(text.contains("downstream-furuta-dynamics: checked"), "{text}");
    // Two nalgebra versions in one build: the user's and the crate's own.
    assert!(
        text.contains("nalgebra versions in downstream-furuta-dynamics: nalgebra v0.34")
            && text.contains(", nalgebra v0.35"),
        "{text}"
    );
    // The same example with `nalgebra::` for `furuta_dynamics::nalgebra::` does not compile.
    assert!(
        text.contains("downstream-furuta-dynamics-broken: rejected as it must be (mismatched"),
        "{text}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_unknown_crate_is_refused() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_xtask"))
        .args(["downstream-check", "--check", "--crates", "friction-modles"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("unknown crate \"friction-modles\""));
}
