//! `--via ride`: bundles go to the robot through Franka's `ride` CLI. The closed binary is not
//! available here, so a stand-in shell script plays it: it records its arguments, keeps a copy
//! of the bundle it is asked to install, prints a listing, and fails on demand.

mod support;

use std::path::{Path, PathBuf};
use support::*;

const STAND_IN: &str = r#"#!/bin/sh
# Stands in for Franka's closed `ride` binary in lfc's tests.
printf '%s\n' "$*" >> "$RIDE_LOG"
if [ -n "$RIDE_FAIL" ]; then
  echo "Checking session..."
  echo "Error: $RIDE_FAIL" >&2
  exit 3
fi
case "$1 $2" in
  "bundle install") cp "$3" "$RIDE_COPY"; echo "Installing $3 ... done" ;;
  "bundle list") printf 'NAME        VERSION\nmotion_lib  1.0.0\n' ;;
  "bundle remove") echo "Removed $3" ;;
  *) echo "unknown command" >&2; exit 64 ;;
esac
"#;

fn examples() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../examples"))
}

/// Writes the stand-in as `dir/name` (executable).
fn stand_in(dir: &Path, name: &str) -> PathBuf {
    use std::os::unix::fs::PermissionsExt;
    std::fs::create_dir_all(dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, STAND_IN).unwrap();
    std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755)).unwrap();
    path
}

fn ride_env<'c>(
    command: &'c mut std::process::Command,
    home: &Path,
) -> &'c mut std::process::Command {
    command
        .env("RIDE_LOG", home.join("ride.log"))
        .env("RIDE_COPY", home.join("installed.bundle"))
        .env_remove("RIDE_FAIL")
}

fn log(home: &Path) -> String {
    std::fs::read_to_string(home.join("ride.log")).unwrap_or_default()
}

#[test]
fn push_builds_checks_and_hands_the_file_to_ride() {
    let home = tempfile::tempdir().unwrap();
    let ride = stand_in(&home.path().join("bin"), "ride");
    let mut command = lfc(home.path());
    ride_env(&mut command, home.path())
        .arg("push")
        .arg(examples().join("motion_lib"))
        .args(["--via", "ride", "--ride"])
        .arg(&ride);
    let result = run(&mut command);
    assert_eq!(result.code, 0, "{}", result.stderr);
    assert!(
        result
            .stderr
            .contains("installed motion_lib on the robot through"),
        "{}",
        result.stderr
    );
    let log = log(home.path());
    let installed = log
        .strip_prefix("bundle install ")
        .expect("one install call")
        .trim();
    assert!(installed.ends_with("/motion_lib.bundle"), "{log}");
    // The temporary file is gone; what ride read is the bundle lfc built.
    assert!(!Path::new(installed).exists(), "{installed} left behind");
    let bytes = std::fs::read(home.path().join("installed.bundle")).expect("ride got a file");
    let contents = lf_model::bundle::read(&bytes, &lf_model::bundle::Limits::default())
        .expect("a valid .bundle");
    assert_eq!(contents.name(), Some("motion_lib"));
}

#[test]
fn ride_failures_show_its_output_and_a_hint() {
    let home = tempfile::tempdir().unwrap();
    let ride = stand_in(&home.path().join("bin"), "ride");
    let mut command = lfc(home.path());
    ride_env(&mut command, home.path())
        .env("RIDE_FAIL", "You are not logged in to a robot.")
        .arg("push")
        .arg(examples().join("motion_lib"))
        .args(["--via", "ride", "--ride"])
        .arg(&ride);
    let result = run(&mut command);
    assert_eq!(result.code, 2, "{}", result.stderr);
    for expected in [
        "failed (exit status 3); ride said:",
        "  Checking session...",
        "  Error: You are not logged in to a robot.",
        "hint: log in to the robot with `ride login` first",
    ] {
        assert!(
            result.stderr.contains(expected),
            "{expected:?} in:\n{}",
            result.stderr
        );
    }

    let mut command = lfc(home.path());
    ride_env(&mut command, home.path())
        .env("RIDE_FAIL", "disk full")
        .args(["bundles", "remove", "motion_lib", "--via", "ride", "--ride"])
        .arg(&ride);
    let result = run(&mut command);
    assert_eq!(result.code, 2);
    assert!(
        result.stderr.contains("hint: see ride's output above"),
        "{}",
        result.stderr
    );
}

#[test]
fn a_missing_ride_says_how_to_point_at_it() {
    let home = tempfile::tempdir().unwrap();
    let result = run(lfc(home.path())
        .env("PATH", home.path().join("empty"))
        .arg("push")
        .arg(examples().join("motion_lib"))
        .args(["--via", "ride"]));
    assert_eq!(result.code, 2, "{}", result.stderr);
    assert!(
        result
            .stderr
            .contains("cannot run ride (`ride`): not found")
            && result.stderr.contains("--ride PATH")
            && result.stderr.contains("[push] ride"),
        "{}",
        result.stderr
    );
}

#[test]
fn ride_is_found_on_path_and_through_lfc_toml() {
    let home = tempfile::tempdir().unwrap();
    let bin = home.path().join("bin");
    stand_in(&bin, "ride");
    let path = format!(
        "{}:{}",
        bin.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let mut command = lfc(home.path());
    ride_env(&mut command, home.path())
        .env("PATH", &path)
        .args(["bundles", "list", "--via", "ride"]);
    let result = run(&mut command);
    assert_eq!(result.code, 0, "{}", result.stderr);
    // ride's listing is passed through as it printed it.
    assert_eq!(result.stdout, "NAME        VERSION\nmotion_lib  1.0.0\n");

    stand_in(&home.path().join("tools"), "franka-ride");
    std::fs::write(
        home.path().join("lfc.toml"),
        "[push]\nride = \"tools/franka-ride\"\n",
    )
    .unwrap();
    let mut command = lfc(home.path());
    ride_env(&mut command, home.path()).args(["bundles", "remove", "motion_lib", "--via", "ride"]);
    let result = run(&mut command);
    assert_eq!(result.code, 0, "{}", result.stderr);
    assert!(
        result
            .stderr
            .contains("removed motion_lib from the robot through"),
        "{}",
        result.stderr
    );
    assert_eq!(log(home.path()), "bundle list\nbundle remove motion_lib\n");
}

#[test]
fn a_bundle_with_errors_never_reaches_ride() {
    let home = tempfile::tempdir().unwrap();
    let ride = stand_in(&home.path().join("bin"), "ride");
    let bundle = home.path().join("broken");
    std::fs::create_dir_all(bundle.join("sources")).unwrap();
    std::fs::write(bundle.join("manifest.json"), "{ \"version\": \"1.0\" }\n").unwrap();
    std::fs::write(
        bundle.join("sources/broken.lf"),
        "broken {\n  port done -> nowhere\n}\n",
    )
    .unwrap();
    let mut command = lfc(home.path());
    ride_env(&mut command, home.path())
        .arg("push")
        .arg(&bundle)
        .args(["--via", "ride", "--ride"])
        .arg(&ride);
    let result = run(&mut command);
    assert_eq!(result.code, 1, "{}", result.stderr);
    assert_eq!(log(home.path()), "", "ride was called");
}
