//! User-defined scenarios from TOML files (`furuta run --config FILE.toml`).
//!
//! The file is a [`ScenarioSpec`] in TOML; unknown keys are rejected, and so are values the
//! components reject (a negative stiffness, a zero sample period, …). Every error names the
//! file, the line and column, and the reason. See `experiments/configs/example.toml`.

use std::path::Path;

use crate::error::{ExperimentError, Result};
use crate::spec::ScenarioSpec;

/// 1-based (line, column) of byte offset `at` in `text`.
pub(crate) fn line_column(text: &str, at: usize) -> (usize, usize) {
    let at = at.min(text.len());
    let before = text.get(..at).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let column = before
        .rfind('\n')
        .map_or(before.chars().count(), |nl| before.get(nl + 1..).map_or(0, |s| s.chars().count()))
        + 1;
    (line, column)
}

/// Line starts of a text, for many [`line_column`] look-ups in `O(log n)` each (a sweep file
/// of 100 000 levels).
pub(crate) struct LineIndex<'t> {
    text: &'t str,
    starts: Vec<usize>,
}

impl<'t> LineIndex<'t> {
    pub(crate) fn new(text: &'t str) -> Self {
        let starts = std::iter::once(0)
            .chain(text.bytes().enumerate().filter(|&(_, b)| b == b'\n').map(|(i, _)| i + 1))
            .collect();
        Self { text, starts }
    }

    /// 1-based (line, column) of byte offset `at`, as [`line_column`].
    pub(crate) fn at(&self, at: usize) -> (usize, usize) {
        let at = at.min(self.text.len());
        let line = self.starts.partition_point(|&s| s <= at).max(1);
        let start = self.starts.get(line - 1).copied().unwrap_or(0);
        let column = self.text.get(start..at).map_or(0, |s| s.chars().count()) + 1;
        (line, column)
    }
}

/// Every key path of a TOML table with the byte offset of its key, in document order.
pub(crate) fn key_offsets(table: &toml::de::DeTable<'_>) -> Vec<(String, usize)> {
    let mut out = Vec::new();
    key_paths(table, "", &mut out);
    out
}

/// The key path whose key starts at 1-based (`line`, `column`) of `text`, if any.
pub(crate) fn key_at(text: &str, line: usize, column: usize) -> Option<String> {
    let doc = toml::de::DeTable::parse(text).ok()?;
    let index = LineIndex::new(text);
    key_offsets(doc.get_ref())
        .into_iter()
        .find(|(_, at)| index.at(*at) == (line, column))
        .map(|(p, _)| p)
}

/// Reads at most [`MAX_CONFIG_BYTES`] + 1 bytes of a file (`--config /dev/zero` fails at
/// once) as UTF-8 text.
///
/// # Errors
/// [`ExperimentError::Io`] if it cannot be read, [`ExperimentError::Config`] if it is larger
/// than the limit or not UTF-8.
pub fn read_capped(path: &Path) -> Result<String> {
    use std::io::Read as _;
    let io = |source| ExperimentError::Io { path: path.to_path_buf(), source };
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .map_err(io)?
        .take(MAX_CONFIG_BYTES as u64 + 1)
        .read_to_end(&mut bytes)
        .map_err(io)?;
    let refuse = |reason: String| ExperimentError::Config {
        file: path.to_path_buf(),
        line: 0,
        column: 0,
        reason,
    };
    if bytes.len() > MAX_CONFIG_BYTES {
        return Err(refuse(format!("file larger than {MAX_CONFIG_BYTES} bytes")));
    }
    String::from_utf8(bytes).map_err(|e| {
        refuse(format!("not UTF-8 text (invalid byte at offset {})", e.utf8_error().valid_up_to()))
    })
}

/// Every key path of a TOML document (`friction.sigma0`, `a[0].b`) with the byte offset of
/// its key, in document order.
fn key_paths(table: &toml::de::DeTable<'_>, prefix: &str, out: &mut Vec<(String, usize)>) {
    for (key, value) in table {
        let path = if prefix.is_empty() {
            key.get_ref().to_string()
        } else {
            format!("{prefix}.{}", key.get_ref())
        };
        out.push((path.clone(), key.span().start));
        match value.get_ref() {
            toml::de::DeValue::Table(t) => key_paths(t, &path, out),
            toml::de::DeValue::Array(items) => {
                for (i, item) in items.iter().enumerate() {
                    if let toml::de::DeValue::Table(t) = item.get_ref() {
                        key_paths(t, &format!("{path}[{i}]"), out);
                    }
                }
            }
            _ => {}
        }
    }
}

/// Whether the dotted `path` (with `[i]` indices) names a value in `value`.
fn has_path(value: &toml::Value, path: &str) -> bool {
    let mut v = value;
    for part in path.split('.') {
        let (name, index) = match part.split_once('[') {
            Some((n, rest)) => (n, rest.trim_end_matches(']').parse::<usize>().ok()),
            None => (part, None),
        };
        let Some(next) = v.get(name) else { return false };
        v = match index {
            Some(i) => match next.get(i) {
                Some(x) => x,
                None => return false,
            },
            None => next,
        };
    }
    true
}

/// The key of `paths` that a parameter error's `name` refers to: the exact path, else the
/// path under `context` that ends in the leaf name, else the only path that does.
fn locate<'a>(
    paths: &'a [(String, usize)],
    context: &str,
    name: &str,
) -> Option<&'a (String, usize)> {
    let full = if context.is_empty() || name.starts_with(context) {
        name.to_owned()
    } else {
        format!("{context}.{name}")
    };
    let leaf = name.rsplit('.').next().unwrap_or(name);
    let ends = |p: &str| p == leaf || p.ends_with(&format!(".{leaf}"));
    paths
        .iter()
        .find(|(p, _)| *p == full || *p == name)
        .or_else(|| {
            paths.iter().find(|(p, _)| {
                (context.is_empty() || p.starts_with(&format!("{context}."))) && ends(p)
            })
        })
        .or_else(|| {
            let mut it = paths.iter().filter(|(p, _)| ends(p));
            match (it.next(), it.next()) {
                (Some(only), None) => Some(only),
                _ => None,
            }
        })
        .or_else(|| paths.iter().find(|(p, _)| !context.is_empty() && p == context))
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
        ExperimentError::WrongPlant { option, .. } => *option,
        _ => return None,
    };
    Some(name.to_owned())
}

/// Largest accepted configuration file (bytes).
pub const MAX_CONFIG_BYTES: usize = 1 << 20;

/// Former key names serde still accepts (`#[serde(alias)]`), with the name they are written
/// under: LuGre's `σ2` is `viscous` in every model since issue 27.
const KEY_ALIASES: &[(&str, &str)] = &[("sigma2", "viscous")];

/// `path` with its last key written under its current name, if it is a former one.
fn unaliased(path: &str) -> String {
    let (parent, last) = path.rsplit_once('.').map_or(("", path), |(p, l)| (p, l));
    match KEY_ALIASES.iter().find(|(old, _)| *old == last) {
        Some((_, new)) if parent.is_empty() => (*new).to_owned(),
        Some((_, new)) => format!("{parent}.{new}"),
        None => path.to_owned(),
    }
}

/// Parses a scenario from TOML text; `file` is used in error messages only.
///
/// # Errors
/// [`ExperimentError::Config`] with the line, column and reason, for syntax errors, unknown
/// keys (in every table, variants without fields included), wrong types, an unsafe id, and
/// values the components reject.
pub fn parse(text: &str, file: &Path) -> Result<ScenarioSpec> {
    let err = |at: Option<usize>, reason: String| {
        let (line, column) = at.map_or((0, 0), |at| line_column(text, at));
        ExperimentError::Config { file: file.to_path_buf(), line, column, reason }
    };
    if text.len() > MAX_CONFIG_BYTES {
        return Err(err(None, format!("file larger than {MAX_CONFIG_BYTES} bytes")));
    }
    let document = toml::de::DeTable::parse(text)
        .map_err(|e| err(e.span().map(|s| s.start), e.message().trim().to_owned()))?;
    let mut paths = Vec::new();
    key_paths(document.get_ref(), "", &mut paths);
    let spec: ScenarioSpec = toml::from_str(text)
        .map_err(|e| err(e.span().map(|s| s.start), e.message().trim().to_owned()))?;
    // serde ignores extra keys beside the tag of a variant without fields (`kind = "none"`
    // with `ki = 40`): every key of the file must survive the round trip.
    let canonical = toml::Value::try_from(&spec)
        .map_err(|e| ExperimentError::Serialise { what: "scenario TOML", reason: e.to_string() })?;
    if let Some((path, at)) =
        paths.iter().find(|(p, _)| !has_path(&canonical, p) && !has_path(&canonical, &unaliased(p)))
    {
        return Err(err(Some(*at), format!("unknown key `{path}` (not a field of this variant)")));
    }
    let at_key = |key: &str| paths.iter().find(|(p, _)| p == key).map(|(_, at)| *at);
    crate::spec::check_id(&spec.id).map_err(|e| err(at_key("id"), e.to_string()))?;
    crate::scenario::validate_in_context(&spec).map_err(|boxed| {
        let (context, e) = *boxed;
        let at = parameter_name(&e)
            .and_then(|name| locate(&paths, context, &name))
            .or_else(|| paths.iter().find(|(p, _)| p == context))
            .map(|(_, at)| *at);
        err(at, e.to_string())
    })?;
    Ok(spec)
}

/// Reads and parses a scenario file.
///
/// # Errors
/// [`ExperimentError::Io`] if the file cannot be read, else as [`parse`].
pub fn load(path: &Path) -> Result<ScenarioSpec> {
    let text = read_capped(path)?;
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
    fn line_index_agrees_with_line_column() {
        let t = "a = 1\nbb = \"é\"\n\nccc = 3";
        let index = LineIndex::new(t);
        for at in 0..=t.len() + 2 {
            if t.is_char_boundary(at.min(t.len())) {
                assert_eq!(index.at(at), line_column(t, at), "{at}");
            }
        }
        assert_eq!(key_at(t, 4, 1).as_deref(), Some("ccc"));
        let located = crate::error::located;
        assert_eq!(located(Path::new("big50.toml"), 0, 0, "too big"), "big50.toml: too big");
        assert_eq!(located(Path::new("f.toml"), 2, 3, "bad"), "f.toml:2:3: bad");
    }

    #[test]
    fn key_paths_with_offsets() {
        let t = "id = \"x\"\n[compensator]\nkind = \"pi\"\nki = -3\n";
        let doc = toml::de::DeTable::parse(t).unwrap();
        let mut paths = Vec::new();
        key_paths(doc.get_ref(), "", &mut paths);
        let ki = paths.iter().find(|(p, _)| p == "compensator.ki").unwrap();
        assert_eq!(line_column(t, ki.1), (4, 1));
        let t = "friction = { model = \"dahl\", sigma0 = -1.0 }\n";
        let doc = toml::de::DeTable::parse(t).unwrap();
        let mut paths = Vec::new();
        key_paths(doc.get_ref(), "", &mut paths);
        let s0 = locate(&paths, "friction", "sigma0").unwrap();
        assert_eq!(line_column(t, s0.1), (1, 30));
    }
}
