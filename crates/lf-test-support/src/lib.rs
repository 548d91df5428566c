//! Fixtures shared by several crates' test suites (a dev-dependency only): compiled state
//! machines and `.bundle` archives written with lf-model's bundle writer, for the core's and the
//! uploader's tests alike; the corpus path; the one snapshot form of diagnostics.

use lf_model::bundle::BundleContents;
use lf_syntax::{Diagnostic, Encoding, LineIndex};
use serde_json::json;
use std::fmt::Write as _;
use std::path::PathBuf;

/// Where Franka's real files are: `LFC_CORPUS` if set, else `../shared/corpus` beside the
/// repository (where CI has them). A user's clone has neither: see [`corpus`].
pub fn corpus_root() -> PathBuf {
    match std::env::var_os("LFC_CORPUS") {
        Some(dir) if !dir.is_empty() => PathBuf::from(dir),
        _ => PathBuf::from(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../../shared/corpus"
        )),
    }
}

/// `relative` inside [`corpus_root`].
pub fn corpus(relative: &str) -> PathBuf {
    corpus_root().join(relative)
}

/// Whether a test that reads the corpus should skip: `true` when there is no corpus and `CI` is
/// not set, after one line on stderr that says what was skipped and how to get the files. With
/// `CI` set a missing corpus panics: CI must never pass on nothing. Every test that reads the
/// corpus starts with `if lf_test_support::missing_corpus() { return; }`.
pub fn missing_corpus() -> bool {
    let root = corpus_root();
    if root.is_dir() {
        return false;
    }
    let ci = std::env::var("CI").is_ok_and(|v| !v.is_empty() && v != "false" && v != "0");
    assert!(
        !ci,
        "CI is set but Franka's corpus is missing at {} (set LFC_CORPUS)",
        root.display()
    );
    eprintln!(
        "skipped: this test reads Franka's corpus, which is not at {}; set LFC_CORPUS to the folder of Franka's files to run it",
        root.display()
    );
    true
}

/// Every `.lf` file below `relative` inside the corpus, sorted; empty when [`missing_corpus`]
/// skips. Panics naming the folder if it cannot be read.
pub fn corpus_lf_files(relative: &str) -> Vec<PathBuf> {
    if missing_corpus() {
        return Vec::new();
    }
    lf_files(&corpus(relative))
}

/// Copies the folder `from` to `to`, recursively (a fixture or example into a scratch folder
/// that a test may write into). Panics naming the path it could not read or write.
pub fn copy_dir(from: &std::path::Path, to: &std::path::Path) {
    std::fs::create_dir_all(to).unwrap_or_else(|e| panic!("create {}: {e}", to.display()));
    let entries =
        std::fs::read_dir(from).unwrap_or_else(|e| panic!("read {}: {e}", from.display()));
    for entry in entries {
        let entry = entry.unwrap_or_else(|e| panic!("read {}: {e}", from.display()));
        let target = to.join(entry.file_name());
        if entry.path().is_dir() {
            copy_dir(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), &target)
                .unwrap_or_else(|e| panic!("copy {}: {e}", entry.path().display()));
        }
    }
}

/// Every `.lf` file below `dir` (at any depth), sorted. Panics naming the folder if it cannot
/// be read.
pub fn lf_files(dir: &std::path::Path) -> Vec<PathBuf> {
    fn walk(dir: &std::path::Path, out: &mut Vec<PathBuf>) {
        let entries = std::fs::read_dir(dir)
            .unwrap_or_else(|e| panic!("cannot read the folder {}: {e}", dir.display()));
        for entry in entries.flatten() {
            let path = entry.path();
            if path.is_dir() {
                walk(&path, out);
            } else if path.extension().is_some_and(|e| e == "lf") {
                out.push(path);
            }
        }
    }
    let mut out = Vec::new();
    walk(dir, &mut out);
    out.sort();
    out
}

/// The one snapshot form of diagnostics, for every suite: a line each,
/// `line:col-line:col severity[CODE] message` (1-based, columns in Unicode scalars), or
/// `(no diagnostics)`.
pub fn render_diagnostics(text: &str, diagnostics: &[Diagnostic]) -> String {
    let mut out = String::new();
    render_file(&mut out, None, text, diagnostics);
    if out.is_empty() {
        out.push_str("(no diagnostics)\n");
    }
    out
}

/// [`render_diagnostics`] for one file of several, each line prefixed with `path:`, appended to
/// `out` (nothing for a clean file).
pub fn render_file(out: &mut String, path: Option<&str>, text: &str, diagnostics: &[Diagnostic]) {
    let index = LineIndex::new(text);
    for d in diagnostics {
        let start = index.line_col(text, d.span.start, Encoding::Scalar);
        let end = index.line_col(text, d.span.end, Encoding::Scalar);
        let prefix = path.map(|p| format!("{p}:")).unwrap_or_default();
        let _ = writeln!(
            out,
            "{prefix}{}:{}-{}:{} {}[{}] {}",
            start.line + 1,
            start.column + 1,
            end.line + 1,
            end.column + 1,
            d.severity,
            d.code,
            d.message
        );
    }
}

/// A compiled state machine (spec §5 JSON) whose root has one linked child per target, the
/// first of them the first child.
pub fn machine(links: &[&str]) -> Vec<u8> {
    let empty = json!({"structType": {}});
    let mut children = serde_json::Map::new();
    for (index, target) in links.iter().enumerate() {
        children.insert(
            format!("c{index}"),
            json!({"parameter": {"struct": {}}, "link": target, "clientData": {}}),
        );
    }
    let first = match links.is_empty() {
        true => json!(null),
        false => json!("c0"),
    };
    serde_json::to_vec(&json!({
        "parameter": {"struct": {}},
        "state": {
            "entry": null, "variableType": empty, "children": children, "exit": null,
            "connections": [], "actions": [], "ports": [], "resultType": empty,
            "parameterType": empty, "first": first
        },
        "clientData": {}
    }))
    .expect("JSON serialises")
}

/// A valid `.bundle`: `machines` are `(root name, link targets)`, with a `logo.svg` resource.
pub fn bundle(
    name: &str,
    version: &str,
    dependencies: &[&str],
    machines: &[(&str, &[&str])],
) -> Vec<u8> {
    padded_bundle(name, version, dependencies, machines, 0)
}

/// Like [`bundle`], with `padding` bytes of incompressible filler (`noise.bin`), for size limits.
pub fn padded_bundle(
    name: &str,
    version: &str,
    dependencies: &[&str],
    machines: &[(&str, &[&str])],
    padding: usize,
) -> Vec<u8> {
    let mut resources = vec![("logo.svg".to_owned(), b"<svg/>".to_vec())];
    if padding > 0 {
        let mut state = 0x9e37_79b9_u32 ^ padding as u32;
        let noise = (0..padding)
            .map(|_| {
                state ^= state << 13;
                state ^= state >> 17;
                state ^= state << 5;
                state as u8
            })
            .collect();
        resources.push(("noise.bin".to_owned(), noise));
    }
    let contents = BundleContents {
        manifest: json!({"dependencies": dependencies, "version": version, "name": name}),
        state_machines: machines
            .iter()
            .map(|(root, links)| (root.to_string(), machine(links)))
            .collect(),
        resources,
    };
    lf_model::bundle::write(&contents).expect("bundle writes")
}
