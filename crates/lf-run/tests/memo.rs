//! Memoised conditions and script calls (src/engine/memo.rs): a replayed call has the effects
//! of running it, a run traces exactly as without the memo, and scripts whose outcome may
//! depend on more than their inputs are always run.

mod support;

use lf_run::{Options, Runner};
use support::*;

fn options() -> Options {
    Options {
        max_time_ms: 10_000,
        ..Options::default()
    }
}

fn trace(runner: &mut Runner) -> Vec<String> {
    let mut lines = Vec::new();
    runner.run(&mut |e| lines.push(e.to_string().trim().to_string()));
    lines
}

/// A machine whose scripts have every kind of effect, most of them with unchanged inputs.
const EFFECTS: &str = r#"m {
  port done child("counter").port("done")
  --> counter {
    port done variable ~= nil and variable.n >= 30
    variableType { int n; }
    action true @{ setVariable({ n = (variable and variable.n or 0) + 1 }) }@
  }
  resultType { int v; }
  variableType { int t; }
  action true @{ setResult({ v = 1 }) }@
  action true @{ setResult({ v = 2 }); print("tick", service("arm").event("state")) }@
  action true @{ phase = "seen"; printf("%1 %2", phase, child("counter").result) }@
  action service("arm").event("state") == "idle" @{ setVariable({ t = os.time() }) }@
}"#;

const ARM: &str = "[events.arm.state]\nvalue = \"idle\"\n";

#[test]
fn replayed_calls_have_the_effects_of_running_them() {
    let mut memoised = runner(&[EFFECTS], ARM, serde_json::json!({}), options());
    let mut unmemoised = runner(&[EFFECTS], ARM, serde_json::json!({}), options());
    unmemoised.set_memo(false);
    let (with, without) = (trace(&mut memoised), trace(&mut unmemoised));
    assert_eq!(with, without);
    // Each of the 31 steps (the last one ends through `done`) prints and sets the result twice.
    assert_eq!(lines_with_text(&with, "print tick").len(), 31, "{with:#?}");
    assert_eq!(
        lines_with_text(&with, r#"result = {"v":2}"#).len(),
        31,
        "{with:#?}"
    );
    assert_eq!(lines_with_text(&with, "print seen nil").len(), 31);
    assert!(memoised.memo_hits() > 100, "{}", memoised.memo_hits());
    assert_eq!(unmemoised.memo_hits(), 0);
    assert_eq!(memoised.snapshot(), unmemoised.snapshot());
}

#[test]
fn a_restored_snapshot_replays_first_event_reads() {
    let machine = r#"m {
  port never false
  action true @{ print(service("arm").event("state")) }@
}"#;
    let mut runner = runner(&[machine], ARM, serde_json::json!({}), options());
    runner.start();
    let start = runner.snapshot().clone();
    let first: Vec<String> = (0..3)
        .flat_map(|_| runner.step())
        .map(|e| e.to_string())
        .collect();
    runner.restore(start);
    let hits = runner.memo_hits();
    let again: Vec<String> = (0..3)
        .flat_map(|_| runner.step())
        .map(|e| e.to_string())
        .collect();
    assert_eq!(first, again);
    assert!(again[0].contains("event arm.state"), "{again:#?}");
    assert!(
        runner.memo_hits() > hits,
        "the replayed steps came from the memo"
    );
}

#[test]
fn a_script_that_writes_a_library_table_is_always_run() {
    let machine = r#"m {
  port never false
  action true @{ string.count = (string.count or 0) + 1 }@
  action true @{ print(string.count) }@
}"#;
    let mut runner = runner(&[machine], "", serde_json::json!({}), options());
    runner.start();
    let prints: Vec<String> = (0..4)
        .flat_map(|_| runner.step())
        .map(|e| e.to_string())
        .collect();
    let counts: Vec<&str> = prints
        .iter()
        .map(|l| l.trim().rsplit(' ').next().unwrap_or(""))
        .collect();
    assert_eq!(counts, ["1", "2", "3", "4"], "{prints:#?}");
}

#[test]
fn a_script_that_may_use_math_random_is_always_run() {
    let machine = r#"m {
  port never false
  action true @{ print(math.random(1000000000)) }@
}"#;
    let mut runner = runner(&[machine], "", serde_json::json!({}), options());
    runner.start();
    let prints: Vec<String> = (0..5)
        .flat_map(|_| runner.step())
        .map(|e| e.to_string())
        .collect();
    assert!(prints.windows(2).any(|w| w[0] != w[1]), "{prints:#?}");
}

fn lines_with_text<'a>(lines: &'a [String], needle: &str) -> Vec<&'a String> {
    lines.iter().filter(|l| l.contains(needle)).collect()
}
