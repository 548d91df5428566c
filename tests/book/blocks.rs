//! Every `lf` block is checked by the real `lfc check`; every `toml,world` and `toml,test`
//! block is read by lf-run's world and test readers.

use crate::pages;
use std::collections::BTreeSet;
use std::path::Path;
use std::process::Command;

/// The codes `lfc check` reports for `text` saved as `name` in a fresh folder.
fn check(name: &str, text: &str) -> Result<BTreeSet<String>, String> {
    let dir = tempfile::tempdir().expect("a scratch folder");
    let file = dir.path().join(name);
    std::fs::write(&file, text).expect("write the block");
    let output = Command::new(env!("CARGO_BIN_EXE_lfc-under-test"))
        .args(["check", "--format", "json"])
        .arg(&file)
        .env("NO_COLOR", "1")
        .env_remove("LFC_LIB_PATH")
        .output()
        .expect("lfc runs");
    let report: serde_json::Value = serde_json::from_slice(&output.stdout).map_err(|e| {
        format!(
            "no JSON report ({e}): {}",
            String::from_utf8_lossy(&output.stderr)
        )
    })?;
    Ok(report["diagnostics"]
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(|d| d["code"].as_str().map(str::to_string))
        .collect())
}

/// A root's name (the first word of its first non-comment line) names the file, as `lfc check`
/// wants (LF1001).
fn file_name(text: &str) -> String {
    let first = text
        .lines()
        .map(str::trim)
        .find(|l| !l.is_empty() && !l.starts_with("--"))
        .unwrap_or("");
    let name: String = first
        .chars()
        .take_while(|c| c.is_alphanumeric() || *c == '_')
        .collect();
    format!("{}.lf", if name.is_empty() { "block" } else { &name })
}

#[test]
fn every_lf_block_shows_exactly_its_codes() {
    let mut failures = Vec::new();
    let mut checked = 0;
    for page in pages::all() {
        for block in pages::blocks(&page).iter().filter(|b| b.language() == "lf") {
            checked += 1;
            let want: BTreeSet<String> = block
                .attribute("codes")
                .map(|codes| codes.split_whitespace().map(str::to_string).collect())
                .unwrap_or_default();
            let name = block
                .attribute("file")
                .map(str::to_string)
                .unwrap_or_else(|| file_name(&block.text));
            match check(&name, &block.text) {
                Ok(got) if got == want => {}
                Ok(got) => failures.push(format!(
                    "{}: `lfc check` shows {got:?}, the block says {want:?}",
                    page.at(block.line)
                )),
                Err(error) => failures.push(format!("{}: {error}", page.at(block.line))),
            }
        }
    }
    assert!(checked >= 8, "only {checked} lf blocks found");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn every_world_and_test_block_is_read() {
    let mut failures = Vec::new();
    let mut checked = 0;
    for page in pages::all() {
        // Paths in a block (a test's `world`, descriptors) are relative to the tutorial's files.
        let base = Path::new(pages::BOOK).join("tutorial/pick_up/tests/block.toml");
        for block in pages::blocks(&page) {
            if block.language() != "toml" {
                continue;
            }
            let words = block.words();
            let result = if words.contains(&"world") {
                lf_run::World::parse(&base, &block.text).map(|_| ())
            } else if words.contains(&"test") {
                lf_run::testing::parse_file(&base, &block.text).map(|_| ())
            } else {
                continue;
            };
            checked += 1;
            if let Err(error) = result {
                failures.push(format!("{}: {error}", page.at(block.line)));
            }
        }
    }
    assert!(checked >= 2, "only {checked} world/test blocks found");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
