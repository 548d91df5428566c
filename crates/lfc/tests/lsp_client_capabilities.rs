//! Answers follow what the client declared at `initialize`: snippets (`insertTextFormat: 2`)
//! only with `completionItem.snippetSupport`, Markdown hovers only with `markdown` in
//! `hover.contentFormat`.

mod lsp_support;

use lsp_support::*;
use serde_json::{json, Value};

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
