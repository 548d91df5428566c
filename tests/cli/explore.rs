//! `lfc explore` end to end: the fixture bundle `tests/cli/fixtures/explore/cell` (an app that
//! forgets the gripper's errors, one that handles them) and the examples; every output kind and
//! exit code, and counterexamples that `lfc test` fails on.

mod support;

use lf_test_support::copy_dir;
use std::path::{Path, PathBuf};
use support::{run, scratch, EXAMPLES};

fn cell() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("cli/fixtures/explore/cell")
}

/// Wall-clock times vary between runs: replaced by `<wall>`.
fn steady(transcript: String) -> String {
    transcript
        .lines()
        .map(|line| {
            if let Some(at) = line.find(" s virtual, ") {
                let rest = &line[at + " s virtual, ".len()..];
                let end = rest.find(" s wall").map_or(rest.len(), |i| i);
                format!("{} s virtual, <wall>{}", &line[..at], &rest[end..])
            } else if let Some(at) = line.find("\"wall_s\":") {
                let rest = &line[at + "\"wall_s\":".len()..];
                let end = rest.find([',', '}']).unwrap_or(rest.len());
                format!("{}\"wall_s\":\"<wall>\"{}", &line[..at], &rest[end..])
            } else {
                line.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

fn explore(args: &[&str]) -> String {
    let mut full = vec!["explore"];
    full.extend_from_slice(args);
    steady(run(&cell(), &full))
}

#[test]
fn a_violation_in_human_and_json() {
    insta::assert_snapshot!(
        "hang_human",
        explore(&[
            ".",
            "--machine",
            "grip",
            "--world",
            "world.toml",
            "--max-time",
            "5"
        ])
    );
    insta::assert_snapshot!(
        "hang_json",
        explore(&[
            ".",
            "--machine",
            "grip",
            "--world",
            "world.toml",
            "--max-time",
            "5",
            "--format",
            "json"
        ])
    );
}

#[test]
fn clean_incomplete_and_refused_searches() {
    insta::assert_snapshot!(
        "clean",
        explore(&[
            ".",
            "--machine",
            "handled",
            "--world",
            "world.toml",
            "--max-time",
            "5"
        ])
    );
    insta::assert_snapshot!(
        "no_failures_allowed",
        explore(&[
            ".",
            "--machine",
            "grip",
            "--world",
            "no_failures.toml",
            "--max-time",
            "5"
        ])
    );
    insta::assert_snapshot!(
        "depth_bound",
        explore(&[
            ".",
            "--machine",
            "handled",
            "--world",
            "world.toml",
            "--max-time",
            "5",
            "--depth",
            "0"
        ])
    );
    insta::assert_snapshot!(
        "bad_explore_section",
        explore(&[".", "--machine", "grip", "--world", "bad_explore.toml"])
    );
    insta::assert_snapshot!(
        "missing_world",
        explore(&[".", "--machine", "grip", "--world", "nowhere.toml"])
    );
    insta::assert_snapshot!(
        "from_a_test",
        explore(&[".", "--test", "tests/grip.toml", "--max-time", "5"])
    );
}

#[test]
fn written_counterexamples_fail_under_lfc_test() {
    let dir = scratch("explore", "write-tests");
    let bundle = dir.join("cell");
    copy_dir(&cell(), &bundle);
    let written = run(
        &bundle,
        &[
            "explore",
            ".",
            "--machine",
            "grip",
            "--world",
            "world.toml",
            "--max-time",
            "5",
            "--format",
            "json",
            "--write-tests",
            "tests/explore",
        ],
    );
    assert!(written.starts_with("exit: 1"), "{written}");
    // Each JSON violation names the file written for it (what the editors open in the debugger).
    assert!(
        written.contains(r#""test_file":"tests/explore/explore-grip-1-hang.toml""#),
        "{written}"
    );
    let file = bundle.join("tests/explore/explore-grip-1-hang.toml");
    let text = std::fs::read_to_string(&file).expect("the test was written");
    insta::assert_snapshot!("written_test", text);
    let tested = run(&bundle, &["test", ".", "--filter", "explore"]);
    assert!(tested.starts_with("exit: 1"), "{tested}");
    assert!(tested.contains("hang check"), "{tested}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_examples() {
    let examples = Path::new(EXAMPLES);
    insta::assert_snapshot!(
        "pick_and_place",
        steady(run(
            examples,
            &[
                "explore",
                "pick_and_place",
                "--world",
                "pick_and_place/tests/world.toml",
                "--jobs",
                "2"
            ]
        ))
    );
    insta::assert_snapshot!(
        "motion_lib_grip",
        steady(run(
            examples,
            &[
                "explore",
                "motion_lib",
                "--test",
                "motion_lib/tests/motion_lib.toml:grip reports the measured width"
            ]
        ))
    );
}

#[test]
fn a_broken_property_in_human_and_json() {
    let args = [
        ".",
        "--machine",
        "handled",
        "--world",
        "promise.toml",
        "--max-time",
        "5",
    ];
    insta::assert_snapshot!("property_human", explore(&args));
    let mut json = args.to_vec();
    json.extend(["--format", "json"]);
    insta::assert_snapshot!("property_json", explore(&json));
}
