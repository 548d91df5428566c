//! `lfc bundle` run as a real binary: deterministic bytes, the §6.3 layout as the system `tar`
//! and `gzip` see it, `-o` for one and several bundles, refusal on errors.

mod support;
use lf_test_support::copy_dir;
use support::{lfc, run_ok};

use std::path::{Path, PathBuf};
use std::process::Command;

fn scratch(name: &str) -> PathBuf {
    support::scratch("bundle-cli", name)
}

fn examples() -> PathBuf {
    PathBuf::from(support::EXAMPLES)
}

fn shell(script: &str, dir: &Path) -> String {
    let output = Command::new("sh")
        .arg("-c")
        .arg(script)
        .current_dir(dir)
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "{script}: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8(output.stdout).unwrap()
}

#[test]
fn building_twice_gives_the_same_bytes_whatever_the_file_times() {
    let dir = scratch("twice");
    let bundle = dir.join("pick_and_place");
    copy_dir(&examples().join("pick_and_place"), &bundle);
    run_ok(lfc().arg("bundle").arg(&bundle));
    let first = std::fs::read(dir.join("pick_and_place.bundle")).unwrap();
    // New modification times and a dot-file must not change anything.
    std::thread::sleep(std::time::Duration::from_millis(1100));
    let icon = bundle.join("resources/icon.svg");
    let bytes = std::fs::read(&icon).unwrap();
    std::fs::write(&icon, bytes).unwrap();
    std::fs::write(bundle.join("resources/.DS_Store"), b"junk").unwrap();
    run_ok(lfc().arg("bundle").arg(&bundle));
    let second = std::fs::read(dir.join("pick_and_place.bundle")).unwrap();
    assert_eq!(first, second);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn system_tar_and_gzip_see_the_specified_layout() {
    let dir = scratch("layout");
    let bundle = dir.join("pick_and_place");
    copy_dir(&examples().join("pick_and_place"), &bundle);
    run_ok(lfc().arg("bundle").arg(&bundle));
    let outer = shell("tar -tvf pick_and_place.bundle", &dir);
    let lines: Vec<_> = outer.lines().collect();
    assert_eq!(lines.len(), 1, "{outer}");
    assert!(lines[0].starts_with("-rw-rw-r-- root/root"), "{outer}");
    assert!(lines[0].contains("1970-01-01"), "{outer}");
    assert!(lines[0].ends_with(" content"), "{outer}");
    let inner = shell(
        "tar -xOf pick_and_place.bundle content | gzip -dc | tar -tvf -",
        &dir,
    );
    let names: Vec<_> = inner
        .lines()
        .map(|l| l.rsplit(' ').next().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "manifest.json",
            "statemachines/pick_and_place.json",
            "resources/icon.svg"
        ],
        "{inner}"
    );
    for line in inner.lines() {
        assert!(line.starts_with("-rw-rw-r-- root/root"), "{line}");
        assert!(line.contains("1970-01-01"), "{line}");
    }
    let manifest = shell(
        "tar -xOf pick_and_place.bundle content | gzip -dc | tar -xOf - manifest.json",
        &dir,
    );
    let source: serde_json::Value =
        serde_json::from_slice(&std::fs::read(bundle.join("manifest.json")).unwrap()).unwrap();
    let compiled: serde_json::Value = serde_json::from_str(&manifest).unwrap();
    assert_eq!(compiled["name"], "pick_and_place");
    assert_eq!(compiled["version"], source["version"]);
    assert!(manifest.starts_with(r#"{"dependencies":["#), "{manifest}");
    assert!(!manifest.ends_with('\n'));
    let gzip_header = shell(
        "tar -xOf pick_and_place.bundle content | od -An -tx1 -N10",
        &dir,
    );
    assert_eq!(
        gzip_header.split_whitespace().collect::<Vec<_>>().join(" "),
        "1f 8b 08 00 00 00 00 00 00 03"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn output_is_a_file_for_one_bundle_and_a_folder_for_several() {
    let dir = scratch("output");
    let one = dir.join("one.bundle");
    run_ok(
        lfc()
            .arg("bundle")
            .arg(examples().join("motion_lib"))
            .arg("-o")
            .arg(&one),
    );
    assert!(one.is_file());
    let many = dir.join("many");
    run_ok(
        lfc()
            .arg("bundle")
            .arg(examples().join("motion_lib"))
            .arg(examples().join("pick_and_place"))
            .arg("-o")
            .arg(&many),
    );
    assert!(many.join("motion_lib.bundle").is_file());
    assert!(many.join("pick_and_place.bundle").is_file());
    assert_eq!(
        std::fs::read(&one).unwrap(),
        std::fs::read(many.join("motion_lib.bundle")).unwrap()
    );
    let contents = lf_model::bundle::read(
        &std::fs::read(many.join("motion_lib.bundle")).unwrap(),
        &lf_model::bundle::Limits::default(),
    )
    .unwrap();
    assert_eq!(contents.name(), Some("motion_lib"));
    let mut names: Vec<_> = contents
        .state_machines
        .iter()
        .map(|(n, _)| n.as_str())
        .collect();
    names.sort();
    assert_eq!(names, ["grip", "move_to", "wait_time"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_bundle_with_errors_is_not_packed() {
    let dir = scratch("errors");
    let bundle = dir.join("broken");
    std::fs::create_dir_all(bundle.join("sources")).unwrap();
    std::fs::write(bundle.join("manifest.json"), br#"{"version":"1.0"}"#).unwrap();
    std::fs::write(
        bundle.join("sources/good.lf"),
        "good {\n  port done true\n}\n",
    )
    .unwrap();
    std::fs::write(bundle.join("sources/bad.lf"), "bad {\n  port done\n}\n").unwrap();
    let output = lfc().arg("bundle").arg(&bundle).output().unwrap();
    assert_eq!(output.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("LF0015"), "{stderr}");
    assert!(!dir.join("broken.bundle").exists());
    let missing = dir.join("nomanifest");
    std::fs::create_dir_all(missing.join("sources")).unwrap();
    let output = lfc().arg("bundle").arg(&missing).output().unwrap();
    assert_eq!(output.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&output.stderr).contains("manifest.json"));
    assert!(!dir.join("nomanifest.bundle").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}
