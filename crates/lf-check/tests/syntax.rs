//! LF0xxx fixtures: every `tests/fixtures/syntax/*.lf` is checked as `lfc check FILE` does
//! (`check_paths`). A file named `lf0003_…` must report LF0003, its `…_ok` twin must not; the
//! diagnostics are snapshotted. These twins are also `lfc explain`'s examples.

use lf_check::Options;
use lf_syntax::Code;
use std::path::Path;

mod common;
use common::render;

const FIXTURES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/syntax");

#[test]
fn fixtures() {
    insta::glob!("fixtures/syntax/*.lf", |path| {
        let report = lf_check::check_paths(&[path.to_path_buf()], Options::default())
            .expect("fixture loads");
        let name = path.file_stem().and_then(|s| s.to_str()).unwrap_or("");
        let code = Code::parse(name.get(..6).unwrap_or("")).expect("named after a code");
        // The report lists only documents with diagnostics: a clean twin has none.
        let document = report
            .documents
            .iter()
            .find(|d| d.path.ends_with(path.file_name().unwrap_or_default()));
        let (rendered, gives) = match document {
            Some(d) => (
                render(&d.text, &d.diagnostics),
                d.diagnostics.iter().any(|d| d.code == code),
            ),
            None => (String::new(), false),
        };
        assert_eq!(gives, !name.ends_with("_ok"), "{name}: {rendered}");
        insta::assert_snapshot!(rendered);
    });
}

#[test]
fn every_syntax_code_has_a_failing_and_a_passing_fixture() {
    common::assert_fixture_pairs(Path::new(FIXTURES), "LF0");
}
