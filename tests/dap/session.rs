//! `lfc dap` end to end: the real binary, spoken to over Content-Length-framed stdio, on the
//! machines in `tests/dap/fixtures`. Breakpoints on each kind of line, the stack, scopes and
//! variables at each stop, stepping, evaluation, the end of the run.

mod support;

use support::{fixture, value_of, Client};
use serde_json::json;

#[test]
fn header_breakpoint_stack_variables_continue_to_the_end() {
    let mut client = Client::start();
    let file = fixture("counter.lf");
    let capabilities = client.launch(json!({ "program": file }));
    assert_eq!(capabilities["supportsStepBack"], true);
    let placed = client.set_breakpoints(&file, &[2]);
    assert_eq!(placed["breakpoints"][0]["verified"], true);
    assert_eq!(placed["breakpoints"][0]["line"], 2);
    client.request("configurationDone", json!({}));
    let stopped = client.stopped();
    assert_eq!(stopped["reason"], "breakpoint");
    let thread = stopped["threadId"].as_i64().unwrap();
    let threads = client.request("threads", json!({}));
    assert_eq!(threads["threads"][0]["name"], "counter");
    let frames = client.stack(thread);
    assert_eq!(frames.len(), 1, "{frames:#?}");
    assert_eq!(frames[0]["name"], "counter");
    assert_eq!(frames[0]["line"], 2);
    assert_eq!(frames[0]["source"]["path"], file);
    let scopes = client.scope_variables(frames[0]["id"].as_i64().unwrap());
    assert_eq!(
        value_of(&scopes, "State", "parameter"),
        Some(r#"{"limit":5}"#)
    );
    // Activation comes before `entry`: no variable yet.
    assert_eq!(value_of(&scopes, "State", "variable"), Some("nil"));
    client.request("continue", json!({ "threadId": thread }));
    let exited = client.event("exited");
    assert_eq!(exited["body"]["exitCode"], 0);
    client.event("terminated");
    assert!(
        client.output().contains("counted to 5"),
        "{}",
        client.output()
    );
    assert!(
        client.output().contains("ended through `done`"),
        "{}",
        client.output()
    );
    client.disconnect();
}

/// The frame ids of a stack, innermost first.
fn frame_ids(frames: &[serde_json::Value]) -> Vec<i64> {
    frames.iter().map(|f| f["id"].as_i64().unwrap()).collect()
}

#[test]
fn lua_line_breakpoint_locals_evaluate_and_set_variable() {
    let mut client = Client::start();
    let file = fixture("counter.lf");
    client.launch(json!({ "program": file }));
    // Line 12 is `local after = before + 1` inside the action.
    let placed = client.set_breakpoints(&file, &[12]);
    assert_eq!(placed["breakpoints"][0]["line"], 12);
    client.request("configurationDone", json!({}));
    let stopped = client.stopped();
    assert_eq!(stopped["reason"], "breakpoint");
    let thread = stopped["threadId"].as_i64().unwrap();
    let frames = client.stack(thread);
    assert_eq!(frames[0]["line"], 12, "{frames:#?}");
    assert!(
        frames[0]["name"].as_str().unwrap().contains("action#1"),
        "{frames:#?}"
    );
    assert_eq!(frames[1]["name"], "counter");
    assert_eq!(
        frames[1]["line"], 10,
        "the state frame shows the action's line"
    );
    let lua = frame_ids(&frames)[0];
    let scopes = client.scope_variables(lua);
    // Entry set the variable to 0; the first action step reads it.
    assert_eq!(
        value_of(&scopes, "Locals", "before"),
        Some("0"),
        "{scopes:#?}"
    );
    assert_eq!(
        value_of(&scopes, "Locals", "after"),
        None,
        "not declared yet at line 12"
    );
    assert_eq!(value_of(&scopes, "State", "variable"), Some("0"));
    assert_eq!(client.evaluate("before + 1", Some(lua)), "1");
    assert_eq!(
        client.evaluate("parameter.limit * 2", Some(frame_ids(&frames)[1])),
        "10"
    );
    // The second hit, one step later.
    client.request("continue", json!({ "threadId": thread }));
    client.stopped();
    let frames = client.stack(thread);
    let scopes = client.scope_variables(frame_ids(&frames)[0]);
    assert_eq!(value_of(&scopes, "Locals", "before"), Some("1"));
    // Change the Lua local: the rest of the step and of the run see it.
    let locals = client.request("scopes", json!({ "frameId": frame_ids(&frames)[0] }))["scopes"][0]
        ["variablesReference"]
        .as_i64()
        .unwrap();
    let set = client.request(
        "setVariable",
        json!({ "variablesReference": locals, "name": "before", "value": "10" }),
    );
    assert_eq!(set["value"], "10");
    // The frames are the same stop's: evaluating in the Lua frame sees the new value.
    assert_eq!(client.evaluate("before", Some(frame_ids(&frames)[0])), "10");
    // Once the run moves, an old frame id is refused, never taken for a new frame.
    let old = frame_ids(&frames)[1];
    client.set_breakpoints(&file, &[]);
    client.request("next", json!({ "threadId": thread }));
    client.stopped();
    let message = client.failing("scopes", json!({ "frameId": old }));
    assert!(message.contains("moved on"), "{message}");
    client.request("continue", json!({ "threadId": thread }));
    assert_eq!(client.event("exited")["body"]["exitCode"], 0);
    assert!(
        client.output().contains("counted to 11"),
        "{}",
        client.output()
    );
    client.disconnect();
}

#[test]
fn port_action_entry_exit_breakpoints_stop_in_order() {
    let mut client = Client::start();
    let file = fixture("counter.lf");
    client.launch(json!({ "program": file }));
    // entry (6), action (10), port `done` (3), exit (15).
    let placed = client.set_breakpoints(&file, &[3, 6, 10, 15]);
    let lines: Vec<_> = placed["breakpoints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|b| b["line"].clone())
        .collect();
    assert_eq!(lines, [3, 6, 10, 15]);
    client.request("configurationDone", json!({}));
    let mut seen = Vec::new();
    while let Some(stopped) = client.stopped_or_exited() {
        let thread = stopped["threadId"].as_i64().unwrap();
        let frames = client.stack(thread);
        let scopes = client.scope_variables(frame_ids(&frames)[0]);
        let variable = value_of(&scopes, "State", "variable")
            .unwrap_or("?")
            .to_string();
        seen.push(format!("{}:{variable}", frames[0]["line"]));
        client.request("continue", json!({ "threadId": thread }));
    }
    // Entry before it ran (nil); the action before each of its five runs; when `done` fires
    // the exit script runs first, then the port's breakpoint.
    assert_eq!(
        seen,
        ["6:nil", "10:0", "10:1", "10:2", "10:3", "10:4", "15:5", "3:5"]
    );
    client.disconnect();
}
