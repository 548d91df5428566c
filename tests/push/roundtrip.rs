//! `lfc push` → `lfc bundles list` → `lfc bundles pull` → `lfc bundles remove` against a real
//! `lfc core serve`, and where the CLI finds the core (flag, LFC_CORE, lfc.toml).

mod support;

use support::*;

#[test]
fn push_list_pull_remove() {
    let home = tempfile::tempdir().unwrap();
    let data = home.path().join("core");
    let core = CoreProcess::start(home.path(), &data, &["--no-auth"]);
    let file = bundle_file(home.path(), "app", "1.0", &[], &[("app", &[]), ("b", &[])]);

    let pushed = run(lfc(home.path())
        .arg("push")
        .arg(&file)
        .args(["--core", &core.url]));
    assert_eq!(pushed.code, 0, "{}", pushed.stderr);
    assert!(
        pushed
            .stderr
            .contains(&format!("pushed app 1.0 to {}", core.url)),
        "{}",
        pushed.stderr
    );

    let listed = run(lfc(home.path()).args(["bundles", "list", "--core", &core.url]));
    assert_eq!(listed.code, 0, "{}", listed.stderr);
    let mut lines = listed.stdout.lines();
    assert!(
        lines.next().unwrap().starts_with("NAME"),
        "{}",
        listed.stdout
    );
    let row = lines.next().unwrap();
    assert!(row.starts_with("app"), "{row}");
    assert!(row.contains("1.0") && row.contains("app, b"), "{row}");

    let json =
        run(lfc(home.path()).args(["bundles", "list", "--format", "json", "--core", &core.url]));
    let value: serde_json::Value = serde_json::from_str(&json.stdout).unwrap();
    assert_eq!(value[0]["name"], "app");
    assert_eq!(value[0]["version"], "1.0");
    assert_eq!(value[0]["statemachines"], serde_json::json!(["app", "b"]));

    let out = home.path().join("pulled.bundle");
    let pulled = run(lfc(home.path())
        .args(["bundles", "pull", "app", "-o"])
        .arg(&out)
        .args(["--core", &core.url]));
    assert_eq!(pulled.code, 0, "{}", pulled.stderr);
    assert_eq!(std::fs::read(&out).unwrap(), std::fs::read(&file).unwrap());

    // Same version again replaces.
    let again = run(lfc(home.path())
        .arg("push")
        .arg(&file)
        .args(["--core", &core.url]));
    assert!(again.stderr.contains("(replaced 1.0)"), "{}", again.stderr);

    let removed = run(lfc(home.path()).args(["bundles", "remove", "app", "--core", &core.url]));
    assert_eq!(removed.code, 0, "{}", removed.stderr);
    assert!(
        removed.stderr.contains("removed app 1.0"),
        "{}",
        removed.stderr
    );

    let empty = run(lfc(home.path()).args(["bundles", "list", "--core", &core.url]));
    assert_eq!(empty.code, 0);
    assert!(
        empty.stderr.contains("no bundles installed"),
        "{}",
        empty.stderr
    );

    let missing = run(lfc(home.path()).args(["bundles", "pull", "app", "--core", &core.url]));
    assert_ne!(missing.code, 0);
    assert!(
        missing.stderr.contains("no bundle `app`"),
        "{}",
        missing.stderr
    );
    assert!(!home.path().join("app.bundle").exists());
}

#[test]
fn core_from_environment_and_config_file() {
    let home = tempfile::tempdir().unwrap();
    let core = CoreProcess::start(
        home.path(),
        &home.path().join("core"),
        &["--token", "tok-from-config"],
    );

    // LFC_CORE + LFC_TOKEN.
    let listed = run(lfc(home.path())
        .args(["bundles", "list"])
        .env("LFC_CORE", &core.url)
        .env("LFC_TOKEN", "tok-from-config"));
    assert_eq!(listed.code, 0, "{}", listed.stderr);

    // lfc.toml in a parent of the current folder.
    let project = home.path().join("project");
    let nested = project.join("sub");
    std::fs::create_dir_all(&nested).unwrap();
    std::fs::write(
        project.join("lfc.toml"),
        format!(
            "[push]\ncore = \"{}\"\ntoken = \"tok-from-config\"\n",
            core.url
        ),
    )
    .unwrap();
    let file = bundle_file(&nested, "cfg", "1.0", &[], &[("cfg", &[])]);
    let pushed = run(lfc(home.path()).current_dir(&nested).arg("push").arg(&file));
    assert_eq!(pushed.code, 0, "{}", pushed.stderr);
    assert!(!pushed.stderr.contains("tok-from-config"));

    // A flag beats the config file.
    let wrong = run(lfc(home.path())
        .current_dir(&nested)
        .args(["bundles", "list", "--token", "nope"]));
    assert_ne!(wrong.code, 0);
    assert!(
        wrong.stderr.contains("no or wrong token"),
        "{}",
        wrong.stderr
    );
    assert!(!wrong.stderr.contains("nope") && !wrong.stderr.contains("tok-from-config"));
    assert!(!core.log().contains("tok-from-config"), "{}", core.log());
}

fn example(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../examples")
        .join(name)
}

#[test]
fn push_checks_and_builds_bundle_folders_in_order() {
    let home = tempfile::tempdir().unwrap();
    let core = CoreProcess::start(home.path(), &home.path().join("core"), &["--no-auth"]);
    let pushed = run(lfc(home.path())
        .arg("push")
        .arg(example("motion_lib"))
        .arg(example("pick_and_place"))
        .args(["--core", &core.url]));
    assert_eq!(pushed.code, 0, "{}", pushed.stderr);
    assert!(
        pushed.stderr.contains("pushed motion_lib 1.2.0"),
        "{}",
        pushed.stderr
    );
    assert!(
        pushed.stderr.contains("pushed pick_and_place 1.0.0"),
        "{}",
        pushed.stderr
    );
    let json =
        run(lfc(home.path()).args(["bundles", "list", "--format", "json", "--core", &core.url]));
    let value: serde_json::Value = serde_json::from_str(&json.stdout).unwrap();
    assert_eq!(value[1]["name"], "pick_and_place");
    assert_eq!(value[1]["dependencies"], serde_json::json!(["motion_lib"]));
}

#[test]
fn a_folder_with_errors_is_refused_with_diagnostics_and_nothing_is_pushed() {
    let home = tempfile::tempdir().unwrap();
    let core = CoreProcess::start(home.path(), &home.path().join("core"), &["--no-auth"]);
    let good = bundle_file(home.path(), "good", "1.0", &[], &[("good", &[])]);
    let bad = home.path().join("broken");
    std::fs::create_dir_all(bad.join("sources")).unwrap();
    std::fs::write(bad.join("manifest.json"), r#"{"version": "1.0"}"#).unwrap();
    std::fs::write(bad.join("sources/broken.lf"), "broken {\n  port p\n").unwrap();
    let result = run(lfc(home.path())
        .arg("push")
        .arg(&good)
        .arg(&bad)
        .args(["--core", &core.url, "--color", "never"]));
    assert_eq!(result.code, 1, "{}", result.stderr);
    assert!(result.stderr.contains("error"), "{}", result.stderr);
    assert!(result.stderr.contains("broken.lf"), "{}", result.stderr);
    assert!(
        result.stderr.contains("nothing pushed"),
        "{}",
        result.stderr
    );
    // Not even the good file went out.
    let json =
        run(lfc(home.path()).args(["bundles", "list", "--format", "json", "--core", &core.url]));
    assert_eq!(json.stdout.trim(), "[]");
}
