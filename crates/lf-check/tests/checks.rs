//! LF1xxx and LF5xxx fixtures. Every folder in `tests/fixtures/{names,bundles}/` is one case:
//! the folder is checked as a workspace (or, when it has `workspace/` and `library/`, the first
//! with the second on the library path). A case named `lfNNNN_…` must report LFNNNN, its
//! `…_ok` twin must not; the diagnostics (file, code, range, message) are snapshotted.

use lf_check::{Options, Report};
use lf_syntax::{Code, Encoding, LineIndex};
use std::path::{Path, PathBuf};

const FIXTURES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures");

fn render(report: &Report, base: &Path) -> String {
    let mut out = String::new();
    for document in &report.documents {
        let index = LineIndex::new(&document.text);
        let path = document.path.strip_prefix(base).unwrap_or(&document.path);
        for d in &document.diagnostics {
            let start = index.line_col(&document.text, d.span.start, Encoding::Scalar);
            let end = index.line_col(&document.text, d.span.end, Encoding::Scalar);
            let message = d.message.replace(&format!("{}/", base.display()), "");
            out.push_str(&format!(
                "{}:{}:{}-{}:{} {}[{}] {}\n",
                path.display(),
                start.line + 1,
                start.column + 1,
                end.line + 1,
                end.column + 1,
                d.severity,
                d.code,
                message
            ));
        }
    }
    if out.is_empty() {
        out.push_str("(no diagnostics)\n");
    }
    out
}

fn check_case(dir: &Path) -> Report {
    let (paths, lib_path) = if dir.join("workspace").is_dir() {
        (vec![dir.join("workspace")], vec![dir.join("library")])
    } else {
        (vec![dir.to_path_buf()], Vec::new())
    };
    let options = Options {
        lib_path,
        ..Options::default()
    };
    lf_check::check_paths(&paths, options).expect("fixture loads")
}

/// `lf1003_duplicate_child` → LF1003.
fn expected_code(case: &str) -> Option<Code> {
    Code::parse(case.get(..6)?)
}

fn run_area(area: &str) {
    let root = PathBuf::from(FIXTURES).join(area);
    let mut cases: Vec<PathBuf> = std::fs::read_dir(&root)
        .expect("fixture folder")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_dir())
        .collect();
    cases.sort();
    assert!(cases.len() >= 20, "too few fixtures in {area}");
    for dir in cases {
        let case = dir
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or("")
            .to_string();
        let report = check_case(&dir);
        let rendered = render(&report, &dir);
        if let Some(code) = expected_code(&case) {
            let found = report
                .documents
                .iter()
                .flat_map(|d| &d.diagnostics)
                .any(|d| d.code == code);
            if case.ends_with("_ok") {
                assert!(!found, "{case} must not report {code:?}:\n{rendered}");
                assert!(
                    !report.has_errors(),
                    "{case} must have no errors:\n{rendered}"
                );
            } else {
                assert!(found, "{case} must report {code:?}:\n{rendered}");
            }
        }
        insta::with_settings!({ snapshot_suffix => case.clone(), prepend_module_to_snapshot => false }, {
            insta::assert_snapshot!(area, rendered);
        });
    }
}

#[test]
fn names_and_structure() {
    run_area("names");
}

#[test]
fn bundles_manifests_links() {
    run_area("bundles");
}
