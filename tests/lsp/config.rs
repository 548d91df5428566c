//! `lfc.toml` over LSP: its `[lints]` severities apply to what the server publishes, a change on
//! disk re-publishes every file with the new severities, and an unreadable `lfc.toml` is an error
//! on that file while the workspace is still checked (with the default severities).

mod support;

use serde_json::{json, Value};
use support::*;

const MACHINE: &str = "tool {\n  --> a { port done \"yes\" }\n}\n";

fn severities_of(diagnostics: &[Value], code: &str) -> Vec<i64> {
    diagnostics
        .iter()
        .filter(|d| d["code"] == code)
        .filter_map(|d| d["severity"].as_i64())
        .collect()
}

#[test]
fn lint_levels_follow_lfc_toml_as_it_changes_on_disk() {
    let dir = temp_dir("config");
    write_files(
        &dir,
        &[
            ("lfc.toml", "[lints]\nLF2017 = \"deny\"\n"),
            ("tools/manifest.json", "{ \"version\": \"1.0\" }\n"),
            ("tools/sources/tool.lf", MACHINE),
        ],
    );
    let mut client = Client::start(Some(&dir), &["utf-16"]);
    let file = uri(&dir.join("tools/sources/tool.lf"));
    let config = uri(&dir.join("lfc.toml"));
    client.open(&file, 1, MACHINE);
    // LF2017 ("condition is always true") is a hint by default; lfc.toml makes it an error.
    let diagnostics = client.diagnostics(&file, Some(1));
    assert_eq!(
        severities_of(&diagnostics, "LF2017"),
        vec![1],
        "{diagnostics:?}"
    );

    let changed = |client: &mut Client| {
        client.notify(
            "workspace/didChangeWatchedFiles",
            json!({ "changes": [{ "uri": config, "type": 2 }] }),
        );
    };
    std::fs::write(dir.join("lfc.toml"), "[lints]\nLF2017 = \"allow\"\n").unwrap();
    changed(&mut client);
    let diagnostics = client.diagnostics(&file, Some(1));
    assert!(
        severities_of(&diagnostics, "LF2017").is_empty(),
        "{diagnostics:?}"
    );
    assert!(client.diagnostics(&config, None).is_empty());

    // A code lfc does not know: an error on lfc.toml, and the defaults everywhere else.
    std::fs::write(dir.join("lfc.toml"), "[lints]\nLF9999 = \"allow\"\n").unwrap();
    changed(&mut client);
    let problems = client.diagnostics(&config, None);
    assert_eq!(problems.len(), 1, "{problems:?}");
    assert_eq!(problems[0]["severity"], 1);
    let message = problems[0]["message"].as_str().unwrap();
    assert!(message.contains("LF9999"), "{message}");
    assert!(message.contains("default severities"), "{message}");
    let diagnostics = client.diagnostics(&file, Some(1));
    assert_eq!(
        severities_of(&diagnostics, "LF2017"),
        vec![4],
        "{diagnostics:?}"
    );

    // Fixed: the problem is cleared and the new level applies.
    std::fs::write(dir.join("lfc.toml"), "[lints]\nLF2017 = \"warn\"\n").unwrap();
    changed(&mut client);
    assert!(client.diagnostics(&config, None).is_empty());
    let diagnostics = client.diagnostics(&file, Some(1));
    assert_eq!(
        severities_of(&diagnostics, "LF2017"),
        vec![2],
        "{diagnostics:?}"
    );
    assert!(client.shutdown().success());
}

#[test]
fn an_unreadable_lfc_toml_at_start_up_is_reported_and_the_workspace_still_checked() {
    let dir = temp_dir("config-broken");
    write_files(
        &dir,
        &[
            ("lfc.toml", "[lints\n"),
            ("tools/manifest.json", "{ \"version\": \"1.0\" }\n"),
            (
                "tools/sources/tool.lf",
                "tool {\n  --> a { port done true -> nowhere }\n}\n",
            ),
        ],
    );
    let mut client = Client::start(Some(&dir), &["utf-8"]);
    let problems = client.diagnostics(&uri(&dir.join("lfc.toml")), None);
    assert_eq!(problems.len(), 1, "{problems:?}");
    // The workspace file is still checked: the unknown sibling is reported from disk.
    let diagnostics = client.diagnostics(&uri(&dir.join("tools/sources/tool.lf")), None);
    assert!(
        diagnostics
            .iter()
            .any(|d| d["severity"] == 1 && d["code"] != Value::Null),
        "{diagnostics:?}"
    );
    assert!(client.shutdown().success());
}
