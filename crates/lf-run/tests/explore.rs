//! `lfc explore`'s search on small machines: each finding appears only under the choices that
//! cause it, counterexamples shrink, threads do not change the results, written tests fail.

mod support;

use lf_run::explore::choices::{Alternative, Decision, PointKey};
use lf_run::explore::{self, shrink, Kind, Report, Setup};
use lf_run::program::Program;
use lf_run::world::{Outcome, Reply};
use lf_run::Value;
use std::path::Path;
use support::Sources;

fn setup(texts: &[&str], world_text: &str, max_time_ms: u64) -> Setup {
    support::explore_setup(texts, world_text, max_time_ms)
}

fn explore_with(setup: &Setup, jobs: usize) -> Report {
    support::explore(setup, jobs)
}

fn kinds(report: &Report) -> Vec<Kind> {
    report.violations.iter().map(|v| v.finding.kind).collect()
}

fn summary(report: &Report) -> String {
    explore::report::human(report)
}

/// A grasp whose error nobody handles: the state waits for a success forever.
const UNHANDLED_ERROR: &str = r#"m {
  port Success child("grip").port("done")
  --> grip {
    port done service("gripper").operation("grasp").status == "success"
    entry @{ service("gripper").operation("grasp").call({ width = 0.02 }) }@
  }
}"#;

const GRASP_WORLD: &str = r#"
[operations.gripper.grasp]
delay = 0.5
success = { width = 0.021 }
"#;

#[test]
fn a_missing_error_connection_is_a_hang_only_when_the_operation_fails() {
    let report = explore_with(&setup(&[UNHANDLED_ERROR], GRASP_WORLD, 5_000), 1);
    assert_eq!(kinds(&report), vec![Kind::Hang], "{}", summary(&report));
    let violation = &report.violations[0];
    assert_eq!(violation.finding.state, "m.grip");
    let [decision] = violation.decisions() else {
        panic!("one choice expected: {}", summary(&report));
    };
    match &decision.chosen {
        Alternative::Reply(reply) => assert!(matches!(reply.outcome, Outcome::Error(_))),
        other => panic!("{other:?}"),
    }
    assert_eq!(report.exit_code(), 1);
    assert!(
        summary(&report).contains("waiting: `m.grip` on ports `done`"),
        "{}",
        summary(&report)
    );
    // Without failures the same machine is clean.
    let world = format!("{GRASP_WORLD}\n[explore]\nfail = false\n");
    let clean = explore_with(&setup(&[UNHANDLED_ERROR], &world, 5_000), 1);
    assert!(clean.violations.is_empty(), "{}", summary(&clean));
    assert_eq!(clean.exit_code(), 0);
}

/// A timer of 2 s races the reply: the timeout path forgets the error cause.
const RACE: &str = r#"m {
  port Success child("wait").port("done")
  port Error child("wait").port("late")
  resultType { string error_cause; }
  --> wait {
    port done service("arm").operation("move").status == "success"
    port late result ~= nil and result.expired
    resultType { bool expired; }
    entry @{
      started = os.clock()
      service("arm").operation("move").call({})
    }@
    action true @{ if os.clock() - started > 2 then setResult({ expired = true }) end }@
  }
}"#;

#[test]
fn a_race_between_a_timeout_and_a_late_reply_is_found_through_the_delays() {
    let world = "[operations.arm.move]\ndelay = 1\nsuccess = {}\n[explore]\nfail = false\n";
    let report = explore_with(&setup(&[RACE], world, 30_000), 1);
    assert_eq!(kinds(&report), vec![Kind::Result], "{}", summary(&report));
    let [decision] = report.violations[0].decisions() else {
        panic!("{}", summary(&report));
    };
    match &decision.chosen {
        Alternative::Reply(reply) => {
            assert!(matches!(reply.outcome, Outcome::Success(_)));
            assert!(reply.delay_ms > 2_000, "{reply:?}");
        }
        other => panic!("{other:?}"),
    }
    // Only the world's delay: no race.
    let nominal = format!("{world}delays = []\n");
    let clean = explore_with(&setup(&[RACE], &nominal, 30_000), 1);
    assert!(clean.violations.is_empty(), "{}", summary(&clean));
}

#[test]
fn a_reply_in_the_same_step_as_a_competing_timer_is_tried() {
    // Only a reply seen in the very step the timer fires leaves through `done` with the
    // timer's result already set (actions run before ports): a tie none of the fixed delays
    // (0.5 s, at once, 6 s) gives, found because the 6 s reply lost to the timer.
    let world = r#"
[operations.arm.move]
delay = 0.5
success = {}
[explore]
fail = false
error_cause = false
[[property]]
never = 'child("wait").port("done") and child("wait").result ~= nil and child("wait").result.expired'
"#;
    let report = explore_with(&setup(&[RACE], world, 30_000), 1);
    assert_eq!(kinds(&report), vec![Kind::Property], "{}", summary(&report));
    let [decision] = report.violations[0].decisions() else {
        panic!("{}", summary(&report));
    };
    let Alternative::Reply(reply) = &decision.chosen else {
        panic!("{decision:?}");
    };
    // The timer fires in the first step past 2 s: 2.001 s after the call in step 0.
    assert_eq!(reply.delay_ms, 2_001, "{}", summary(&report));
    // The reply one step earlier is tried as well, and is fine.
    let pinned = |delay_ms| {
        let mut d = decision.clone();
        d.chosen = Alternative::Reply(Reply {
            delay_ms,
            outcome: reply.outcome.clone(),
            latest_ms: None,
        });
        d
    };
    let setup = setup(&[RACE], world, 30_000);
    let before = shrink::replay(&setup, &[pinned(2_000)]).expect("replays");
    assert!(before.finding.is_none(), "{:?}", before.finding);
    let tie = shrink::replay(&setup, &[pinned(2_001)]).expect("replays");
    assert_eq!(tie.finding.map(|f| f.kind), Some(Kind::Property));
}

#[test]
fn a_delay_range_runs_at_its_min_and_is_explored_at_both_ends() {
    let world = |max: &str| {
        format!("[operations.arm.move]\ndelay = {{ min = 0.5, max = {max} }}\nsuccess = {{}}\n[explore]\nfail = false\n")
    };
    // Past the 2 s timer: the timeout path (its empty error cause) is found.
    let report = explore_with(&setup(&[RACE], &world("3"), 30_000), 1);
    assert_eq!(kinds(&report), vec![Kind::Result], "{}", summary(&report));
    // A range that ends before the timer: nothing to find (no 0 s or 6 s reply either).
    let clean = explore_with(&setup(&[RACE], &world("1.5"), 30_000), 1);
    assert!(clean.violations.is_empty(), "{}", summary(&clean));
    assert_eq!(clean.runs, 2, "min and max: {}", summary(&clean));
    // A run takes the min.
    let w = lf_run::World::parse(Path::new("w.toml"), &world("3")).expect("parses");
    let Some(lf_run::world::OperationSource::Replies(replies)) =
        w.operations.get(&("arm".to_string(), "move".to_string()))
    else {
        panic!()
    };
    assert_eq!(
        (replies[0].delay_ms, replies[0].latest_ms),
        (500, Some(3_000))
    );
    let error = lf_run::World::parse(
        Path::new("w.toml"),
        "[operations.arm.move]\ndelay = { min = 2, max = 1 }\nsuccess = {}\n",
    )
    .expect_err("min > max")
    .to_string();
    assert!(
        error.starts_with("w.toml:1:1:") && error.contains("`min` is greater than `max`"),
        "{error}"
    );
}

#[test]
fn an_alternative_event_source_is_tried_for_the_whole_run_and_written_into_the_test() {
    let machine = r#"m {
  port Success child("wait").port("open")
  --> wait {
    port open service("cell").event("door") ~= nil and service("cell").event("door").open
  }
}"#;
    let world = r#"
[events.cell.door]
value = { open = true }
[explore.events.cell.door]
alternatives = [{ at = [{ t = 0, value = { open = false } }, { t = 1, value = { open = true } }] }, { value = { open = false } }]
"#;
    let setup = setup(&[machine], world, 5_000);
    let report = explore_with(&setup, 1);
    assert_eq!(kinds(&report), vec![Kind::Hang], "{}", summary(&report));
    assert_eq!(
        report.runs,
        3,
        "the world's source and both alternatives: {}",
        summary(&report)
    );
    let [decision] = report.violations[0].decisions() else {
        panic!("{}", summary(&report));
    };
    assert!(
        matches!(&decision.chosen, Alternative::Event(Some(1), _)),
        "{decision:?}"
    );
    assert!(
        summary(&report).contains("event cell.door: alternative 2, value {\"open\":false}"),
        "{}",
        summary(&report)
    );
    // The written test pins the alternative and fails as the search found.
    let origin = explore::tests::Origin {
        machine: "m",
        parameter: &Value::Nil,
        world: None,
        max_time_ms: 5_000,
    };
    let text = explore::tests::test_file(&report.violations[0], 1, &origin, Path::new("tests"));
    assert!(
        text.contains("[test.events.cell.door]\nvalue = { open = false }"),
        "{text}"
    );
    let cases = lf_run::testing::parse_file(Path::new("tests/t.toml"), &text)
        .unwrap_or_else(|e| panic!("{e}\n{text}"));
    let sources = Sources::new(&[machine], &cases[0].world);
    let result = lf_run::testing::run(&cases[0], Program::build("m", &sources).unwrap(), false);
    assert!(
        result.failures.iter().any(|f| f.contains("hang")),
        "{:?}\n{text}",
        result.failures
    );
    // An alternative must name an event of the world, and cannot be Lua.
    for (text, message) in [
        ("[explore.events.cell.door]\nalternatives = [{ value = 1 }]\n", "does not define event `door`"),
        ("[events.cell.door]\nvalue = 1\n[explore.events.cell.door]\nalternatives = [{ lua = 'return 1' }]\n", "give `value` or `at`"),
        ("[events.cell.door]\nvalue = 1\n[explore.events.cell.door]\nalternatives = []\n", "is empty"),
    ] {
        let error = lf_run::World::parse(Path::new("w.toml"), text).expect_err(text).to_string();
        assert!(error.contains(message) && error.starts_with("w.toml:"), "{error}");
    }
}

/// The error path reads a result the failed child never set.
const ERROR_PATH: &str = r#"m {
  port Success child("grip").port("ok")
  port Error child("grip").port("failed")
  resultType { string error_cause; }
  --> grip {
    port ok service("gripper").operation("grasp").status == "success"
    port failed service("gripper").operation("grasp").status == "error"
    resultType { string reason; }
    entry @{ service("gripper").operation("grasp").call({}) }@
  }
  action child("grip").port("failed") @{
    setResult({ error_cause = "grip failed: " .. child("grip").result.reason })
  }@
}"#;

#[test]
fn a_lua_error_only_on_an_error_path_is_found() {
    let report = explore_with(&setup(&[ERROR_PATH], GRASP_WORLD, 5_000), 1);
    assert_eq!(kinds(&report), vec![Kind::Error], "{}", summary(&report));
    let violation = &report.violations[0];
    assert!(
        violation.finding.message.contains("index"),
        "{}",
        violation.finding.message
    );
    assert_eq!(violation.decisions().len(), 1);
    let place = violation.finding.place.as_ref().expect("placed");
    assert!(place.to_string().starts_with("m.lf:12:"), "{place}");
}

#[test]
fn a_barrier_that_never_joins_is_a_hang() {
    let machine = r#"m {
  port Success child("finish").port("done")
  --> barrier go {
    -> left
    -> right
  }
  left {
    port ok service("arm").operation("move").status == "success" -> both
    port failed service("arm").operation("move").status == "error"
    entry @{ service("arm").operation("move").call({}) }@
  }
  right {
    port ok true -> both
  }
  barrier both {
    -> finish
  }
  finish {
    port done true
  }
}"#;
    let world = "[operations.arm.move]\ndelay = 0.2\nsuccess = {}\n";
    let report = explore_with(&setup(&[machine], world, 5_000), 1);
    assert_eq!(kinds(&report), vec![Kind::Hang], "{}", summary(&report));
    // Nothing runs below the root: the join waits for `left`, which left through `failed`.
    let waits = &report.violations[0].finding.waits;
    assert_eq!(waits.len(), 1, "{}", summary(&report));
    assert_eq!(waits[0].state, "m");
}

#[test]
fn states_and_ports_no_run_reaches_are_dead_logic() {
    let machine = r#"m {
  port Success child("a").port("done")
  --> a {
    port done true
    port never false -> b
  }
  b {
    port done true
  }
}"#;
    let report = explore_with(&setup(&[machine], "", 1_000), 1);
    assert!(report.violations.is_empty());
    let dead: Vec<(String, Option<String>)> = report
        .dead
        .iter()
        .map(|d| (d.state.clone(), d.port.clone()))
        .collect();
    assert!(dead.contains(&("m.b".to_string(), None)), "{dead:?}");
    assert!(
        dead.contains(&("m.a".to_string(), Some("never".to_string()))),
        "{dead:?}"
    );
    assert!(!dead.contains(&("m.a".to_string(), None)), "{dead:?}");
    assert!(summary(&report).contains("state `m.b` is never activated"));
}

/// An arm move, then the unhandled grasp.
const MOVE_THEN_GRASP: &str = r#"m {
  port Success child("grip").port("done")
  --> approach {
    port ok service("arm").operation("move").status == "success" -> grip
    port failed service("arm").operation("move").status == "error"
    entry @{ service("arm").operation("move").call({}) }@
  }
  grip {
    port done service("gripper").operation("grasp").status == "success"
    entry @{ service("gripper").operation("grasp").call({}) }@
  }
}"#;

#[test]
fn shrinking_drops_choices_that_do_not_matter_and_simplifies_the_rest() {
    let world = format!("{GRASP_WORLD}\n[operations.arm.move]\ndelay = 1\nsuccess = {{}}\n");
    let setup = setup(&[MOVE_THEN_GRASP], &world, 5_000);
    let reply = |delay_ms, outcome| {
        Alternative::Reply(Reply {
            delay_ms,
            outcome,
            latest_ms: None,
        })
    };
    let empty = Value::Struct(Vec::new());
    let failed = Value::String("no".into());
    let decisions = vec![
        Decision {
            key: PointKey::Call {
                service: "arm".into(),
                operation: "move".into(),
                call: 1,
            },
            state: "m.approach".into(),
            step: 0,
            nominal: reply(1000, Outcome::Success(empty.clone())),
            chosen: reply(0, Outcome::Success(empty)),
        },
        Decision {
            key: PointKey::Call {
                service: "gripper".into(),
                operation: "grasp".into(),
                call: 1,
            },
            state: "m.grip".into(),
            step: 0,
            nominal: reply(500, Outcome::Success(Value::Nil)),
            chosen: reply(6000, Outcome::Error(failed.clone())),
        },
    ];
    let long = shrink::replay(&setup, &decisions).unwrap();
    let finding = long.finding.clone().expect("the long sequence breaks");
    assert_eq!(finding.kind, Kind::Hang);
    assert_eq!(long.used.len(), 2);
    let short = shrink::shrink(&setup, &decisions, &finding.identity).unwrap();
    let [only] = short.used.as_slice() else {
        panic!("{:?}", short.used);
    };
    assert_eq!(
        only.chosen,
        reply(500, Outcome::Error(failed)),
        "the grasp's error at the world's delay"
    );
}

#[test]
fn one_thread_and_two_report_the_same() {
    let world = format!("{GRASP_WORLD}\n[operations.arm.move]\ndelay = 1\nsuccess = {{}}\n");
    let setup = setup(&[MOVE_THEN_GRASP], &world, 5_000);
    let one = explore_with(&setup, 1);
    let two = explore_with(&setup, 2);
    assert!(!one.violations.is_empty());
    assert_eq!(support::report_lines(&one), support::report_lines(&two));
}

#[test]
fn a_written_counterexample_fails_under_lfc_test_and_passes_once_fixed() {
    let setup_unfixed = setup(&[UNHANDLED_ERROR], GRASP_WORLD, 5_000);
    let report = explore_with(&setup_unfixed, 1);
    let origin = explore::tests::Origin {
        machine: "m",
        parameter: &Value::Nil,
        world: None,
        max_time_ms: 5_000,
    };
    let dir = Path::new("tests");
    let text = explore::tests::test_file(&report.violations[0], 1, &origin, dir);
    assert!(text.contains("no_violation = true"), "{text}");
    let cases = lf_run::testing::parse_file(Path::new("tests/explore-m.toml"), &text)
        .unwrap_or_else(|e| panic!("{e}\n{text}"));
    let [case] = cases.as_slice() else { panic!() };
    let program = |machine: &str| {
        let sources = Sources::new(&[machine], &case.world);
        Program::build("m", &sources).unwrap()
    };
    let result = lf_run::testing::run(case, program(UNHANDLED_ERROR), false);
    assert!(!result.passed(), "{text}");
    assert!(result.failures[0].contains("hang"), "{:?}", result.failures);
    let fixed = r#"m {
  port Success child("grip").port("done")
  port Error child("grip").port("failed")
  resultType { string error_cause; }
  --> grip {
    port done service("gripper").operation("grasp").status == "success"
    port failed service("gripper").operation("grasp").status == "error"
    entry @{ service("gripper").operation("grasp").call({ width = 0.02 }) }@
  }
  action child("grip").port("failed") @{ setResult({ error_cause = "no grip" }) }@
}"#;
    let result = lf_run::testing::run(case, program(fixed), false);
    assert!(result.passed(), "{:?}", result.failures);
}

#[test]
fn a_stub_may_end_through_each_port_of_the_machine_it_replaces() {
    let app = r#"app {
  port Success child("wait").port("success")
  --> wait <- lib_wait {} where { seconds: 1; }
}"#;
    let lib = r#"lib_wait {
  port success true
  port error false
  parameterType { float seconds; }
  resultType { string error_cause; }
}"#;
    let world = "[stubs.lib_wait]\nport = \"success\"\nafter = 1\n";
    let report = explore_with(&setup(&[app, lib], world, 5_000), 1);
    assert_eq!(kinds(&report), vec![Kind::Hang], "{}", summary(&report));
    match &report.violations[0].decisions()[0].chosen {
        Alternative::Stub(end) => assert_eq!(end.port, "error"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn the_explore_section_is_validated_with_positions() {
    let error = lf_run::World::parse(
        Path::new("w.toml"),
        "[operations.a.b]\nsuccess = {}\n\n[explore.operations.a.c]\nfail = false\n",
    )
    .unwrap_err();
    assert_eq!(error.location.line, 4, "{error}");
    assert!(
        error.message.contains("does not define operation `c`"),
        "{error}"
    );
    let error =
        lf_run::World::parse(Path::new("w.toml"), "[explore]\ndelays = [-1]\n").unwrap_err();
    assert_eq!(error.location.line, 1, "{error}");
}
