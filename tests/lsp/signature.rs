//! Signature help inside Lua scripts over real JSON-RPC against `lfc lsp` (issue 14): the
//! server offers it on `(` and `,`; an answer names the call, its parameters and the active
//! one, and follows what the client declared: Markdown documentation only with `markdown` in
//! `signatureInformation.documentationFormat`, parameters as UTF-16 offsets into the label only
//! with `labelOffsetSupport` (else as their text), `activeParameter` on the signature only with
//! `activeParameterSupport`. Positions in both encodings, after an emoji.

mod support;

use serde_json::{json, Value};
use support::*;

const CELL: &str = "cell {
  port done child(\"grip\").port(\"done\")
  --> grip {
    port done child(\"close\").port(\"done\")
    resultType {
      bool grasped;
      { { float x; } inner; } pose;
    }
    entry @{
      print(\"🤖\") setResult()
      printf(\"%1 of %2\", a, b)
      x = string.rep(\"🦾\", 3, \",\")
    }@
    --> close {
      port done true
      port failed false
    }
  }
}
";

/// The label of `setResult(` in `grip`: the `…` of the nested struct is 3 bytes, 1 UTF-16 unit.
const SET_RESULT: &str = "setResult({ grasped: bool, pose: { inner: {…} } })";

/// Everything a client can declare about signature help.
fn full_support() -> Value {
    json!({
        "signatureInformation": {
            "documentationFormat": ["markdown", "plaintext"],
            "parameterInformation": { "labelOffsetSupport": true },
            "activeParameterSupport": true,
        }
    })
}

/// A session over a workspace holding `CELL`, the client declaring `signature` (its
/// `textDocument.signatureHelp`) and offering `encodings`.
fn start(name: &str, signature: Value, encodings: &[&str]) -> (Client, std::path::PathBuf, String) {
    let dir = temp_dir(&format!("signature-{name}"));
    write_files(&dir, &[("cell.lf", CELL)]);
    let capabilities = json!({
        "general": { "positionEncodings": encodings },
        "textDocument": { "signatureHelp": signature },
    });
    let mut client = Client::start_with_capabilities(Some(&dir), capabilities, Value::Null);
    let file = uri(&dir.join("cell.lf"));
    client.open(&file, 1, CELL);
    client.diagnostics(&file, Some(1));
    (client, dir, file)
}

fn signature_help(
    client: &mut Client,
    file: &str,
    needle: &str,
    delta: usize,
    utf8: bool,
) -> Value {
    let position = position_of(CELL, needle, 0, delta, utf8);
    client.call(
        "textDocument/signatureHelp",
        text_document_position(file, position),
    )
}

fn utf16_len(text: &str) -> u64 {
    text.encode_utf16().count() as u64
}

#[test]
fn the_server_offers_signature_help_on_parenthesis_and_comma() {
    let (client, dir, _) = start("provider", full_support(), &["utf-16"]);
    let provider = &client.initialize_result["capabilities"]["signatureHelpProvider"];
    assert_eq!(
        provider["triggerCharacters"],
        json!(["(", ","]),
        "{provider}"
    );
    assert_eq!(provider["retriggerCharacters"], json!([","]), "{provider}");
    assert!(client.shutdown().success());
    std::fs::remove_dir_all(&dir).expect("clean up");
}

#[test]
fn with_markdown_label_offsets_and_active_parameter_support() {
    for (encodings, utf8) in [(&["utf-16"][..], false), (&["utf-8"][..], true)] {
        let name = if utf8 { "full8" } else { "full16" };
        let (mut client, dir, file) = start(name, full_support(), encodings);

        // Right after `setResult(`, after an emoji on the same line.
        let help = signature_help(&mut client, &file, "setResult()", 10, utf8);
        let signature = &help["signatures"][0];
        assert_eq!(signature["label"], SET_RESULT, "{help}");
        // Offsets count UTF-16 units of the label, whatever the position encoding.
        let end = utf16_len(SET_RESULT) - 1;
        assert_eq!(
            signature["parameters"][0]["label"],
            json!([10, end]),
            "{help}"
        );
        assert_eq!(signature["documentation"]["kind"], "markdown", "{help}");
        let doc = signature["documentation"]["value"].as_str().unwrap_or("");
        assert!(doc.contains("`grip`'s `resultType`"), "{doc}");
        assert_eq!(signature["activeParameter"], 0, "{help}");
        assert_eq!(help["activeParameter"], 0, "{help}");

        // The third argument of printf: a literal format with two placeholders.
        let help = signature_help(&mut client, &file, "b)", 1, utf8);
        let signature = &help["signatures"][0];
        assert_eq!(signature["label"], "printf(fmt: string, %1, %2)", "{help}");
        assert_eq!(
            signature["parameters"],
            json!([{ "label": [7, 18] }, { "label": [20, 22] }, { "label": [24, 26] }]),
            "{help}"
        );
        assert_eq!(signature["activeParameter"], 2, "{help}");

        // Inside a string holding a comma, the third argument of string.rep.
        let help = signature_help(&mut client, &file, "\",\")", 1, utf8);
        let signature = &help["signatures"][0];
        assert_eq!(signature["label"], "string.rep(s, n [, sep])", "{help}");
        assert_eq!(signature["activeParameter"], 2, "{help}");
        assert_eq!(signature["parameters"][2]["label"], json!([19, 22]));

        // Outside any call, and outside scripts: nothing.
        let none = signature_help(&mut client, &file, "x = string", 0, utf8);
        assert!(none.is_null(), "{none}");
        let none = signature_help(&mut client, &file, "(\"grip\")", 1, utf8);
        assert!(none.is_null(), "a port condition is not a script: {none}");

        assert!(client.shutdown().success());
        std::fs::remove_dir_all(&dir).expect("clean up");
    }
}

#[test]
fn a_client_that_declares_nothing_gets_plain_text_and_string_labels() {
    let (mut client, dir, file) = start("plain", json!({}), &["utf-8"]);
    let help = signature_help(&mut client, &file, "setResult()", 10, true);
    let signature = &help["signatures"][0];
    assert_eq!(signature["label"], SET_RESULT, "{help}");
    assert_eq!(
        signature["parameters"][0]["label"], "{ grasped: bool, pose: { inner: {…} } }",
        "{help}"
    );
    assert_eq!(signature["documentation"]["kind"], "plaintext", "{help}");
    let doc = signature["documentation"]["value"].as_str().unwrap_or("");
    assert!(doc.contains("grip's resultType"), "{doc}");
    assert!(!doc.contains('`'), "{doc}");
    // The active parameter only on the whole answer.
    assert!(signature.get("activeParameter").is_none(), "{help}");
    assert_eq!(help["activeParameter"], 0, "{help}");

    let help = signature_help(&mut client, &file, "b)", 1, true);
    assert_eq!(
        help["signatures"][0]["parameters"],
        json!([{ "label": "fmt: string" }, { "label": "%1" }, { "label": "%2" }]),
        "{help}"
    );
    assert_eq!(help["activeParameter"], 2, "{help}");
    assert!(client.shutdown().success());
    std::fs::remove_dir_all(&dir).expect("clean up");
}

#[test]
fn markdown_without_label_offsets_and_offsets_without_markdown() {
    let markdown_only = json!({
        "signatureInformation": { "documentationFormat": ["markdown"] }
    });
    let (mut client, dir, file) = start("md", markdown_only, &["utf-16"]);
    let help = signature_help(&mut client, &file, "setResult()", 10, false);
    let signature = &help["signatures"][0];
    assert_eq!(signature["documentation"]["kind"], "markdown", "{help}");
    assert!(signature["parameters"][0]["label"].is_string(), "{help}");
    assert!(signature.get("activeParameter").is_none(), "{help}");
    assert!(client.shutdown().success());
    std::fs::remove_dir_all(&dir).expect("clean up");

    let offsets_only = json!({
        "signatureInformation": {
            "documentationFormat": ["plaintext"],
            "parameterInformation": { "labelOffsetSupport": true },
        }
    });
    let (mut client, dir, file) = start("offsets", offsets_only, &["utf-16"]);
    let help = signature_help(&mut client, &file, "setResult()", 10, false);
    let signature = &help["signatures"][0];
    assert_eq!(signature["documentation"]["kind"], "plaintext", "{help}");
    assert_eq!(
        signature["parameters"][0]["label"],
        json!([10, utf16_len(SET_RESULT) - 1]),
        "{help}"
    );
    assert!(client.shutdown().success());
    std::fs::remove_dir_all(&dir).expect("clean up");
}

#[test]
fn an_edit_is_answered_at_once_in_the_new_text() {
    let (mut client, dir, file) = start("edit", full_support(), &["utf-16"]);
    // Type a call into the script; ask before the new analysis has been published.
    let text = CELL.replace(
        "x = string.rep",
        "child(\"close\").port(\"done\", x) string.rep",
    );
    client.change(&file, 2, &text);
    let position = position_of(&text, "\"done\", x)", 0, 8, false);
    let help = client.call(
        "textDocument/signatureHelp",
        text_document_position(&file, position),
    );
    let signature = &help["signatures"][0];
    assert_eq!(
        signature["label"], "child(\"close\").port(name: \"done\" | \"failed\")",
        "{help}"
    );
    assert_eq!(signature["activeParameter"], 1, "{help}");
    assert!(client.shutdown().success());
    std::fs::remove_dir_all(&dir).expect("clean up");
}

#[test]
fn a_backtick_typed_into_a_script_is_lua_s_error_not_a_crash() {
    // full_moon's lexer panicked on a backtick; the session must go on and answer.
    let (mut client, dir, file) = start("backtick", full_support(), &["utf-8"]);
    let text = CELL.replace("print(\"🤖\")", "print(`🤖`)");
    client.change(&file, 2, &text);
    let diagnostics = client.diagnostics(&file, Some(2));
    assert!(
        diagnostics.iter().any(|d| d["code"] == "LF3001"),
        "{diagnostics:?}"
    );
    let position = position_of(&text, "setResult()", 0, 10, true);
    let help = client.call(
        "textDocument/signatureHelp",
        text_document_position(&file, position),
    );
    assert_eq!(help["signatures"][0]["label"], SET_RESULT, "{help}");
    assert!(client.shutdown().success());
    std::fs::remove_dir_all(&dir).expect("clean up");
}
