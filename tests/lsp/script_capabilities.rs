//! Inside Lua scripts, every answer follows what the client declared at `initialize` (issue 14):
//! completion inserts snippets (`insertTextFormat: 2`) only with `snippetSupport` and plain text
//! otherwise; completion documentation, hovers and signature documentation are Markdown only
//! where the client lists `markdown` (`completionItem.documentationFormat`,
//! `hover.contentFormat`, `signatureInformation.documentationFormat`) and plain text otherwise.
//! Each switch is tested alone, and the captured `initialize` params of real clients
//! (`tests/lsp/fixtures/client_capabilities/`) are replayed inside a script.

mod support;

use serde_json::{json, Value};
use std::path::Path;
use support::*;

const GRIP: &str = "grip {
  port done true
  parameterType {
    float width;
  }
  resultType { bool grasped; }
  entry @{
    local w = parameter.width
    pri
    setResult({ grasped = true })
  }@
}
";

/// What one session answered inside the script.
struct Answers {
    /// At `pri` (a name being typed: locals, the robot's functions, the standard library).
    names: Vec<Value>,
    /// Right after `parameter.` (the state's fields).
    fields: Vec<Value>,
    /// On `setResult` and on the field `width` of `parameter.width`.
    hover_builtin: Value,
    hover_field: Value,
    /// Inside `setResult(`.
    signature: Value,
}

fn items(result: Value) -> Vec<Value> {
    result
        .as_array()
        .or_else(|| result["items"].as_array())
        .cloned()
        .unwrap_or_default()
}

fn answers(name: &str, capabilities: Value) -> Answers {
    let dir = temp_dir(&format!("script-caps-{name}"));
    write_files(&dir, &[("grip.lf", GRIP)]);
    let mut client = Client::start_with_capabilities(Some(&dir), capabilities, Value::Null);
    let utf8 = client.initialize_result["capabilities"]["positionEncoding"] == "utf-8";
    let file = uri(&dir.join("grip.lf"));
    client.open(&file, 1, GRIP);
    client.diagnostics(&file, Some(1));
    let mut at = |method: &str, needle: &str, delta: usize| {
        let position = position_of(GRIP, needle, 0, delta, utf8);
        client.call(method, text_document_position(&file, position))
    };
    let names = items(at("textDocument/completion", "pri\n", 3));
    let fields = items(at("textDocument/completion", "parameter.width", 10));
    let hover_builtin = at("textDocument/hover", "setResult", 2);
    let hover_field = at("textDocument/hover", "width\n    pri", 2);
    let signature = at("textDocument/signatureHelp", "setResult(", 10);
    assert!(client.shutdown().success());
    std::fs::remove_dir_all(&dir).expect("clean up");
    Answers {
        names,
        fields,
        hover_builtin,
        hover_field,
        signature,
    }
}

fn find<'a>(items: &'a [Value], label: &str) -> &'a Value {
    items
        .iter()
        .find(|i| i["label"] == label)
        .unwrap_or_else(|| panic!("no {label} in {items:?}"))
}

fn is_snippet(item: &Value) -> bool {
    item["insertTextFormat"] == 2
}

/// A markup value in plain text: the `plaintext` kind and no Markdown marks.
fn assert_plain(what: &str, content: &Value) {
    assert_eq!(content["kind"], "plaintext", "{what}: {content}");
    let value = content["value"].as_str().unwrap_or("");
    assert!(!value.is_empty(), "{what}: empty");
    assert!(
        !value.contains('`') && !value.contains("**"),
        "{what}: {value}"
    );
}

fn assert_markdown(what: &str, content: &Value) {
    assert_eq!(content["kind"], "markdown", "{what}: {content}");
    assert!(
        content["value"].as_str().unwrap_or("").contains('`'),
        "{what}: {content}"
    );
}

/// Details are plain text in LSP, whatever the client reads elsewhere.
fn assert_plain_details(items: &[Value]) {
    for item in items {
        let detail = item["detail"].as_str().unwrap_or("");
        assert!(!detail.contains('`'), "detail with Markdown: {item}");
    }
}

const SNIPPETS: &str = "/textDocument/completion/completionItem/snippetSupport";

fn capabilities(snippets: bool, markdown: bool) -> Value {
    let formats = match markdown {
        true => json!(["markdown", "plaintext"]),
        false => json!(["plaintext"]),
    };
    json!({
        "textDocument": {
            "completion": { "completionItem": {
                "snippetSupport": snippets,
                "documentationFormat": formats,
            } },
            "hover": { "contentFormat": formats },
            "signatureHelp": { "signatureInformation": { "documentationFormat": formats } },
        }
    })
}

#[test]
fn a_client_without_snippets_or_markdown_gets_plain_text_inside_scripts() {
    let got = answers("plain", json!({}));
    assert!(
        !got.names.iter().any(is_snippet),
        "no snippets: {:?}",
        got.names
    );
    // A function inserts its name alone (the label), not `printf()`.
    let printf = find(&got.names, "printf");
    assert!(printf.get("insertText").is_none(), "{printf}");
    assert_eq!(printf["detail"], "printf(fmt, …)", "{printf}");
    assert_plain("completion documentation", &printf["documentation"]);
    assert_plain(
        "standard documentation",
        &find(&got.names, "tostring")["documentation"],
    );
    assert_plain_details(&got.names);
    assert_eq!(
        got.fields
            .iter()
            .map(|i| i["label"].as_str().unwrap_or(""))
            .collect::<Vec<_>>(),
        ["width"]
    );
    assert!(!got.fields.iter().any(is_snippet));
    assert_plain("hover on setResult", &got.hover_builtin["contents"]);
    assert_plain("hover on a field", &got.hover_field["contents"]);
    assert_plain(
        "signature documentation",
        &got.signature["signatures"][0]["documentation"],
    );
}

#[test]
fn a_client_with_snippets_and_markdown_gets_both_inside_scripts() {
    let got = answers("rich", capabilities(true, true));
    let printf = find(&got.names, "printf");
    assert!(is_snippet(printf), "{printf}");
    assert_eq!(printf["insertText"], "printf($0)");
    assert_eq!(find(&got.names, "child")["insertText"], "child(\"$1\")$0");
    assert_markdown("completion documentation", &printf["documentation"]);
    assert_plain_details(&got.names);
    // Locals, keywords and fields insert themselves: no snippet.
    for label in ["w", "local"] {
        let item = find(&got.names, label);
        assert!(
            !is_snippet(item) && item.get("insertText").is_none(),
            "{item}"
        );
    }
    assert!(!got.fields.iter().any(is_snippet), "{:?}", got.fields);
    assert_markdown("hover on setResult", &got.hover_builtin["contents"]);
    assert_markdown("hover on a field", &got.hover_field["contents"]);
    assert_markdown(
        "signature documentation",
        &got.signature["signatures"][0]["documentation"],
    );
}

#[test]
fn snippets_without_markdown_and_markdown_without_snippets() {
    let got = answers("snippets-only", capabilities(true, false));
    assert!(is_snippet(find(&got.names, "printf")));
    assert_plain(
        "completion documentation",
        &find(&got.names, "printf")["documentation"],
    );
    assert_plain("hover", &got.hover_builtin["contents"]);
    assert_plain(
        "signature documentation",
        &got.signature["signatures"][0]["documentation"],
    );

    let got = answers("markdown-only", capabilities(false, true));
    assert!(!got.names.iter().any(is_snippet));
    assert!(find(&got.names, "printf").get("insertText").is_none());
    assert_markdown(
        "completion documentation",
        &find(&got.names, "printf")["documentation"],
    );
    assert_markdown("hover", &got.hover_builtin["contents"]);
    assert_markdown(
        "signature documentation",
        &got.signature["signatures"][0]["documentation"],
    );
}

/// Each answer's markup kind is one the client lists (plaintext when it lists none).
fn check_markup(client: &str, what: &str, content: &Value, formats: &[Value]) {
    let kind = &content["kind"];
    let allowed = kind == "plaintext" || formats.contains(kind);
    assert!(
        allowed,
        "{client}: {what} is {kind}, client reads {formats:?}"
    );
}

#[test]
fn captured_clients_inside_a_script() {
    let folder = Path::new(env!("CARGO_MANIFEST_DIR")).join("lsp/fixtures/client_capabilities");
    for name in [
        "vscode-1.100.3.json",
        "neovim-0.7.2.json",
        "neovim-0.12.0-dev-fbb1caf.json",
    ] {
        let params: Value = serde_json::from_str(
            &std::fs::read_to_string(folder.join(name)).expect("captured params"),
        )
        .expect("captured params are JSON");
        let caps = params["capabilities"].clone();
        let got = answers(&name.replace('.', "-"), caps.clone());
        let list = |pointer: &str| -> Vec<Value> {
            caps.pointer(pointer)
                .and_then(Value::as_array)
                .cloned()
                .unwrap_or_default()
        };
        let snippets = caps.pointer(SNIPPETS) == Some(&Value::Bool(true));
        for item in got.names.iter().chain(&got.fields) {
            assert!(snippets || !is_snippet(item), "{name}: {item}");
            if item.get("documentation").is_some() {
                check_markup(
                    name,
                    "completion documentation",
                    &item["documentation"],
                    &list("/textDocument/completion/completionItem/documentationFormat"),
                );
            }
        }
        assert_eq!(is_snippet(find(&got.names, "printf")), snippets, "{name}");
        assert_plain_details(&got.names);
        let hover_formats = list("/textDocument/hover/contentFormat");
        check_markup(
            name,
            "hover",
            &got.hover_builtin["contents"],
            &hover_formats,
        );
        check_markup(name, "hover", &got.hover_field["contents"], &hover_formats);
        let signature = &got.signature["signatures"][0];
        check_markup(
            name,
            "signature documentation",
            &signature["documentation"],
            &list("/textDocument/signatureHelp/signatureInformation/documentationFormat"),
        );
        let offsets = caps.pointer(
            "/textDocument/signatureHelp/signatureInformation/parameterInformation/labelOffsetSupport",
        ) == Some(&Value::Bool(true));
        assert_eq!(
            signature["parameters"][0]["label"].is_array(),
            offsets,
            "{name}: {signature}"
        );
    }
}
