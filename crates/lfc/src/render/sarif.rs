//! `--format sarif`: one SARIF 2.1.0 log (spec: OASIS SARIF v2.1.0) for code-scanning services
//! such as GitHub's. One run, one rule per code that occurs, one result per diagnostic.
//!
//! Columns are Unicode scalars (`columnKind: unicodeCodePoints`), as in every other lfc format;
//! paths are relative URIs against `%SRCROOT%` when the file was given relatively.

use super::FileDiagnostics;
use lf_syntax::{Code, Diagnostic, Severity};
use serde::Serialize;
use serde_json::{json, Value};
use std::collections::BTreeMap;

const SCHEMA: &str = "https://json.schemastore.org/sarif-2.1.0.json";

fn level(severity: Severity) -> &'static str {
    match severity {
        Severity::Error => "error",
        Severity::Warning => "warning",
        Severity::Hint => "note",
    }
}

/// A file path as a SARIF URI reference (lf-ide's one encoding).
pub fn uri(path: &str) -> String {
    lf_ide::uri::uri_reference(path)
}

fn artifact(path: &str) -> Value {
    let uri = uri(path);
    if uri.starts_with("file://") {
        json!({ "uri": uri })
    } else {
        json!({ "uri": uri, "uriBaseId": "%SRCROOT%" })
    }
}

fn rule(code: Code) -> Value {
    json!({
        "id": code.as_str(),
        "shortDescription": { "text": code.template() },
        "help": { "text": format!("Run `lfc explain {code}` for what it means and how to fix it.") },
        "defaultConfiguration": { "level": level(code.default_severity()) },
    })
}

fn result(entry: &FileDiagnostics, diagnostic: &Diagnostic, rule_index: usize) -> Value {
    let file = entry.file;
    let start = file.position(diagnostic.span.start);
    let end = file.position(diagnostic.span.end);
    let mut message = diagnostic.message.clone();
    if let Some(help) = &diagnostic.help {
        message.push_str(&format!("\nhelp: {help}"));
    }
    let mut result = json!({
        "ruleId": diagnostic.code.as_str(),
        "ruleIndex": rule_index,
        "level": level(diagnostic.severity),
        "message": { "text": message },
        "locations": [{
            "physicalLocation": {
                "artifactLocation": artifact(&file.path),
                "region": {
                    "startLine": start.line,
                    "startColumn": start.column,
                    "endLine": end.line,
                    "endColumn": end.column,
                },
            },
        }],
    });
    let related: Vec<Value> = diagnostic
        .related
        .iter()
        .enumerate()
        .map(|(id, related)| {
            let region = match &related.file {
                // Another file's text is not at hand here: its location is given in bytes.
                Some(_) => json!({
                    "byteOffset": related.span.start,
                    "byteLength": related.span.len(),
                }),
                None => {
                    let at = file.position(related.span.start);
                    let to = file.position(related.span.end);
                    json!({
                        "startLine": at.line,
                        "startColumn": at.column,
                        "endLine": to.line,
                        "endColumn": to.column,
                    })
                }
            };
            json!({
                "id": id,
                "physicalLocation": {
                    "artifactLocation": artifact(related.file.as_deref().unwrap_or(&file.path)),
                    "region": region,
                },
                "message": { "text": related.label },
            })
        })
        .collect();
    if !related.is_empty() {
        result["relatedLocations"] = Value::Array(related);
    }
    result
}

/// The log: its fields in the order SARIF viewers show them (serialized in declaration order).
#[derive(Serialize)]
pub struct Log<R> {
    #[serde(rename = "$schema")]
    schema: &'static str,
    version: &'static str,
    runs: [Run<R>; 1],
}

#[derive(Serialize)]
struct Run<R> {
    tool: Value,
    #[serde(rename = "columnKind")]
    column_kind: &'static str,
    results: R,
}

/// The results, each made when it is written: as one JSON tree, 100k results took ~30 × the
/// input's memory.
struct Results<'a> {
    files: &'a [FileDiagnostics<'a>],
    codes: BTreeMap<Code, usize>,
}

impl Serialize for Results<'_> {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_seq(self.files.iter().flat_map(|entry| {
            entry
                .diagnostics
                .iter()
                .map(move |d| result(entry, d, self.codes[&d.code]))
        }))
    }
}

/// The whole log; its results are made one at a time while it is written.
pub fn log<'a>(files: &'a [FileDiagnostics<'a>]) -> Log<impl Serialize + 'a> {
    // Rules in code order; each result points at its rule by index.
    let codes: BTreeMap<Code, usize> = files
        .iter()
        .flat_map(|f| f.diagnostics.iter().map(|d| d.code))
        .collect::<std::collections::BTreeSet<_>>()
        .into_iter()
        .enumerate()
        .map(|(index, code)| (code, index))
        .collect();
    let rules: Vec<Value> = codes.keys().map(|&code| rule(code)).collect();
    let results = Results { files, codes };
    Log {
        schema: SCHEMA,
        version: "2.1.0",
        runs: [Run {
            tool: json!({
                "driver": {
                    "name": "lfc",
                    "semanticVersion": env!("CARGO_PKG_VERSION"),
                    "rules": rules,
                },
            }),
            column_kind: "unicodeCodePoints",
            results,
        }],
    }
}

#[cfg(test)]
mod tests {
    use super::uri;

    #[test]
    fn paths_become_uri_references() {
        assert_eq!(uri("app/sources/app.lf"), "app/sources/app.lf");
        assert_eq!(uri("my app/ä.lf"), "my%20app/%C3%A4.lf");
        assert_eq!(uri("/abs/a#b.lf"), "file:///abs/a%23b.lf");
        assert_eq!(uri(r"dir\a.lf"), "dir/a.lf");
    }
}
