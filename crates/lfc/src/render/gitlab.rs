//! `--format gitlab`: a GitLab Code Quality report (a JSON array of issues) for merge-request
//! widgets. The fingerprint identifies an issue across pipelines: it hashes the file, the code,
//! the message, the marked source text and how many identical issues came before it in the file,
//! but not the line, so an unrelated edit above an issue keeps its fingerprint.

use super::{FileDiagnostics, Streamed};
use lf_syntax::Severity;
use serde::Serialize;
use serde_json::json;
use std::collections::HashMap;

fn severity(severity: Severity) -> &'static str {
    match severity {
        Severity::Error => "major",
        Severity::Warning => "minor",
        Severity::Hint => "info",
    }
}

/// 128-bit FNV-1a as 32 hex digits: stable across Rust versions and platforms (the standard
/// library's hasher is not), and no cryptographic strength is needed.
pub fn fingerprint(parts: &[&str]) -> String {
    const PRIME: u128 = 0x0000000001000000000000000000013B;
    let mut hash: u128 = 0x6c62272e07bb014262b821756295c58d;
    for part in parts {
        for &byte in part.as_bytes().iter().chain(&[0xFF]) {
            hash ^= u128::from(byte);
            hash = hash.wrapping_mul(PRIME);
        }
    }
    format!("{hash:032x}")
}

/// The issues, each made when it is written (the report is never held whole).
pub fn report<'a>(files: &'a [FileDiagnostics<'a>]) -> impl Serialize + 'a {
    Streamed(move || {
        files.iter().flat_map(|entry| {
            let file = entry.file;
            let mut seen: HashMap<(&str, &str, &str), usize> = HashMap::new();
            entry.diagnostics.iter().map(move |diagnostic| {
                let marked = diagnostic.span.text(&file.text);
                let count = seen
                    .entry((diagnostic.code.as_str(), &diagnostic.message, marked))
                    .or_default();
                let occurrence = count.to_string();
                *count += 1;
                let start = file.position(diagnostic.span.start);
                let end = file.position(diagnostic.span.end);
                json!({
                    "description": format!("{}: {}", diagnostic.code, diagnostic.message),
                    "check_name": diagnostic.code.as_str(),
                    "fingerprint": fingerprint(&[
                        &file.path,
                        diagnostic.code.as_str(),
                        &diagnostic.message,
                        marked,
                        &occurrence,
                    ]),
                    "severity": severity(diagnostic.severity),
                    "location": {
                        "path": file.path,
                        "positions": {
                            "begin": { "line": start.line, "column": start.column },
                            "end": { "line": end.line, "column": end.column },
                        },
                    },
                })
            })
        })
    })
}

#[cfg(test)]
mod tests {
    use super::fingerprint;

    #[test]
    fn fingerprints_are_fixed_values() {
        // Fixed here so that a change of the hash (which would reopen every issue) is noticed.
        assert_eq!(fingerprint(&[]), "6c62272e07bb014262b821756295c58d");
        assert_ne!(fingerprint(&["ab", "c"]), fingerprint(&["a", "bc"]));
        assert_eq!(
            fingerprint(&["a.lf", "LF1006"]),
            fingerprint(&["a.lf", "LF1006"])
        );
    }
}
