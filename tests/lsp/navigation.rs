//! Go to definition, references, document highlight, rename and prepareRename over real
//! JSON-RPC against `lfc lsp`.

mod support;

use serde_json::{json, Value};
use support::*;

fn start() -> (Client, String, String) {
    let (dir, app, motion) = app_workspace(&format!("nav-{}", rand_suffix()));
    let mut client = Client::start(Some(&dir), &["utf-8", "utf-16"]);
    let app_uri = uri(&app);
    let motion_uri = uri(&motion);
    client.open(&app_uri, 1, APP);
    client.diagnostics(&app_uri, Some(1));
    (client, app_uri, motion_uri)
}

fn rand_suffix() -> String {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static NEXT: AtomicUsize = AtomicUsize::new(0);
    NEXT.fetch_add(1, Ordering::Relaxed).to_string()
}

fn at(text: &str, needle: &str, n: usize, delta: usize) -> Value {
    position_of(text, needle, n, delta, true)
}

fn definition(client: &mut Client, uri: &str, position: Value) -> Value {
    client.call(
        "textDocument/definition",
        text_document_position(uri, position),
    )
}

fn range_at(text: &str, needle: &str, n: usize, delta: usize, len: usize) -> Value {
    let start = at(text, needle, n, delta);
    let end = json!({ "line": start["line"], "character": start["character"].as_u64().unwrap() + len as u64 });
    json!({ "start": start, "end": end })
}

#[test]
fn definition_of_port_target_and_barrier_target_is_the_sibling() {
    let (mut client, app, _) = start();
    let wait_decl = range_at(APP, "  wait {", 0, 2, 4);
    // `port done -> wait` in the link body.
    let result = definition(&mut client, &app, at(APP, "-> wait", 0, 4));
    assert_eq!(result["uri"], app);
    assert_eq!(result["range"], wait_decl);
    // `-> wait` in the barrier.
    let result = definition(&mut client, &app, at(APP, "-> wait", 1, 3));
    assert_eq!(result["range"], wait_decl);
    // `-> work` in wait's port: the link `work`.
    let result = definition(&mut client, &app, at(APP, "-> work", 0, 3));
    assert_eq!(result["range"], range_at(APP, "--> work", 0, 4, 4));
    client.shutdown();
}

#[test]
fn definition_of_child_and_port_calls() {
    let (mut client, app, motion) = start();
    // child("wait") → the child.
    let result = definition(&mut client, &app, at(APP, "child(\"wait\")", 0, 8));
    assert_eq!(result["range"], range_at(APP, "  wait {", 0, 2, 4));
    // child("work").port("done"): work links motion, so the port is in motion.lf.
    let result = definition(&mut client, &app, at(APP, ".port(\"done\")", 0, 8));
    assert_eq!(result["uri"], motion);
    assert_eq!(result["range"], range_at(MOTION, "port done", 0, 5, 4));
    // A port in the link body names the linked machine's port too.
    let result = definition(&mut client, &app, at(APP, "port failed\n", 0, 6));
    assert_eq!(result["uri"], motion);
    assert_eq!(result["range"], range_at(MOTION, "port failed", 0, 5, 6));
    client.shutdown();
}

#[test]
fn definition_of_link_target_and_parameter_field() {
    let (mut client, app, motion) = start();
    let result = definition(&mut client, &app, at(APP, "<- motion", 0, 5));
    assert_eq!(result["uri"], motion);
    assert_eq!(result["range"], range_at(MOTION, "motion {", 0, 0, 6));
    let result = definition(&mut client, &app, at(APP, "parameter.timeout", 0, 12));
    assert_eq!(result["uri"], app);
    assert_eq!(result["range"], range_at(APP, "timeout;", 0, 0, 7));
    client.shutdown();
}

#[test]
fn definition_of_unknown_library_is_empty() {
    let dir = temp_dir("nav-lib");
    let text = "lib_user {\n  --> w <- fe_lib_robot__wait {}\n}\n";
    write_files(&dir, &[("lib_user.lf", text)]);
    let mut client = Client::start(Some(&dir), &["utf-8"]);
    let file = uri(&dir.join("lib_user.lf"));
    client.open(&file, 1, text);
    let result = definition(&mut client, &file, at(text, "fe_lib", 0, 2));
    assert_eq!(result, Value::Null);
    let hover = client.call(
        "textDocument/hover",
        text_document_position(&file, at(text, "fe_lib", 0, 2)),
    );
    let markdown = hover["contents"]["value"].as_str().unwrap_or_default();
    assert!(markdown.contains("library path"), "{markdown}");
    client.shutdown();
}

#[test]
fn references_and_highlights_of_a_state() {
    let (mut client, app, _) = start();
    let params = json!({
        "textDocument": { "uri": app },
        "position": at(APP, "  wait {", 0, 3),
        "context": { "includeDeclaration": true },
    });
    let result = client.call("textDocument/references", params);
    let ranges: Vec<Value> = result
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l["range"].clone())
        .collect();
    let expected = vec![
        range_at(APP, "child(\"wait\")", 0, 7, 4),
        range_at(APP, "-> wait", 0, 3, 4),
        range_at(APP, "  wait {", 0, 2, 4),
        range_at(APP, "-> wait", 1, 3, 4),
    ];
    assert_eq!(ranges, expected);
    let highlights = client.call(
        "textDocument/documentHighlight",
        text_document_position(&app, at(APP, "-> wait", 1, 4)),
    );
    let list = highlights.as_array().unwrap();
    assert_eq!(list.len(), 4);
    let writes: Vec<&Value> = list.iter().filter(|h| h["kind"] == 3).collect();
    assert_eq!(
        writes.len(),
        1,
        "the declaration is the one write: {highlights}"
    );
    assert_eq!(writes[0]["range"], range_at(APP, "  wait {", 0, 2, 4));
    client.shutdown();
}

#[test]
fn references_of_a_port_span_files() {
    let (mut client, app, motion) = start();
    client.open(&motion, 1, MOTION);
    let params = json!({
        "textDocument": { "uri": motion },
        "position": at(MOTION, "port done", 0, 6),
        "context": { "includeDeclaration": false },
    });
    let result = client.call("textDocument/references", params);
    let mut found: Vec<(String, Value)> = result
        .as_array()
        .unwrap()
        .iter()
        .map(|l| (l["uri"].as_str().unwrap().to_string(), l["range"].clone()))
        .collect();
    found.sort_by_key(|(u, r)| (u.clone(), r.to_string()));
    let mut expected = vec![
        (app.clone(), range_at(APP, "port(\"done\")", 0, 6, 4)),
        (app.clone(), range_at(APP, "port done -> wait", 0, 5, 4)),
    ];
    expected.sort_by_key(|(u, r)| (u.clone(), r.to_string()));
    assert_eq!(found, expected);
    client.shutdown();
}

fn edits_of(result: &Value) -> Vec<(String, Value, String)> {
    let mut out = Vec::new();
    for (uri, edits) in result["changes"].as_object().expect("changes") {
        for edit in edits.as_array().unwrap() {
            out.push((
                uri.clone(),
                edit["range"].clone(),
                edit["newText"].as_str().unwrap().to_string(),
            ));
        }
    }
    out.sort_by_key(|(u, r, _)| {
        (
            u.clone(),
            r["start"]["line"].as_u64(),
            r["start"]["character"].as_u64(),
        )
    });
    out
}

#[test]
fn rename_a_state_updates_every_use() {
    let (mut client, app, _) = start();
    let prepare = client.call(
        "textDocument/prepareRename",
        text_document_position(&app, at(APP, "-> wait", 0, 4)),
    );
    assert_eq!(prepare["placeholder"], "wait");
    assert_eq!(prepare["range"], range_at(APP, "-> wait", 0, 3, 4));
    let mut params = text_document_position(&app, at(APP, "-> wait", 0, 4));
    params["newName"] = json!("pause");
    let result = client.call("textDocument/rename", params);
    let edits = edits_of(&result);
    assert_eq!(edits.len(), 4, "{result}");
    assert!(edits.iter().all(|(u, _, t)| u == &app && t == "pause"));
    client.shutdown();
}

#[test]
fn rename_a_port_updates_links_in_other_files() {
    let (mut client, app, motion) = start();
    client.open(&motion, 1, MOTION);
    let mut params = text_document_position(&motion, at(MOTION, "port done", 0, 5));
    params["newName"] = json!("finished");
    let result = client.call("textDocument/rename", params);
    let edits = edits_of(&result);
    let files: Vec<&str> = edits.iter().map(|(u, _, _)| u.as_str()).collect();
    assert_eq!(files.iter().filter(|u| **u == app).count(), 2, "{result}");
    assert_eq!(
        files.iter().filter(|u| **u == motion).count(),
        1,
        "{result}"
    );
    client.shutdown();
}

#[test]
fn rename_refuses_clashes_invalid_names_and_outside_names() {
    let (mut client, app, _) = start();
    let mut params = text_document_position(&app, at(APP, "  wait {", 0, 3));
    params["newName"] = json!("work");
    let response = client.request("textDocument/rename", params.clone());
    let message = response["error"]["message"]
        .as_str()
        .unwrap_or_default()
        .to_string();
    assert!(message.contains("already has a child `work`"), "{response}");
    params["newName"] = json!("9lives");
    let response = client.request("textDocument/rename", params.clone());
    assert!(response["error"]["message"]
        .as_str()
        .unwrap_or_default()
        .contains("not a valid name"));
    // Keywords cannot name a state (LF0018), whatever kind of keyword.
    for keyword in ["barrier", "true", "and"] {
        params["newName"] = json!(keyword);
        let response = client.request("textDocument/rename", params.clone());
        let message = response["error"]["message"].as_str().unwrap_or_default();
        assert!(message.contains("is a keyword"), "{keyword}: {response}");
    }
    // Ports clash too.
    let mut params = text_document_position(&app, at(APP, "port Success", 0, 6));
    params["newName"] = json!("Error");
    let response = client.request("textDocument/rename", params);
    let message = response["error"]["message"]
        .as_str()
        .unwrap_or_default()
        .to_string();
    assert!(message.contains("already has a port `Error`"), "{response}");
    client.shutdown();

    let dir = temp_dir("nav-outside");
    let text = "lib_user {\n  --> w <- fe_lib_robot__wait { port success }\n}\n";
    write_files(&dir, &[("lib_user.lf", text)]);
    let mut client = Client::start(Some(&dir), &["utf-8"]);
    let file = uri(&dir.join("lib_user.lf"));
    client.open(&file, 1, text);
    let response = client.request(
        "textDocument/prepareRename",
        text_document_position(&file, at(text, "success", 0, 1)),
    );
    let message = response["error"]["message"]
        .as_str()
        .unwrap_or_default()
        .to_string();
    assert!(message.contains("outside the workspace"), "{response}");
    client.shutdown();
}
