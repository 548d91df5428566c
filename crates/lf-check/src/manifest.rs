//! `manifest.json` (spec §6.2): parsed leniently, every problem a diagnostic against the
//! manifest's own text (LF5002–LF5008, LF5017).

use lf_syntax::{Code, Diagnostic, LineIndex, Span};

/// What a manifest says, as far as it could be read.
#[derive(Clone, PartialEq, Debug, Default)]
pub struct Manifest {
    pub name: Option<String>,
    pub version: Option<String>,
    /// `dependencies`, in the given order; empty if absent or malformed.
    pub dependencies: Vec<String>,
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
    let value: serde_json::Value = match serde_json::from_str(json) {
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
                Some(version) => {
                    if !is_dotted_numbers(version) {
                        diagnostics.push(Diagnostic::new(
                            Code::LF5005,
                            value_span,
                            "`version` must be dotted numbers `^[0-9]+(\\.[0-9]+)*$`",
                        ));
                    }
                    manifest.version = Some(version.to_string());
                }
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
    if manifest.version.is_none() && !object.contains_key("version") {
        // §6.2: `version` is required; a missing one is reported like a wrong type.
        diagnostics.push(Diagnostic::new(
            Code::LF5004,
            whole,
            "`version` must be a string (it is missing)",
        ));
    }
    (manifest, diagnostics)
}

/// `^[0-9]+(\.[0-9]+)*$`.
pub fn is_dotted_numbers(version: &str) -> bool {
    !version.is_empty()
        && version
            .split('.')
            .all(|part| !part.is_empty() && part.bytes().all(|b| b.is_ascii_digit()))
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

    #[test]
    fn official_manifest_is_clean() {
        let (manifest, diagnostics) = parse("{\"version\":\"1.0\"}\n", "ride_tutorial");
        assert!(diagnostics.is_empty());
        assert_eq!(manifest.version.as_deref(), Some("1.0"));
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
    fn dotted_numbers() {
        assert!(is_dotted_numbers("1"));
        assert!(is_dotted_numbers("5.3.0"));
        assert!(!is_dotted_numbers("1."));
        assert!(!is_dotted_numbers("v1"));
        assert!(!is_dotted_numbers(""));
    }
}
