//! Embeds the fixture twins of lf-check's tests (`tests/fixtures/GROUP/lfNNNN_*`) for `lfc
//! explain`: the examples it prints are the very files the tests check, so they cannot drift.
//! Generates `$OUT_DIR/explain_examples.rs`: a sorted table `(case, [(relative path, bytes)])`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

fn main() {
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("../lf-check/tests/fixtures");
    println!("cargo::rerun-if-changed={}", fixtures.display());
    let mut cases: Vec<(String, Vec<(String, PathBuf)>)> = Vec::new();
    for group in sorted_entries(&fixtures) {
        let Some(group_name) = file_name(&group) else {
            continue;
        };
        if !group.is_dir() {
            continue;
        }
        println!("cargo::rerun-if-changed={}", group.display());
        for case in sorted_entries(&group) {
            let Some(name) = file_name(&case) else {
                continue;
            };
            if !name.starts_with("lf") {
                continue;
            }
            let (case_name, files) = if case.is_dir() {
                let mut files = Vec::new();
                collect_files(&case, &case, &mut files);
                (name, files)
            } else {
                let stem = name.strip_suffix(".lf").unwrap_or(&name).to_string();
                (stem, vec![(name.clone(), case.clone())])
            };
            cases.push((format!("{group_name}/{case_name}"), files));
        }
    }
    cases.sort();
    let mut out = String::from(
        "/// A fixture: its name and its files (path, bytes).\npub type Fixture = (&'static str, &'static [(&'static str, &'static [u8])]);\npub static EXAMPLES: &[Fixture] = &[\n",
    );
    for (case, files) in &cases {
        let _ = writeln!(out, "    ({case:?}, &[");
        for (relative, path) in files {
            let absolute = path.canonicalize().unwrap_or_else(|_| path.clone());
            let _ = writeln!(
                out,
                "        ({relative:?}, include_bytes!({:?})),",
                absolute.display().to_string()
            );
        }
        out.push_str("    ]),\n");
    }
    out.push_str("];\n");
    let target = PathBuf::from(std::env::var_os("OUT_DIR").expect("OUT_DIR is set by Cargo"))
        .join("explain_examples.rs");
    std::fs::write(target, out).expect("write explain_examples.rs");
}

fn file_name(path: &Path) -> Option<String> {
    path.file_name()?.to_str().map(str::to_string)
}

fn sorted_entries(dir: &Path) -> Vec<PathBuf> {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|entries| entries.filter_map(|e| e.ok().map(|e| e.path())).collect())
        .unwrap_or_default();
    entries.sort();
    entries
}

/// Every file under `dir`, with its path relative to `base` (`/`-separated), sorted.
fn collect_files(base: &Path, dir: &Path, out: &mut Vec<(String, PathBuf)>) {
    for entry in sorted_entries(dir) {
        if entry.is_dir() {
            println!("cargo::rerun-if-changed={}", entry.display());
            collect_files(base, &entry, out);
        } else if let Ok(relative) = entry.strip_prefix(base) {
            let parts: Vec<String> = relative
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .collect();
            out.push((parts.join("/"), entry.clone()));
        }
    }
}
