//! Real machines: Franka's compiled `fe_lib_weight__wait` and `measure_beer` (both system
//! versions) and the reference platform's `plug_in`, under the worlds in `tests/worlds/`.

use lf_run::load::{CompiledMachines, WorkspaceMachines};
use lf_run::program::{Machines, Program};
use lf_run::{End, Options, Runner, Value, World};
use std::path::{Path, PathBuf};
use std::sync::Arc;

fn corpus() -> PathBuf {
    lf_test_support::corpus_root()
}

fn world(name: &str) -> World {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/worlds")
        .join(name);
    World::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn run(
    machines: &dyn Machines,
    machine: &str,
    world: World,
    parameter: serde_json::Value,
) -> (End, Runner) {
    let program = Program::build(machine, machines).unwrap_or_else(|e| panic!("{e}"));
    let options = Options {
        // 10 ms steps keep the 120 s timeouts quick in debug builds.
        step_ms: 10,
        ..Options::default()
    };
    let mut runner = Runner::new(
        Arc::new(program),
        Arc::new(world),
        Value::from_json(&parameter),
        options,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let end = runner.run(&mut |_| {});
    (end, runner)
}

fn compiled(version: &str, machine: &str, world_file: &str) -> CompiledMachines {
    let dir = corpus()
        .join("measure_beer")
        .join(version)
        .join("extracted");
    let mut machines =
        CompiledMachines::open(&dir.join(format!("statemachines/{machine}.json")), &[dir])
            .unwrap_or_else(|e| panic!("{e}"));
    machines.stubs = world(world_file).stubs.keys().cloned().collect();
    machines
}

fn error_cause(end: &End) -> (String, String) {
    match end {
        End::Port { port, result } => (
            port.clone(),
            match result.field("error_cause") {
                Some(Value::String(s)) => s.clone(),
                _ => String::new(),
            },
        ),
        other => panic!("expected a root port, got {other:?}"),
    }
}

#[test]
fn weight_wait_succeeds_when_the_load_arrives() {
    if lf_test_support::missing_corpus() {
        return;
    }
    for version in ["5.2.0", "5.3.0"] {
        let machines = compiled(version, "fe_lib_weight__wait", "weight_success.toml");
        let (end, runner) = run(
            &machines,
            "fe_lib_weight__wait",
            world("weight_success.toml"),
            serde_json::json!({ "timeout": 10, "desired_weight": 0.5 }),
        );
        assert_eq!(error_cause(&end).0, "success", "{version}");
        // The load arrives at 3 s (5.2.0 first spends a step on its controller operation).
        assert!(
            (3000..3100).contains(&runner.time_ms()),
            "{version}: {}",
            runner.time_ms()
        );
    }
}

#[test]
fn weight_wait_fails_with_its_error_cause() {
    if lf_test_support::missing_corpus() {
        return;
    }
    for version in ["5.2.0", "5.3.0"] {
        let machines = compiled(version, "fe_lib_weight__wait", "weight_timeout.toml");
        let (end, runner) = run(
            &machines,
            "fe_lib_weight__wait",
            world("weight_timeout.toml"),
            serde_json::json!({ "timeout": 5, "desired_weight": 0.5 }),
        );
        assert_eq!(
            error_cause(&end),
            (
                "error".into(),
                "The weight condition was not met within the timeout.".into()
            ),
            "{version}"
        );
        assert!(
            runner.time_ms() > 6000 && runner.time_ms() < 6100,
            "{}",
            runner.time_ms()
        );
        let machines = compiled(version, "fe_lib_weight__wait", "weight_singular.toml");
        let (end, _) = run(
            &machines,
            "fe_lib_weight__wait",
            world("weight_singular.toml"),
            serde_json::json!({ "timeout": 5, "desired_weight": 0.5 }),
        );
        assert_eq!(
            error_cause(&end),
            (
                "error".into(),
                "Weight measurement in a singularity is not supported.".into()
            )
        );
    }
}

#[test]
fn measure_beer_ends_in_success_and_in_error() {
    if lf_test_support::missing_corpus() {
        return;
    }
    for version in ["5.2.0", "5.3.0"] {
        let machines = compiled(version, "measure_beer", "weight_success.toml");
        let (end, _) = run(
            &machines,
            "measure_beer",
            world("weight_success.toml"),
            serde_json::json!({ "weight": 0.5 }),
        );
        assert_eq!(error_cause(&end).0, "Success", "{version}");
        let machines = compiled(version, "measure_beer", "weight_timeout.toml");
        let (end, runner) = run(
            &machines,
            "measure_beer",
            world("weight_timeout.toml"),
            serde_json::json!({ "weight": 0.5 }),
        );
        assert_eq!(
            error_cause(&end),
            (
                "Error".into(),
                "The weight condition was not met within the timeout.".into()
            ),
            "{version}"
        );
        // measure_beer waits its own 120 s.
        assert!(
            runner.time_ms() >= 121_000 && runner.time_ms() < 121_100,
            "{}",
            runner.time_ms()
        );
    }
}

#[test]
fn measure_beer_refuses_to_run_without_its_weight() {
    if lf_test_support::missing_corpus() {
        return;
    }
    let machines = compiled("5.3.0", "measure_beer", "weight_success.toml");
    let (end, _) = run(
        &machines,
        "measure_beer",
        world("weight_success.toml"),
        serde_json::json!({}),
    );
    match end {
        End::Error(e) => assert!(
            e.message.contains("`measure_beer.weight` is missing"),
            "{}",
            e.message
        ),
        other => panic!("{other:?}"),
    }
}

#[test]
fn plug_in_runs_with_a_world_for_its_services() {
    if lf_test_support::missing_corpus() {
        return;
    }
    let bundle = corpus().join("the_reference_platform/2_RIDE/statemachines/bundles/ride_tutorial");
    let workspace = lf_check::Workspace::load(
        Arc::new(lf_check::DiskFiles),
        std::slice::from_ref(&bundle),
        lf_check::Options::default(),
    )
    .expect("the bundle loads");
    let analysis = lf_check::Analysis::new(workspace);
    let (bundle_id, _) = analysis.workspace().bundles().next().expect("one bundle");
    let world = world("plug_in.toml");
    let machines = WorkspaceMachines {
        analysis: &analysis,
        bundle: bundle_id,
        stubs: world.stubs.keys().cloned().collect(),
    };
    // A complete parameter: zeros, then the poses and durations that matter.
    let program = Program::build("plug_in", &machines).expect("builds");
    let ty = program
        .root()
        .state()
        .expect("state")
        .state
        .parameter_type
        .clone();
    let mut parameter = lf_run::value::zero(&ty).to_json();
    parameter["hole_pose"] =
        serde_json::json!([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0.4, 0.1, 0.2, 1]);
    parameter["tolerance"] = serde_json::json!([0.01, 0.01, 0.005]);
    parameter["wiggle_motion"]["duration"] = serde_json::json!(10);
    parameter["force"]["duration"] = serde_json::json!(10);
    let (end, runner) = run(&machines, "plug_in", world.clone(), parameter.clone());
    assert_eq!(error_cause(&end).0, "success");
    assert_eq!(runner.time_ms(), 3610);
    // When the hole is never reached, the wiggle ends first and plug_in fails with its cause.
    parameter["wiggle_motion"]["duration"] = serde_json::json!(1);
    let (end, _) = run(&machines, "plug_in", world, parameter);
    assert_eq!(
        error_cause(&end),
        ("error".into(), "Insertion failed: Timeout.".into())
    );
}
