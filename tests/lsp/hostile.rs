//! Every request the server advertises, with hostile positions and ranges (past the end, inside
//! a surrogate pair, inverted, u32::MAX), on documents full of CJK, emoji and syntax errors: each
//! gets an answer (a result or an error, never a handler's panic) and the server keeps serving.

mod support;

use serde_json::{json, Value};
use support::*;

const DOCUMENTS: &[&str] = &[
    "app {\n  port done child(\"日本\").port(\"🤖\")\n  --> 日本 { port 🤖 true -> }\n  entry @{ x = \"👩‍🔧\" }@\n}\n",
    "app {\n  port done child(\"",
    "",
    "\u{feff}-- only a comment 🤖\r\n",
    "app { a <- ",
    "app {\n  parameterType { { port p resultType { [3]float x; } } y; }\n  --> a <- parameter.y { port p }\n}\n",
];

fn positions() -> Vec<Value> {
    let mut out = Vec::new();
    for line in [0u64, 1, 2, 3, 1000, u32::MAX as u64] {
        for character in [0u64, 1, 5, 13, 14, 200, u32::MAX as u64] {
            out.push(json!({ "line": line, "character": character }));
        }
    }
    out
}

fn requests(uri: &str, at: &Value, other: &Value) -> Vec<(&'static str, Value)> {
    let doc = json!({ "uri": uri });
    let range = json!({ "start": at, "end": other });
    vec![
        (
            "textDocument/hover",
            json!({ "textDocument": doc, "position": at }),
        ),
        (
            "textDocument/definition",
            json!({ "textDocument": doc, "position": at }),
        ),
        (
            "textDocument/references",
            json!({ "textDocument": doc, "position": at, "context": { "includeDeclaration": true } }),
        ),
        (
            "textDocument/documentHighlight",
            json!({ "textDocument": doc, "position": at }),
        ),
        (
            "textDocument/prepareRename",
            json!({ "textDocument": doc, "position": at }),
        ),
        (
            "textDocument/rename",
            json!({ "textDocument": doc, "position": at, "newName": "ロボ" }),
        ),
        (
            "textDocument/completion",
            json!({ "textDocument": doc, "position": at }),
        ),
        (
            "textDocument/codeAction",
            json!({ "textDocument": doc, "range": range, "context": { "diagnostics": [] } }),
        ),
        (
            "textDocument/semanticTokens/range",
            json!({ "textDocument": doc, "range": range }),
        ),
    ]
}

#[test]
fn hostile_positions_in_every_request_get_answers_and_the_server_keeps_serving() {
    for encoding in ["utf-8", "utf-16"] {
        let mut client = Client::start(None, &[encoding]);
        for (n, text) in DOCUMENTS.iter().enumerate() {
            let uri = format!("file:///virtual/hostile{n}.lf");
            client.open(&uri, 1, text);
            let doc = json!({ "uri": uri });
            for method in [
                "textDocument/documentSymbol",
                "textDocument/foldingRange",
                "textDocument/semanticTokens/full",
            ] {
                let response = client.request(method, json!({ "textDocument": doc }));
                assert!(response.get("id").is_some(), "{method}: {response}");
            }
            let response = client.request(
                "textDocument/formatting",
                json!({ "textDocument": doc, "options": { "tabSize": 2, "insertSpaces": true } }),
            );
            assert!(response.get("id").is_some(), "{response}");
            let response =
                client.request("lfc/stateMachineDiagram", json!({ "textDocument": doc }));
            assert!(response.get("id").is_some(), "{response}");
            let positions = positions();
            for (i, at) in positions.iter().enumerate() {
                let other = &positions[(i * 7 + 3) % positions.len()];
                for (method, params) in requests(&uri, at, other) {
                    let response = client.request(method, params);
                    assert!(
                        response.get("result").is_some() || response.get("error").is_some(),
                        "{method} at {at}: {response}"
                    );
                    // A handler that panicked answers "analysis failed: … panicked".
                    let message = response["error"]["message"].as_str().unwrap_or("");
                    assert!(
                        !message.contains("panicked"),
                        "{method} at {at}: {response}"
                    );
                }
            }
            // A ranged edit with hostile positions, then the document still answers.
            client.notify(
                "textDocument/didChange",
                json!({
                    "textDocument": { "uri": uri, "version": 2 },
                    "contentChanges": [
                        { "range": { "start": { "line": u32::MAX, "character": 3 }, "end": { "line": 0, "character": 1 } }, "text": "🤖" },
                    ],
                }),
            );
            client.diagnostics(&uri, Some(2));
        }
        let response = client.request("workspace/symbol", json!({ "query": "日本" }));
        assert!(response.get("result").is_some(), "{response}");
        assert!(client.shutdown().success(), "clean exit after {encoding}");
    }
}
