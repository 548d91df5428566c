//! Lowering and writing against the spec's worked example and Franka's real files; decompile
//! round trips; JSON snapshots of every corpus source and example.

use lf_model::model::Root;
use std::path::{Path, PathBuf};

fn corpus() -> PathBuf {
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/corpus"
    ))
}

fn examples() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples"))
}

fn fixture(name: &str) -> String {
    let path = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures")).join(name);
    std::fs::read_to_string(path).unwrap()
}

/// Parses and lowers; panics with the diagnostics on syntax errors or LF5016.
fn compile(source: &str, what: &str) -> Root {
    let parse = lf_syntax::parse(source);
    let errors: Vec<_> = parse.diagnostics.iter().filter(|d| d.is_error()).collect();
    assert!(
        errors.is_empty(),
        "{what}: syntax errors {errors:#?}\n{source}"
    );
    match lf_model::lower(&parse.file, source) {
        Ok(root) => root,
        Err(error) => panic!("{what}: {:#?}\n{source}", error.diagnostics),
    }
}

fn value(json: &str) -> serde_json::Value {
    serde_json::from_str(json).unwrap()
}

fn lf_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut entries: Vec<_> = entries.map(|e| e.unwrap().path()).collect();
    entries.sort();
    for path in entries {
        if path.is_dir() {
            lf_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "lf") {
            out.push(path);
        }
    }
}

fn franka_json() -> Vec<PathBuf> {
    let mut out = Vec::new();
    for version in ["5.2.0", "5.3.0"] {
        let dir = corpus()
            .join("measure_beer")
            .join(version)
            .join("extracted/statemachines");
        let mut files: Vec<_> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        files.sort();
        out.extend(files);
    }
    assert_eq!(out.len(), 4);
    out
}

#[test]
fn worked_example_compiles_to_the_spec_bytes() {
    let root = compile(&fixture("wait_closed.lf"), "wait_closed.lf");
    let expected = fixture("wait_closed.json");
    assert_eq!(expected.len(), 2197);
    assert_eq!(lf_model::to_json(&root), expected);
}

#[test]
fn franka_json_reads_and_writes_back_byte_for_byte() {
    for path in franka_json() {
        let bytes = std::fs::read(&path).unwrap();
        let root = lf_model::from_json(&bytes).unwrap();
        assert_eq!(
            lf_model::to_json(&root).as_bytes(),
            bytes.as_slice(),
            "{path:?}"
        );
    }
}

#[test]
fn franka_json_decompiles_and_compiles_back_to_an_equal_value() {
    for path in franka_json() {
        let bytes = std::fs::read(&path).unwrap();
        let root = lf_model::from_json(&bytes).unwrap();
        let name = path.file_stem().unwrap().to_str().unwrap();
        let source = lf_model::decompile(&root, name).unwrap();
        let again = compile(&source, name);
        assert_eq!(
            value(&lf_model::to_json(&again)),
            value(std::str::from_utf8(&bytes).unwrap()),
            "{path:?}\n{source}"
        );
    }
}

#[test]
fn corpus_sources_are_a_fixed_point_of_compile_decompile() {
    let mut files = Vec::new();
    lf_files(&corpus().join("the_reference_platform"), &mut files);
    assert_eq!(files.len(), 11, "{files:?}");
    for path in files {
        let source = std::fs::read_to_string(&path).unwrap();
        let name = path.file_stem().unwrap().to_str().unwrap();
        let first = compile(&source, name);
        let decompiled = lf_model::decompile(&first, name).unwrap();
        let second = compile(&decompiled, name);
        assert_eq!(
            value(&lf_model::to_json(&first)),
            value(&lf_model::to_json(&second)),
            "{path:?}\n{decompiled}"
        );
        let again = lf_model::decompile(&second, name).unwrap();
        assert_eq!(again, decompiled, "{path:?}");
    }
}

fn snapshot_all(files: Vec<PathBuf>, prefix: &str) {
    for path in files {
        let source = std::fs::read_to_string(&path).unwrap();
        let name = path.file_stem().unwrap().to_str().unwrap();
        let root = compile(&source, name);
        let json = value(&lf_model::to_json(&root));
        let mut settings = insta::Settings::clone_current();
        settings.set_snapshot_suffix(format!("{prefix}{name}"));
        settings.set_prepend_module_to_snapshot(false);
        settings.bind(|| insta::assert_json_snapshot!("compiled", json));
    }
}

#[test]
fn corpus_json_snapshots() {
    let mut files = Vec::new();
    lf_files(&corpus().join("the_reference_platform"), &mut files);
    snapshot_all(files, "corpus__");
}

#[test]
fn example_json_snapshots() {
    let mut files = Vec::new();
    lf_files(&examples(), &mut files);
    snapshot_all(files, "example__");
}

#[test]
fn lfc_output_decompiles_and_compiles_back_to_the_same_bytes() {
    let mut files = Vec::new();
    lf_files(&corpus().join("the_reference_platform"), &mut files);
    lf_files(&examples(), &mut files);
    files.push(PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/wait_closed.lf"
    )));
    for path in files {
        let source = std::fs::read_to_string(&path).unwrap();
        let name = path.file_stem().unwrap().to_str().unwrap();
        let json = lf_model::to_json(&compile(&source, name));
        let root = lf_model::from_json(json.as_bytes()).unwrap();
        let decompiled = lf_model::decompile(&root, name).unwrap();
        let again = lf_model::to_json(&compile(&decompiled, name));
        assert_eq!(again, json, "{path:?}\n{decompiled}");
    }
}
