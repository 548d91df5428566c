//! One test per rule of spec §7, each with a small machine.

mod support;

use lf_run::{End, ErrorKind, Options, Place};
use support::*;

#[test]
fn actions_run_before_ports_on_the_same_condition() {
    let run = run(
        &[r#"m {
  port done true
  resultType { string why; }
  action true @{ setResult({ why = "the action ran first" }) }@
}"#],
        "",
    );
    match &run.end {
        End::Port { port, result } => {
            assert_eq!(port, "done");
            assert_eq!(result.to_string(), r#"{"why":"the action ran first"}"#);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn ports_are_tried_in_priority_order_and_the_first_true_one_fires() {
    let run = run(&["m {\n port a false\n port b true\n port c true\n}"], "");
    assert_eq!(ended_through(&run), Some("b"));
}

#[test]
fn actions_are_level_triggered_and_run_in_source_order() {
    let run = run(
        &[r#"m {
  port done variable ~= nil and variable.n >= 3
  variableType { int n; }
  action true @{ print("first") }@
  action true @{ setVariable({ n = (variable and variable.n or 0) + 1 }); print("second") }@
}"#],
        "",
    );
    let prints: Vec<&str> = lines_with(&run, "print").into_iter().collect();
    assert_eq!(prints.len(), 6, "{prints:?}");
    assert!(prints[0].ends_with("print first") && prints[1].ends_with("print second"));
    assert_eq!(ended_through(&run), Some("done"));
}

#[test]
fn a_port_pre_empts_children_innermost_first_then_runs_exit() {
    let run = run(
        &[r#"m {
  port stop child("outer").port("never") or variable == nil
  --> outer {
    port never false
    --> inner {
      port never false
      exit @{ print("inner exit") }@
    }
    exit @{ print("outer exit") }@
  }
  exit @{ print("m exit") }@
}"#],
        "",
    );
    let order: Vec<&str> = run
        .lines
        .iter()
        .filter(|l| l.contains("exit"))
        .map(|l| l.as_str())
        .collect();
    assert!(
        order[0].contains("m.outer.inner") && order[0].ends_with("print inner exit"),
        "{order:?}"
    );
    assert!(
        order[1].ends_with("m.outer.inner  exit (pre-empted)"),
        "{order:?}"
    );
    assert!(order[2].ends_with("print outer exit"), "{order:?}");
    assert!(
        order[3].ends_with("m.outer  exit (pre-empted)"),
        "{order:?}"
    );
    assert!(order[4].ends_with("print m exit"), "{order:?}");
    assert!(order[5].ends_with("m  exit -> stop"), "{order:?}");
}

#[test]
fn child_port_stays_true_after_leaving_and_the_destination_starts_next_step() {
    let run = run(
        &[r#"m {
  port done child("b").port("ok")
  --> a {
    port ok true -> b
    resultType int
    entry @{ setResult(7) }@
  }
  b {
    port ok true
    entry @{ print("a left through ok:", tostring(child == nil)) }@
  } where { seen: child("a").result; }
  action child("a").port("ok") @{ print("parent sees a.ok, a.result =", child("a").result) }@
}"#
        .replace(
            "} where { seen: child(\"a\").result; }",
            "  parameterType { int seen; }\n  } where { seen: child(\"a\").result; }",
        )
        .as_str()],
        "",
    );
    assert_eq!(
        ended_through(&run),
        Some("done"),
        "{}",
        run.lines.join("\n")
    );
    // a leaves at step 1, b is activated in the same step (with a's result) and first
    // evaluated at step 2; the parent's action sees a's port from step 2 on.
    let activate_b = lines_with(&run, "m.b  activate");
    assert_eq!(activate_b.len(), 1);
    assert!(
        activate_b[0].starts_with("0.001s") && activate_b[0].ends_with(r#"{"seen":7}"#),
        "{activate_b:?}"
    );
    let exit_b = lines_with(&run, "m.b  exit -> ok");
    assert!(exit_b[0].starts_with("0.002s"), "{exit_b:?}");
    let parent = lines_with(&run, "parent sees a.ok");
    assert!(
        parent[0].starts_with("0.002s") && parent[0].ends_with("a.result =\t7"),
        "{parent:?}"
    );
}

#[test]
fn where_is_evaluated_once_at_activation() {
    let run = run(
        &[r#"m {
  port done child("reader").port("ok")
  --> barrier go { -> counter -> reader }
  counter {
    port never false
    resultType int
    action true @{ setResult((result or 0) + 1) }@
  }
  reader {
    port ok variable ~= nil and variable >= 3
    parameterType { int seen; }
    variableType int
    action true @{ setVariable((variable or 0) + 1); printf("seen %1", parameter.seen) }@
  } where { seen: child("counter").result; }
}"#],
        "",
    );
    assert_eq!(ended_through(&run), Some("done"));
    // The counter grows every step; reader's parameter stays what it was at activation (nil).
    let prints = lines_with(&run, "print seen");
    assert_eq!(prints.len(), 3);
    assert!(prints.iter().all(|p| p.ends_with("seen nil")), "{prints:?}");
}

#[test]
fn variable_persists_across_activations_and_result_is_reset() {
    let run = run(
        &[r#"m {
  port done child("s").port("finished")
  --> s {
    port again result == nil and variable < 3 -> t
    port finished variable >= 3
    variableType int
    resultType int
    entry @{ setVariable((variable or 0) + 1); printf("entry %1 result %2", variable, result) }@
    action true @{ setResult(1) }@
  }
  t { port back true -> s }
}"#
        .replace(
            "port again result == nil and variable < 3 -> t",
            "port again variable < 3 -> t",
        )
        .as_str()],
        "",
    );
    assert_eq!(
        ended_through(&run),
        Some("done"),
        "{}",
        run.lines.join("\n")
    );
    let entries = lines_with(&run, "print entry");
    assert_eq!(entries.len(), 3);
    assert!(entries[2].ends_with("entry 3 result nil"), "{entries:?}");
}

#[test]
fn fork_starts_every_branch_and_join_waits_for_all_incoming() {
    let run = run(
        &[r#"m {
  port done child("after").port("ok")
  --> barrier fork { -> slow -> fast }
  slow {
    port ok variable ~= nil and variable >= 5 -> join
    variableType int
    action true @{ setVariable((variable or 0) + 1) }@
  }
  fast { port ok true -> join }
  barrier join { -> after }
  after { port ok true }
}"#],
        "",
    );
    assert_eq!(ended_through(&run), Some("done"));
    let fast = lines_with(&run, "m.fast  exit -> ok")[0].to_string();
    let slow = lines_with(&run, "m.slow  exit -> ok")[0].to_string();
    let after = lines_with(&run, "m.after  activate")[0].to_string();
    assert!(fast.starts_with("0.001s"), "{fast}");
    assert!(slow.starts_with("0.005s"), "{slow}");
    // The join activates its target only when the second branch arrives.
    assert!(after.starts_with("0.005s"), "{after}");
    assert_eq!(lines_with(&run, "m.join  activate").len(), 1);
}

#[test]
fn operation_status_is_per_activation() {
    let world = "[operations.arm.move]\nsuccess = {}\n";
    let run = run(
        &[r#"m {
  port done child("second").port("ok") or child("second").port("stale")
  --> first {
    port ok service("arm").operation("move").status == "success" -> second
    entry @{ service("arm").operation("move").call({}) }@
  }
  second {
    port stale service("arm").operation("move").status ~= nil
    port ok variable == 2
    variableType int
    action true @{ setVariable((variable or 0) + 1) }@
  }
}"#],
        world,
    );
    assert_eq!(ended_through(&run), Some("done"));
    assert_eq!(
        lines_with(&run, "m.second  exit -> ok").len(),
        1,
        "{}",
        run.lines.join("\n")
    );
    assert_eq!(lines_with(&run, "call arm.move({})").len(), 1);
    assert_eq!(lines_with(&run, "reply arm.move: success {}").len(), 1);
}

#[test]
fn an_incomplete_root_parameter_is_an_error_naming_the_field() {
    let run = run(
        &["m {\n  port done true\n  parameterType { float timeout; { float x; } pose; }\n} where { timeout: 1; }"],
        "",
    );
    let error = support::error(&run);
    assert_eq!(error.kind, ErrorKind::IncompleteParameter);
    assert!(
        error.message.contains("`m.pose` is missing"),
        "{}",
        error.message
    );
}

#[test]
fn a_value_from_lua_that_does_not_fit_is_a_type_error_with_its_position() {
    let run = run(
        &["m {\n  port done result ~= nil\n  resultType { [2]float q; }\n  action true @{\n    setResult({ q = { 1, \"two\" } })\n  }@\n}"],
        "",
    );
    let error = support::error(&run);
    assert_eq!(error.kind, ErrorKind::TypeMismatch);
    assert!(
        error.message.contains("`m.result.q[2]` is a string"),
        "{}",
        error.message
    );
    match &error.place {
        Some(Place::Source(l)) => assert_eq!((l.line, l.column), (5, 5), "{l}"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn an_endless_lua_loop_is_an_error_not_a_hang() {
    let options = Options {
        limits: lf_run::lua::Limits {
            instructions: 100_000,
            ..Default::default()
        },
        ..Options::default()
    };
    let run = run_with(
        &["m {\n  port done false\n  entry @{\n    local i = 0\n    while true do i = i + 1 end\n  }@\n}"],
        "",
        serde_json::json!({}),
        options,
    );
    let error = support::error(&run);
    assert_eq!(error.kind, ErrorKind::InstructionLimit);
    match &error.place {
        Some(Place::Source(l)) => assert_eq!(l.line, 5, "{l}"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn an_undefined_service_is_an_error_naming_it_and_its_condition() {
    let run = run(
        &["m {\n  port done\n    service(\"arm\").event(\"state\") ~= nil\n}"],
        "",
    );
    let error = support::error(&run);
    assert_eq!(error.kind, ErrorKind::Undefined);
    assert!(
        error.message.contains("event `state` of service `arm`"),
        "{}",
        error.message
    );
    match &error.place {
        Some(Place::Source(l)) => assert_eq!((l.line, l.column), (3, 5), "{l}"),
        other => panic!("{other:?}"),
    }
    let run = support::run(
        &["m {\n  port done false\n  entry @{\n    service(\"gripper\").operation(\"grasp\").call({})\n  }@\n}"],
        "",
    );
    let error = support::error(&run);
    assert_eq!(error.kind, ErrorKind::Undefined);
    assert!(
        error
            .message
            .contains("operation `grasp` of service `gripper`"),
        "{}",
        error.message
    );
    match &error.place {
        Some(Place::Source(l)) => assert_eq!(l.line, 4, "{l}"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn assigning_to_parameter_or_using_parent_is_an_error() {
    let run = run(
        &["m {\n  port done false\n  entry @{ parameter.x = 1 }@\n}"],
        "",
    );
    let error = support::error(&run);
    assert_eq!(error.kind, ErrorKind::Forbidden);
    assert!(error.message.contains("read-only"), "{}", error.message);
    let run = support::run(
        &["m {\n  port done false\n  entry @{ parameter = 1 }@\n}"],
        "",
    );
    assert_eq!(support::error(&run).kind, ErrorKind::Forbidden);
    let run = support::run(
        &["m {\n  port done false\n  entry @{ print(parent) }@\n}"],
        "",
    );
    assert!(support::error(&run).message.contains("reserved"));
}

#[test]
fn the_sandbox_has_no_io_os_require_load_or_debug_but_a_virtual_clock() {
    for (script, missing) in [
        ("io.write('x')", "io"),
        ("os.execute('true')", "execute"),
        ("require('x')", "require"),
        ("load('return 1')()", "load"),
        ("debug.traceback()", "debug"),
        ("dofile('x')", "dofile"),
    ] {
        let text = format!("m {{\n  port done false\n  entry @{{ {script} }}@\n}}");
        let run = run(&[text.as_str()], "");
        let error = support::error(&run);
        assert_eq!(error.kind, ErrorKind::Expression, "{script}: {error:?}");
        assert!(
            error.message.contains(missing),
            "{script}: {}",
            error.message
        );
    }
    let run = run(
        &["m {\n  port done result ~= nil\n  resultType float\n  action os.clock ~= nil @{ setResult(os.clock()) }@\n}"
            .replace("action os.clock ~= nil", "action true")
            .as_str()],
        "",
    );
    match &run.end {
        End::Port { result, .. } => assert_eq!(result.to_string(), "0.001"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn globals_live_on_between_a_states_scripts() {
    let run = run(
        &["m {\n  port done result\n  resultType bool\n  entry @{ started = os.clock() }@\n  action true @{ setResult(os.clock() - started >= 0.004) }@\n}"],
        "",
    );
    assert_eq!(ended_through(&run), Some("done"));
    assert_eq!(run.runner.time_ms(), 4);
}

#[test]
fn a_missing_machine_is_an_error_at_activation_and_a_stub_replaces_it() {
    let app = "app {\n  port done child(\"w\").port(\"success\")\n  resultType float\n  --> w <- lib_wait {} where 0.25\n  action child(\"w\").port(\"success\") @{ setResult(child(\"w\").result) }@\n}";
    let run = run(&[app], "");
    let error = support::error(&run);
    assert_eq!(error.kind, ErrorKind::Undefined);
    assert!(error.message.contains("`lib_wait`"), "{}", error.message);
    let world = "[stubs.lib_wait]\nlua = \"return { port = 'success', after = parameter, result = parameter * 2 }\"\n";
    let run = support::run(&[app], world);
    match &run.end {
        End::Port { port, result } => {
            assert_eq!(port, "done");
            assert_eq!(result.to_string(), "0.5");
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(run.runner.time_ms(), 251);
}

#[test]
fn links_run_the_linked_machine_with_its_defaults_under_the_where() {
    let lib = "lib {\n  port ok result ~= nil\n  parameterType { float a; float b; }\n  resultType float\n  action true @{ setResult(parameter.a + parameter.b) }@\n} where { a: 1; b: 2; }";
    let app = "app {\n  port done child(\"l\").port(\"ok\")\n  resultType float\n  --> l <- lib {} where { b: 10; }\n  action child(\"l\").port(\"ok\") @{ setResult(child(\"l\").result) }@\n}";
    let run = run(&[app, lib], "");
    match &run.end {
        End::Port { result, .. } => assert_eq!(result.to_string(), "11"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_run_without_a_root_port_times_out() {
    let options = Options {
        max_time_ms: 50,
        ..Options::default()
    };
    let run = run_with(
        &["m { port never false }"],
        "",
        serde_json::json!({}),
        options,
    );
    assert_eq!(run.end, End::TimedOut);
    assert_eq!(run.runner.time_ms(), 50);
}

#[test]
fn snapshots_replay_the_same_steps() {
    let texts = ["m {\n  port done variable ~= nil and variable >= 20\n  variableType int\n  action true @{ setVariable((variable or 0) + 1); print(variable) }@\n}"];
    let mut runner = runner(&texts, "", serde_json::json!({}), Options::default());
    runner.start();
    for _ in 0..5 {
        runner.step();
    }
    let saved = runner.snapshot().clone();
    let ahead: Vec<_> = (0..5).flat_map(|_| runner.step()).collect();
    runner.restore(saved);
    let again: Vec<_> = (0..5).flat_map(|_| runner.step()).collect();
    assert_eq!(ahead, again);
}
