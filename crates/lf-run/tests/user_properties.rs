//! `[[property]]` (issue 26): `always`, `never` and `eventually`, in LF and in Lua, checked
//! after every step of a run, found by `lfc explore` under the choices that break them, and
//! validated with positions.

mod support;

use lf_run::explore::choices::Alternative;
use lf_run::explore::{self, Kind, Report, Setup};
use lf_run::program::Program;
use lf_run::world::Outcome;
use lf_run::{End, ErrorKind, Options, Place};
use std::path::Path;
use support::Sources;

/// Three calls in a row; each state goes on whatever the reply.
const THREE_CALLS: &str = r#"m {
  port Done child("s3").port("ok") or child("s3").port("bad")
  --> s1 {
    port ok service("w").operation("a").status == "success" -> s2
    port bad service("w").operation("a").status == "error" -> s2
    entry @{ service("w").operation("a").call({}) }@
  }
  s2 {
    port ok service("w").operation("b").status == "success" -> s3
    port bad service("w").operation("b").status == "error" -> s3
    entry @{ service("w").operation("b").call({}) }@
  }
  s3 {
    port ok service("w").operation("c").status == "success"
    port bad service("w").operation("c").status == "error"
    entry @{ service("w").operation("c").call({}) }@
  }
}"#;

const WORLD: &str = r#"
[operations.w.a]
delay = 0.5
success = {}
[operations.w.b]
delay = 0.5
success = {}
[operations.w.c]
delay = 0.5
success = {}
"#;

fn setup(world_text: &str, max_time_ms: u64) -> Setup {
    support::explore_setup(&[THREE_CALLS], world_text, max_time_ms)
}

fn explore_with(setup: &Setup, jobs: usize) -> Report {
    support::explore(setup, jobs)
}

fn run(world_text: &str) -> support::Run {
    let options = Options {
        max_time_ms: 10_000,
        ..Options::default()
    };
    support::run_with(&[THREE_CALLS], world_text, serde_json::json!({}), options)
}

const ALL_THREE_FAIL: &str = r#"
[[property]]
name = "not every call fails"
always = 'not (child("s1").port("bad") and child("s2").port("bad") and child("s3").port("bad"))'
"#;

#[test]
fn an_always_property_broken_only_at_depth_three_is_found_and_shrunk_to_three_choices() {
    let world = format!("{WORLD}{ALL_THREE_FAIL}\n[explore]\ndelays = []\n");
    // The world's own run keeps it.
    let nominal = run(&world);
    assert_eq!(support::ended_through(&nominal), Some("Done"));

    let report = explore_with(&setup(&world, 10_000), 1);
    let kinds: Vec<Kind> = report.violations.iter().map(|v| v.finding.kind).collect();
    assert_eq!(
        kinds,
        vec![Kind::Property],
        "{}",
        explore::report::human(&report)
    );
    let violation = &report.violations[0];
    assert!(
        violation
            .finding
            .message
            .starts_with("property `not every call fails` broken: `not (child(\"s1\")"),
        "{}",
        violation.finding.message
    );
    // The property's own line in the world file: the `[[property]]` table's.
    match &violation.finding.place {
        Some(Place::World(location)) => {
            let line = world
                .lines()
                .position(|l| l == "[[property]]")
                .expect("the property is in the world") as u32
                + 1;
            assert_eq!(location.line, line);
        }
        other => panic!("{other:?}"),
    }
    let decisions = violation.decisions();
    assert_eq!(decisions.len(), 3, "{}", explore::report::human(&report));
    for decision in decisions {
        assert!(
            matches!(&decision.chosen, Alternative::Reply(r) if matches!(r.outcome, Outcome::Error(_))),
            "{decision:?}"
        );
    }
    // Threads change nothing.
    let two = explore_with(&setup(&world, 10_000), 2);
    assert_eq!(support::report_lines(&report), support::report_lines(&two));
}

#[test]
fn an_always_property_in_lua_is_checked_after_every_step() {
    let world = format!("{WORLD}\n[[property]]\nalways = '@{{ os.clock() < 1.2 }}@'\n");
    let broken = run(&world);
    let error = support::error(&broken);
    assert_eq!(error.kind, ErrorKind::Property);
    assert!(
        error.message.contains("`os.clock() < 1.2` is false at 1.2"),
        "{}",
        error.message
    );
    let chunk = format!(
        "{WORLD}\n[[property]]\nalways = '''@{{\n  local t = os.clock()\n  return t < 100\n}}@'''\n"
    );
    assert_eq!(support::ended_through(&run(&chunk)), Some("Done"));
}

#[test]
fn eventually_breaks_when_its_state_comes_too_late_or_the_root_leaves_first() {
    let world = format!("{WORLD}\n[[property]]\neventually = {{ state = \"s3\", within = 1.2 }}\n");
    // 0.5 s + 0.5 s (+ a step each): s3 is active at about 1.0 s.
    assert_eq!(support::ended_through(&run(&world)), Some("Done"));
    let slower = world.replace("delay = 0.5", "delay = 0.7");
    let error = support::error(&run(&slower)).clone();
    assert_eq!(error.kind, ErrorKind::Property);
    assert!(
        error
            .message
            .contains("state `s3` was not reached within 1.2 s"),
        "{}",
        error.message
    );
    // `lfc explore` finds the late reply that breaks it in the nominal world.
    let report = explore_with(&setup(&world, 10_000), 1);
    assert!(
        report
            .violations
            .iter()
            .any(|v| v.finding.kind == Kind::Property),
        "{}",
        explore::report::human(&report)
    );

    // A state the machine does not have is said so at once, not "not reached" later.
    let typo = format!("{WORLD}\n[[property]]\neventually = {{ state = \"s33\", within = 60 }}\n");
    let run_of_typo = run(&typo);
    let error = support::error(&run_of_typo);
    assert!(
        error
            .message
            .contains("it names state `m.s33`, which the machine does not have"),
        "{}",
        error.message
    );
    assert_eq!(run_of_typo.runner.time_ms(), 0, "broken in step 0");

    let port = format!("{WORLD}\n[[property]]\neventually = {{ port = \"Other\", within = 60 }}\n");
    let error = support::error(&run(&port)).clone();
    assert!(
        error
            .message
            .contains("port `Other` was not reached: the root left through `Done`"),
        "{}",
        error.message
    );
}

#[test]
fn a_test_files_own_properties_fail_its_case() {
    let text = format!(
        r#"
[[test]]
name = "no call fails"
machine = "m"
{}
[[test.property]]
never = 'child("s2").port("bad")'
[test.operations.w.b]
delay = 0.5
error = "down"
[test.expect]
port = "Done"
"#,
        WORLD
            .replace("[operations", "[test.operations")
            .replace("[test.operations.w.b]\ndelay = 0.5\nsuccess = {}\n", "")
    );
    let cases = lf_run::testing::parse_file(Path::new("tests/t.toml"), &text)
        .unwrap_or_else(|e| panic!("{e}\n{text}"));
    let [case] = cases.as_slice() else { panic!() };
    let sources = Sources::new(&[THREE_CALLS], &case.world);
    let program = Program::build("m", &sources).unwrap();
    let result = lf_run::testing::run(case, program, false);
    assert!(!result.passed());
    assert!(
        result.failures.iter().any(|f| f.contains("property")),
        "{:?}",
        result.failures
    );
    assert!(matches!(result.end, End::Error(ref e) if e.kind == ErrorKind::Property));
}

#[test]
fn malformed_properties_are_errors_with_positions() {
    let cases = [
        (
            "# a comment\n[[property]]\nalways = 'child(\"a\").port('\n",
            3,
            "`property.always`",
        ),
        (
            "[[property]]\nalways = 'true'\nnever = 'false'\n",
            1,
            "gives more than one of `always`, `never`, `eventually`",
        ),
        ("[[property]]\nname = \"x\"\n", 1, "needs one of"),
        (
            "[[property]]\neventually = { within = 3 }\n",
            2,
            "`eventually` needs one non-empty `port`",
        ),
        (
            "[[property]]\neventually = { port = \"Done\", within = -1 }\n",
            2,
            "must be a number of seconds",
        ),
        (
            "[[property]]\nnever = '@{ if then }@'\n",
            2,
            "Lua in `property.never`",
        ),
        (
            "[[property]]\nsometimes = 'true'\n",
            2,
            "unknown field `sometimes`",
        ),
    ];
    for (text, line, message) in cases {
        let error = lf_run::World::parse(Path::new("w.toml"), text)
            .expect_err(text)
            .to_string();
        assert!(error.contains(message), "{text}: {error}");
        assert!(
            error.starts_with(&format!("w.toml:{line}:")),
            "{text}: {error}"
        );
    }
}

#[test]
fn properties_end_runs_at_the_same_step_with_and_without_idle_skipping() {
    let worlds = [
        format!("{WORLD}\n[[property]]\neventually = {{ state = \"s3\", within = 0.75 }}\n"),
        format!("{WORLD}\n[[property]]\nnever = 'child(\"s2\").port(\"ok\")'\n"),
        format!("{WORLD}{ALL_THREE_FAIL}"),
    ];
    for world in &worlds {
        let trace = |skip: bool| {
            let options = Options {
                max_time_ms: 10_000,
                ..Options::default()
            };
            let mut runner = support::runner(&[THREE_CALLS], world, serde_json::json!({}), options);
            runner.set_skip(skip);
            let mut lines = Vec::new();
            let end = runner.run(&mut |e| lines.push(e.to_string()));
            (lines, format!("{end:?}"), runner.time_ms())
        };
        assert_eq!(trace(true), trace(false), "{world}");
    }
}

#[test]
fn a_never_property_breaks_in_the_step_its_condition_becomes_true() {
    let world = format!("{WORLD}\n[[property]]\nnever = 'child(\"s2\").port(\"ok\")'\n");
    let run = run(&world);
    let error = support::error(&run);
    assert_eq!(error.kind, ErrorKind::Property);
    // s2 is activated and calls in the step s1 leaves (0.5 s); the reply comes 0.5 s later
    // and s2 leaves through `ok` in that step.
    assert!(
        error
            .message
            .contains("`child(\"s2\").port(\"ok\")` is true at 1 s"),
        "{}",
        error.message
    );
    assert_eq!(run.runner.time_ms(), 1_000, "the run ends in that step");
}
