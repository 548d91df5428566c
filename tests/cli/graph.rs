//! `lfc graph … --coverage coverage.json`: the examples' coverage (written by
//! `lfc test examples --coverage json`) drawn over pick_and_place's diagram in every format,
//! and a coverage file that does not fit the diagram refused with both files named.

mod support;

use std::path::{Path, PathBuf};
use support::run;

const APP: &str = "examples/pick_and_place/sources/pick_and_place.lf";

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The test left out of the coverage run, so that `watch_grip`'s `dropped` is never taken.
const LEFT_OUT: &str = "a part dropped on the way ends in Error";

/// A scratch folder holding the examples' `coverage.json` (without [`LEFT_OUT`]).
fn examples_coverage(name: &str) -> PathBuf {
    let out = support::scratch("graph", name);
    let json = out.join("coverage.json");
    let transcript = run(
        &root(),
        &[
            "test",
            "examples",
            "--coverage=json",
            "--coverage-out",
            &json.display().to_string(),
            "--skip",
            LEFT_OUT,
        ],
    );
    assert!(transcript.starts_with("exit: 0"), "{transcript}");
    out
}

fn graph(format: &str, coverage: &Path) -> String {
    let coverage = coverage.display().to_string();
    run(
        &root(),
        &["graph", APP, "--format", format, "--coverage", &coverage],
    )
}

#[test]
fn the_examples_coverage_is_drawn_in_every_format() {
    let out = examples_coverage("formats");
    let json = out.join("coverage.json");
    let mermaid = graph("mermaid", &json);
    // Counts from the coverage run: 6 runs of the app, `watch_grip`'s `dropped` never.
    for line in [
        "state \"pick_and_place (6×)\" as pick_and_place {",
        "pick_and_place__watch_grip --> pick_and_place__port__Error : dropped (never)",
        "classDef never ",
    ] {
        assert!(mermaid.contains(line), "{line}\n{mermaid}");
    }
    insta::assert_snapshot!("coverage_mermaid", mermaid);
    insta::assert_snapshot!("coverage_dot", graph("dot", &json));
    // The page carries the same Mermaid text (escaped) and the overlay's legend.
    let html = graph("html", &json);
    assert!(html.starts_with("exit: 0"), "{html}");
    let source = html
        .split("<pre id=\"source\">")
        .nth(1)
        .and_then(|rest| rest.split("</pre>").next())
        .expect("the page's Mermaid source");
    let body = mermaid.split("--- stdout\n").nth(1).expect("stdout");
    let body = body.split("--- stderr").next().expect("stdout");
    assert_eq!(
        source
            .replace("&gt;", ">")
            .replace("&lt;", "<")
            .replace("&amp;", "&"),
        body
    );
    assert!(html.contains("<span class=\"key never\">never reached</span>"));
    // Without --coverage, no marks.
    let plain = run(&root(), &["graph", APP]);
    assert!(!plain.contains('×') && !plain.contains("never"), "{plain}");
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn a_coverage_file_that_does_not_fit_is_refused_with_both_files() {
    let out = examples_coverage("errors");
    let json = out.join("coverage.json");
    let shown = |text: String| text.replace(&out.display().to_string(), "<out>");
    // Not JSON at all.
    let broken = out.join("broken.json");
    std::fs::write(&broken, "{\n  \"version\": 1,\n  oops\n}\n").expect("write");
    insta::assert_snapshot!("coverage_not_json", shown(graph("dot", &broken)));
    // Missing file.
    insta::assert_snapshot!(
        "coverage_missing",
        shown(graph("dot", &out.join("nope.json")))
    );
    // A file the coverage run did not reach.
    let other = root().join("tests/cli/fixtures/test_ws/demo/sources/demo.lf");
    let transcript = run(
        &root(),
        &[
            "graph",
            &other.display().to_string(),
            "--coverage",
            &json.display().to_string(),
        ],
    );
    assert!(transcript.starts_with("exit: 2"), "{transcript}");
    assert!(
        transcript.contains("has no coverage of") && transcript.contains("pick_and_place.lf"),
        "{transcript}"
    );
    // The app changed since the run: a state the coverage names is gone.
    let app = std::fs::read_to_string(root().join(APP)).expect("read the app");
    let changed = out.join("pick_and_place.lf");
    std::fs::write(&changed, app.replace("watch_grip", "watch_gripper")).expect("write");
    let mut document: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).expect("read")).expect("JSON");
    for file in document["files"].as_array_mut().expect("files") {
        if file["file"] == APP {
            file["file"] = "pick_and_place.lf".into();
        }
    }
    std::fs::write(&json, document.to_string()).expect("write");
    let stale = run(
        &out,
        &["graph", "pick_and_place.lf", "--coverage", "coverage.json"],
    );
    insta::assert_snapshot!("coverage_stale", stale);
    let _ = std::fs::remove_dir_all(&out);
}
