//! Lifecycle, diagnostics and robustness of `lfc lsp` over real JSON-RPC: encoding
//! negotiation, versions, unsaved text, affected files, malformed input, unknown methods and
//! documents, a 10 MB document, invalid UTF-8, deleted files, CJK and emoji positions.

mod support;

use serde_json::{json, Value};
use support::*;

#[test]
fn negotiates_utf8_or_falls_back_to_utf16_and_exits_cleanly() {
    let client = Client::start(None, &["utf-8", "utf-16"]);
    assert_eq!(
        client.initialize_result["capabilities"]["positionEncoding"],
        "utf-8"
    );
    assert!(client.shutdown().success());
    let client = Client::start(None, &[]);
    assert_eq!(
        client.initialize_result["capabilities"]["positionEncoding"],
        "utf-16"
    );
    assert!(client.shutdown().success());
}

#[test]
fn diagnostics_on_open_change_and_save_carry_the_version() {
    let dir = temp_dir("diag");
    let broken = "diag {\n  port done\n}\n";
    write_files(&dir, &[("diag.lf", broken)]);
    let mut client = Client::start(Some(&dir), &["utf-8"]);
    let file = uri(&dir.join("diag.lf"));
    client.open(&file, 1, broken);
    let diagnostics = client.diagnostics(&file, Some(1));
    assert!(
        diagnostics.iter().any(|d| d["code"] == "LF0015"),
        "{diagnostics:?}"
    );
    assert_eq!(diagnostics[0]["source"], "lfc");
    assert_eq!(diagnostics[0]["severity"], 1);
    let fixed = "diag {\n  port done true\n}\n";
    client.change(&file, 2, fixed);
    let diagnostics = client.diagnostics(&file, Some(2));
    assert!(
        diagnostics.iter().all(|d| d["code"] != "LF0015"),
        "{diagnostics:?}"
    );
    // Save with unsaved text differing from disk: the buffer wins.
    client.notify(
        "textDocument/didSave",
        json!({ "textDocument": { "uri": file } }),
    );
    let diagnostics = client.diagnostics(&file, Some(2));
    assert!(
        diagnostics.iter().all(|d| d["code"] != "LF0015"),
        "{diagnostics:?}"
    );
    client.shutdown();
}

#[test]
fn rapid_edits_publish_in_version_order_and_end_at_the_latest() {
    let mut client = Client::start(None, &["utf-8"]);
    let file = "file:///virtual/rapid.lf";
    client.open(file, 1, "rapid { port p true }\n");
    for version in 2..=12 {
        let text = if version % 2 == 0 {
            "rapid { port p }\n"
        } else {
            "rapid { port p true }\n"
        };
        client.change(file, version, text);
    }
    // Version 12 has the LF0015 error; its diagnostics must arrive and say so.
    let last = client.diagnostics(file, Some(12));
    assert!(last.iter().any(|d| d["code"] == "LF0015"), "{last:?}");
    // Give stragglers a moment, then check nothing older came after it.
    let _ = client.request("workspace/symbol", json!({ "query": "" }));
    let versions: Vec<i64> = client
        .backlog
        .iter()
        .map(|r| &r.message)
        .filter(|m| m["method"] == "textDocument/publishDiagnostics" && m["params"]["uri"] == file)
        .filter_map(|m| m["params"]["version"].as_i64())
        .collect();
    let mut sorted = versions.clone();
    sorted.sort();
    assert_eq!(versions, sorted, "published out of order: {versions:?}");
    assert!(versions.iter().all(|v| *v <= 12), "{versions:?}");
    client.shutdown();
}

#[test]
fn a_change_republishes_the_files_that_link_the_changed_machine() {
    let (dir, app, motion) = app_workspace("affected");
    let mut client = Client::start(Some(&dir), &["utf-8"]);
    let app_uri = uri(&app);
    let motion_uri = uri(&motion);
    // Errors that name `motion`'s port `failed` (app.lf uses it twice).
    let about_failed = |diagnostics: &[Value]| -> Vec<Value> {
        diagnostics
            .iter()
            .filter(|d| {
                d["severity"] == 1 && d["message"].as_str().unwrap_or("").contains("failed")
            })
            .cloned()
            .collect()
    };
    client.open(&app_uri, 1, APP);
    let before = client.diagnostics(&app_uri, Some(1));
    assert!(about_failed(&before).is_empty(), "{before:?}");
    client.open(&motion_uri, 1, MOTION);
    client.diagnostics(&motion_uri, Some(1));
    // app.lf links motion: renaming motion's port re-checks app (still at its open version),
    // and app's uses of the old name become errors.
    client.change(
        &motion_uri,
        2,
        &MOTION.replace("port failed false", "port broken false"),
    );
    client.diagnostics(&motion_uri, Some(2));
    let after = client.diagnostics(&app_uri, Some(1));
    assert!(!about_failed(&after).is_empty(), "{after:?}");
    client.shutdown();
}

#[test]
fn unsaved_text_wins_over_disk_and_lua_errors_are_reported() {
    let dir = temp_dir("unsaved");
    let on_disk = "unsaved {\n  port done true -> nowhere\n}\n";
    write_files(&dir, &[("unsaved.lf", on_disk)]);
    let mut client = Client::start(Some(&dir), &["utf-8"]);
    let file = uri(&dir.join("unsaved.lf"));
    // The file on disk has LF1006; the buffer does not.
    let diagnostics = client.diagnostics(&file, None);
    assert!(
        diagnostics.iter().any(|d| d["code"] == "LF1006"),
        "{diagnostics:?}"
    );
    let buffer = "unsaved {\n  port done true\n  entry @{ if x then }@\n}\n";
    client.open(&file, 1, buffer);
    let diagnostics = client.diagnostics(&file, Some(1));
    let codes: Vec<&str> = diagnostics
        .iter()
        .filter_map(|d| d["code"].as_str())
        .collect();
    assert!(!codes.contains(&"LF1006"), "{codes:?}");
    let lua = diagnostics
        .iter()
        .find(|d| d["code"] == "LF3001")
        .expect("a Lua syntax error");
    assert_eq!(lua["range"]["start"]["line"], 2, "{lua}");
    assert!(
        lua["message"].as_str().unwrap().starts_with("Lua: "),
        "{lua}"
    );
    client.shutdown();
}

#[test]
fn malformed_messages_unknown_methods_and_documents_get_errors_and_the_server_keeps_serving() {
    let mut client = Client::start(None, &["utf-8"]);
    // A body that is not JSON.
    client.send_raw(b"Content-Length: 9\r\n\r\n{not json");
    // A request without a method.
    client.send(&json!({ "jsonrpc": "2.0", "id": 900 }));
    let unknown = client.request("lfc/noSuchMethod", json!({}));
    assert_eq!(unknown["error"]["code"], -32601, "{unknown}");
    let response = client.request(
        "textDocument/hover",
        text_document_position(
            "file:///nowhere/missing.lf",
            json!({ "line": 0, "character": 0 }),
        ),
    );
    assert_eq!(response["error"]["code"], -32602, "{response}");
    assert!(response["error"]["message"]
        .as_str()
        .unwrap()
        .contains("unknown document"));
    // Wrong params shape.
    let response = client.request("textDocument/definition", json!({ "nope": 1 }));
    assert!(response.get("error").is_some(), "{response}");
    // Still serving.
    let file = "file:///virtual/ok.lf";
    client.open(file, 1, "ok { port p true }\n");
    client.diagnostics(file, Some(1));
    let symbols = client.call(
        "textDocument/documentSymbol",
        json!({ "textDocument": { "uri": file } }),
    );
    assert_eq!(symbols[0]["name"], "ok");
    assert!(client.shutdown().success());
}

#[test]
fn a_ten_megabyte_document_is_analysed() {
    let mut text = String::from("big {\n  port done child(\"s0\").port(\"p\")\n");
    let mut i = 0;
    while text.len() < 10 * 1024 * 1024 {
        let first = if i == 0 { "--> " } else { "" };
        text.push_str(&format!(
            "  {first}s{i} {{\n    port p parameter.x > 1 -> s{}\n    parameterType {{ float x; }}\n    entry @{{ print(\"state {i}\") }}@\n  }}\n",
            i + 1
        ));
        i += 1;
    }
    text.push_str(&format!("  s{i} {{ port p true }}\n}}\n"));
    let mut client = Client::start(None, &["utf-8"]);
    let file = "file:///virtual/big.lf";
    client.open(file, 1, &text);
    let diagnostics = client.diagnostics(file, Some(1));
    assert!(
        diagnostics.iter().all(|d| d["severity"] != 1),
        "{:?}",
        &diagnostics[..diagnostics.len().min(3)]
    );
    let position = position_of(&text, &format!("-> s{}", i - 1), 0, 4, true);
    let result = client.call(
        "textDocument/definition",
        text_document_position(file, position),
    );
    assert_eq!(
        result["range"]["start"],
        position_of(&text, &format!("  s{} {{", i - 1), 0, 2, true)
    );
    assert!(client.shutdown().success());
}

#[test]
fn invalid_utf8_in_a_workspace_file_is_a_diagnostic() {
    let dir = temp_dir("utf8");
    std::fs::write(dir.join("bad.lf"), b"bad { port p \xff\xfe true }\n").unwrap();
    write_files(&dir, &[("good.lf", "good { port p true }\n")]);
    let mut client = Client::start(Some(&dir), &["utf-8"]);
    let bad = uri(&dir.join("bad.lf"));
    let diagnostics = client.diagnostics(&bad, None);
    assert_eq!(diagnostics[0]["code"], "LF0001", "{diagnostics:?}");
    let symbols = client.call("workspace/symbol", json!({ "query": "good" }));
    assert_eq!(symbols[0]["name"], "good");
    assert!(client.shutdown().success());
}

#[test]
fn a_file_deleted_while_open_keeps_working_from_the_buffer() {
    let dir = temp_dir("deleted");
    let text = "gone {\n  --> a { port p true -> b }\n  b { port q true }\n}\n";
    write_files(&dir, &[("gone.lf", text)]);
    let mut client = Client::start(Some(&dir), &["utf-8"]);
    let file = uri(&dir.join("gone.lf"));
    client.open(&file, 1, text);
    let from_disk = client.diagnostics(&file, Some(1));
    std::fs::remove_file(dir.join("gone.lf")).unwrap();
    client.notify(
        "workspace/didChangeWatchedFiles",
        json!({ "changes": [{ "uri": file, "type": 3 }] }),
    );
    client.change(&file, 2, text);
    // The buffer is checked as before: the same diagnostics, not "cannot read".
    assert_eq!(client.diagnostics(&file, Some(2)), from_disk);
    let result = client.call(
        "textDocument/definition",
        text_document_position(&file, position_of(text, "-> b", 0, 3, true)),
    );
    assert_eq!(
        result["range"]["start"],
        position_of(text, "  b {", 0, 2, true)
    );
    // Under load the start-up scan can publish the file as read from disk (version `None`)
    // before the server sees didOpen; only what comes after the close counts here.
    client.forget_diagnostics(&file);
    client.notify(
        "textDocument/didClose",
        json!({ "textDocument": { "uri": file } }),
    );
    let diagnostics = client.diagnostics(&file, None);
    assert!(
        diagnostics.is_empty(),
        "a closed, deleted file keeps no diagnostics: {diagnostics:?}"
    );
    let response = client.request(
        "textDocument/hover",
        text_document_position(&file, json!({ "line": 0, "character": 0 })),
    );
    assert_eq!(response["error"]["code"], -32602);
    assert!(client.shutdown().success());
}

fn wide_positions(utf8: bool) {
    let mut client = Client::start(None, if utf8 { &["utf-8"] } else { &["utf-16"] });
    let file = "file:///virtual/wide.lf";
    // Names are ASCII-only in LF, so wide characters sit in strings and comments around them.
    let text = "wide {\n  clientData { name: \"状态😀\"; } --> go <- x {}\n  -- 😀😀 状态\n  \"状态\" port p true -> go\n  --> later { port q child(\"😀\").port(\"x\") } -- 😀\n}\n";
    client.open(file, 1, text);
    let diagnostics = client.diagnostics(file, Some(1));
    // The stray string on line 3 is an error whose range is measured in the client's units.
    let stray = diagnostics
        .iter()
        .find(|d| d["range"]["start"]["line"] == 3)
        .expect("stray string diagnostic");
    assert_eq!(
        stray["range"]["start"],
        position_of(text, "\"状态\" port", 0, 0, utf8)
    );
    // Definition from `-> go` (after wide text) to `go` (after wide text on another line).
    let result = client.call(
        "textDocument/definition",
        text_document_position(file, position_of(text, "-> go", 0, 4, utf8)),
    );
    assert_eq!(
        result["range"]["start"],
        position_of(text, "--> go", 0, 4, utf8)
    );
    assert_eq!(
        result["range"]["end"],
        position_of(text, "--> go", 0, 6, utf8)
    );
    let expected_column = if utf8 { 41 } else { 35 };
    assert_eq!(
        result["range"]["start"]["character"], expected_column,
        "{result}"
    );
    client.shutdown();
}

#[test]
fn cjk_and_emoji_positions_in_utf8() {
    wide_positions(true);
}

#[test]
fn cjk_and_emoji_positions_in_utf16() {
    wide_positions(false);
}

#[test]
fn exit_without_shutdown_and_closed_stdin_end_the_process() {
    let mut client = Client::start(None, &[]);
    client.notify("exit", Value::Null);
    let status = client.shutdown_status_after_exit();
    assert!(!status.success(), "exit before shutdown is an error exit");
}

/// A symbolic link to a `.lf` file is a workspace file (as for `lfc check`); a link to a folder
/// that contains the workspace itself is not followed, so nothing is found twice.
#[cfg(unix)]
#[test]
fn symlinked_files_count_and_folder_loops_are_not_followed() {
    let dir = temp_dir("symlinks");
    let shared = temp_dir("symlinks-shared");
    write_files(&shared, &[("helper.lf", "helper {\n  port done true\n}\n")]);
    write_files(
        &dir,
        &[
            ("b/manifest.json", "{ \"version\": \"1.0\" }\n"),
            (
                "b/sources/main.lf",
                "main {\n  --> h <- helper {\n    port done\n  }\n}\n",
            ),
        ],
    );
    std::os::unix::fs::symlink(shared.join("helper.lf"), dir.join("b/sources/helper.lf")).unwrap();
    std::os::unix::fs::symlink(&dir, dir.join("b/loop")).unwrap();
    let mut client = Client::start(Some(&dir), &["utf-8"]);
    let symbols = client.call("workspace/symbol", json!({ "query": "helper" }));
    let roots: Vec<&Value> = symbols
        .as_array()
        .expect("symbols")
        .iter()
        .filter(|s| s["name"] == "helper")
        .collect();
    assert_eq!(roots.len(), 1, "{symbols}");
    let main = uri(&dir.join("b/sources/main.lf"));
    let text = "main {\n  --> h <- helper {\n    port done\n  }\n}\n";
    client.open(&main, 1, text);
    let diagnostics = client.diagnostics(&main, Some(1));
    assert!(
        diagnostics.iter().all(|d| d["code"] != "LF5009"),
        "the linked machine is found: {diagnostics:?}"
    );
    assert!(client.shutdown().success());
}
