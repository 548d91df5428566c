//! Running the real `lfc` binary for the CLI suites: one way to start it, one transcript form
//! to snapshot, scratch folders, and copies of fixture folders.

#![allow(dead_code)] // each suite uses part of it

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

/// The repository's `examples/` workspace.
pub const EXAMPLES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../examples");

/// `lfc` without colour and without the caller's `LFC_LIB_PATH`, so that runs are the same on
/// every machine.
pub fn lfc() -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_lfc-under-test"));
    command.env("NO_COLOR", "1").env_remove("LFC_LIB_PATH");
    command
}

/// The one transcript form: exit code, then stdout and stderr as text.
pub fn transcript(output: &Output) -> String {
    let code = match output.status.code() {
        Some(code) => code.to_string(),
        None => "killed".to_string(),
    };
    format!(
        "exit: {code}\n--- stdout\n{}--- stderr\n{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    )
}

/// Runs `lfc ARGS` in `dir` and returns its transcript.
pub fn run(dir: &Path, args: &[&str]) -> String {
    run_with(dir, args, None, &[])
}

/// [`run`] with text on stdin (else none) and extra environment variables.
pub fn run_with(dir: &Path, args: &[&str], stdin: Option<&str>, env: &[(&str, &str)]) -> String {
    let mut command = lfc();
    command
        .args(args)
        .current_dir(dir)
        .envs(env.iter().copied())
        .stdin(if stdin.is_some() {
            Stdio::piped()
        } else {
            Stdio::null()
        })
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    let mut child = command.spawn().expect("lfc runs");
    if let Some(text) = stdin {
        child
            .stdin
            .take()
            .expect("stdin")
            .write_all(text.as_bytes())
            .expect("write stdin");
    }
    transcript(&child.wait_with_output().expect("lfc finishes"))
}

/// Runs `command` and returns its output, failing the test with the transcript unless it
/// exited with 0.
pub fn run_ok(command: &mut Command) -> Output {
    let output = command.output().expect("the command runs");
    assert_eq!(output.status.code(), Some(0), "{}", transcript(&output));
    output
}

/// A fresh, empty temporary folder `lfc-{suite}-{pid}-{name}` (each test removes it at its end).
pub fn scratch(suite: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lfc-{suite}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create a scratch folder");
    dir
}
