//! Answers follow what the client declared at `initialize`: snippets (`insertTextFormat: 2`)
//! only with `completionItem.snippetSupport`, Markdown hovers only with `markdown` in
//! `hover.contentFormat`. The hand-written capability sets test each switch alone; the captured
//! `initialize` params of real clients (`tests/lsp/fixtures/client_capabilities/`, see its README)
//! are replayed and every answer is checked against what that client declared.

mod support;

use serde_json::{json, Value};
use std::path::Path;
use support::*;

const TEXT: &str = "m {\n  \n  --> work { port done true }\n}\n";

/// Completion at an element start (where snippets are offered) and a hover on `work`.
fn answers(capabilities: Value) -> (Vec<Value>, Value) {
    let dir = temp_dir(&format!("caps-{}", capabilities.to_string().len()));
    write_files(&dir, &[("m.lf", TEXT)]);
    let mut client = Client::start_with_capabilities(Some(&dir), capabilities, Value::Null);
    let file = uri(&dir.join("m.lf"));
    client.open(&file, 1, TEXT);
    let items = client.call(
        "textDocument/completion",
        text_document_position(&file, json!({ "line": 1, "character": 2 })),
    );
    let hover = client.call(
        "textDocument/hover",
        text_document_position(&file, json!({ "line": 2, "character": 7 })),
    );
    client.shutdown();
    (items.as_array().cloned().unwrap_or_default(), hover)
}

#[test]
fn a_client_without_snippets_or_markdown_gets_plain_text() {
    let (items, hover) = answers(json!({}));
    let port = items
        .iter()
        .find(|i| i["label"] == "port")
        .expect("port offered");
    assert_eq!(port["insertText"], "port name condition", "{port}");
    for item in &items {
        assert!(
            item.get("insertTextFormat").is_none_or(|f| f == 1),
            "{item}"
        );
        assert!(
            !item["insertText"].as_str().unwrap_or("").contains("${"),
            "{item}"
        );
    }
    assert_eq!(hover["contents"]["kind"], "plaintext", "{hover}");
    let value = hover["contents"]["value"].as_str().unwrap();
    assert!(value.starts_with("state work in m"), "{value}");
    assert!(!value.contains('`') && !value.contains("**"), "{value}");
}

#[test]
fn snippet_support_without_markdown() {
    let (items, hover) = answers(json!({
        "textDocument": { "completion": { "completionItem": { "snippetSupport": true } } }
    }));
    let port = items
        .iter()
        .find(|i| i["label"] == "port")
        .expect("port offered");
    assert_eq!(port["insertTextFormat"], 2, "{port}");
    assert_eq!(port["insertText"], "port ${1:name} ${2:condition}");
    assert_eq!(hover["contents"]["kind"], "plaintext", "{hover}");
}

#[test]
fn markdown_without_snippet_support() {
    let (items, hover) = answers(json!({
        "textDocument": {
            "completion": { "completionItem": { "snippetSupport": false } },
            "hover": { "contentFormat": ["markdown", "plaintext"] }
        }
    }));
    assert!(items
        .iter()
        .all(|i| i.get("insertTextFormat").is_none_or(|f| f == 1)));
    assert_eq!(hover["contents"]["kind"], "markdown", "{hover}");
    assert!(hover["contents"]["value"]
        .as_str()
        .unwrap()
        .starts_with("**state** `work`"));
}

const CAPTURED: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/lsp/fixtures/client_capabilities"
);

const MACHINE: &str = "m {\n  port done child(\"work\").port(\"dnoe\")\n  --> work {\n    port done true\n    \n    entry @{\n      print(\"hi\")\n    }@\n  }\n}\n";

/// `value` at a JSON pointer, `Null` if absent.
fn at<'a>(value: &'a Value, pointer: &str) -> &'a Value {
    value.pointer(pointer).unwrap_or(&Value::Null)
}

fn declared(value: &Value, pointer: &str) -> bool {
    at(value, pointer) == &Value::Bool(true)
}

/// The numbers of a `valueSet`, or LSP's default when the client sent none.
fn value_set(value: &Value, pointer: &str, default: std::ops::RangeInclusive<i64>) -> Vec<i64> {
    match at(value, pointer).as_array() {
        Some(set) => set.iter().filter_map(Value::as_i64).collect(),
        None => default.collect(),
    }
}

fn strings(value: &Value, pointer: &str) -> Vec<String> {
    at(value, pointer)
        .as_array()
        .map(|a| {
            a.iter()
                .filter_map(|v| v.as_str().map(str::to_string))
                .collect()
        })
        .unwrap_or_default()
}

/// A markup answer's kind must be one the client lists (plaintext when it lists none).
fn check_markup(client: &str, what: &str, content: &Value, formats: &[String]) {
    if let Some(kind) = content.get("kind").and_then(Value::as_str) {
        let allowed = kind == "plaintext" || formats.iter().any(|f| f == kind);
        assert!(
            allowed,
            "{client}: {what} is {kind}, client reads {formats:?}"
        );
    }
}

/// Replays one captured `initialize` and checks each answer against its capabilities.
fn check_client(name: &str) {
    let params: Value = serde_json::from_str(
        &std::fs::read_to_string(Path::new(CAPTURED).join(name)).expect("captured params"),
    )
    .expect("captured params are JSON");
    let caps = params["capabilities"].clone();
    assert!(caps.is_object(), "{name}: no capabilities");
    let dir = temp_dir(&format!("captured-{}", name.replace('.', "-")));
    write_files(&dir, &[("m.lf", MACHINE)]);
    let mut client = Client::start_with_capabilities(
        Some(&dir),
        caps.clone(),
        params
            .get("initializationOptions")
            .cloned()
            .unwrap_or(Value::Null),
    );
    let result = client.initialize_result.clone();
    let server = &result["capabilities"];
    let text_caps = &caps["textDocument"];

    // Position encoding: one the client offered, else UTF-16.
    let offered = strings(&caps, "/general/positionEncodings");
    let encoding = server["positionEncoding"].as_str().unwrap_or("utf-16");
    assert!(
        offered.iter().any(|e| e == encoding) || (offered.is_empty() && encoding == "utf-16"),
        "{name}: encoding {encoding}, offered {offered:?}"
    );
    // `prepareProvider` only for a client with `prepareSupport`.
    if server["renameProvider"].get("prepareProvider") == Some(&Value::Bool(true)) {
        assert!(
            declared(&caps, "/textDocument/rename/prepareSupport"),
            "{name}: prepareProvider"
        );
    }

    let file = uri(&dir.join("m.lf"));
    client.open(&file, 1, MACHINE);

    // Diagnostics: only the optional fields the client reads.
    let diagnostics = client.diagnostics(&file, Some(1));
    assert!(
        diagnostics.iter().any(|d| d["code"] == "LF1011"),
        "{name}: {diagnostics:?}"
    );
    for d in &diagnostics {
        for (field, pointer) in [
            (
                "relatedInformation",
                "/textDocument/publishDiagnostics/relatedInformation",
            ),
            (
                "codeDescription",
                "/textDocument/publishDiagnostics/codeDescriptionSupport",
            ),
            ("data", "/textDocument/publishDiagnostics/dataSupport"),
        ] {
            assert!(
                d.get(field).is_none() || declared(&caps, pointer),
                "{name}: {field} in {d}"
            );
        }
        if let Some(tags) = d.get("tags").and_then(Value::as_array) {
            // No fallback: a client that declares no tag set accepts no tags.
            #[allow(clippy::reversed_empty_ranges)]
            let set = value_set(
                &caps,
                "/textDocument/publishDiagnostics/tagSupport/valueSet",
                0..=-1,
            );
            assert!(
                tags.iter()
                    .all(|t| t.as_i64().is_some_and(|t| set.contains(&t))),
                "{name}: {d}"
            );
        }
    }

    // Completion at the blank line of `work`'s body.
    let items = client.call(
        "textDocument/completion",
        text_document_position(&file, json!({ "line": 4, "character": 4 })),
    );
    let items = items
        .get("items")
        .unwrap_or(&items)
        .as_array()
        .cloned()
        .unwrap_or_default();
    assert!(!items.is_empty(), "{name}: no completion");
    let kinds = value_set(text_caps, "/completion/completionItemKind/valueSet", 1..=18);
    let doc_formats = strings(text_caps, "/completion/completionItem/documentationFormat");
    let snippets = declared(text_caps, "/completion/completionItem/snippetSupport");
    for item in &items {
        let format = item["insertTextFormat"].as_i64().unwrap_or(1);
        assert!(
            format == 1 || snippets,
            "{name}: snippet without snippetSupport: {item}"
        );
        if !snippets {
            let inserted = item["insertText"]
                .as_str()
                .or(item["textEdit"]["newText"].as_str());
            assert!(!inserted.unwrap_or("").contains("${"), "{name}: {item}");
        }
        if let Some(kind) = item["kind"].as_i64() {
            assert!(
                kinds.contains(&kind),
                "{name}: kind {kind} not in {kinds:?}"
            );
        }
        check_markup(
            name,
            "completion documentation",
            &item["documentation"],
            &doc_formats,
        );
        assert!(
            item.get("tags").is_none()
                || !at(text_caps, "/completion/completionItem/tagSupport").is_null(),
            "{name}: tags in {item}"
        );
        assert!(
            item.get("labelDetails").is_none()
                || declared(text_caps, "/completion/completionItem/labelDetailsSupport"),
            "{name}: labelDetails in {item}"
        );
        assert!(
            item["textEdit"].get("insert").is_none()
                || declared(text_caps, "/completion/completionItem/insertReplaceSupport"),
            "{name}: InsertReplaceEdit in {item}"
        );
    }

    // Hover on `work` (line 2).
    let hover = client.call(
        "textDocument/hover",
        text_document_position(&file, json!({ "line": 2, "character": 7 })),
    );
    assert!(!hover.is_null(), "{name}: no hover");
    check_markup(
        name,
        "hover",
        &hover["contents"],
        &strings(text_caps, "/hover/contentFormat"),
    );

    // Signature help, if the server offers it, inside `child(`.
    if !server["signatureHelpProvider"].is_null() {
        let help = client.call(
            "textDocument/signatureHelp",
            text_document_position(&file, json!({ "line": 1, "character": 18 })),
        );
        let formats = strings(
            text_caps,
            "/signatureHelp/signatureInformation/documentationFormat",
        );
        for signature in help["signatures"].as_array().into_iter().flatten() {
            check_markup(
                name,
                "signature documentation",
                &signature["documentation"],
                &formats,
            );
        }
    }

    // Document symbols: hierarchical only if declared; kinds from the client's set.
    let symbols = client.call(
        "textDocument/documentSymbol",
        json!({ "textDocument": { "uri": file } }),
    );
    let symbols = symbols.as_array().cloned().unwrap_or_default();
    assert!(!symbols.is_empty(), "{name}: no symbols");
    let symbol_kinds = value_set(text_caps, "/documentSymbol/symbolKind/valueSet", 1..=18);
    let mut stack = symbols.clone();
    while let Some(symbol) = stack.pop() {
        if symbol.get("selectionRange").is_some() {
            assert!(
                declared(
                    text_caps,
                    "/documentSymbol/hierarchicalDocumentSymbolSupport"
                ),
                "{name}: DocumentSymbol to a client without hierarchical support"
            );
        }
        let kind = symbol["kind"].as_i64().unwrap_or(0);
        assert!(symbol_kinds.contains(&kind), "{name}: symbol kind {kind}");
        assert!(
            symbol.get("tags").is_none() || !at(text_caps, "/documentSymbol/tagSupport").is_null()
        );
        stack.extend(symbol["children"].as_array().cloned().unwrap_or_default());
    }

    // Semantic tokens, for a client that asks for them: relative format, and no token across a
    // line end unless `multilineTokenSupport`.
    if text_caps.get("semanticTokens").is_some() {
        let formats = strings(text_caps, "/semanticTokens/formats");
        assert!(
            formats.iter().any(|f| f == "relative"),
            "{name}: formats {formats:?}"
        );
        let tokens = client.call(
            "textDocument/semanticTokens/full",
            json!({ "textDocument": { "uri": file } }),
        );
        let data: Vec<u64> = tokens["data"]
            .as_array()
            .expect("data")
            .iter()
            .filter_map(Value::as_u64)
            .collect();
        assert!(
            !data.is_empty() && data.len().is_multiple_of(5),
            "{name}: {tokens}"
        );
        let legend = server["semanticTokensProvider"]["legend"]["tokenTypes"]
            .as_array()
            .map_or(0, Vec::len);
        let lines: Vec<&str> = MACHINE.lines().collect();
        let (mut line, mut start) = (0u64, 0u64);
        for token in data.chunks(5) {
            line += token[0];
            start = if token[0] == 0 {
                start + token[1]
            } else {
                token[1]
            };
            assert!(
                (token[3] as usize) < legend,
                "{name}: token type {}",
                token[3]
            );
            if !declared(text_caps, "/semanticTokens/multilineTokenSupport") {
                let length = lines
                    .get(line as usize)
                    .map_or(0, |l| l.encode_utf16().count() as u64);
                assert!(
                    start + token[2] <= length,
                    "{name}: token crosses line {line}"
                );
            }
        }
    }

    // Code actions for the LF1011 diagnostic (a "did you mean" fix).
    let lf1011: Vec<Value> = diagnostics
        .iter()
        .filter(|d| d["code"] == "LF1011")
        .cloned()
        .collect();
    let actions = client.call(
        "textDocument/codeAction",
        json!({
            "textDocument": { "uri": file },
            "range": lf1011[0]["range"],
            "context": { "diagnostics": lf1011 },
        }),
    );
    let actions = actions.as_array().cloned().unwrap_or_default();
    assert!(!actions.is_empty(), "{name}: no quick fix");
    let literals = !at(text_caps, "/codeAction/codeActionLiteralSupport").is_null();
    let action_kinds = strings(
        text_caps,
        "/codeAction/codeActionLiteralSupport/codeActionKind/valueSet",
    );
    for action in &actions {
        if !literals {
            assert!(
                action["command"].is_string(),
                "{name}: CodeAction literal: {action}"
            );
            continue;
        }
        if let Some(kind) = action["kind"].as_str() {
            assert!(
                action_kinds
                    .iter()
                    .any(|k| kind == k || kind.starts_with(&format!("{k}."))),
                "{name}: kind {kind} not in {action_kinds:?}"
            );
        }
        assert!(
            action.get("isPreferred").is_none()
                || declared(text_caps, "/codeAction/isPreferredSupport"),
            "{name}: isPreferred without isPreferredSupport: {action}"
        );
        assert!(
            action.get("disabled").is_none() || declared(text_caps, "/codeAction/disabledSupport")
        );
        assert!(
            action["edit"].get("documentChanges").is_none()
                || declared(&caps, "/workspace/workspaceEdit/documentChanges"),
            "{name}: documentChanges in {action}"
        );
    }

    // Folding: whole lines only when the client says so.
    let ranges = client.call(
        "textDocument/foldingRange",
        json!({ "textDocument": { "uri": file } }),
    );
    let ranges = ranges.as_array().cloned().unwrap_or_default();
    assert!(!ranges.is_empty(), "{name}: no folding ranges");
    let folding_kinds = strings(text_caps, "/foldingRange/foldingRangeKind/valueSet");
    for range in &ranges {
        if declared(text_caps, "/foldingRange/lineFoldingOnly") {
            assert!(
                range.get("startCharacter").is_none() && range.get("endCharacter").is_none(),
                "{name}: {range}"
            );
        }
        if let (Some(kind), false) = (range["kind"].as_str(), folding_kinds.is_empty()) {
            assert!(
                folding_kinds.iter().any(|k| k == kind),
                "{name}: folding kind {kind}"
            );
        }
    }

    // Rename `work`: plain `changes` unless `documentChanges` is declared.
    let edit = client.call(
        "textDocument/rename",
        json!({
            "textDocument": { "uri": file },
            "position": { "line": 2, "character": 7 },
            "newName": "job",
        }),
    );
    assert!(
        edit.get("changes").is_some() || edit.get("documentChanges").is_some(),
        "{name}: {edit}"
    );
    assert!(
        edit.get("documentChanges").is_none()
            || declared(&caps, "/workspace/workspaceEdit/documentChanges")
    );
    assert!(
        edit.get("changeAnnotations").is_none()
            || declared(
                &caps,
                "/workspace/workspaceEdit/changeAnnotationSupport/groupsOnLabel"
            )
    );

    assert!(client.shutdown().success(), "{name}: shutdown");
    std::fs::remove_dir_all(&dir).expect("clean up");
}

#[test]
fn vscode_1_100_3_as_captured() {
    check_client("vscode-1.100.3.json");
}

#[test]
fn neovim_0_7_2_as_captured() {
    check_client("neovim-0.7.2.json");
}

#[test]
fn neovim_0_12_dev_as_captured() {
    check_client("neovim-0.12.0-dev-fbb1caf.json");
}

#[test]
fn every_captured_client_is_tested() {
    let mut captured: Vec<String> = std::fs::read_dir(CAPTURED)
        .expect("fixtures")
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.ends_with(".json"))
        .collect();
    captured.sort();
    let source = include_str!("lsp_client_capabilities.rs");
    for name in captured {
        assert!(
            source.contains(&format!("check_client(\"{name}\")")),
            "{name} is not replayed"
        );
    }
}
