//! A bundle's `tests/` folder belongs to the developer: lf-check never reports its files as
//! ignored (LF5013) and the `.bundle` writer never packs them (spec §6.1).

use std::path::PathBuf;

fn bundle_with_tests() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lf-run-tests-folder-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let bundle = dir.join("app");
    for sub in ["sources", "tests/worlds", "resources"] {
        std::fs::create_dir_all(bundle.join(sub)).expect("mkdir");
    }
    std::fs::write(bundle.join("manifest.json"), r#"{"version": "1.0"}"#).expect("write");
    std::fs::write(
        bundle.join("sources/app.lf"),
        "app {\n  port done result\n  resultType bool\n}\n",
    )
    .expect("write");
    std::fs::write(bundle.join("resources/icon.svg"), "<svg/>").expect("write");
    std::fs::write(
        bundle.join("tests/app.toml"),
        "[[test]]\nname = \"x\"\nmachine = \"app\"\n[test.expect]\ntimeout = true\n",
    )
    .expect("write");
    std::fs::write(bundle.join("tests/worlds/cell.toml"), "").expect("write");
    std::fs::write(bundle.join("tests/helper.lf"), "helper {}\n").expect("write");
    bundle
}

#[test]
fn tests_are_neither_ignored_files_nor_packed() {
    let bundle = bundle_with_tests();
    let report = lf_check::check_paths(std::slice::from_ref(&bundle), lf_check::Options::default())
        .expect("loads");
    for document in &report.documents {
        for diagnostic in &document.diagnostics {
            assert_ne!(
                diagnostic.code,
                lf_syntax::Code::LF5013,
                "{}: {}",
                document.path.display(),
                diagnostic.message
            );
        }
        assert!(
            !document.path.starts_with(bundle.join("tests")),
            "{} reported",
            document.path.display()
        );
    }
    let packed = lf_model::folder::resources(&bundle.join("resources")).expect("resources");
    let names: Vec<&str> = packed.iter().map(|(name, _)| name.as_str()).collect();
    assert_eq!(names, vec!["icon.svg"]);
    let _ = std::fs::remove_dir_all(bundle.parent().unwrap_or(&bundle));
}
