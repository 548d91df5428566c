//! `lfc dap` stepping end to end: next / stepIn / stepOut forwards, and stepBack /
//! reverseContinue landing exactly where the forward run was (same stack, same variables).

mod support;

use serde_json::{json, Value};
use support::{fixture, value_of, Client};

/// Each frame's name and line, and every scope's (name, variables).
type Picture = Vec<(String, Value, Vec<(String, Vec<(String, String)>)>)>;

/// Everything a stop shows.
fn picture(client: &mut Client, thread: i64) -> Picture {
    let frames = client.stack(thread);
    frames
        .iter()
        .map(|f| {
            let scopes = client.scope_variables(f["id"].as_i64().unwrap());
            (
                f["name"].as_str().unwrap().to_string(),
                f["line"].clone(),
                scopes,
            )
        })
        .collect()
}

#[test]
fn next_step_in_step_out() {
    let mut client = Client::start();
    let file = fixture("counter.lf");
    client.launch(json!({ "program": file, "stopOnEntry": true }));
    client.request("configurationDone", json!({}));
    let stopped = client.stopped();
    assert_eq!(stopped["reason"], "entry");
    let thread = stopped["threadId"].as_i64().unwrap();
    // The entry is the first position: the root's activation (line 2), before its `entry`.
    let frames = client.stack(thread);
    assert_eq!(frames[0]["line"], 2);
    let scopes = client.scope_variables(frames[0]["id"].as_i64().unwrap());
    assert_eq!(value_of(&scopes, "State", "variable"), Some("nil"));
    // stepIn: the entry's start (line 6), then its first Lua line (7).
    client.request("stepIn", json!({ "threadId": thread }));
    client.stopped();
    assert_eq!(client.stack(thread)[0]["line"], 6);
    client.request("stepIn", json!({ "threadId": thread }));
    client.stopped();
    let frames = client.stack(thread);
    assert_eq!(frames[0]["line"], 7);
    assert!(
        frames[0]["name"].as_str().unwrap().contains("Lua line"),
        "{frames:#?}"
    );
    // next: the next line of the same script (8).
    client.request("next", json!({ "threadId": thread }));
    client.stopped();
    let frames = client.stack(thread);
    assert_eq!(frames[0]["line"], 8);
    let scopes = client.scope_variables(frames[0]["id"].as_i64().unwrap());
    assert_eq!(value_of(&scopes, "Locals", "start"), Some("0"));
    // stepOut from Lua: the state's next position outside that script (not a Lua frame).
    client.request("stepOut", json!({ "threadId": thread }));
    client.stopped();
    let frames = client.stack(thread);
    assert_eq!(frames[0]["name"], "counter", "{frames:#?}");
    // stepOut from the state: until `counter` leaves (through `done`, variable 5).
    client.request("stepOut", json!({ "threadId": thread }));
    client.stopped();
    let frames = client.stack(thread);
    let scopes = client.scope_variables(frames.last().unwrap()["id"].as_i64().unwrap());
    assert_eq!(
        value_of(&scopes, "State", "variable"),
        Some("5"),
        "{scopes:#?}"
    );
    client.disconnect();
}

#[test]
fn step_back_and_reverse_continue_land_where_the_forward_run_was() {
    let mut client = Client::start();
    let file = fixture("counter.lf");
    let thread = client.run_to(&file, &[12]);
    let first = picture(&mut client, thread);
    // Forward: the breakpoint in step 2, and one position further.
    client.request("continue", json!({ "threadId": thread }));
    client.stopped();
    let second = picture(&mut client, thread);
    assert_ne!(first, second);
    client.request("stepIn", json!({ "threadId": thread }));
    client.stopped();
    // stepBack: the hit in step 2, exactly as seen going forward.
    client.request("stepBack", json!({ "threadId": thread }));
    assert_eq!(client.stopped()["reason"], "step");
    assert_eq!(picture(&mut client, thread), second);
    // reverseContinue: the previous hit of the breakpoint, the first stop.
    client.request("reverseContinue", json!({ "threadId": thread }));
    assert_eq!(client.stopped()["reason"], "breakpoint");
    assert_eq!(picture(&mut client, thread), first);
    // And forwards again to the second hit.
    client.request("continue", json!({ "threadId": thread }));
    client.stopped();
    assert_eq!(picture(&mut client, thread), second);
    // reverseContinue with no earlier hit ends at the start.
    client.request("reverseContinue", json!({ "threadId": thread }));
    client.stopped();
    client.request("reverseContinue", json!({ "threadId": thread }));
    assert_eq!(client.stopped()["reason"], "entry");
    client.disconnect();
}

#[test]
fn conditions_hit_counts_and_logpoints() {
    let mut client = Client::start();
    let file = fixture("counter.lf");
    client.launch(json!({ "program": file }));
    client.request(
        "setBreakpoints",
        json!({ "source": { "path": file }, "breakpoints": [
            { "line": 13, "condition": "after == 3" },
            { "line": 11, "logMessage": "variable is {variable}" },
        ] }),
    );
    client.request("configurationDone", json!({}));
    let thread = client.stopped()["threadId"].as_i64().unwrap();
    let frames = client.stack(thread);
    let scopes = client.scope_variables(frames[0]["id"].as_i64().unwrap());
    assert_eq!(value_of(&scopes, "Locals", "after"), Some("3"));
    assert!(
        client.output().contains("variable is 0\n"),
        "{}",
        client.output()
    );
    assert!(
        client.output().contains("variable is 2\n"),
        "{}",
        client.output()
    );
    // An LF condition in the state's scope, and a hit count: the 2nd time it holds.
    client.request(
        "setBreakpoints",
        json!({ "source": { "path": file }, "breakpoints": [
            { "line": 10, "condition": "variable >= 0", "hitCondition": "2" },
        ] }),
    );
    client.request("continue", json!({ "threadId": thread }));
    client.stopped();
    let frames = client.stack(thread);
    let scopes = client.scope_variables(frames[0]["id"].as_i64().unwrap());
    assert_eq!(
        value_of(&scopes, "State", "variable"),
        Some("4"),
        "{scopes:#?}"
    );
    client.disconnect();
}

#[test]
fn reverse_continue_reaches_a_hit_in_the_first_step() {
    let mut client = Client::start();
    let file = fixture("counter.lf");
    client.launch(json!({ "program": file }));
    // Line 2: the root's header, hit once, in step 0 (its activation).
    client.set_breakpoints(&file, &[2]);
    client.request("configurationDone", json!({}));
    let stopped = client.stopped();
    assert_eq!(stopped["reason"], "breakpoint");
    let thread = stopped["threadId"].as_i64().unwrap();
    let first = picture(&mut client, thread);
    client.request("next", json!({ "threadId": thread }));
    client.stopped();
    client.request("next", json!({ "threadId": thread }));
    client.stopped();
    client.request("reverseContinue", json!({ "threadId": thread }));
    assert_eq!(client.stopped()["reason"], "breakpoint");
    assert_eq!(picture(&mut client, thread), first);
    client.disconnect();
}

#[test]
fn a_changed_local_stays_changed_when_stepping_back_and_forth() {
    let mut client = Client::start();
    let file = fixture("counter.lf");
    let thread = client.run_to(&file, &[12]);
    // Step 1, line 12: before = 0; make it 2, so the step ends with variable 3.
    let lua = client.stack(thread)[0]["id"].as_i64().unwrap();
    let locals = client.request("scopes", json!({ "frameId": lua }))["scopes"][0]
        ["variablesReference"]
        .as_i64()
        .unwrap();
    client.request(
        "setVariable",
        json!({ "variablesReference": locals, "name": "before", "value": "2" }),
    );
    // Line 13 of steps 1 and 2: after = 3, then 4.
    client.set_breakpoints(&file, &[13]);
    client.request("continue", json!({ "threadId": thread }));
    client.stopped();
    let after = |client: &mut Client| {
        let frame = client.stack(thread)[0]["id"].as_i64().unwrap();
        let scopes = client.scope_variables(frame);
        value_of(&scopes, "Locals", "after").map(str::to_string)
    };
    assert_eq!(after(&mut client).as_deref(), Some("3"));
    let step_1 = picture(&mut client, thread);
    client.request("continue", json!({ "threadId": thread }));
    client.stopped();
    assert_eq!(after(&mut client).as_deref(), Some("4"));
    let step_2 = picture(&mut client, thread);
    // Back and forwards again: the change is part of the run now, replayed, not the
    // original run (which would show 1 and 2).
    client.request("reverseContinue", json!({ "threadId": thread }));
    client.stopped();
    assert_eq!(picture(&mut client, thread), step_1);
    client.request("continue", json!({ "threadId": thread }));
    client.stopped();
    assert_eq!(picture(&mut client, thread), step_2);
    client.set_breakpoints(&file, &[]);
    // And the changed run ends sooner: 3, 4, 5.
    client.request("continue", json!({ "threadId": thread }));
    assert_eq!(client.event("exited")["body"]["exitCode"], 0);
    let output = client.output();
    assert_eq!(output.matches("counted to 5").count(), 1, "{output}");
    client.disconnect();
}

#[test]
fn a_changed_variable_is_seen_from_the_next_step_and_replayed() {
    let mut client = Client::start();
    let file = fixture("counter.lf");
    client.launch(json!({ "program": file, "stopOnEntry": true }));
    client.request("configurationDone", json!({}));
    let thread = client.stopped()["threadId"].as_i64().unwrap();
    // The root's activation in step 0. Make `variable` 3 after step 0: step 1 counts to 4.
    let state = client.stack(thread)[0]["id"].as_i64().unwrap();
    let scopes = client.request("scopes", json!({ "frameId": state }))["scopes"].clone();
    let reference = scopes
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["name"] == "State")
        .unwrap()["variablesReference"]
        .as_i64()
        .unwrap();
    let set = client.request(
        "setVariable",
        json!({ "variablesReference": reference, "name": "variable", "value": "3" }),
    );
    assert_eq!(set["value"], "3");
    // Seen from the next step: step 1's action counts to 4.
    client.set_breakpoints(&file, &[13]);
    client.request("continue", json!({ "threadId": thread }));
    client.stopped();
    let after = picture(&mut client, thread);
    assert_eq!(
        value_of(&after[0].2, "Locals", "after"),
        Some("4"),
        "{after:#?}"
    );
    client.request("stepBack", json!({ "threadId": thread }));
    client.stopped();
    client.request("stepIn", json!({ "threadId": thread }));
    client.stopped();
    assert_eq!(picture(&mut client, thread), after);
    client.disconnect();
}

#[test]
fn reverse_continue_judges_conditions_and_keeps_logpoints_quiet() {
    let mut client = Client::start();
    let file = fixture("counter.lf");
    client.launch(json!({ "program": file }));
    client.request(
        "setBreakpoints",
        json!({ "source": { "path": file }, "breakpoints": [{ "line": 12, "condition": "before == 3" }] }),
    );
    client.request("configurationDone", json!({}));
    let thread = client.stopped()["threadId"].as_i64().unwrap();
    let frames = client.stack(thread);
    let scopes = client.scope_variables(frames[0]["id"].as_i64().unwrap());
    assert_eq!(value_of(&scopes, "Locals", "before"), Some("3"));
    // Back to the one earlier step where the new condition holds; the logpoint stays quiet.
    client.request(
        "setBreakpoints",
        json!({ "source": { "path": file }, "breakpoints": [
            { "line": 11, "logMessage": "passing {variable}" },
            { "line": 12, "condition": "before == 1" },
        ] }),
    );
    client.request("reverseContinue", json!({ "threadId": thread }));
    assert_eq!(client.stopped()["reason"], "breakpoint");
    let frames = client.stack(thread);
    assert_eq!(frames[0]["line"], 12);
    let scopes = client.scope_variables(frames[0]["id"].as_i64().unwrap());
    assert_eq!(value_of(&scopes, "Locals", "before"), Some("1"));
    assert!(!client.output().contains("passing"), "{}", client.output());
    // Forwards again, the logpoint speaks.
    client.request("continue", json!({ "threadId": thread }));
    client.event("exited");
    assert!(
        client.output().contains("passing 2\n"),
        "{}",
        client.output()
    );
    client.disconnect();
}

/// Where a stop is: each frame's name and line.
fn place(client: &mut Client, thread: i64) -> Vec<(String, Value)> {
    client
        .stack(thread)
        .iter()
        .map(|f| (f["name"].as_str().unwrap().to_string(), f["line"].clone()))
        .collect()
}

/// From the entry, `stepIn` `count` times (or to the end), recording every stop of every
/// thread; then `stepBack` as many times: the same stops in reverse order, the same stacks and
/// variables.
fn step_in_then_back(mut launch: Value, count: usize) {
    let mut client = Client::start();
    launch["stopOnEntry"] = json!(true);
    client.launch(launch);
    client.request("configurationDone", json!({}));
    let mut thread = client.stopped()["threadId"].as_i64().unwrap();
    let mut forward = vec![(thread, picture(&mut client, thread))];
    for _ in 0..count {
        client.request("stepIn", json!({ "threadId": thread }));
        let Some(stopped) = client.stopped_or_exited() else {
            break;
        };
        thread = stopped["threadId"].as_i64().unwrap();
        forward.push((thread, picture(&mut client, thread)));
    }
    assert!(forward.len() > 10, "too few stops: {}", forward.len());
    let mut lines: Vec<&Value> = forward.iter().map(|(_, p)| &p[0].1).collect();
    lines.dedup();
    assert!(lines.len() > 5, "the stops are not positions: {lines:?}");
    for (i, (thread, expected)) in forward.iter().enumerate().rev().skip(1) {
        client.request("stepBack", json!({ "threadId": thread }));
        let stopped = client.stopped();
        let at = stopped["threadId"].as_i64().unwrap();
        assert_eq!(at, *thread, "stop {i}: thread");
        let seen = picture(&mut client, at);
        assert_eq!(
            &seen,
            expected,
            "stop {i} going back differs (now at {:?})",
            place(&mut client, at)
        );
    }
    // Before the first position there is none: stepBack stays at the entry.
    let first = forward[0].clone();
    client.request("stepBack", json!({ "threadId": first.0 }));
    assert_eq!(client.stopped()["reason"], "entry");
    assert_eq!(picture(&mut client, first.0), first.1);
    client.disconnect();
}

fn grip_file() -> String {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../examples/motion_lib/sources/grip.lf");
    std::fs::canonicalize(path).unwrap().display().to_string()
}

#[test]
fn step_back_undoes_step_in_on_grip() {
    step_in_then_back(
        json!({ "program": grip_file(), "world": fixture("grasp_later.toml") }),
        40,
    );
}

#[test]
fn step_back_undoes_step_in_on_a_barrier_with_two_branches() {
    step_in_then_back(json!({ "program": fixture("par.lf") }), 40);
}

#[test]
fn step_back_undoes_step_in_on_a_linked_machine() {
    let library = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples");
    step_in_then_back(
        json!({
            "program": fixture("linked.lf"),
            "world": fixture("grasp_later.toml"),
            "libPath": std::fs::canonicalize(library).unwrap().display().to_string(),
        }),
        40,
    );
}

#[test]
fn next_from_a_lua_line_goes_to_the_states_ports_and_step_back_to_the_line_before() {
    let mut client = Client::start();
    let file = grip_file();
    client.launch(json!({ "program": file, "world": fixture("grasp_later.toml") }));
    client.set_breakpoints(&file, &[36]);
    client.request("configurationDone", json!({}));
    let thread = client.stopped()["threadId"].as_i64().unwrap();
    // From `setResult` (line 36), over the rest of the script (Lua may report the lines its
    // jumps land on) to `close`'s port `held` (line 16): never another state on the way.
    let mut frames = Vec::new();
    for _ in 0..4 {
        client.request("next", json!({ "threadId": thread }));
        assert_eq!(client.stopped()["reason"], "step");
        frames = client.stack(thread);
        let name = frames[0]["name"].as_str().unwrap().to_string();
        assert!(
            name.starts_with("close.") || name == "grip.close",
            "{frames:#?}"
        );
        if name == "grip.close" {
            break;
        }
    }
    assert_eq!(frames[0]["name"], "grip.close", "{frames:#?}");
    assert_eq!(frames[0]["line"], 16, "{frames:#?}");
    // Back over the lines Lua reported to the setResult line, and back again: the Lua line
    // before it (35, the `if`).
    for _ in 0..4 {
        client.request("stepBack", json!({ "threadId": thread }));
        client.stopped();
        if client.stack(thread)[0]["line"] == 36 {
            break;
        }
    }
    assert_eq!(client.stack(thread)[0]["line"], 36);
    client.request("stepBack", json!({ "threadId": thread }));
    client.stopped();
    let frames = client.stack(thread);
    assert_eq!(frames[0]["line"], 35, "{frames:#?}");
    assert!(frames[0]["name"].as_str().unwrap().contains("Lua line"));
    client.disconnect();
}
