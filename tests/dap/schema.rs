//! `lfc dap`'s messages against the protocol's published JSON schema (vendored:
//! `crates/lf-dap/tests/schema`). Every e2e test checks each message as it goes (see
//! `support`); here one session sends every request the server implements, so every kind of
//! response and event it can send is checked, and the check is shown to refuse a misnamed field,
//! a mistyped one and a missing one.

mod support;

use support::{fixture, schema, Client};
use serde_json::{json, Value};

/// One session through every request the server answers.
fn full_session() -> Client {
    let mut client = Client::start();
    let file = fixture("counter.lf");
    client.launch(json!({ "program": file }));
    client.set_breakpoints(&file, &[12, 99]);
    client.request(
        "setFunctionBreakpoints",
        json!({ "breakpoints": [{ "name": "counter" }, { "name": "nowhere" }] }),
    );
    client.request(
        "setExceptionBreakpoints",
        json!({ "filters": ["runtime-errors"] }),
    );
    client.request("configurationDone", json!({}));
    let thread = client.stopped()["threadId"].as_i64().unwrap();
    client.request("threads", json!({}));
    client.set_breakpoints(&file, &[12]);
    client.request("setFunctionBreakpoints", json!({ "breakpoints": [] }));
    client.request("continue", json!({ "threadId": thread }));
    client.stopped();
    let frames = client.stack(thread);
    let lua = frames[0]["id"].as_i64().unwrap();
    let scopes = client.request("scopes", json!({ "frameId": lua }))["scopes"].clone();
    let locals = scopes[0]["variablesReference"].as_i64().unwrap();
    client.variables(locals);
    client.scope_variables(frames[1]["id"].as_i64().unwrap());
    client.request(
        "setVariable",
        json!({ "variablesReference": locals, "name": "before", "value": "1" }),
    );
    client.evaluate("parameter", Some(frames[1]["id"].as_i64().unwrap()));
    client.request(
        "evaluate",
        json!({ "expression": "before", "frameId": lua, "context": "hover" }),
    );
    client.request("next", json!({ "threadId": thread }));
    client.stopped();
    client.request("stepIn", json!({ "threadId": thread }));
    client.stopped();
    client.request("stepBack", json!({ "threadId": thread }));
    client.stopped();
    client.request("reverseContinue", json!({ "threadId": thread }));
    client.stopped();
    client.request("stepOut", json!({ "threadId": thread }));
    client.stopped();
    client.request("pause", json!({ "threadId": thread }));
    client.failing("frobnicate", json!({}));
    client.request("restart", json!({}));
    client.stopped();
    client.set_breakpoints(&file, &[]);
    client.request("continue", json!({ "threadId": thread }));
    client.event("exited");
    client.event("terminated");
    client
}

#[test]
fn every_message_of_a_full_session_conforms() {
    let client = full_session();
    // The client checked each message as it went; here: every kind was among them.
    let checked = schema::checked();
    let commands = [
        "Initialize",
        "Launch",
        "SetBreakpoints",
        "SetFunctionBreakpoints",
        "SetExceptionBreakpoints",
        "ConfigurationDone",
        "Threads",
        "StackTrace",
        "Scopes",
        "Variables",
        "SetVariable",
        "Evaluate",
        "Continue",
        "Next",
        "StepIn",
        "StepOut",
        "StepBack",
        "ReverseContinue",
        "Pause",
        "Restart",
        "Disconnect",
    ];
    let mut missing = Vec::new();
    for command in commands {
        for kind in ["Request", "Response"] {
            let name = format!("{command}{kind}");
            // Disconnect is sent below, after this check.
            if command != "Disconnect" && !checked.contains(&name) {
                missing.push(name);
            }
        }
    }
    for name in [
        "InitializedEvent",
        "StoppedEvent",
        "OutputEvent",
        "ExitedEvent",
        "TerminatedEvent",
        "ErrorResponse",
    ] {
        if !checked.contains(name) {
            missing.push(name.to_string());
        }
    }
    assert!(
        missing.is_empty(),
        "not seen: {missing:?}\nseen: {checked:?}"
    );
    // The transcript is the one checked: re-check it whole (it must still conform).
    for message in client.sent.iter().chain(&client.received) {
        schema::assert_conforms(message);
    }
    client.disconnect();
    assert!(schema::checked().contains("DisconnectResponse"));
}

/// The first message received of a definition.
fn first_of<'a>(client: &'a Client, definition: &str) -> &'a Value {
    client
        .received
        .iter()
        .find(|m| schema::definition_of(m) == definition)
        .unwrap_or_else(|| panic!("no {definition} in the transcript"))
}

#[test]
fn the_check_refuses_misnamed_mistyped_and_missing_fields() {
    let client = full_session();

    // A misnamed field in an event body.
    let stopped = first_of(&client, "StoppedEvent").clone();
    assert!(schema::problems(&stopped).is_empty());
    let mut misnamed = stopped.clone();
    let thread = misnamed["body"]
        .as_object_mut()
        .unwrap()
        .remove("threadId")
        .unwrap();
    misnamed["body"]["threadID"] = thread;
    let problems = schema::problems(&misnamed).join("\n");
    assert!(problems.contains("`.body.threadID`"), "{problems}");

    // A misnamed capability (only optional fields: the field walk must catch it).
    let initialize = first_of(&client, "InitializeResponse").clone();
    assert!(schema::problems(&initialize).is_empty());
    let mut misnamed = initialize.clone();
    misnamed["body"]["supportsStepback"] = json!(true);
    let problems = schema::problems(&misnamed).join("\n");
    assert!(problems.contains("`.body.supportsStepback`"), "{problems}");

    // A mistyped field deep in a response, and a missing required one.
    let stack = first_of(&client, "StackTraceResponse").clone();
    assert!(schema::problems(&stack).is_empty());
    let mut mistyped = stack.clone();
    mistyped["body"]["stackFrames"][0]["line"] = json!("12");
    assert!(!schema::problems(&mistyped).is_empty());
    let mut missing = stack.clone();
    missing["body"]["stackFrames"][0]
        .as_object_mut()
        .unwrap()
        .remove("name");
    let problems = schema::problems(&missing).join("\n");
    assert!(problems.contains("name"), "{problems}");

    // A field of a request the tests send, misnamed.
    let request = client
        .sent
        .iter()
        .find(|m| m["command"] == "setBreakpoints")
        .unwrap()
        .clone();
    assert!(schema::problems(&request).is_empty());
    let mut misnamed = request.clone();
    misnamed["arguments"]["breakpoints"][0]["hitcondition"] = json!("2");
    let problems = schema::problems(&misnamed).join("\n");
    assert!(
        problems.contains("`.arguments.breakpoints[0].hitcondition`"),
        "{problems}"
    );

    // `launch`'s arguments are implementation specific: ours pass.
    let launch = client
        .sent
        .iter()
        .find(|m| m["command"] == "launch")
        .unwrap();
    assert!(schema::problems(launch).is_empty());
    client.disconnect();
}
