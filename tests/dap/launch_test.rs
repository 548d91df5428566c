//! `lfc dap` launched on a test case (`"test"`, `"testName"`): the session runs the test's
//! machine with its parameter, world and `max_time` as `lfc test` does, pinned worlds written by
//! `lfc explore --write-tests` included, and ends where `lfc test` says the run ends.

mod support;

use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::process::Command;
use support::Client;

const EXAMPLES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../examples");

fn lfc(dir: &Path, args: &[&str]) -> (i32, String) {
    let output = Command::new(env!("CARGO_BIN_EXE_lfc-under-test"))
        .args(args)
        .current_dir(dir)
        .env_remove("LFC_LIB_PATH")
        .env("NO_COLOR", "1")
        .output()
        .expect("lfc runs");
    (
        output.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&output.stdout).into_owned(),
    )
}

/// `lfc test BUNDLE --format json --filter NAME` in `dir`: the one test's `end` object.
fn lfc_test_end(dir: &Path, bundle: &str, filter: &str) -> Value {
    let (_, stdout) = lfc(
        dir,
        &["test", bundle, "--format", "json", "--filter", filter],
    );
    let tests: Vec<Value> = stdout
        .lines()
        .map(|l| serde_json::from_str(l).expect("a JSON line"))
        .filter(|v: &Value| v.get("end").is_some())
        .collect();
    assert_eq!(tests.len(), 1, "{stdout}");
    tests[0]["end"].clone()
}

/// The exit code `lfc dap` gives an end of `lfc test`'s JSON (lf-dap README: 0 through a
/// root port, 1 on an error, 3 on `maxTime`).
fn exit_code_of(end: &Value) -> i64 {
    match end["outcome"].as_str() {
        Some("port") => 0,
        Some("error") => 1,
        Some("timeout") => 3,
        other => panic!("an outcome: {other:?} in {end}"),
    }
}

/// Launches, runs without breakpoints to the end: the exit code and the Debug Console text.
fn run_to_end(arguments: Value) -> (i64, String) {
    let mut client = Client::start();
    client.launch(arguments);
    client.request("configurationDone", json!({}));
    let code = client.event("exited")["body"]["exitCode"]
        .as_i64()
        .expect("an exit code");
    let output = client.output();
    client.disconnect();
    (code, output)
}

fn scratch_copy(from: &Path, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lfc-dap-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    lf_test_support::copy_dir(from, &dir);
    dir
}

#[test]
fn a_counterexample_written_by_explore_debugs_to_the_end_lfc_test_reports() {
    let cell = Path::new(env!("CARGO_MANIFEST_DIR")).join("cli/fixtures/explore/cell");
    let bundle = scratch_copy(&cell, "cell");
    let (code, _) = lfc(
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
            "--write-tests",
            "tests/explore",
        ],
    );
    assert_eq!(code, 1, "explore finds the hang");
    let written = "tests/explore/explore-grip-1-hang.toml";
    assert!(bundle.join(written).exists());
    let end = lfc_test_end(&bundle, ".", "explore");
    assert_eq!(end["outcome"], "timeout", "{end}");

    // The world alone lets the grasp succeed: the run ends through a port.
    let (code, _) = run_to_end(json!({
        "program": ".", "machine": "grip", "world": "world.toml", "cwd": bundle,
    }));
    assert_eq!(code, 0);
    // The test pins the grasp's reply to the error explore chose, and its `max_time` of 5 s:
    // the session hangs there as `lfc test` reports, relative to `cwd`.
    let (code, output) = run_to_end(json!({ "test": written, "cwd": bundle }));
    assert_eq!(code, exit_code_of(&end), "{output}");
    assert!(output.contains("explore: gripper.grasp failed"), "{output}");
    // At the test's `max_time` (5 s; the default `maxTime` is 600 s), where `lfc test` ends it.
    let t = end["t"].as_f64().expect("the end's time");
    assert!(
        output.contains(&format!("timed out at {t:.3} s:")),
        "{t} in {output}"
    );
    assert_eq!(t, 5.0);
    let _ = std::fs::remove_dir_all(&bundle);
}

#[test]
fn a_file_of_several_tests_needs_a_test_name() {
    let library = Path::new(EXAMPLES).join("motion_lib");
    let file = "tests/motion_lib.toml";
    let mut client = Client::start();
    client.request("initialize", json!({ "adapterID": "lf" }));
    let message = client.failing("launch", json!({ "test": file, "cwd": library }));
    assert!(message.contains("testName"), "{message}");
    assert!(message.contains("motion_lib.toml"), "{message}");
    assert!(
        message.contains("`grip reports the measured width`")
            && message.contains("`move_to gives up after its timeout`"),
        "{message}"
    );
    let message = client.failing(
        "launch",
        json!({ "test": file, "testName": "grip flies", "cwd": library }),
    );
    assert!(message.contains("no test named `grip flies`"), "{message}");
    assert!(
        message.contains("`wait_time expires after its seconds`"),
        "{message}"
    );
    let message = client.failing(
        "launch",
        json!({ "test": "tests/nowhere.toml", "cwd": library }),
    );
    assert!(message.contains("nowhere.toml"), "{message}");
    client.disconnect();

    // Each named test ends as `lfc test` reports, with its parameter and inline world.
    for (name, port) in [
        ("grip reports the measured width", "success"),
        ("grip fails when nothing is grasped", "error"),
        ("move_to gives up after its timeout", "error"),
    ] {
        let end = lfc_test_end(&library, ".", name);
        let (code, output) = run_to_end(json!({ "test": file, "testName": name, "cwd": library }));
        assert_eq!(code, exit_code_of(&end), "{name}: {output}");
        assert_eq!(end["port"], port, "{end}");
        let result = serde_json::to_string(&end["result"]).unwrap();
        assert!(
            output.contains(&format!("ended through `{port}`; result: {result}")),
            "{name}: {result} in {output}"
        );
    }
}

#[test]
fn a_test_of_an_app_links_its_library_and_uses_the_shared_world() {
    // pick_and_place's tests share `world = "world.toml"` and link motion_lib's machines.
    let examples = Path::new(EXAMPLES);
    for (name, port) in [
        ("picks the part and places it", "Success"),
        ("an empty grip ends in Error before placing", "Error"),
    ] {
        let end = lfc_test_end(examples, "pick_and_place", name);
        assert_eq!(end["port"], port, "{end}");
        let (code, output) = run_to_end(json!({
            "test": "pick_and_place/tests/pick_and_place.toml", "testName": name, "cwd": examples,
        }));
        assert_eq!(code, exit_code_of(&end), "{name}: {output}");
        assert!(
            output.contains(&format!("ended through `{port}`")),
            "{name}: {output}"
        );
        assert!(
            output.contains("pick_and_place.pick"),
            "the linked grip ran: {output}"
        );
    }
}
