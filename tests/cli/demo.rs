//! `lfc demo`: the quick start's full loop against a throwaway local core.

mod support;
use support::lfc;

#[test]
fn demo_installs_the_examples_in_dependency_order() {
    let examples = concat!(env!("CARGO_MANIFEST_DIR"), "/../examples");
    let output = lfc()
        .args(["demo", examples, "--color", "never"])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&output.stdout);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        output.status.success(),
        "stdout:\n{stdout}\nstderr:\n{stderr}"
    );
    let library = stderr
        .find("pushed motion_lib 1.2.0")
        .expect("motion_lib pushed");
    let app = stderr
        .find("pushed pick_and_place 1.0.0")
        .expect("pick_and_place pushed");
    assert!(library < app, "the dependency goes first:\n{stderr}");
    assert!(
        stdout.contains("motion_lib 1.2.0  state machines: grip, move_to, wait_time"),
        "{stdout}"
    );
    assert!(
        stdout.contains(
            "pick_and_place 1.0.0  state machines: pick_and_place  dependencies: motion_lib"
        ),
        "{stdout}"
    );
}

#[test]
fn demo_pushes_nothing_when_a_bundle_has_errors() {
    let workspace = tempfile::tempdir().unwrap();
    let bundle = workspace.path().join("broken");
    std::fs::create_dir_all(bundle.join("sources")).unwrap();
    std::fs::write(bundle.join("manifest.json"), r#"{"version":"1.0"}"#).unwrap();
    std::fs::write(
        bundle.join("sources/broken.lf"),
        "broken {\n  port done true -> nowhere\n}\n",
    )
    .unwrap();
    let output = lfc()
        .arg("demo")
        .arg(workspace.path())
        .args(["--color", "never"])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&output.stdout);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(
        output.status.code(),
        Some(1),
        "stdout:\n{stdout}\nstderr:\n{stderr}"
    );
    assert!(
        stdout.contains("LF1006") || stderr.contains("LF1006"),
        "stdout:\n{stdout}\nstderr:\n{stderr}"
    );
    assert!(stderr.contains("nothing pushed"), "{stderr}");
    assert!(!stderr.contains("started a local core"), "{stderr}");
}

#[test]
fn demo_of_a_folder_without_bundles_is_a_usage_error() {
    let empty = tempfile::tempdir().unwrap();
    let output = lfc().arg("demo").arg(empty.path()).output().unwrap();
    assert_eq!(output.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&output.stderr).contains("holds no bundle folders"));
}
