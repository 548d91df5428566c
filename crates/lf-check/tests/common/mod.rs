//! Helpers shared by the rule test files (types, desk, lua).

use lf_syntax::{Diagnostic, Encoding, LineIndex};
use std::path::{Path, PathBuf};

const CORPUS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/corpus");

/// One line per diagnostic: `CODE severity line:col-line:col message` (1-based, scalars).
pub fn render(text: &str, diagnostics: &[Diagnostic]) -> String {
    let index = LineIndex::new(text);
    let mut out = String::new();
    for d in diagnostics {
        let start = index.line_col(text, d.span.start, Encoding::Scalar);
        let end = index.line_col(text, d.span.end, Encoding::Scalar);
        out.push_str(&format!(
            "{} {} {}:{}-{}:{} {}\n",
            d.code,
            d.severity,
            start.line + 1,
            start.column + 1,
            end.line + 1,
            end.column + 1,
            d.message
        ));
    }
    if out.is_empty() {
        out.push_str("(no diagnostics)\n");
    }
    out
}

/// The 11 official `.lf` sources of the corpus (files in a `sources/` folder), sorted.
#[allow(dead_code)] // not every test file walks the corpus
pub fn corpus_sources() -> Vec<PathBuf> {
    let mut files = Vec::new();
    let mut stack = vec![Path::new(CORPUS).join("the_reference_platform")];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).into_iter().flatten().flatten() {
            let path = entry.path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "lf")
                && path.parent().is_some_and(|p| p.ends_with("sources"))
            {
                files.push(path);
            }
        }
    }
    files.sort();
    files
}
