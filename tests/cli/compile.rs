//! `lfc compile` run as a real binary: exit code, stdout and stderr.

mod support;
use support::lfc;

use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    support::scratch("compile-cli", name)
}

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../crates/lf-model/tests/fixtures"
    ))
    .join(name)
}

/// [`support::transcript`], with `dir` shown as `[DIR]`.
fn transcript(output: std::process::Output, dir: &Path) -> String {
    support::transcript(&output).replace(&dir.display().to_string(), "[DIR]")
}

#[test]
fn worked_example_to_stdout_is_the_spec_json() {
    let output = lfc()
        .arg("compile")
        .arg(fixture("wait_closed.lf"))
        .output()
        .unwrap();
    assert_eq!(
        output.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let expected = std::fs::read(fixture("wait_closed.json")).unwrap();
    assert_eq!(output.stdout, expected);
}

#[test]
fn output_file_is_written_atomically() {
    let dir = scratch("output");
    let out = dir.join("wait_closed.json");
    let output = lfc()
        .arg("compile")
        .arg(fixture("wait_closed.lf"))
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(0));
    assert!(output.stdout.is_empty());
    assert_eq!(
        std::fs::read(&out).unwrap(),
        std::fs::read(fixture("wait_closed.json")).unwrap()
    );
    let names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 1, "no temporary file left behind: {names:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn files_with_errors_are_refused() {
    let dir = scratch("errors");
    let source = dir.join("broken.lf");
    std::fs::write(&source, "broken {\n  port done\n}\n").unwrap();
    let out = dir.join("broken.json");
    let output = lfc()
        .arg("compile")
        .arg(&source)
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert!(!out.exists(), "nothing is written for a file with errors");
    insta::assert_snapshot!(transcript(output, &dir));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn warnings_block_only_with_deny_warnings() {
    let dir = scratch("warnings");
    let source = dir.join("legacy.lf");
    std::fs::write(
        &source,
        "legacy {\n  port done true\n  entry \"print(1)\"\n}\n",
    )
    .unwrap();
    let output = lfc().arg("compile").arg(&source).output().unwrap();
    assert_eq!(output.status.code(), Some(0));
    let json = String::from_utf8(output.stdout).unwrap();
    assert!(json.contains(r#""entry":"print(1)""#), "{json}");
    assert!(String::from_utf8_lossy(&output.stderr).contains("LF0020"));
    let output = lfc()
        .arg("compile")
        .arg("--deny-warnings")
        .arg(&source)
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(1));
    assert!(output.stdout.is_empty());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn every_corpus_source_compiles() {
    if lf_test_support::missing_corpus() {
        return;
    }
    let mut count = 0;
    for path in lf_test_support::corpus_lf_files("the_reference_platform") {
        let output = lfc().arg("compile").arg(&path).output().unwrap();
        assert_eq!(
            output.status.code(),
            Some(0),
            "{path:?}: {}",
            String::from_utf8_lossy(&output.stderr)
        );
        let json: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
        assert!(json.get("state").is_some());
        count += 1;
    }
    assert_eq!(count, 11);
}

#[test]
fn a_missing_file_is_a_usage_error() {
    let output = lfc()
        .arg("compile")
        .arg("does/not/exist.lf")
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&output.stderr).contains("cannot read"));
}
