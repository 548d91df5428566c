//! LF1xxx and LF5xxx fixtures. Every folder in `tests/fixtures/{names,bundles}/` is one case:
//! the folder is checked as a workspace (or, when it has `workspace/` and `library/`, the first
//! with the second on the library path). A case named `lfNNNN_…` must report LFNNNN, its
//! `…_ok` twin must not; the diagnostics (file, code, range, message) are snapshotted.

use lf_check::{Options, Report};
use lf_syntax::Code;
use std::path::{Path, PathBuf};

const FIXTURES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures");

fn render(report: &Report, base: &Path) -> String {
    let mut out = String::new();
    for document in &report.documents {
        let path = document.path.strip_prefix(base).unwrap_or(&document.path);
        let mut diagnostics = document.diagnostics.clone();
        let folder = format!("{}/", base.display());
        for d in &mut diagnostics {
            d.message = d.message.replace(&folder, "");
        }
        let path = path.display().to_string();
        lf_test_support::render_file(&mut out, Some(&path), &document.text, &diagnostics);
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

/// Checks one case folder: its expected code (`lfNNNN_…` must report it, `…_ok` must not) and
/// its snapshot `{area}@{case}.snap`.
fn run_case(area: &str, dir: &Path) {
    let case = dir
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or("")
        .to_string();
    let report = check_case(dir);
    let rendered = render(&report, dir);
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

/// Every case folder of `area`, each its own snapshot (glob! reports every failing case).
fn run_area(area: &str) {
    let root = PathBuf::from(FIXTURES).join(area);
    let cases = std::fs::read_dir(&root)
        .expect("fixture folder")
        .filter(|e| e.as_ref().is_ok_and(|e| e.path().is_dir()))
        .count();
    assert!(cases >= 20, "too few fixtures in {area}");
    insta::glob!(&root, "*", |dir| {
        // The walk yields the folder itself too (its empty relative path matches `*`).
        if dir.is_dir() && dir != root {
            run_case(area, dir);
        }
    });
}

#[test]
fn names_and_structure() {
    run_area("names");
}

#[test]
fn bundles_manifests_links() {
    run_area("bundles");
}
