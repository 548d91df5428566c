//! `lfc test` end to end: the fixture workspace `tests/cli/fixtures/test_ws` (a passing, a failing
//! and a timing-out test; a broken test file) and the examples, in every format.

mod support;

use std::path::{Path, PathBuf};
use support::run;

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

/// `lfc test examples --coverage FORMAT --coverage-out DIR/NAME --jobs N …` in the repository
/// root: the transcript (the output folder shown as `<out>`) and the file written.
fn coverage_run(format: &str, name: &str, extra: &[&str]) -> (String, String) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let out = support::scratch("test", &format!("coverage-{name}"));
    let file = out.join(name);
    let file_arg = file.display().to_string();
    let mut args = vec![
        "test",
        "examples",
        "--coverage",
        format,
        "--coverage-out",
        &file_arg,
    ];
    args.extend_from_slice(extra);
    let transcript = run(&root, &args).replace(&out.display().to_string(), "<out>");
    let text = std::fs::read_to_string(&file).unwrap_or_else(|e| panic!("{e}\n{transcript}"));
    let _ = std::fs::remove_dir_all(&out);
    (transcript, text)
}

#[test]
fn coverage_of_the_examples_in_lcov_and_json() {
    let (transcript, lcov) = coverage_run("lcov", "lcov.info", &["--jobs", "1"]);
    insta::assert_snapshot!("coverage_examples", transcript);
    insta::assert_snapshot!("coverage_examples_lcov", lcov);
    // The same bytes with tests run in parallel.
    let (_, parallel) = coverage_run("lcov", "lcov.info", &["--jobs", "4"]);
    assert_eq!(lcov, parallel);
    let (_, json) = coverage_run("json", "coverage.json", &[]);
    insta::assert_snapshot!("coverage_examples_json", json);
    let (_, cobertura) = coverage_run("cobertura", "coverage.xml", &[]);
    insta::assert_snapshot!("coverage_examples_cobertura", cobertura);
}

/// A change that breaks a coverage document.
type Change<'a> = dyn Fn(&mut serde_json::Value) + 'a;

/// `docs/book/src/reference/coverage.schema.json`, compiled (JSON Schema 2020-12).
fn coverage_schema() -> jsonschema::Validator {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../docs/book/src/reference/coverage.schema.json");
    let text = std::fs::read_to_string(&path).expect("the coverage schema");
    let schema: serde_json::Value = serde_json::from_str(&text).expect("the schema is JSON");
    jsonschema::draft202012::new(&schema).expect("the schema compiles")
}

#[test]
fn coverage_json_of_the_examples_matches_its_schema() {
    let validator = coverage_schema();
    let (_, json) = coverage_run("json", "coverage.json", &[]);
    let document: serde_json::Value = serde_json::from_str(&json).expect("coverage.json parses");
    let errors: Vec<String> = validator
        .iter_errors(&document)
        .map(|e| format!("{e} at {}", e.instance_path()))
        .collect();
    assert!(errors.is_empty(), "{errors:#?}");
    // The schema really constrains the items: each of these breaks it.
    let item = |kind: &str| {
        let items = document["files"][0]["items"].as_array().expect("items");
        items
            .iter()
            .position(|i| i["kind"] == kind)
            .unwrap_or_else(|| panic!("a {kind} item"))
    };
    let broken: [(&str, &Change); 5] = [
        ("a state without preempted", &|d| {
            let at = item("state");
            d["files"][0]["items"][at]
                .as_object_mut()
                .expect("an item")
                .remove("preempted");
        }),
        ("a condition without its outcome", &|d| {
            let at = item("condition");
            d["files"][0]["items"][at]
                .as_object_mut()
                .expect("an item")
                .remove("outcome");
        }),
        ("a line item of a port", &|d| {
            d["files"][0]["items"][item("line")]["part"] = "port#1".into()
        }),
        ("a negative count", &|d| {
            d["files"][0]["items"][0]["count"] = (-1).into()
        }),
        ("a source file's item without a line", &|d| {
            d["files"][0]["items"][0]
                .as_object_mut()
                .expect("an item")
                .remove("line");
        }),
    ];
    for (what, change) in broken {
        let mut document = document.clone();
        change(&mut document);
        assert!(!validator.is_valid(&document), "{what} passes the schema");
    }
}

#[test]
fn fail_under_exits_1_below_the_measure_and_0_at_or_above_it() {
    let (transcript, _) = coverage_run("json", "c.json", &["--fail-under", "100"]);
    assert!(transcript.starts_with("exit: 1"), "{transcript}");
    assert!(
        transcript.contains("is below --fail-under 100"),
        "{transcript}"
    );
    let (transcript, _) = coverage_run("json", "c.json", &["--fail-under", "10"]);
    assert!(transcript.starts_with("exit: 0"), "{transcript}");
}

/// (file, state, kind, part, outcome, lua_line) → count, from a coverage.json.
fn counts(json: &str) -> std::collections::BTreeMap<String, u64> {
    let document: serde_json::Value = serde_json::from_str(json).expect("coverage.json parses");
    let mut out = std::collections::BTreeMap::new();
    for file in document["files"].as_array().expect("files") {
        for item in file["items"].as_array().expect("items") {
            let mut identity = item.clone();
            let count = identity["count"].as_u64().expect("count");
            let object = identity.as_object_mut().expect("an item is an object");
            object.remove("count");
            object.remove("preempted");
            object.insert("file".into(), file["file"].clone());
            out.insert(identity.to_string(), count);
        }
    }
    out
}

#[test]
fn leaving_one_test_out_lowers_exactly_the_items_that_test_reached() {
    let left_out = "a part dropped on the way ends in Error";
    let (_, all) = coverage_run("json", "all.json", &[]);
    let (_, others) = coverage_run("json", "others.json", &["--skip", left_out]);
    let (_, alone) = coverage_run("json", "alone.json", &["--filter", left_out]);
    let (all, others, alone) = (counts(&all), counts(&others), counts(&alone));
    assert_eq!(
        all.keys().collect::<Vec<_>>(),
        others.keys().collect::<Vec<_>>()
    );
    let mut only_there = Vec::new();
    for (item, count) in &all {
        let without = others[item];
        let with = alone.get(item).copied().unwrap_or(0);
        assert_eq!(*count, without + with, "{item}");
        if *count > 0 && without == 0 {
            only_there.push(item.as_str());
        }
    }
    // What that test alone reached: the dropped part's port and the action reporting it.
    assert!(
        only_there
            .iter()
            .any(|i| i.contains(r#""kind":"port""#) && i.contains(r#""port":"dropped""#)),
        "{only_there:#?}"
    );
    assert!(
        only_there.iter().all(|i| i.contains("pick_and_place.lf")),
        "{only_there:#?}"
    );
}

/// Whether `tool` can be started (`--help`: pycobertura has no `--version`); when not, the test may only pass outside CI.
fn tool_present(tool: &str) -> bool {
    let found = std::process::Command::new(tool)
        .arg("--help")
        .output()
        .is_ok_and(|o| o.status.success());
    if !found {
        assert!(
            std::env::var_os("CI").is_none(),
            "`{tool}` is missing and CI is set (.ci/run installs it)"
        );
        println!("skipped: `{tool}` is not installed (.ci/run installs it)");
    }
    found
}

#[test]
fn lcov_tools_read_the_lcov_file_without_warnings() {
    if !tool_present("lcov") || !tool_present("genhtml") {
        return;
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let out = support::scratch("test", "lcov-readers");
    let file = out.join("lcov.info");
    let transcript = run(
        &root,
        &[
            "test",
            "examples",
            "--coverage",
            "lcov",
            "--coverage-out",
            &file.display().to_string(),
        ],
    );
    assert!(transcript.starts_with("exit: 0"), "{transcript}");
    let summary = std::process::Command::new("lcov")
        .args(["--rc", "lcov_branch_coverage=1", "--summary"])
        .arg(&file)
        .output()
        .expect("lcov runs");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&summary.stdout),
        String::from_utf8_lossy(&summary.stderr)
    );
    assert!(summary.status.success(), "{text}");
    assert!(!text.to_lowercase().contains("warning"), "{text}");
    assert!(text.contains("lines......"), "{text}");
    assert!(text.contains("functions.."), "{text}");
    assert!(text.contains("branches..."), "{text}");
    let html = std::process::Command::new("genhtml")
        .args(["--branch-coverage", "--quiet", "--output-directory"])
        .arg(out.join("html"))
        .arg(&file)
        .current_dir(&root)
        .output()
        .expect("genhtml runs");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&html.stdout),
        String::from_utf8_lossy(&html.stderr)
    );
    assert!(html.status.success(), "{text}");
    assert!(!text.to_lowercase().contains("warning"), "{text}");
    assert!(out.join("html/index.html").is_file());
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn pycobertura_reads_the_cobertura_file() {
    if !tool_present("pycobertura") {
        return;
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let out = support::scratch("test", "cobertura-reader");
    let file = out.join("coverage.xml");
    let transcript = run(
        &root,
        &[
            "test",
            "examples",
            "--coverage",
            "cobertura",
            "--coverage-out",
            &file.display().to_string(),
        ],
    );
    assert!(transcript.starts_with("exit: 0"), "{transcript}");
    let show = std::process::Command::new("pycobertura")
        .args(["show", "--format", "csv"])
        .arg(&file)
        .current_dir(&root)
        .output()
        .expect("pycobertura runs");
    let text = String::from_utf8_lossy(&show.stdout);
    assert!(
        show.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&show.stderr)
    );
    assert!(
        text.contains("examples/pick_and_place/sources/pick_and_place.lf"),
        "{text}"
    );
    assert!(text.contains("TOTAL"), "{text}");
    let _ = std::fs::remove_dir_all(&out);
}
