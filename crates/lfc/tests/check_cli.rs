//! `lfc check` end to end: the real binary, exit code + stdout + stderr in one snapshot.

use std::{
    io::Write,
    path::{Path, PathBuf},
    process::{Command, Stdio},
};

const FIXTURES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/check");
const CORPUS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/corpus");

fn lfc(cwd: &Path, args: &[&str], stdin: Option<&str>, env: &[(&str, &str)]) -> String {
    let mut command = Command::new(env!("CARGO_BIN_EXE_lfc"));
    command
        .arg("check")
        .args(args)
        .current_dir(cwd)
        .env_remove("LFC_LIB_PATH")
        .env("NO_COLOR", "1")
        .stdin(if stdin.is_some() {
            Stdio::piped()
        } else {
            Stdio::null()
        })
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    for (key, value) in env {
        command.env(key, value);
    }
    let mut child = command.spawn().expect("lfc runs");
    if let Some(text) = stdin {
        child
            .stdin
            .take()
            .expect("stdin")
            .write_all(text.as_bytes())
            .expect("write stdin");
    }
    let output = child.wait_with_output().expect("lfc finishes");
    format!(
        "exit: {}\n--- stdout\n{}--- stderr\n{}",
        output.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    )
}

fn fixtures() -> PathBuf {
    PathBuf::from(FIXTURES)
}

#[test]
fn human_format_with_summary() {
    insta::assert_snapshot!(lfc(&fixtures(), &["ws"], None, &[]));
}

#[test]
fn short_format() {
    insta::assert_snapshot!(lfc(&fixtures(), &["ws", "--format", "short"], None, &[]));
}

#[test]
fn json_format() {
    let out = lfc(&fixtures(), &["ws", "--format", "json"], None, &[]);
    let json = out
        .split("--- stdout\n")
        .nth(1)
        .and_then(|s| s.split("--- stderr").next())
        .unwrap_or("");
    let value: serde_json::Value = serde_json::from_str(json).expect("valid JSON");
    assert_eq!(value["diagnostics"].as_array().map(Vec::len), Some(2));
    insta::assert_snapshot!(out);
}

#[test]
fn github_format() {
    insta::assert_snapshot!(lfc(&fixtures(), &["ws", "--format", "github"], None, &[]));
}

#[test]
fn color_always_paints() {
    let out = lfc(
        &fixtures(),
        &["ws", "--format", "human", "--color", "always"],
        None,
        &[],
    );
    assert!(out.contains("\x1b[1;31merror[LF1006]"), "{out}");
}

#[test]
fn stdin_with_a_file_name_uses_its_bundle() {
    // The text stands for ws/app/sources/app.lf: its bundle, its links, its file-name rule.
    let text = "app {\n  port Success child(\"w\").port(\"done\")\n  --> w <- wait {\n    port done -> w\n  }\n}\n";
    insta::assert_snapshot!(lfc(
        &fixtures(),
        &[
            "-",
            "--stdin-filename",
            "ws/app/sources/app.lf",
            "--format",
            "short"
        ],
        Some(text),
        &[]
    ));
}

#[test]
fn stdin_without_a_name() {
    insta::assert_snapshot!(lfc(
        &fixtures().join("ws"),
        &["-", "--format", "short"],
        Some("Anything {\n  port ok child(\"nope\").port(\"x\")\n}\n"),
        &[]
    ));
}

#[test]
fn deny_warnings_fails_on_warnings() {
    let clean = lfc(&fixtures(), &["ws/lib", "--format", "short"], None, &[]);
    assert!(clean.starts_with("exit: 0"), "{clean}");
    let out = lfc(
        &fixtures(),
        &[
            "ws/app/sources/app.lf",
            "--allow",
            "LF1006",
            "--deny-warnings",
            "--format",
            "short",
        ],
        None,
        &[],
    );
    insta::assert_snapshot!(out);
}

#[test]
fn missing_path_is_a_usage_error() {
    insta::assert_snapshot!(lfc(&fixtures(), &["ws", "no/such/place.lf"], None, &[]));
}

#[test]
fn unknown_code_is_a_usage_error() {
    let out = lfc(&fixtures(), &["ws", "--allow", "LF9999"], None, &[]);
    assert!(out.starts_with("exit: 2"), "{out}");
}

#[test]
fn several_paths_form_one_workspace() {
    // Given separately, the app still finds `wait` in the other bundle (LF5010, not LF5009).
    let out = lfc(
        &fixtures(),
        &["ws/app", "ws/lib", "--format", "short"],
        None,
        &[],
    );
    assert!(out.contains("LF5010") && !out.contains("LF5009"), "{out}");
    insta::assert_snapshot!(out);
    // The app alone cannot see the other bundle.
    let alone = lfc(&fixtures(), &["ws/app", "--format", "short"], None, &[]);
    assert!(alone.contains("LF5009"), "{alone}");
}

#[test]
fn severity_flags_and_lfc_toml() {
    // clean/lfc.toml allows LF5009; --deny on the command line wins over it.
    let quiet = lfc(&fixtures().join("clean"), &[], None, &[]);
    insta::assert_snapshot!("lfc_toml_allows", quiet);
    let denied = lfc(
        &fixtures().join("clean"),
        &["--deny", "LF5009", "--format", "short", "-q"],
        None,
        &[],
    );
    insta::assert_snapshot!("deny_flag_wins", denied);
    let warned = lfc(
        &fixtures(),
        &[
            "ws", "--warn", "LF1006", "--allow", "LF5010", "--format", "short",
        ],
        None,
        &[],
    );
    assert!(warned.starts_with("exit: 0"), "{warned}");
    assert!(
        warned.contains("warning[LF1006]") && !warned.contains("LF5010"),
        "{warned}"
    );
}

#[test]
fn library_path_from_flag_and_environment() {
    let library = format!("{CORPUS}/measure_beer/5.3.0/extracted/statemachines");
    let source = "app {\n  port Success child(\"w\").port(\"success\")\n  --> w <- fe_lib_weight__wait {\n    port success -> w\n  } where { timeout: 1.5; desired_weight: 0.3; }\n}\n";
    let dir = std::env::temp_dir().join(format!("lfc-check-lib-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    std::fs::write(dir.join("app.lf"), source).expect("write");
    let without = lfc(&dir, &["app.lf", "--format", "short"], None, &[]);
    assert!(without.contains("LF5009"), "{without}");
    let with_flag = lfc(
        &dir,
        &["app.lf", "--lib-path", &library, "--format", "short"],
        None,
        &[],
    );
    assert!(!with_flag.contains("LF5009"), "{with_flag}");
    let with_env = lfc(
        &dir,
        &["app.lf", "--format", "short"],
        None,
        &[("LFC_LIB_PATH", &library)],
    );
    assert!(!with_env.contains("LF5009"), "{with_env}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn default_path_is_the_current_folder() {
    let out = lfc(&fixtures().join("ws"), &["--format", "short"], None, &[]);
    assert!(
        out.contains("app/sources/app.lf:6:19: error[LF1006]"),
        "{out}"
    );
}

#[test]
fn the_reference_corpus_has_warnings_only() {
    let out = lfc(
        Path::new(CORPUS),
        &["the_reference_platform", "--format", "human"],
        None,
        &[],
    );
    assert!(out.starts_with("exit: 0"), "{out}");
    assert!(
        out.contains("checked 11 files in 4 bundles: 0 errors, 17 warnings"),
        "{out}"
    );
}

#[test]
fn files_over_4_gib_are_refused_before_reading() {
    // A sparse file: its length says 4 GiB + 1, no byte of it is stored or read.
    let dir = tempfile::tempdir().expect("temp dir");
    let bundle = dir.path().join("big/sources");
    std::fs::create_dir_all(&bundle).expect("bundle folder");
    std::fs::write(
        dir.path().join("big/manifest.json"),
        "{ \"version\": \"1.0\" }\n",
    )
    .unwrap();
    let huge = bundle.join("big.lf");
    let file = std::fs::File::create(&huge).expect("create");
    file.set_len(lf_syntax::MAX_FILE_LEN + 1).expect("set_len");
    drop(file);
    for (path, shown) in [
        ("big/sources/big.lf", "big/sources/big.lf"),
        ("big", "big/sources/big.lf"),
    ] {
        let out = lfc(dir.path(), &[path], None, &[]);
        assert!(out.starts_with("exit: 2"), "{out}");
        assert!(
            out.contains(&format!("cannot read `{shown}`"))
                && out.contains("4294967296 bytes long; lfc reads source files up to 4 GiB"),
            "{out}"
        );
    }
}
