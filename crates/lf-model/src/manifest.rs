//! `manifest.json` (spec §6.2), one typed [`Manifest`] for everyone who reads one: the checker
//! (a source manifest, leniently: every problem a diagnostic against the manifest's own text,
//! LF5002–LF5008, LF5017), the bundler (the compiled form written into a `.bundle`) and the core
//! (a compiled manifest, which must also carry its `name`). [`Version`] is the one dotted-number
//! version type and its order.

use lf_syntax::{Code, Diagnostic, LineIndex, Severity, Span};
use serde_json::{Map, Value};
use std::cmp::Ordering;
use std::fmt;

/// What a manifest says, as far as it could be read.
#[derive(Clone, PartialEq, Debug, Default)]
pub struct Manifest {
    pub name: Option<String>,
    /// `None` when missing or not dotted numbers (both are diagnostics).
    pub version: Option<Version>,
    /// `dependencies`, in the given order; empty if absent or malformed.
    pub dependencies: Vec<String>,
}

impl Manifest {
    /// The compiled `manifest.json` of a `.bundle` (§6.2): `{"dependencies": […], "version": "…",
    /// "name": "<folder>"}`, in that key order; other keys dropped. `None` without a version
    /// (a manifest with an error diagnostic is never compiled).
    pub fn compiled(&self, folder_name: &str) -> Option<Value> {
        let version = self.version.as_ref()?;
        let dependencies = self
            .dependencies
            .iter()
            .map(|name| Value::String(name.clone()))
            .collect();
        let mut out = Map::new();
        out.insert("dependencies".to_string(), Value::Array(dependencies));
        out.insert(
            "version".to_string(),
            Value::String(version.as_str().to_string()),
        );
        out.insert("name".to_string(), Value::String(folder_name.to_string()));
        Some(Value::Object(out))
    }
}

/// Why a compiled manifest (inside a `.bundle`) is not usable.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum CompiledError {
    #[error("manifest.json has no `name`; upload a compiled bundle (`lfc bundle`)")]
    NoName,
    #[error("manifest.json: {0}")]
    Invalid(String),
}

/// Reads the compiled manifest of a `.bundle` by the same rules as a source manifest (warnings
/// such as unknown keys are not errors), and requires its `name`.
pub fn read_compiled(manifest: &Value) -> Result<Manifest, CompiledError> {
    let text = serde_json::to_string(manifest)
        .map_err(|error| CompiledError::Invalid(error.to_string()))?;
    let folder = manifest
        .get("name")
        .and_then(Value::as_str)
        .unwrap_or_default()
        .to_string();
    let (read, diagnostics) = parse(&text, &folder);
    if let Some(error) = diagnostics
        .iter()
        .find(|d| d.severity == Severity::Error && d.code != Code::LF5006)
    {
        return Err(CompiledError::Invalid(error.message.clone()));
    }
    match read.name {
        Some(_) => Ok(read),
        None if manifest.get("name").is_some() => Err(CompiledError::Invalid(
            "`name` must be a string".to_string(),
        )),
        None => Err(CompiledError::NoName),
    }
}

/// A dotted-number version (`^[0-9]+(\.[0-9]+)*$`, §6.2), ordered numerically with missing
/// components counting as 0 (`1.10` > `1.9`, `1.0` = `1`). Keeps its text as written.
#[derive(Clone, Debug)]
pub struct Version {
    text: String,
    parts: Vec<u64>,
}

impl Version {
    /// `None` unless `text` is dotted numbers (each part fitting a `u64`).
    pub fn parse(text: &str) -> Option<Version> {
        if text.is_empty() {
            return None;
        }
        let parts = text
            .split('.')
            .map(|part| {
                if part.is_empty() || !part.bytes().all(|byte| byte.is_ascii_digit()) {
                    None
                } else {
                    part.parse::<u64>().ok()
                }
            })
            .collect::<Option<Vec<u64>>>()?;
        Some(Version {
            text: text.to_string(),
            parts,
        })
    }

    pub fn as_str(&self) -> &str {
        &self.text
    }
}

impl Ord for Version {
    fn cmp(&self, other: &Version) -> Ordering {
        let length = self.parts.len().max(other.parts.len());
        (0..length)
            .map(|index| {
                let a = self.parts.get(index).copied().unwrap_or(0);
                let b = other.parts.get(index).copied().unwrap_or(0);
                a.cmp(&b)
            })
            .find(|order| order.is_ne())
            .unwrap_or(Ordering::Equal)
    }
}

impl PartialOrd for Version {
    fn partial_cmp(&self, other: &Version) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// Equal as numbers (`1.0` == `1`), like the order.
impl PartialEq for Version {
    fn eq(&self, other: &Version) -> bool {
        self.cmp(other).is_eq()
    }
}

impl Eq for Version {}

impl fmt::Display for Version {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.text)
    }
}

/// Parses `text` as the manifest of the bundle folder named `folder`.
pub fn parse(text: &str, folder: &str) -> (Manifest, Vec<Diagnostic>) {
    let mut diagnostics = Vec::new();
    let mut manifest = Manifest::default();
    // A UTF-8 byte order mark (Windows editors write one) is read as whitespace; spans keep
    // pointing into the original text because the mark becomes three spaces.
    let unmarked;
    let json = match text.strip_prefix('\u{feff}') {
        Some(rest) => {
            unmarked = format!("   {rest}");
            unmarked.as_str()
        }
        None => text,
    };
    let value: Value = match serde_json::from_str(json) {
        Ok(value) => value,
        Err(error) => {
            let offset = json_error_offset(text, error.line(), error.column());
            let detail = strip_position(&error.to_string());
            diagnostics.push(Diagnostic::new(
                Code::LF5002,
                Span::new(offset, next_char_end(text, offset)),
                format!("manifest.json is not valid JSON: {detail}"),
            ));
            return (manifest, diagnostics);
        }
    };
    let whole = trimmed_span(json);
    let Some(object) = value.as_object() else {
        diagnostics.push(Diagnostic::new(
            Code::LF5003,
            whole,
            "manifest.json must hold an object",
        ));
        return (manifest, diagnostics);
    };
    for (key, value) in object {
        let key_span = key_span(text, key).unwrap_or(whole);
        let value_span = value_span(text, key_span).unwrap_or(key_span);
        match key.as_str() {
            "version" => match value.as_str() {
                Some(version) => match Version::parse(version) {
                    Some(version) => manifest.version = Some(version),
                    None => diagnostics.push(Diagnostic::new(
                        Code::LF5005,
                        value_span,
                        "`version` must be dotted numbers `^[0-9]+(\\.[0-9]+)*$`",
                    )),
                },
                None => diagnostics.push(Diagnostic::new(
                    Code::LF5004,
                    value_span,
                    "`version` must be a string",
                )),
            },
            "name" => match value.as_str() {
                Some(name) => {
                    if name != folder {
                        diagnostics.push(Diagnostic::new(
                            Code::LF5006,
                            value_span,
                            format!("`name` `{name}` differs from the folder name `{folder}`"),
                        ));
                    }
                    manifest.name = Some(name.to_string());
                }
                None => diagnostics.push(Diagnostic::new(
                    Code::LF5006,
                    value_span,
                    format!("`name` {value} differs from the folder name `{folder}`"),
                )),
            },
            "dependencies" => {
                let names: Option<Vec<String>> = value.as_array().and_then(|items| {
                    items
                        .iter()
                        .map(|v| v.as_str().map(str::to_string))
                        .collect()
                });
                match names {
                    Some(names) => {
                        if names.iter().any(|d| d == folder) {
                            let span =
                                string_span_within(text, value_span, folder).unwrap_or(value_span);
                            diagnostics.push(Diagnostic::new(
                                Code::LF5017,
                                span,
                                format!("bundle `{folder}` depends on itself"),
                            ));
                        }
                        manifest.dependencies = names;
                    }
                    None => diagnostics.push(Diagnostic::new(
                        Code::LF5007,
                        value_span,
                        "`dependencies` must be an array of strings",
                    )),
                }
            }
            _ => diagnostics.push(Diagnostic::new(
                Code::LF5008,
                key_span,
                format!("unknown manifest key `{key}`"),
            )),
        }
    }
    if !object.contains_key("version") {
        // §6.2: `version` is required; a missing one is reported like a wrong type.
        diagnostics.push(Diagnostic::new(
            Code::LF5004,
            whole,
            "`version` must be a string (it is missing)",
        ));
    }
    (manifest, diagnostics)
}

/// serde_json reports 1-based lines and 1-based columns counted in bytes (0 at a line start
/// before anything was read).
fn json_error_offset(text: &str, line: usize, column: usize) -> u32 {
    if line == 0 {
        return 0;
    }
    let index = LineIndex::new(text);
    let start = index.line_start(line as u32 - 1);
    let line_end = index.line_span(line as u32 - 1, text).end;
    let offset = (start as usize + column.saturating_sub(1)).min(line_end.max(start) as usize);
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    offset as u32
}

fn next_char_end(text: &str, offset: u32) -> u32 {
    match text[offset as usize..].chars().next() {
        Some(ch) if ch != '\n' && ch != '\r' => offset + ch.len_utf8() as u32,
        _ => offset,
    }
}

/// serde_json's message without its trailing " at line L column C".
fn strip_position(message: &str) -> String {
    match message.rfind(" at line ") {
        Some(at) => message[..at].to_string(),
        None => message.to_string(),
    }
}

fn trimmed_span(text: &str) -> Span {
    let start = text.len() - text.trim_start().len();
    let end = text.trim_end().len().max(start);
    Span::new(start as u32, end as u32)
}

/// The span of `"key"` as an object key at the top level: the first occurrence of the quoted
/// key followed by `:`. Good enough for manifests, which are flat.
fn key_span(text: &str, key: &str) -> Option<Span> {
    let quoted = serde_json::to_string(key).ok()?;
    let mut from = 0;
    while let Some(found) = text[from..].find(&quoted) {
        let start = from + found;
        let end = start + quoted.len();
        if text[end..].trim_start().starts_with(':') {
            return Some(Span::new(start as u32, end as u32));
        }
        from = end;
    }
    None
}

/// The span of the JSON value after `key_span` and its `:`.
fn value_span(text: &str, key_span: Span) -> Option<Span> {
    let rest = &text[key_span.end as usize..];
    let colon = rest.find(':')?;
    let after = &rest[colon + 1..];
    let skipped = after.len() - after.trim_start().len();
    let start = key_span.end as usize + colon + 1 + skipped;
    let end = start + json_value_len(&text[start..]);
    Some(Span::new(start as u32, end as u32))
}

/// The length of the JSON value at the start of `text` (which is valid JSON around it).
fn json_value_len(text: &str) -> usize {
    let mut depth = 0usize;
    let mut in_string = false;
    let mut escaped = false;
    for (index, ch) in text.char_indices() {
        if in_string {
            if escaped {
                escaped = false;
            } else if ch == '\\' {
                escaped = true;
            } else if ch == '"' {
                in_string = false;
                if depth == 0 {
                    return index + 1;
                }
            }
            continue;
        }
        match ch {
            '"' => in_string = true,
            '[' | '{' => depth += 1,
            ']' | '}' => {
                if depth == 0 {
                    return index;
                }
                depth -= 1;
                if depth == 0 {
                    return index + 1;
                }
            }
            ',' if depth == 0 => return index,
            c if c.is_whitespace() && depth == 0 => return index,
            _ => {}
        }
    }
    text.len()
}

fn string_span_within(text: &str, within: Span, value: &str) -> Option<Span> {
    let quoted = serde_json::to_string(value).ok()?;
    let found = within.text(text).find(&quoted)?;
    let start = within.start + found as u32;
    Some(Span::new(start, start + quoted.len() as u32))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn codes(text: &str, folder: &str) -> Vec<(Code, String)> {
        parse(text, folder)
            .1
            .into_iter()
            .map(|d| (d.code, d.span.text(text).to_string()))
            .collect()
    }

    fn compiled(source: &str, folder: &str) -> String {
        let (manifest, diagnostics) = parse(source, folder);
        assert!(
            diagnostics.iter().all(|d| d.severity != Severity::Error),
            "{diagnostics:?}"
        );
        serde_json::to_string(&manifest.compiled(folder).expect("a version")).unwrap()
    }

    #[test]
    fn official_manifest_is_clean() {
        let (manifest, diagnostics) = parse("{\"version\":\"1.0\"}\n", "ride_tutorial");
        assert!(diagnostics.is_empty());
        assert_eq!(manifest.version.as_ref().map(Version::as_str), Some("1.0"));
    }

    #[test]
    fn official_source_manifest_compiles() {
        assert_eq!(
            compiled(r#"{"version":"1.0"}"#, "ride_tutorial"),
            r#"{"dependencies":[],"version":"1.0","name":"ride_tutorial"}"#
        );
    }

    #[test]
    fn compiled_key_order_and_dropped_keys() {
        let source = r#"{"name":"measure_beer","version":"1.1","deps":1,"dependencies":["fe_lib_components","fe_lib_robot"]}"#;
        assert_eq!(
            compiled(source, "measure_beer"),
            r#"{"dependencies":["fe_lib_components","fe_lib_robot"],"version":"1.1","name":"measure_beer"}"#
        );
    }

    #[test]
    fn syntax_error_points_at_the_json_error() {
        let text = "{\n  \"version\": \"1\",\n}";
        let (_, diagnostics) = parse(text, "b");
        assert_eq!(diagnostics.len(), 1);
        assert_eq!(diagnostics[0].code, Code::LF5002);
        assert_eq!(diagnostics[0].span.start as usize, text.rfind('}').unwrap());
    }

    #[test]
    fn each_rule_has_its_code() {
        assert_eq!(codes("[]", "b"), [(Code::LF5003, "[]".to_string())]);
        assert_eq!(
            codes("{\"version\": 1.0}", "b"),
            [(Code::LF5004, "1.0".to_string())]
        );
        assert_eq!(
            codes("{\"name\": \"b\"}", "b"),
            [(Code::LF5004, "{\"name\": \"b\"}".to_string())]
        );
        assert_eq!(
            codes("{\"version\": \"1.0-beta\"}", "b"),
            [(Code::LF5005, "\"1.0-beta\"".to_string())]
        );
        assert_eq!(
            codes("{\"version\": \"1\", \"name\": \"Tutorial\"}", "tutorial"),
            [(Code::LF5006, "\"Tutorial\"".to_string())]
        );
        assert_eq!(
            codes(
                "{\"version\": \"1\", \"dependencies\": \"fe_lib_robot\"}",
                "b"
            ),
            [(Code::LF5007, "\"fe_lib_robot\"".to_string())]
        );
        assert_eq!(
            codes("{\"version\": \"1\", \"deps\": []}", "b"),
            [(Code::LF5008, "\"deps\"".to_string())]
        );
        assert_eq!(
            codes(
                "{\"version\": \"1\", \"dependencies\": [\"x\", \"a\"]}",
                "a"
            ),
            [(Code::LF5017, "\"a\"".to_string())]
        );
    }

    #[test]
    fn a_byte_order_mark_is_whitespace() {
        let text = "\u{feff}{\"version\": 1}";
        let (_, diagnostics) = parse(text, "b");
        assert_eq!(diagnostics.len(), 1);
        assert_eq!(diagnostics[0].code, Code::LF5004);
        assert_eq!(diagnostics[0].span.text(text), "1");
    }

    #[test]
    fn compiled_manifests_need_a_name() {
        let read = |text: &str| read_compiled(&serde_json::from_str(text).unwrap());
        let ok = read(r#"{"dependencies":["lib"],"version":"1.2","name":"x"}"#).unwrap();
        assert_eq!(ok.name.as_deref(), Some("x"));
        assert_eq!(ok.dependencies, ["lib"]);
        assert_eq!(read(r#"{"version":"1"}"#), Err(CompiledError::NoName));
        assert!(matches!(
            read(r#"{"version":"1","name":3}"#),
            Err(CompiledError::Invalid(m)) if m.contains("`name` must be a string")
        ));
        assert!(matches!(
            read(r#"{"version":"v1","name":"x"}"#),
            Err(CompiledError::Invalid(m)) if m.contains("dotted numbers")
        ));
        assert!(matches!(
            read(r#"{"version":"1","name":"x","dependencies":[1]}"#),
            Err(CompiledError::Invalid(m)) if m.contains("array of strings")
        ));
        // Unknown keys are a warning in a source manifest, so not a reason to reject one.
        assert!(read(r#"{"version":"1","name":"x","extra":true}"#).is_ok());
    }

    fn version(text: &str) -> Version {
        Version::parse(text).unwrap()
    }

    #[test]
    fn versions_compare_as_numbers_not_text() {
        assert!(version("1.10") > version("1.9"));
        assert_eq!(version("1.0"), version("1"));
        assert!(version("2") < version("10"));
        assert!(version("5.3.0") > version("5.2.9"));
        assert_eq!(version("1.0").to_string(), "1.0");
    }

    #[test]
    fn versions_are_dotted_numbers() {
        for good in ["1", "5.3.0", "0.0.1"] {
            assert!(Version::parse(good).is_some(), "{good}");
        }
        for bad in [
            "",
            "1.",
            ".1",
            "1.0-beta",
            "v1",
            "1..2",
            "99999999999999999999",
        ] {
            assert!(Version::parse(bad).is_none(), "{bad}");
        }
    }
}
