//! Values as users see them (issue 24): Lua tables and the robot's objects open lazily through
//! `variablesReference`, with `type` and `evaluateName`; evaluation sees what the frame sees;
//! `setVariable` on a field of a Lua table.

mod support;

use serde_json::{json, Value};
use support::{fixture, Client};

fn grip() -> String {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../examples/motion_lib/sources/grip.lf");
    std::fs::canonicalize(path)
        .expect("grip.lf")
        .display()
        .to_string()
}

/// The `setResult` line of grip's action (`local grasp = …` is two lines above).
const SET_RESULT: u32 = 36;

/// The variables of a reference, whole (name, value, type, reference, evaluateName).
fn variables(client: &mut Client, reference: i64) -> Vec<Value> {
    client.request("variables", json!({ "variablesReference": reference }))["variables"]
        .as_array()
        .cloned()
        .unwrap_or_default()
}

fn named<'a>(list: &'a [Value], name: &str) -> &'a Value {
    list.iter()
        .find(|v| v["name"] == name)
        .unwrap_or_else(|| panic!("no `{name}` in {list:#?}"))
}

/// The variables of the named scope of frame `frame`.
fn scope(client: &mut Client, frame: i64, name: &str) -> Vec<Value> {
    let scopes = client.request("scopes", json!({ "frameId": frame }))["scopes"].clone();
    let reference = scopes
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["name"] == name)
        .unwrap_or_else(|| panic!("no scope {name}: {scopes:#?}"))["variablesReference"]
        .as_i64()
        .unwrap();
    variables(client, reference)
}

fn reference(variable: &Value) -> i64 {
    variable["variablesReference"].as_i64().unwrap_or(0)
}

/// Stops at grip's `setResult` line with the grasp succeeding after 0.25 s; the Lua frame.
fn stop_at_set_result(client: &mut Client) -> (i64, i64) {
    let file = grip();
    client.launch(json!({ "program": file, "world": fixture("grasp_later.toml") }));
    client.set_breakpoints(&file, &[SET_RESULT]);
    client.request("configurationDone", json!({}));
    let thread = client.stopped()["threadId"].as_i64().unwrap();
    let frames = client.stack(thread);
    assert_eq!(frames[0]["line"], SET_RESULT, "{frames:#?}");
    (thread, frames[0]["id"].as_i64().unwrap())
}

#[test]
fn an_operation_local_opens_to_its_status_and_result() {
    let mut client = Client::start();
    let (_, frame) = stop_at_set_result(&mut client);
    let locals = scope(&mut client, frame, "Locals");
    let grasp = named(&locals, "grasp");
    assert_eq!(grasp["type"], "table", "{grasp:#?}");
    assert_eq!(grasp["evaluateName"], "grasp");
    assert!(
        grasp["value"].as_str().unwrap().starts_with("operation"),
        "{grasp:#?}"
    );
    let fields = variables(&mut client, reference(grasp));
    assert_eq!(named(&fields, "status")["value"], "\"success\"");
    assert_eq!(named(&fields, "status")["type"], "string");
    assert_eq!(named(&fields, "call")["type"], "function");
    let result = named(&fields, "result");
    assert_eq!(result["evaluateName"], "grasp.result");
    let result = variables(&mut client, reference(result));
    let width = named(&result, "width");
    assert_eq!(width["value"], "0.018");
    assert_eq!(width["evaluateName"], "grasp.result.width");
    client.disconnect();
}

#[test]
fn evaluate_sees_the_frames_locals_and_lf_expressions() {
    let mut client = Client::start();
    let (thread, frame) = stop_at_set_result(&mut client);
    let width = client.request(
        "evaluate",
        json!({ "expression": "grasp.result.width", "frameId": frame, "context": "repl" }),
    );
    assert_eq!(width["result"], "0.018");
    for context in ["hover", "watch", "clipboard"] {
        let status = client.request(
            "evaluate",
            json!({ "expression": "grasp.status", "frameId": frame, "context": context }),
        );
        assert_eq!(status["result"], "\"success\"", "{context}");
    }
    // A table answers with a reference to open it.
    let grasp = client.request(
        "evaluate",
        json!({ "expression": "grasp", "frameId": frame, "context": "watch" }),
    );
    assert!(reference(&grasp) > 0, "{grasp:#?}");
    // LF expressions at the state frame (the second frame: `close`).
    let state = client.stack(thread)[1]["id"].as_i64().unwrap();
    assert_eq!(client.evaluate("parameter.width", Some(state)), "0.04");
    assert_eq!(
        client.evaluate(
            "service(\"gripper\").operation(\"grasp\").result.width",
            Some(state)
        ),
        "0.018"
    );
    // An error names the expression and the cause.
    let error = client.failing(
        "evaluate",
        json!({ "expression": "grasp.nope", "frameId": frame, "context": "repl" }),
    );
    assert!(error.contains("`grasp.nope`"), "{error}");
    assert!(error.contains("not `nope`"), "{error}");
    client.disconnect();
}

#[test]
fn tables_open_by_field_and_index_cycles_and_long_strings_included() {
    let mut client = Client::start();
    let file = fixture("tables.lf");
    client.launch(json!({ "program": file }));
    client.set_breakpoints(&file, &[9]);
    client.request("configurationDone", json!({}));
    let thread = client.stopped()["threadId"].as_i64().unwrap();
    let frame = client.stack(thread)[0]["id"].as_i64().unwrap();
    let locals = scope(&mut client, frame, "Locals");
    let pose = named(&locals, "pose").clone();
    assert_eq!(pose["value"], "table {4 fields}", "a cycle is not data");
    let fields = variables(&mut client, reference(&pose));
    let names: Vec<&str> = fields.iter().map(|f| f["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["name", "self", "x", "y"]);
    let items = variables(&mut client, reference(named(&fields, "y")));
    assert_eq!(items[1]["name"], "[2]");
    assert_eq!(items[1]["evaluateName"], "pose.y[2]");
    // The cycle opens as deep as one likes.
    let again = variables(&mut client, reference(named(&fields, "self")));
    let again = variables(&mut client, reference(named(&again, "self")));
    assert_eq!(named(&again, "x")["value"], "1");
    // A long string is cut, its full text one level down and in the clipboard.
    let long = named(&locals, "long").clone();
    assert!(long["value"].as_str().unwrap().ends_with('…'), "{long:#?}");
    let full = variables(&mut client, reference(&long));
    assert_eq!(full[0]["value"].as_str().unwrap().len(), 302);
    let copied = client.request(
        "evaluate",
        json!({ "expression": "long", "frameId": frame, "context": "clipboard" }),
    );
    assert_eq!(copied["result"].as_str().unwrap().len(), 302);
    // setVariable on a field: the rest of the script sees it.
    let set = client.request(
        "setVariable",
        json!({ "variablesReference": reference(&pose), "name": "x", "value": "7" }),
    );
    assert_eq!(set["value"], "7");
    let locals = scope(&mut client, frame, "Locals");
    let fields = variables(&mut client, reference(named(&locals, "pose")));
    assert_eq!(named(&fields, "x")["value"], "7");
    client.disconnect();
}
