//! Running the real `lfc` binary for the CLI tests, as one transcript to snapshot.

use std::path::Path;
use std::process::Command;

/// Runs `lfc ARGS` in `dir` (no colour) and returns its exit code, stdout and stderr as text.
pub fn run(dir: &Path, args: &[&str]) -> String {
    let output = Command::new(env!("CARGO_BIN_EXE_lfc"))
        .args(args)
        .current_dir(dir)
        .env("NO_COLOR", "1")
        .output()
        .expect("run lfc");
    format!(
        "exit: {:?}\n--- stdout\n{}--- stderr\n{}",
        output.status.code(),
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    )
}
