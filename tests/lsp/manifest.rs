//! Manifest problems over LSP: a bundle's broken `manifest.json` is a diagnostic in the editor,
//! published at start-up and again when the file changes on disk.

mod support;

use serde_json::json;
use support::*;

const MACHINE: &str = "tool {\n  --> a { port done true }\n}\n";

#[test]
fn a_broken_manifest_is_published_and_cleared_when_fixed() {
    let dir = temp_dir("manifest");
    write_files(
        &dir,
        &[
            (
                "tools/manifest.json",
                "{ \"name\": \"tools\", \"version\": \n",
            ),
            ("tools/sources/tool.lf", MACHINE),
        ],
    );
    let mut client = Client::start(Some(&dir), &["utf-16"]);
    let manifest = uri(&dir.join("tools/manifest.json"));
    let diagnostics = client.diagnostics(&manifest, None);
    assert_eq!(diagnostics.len(), 1, "{diagnostics:?}");
    assert_eq!(diagnostics[0]["code"], "LF5002", "{diagnostics:?}");
    assert_eq!(diagnostics[0]["severity"], 1);
    // serde_json reports the end of input: line 2 (0-based 1), where the value is missing.
    assert_eq!(
        diagnostics[0]["range"]["start"]["line"], 1,
        "{diagnostics:?}"
    );

    std::fs::write(
        dir.join("tools/manifest.json"),
        "{ \"name\": \"tools\", \"version\": \"1.0.0\" }\n",
    )
    .unwrap();
    client.notify(
        "workspace/didChangeWatchedFiles",
        json!({ "changes": [{ "uri": manifest, "type": 2 }] }),
    );
    let diagnostics = client.diagnostics(&manifest, None);
    assert!(diagnostics.is_empty(), "fixed manifest: {diagnostics:?}");

    std::fs::write(
        dir.join("tools/manifest.json"),
        "{ \"name\": \"tools\", \"version\": \"one\" }\n",
    )
    .unwrap();
    client.notify(
        "workspace/didChangeWatchedFiles",
        json!({ "changes": [{ "uri": manifest, "type": 2 }] }),
    );
    let diagnostics = client.diagnostics(&manifest, None);
    assert_eq!(diagnostics.len(), 1, "{diagnostics:?}");
    let text = "{ \"name\": \"tools\", \"version\": \"one\" }\n";
    let at = text.find("\"one\"").unwrap();
    assert_eq!(
        diagnostics[0]["range"]["start"],
        json!({ "line": 0, "character": at })
    );
    assert!(client.shutdown().success());
}
