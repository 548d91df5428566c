//! Decompile output, one snapshot per machine: Franka's JSON and lfc's JSON of the corpus
//! sources, the examples and the spec's worked example. (Round trips: `compile.rs`.)

use std::path::{Path, PathBuf};

const CORPUS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/corpus");
const EXAMPLES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples");

fn files(dir: &Path, extension: &str, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut entries: Vec<_> = entries.map(|e| e.unwrap().path()).collect();
    entries.sort();
    for path in entries {
        if path.is_dir() {
            files(&path, extension, out);
        } else if path.extension().is_some_and(|e| e == extension) {
            out.push(path);
        }
    }
}

fn snapshot(name: &str, suffix: &str, source: String) {
    let mut settings = insta::Settings::clone_current();
    settings.set_snapshot_suffix(suffix);
    settings.set_prepend_module_to_snapshot(false);
    settings.bind(|| insta::assert_snapshot!(format!("decompiled_{name}"), source));
}

#[test]
fn franka_json_decompiles() {
    let mut paths = Vec::new();
    for version in ["5.2.0", "5.3.0"] {
        let dir = Path::new(CORPUS).join("measure_beer").join(version);
        files(&dir.join("extracted/statemachines"), "json", &mut paths);
    }
    assert_eq!(paths.len(), 4);
    for path in paths {
        let version = path.ancestors().nth(3).unwrap().file_name().unwrap();
        let name = path.file_stem().unwrap().to_str().unwrap();
        let root = lf_model::from_json(&std::fs::read(&path).unwrap()).unwrap();
        let source = lf_model::decompile(&root, name).unwrap();
        snapshot(
            name,
            &format!("franka_{}", version.to_string_lossy()),
            source,
        );
    }
}

#[test]
fn lfc_json_decompiles() {
    let mut paths = Vec::new();
    files(
        &Path::new(CORPUS).join("the_reference_platform"),
        "lf",
        &mut paths,
    );
    files(Path::new(EXAMPLES), "lf", &mut paths);
    paths.push(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/wait_closed.lf"));
    assert!(paths.len() >= 16, "{paths:?}");
    for path in paths {
        let text = std::fs::read_to_string(&path).unwrap();
        let name = path.file_stem().unwrap().to_str().unwrap();
        let parse = lf_syntax::parse(&text);
        let root = lf_model::lower(&parse.file, &text).unwrap();
        let json = lf_model::to_json(&root);
        let root = lf_model::from_json(json.as_bytes()).unwrap();
        snapshot(name, "lfc", lf_model::decompile(&root, name).unwrap());
    }
}
