//! LF4xxx fixtures: every `tests/fixtures/desk/*.lf` is checked with `desk::check` as a file of
//! the bundle `desk_bundle` (resources `logo.svg`, `icons/cube.svg`; dependency `dep_bundle`)
//! in a workspace that also holds `dep_bundle` (`dep.js`) and `other_bundle` (`x.svg`), and its
//! diagnostics are snapshotted (code, severity, line:col range, message).

use lf_check::desk::{self, BundleInfo};
use lf_syntax::Diagnostic;
use std::path::PathBuf;

mod common;
use common::{read, render};

const FIXTURES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/desk");
use lf_test_support::corpus_root;

fn fixture_bundle() -> BundleInfo {
    BundleInfo {
        name: "desk_bundle".into(),
        dependencies: vec!["dep_bundle".into()],
        resources: vec!["logo.svg".into(), "icons/cube.svg".into()],
        workspace_bundles: vec![
            ("dep_bundle".into(), vec!["dep.js".into()]),
            ("other_bundle".into(), vec!["x.svg".into()]),
        ],
    }
}

fn check(text: &str, bundle: &BundleInfo) -> Vec<Diagnostic> {
    let parse = lf_syntax::parse(text);
    assert!(
        !parse.has_errors(),
        "syntax errors: {:?}",
        parse.diagnostics
    );
    desk::check(&parse.file, text, bundle)
}

#[test]
fn fixtures() {
    let bundle = fixture_bundle();
    insta::glob!("fixtures/desk/*.lf", |path| {
        let text = read(path);
        let diagnostics = check(&text, &bundle);
        let name = path.file_stem().and_then(|s| s.to_str()).unwrap_or("");
        if name.ends_with("_ok") {
            assert!(
                diagnostics.is_empty(),
                "{name}: {}",
                render(&text, &diagnostics)
            );
        } else {
            let code = name.split('_').next().unwrap_or("").to_uppercase();
            assert!(
                diagnostics.iter().any(|d| d.code.as_str() == code),
                "{name}: {}",
                render(&text, &diagnostics)
            );
        }
        insta::assert_snapshot!(render(&text, &diagnostics));
    });
}

#[test]
fn every_desk_code_has_a_failing_and_a_passing_fixture() {
    common::assert_fixture_pairs(std::path::Path::new(FIXTURES), "LF4");
}

#[test]
fn resources_of_a_non_dependency_are_lf5010() {
    let text = "a {\n  port Success true\n  port Error false\n  clientData {\n    type: \"app\";\n    name: \"A\";\n    image: \"bundles/other_bundle/x.svg\";\n  }\n}\n";
    let diagnostics = check(text, &fixture_bundle());
    assert_eq!(
        render(text, &diagnostics),
        "7:13-7:39 warning[LF5010] `bundles/other_bundle/x.svg` is from bundle `other_bundle`, not a dependency of `desk_bundle`\n"
    );
    let mut with_dependency = fixture_bundle();
    with_dependency.dependencies.push("other_bundle".into());
    assert!(check(text, &with_dependency).is_empty());
}

#[test]
fn a_bundle_without_resources_is_not_judged() {
    let text = "a {\n  port Success true\n  port Error false\n  clientData {\n    type: \"app\";\n    name: \"A\";\n    image: \"bundles/desk_bundle/logo.svg\";\n  }\n}\n";
    let mut bare = fixture_bundle();
    bare.resources.clear();
    assert!(check(text, &bare).is_empty());
    bare.resources.push("other.svg".into());
    assert_eq!(check(text, &bare).len(), 1);
}

fn corpus_bundles() -> Vec<(String, Vec<PathBuf>)> {
    let mut bundles = Vec::new();
    let mut stack = vec![corpus_root().join("the_reference_platform")];
    while let Some(dir) = stack.pop() {
        if dir.join("manifest.json").is_file() {
            let name = dir
                .file_name()
                .and_then(|n| n.to_str())
                .unwrap_or("")
                .to_string();
            let files = lf_test_support::lf_files(&dir.join("sources"));
            bundles.push((name, files));
            continue;
        }
        let entries = std::fs::read_dir(&dir)
            .unwrap_or_else(|e| panic!("cannot read {}: {e}", dir.display()));
        for entry in entries.flatten() {
            if entry.path().is_dir() {
                stack.push(entry.path());
            }
        }
    }
    bundles.sort();
    bundles
}

/// The four official bundles (their manifests list no dependencies and they ship no
/// `resources/`) give no Desk diagnostics: their apps are complete and reference only their own
/// bundle's icons and Desk's built-in `base` bundle.
#[test]
fn corpus_has_no_desk_diagnostics() {
    if lf_test_support::missing_corpus() {
        return;
    }
    let bundles = corpus_bundles();
    assert_eq!(bundles.len(), 4);
    let names: Vec<String> = bundles.iter().map(|(n, _)| n.clone()).collect();
    let mut count = 0;
    for (name, files) in &bundles {
        let info = BundleInfo {
            name: name.clone(),
            dependencies: Vec::new(),
            resources: Vec::new(),
            workspace_bundles: names
                .iter()
                .filter(|n| *n != name)
                .map(|n| (n.clone(), Vec::new()))
                .collect(),
        };
        for path in files {
            count += 1;
            let text = read(path);
            let diagnostics = check(&text, &info);
            assert!(
                diagnostics.is_empty(),
                "{}:\n{}",
                path.display(),
                render(&text, &diagnostics)
            );
        }
    }
    assert_eq!(count, 11);
}
