//! Property test: random clean machines from lf-gen with a random world never panic the
//! runner, two runs with the same inputs give identical traces, and so do runs with and
//! without the memo and with and without idle-step skipping.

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
