//! User-defined scenarios from TOML files (`furuta run --config FILE.toml`).
//!
//! The file is a [`ScenarioSpec`] in TOML; unknown keys are rejected, and so are values the
//! components reject (a negative stiffness, a zero sample period, …). Every error names the
//! file, the line and column, and the reason. See `experiments/configs/example.toml`.

use std::path::Path;

use crate::error::{ExperimentError, Result};
use crate::spec::ScenarioSpec;

/// 1-based (line, column) of byte offset `at` in `text`.
fn line_column(text: &str, at: usize) -> (usize, usize) {
    let at = at.min(text.len());
    let before = text.get(..at).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let column = before
        .rfind('\n')
        .map_or(before.chars().count(), |nl| before.get(nl + 1..).map_or(0, |s| s.chars().count()))
        + 1;
    (line, column)
}

/// The line of the first `key = …` assignment of the leaf key `key` (a dotted name such as
/// `compensator.ki` matches `ki` inside a `[compensator]` table, or `compensator.ki = ` /
/// `ki =` anywhere as a fallback).
fn find_key(text: &str, key: &str) -> Option<(usize, usize)> {
    let leaf = key.rsplit('.').next().unwrap_or(key);
    let leaf = leaf.split('[').next().unwrap_or(leaf);
    let mut offset = 0;
    for line in text.split_inclusive('\n') {
        let trimmed = line.trim_start();
        let indent = line.len() - trimmed.len();
        let name = trimmed.split('=').next().unwrap_or("").trim();
        if trimmed.contains('=') && (name == leaf || name.ends_with(&format!(".{leaf}"))) {
            return Some(line_column(text, offset + indent));
        }
        // Inline tables: `friction = { model = "dahl", sigma0 = -1 }`.
        if let Some(pos) = find_inline(trimmed, leaf) {
            return Some(line_column(text, offset + indent + pos));
        }
        offset += line.len();
    }
    None
}

fn find_inline(line: &str, leaf: &str) -> Option<usize> {
    let mut start = 0;
    while let Some(i) = line.get(start..).and_then(|s| s.find(leaf)) {
        let at = start + i;
        let before = line.get(..at).unwrap_or("");
        let after = line.get(at + leaf.len()..).unwrap_or("");
        let boundary = before.ends_with(['{', ',', ' ']) && after.trim_start().starts_with('=');
        if boundary && before.contains('{') {
            return Some(at);
        }
        start = at + leaf.len();
    }
    None
}

/// The parameter name carried by a validation error, if any.
fn parameter_name(e: &ExperimentError) -> Option<String> {
    let name = match e {
        ExperimentError::InvalidParameter { name, .. }
        | ExperimentError::Friction(friction_models::FrictionError::InvalidParameter {
            name,
            ..
        })
        | ExperimentError::Dynamics(furuta_dynamics::DynamicsError::InvalidParameter {
            name,
            ..
        }) => *name,
        _ => return None,
    };
    Some(name.to_owned())
}

/// Parses a scenario from TOML text; `file` is used in error messages only.
///
/// # Errors
/// [`ExperimentError::Config`] with the line, column and reason, for syntax errors, unknown
/// keys, wrong types, and values the components reject.
pub fn parse(text: &str, file: &Path) -> Result<ScenarioSpec> {
    let spec: ScenarioSpec = toml::from_str(text).map_err(|e| {
        let (line, column) = e.span().map_or((0, 0), |s| line_column(text, s.start));
        ExperimentError::Config {
            file: file.to_path_buf(),
            line,
            column,
            reason: e.message().trim().to_owned(),
        }
    })?;
    crate::scenario::validate(&spec).map_err(|e| {
        let (line, column) =
            parameter_name(&e).and_then(|name| find_key(text, &name)).unwrap_or((0, 0));
        ExperimentError::Config { file: file.to_path_buf(), line, column, reason: e.to_string() }
    })?;
    Ok(spec)
}

/// Reads and parses a scenario file.
///
/// # Errors
/// [`ExperimentError::Io`] if the file cannot be read, else as [`parse`].
pub fn load(path: &Path) -> Result<ScenarioSpec> {
    let text = std::fs::read_to_string(path)
        .map_err(|source| ExperimentError::Io { path: path.to_path_buf(), source })?;
    parse(&text, path)
}

/// The TOML text of a scenario (the inverse of [`parse`]).
///
/// # Errors
/// [`ExperimentError::Serialise`] (not expected for registry scenarios).
pub fn to_toml(spec: &ScenarioSpec) -> Result<String> {
    toml::to_string(spec)
        .map_err(|e| ExperimentError::Serialise { what: "scenario TOML", reason: e.to_string() })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_and_column() {
        let t = "a = 1\nbb = 2\n";
        assert_eq!(line_column(t, 0), (1, 1));
        assert_eq!(line_column(t, 6), (2, 1));
        assert_eq!(line_column(t, 9), (2, 4));
    }

    #[test]
    fn finds_keys_in_tables_and_inline_tables() {
        let t = "id = \"x\"\n[compensator]\nkind = \"pi\"\nki = -3\n";
        assert_eq!(find_key(t, "compensator.ki"), Some((4, 1)));
        let t = "friction = { model = \"dahl\", sigma0 = -1.0 }\n";
        assert_eq!(find_key(t, "sigma0").map(|p| p.0), Some(1));
    }
}
