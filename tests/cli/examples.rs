//! The bundled examples are what new users see first: they check clean and are formatted.

mod support;
use support::{lfc, EXAMPLES};

/// `lfc ARGS`, finished.
fn output(args: &[&str]) -> std::process::Output {
    lfc().args(args).output().expect("lfc runs")
}

#[test]
fn examples_check_without_any_diagnostic() {
    let output = output(&["check", EXAMPLES, "--color", "never"]);
    let stdout = String::from_utf8_lossy(&output.stdout);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stdout}{stderr}");
    // Only the summary line: no error, warning or hint.
    assert_eq!(
        format!("{stdout}{stderr}").trim(),
        "checked 4 files in 2 bundles: 0 errors, 0 warnings"
    );
}

#[test]
fn examples_are_in_the_canonical_style() {
    let output = output(&["fmt", "--check", EXAMPLES]);
    assert!(
        output.status.success(),
        "lfc fmt would change:\n{}{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
}
