//! `lfc test` end to end: the fixture workspace `tests/cli/fixtures/test_ws` (a passing, a failing
//! and a timing-out test; a broken test file) and the examples, in every format.

mod support;

use support::run;
use std::path::{Path, PathBuf};

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("cli/fixtures/test_ws")
}

#[test]
fn human_output_shows_failures_with_expected_and_actual() {
    insta::assert_snapshot!("human_demo", run(&workspace(), &["test", "demo"]));
    insta::assert_snapshot!(
        "human_filter",
        run(&workspace(), &["test", "demo", "--filter", "three"])
    );
    insta::assert_snapshot!(
        "broken_test_file",
        run(&workspace(), &["test", "broken_tests"])
    );
}

#[test]
fn json_and_junit_output() {
    insta::assert_snapshot!(
        "json_demo",
        run(&workspace(), &["test", "demo", "--format", "json"])
    );
    insta::assert_snapshot!(
        "junit_demo",
        run(&workspace(), &["test", "demo", "--format", "junit"])
    );
}

#[test]
fn the_examples_pass() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    insta::assert_snapshot!("examples", run(&root, &["test", "examples"]));
}
