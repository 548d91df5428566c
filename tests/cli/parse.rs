//! `lfc parse` end to end: the real binary, exit code + stdout + stderr in one snapshot.

mod support;

use support::run;
use std::path::PathBuf;
use std::process::Command;

fn workdir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lfc-parse-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("ok.lf"),
        "ok {\n  port done result ~= nil\n  resultType bool\n} where { x: [1, 2]; }\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("broken.lf"),
        "broken {\n  port done\n  parameterType { float x }\n  --> port p true\n}\n",
    )
    .unwrap();
    std::fs::write(dir.join("warn.lf"), "warn {\n  entry \"print(1)\"\n}\n").unwrap();
    std::fs::write(dir.join("utf8.lf"), b"u {\n  port p \xFF\n}\n").unwrap();
    std::fs::write(dir.join("tiny.lf"), "t{}").unwrap();
    dir
}

#[test]
fn human_output() {
    let dir = workdir("human");
    insta::assert_snapshot!("clean", run(&dir, &["parse", "ok.lf"]));
    insta::assert_snapshot!("errors", run(&dir, &["parse", "broken.lf", "ok.lf"]));
    insta::assert_snapshot!("warning_only", run(&dir, &["parse", "warn.lf"]));
    insta::assert_snapshot!("invalid_utf8", run(&dir, &["parse", "utf8.lf"]));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn json_output() {
    let dir = workdir("json");
    let out = run(&dir, &["parse", "--format", "json", "broken.lf"]);
    insta::assert_snapshot!("json_errors", out);
    // The JSON is one object per file with the AST and the diagnostics.
    let output = Command::new(env!("CARGO_BIN_EXE_lfc-under-test"))
        .args(["parse", "--format", "json", "ok.lf"])
        .current_dir(&dir)
        .output()
        .unwrap();
    let value: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    assert_eq!(value["ast"]["root"]["name"]["text"], "ok");
    assert_eq!(value["diagnostics"].as_array().map(Vec::len), Some(0));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn tokens_output() {
    let dir = workdir("tokens");
    insta::assert_snapshot!(
        "tokens",
        run(&dir, &["parse", "--format", "tokens", "tiny.lf"])
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn usage_and_io_errors_exit_2() {
    let dir = workdir("io");
    insta::assert_snapshot!("missing_file", run(&dir, &["parse", "nope.lf"]));
    let out = run(&dir, &["parse"]);
    assert!(out.starts_with("exit: 2"), "{out}");
    let out = run(&dir, &["parse", "--format", "tokens", "ok.lf", "tiny.lf"]);
    assert!(out.starts_with("exit: 2"), "{out}");
    let _ = std::fs::remove_dir_all(&dir);
}
