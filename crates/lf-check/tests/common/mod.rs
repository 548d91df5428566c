//! Helpers shared by the rule test files (types, desk, lua) and the workspace suites.

use std::path::{Path, PathBuf};

#[allow(unused_imports)] // not every test file renders diagnostics
pub use lf_test_support::render_diagnostics as render;

/// The codes of a file's diagnostics, in order (analysed now if it is not cached).
#[allow(dead_code)] // not every test file analyses a workspace
pub fn codes(analysis: &mut lf_check::Analysis, id: lf_check::FileId) -> Vec<lf_syntax::Code> {
    analysis
        .file(id)
        .diagnostics
        .iter()
        .map(|d| d.code)
        .collect()
}

/// The 11 official `.lf` sources of the corpus (files in a `sources/` folder), sorted.
#[allow(dead_code)] // not every test file walks the corpus
pub fn corpus_sources() -> Vec<PathBuf> {
    lf_test_support::corpus_lf_files("the_reference_platform")
        .into_iter()
        .filter(|path| path.parent().is_some_and(|p| p.ends_with("sources")))
        .collect()
}

/// Asserts that every code starting with `family` (`"LF2"`) has a failing fixture (file stem
/// or folder `lf2001_…`) and a passing one (`lf2001_…_ok`) in `fixtures` (searched
/// recursively).
#[allow(dead_code)] // not every test file has a fixture folder
pub fn assert_fixture_pairs(fixtures: &Path, family: &str) {
    let mut names = Vec::new();
    let mut stack = vec![fixtures.to_path_buf()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir)
            .unwrap_or_else(|e| panic!("cannot read {}: {e}", dir.display()))
            .flatten()
        {
            let path = entry.path();
            if path.is_dir() {
                // A case may be a folder (a workspace: `bundles/lf3112_…`).
                if let Some(name) = path.file_name().and_then(|s| s.to_str()) {
                    names.push(name.to_string());
                }
                stack.push(path);
            } else if let Some(stem) = path.file_stem().and_then(|s| s.to_str()) {
                names.push(stem.to_string());
            }
        }
    }
    assert!(!names.is_empty(), "no fixtures in {}", fixtures.display());
    for code in lf_syntax::Code::ALL
        .iter()
        .filter(|c| c.as_str().starts_with(family))
    {
        let prefix = code.as_str().to_lowercase();
        let fixture = |ok: bool| {
            names
                .iter()
                .any(|n| n.starts_with(&prefix) && n.ends_with("_ok") == ok)
        };
        assert!(fixture(false), "no failing fixture for {code}");
        assert!(fixture(true), "no passing fixture for {code}");
    }
}

/// The text of `path`; panics naming the file, so a test never checks an empty text instead.
#[allow(dead_code)] // not every test file reads files by path
pub fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()))
}
