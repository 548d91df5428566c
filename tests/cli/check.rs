//! `lfc check` end to end: the real binary, exit code + stdout + stderr in one snapshot.

mod support;

use std::path::{Path, PathBuf};

const FIXTURES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/cli/fixtures/check");
use lf_test_support::corpus_root;

/// The transcript of `lfc check ARGS` in `cwd`.
fn lfc(cwd: &Path, args: &[&str], stdin: Option<&str>, env: &[(&str, &str)]) -> String {
    let args: Vec<&str> = std::iter::once("check")
        .chain(args.iter().copied())
        .collect();
    support::run_with(cwd, &args, stdin, env)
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
    if lf_test_support::missing_corpus() {
        return;
    }
    let library = format!(
        "{}/measure_beer/5.3.0/extracted/statemachines",
        corpus_root().display()
    );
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
    if lf_test_support::missing_corpus() {
        return;
    }
    let out = lfc(
        &corpus_root(),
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

/// The stdout part of a transcript.
fn stdout_of(transcript: &str) -> &str {
    transcript
        .split("--- stdout\n")
        .nth(1)
        .and_then(|s| s.split("--- stderr").next())
        .unwrap_or("")
}

// `reports/` holds an error with help, a warning, two hints and a clean file.

#[test]
fn sarif_format_is_valid_sarif_2_1_0() {
    let out = lfc(&fixtures(), &["reports", "--format", "sarif"], None, &[]);
    assert!(out.starts_with("exit: 1"), "{out}");
    let log: serde_json::Value = serde_json::from_str(stdout_of(&out)).expect("valid JSON");
    let schema_text =
        std::fs::read_to_string(format!("{FIXTURES}/../sarif/sarif-2.1.0-rtm.5.json"))
            .expect("vendored schema");
    let schema: serde_json::Value = serde_json::from_str(&schema_text).expect("schema JSON");
    let validator = jsonschema::draft4::new(&schema).expect("the schema compiles");
    let errors: Vec<String> = validator
        .iter_errors(&log)
        .map(|e| format!("{} at {}", e, e.instance_path()))
        .collect();
    assert!(errors.is_empty(), "{errors:#?}");
    // The validator really validates: a result without its message is refused.
    let mut broken = log.clone();
    broken["runs"][0]["results"][0]
        .as_object_mut()
        .expect("a result")
        .remove("message");
    assert!(!validator.is_valid(&broken));

    let results = log["runs"][0]["results"].as_array().expect("results");
    assert_eq!(results.len(), 4);
    let rules = log["runs"][0]["tool"]["driver"]["rules"]
        .as_array()
        .expect("rules");
    for result in results {
        let index = result["ruleIndex"].as_u64().expect("ruleIndex") as usize;
        assert_eq!(rules[index]["id"], result["ruleId"]);
    }
    insta::assert_snapshot!(out);
}

#[test]
fn junit_format_has_a_case_per_file() {
    let out = lfc(&fixtures(), &["reports", "--format", "junit"], None, &[]);
    assert!(out.starts_with("exit: 1"), "{out}");
    let xml = stdout_of(&out);
    assert_eq!(xml.matches("<testcase ").count(), 2, "{xml}");
    // The error and the warning fail the case; the hints are only listed.
    assert_eq!(xml.matches("<failure ").count(), 2, "{xml}");
    assert!(
        xml.contains(
            "name=\"reports/tool/sources/clean.lf\" file=\"reports/tool/sources/clean.lf\"/>"
        ),
        "{xml}"
    );
    insta::assert_snapshot!(out);
}

#[test]
fn gitlab_format_has_stable_fingerprints() {
    let out = lfc(&fixtures(), &["reports", "--format", "gitlab"], None, &[]);
    assert!(out.starts_with("exit: 1"), "{out}");
    let issues: serde_json::Value = serde_json::from_str(stdout_of(&out)).expect("valid JSON");
    let issues = issues.as_array().expect("an array");
    assert_eq!(issues.len(), 4);
    let fingerprints = |issues: &[serde_json::Value]| -> Vec<String> {
        issues
            .iter()
            .map(|i| i["fingerprint"].as_str().expect("fingerprint").to_string())
            .collect()
    };
    let before = fingerprints(issues);
    let mut unique = before.clone();
    unique.sort();
    unique.dedup();
    assert_eq!(unique.len(), before.len(), "fingerprints are unique");

    // Lines added above the issues move them but keep their fingerprints.
    let dir = tempfile::tempdir().expect("temp dir");
    let copy = dir.path().join("reports/tool/sources");
    std::fs::create_dir_all(&copy).expect("folders");
    let source = fixtures().join("reports/tool");
    std::fs::copy(
        source.join("manifest.json"),
        dir.path().join("reports/tool/manifest.json"),
    )
    .expect("manifest");
    std::fs::copy(source.join("sources/clean.lf"), copy.join("clean.lf")).expect("clean.lf");
    let text = std::fs::read_to_string(source.join("sources/tool.lf")).expect("tool.lf");
    std::fs::write(copy.join("tool.lf"), format!("-- a comment\n\n{text}")).expect("write");
    let moved = lfc(dir.path(), &["reports", "--format", "gitlab"], None, &[]);
    let moved: serde_json::Value = serde_json::from_str(stdout_of(&moved)).expect("valid JSON");
    let moved = moved.as_array().expect("an array");
    assert_eq!(fingerprints(moved), before);
    assert_ne!(
        moved[0]["location"]["positions"]["begin"]["line"],
        issues[0]["location"]["positions"]["begin"]["line"]
    );
    insta::assert_snapshot!(out);
}

#[test]
fn a_bundle_finds_its_declared_dependency_beside_it() {
    let examples = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../examples"));
    let dir = tempfile::tempdir().expect("temp dir");
    for bundle in ["pick_and_place", "motion_lib"] {
        copy_tree(&examples.join(bundle), &dir.path().join(bundle));
    }
    let clean = lfc(
        dir.path(),
        &["pick_and_place", "--verbose", "--format", "short"],
        None,
        &[],
    );
    assert!(clean.starts_with("exit: 0"), "{clean}");
    assert!(!clean.contains("LF5009"), "{clean}");
    assert!(
        clean.contains("lfc: `pick_and_place` depends on `motion_lib`: beside it at motion_lib"),
        "{clean}"
    );

    // A misspelt port of `place <- move_to` is caught, as `lfc check .` catches it.
    let source = dir.path().join("pick_and_place/sources/pick_and_place.lf");
    let text = std::fs::read_to_string(&source).expect("source");
    let text = text.replace(
        "place <- move_to {}",
        "place <- move_to {\n    port sucess -> watch_grip\n  }",
    );
    std::fs::write(&source, text).expect("write");
    let out = lfc(
        dir.path(),
        &["pick_and_place", "--format", "short", "-q"],
        None,
        &[],
    );
    assert!(out.contains("LF1016") && out.contains("sucess"), "{out}");
    assert!(!out.contains("LF5009"), "{out}");
}

fn copy_tree(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).expect("folder");
    for entry in std::fs::read_dir(from).expect("read_dir") {
        let entry = entry.expect("entry");
        let target = to.join(entry.file_name());
        if entry.file_type().expect("type").is_dir() {
            copy_tree(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), &target).expect("copy");
        }
    }
}
