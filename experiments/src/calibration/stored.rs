//! The stored calibration: `data/lab-calibration.json` ([`STORED`], [`parse`]) and the
//! generated `lab/calibrated.rs` ([`calibrated_source`], [`write`]).

use std::fmt::Write as _;

use crate::calibration::report::Calibration;
use crate::calibration::settings::FORMAT_VERSION;
use crate::error::{ExperimentError, Result};
use crate::lab::family::{FAMILY_VERSION, Member, PARAMETERS};

/// The stored calibration (`experiments/data/lab-calibration.json`), as written by
/// `cargo xtask calibrate-lab`.
pub const STORED: &str = include_str!("../../data/lab-calibration.json");

/// The stored calibration, parsed.
///
/// # Errors
/// [`ExperimentError::Calibration`] if it does not parse or is of another format or family
/// version.
pub fn stored() -> Result<serde_json::Value> {
    let v: serde_json::Value = serde_json::from_str(STORED).map_err(|e| {
        ExperimentError::Calibration { stage: "stored result", reason: e.to_string() }
    })?;
    let version = |k: &str| v.get(k).and_then(serde_json::Value::as_u64);
    if version("format_version") != Some(u64::from(FORMAT_VERSION))
        || version("family_version") != Some(u64::from(FAMILY_VERSION))
    {
        return Err(ExperimentError::Calibration {
            stage: "stored result",
            reason: format!(
                "format/family version {:?}/{:?}, this code is {FORMAT_VERSION}/{FAMILY_VERSION}: run `cargo xtask calibrate-lab`",
                version("format_version"),
                version("family_version")
            ),
        });
    }
    Ok(v)
}

/// A calibration from its JSON text (as [`write`](fn@write) writes it), checked to be of this code's
/// format and family version.
///
/// # Errors
/// [`ExperimentError::Calibration`] if it does not parse or is of another version.
pub fn parse(text: &str) -> Result<Calibration> {
    let cal: Calibration = serde_json::from_str(text).map_err(|e| {
        ExperimentError::Calibration { stage: "calibration file", reason: e.to_string() }
    })?;
    if cal.format_version != FORMAT_VERSION || cal.family_version != FAMILY_VERSION {
        return Err(ExperimentError::Calibration {
            stage: "calibration file",
            reason: format!(
                "format/family version {}/{}, this code is {FORMAT_VERSION}/{FAMILY_VERSION}",
                cal.format_version, cal.family_version
            ),
        });
    }
    Ok(cal)
}

/// The Rust source of `lab/calibrated.rs` for `best`.
pub fn calibrated_source(best: &Member, observer_gain: f64) -> String {
    let mut s = String::from(
        "//! The stored calibration's best vector, written by `cargo xtask calibrate-lab` together\n\
         //! with `experiments/data/lab-calibration.json` (a test checks that they agree).\n\n\
         use crate::lab::family::DIM;\n\n\
         /// The calibrated family member (in [`crate::lab::family::PARAMETERS`] order).\n\
         pub const BEST: [f64; DIM] = [\n",
    );
    for (x, p) in best.0.iter().zip(PARAMETERS.iter()) {
        let _ = writeln!(s, "    // {}\n    {x:?},", p.name);
    }
    s.push_str("];\n");
    let _ = write!(
        s,
        "\n/// Its Dahl observer gain `k` (rad/(s·N·m)), tuned over\n\
         /// [`crate::calibration::OBSERVER_K_GRID`] on the calibration seeds.\n\
         pub const OBSERVER_GAIN: f64 = {observer_gain:?};\n"
    );
    s
}

/// `cal` as the stored calibration's JSON text (pretty, with a final newline).
///
/// # Errors
/// [`ExperimentError::Serialise`].
pub fn to_json(cal: &Calibration) -> Result<String> {
    let mut text = serde_json::to_string_pretty(cal).map_err(|e| ExperimentError::Serialise {
        what: "lab calibration",
        reason: e.to_string(),
    })?;
    text.push('\n');
    Ok(text)
}

/// Writes `cal` as JSON to `json` and its best vector as Rust to `rust`, atomically.
///
/// # Errors
/// Serialisation or I/O errors.
pub fn write(
    cal: &Calibration,
    json: &std::path::Path,
    rust: Option<&std::path::Path>,
) -> Result<()> {
    crate::output::write_atomic(json, to_json(cal)?.as_bytes())?;
    if let Some(r) = rust {
        crate::output::write_atomic(r, calibrated_source(&cal.best, cal.observer_gain).as_bytes())?;
    }
    Ok(())
}
