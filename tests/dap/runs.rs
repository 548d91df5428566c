//! `lfc dap` end to end on barriers (threads), run-time errors (exception stops), services,
//! function breakpoints, broken launches and hostile input.

mod support;

use serde_json::json;
use support::{fixture, value_of, Client};

#[test]
fn barrier_branches_are_threads() {
    let mut client = Client::start();
    let file = fixture("par.lf");
    client.launch(json!({ "program": file }));
    // Line 13: `right`'s action.
    client.set_breakpoints(&file, &[13]);
    client.request("configurationDone", json!({}));
    let stopped = client.stopped();
    let threads = client.request("threads", json!({}))["threads"].clone();
    let names: Vec<&str> = threads
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["par", "par.left", "par.right"]);
    let right = threads[2]["id"].as_i64().unwrap();
    let left = threads[1]["id"].as_i64().unwrap();
    assert_eq!(stopped["threadId"], right);
    let frames = client.stack(right);
    let names: Vec<&str> = frames.iter().map(|f| f["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["par.right", "par"]);
    assert_eq!(frames[0]["line"], 13);
    let frames = client.stack(left);
    let names: Vec<&str> = frames.iter().map(|f| f["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["par.left", "par"]);
    // Once `left` has joined, its thread is gone.
    client.set_breakpoints(&file, &[]);
    client.request(
        "setFunctionBreakpoints",
        json!({ "breakpoints": [{ "name": "par.after" }] }),
    );
    client.request("continue", json!({ "threadId": right }));
    assert_eq!(client.stopped()["reason"], "function breakpoint");
    let threads = client.request("threads", json!({}))["threads"].clone();
    assert_eq!(threads.as_array().unwrap().len(), 1, "{threads:#}");
    client.disconnect();
}

#[test]
fn a_lua_error_is_an_exception_stop_at_its_line() {
    let mut client = Client::start();
    let file = fixture("broken.lf");
    let capabilities = client.launch(json!({ "program": file }));
    let filters = capabilities["exceptionBreakpointFilters"]
        .as_array()
        .unwrap();
    assert!(filters.iter().any(|f| f["filter"] == "runtime-errors"));
    client.request(
        "setExceptionBreakpoints",
        json!({ "filters": ["runtime-errors"] }),
    );
    client.request("configurationDone", json!({}));
    let stopped = client.stopped();
    assert_eq!(stopped["reason"], "exception");
    assert!(
        stopped["text"]
            .as_str()
            .unwrap()
            .contains("attempt to index"),
        "{stopped:#}"
    );
    let thread = stopped["threadId"].as_i64().unwrap();
    let frames = client.stack(thread);
    assert_eq!(frames[0]["line"], 8, "{frames:#?}");
    assert_eq!(frames[0]["source"]["path"], file);
    let scopes = client.scope_variables(frames.last().unwrap()["id"].as_i64().unwrap());
    assert_eq!(value_of(&scopes, "State", "variable"), Some("2"));
    client.request("continue", json!({ "threadId": thread }));
    assert_eq!(client.event("exited")["body"]["exitCode"], 1);
    client.disconnect();
}

#[test]
fn without_the_filter_an_error_ends_the_run() {
    let mut client = Client::start();
    client.launch(json!({ "program": fixture("broken.lf") }));
    client.request("setExceptionBreakpoints", json!({ "filters": [] }));
    client.request("configurationDone", json!({}));
    assert_eq!(client.event("exited")["body"]["exitCode"], 1);
    client.event("terminated");
    assert!(
        client.output().contains("broken.lf:8"),
        "{}",
        client.output()
    );
    client.disconnect();
}

#[test]
fn services_children_evaluate_and_error_ports() {
    let mut client = Client::start();
    let file = fixture("app.lf");
    client.launch(json!({ "program": file, "world": "gripper.toml" }));
    client.request(
        "setFunctionBreakpoints",
        json!({ "breakpoints": [{ "name": "app.place" }] }),
    );
    client.request("configurationDone", json!({}));
    let stopped = client.stopped();
    let thread = stopped["threadId"].as_i64().unwrap();
    let frames = client.stack(thread);
    let names: Vec<&str> = frames.iter().map(|f| f["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["app.place", "app"]);
    let root = frames[1]["id"].as_i64().unwrap();
    assert_eq!(
        client.evaluate(r#"child("grip").result.width"#, Some(root)),
        "0.018"
    );
    let scopes = client.scope_variables(root);
    let grip = value_of(&scopes, "Children", "grip").unwrap();
    assert!(grip.contains(r#""port":"ok""#), "{grip}");
    // The trace went to the Debug Console.
    assert!(
        client.output().contains("call gripper.grasp"),
        "{}",
        client.output()
    );
    client.disconnect();

    // The same machine with a gripper that finds nothing: `Error` fires.
    let mut client = Client::start();
    client.launch(json!({ "program": file, "world": "no_object.toml" }));
    client.request(
        "setExceptionBreakpoints",
        json!({ "filters": ["error-ports"] }),
    );
    client.request("configurationDone", json!({}));
    let stopped = client.stopped();
    assert_eq!(stopped["reason"], "exception");
    let thread = stopped["threadId"].as_i64().unwrap();
    let frames = client.stack(thread);
    assert_eq!(frames[0]["name"], "app.grip");
    assert_eq!(frames[0]["line"], 9, "the frame is at the port line");
    let scopes = client.scope_variables(frames[0]["id"].as_i64().unwrap());
    let services = value_of(&scopes, "Services", r#"gripper.operation("grasp")"#).unwrap();
    assert!(services.contains(r#""status":"error""#), "{services}");
    assert_eq!(
        client.evaluate(
            r#"service("gripper").operation("grasp").status"#,
            Some(frames[0]["id"].as_i64().unwrap())
        ),
        r#""error""#
    );
    client.disconnect();
}

#[test]
fn broken_launches_fail_with_the_diagnostics() {
    let mut client = Client::start();
    client.request("initialize", json!({ "adapterID": "lf" }));
    let message = client.failing("launch", json!({ "program": fixture("bad.lf") }));
    assert!(message.contains("bad.lf:2:19:"), "{message}");
    assert!(message.contains("error[LF"), "{message}");
    let message = client.failing("launch", json!({ "program": "nowhere.lf" }));
    assert!(message.contains("nowhere.lf"), "{message}");
    let message = client.failing(
        "launch",
        json!({ "program": fixture("counter.lf"), "world": "nowhere.toml" }),
    );
    assert!(message.contains("nowhere.toml"), "{message}");
    let message = client.failing("launch", json!({}));
    assert!(message.contains("program"), "{message}");
    let message = client.failing("launch", json!({ "program": 7 }));
    assert!(message.contains("bad arguments"), "{message}");
    // After all that, a good launch works.
    client.request(
        "launch",
        json!({ "program": fixture("counter.lf"), "stopOnEntry": true }),
    );
    client.event("initialized");
    client.request("configurationDone", json!({}));
    assert_eq!(client.stopped()["reason"], "entry");
    client.disconnect();
}

#[test]
fn ids_at_the_edges_of_their_types_get_errors() {
    let mut client = Client::start();
    client.launch(json!({ "program": fixture("counter.lf"), "stopOnEntry": true }));
    client.request("configurationDone", json!({}));
    let thread = client.stopped()["threadId"].as_i64().unwrap();
    let frame = client.stack(thread)[0]["id"].as_i64().unwrap();
    for id in [u32::MAX as i64, i64::MAX, i64::MIN, i64::MIN + 1, 0, -1] {
        let message = client.failing("scopes", json!({ "frameId": id }));
        assert!(message.contains(&format!("no frame {id} ")), "{message}");
        let message = client.failing(
            "evaluate",
            json!({ "expression": "variable", "frameId": id, "context": "repl" }),
        );
        assert!(message.contains(&format!("no frame {id} ")), "{message}");
        let message = client.failing("variables", json!({ "variablesReference": id }));
        assert!(message.contains(&id.to_string()), "{message}");
        let message = client.failing(
            "setVariable",
            json!({ "variablesReference": id, "name": "variable", "value": "1" }),
        );
        assert!(message.contains(&id.to_string()), "{message}");
        // A thread that is not there (any more) has no frames.
        let trace = client.request("stackTrace", json!({ "threadId": id }));
        assert_eq!(trace["totalFrames"], 0, "{trace:#}");
    }
    // The real frame still answers, and the run goes on.
    assert!(!client.scope_variables(frame).is_empty());
    client.request(
        "stackTrace",
        json!({ "threadId": thread, "startFrame": i64::MAX, "levels": i64::MAX }),
    );
    client.request("next", json!({ "threadId": thread }));
    assert_eq!(client.stopped()["reason"], "step");
    client.disconnect();
}

#[test]
fn hostile_input_gets_errors_never_a_crash() {
    let mut client = Client::start();
    // Before launch.
    let message = client.failing("stackTrace", json!({ "threadId": 1 }));
    assert!(
        message.contains("no program is being debugged"),
        "{message}"
    );
    // Unknown request, bad arguments.
    let message = client.failing("frobnicate", json!({}));
    assert!(message.contains("unknown request"), "{message}");
    client.request("initialize", json!({ "adapterID": "lf" }));
    client.request(
        "launch",
        json!({ "program": fixture("counter.lf"), "stopOnEntry": true }),
    );
    client.event("initialized");
    let message = client.failing("setBreakpoints", json!({ "source": "counter.lf" }));
    assert!(message.contains("bad arguments"), "{message}");
    client.request("configurationDone", json!({}));
    let thread = client.stopped()["threadId"].as_i64().unwrap();
    let message = client.failing("scopes", json!({ "frameId": 999 }));
    assert!(message.contains("999"), "{message}");
    let message = client.failing("variables", json!({ "variablesReference": -3 }));
    assert!(message.contains("-3"), "{message}");
    let message = client.failing("evaluate", json!({ "expression": "((( nonsense" }));
    assert!(!message.is_empty());
    let message = client.failing(
        "setExceptionBreakpoints",
        json!({ "filters": ["everything"] }),
    );
    assert!(message.contains("everything"), "{message}");
    // Malformed frames: a body that is not JSON, a header without a length, a bad length.
    client.send_raw(b"Content-Length: 5\r\n\r\n{{{{{");
    client.send_raw(b"X-Nonsense: yes\r\n\r\n");
    client.send_raw(b"Content-Length: many\r\n\r\n");
    let seq = client.send("threads", json!({}));
    let threads = client.response(seq);
    assert_eq!(threads["success"], true, "{threads:#}");
    let complaints = client
        .events
        .iter()
        .filter(|e| {
            e["event"] == "output"
                && e["body"]["output"]
                    .as_str()
                    .unwrap_or("")
                    .starts_with("lfc dap:")
        })
        .count();
    assert_eq!(complaints, 3, "{:#?}", client.events);
    // Still debugging.
    client.request("next", json!({ "threadId": thread }));
    assert_eq!(client.stopped()["reason"], "step");
    client.disconnect();
}

#[test]
fn the_stream_ending_ends_the_server() {
    let mut client = Client::start();
    client.request("initialize", json!({ "adapterID": "lf" }));
    client.send_raw(b"Content-Length: 100\r\n\r\n{\"seq\": 1");
    assert!(
        client.wait(),
        "lfc dap must exit cleanly when its input ends"
    );
}
