//! `lfc graph … --coverage coverage.json`: the states and ports of one `.lf` file as a
//! `coverage.json` (written by `lfc test --coverage json`) counted them, for the diagram's
//! overlay. A file the JSON does not describe, or describes with states it no longer has, is
//! an error naming both files: a stale overlay would mark the wrong states.

use anyhow::{anyhow, bail, Context};
use lf_ide::diagram::Coverage;
use lf_syntax::ast;
use serde_json::Value;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// The overlay of `file` (parsed as `ast`) from the coverage JSON at `json_path`.
pub fn load(json_path: &Path, file: &Path, ast: &ast::File) -> anyhow::Result<Coverage> {
    let shown = json_path.display();
    let text = std::fs::read_to_string(json_path)
        .with_context(|| format!("cannot read coverage file `{shown}`"))?;
    let document: Value = serde_json::from_str(&text).map_err(|e| {
        let (line, column) = (e.line(), e.column());
        let cause = e.to_string();
        let cause = cause.trim_end_matches(&format!(" at line {line} column {column}"));
        anyhow!("{shown}:{line}:{column}: not coverage JSON: {cause}")
    })?;
    let version = document.get("version").and_then(Value::as_u64);
    if version != Some(u64::from(super::json::SCHEMA_VERSION)) {
        bail!(
            "{shown}: not a coverage.json of `lfc test --coverage json` (version {}, expected {})",
            version.map_or("missing".into(), |v| v.to_string()),
            super::json::SCHEMA_VERSION
        );
    }
    let files = document
        .get("files")
        .and_then(Value::as_array)
        .ok_or_else(|| anyhow!("{shown}: no `files` list"))?;
    let base = json_path.parent().unwrap_or(Path::new(""));
    let entry = files
        .iter()
        .find(|entry| {
            entry
                .get("file")
                .and_then(Value::as_str)
                .is_some_and(|name| same_file(name, base, file))
        })
        .ok_or_else(|| {
            anyhow!(
                "{shown} has no coverage of `{}` (it covers {}); run `lfc test --coverage json` on the tests that use it",
                file.display(),
                names(files)
            )
        })?;
    let states = state_paths(ast);
    let mut coverage = Coverage::default();
    let items = entry.get("items").and_then(Value::as_array);
    for item in items.into_iter().flatten() {
        let field = |name: &str| item.get(name).and_then(Value::as_str);
        let (Some(kind), Some(state)) = (field("kind"), field("state")) else {
            bail!(
                "{shown}: an item of `{}` without kind or state",
                file.display()
            );
        };
        let count = item.get("count").and_then(Value::as_u64).unwrap_or(0);
        if matches!(kind, "state" | "port") && !states.contains(state) {
            let line = item.get("line").and_then(Value::as_u64).unwrap_or(0);
            bail!(
                "{shown}: state `{state}` (line {line}) is not in `{}`: the file changed since the coverage run; run the tests again",
                file.display()
            );
        }
        match (kind, field("port")) {
            ("state", _) => {
                coverage.states.insert(state.to_string(), count);
            }
            ("port", Some(port)) => {
                *coverage
                    .ports
                    .entry((state.to_string(), port.to_string()))
                    .or_default() += count;
            }
            _ => {}
        }
    }
    Ok(coverage)
}

/// Whether `name` (a path as coverage.json writes it: relative to the folder the tests ran
/// in) is `file`: tried from the working folder and from the coverage file's folder.
fn same_file(name: &str, base: &Path, file: &Path) -> bool {
    let Ok(wanted) = file.canonicalize() else {
        return false;
    };
    let name = Path::new(name);
    let candidates: [PathBuf; 2] = [name.to_path_buf(), base.join(name)];
    candidates
        .iter()
        .any(|candidate| candidate.canonicalize().is_ok_and(|c| c == wanted))
}

fn names(files: &[Value]) -> String {
    let names: Vec<String> = files
        .iter()
        .filter_map(|f| f.get("file").and_then(Value::as_str))
        .map(|f| format!("`{f}`"))
        .collect();
    if names.is_empty() {
        "no files".into()
    } else {
        names.join(", ")
    }
}

/// The dotted path of every state of the file (`root`, `root.child`, …).
fn state_paths(file: &ast::File) -> BTreeSet<String> {
    fn walk(state: &ast::State, path: &mut Vec<String>, out: &mut BTreeSet<String>) {
        path.push(state.name.text.clone());
        out.insert(path.join("."));
        for child in state.children() {
            walk(child, path, out);
        }
        path.pop();
    }
    let mut out = BTreeSet::new();
    if let Some(root) = &file.root {
        walk(root, &mut Vec::new(), &mut out);
    }
    out
}
