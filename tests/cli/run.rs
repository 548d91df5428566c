//! `lfc run` end to end: the real binary on the machines in `tests/cli/fixtures/run` and Franka's
//! compiled measure_beer; exit code + stdout + stderr in one snapshot per case.

mod support;

use std::path::{Path, PathBuf};
use support::run;

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("cli/fixtures/run")
}

fn lfc_run(args: &[&str]) -> String {
    let mut full = vec!["run"];
    full.extend_from_slice(args);
    run(&fixtures(), &full)
}

#[test]
fn human_trace_and_end() {
    insta::assert_snapshot!("success", lfc_run(&["greet.lf", "--world", "greet.toml"]));
    insta::assert_snapshot!(
        "param_and_error_port",
        lfc_run(&[
            "greet.lf",
            "--world",
            "refuse.toml",
            "--param",
            r#"{"name": "Ada"}"#
        ])
    );
    insta::assert_snapshot!(
        "quiet",
        lfc_run(&["greet.lf", "--world", "greet.toml", "--quiet"])
    );
    insta::assert_snapshot!(
        "stub",
        lfc_run(&["uses_library.lf", "--world", "wait_stub.toml"])
    );
}

#[test]
fn json_trace_and_end() {
    insta::assert_snapshot!(
        "json_success",
        lfc_run(&["greet.lf", "--world", "greet.toml", "--format", "json"])
    );
    insta::assert_snapshot!("json_error", lfc_run(&["lua_error.lf", "--format", "json"]));
    insta::assert_snapshot!(
        "json_timeout",
        lfc_run(&["wait_forever.lf", "--format", "json", "--max-time", "0.003"])
    );
}

#[test]
fn exit_codes_and_run_time_errors() {
    insta::assert_snapshot!(
        "timeout",
        lfc_run(&["wait_forever.lf", "--max-time", "2", "--quiet"])
    );
    insta::assert_snapshot!("lua_error", lfc_run(&["lua_error.lf"]));
    insta::assert_snapshot!("incomplete_parameter", lfc_run(&["needs_param.lf"]));
    insta::assert_snapshot!("type_mismatch", lfc_run(&["wrong_type.lf"]));
    insta::assert_snapshot!("endless_loop", lfc_run(&["endless.lf", "--quiet"]));

    insta::assert_snapshot!("read_only_parameter", lfc_run(&["read_only.lf", "--quiet"]));
    insta::assert_snapshot!("undefined_operation", lfc_run(&["greet.lf", "--quiet"]));
    insta::assert_snapshot!("missing_machine", lfc_run(&["uses_library.lf", "--quiet"]));
}

/// The pattern of issue 26 (exponential backtracking inside `string.find`), in a state's
/// `entry` and in a world's event handler, ends like an endless loop instead of hanging.
#[test]
fn a_hostile_pattern_is_an_instruction_limit_error() {
    let out = lfc_run(&["hostile_pattern.lf", "--quiet"]);
    assert!(out.starts_with("exit: 1"), "{out}");
    assert!(
        out.contains("hostile_pattern.lf:5:5: error[run/instruction-limit]"),
        "{out}"
    );
    let out = lfc_run(&["reads_arm.lf", "--world", "hostile_world.toml", "--quiet"]);
    assert!(out.starts_with("exit: 1"), "{out}");
    assert!(out.contains("instruction limit"), "{out}");
    assert!(out.contains("world handler"), "{out}");
}

/// A run that would step for days of virtual time ends at `--max-wall-time` (how far it got
/// varies, so this is no snapshot). Its action reads the clock, so idle-step skipping cannot
/// jump over the days.
#[test]
fn the_wall_clock_bounds_a_run() {
    let started = std::time::Instant::now();
    let out = lfc_run(&[
        "busy_forever.lf",
        "--quiet",
        "--max-time",
        "1000000",
        "--max-wall-time",
        "0.3",
    ]);
    assert!(started.elapsed().as_secs_f64() < 10.0, "{out}");
    assert!(out.starts_with("exit: 1"), "{out}");
    assert!(out.contains("error[run/wall-clock-limit]"), "{out}");
    assert!(out.contains("wall-clock limit of 0.3 s"), "{out}");
    assert!(out.contains("state: busy_forever"), "{out}");
    let usage = lfc_run(&["wait_forever.lf", "--max-wall-time", "-1"]);
    assert!(usage.starts_with("exit: 2"), "{usage}");
}

#[test]
fn refusals_and_usage_errors() {
    insta::assert_snapshot!("check_errors_refuse", lfc_run(&["broken.lf"]));
    insta::assert_snapshot!(
        "bad_world",
        lfc_run(&["greet.lf", "--world", "bad_world.toml"])
    );
    insta::assert_snapshot!("bad_param", lfc_run(&["greet.lf", "--param", "{name: 1}"]));
    insta::assert_snapshot!("missing_file", lfc_run(&["nothing.lf"]));
}

#[test]
fn compiled_machines_from_the_corpus() {
    if lf_test_support::missing_corpus() {
        return;
    }
    let corpus = lf_test_support::corpus("measure_beer/5.3.0/extracted");
    let world = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../crates/lf-run/tests/worlds/weight_success.toml");
    let json = corpus.join("statemachines/measure_beer.json");
    let args = [
        "run",
        json.to_str().unwrap_or_default(),
        "--lib-path",
        corpus.to_str().unwrap_or_default(),
        "--world",
        world.to_str().unwrap_or_default(),
        "--param",
        r#"{"weight": 0.5}"#,
        "--quiet",
    ];
    insta::assert_snapshot!("measure_beer_success", run(&fixtures(), &args));
}
