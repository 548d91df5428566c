//! Property test: random clean machines from lf-gen with a random world never panic the
//! runner, two runs with the same inputs give identical traces, and so do runs with and
//! without the memo and with and without idle-step skipping; every counterexample that
//! `lfc explore --write-tests` writes for them fails under `lfc test` as it was found.

mod support;

use lf_run::{End, Options};
use proptest::prelude::*;

const SERVICES: &[&str] = &["robot", "arm", "gripper", "vision", "safety"];
const EVENTS: &[&str] = &["sensor_data", "state", "settings", "status", "result"];
const OPERATIONS: &[&str] = &["move", "grasp", "home", "detect", "stop"];

/// A world defining every service lf-gen uses, with values and delays from `seed`.
fn random_world(seed: u64) -> String {
    let mut rng = lf_gen::Rng::new(seed);
    let mut text = String::new();
    for service in SERVICES {
        for event in EVENTS {
            let value = match rng.below(4) {
                0 => format!("{}", rng.below(100) as f64 / 10.0),
                1 => "true".to_string(),
                2 => format!("{{ x = {}, ok = false }}", rng.below(10)),
                _ => format!("\"{}\"", rng.pick(&["idle", "busy", "error"])),
            };
            let t = rng.below(50) as f64 / 1000.0;
            // The values are Lua as well as TOML; a handler of `t` gives `nil`, then the value.
            if rng.chance(25) {
                text.push_str(&format!(
                    "[events.{service}.{event}]\nlua = 'if t >= {t} then return {value} end'\n"
                ));
            } else {
                text.push_str(&format!(
                    "[events.{service}.{event}]\nat = [{{ t = {t}, value = {value} }}]\n"
                ));
            }
        }
        for operation in OPERATIONS {
            let outcome = if rng.chance(70) { "success" } else { "error" };
            text.push_str(&format!(
                "[operations.{service}.{operation}]\ndelay = {}\n{outcome} = {{ x = {} }}\n",
                rng.below(40) as f64 / 1000.0,
                rng.below(5)
            ));
        }
    }
    text
}

fn options() -> Options {
    Options {
        max_time_ms: 300,
        limits: lf_run::lua::Limits {
            instructions: 200_000,
            ..Default::default()
        },
        ..Options::default()
    }
}

fn run_once(source: &str, world: &str) -> (End, Vec<String>) {
    let run = support::run_with(&[source], world, serde_json::json!({}), options());
    (run.end, run.lines)
}

/// A run that evaluates every step (no idle-step skipping).
fn run_every_step(source: &str, world: &str) -> (End, Vec<String>, u64) {
    let mut runner = support::runner(&[source], world, serde_json::json!({}), options());
    runner.set_skip(false);
    let mut lines = Vec::new();
    let end = runner.run(&mut |e| lines.push(e.to_string().trim().to_string()));
    (end, lines, runner.snapshot().step)
}

/// A run that evaluates every condition and runs every script call (no memo).
fn run_unmemoised(source: &str, world: &str) -> (End, Vec<String>) {
    let mut runner = support::runner(&[source], world, serde_json::json!({}), options());
    runner.set_memo(false);
    let mut lines = Vec::new();
    let end = runner.run(&mut |e| lines.push(e.to_string().trim().to_string()));
    (end, lines)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn generated_machines_run_deterministically(seed in any::<u64>(), size in 2_000usize..6_000) {
        let source = lf_gen::clean_state_machine("generated", size, seed);
        let world = random_world(seed ^ 0x5EED);
        let first = run_once(&source, &world);
        let second = run_once(&source, &world);
        prop_assert_eq!(&first.0, &second.0);
        prop_assert_eq!(&first.1, &second.1);
        prop_assert!(!first.1.is_empty(), "the root is activated at least");
    }

    #[test]
    fn memoised_runs_trace_as_unmemoised_ones(seed in any::<u64>(), size in 2_000usize..6_000) {
        let source = lf_gen::clean_state_machine("generated", size, seed);
        let world = random_world(seed ^ 0x5EED);
        let memoised = run_once(&source, &world);
        let unmemoised = run_unmemoised(&source, &world);
        prop_assert_eq!(&memoised.0, &unmemoised.0);
        prop_assert_eq!(&memoised.1, &unmemoised.1);
    }

    #[test]
    fn skipping_runs_trace_as_stepping_ones(seed in any::<u64>(), size in 2_000usize..6_000) {
        let source = lf_gen::clean_state_machine("generated", size, seed);
        let world = random_world(seed ^ 0x5EED);
        let mut runner = support::runner(&[&source], &world, serde_json::json!({}), options());
        let mut lines = Vec::new();
        let end = runner.run(&mut |e| lines.push(e.to_string().trim().to_string()));
        let stepped = run_every_step(&source, &world);
        prop_assert_eq!(&end, &stepped.0);
        prop_assert_eq!(&lines, &stepped.1);
        prop_assert_eq!(runner.snapshot().step, stepped.2);
    }
}

/// Explores a generated machine in a random world (kept small), writes each violation as a
/// test next to the world and runs it as `lfc test` does: it must fail the same way.
fn written_tests_reproduce(seed: u64, size: usize) -> Result<usize, TestCaseError> {
    use lf_run::explore::{self, Config, Setup};
    use std::sync::Arc;
    let source = lf_gen::clean_state_machine("generated", size, seed);
    let name = source
        .trim_start()
        .split([' ', '{'])
        .next()
        .unwrap_or("")
        .to_string();
    let world_text = random_world(seed ^ 0x5EED);
    let dir = std::env::temp_dir().join(format!("lfc-explore-prop-{}-{seed}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| TestCaseError::fail(e.to_string()))?;
    let world_path = dir.join("world.toml");
    std::fs::write(&world_path, &world_text).map_err(|e| TestCaseError::fail(e.to_string()))?;
    let world = support::world(&world_text);
    let sources = support::Sources::new(&[&source], &world);
    let program = lf_run::Program::build(&name, &sources).expect("program builds");
    // The default limits, as the written test runs with them.
    let setup = Setup::new(
        Arc::new(program),
        Arc::new(world),
        lf_run::Value::Nil,
        explore::stub_interfaces(&sources, &support::world(&world_text)),
        options().max_time_ms,
    );
    let config = Config {
        depth: 4,
        budget: std::time::Duration::from_secs(5),
        jobs: 1,
        max_states: 400,
    };
    let report = explore::explore(&setup, &config).expect("the search runs");
    let origin = explore::tests::Origin {
        machine: &name,
        parameter: &lf_run::Value::Nil,
        world: Some(&world_path),
        max_time_ms: options().max_time_ms,
    };
    for (i, violation) in report.violations.iter().enumerate() {
        let text = explore::tests::test_file(violation, i + 1, &origin, &dir);
        let path = dir.join(format!("written-{}.toml", i + 1));
        let cases = lf_run::testing::parse_file(&path, &text)
            .map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
        prop_assert_eq!(cases.len(), 1);
        let case = &cases[0];
        let program =
            lf_run::Program::build(&name, &support::Sources::new(&[&source], &case.world))
                .expect("program builds");
        let result = lf_run::testing::run(case, program, false);
        let kind = violation.finding.kind.name();
        prop_assert!(
            result
                .failures
                .iter()
                .any(|f| f.contains(&format!("lfc explore's {kind} check"))),
            "the written test does not fail as `{kind}`: {:?}\n{text}",
            result.failures
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
    Ok(report.violations.len())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

    #[test]
    fn every_written_counterexample_fails_under_lfc_test(seed in any::<u64>(), size in 1_500usize..4_000) {
        written_tests_reproduce(seed, size)?;
    }
}

/// The property above is not vacuous: generated machines in random worlds do break.
#[test]
fn generated_machines_give_counterexamples_to_reproduce() {
    let found: usize = (0..12u64)
        .map(|seed| written_tests_reproduce(seed * 7919, 2_500).expect("reproduces"))
        .sum();
    assert!(found >= 3, "only {found} counterexamples in 12 machines");
}
