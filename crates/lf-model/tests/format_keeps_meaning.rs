//! `lfc fmt` never changes meaning: for every corpus source, syntax fixture, model fixture and
//! example, the compiled JSON before and after formatting is byte-identical.

use std::path::{Path, PathBuf};

fn lf_files(folder: &Path, found: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(folder) else {
        return;
    };
    let mut entries: Vec<PathBuf> = entries.map(|e| e.unwrap().path()).collect();
    entries.sort();
    for path in entries {
        if path.is_dir() {
            lf_files(&path, found);
        } else if path.extension().is_some_and(|ext| ext == "lf") {
            found.push(path);
        }
    }
}

/// The compiled JSON of a file, or `None` when it has syntax errors or cannot be lowered
/// (error fixtures, LF5016 constructs): those are not the formatter's business here.
fn compiled(source: &str) -> Option<String> {
    let parse = lf_syntax::parse(source);
    if parse.has_errors() {
        return None;
    }
    lf_model::lower(&parse.file, source)
        .ok()
        .map(|root| lf_model::to_json(&root))
}

#[test]
fn formatting_never_changes_the_compiled_json() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    lf_files(
        &lf_test_support::corpus("the_reference_platform"),
        &mut files,
    );
    for folder in [
        "../lf-syntax/tests/fixtures",
        "tests/fixtures",
        "../lf-check/tests/fixtures",
        "../../examples",
    ] {
        lf_files(&root.join(folder), &mut files);
    }
    let mut compared = 0;
    for path in &files {
        // Fixtures that are not UTF-8 (LF0001's) have no text to format.
        let Ok(source) = std::fs::read_to_string(path) else {
            continue;
        };
        let Some(before) = compiled(&source) else {
            continue;
        };
        let formatted = lf_syntax::format::format(&source)
            .unwrap_or_else(|error| panic!("{}: {error}", path.display()));
        let after = compiled(&formatted).unwrap_or_else(|| {
            panic!(
                "{}: the formatted file no longer compiles:\n{formatted}",
                path.display()
            )
        });
        assert_eq!(
            before,
            after,
            "{}: formatting changed the compiled JSON",
            path.display()
        );
        compared += 1;
    }
    // 11 corpus sources, 4 examples and the checker fixtures without syntax errors.
    assert!(compared >= 100, "only {compared} files compared");
}
