//! Idle-step skipping (issue 26) changes nothing but the speed: traces, ends and final steps
//! are equal with and without it, on Franka's machines (worlds of constants, timelines and Lua
//! handlers of `t`), on the examples' tests, and on small machines reading the clock. (Random
//! lf-gen machines: `tests/properties.rs`.)

mod support;

use lf_run::load::{CompiledMachines, WorkspaceMachines};
use lf_run::program::Program;
use lf_run::{End, Options, Runner, Value, World};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The trace lines, the end and the final step of a run, and the steps it evaluated.
type Outcome = (Vec<String>, End, u64, u64);

fn trace(
    program: &Arc<Program>,
    world: &Arc<World>,
    parameter: &Value,
    options: &Options,
    skip: bool,
) -> Outcome {
    let mut runner = Runner::new(
        program.clone(),
        world.clone(),
        parameter.clone(),
        options.clone(),
    )
    .expect("runner");
    runner.set_skip(skip);
    let mut lines = Vec::new();
    if runner.end().is_none() {
        for event in runner.start() {
            lines.push(event.to_string());
        }
    }
    let mut evaluated = 0;
    while runner.end().is_none() {
        evaluated += 1;
        for event in runner.advance() {
            lines.push(event.to_string());
        }
    }
    let end = runner.end().cloned().expect("ended");
    (lines, end, runner.snapshot().step, evaluated)
}

/// Asserts equal outcomes; returns the steps evaluated without and with skipping.
fn same_with_and_without(
    program: Program,
    world: World,
    parameter: Value,
    options: Options,
) -> (u64, u64) {
    let (program, world) = (Arc::new(program), Arc::new(world));
    let stepped = trace(&program, &world, &parameter, &options, false);
    let skipped = trace(&program, &world, &parameter, &options, true);
    assert_eq!(stepped.0, skipped.0, "traces");
    assert_eq!(stepped.1, skipped.1, "ends");
    assert_eq!(stepped.2, skipped.2, "final steps");
    (stepped.3, skipped.3)
}

fn measure_beer(version: &str, world_file: &str) -> (Program, World) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let world = World::load(&root.join("tests/worlds").join(world_file)).expect("world");
    let dir = lf_test_support::corpus(&format!("measure_beer/{version}/extracted"));
    let mut machines = CompiledMachines::open(
        &dir.join("statemachines/measure_beer.json"),
        std::slice::from_ref(&dir),
    )
    .expect("machines");
    machines.stubs = world.stubs.keys().cloned().collect();
    (
        Program::build("measure_beer", &machines).expect("program"),
        world,
    )
}

#[test]
fn franka_machines_trace_the_same_and_skip_their_waits() {
    if lf_test_support::missing_corpus() {
        return;
    }
    let parameter = Value::from_json(&serde_json::json!({ "weight": 0.5 }));
    for version in ["5.2.0", "5.3.0"] {
        for world in [
            "weight_success.toml",
            "weight_timeout.toml",
            "weight_singular.toml",
            "weight_timeout_lua.toml",
        ] {
            let (program, world_value) = measure_beer(version, world);
            let options = Options {
                step_ms: 10,
                ..Options::default()
            };
            let (stepped, skipped) =
                same_with_and_without(program, world_value, parameter.clone(), options);
            if world.starts_with("weight_timeout") {
                // 121 s of waiting: a few steps around the changes instead of 12,100.
                assert!(
                    skipped * 100 < stepped,
                    "{version} {world}: {skipped} of {stepped}"
                );
            }
        }
    }
}

/// Every `[[test]]` of the examples (`examples/*/tests`), with and without skipping.
#[test]
fn the_examples_tests_trace_the_same() {
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let bundles: Vec<PathBuf> = ["pick_and_place", "motion_lib"]
        .iter()
        .map(|name| examples.join(name))
        .collect();
    let workspace = lf_check::Workspace::load(
        Arc::new(lf_check::DiskFiles),
        &bundles,
        lf_check::Options::default(),
    )
    .expect("the examples load");
    let analysis = lf_check::Analysis::new(workspace);
    let mut cases = 0;
    for (bundle, info) in analysis.workspace().bundles() {
        let tests = info.dir.join("tests");
        let Ok(entries) = std::fs::read_dir(&tests) else {
            continue;
        };
        let mut files: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
        files.sort();
        for file in files {
            let text = std::fs::read_to_string(&file).expect("readable");
            let Ok(parsed) = lf_run::testing::parse_file(&file, &text) else {
                continue;
            };
            for case in parsed {
                let machines = WorkspaceMachines {
                    analysis: &analysis,
                    bundle,
                    stubs: case.world.stubs.keys().cloned().collect(),
                };
                let program = Program::build(&case.machine, &machines).expect("builds");
                let options = Options {
                    max_time_ms: case.max_time_ms,
                    ..Options::default()
                };
                same_with_and_without(program, case.world.clone(), case.parameter.clone(), options);
                cases += 1;
            }
        }
    }
    assert!(cases >= 5, "only {cases} example tests ran");
}

/// Machines whose conditions and scripts read the clock, timelines, replies, stubs and Lua
/// handlers of `t`.
#[test]
fn time_dependent_machines_trace_the_same() {
    let world = r#"
[events.arm.force]
at = [{ t = 0, value = 0 }, { t = 0.25, value = 5 }, { t = 0.5, value = 12 }]

[events.arm.ramp]
lua = "if t < 0.3 then return 0 end return math.floor(t * 10)"

[operations.gripper.grasp]
delay = 0.2
success = { width = 0.02 }

[stubs.wait]
port = "done"
after = 0.35
"#;
    let machines = [
        // A clock read in a script (never skipped) and in a port condition through a global.
        "m {\n  port done variable ~= nil and variable > 0.3\n  entry @{ started = os.clock() }@\n  action true @{ setVariable(os.clock() - started) }@\n}",
        // Timeline changes.
        "m {\n  port done service(\"arm\").event(\"force\") > 10\n}",
        // A Lua handler of t read by a condition and by a script.
        "m {\n  port done child(\"r\").result ~= nil and child(\"r\").result >= 5\n  r {\n    action true @{ setResult(service(\"arm\").event(\"ramp\")) }@\n  }\n}",
        // A reply after a delay, then a stub.
        "m {\n  port done child(\"w\").port(\"done\")\n  entry @{ service(\"gripper\").operation(\"grasp\").call({}) }@\n  action service(\"gripper\").operation(\"grasp\").status ~= nil @{ print(\"replied\") }@\n  --> w <- wait {}\n}",
        // os.time whole seconds.
        "m {\n  port done result ~= nil\n  action true @{ if os.time() >= 1 then setResult(1) end }@\n}",
    ];
    for text in machines {
        let runner = support::runner(&[text], world, serde_json::json!({}), Options::default());
        let program = runner.program().clone();
        let options = Options {
            max_time_ms: 2_000,
            ..Options::default()
        };
        same_with_and_without(program, support::world(world), Value::Nil, options);
    }
}
