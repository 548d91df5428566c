//! Coverage (issue 22): one test per counted item with small machines.

mod support;

use lf_run::coverage::{Coverage, Key, Position, Unit, What};
use lf_run::source::Part;
use lf_run::Options;
use std::path::PathBuf;
use support::*;

fn covered(texts: &[&str], world: &str, memo: bool) -> Coverage {
    covered_run(texts, world, memo)
        .coverage()
        .expect("coverage is on")
}

fn covered_run(texts: &[&str], world: &str, memo: bool) -> lf_run::Runner {
    let options = Options {
        max_time_ms: 1_000,
        ..Options::default()
    };
    let mut runner = runner(texts, world, serde_json::json!({}), options);
    runner.set_memo(memo);
    runner.set_coverage(true).expect("coverage turns on");
    let end = runner.run(&mut |_| {});
    assert!(matches!(end, lf_run::End::Port { .. }), "{end:?}");
    runner
}

fn key(file: &str, state: &str, what: What) -> Key {
    Key {
        unit: Unit::File(PathBuf::from(format!("{file}.lf"))),
        state: state.to_string(),
        what,
    }
}

/// The count of an item that must exist.
fn count(coverage: &Coverage, file: &str, state: &str, what: What) -> u64 {
    let key = key(file, state, what);
    match coverage.items.get(&key) {
        Some(item) => item.count,
        None => panic!("no item {key:?} in {:#?}", coverage.items.keys()),
    }
}

fn line_of(coverage: &Coverage, file: &str, state: &str, what: What) -> u32 {
    match &coverage.items[&key(file, state, what)].position {
        Position::Source { line, .. } => *line,
        other => panic!("{other:?}"),
    }
}

const TWO_PORTS: &str = r#"m {
  port done variable ~= nil and variable >= 3
  port never false
  variableType int
  action true @{ setVariable((variable or 0) + 1) }@
}"#;

#[test]
fn a_port_never_taken_and_a_condition_never_true_count_zero() {
    let coverage = covered(&[TWO_PORTS], "", true);
    assert_eq!(count(&coverage, "m", "m", What::State), 1);
    assert_eq!(count(&coverage, "m", "m", What::Port(0)), 1);
    assert_eq!(count(&coverage, "m", "m", What::Port(1)), 0);
    // Counted per activation: `done` was false in three steps of the one activation.
    let port = |i, outcome| What::Condition(Part::Port(i), outcome);
    assert_eq!(count(&coverage, "m", "m", port(0, true)), 1);
    assert_eq!(count(&coverage, "m", "m", port(0, false)), 1);
    assert_eq!(count(&coverage, "m", "m", port(1, true)), 0);
    assert_eq!(count(&coverage, "m", "m", port(1, false)), 1);
    // Positions: the `port` keyword of each port.
    assert_eq!(line_of(&coverage, "m", "m", What::Port(1)), 3);
}

#[test]
fn an_action_condition_never_false_and_the_actions_run() {
    let coverage = covered(&[TWO_PORTS], "", true);
    let action = |outcome| What::Condition(Part::ActionCondition(0), outcome);
    assert_eq!(count(&coverage, "m", "m", action(true)), 1);
    assert_eq!(count(&coverage, "m", "m", action(false)), 0);
    assert_eq!(count(&coverage, "m", "m", What::Script(Part::Action(0))), 1);
    assert_eq!(
        count(&coverage, "m", "m", What::Line(Part::Action(0), 1)),
        1
    );
}

const BRANCHES: &str = r#"m {
  port done result ~= nil
  parameterType { int x; }
  resultType int
  entry @{
    local x = parameter.x
    if x > 0 then
      setResult(1)
    else
      setResult(2)
    end
  }@
} where { x: 1; }"#;

#[test]
fn a_lua_line_in_an_else_never_run_counts_zero_and_the_denominator_is_exact() {
    let coverage = covered(&[BRANCHES], "", true);
    let lines: Vec<(u32, u32, u64)> = coverage
        .items
        .iter()
        .filter_map(|(key, item)| match (key.what, &item.position) {
            (What::Line(Part::Entry, lua), Position::Source { line, .. }) => {
                Some((lua, *line, item.count))
            }
            _ => None,
        })
        .collect();
    // Lua lines 1-6 of the entry are .lf lines 6-11; `else` has no code of its own.
    assert_eq!(
        lines,
        vec![(1, 6, 1), (2, 7, 1), (3, 8, 1), (5, 10, 0), (6, 11, 1)]
    );
    assert_eq!(count(&coverage, "m", "m", What::Script(Part::Entry)), 1);
    assert_eq!(count(&coverage, "m", "m", What::Where), 1);
}

#[test]
fn barriers_count_when_they_fire_and_a_join_waiting_for_a_branch_does_not() {
    let machine = r#"m {
  port done child("after").port("ok")
  --> barrier fork { -> slow -> fast }
  slow {
    port ok variable ~= nil and variable >= 5 -> join
    variableType int
    action true @{ setVariable((variable or 0) + 1) }@
  }
  fast { port ok true -> join }
  barrier join { -> after }
  barrier never { -> after }
  after { port ok true }
}"#;
    let coverage = covered(&[machine], "", true);
    assert_eq!(count(&coverage, "m", "m.fork", What::State), 1);
    assert_eq!(count(&coverage, "m", "m.join", What::State), 1);
    assert_eq!(count(&coverage, "m", "m.never", What::State), 0);
    assert_eq!(line_of(&coverage, "m", "m.join", What::State), 10);
    assert_eq!(count(&coverage, "m", "m.after", What::State), 1);
}

#[test]
fn a_linked_machine_counts_in_its_own_file_once_per_activation_of_each_link() {
    let lib = "lib {\n  port ok result ~= nil\n  port bad false\n  resultType float\n  parameterType { float a; }\n  action true @{ setResult(parameter.a) }@\n} where { a: 1; }";
    let app = "app {\n  port done child(\"second\").port(\"ok\")\n  --> first <- lib {\n    port ok -> second\n  } where { a: 2; }\n  second <- lib {} where { a: 3; }\n  unused <- lib {} where { a: 4; }\n}";
    let coverage = covered(&[app, lib], "", true);
    assert_eq!(count(&coverage, "lib", "lib", What::State), 2);
    assert_eq!(count(&coverage, "lib", "lib", What::Port(0)), 2);
    assert_eq!(count(&coverage, "lib", "lib", What::Port(1)), 0);
    assert_eq!(count(&coverage, "lib", "lib", What::Where), 2);
    // The links are states of the app's file, with their `where`s.
    assert_eq!(count(&coverage, "app", "app.first", What::State), 1);
    assert_eq!(count(&coverage, "app", "app.second", What::Where), 1);
    assert_eq!(count(&coverage, "app", "app.unused", What::State), 0);
    assert_eq!(line_of(&coverage, "app", "app.second", What::State), 6);
    // And each link's ports, taken through that link: at the body's `port` when it connects
    // the port, else at the link's name.
    assert_eq!(count(&coverage, "app", "app.first", What::Port(0)), 1);
    assert_eq!(line_of(&coverage, "app", "app.first", What::Port(0)), 4);
    assert_eq!(count(&coverage, "app", "app.first", What::Port(1)), 0);
    assert_eq!(line_of(&coverage, "app", "app.first", What::Port(1)), 3);
    assert_eq!(count(&coverage, "app", "app.second", What::Port(0)), 1);
    assert_eq!(count(&coverage, "app", "app.unused", What::Port(0)), 0);
    // Nothing of the library is counted in the app's file.
    assert!(!coverage
        .items
        .keys()
        .any(|k| k.unit == Unit::File("app.lf".into()) && k.state.starts_with("lib")));
}

#[test]
fn pre_emption_is_counted_on_the_state_left_without_its_own_port() {
    let machine = r#"m {
  port done child("a").port("ok")
  --> barrier go { -> a -> b }
  a { port ok true }
  b { port ok false }
}"#;
    let coverage = covered(&[machine], "", true);
    let b = &coverage.items[&key("m", "m.b", What::State)];
    assert_eq!((b.count, b.preempted), (1, 1));
    assert_eq!(count(&coverage, "m", "m.b", What::Port(0)), 0);
}

#[test]
fn counts_are_the_same_with_and_without_the_memo() {
    let machine = r#"m {
  port done child("c").port("ok")
  parameterType { bool x; }
  --> c {
    port ok variable ~= nil and variable >= 50
    variableType int
    action true @{ setVariable((variable or 0) + 1) }@
  }
  action true @{
    if parameter.x then
      print("x")
    end
  }@
} where { x: true; }"#;
    let memoised = covered_run(&[machine], "", true);
    // The root's action is replayed from its memo in most steps.
    assert!(memoised.memo_hits() > 40, "{}", memoised.memo_hits());
    let with = memoised.coverage().expect("coverage is on");
    let without = covered(&[machine], "", false);
    assert_eq!(with, without);
    assert_eq!(count(&with, "m", "m", What::Line(Part::Action(0), 2)), 1);
}

#[test]
fn merging_adds_counts_and_keeps_every_item() {
    let mut total = covered(&[TWO_PORTS], "", true);
    let items = total.items.len();
    total.merge(covered(&[TWO_PORTS], "", true));
    assert_eq!(total.items.len(), items);
    assert_eq!(count(&total, "m", "m", What::State), 2);
    assert_eq!(count(&total, "m", "m", What::Port(1)), 0);
}
