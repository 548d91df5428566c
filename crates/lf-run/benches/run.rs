//! criterion: a 120-second virtual run of Franka's measure_beer (5.3.0) whose weight never
//! arrives (so it runs the full timeout: 121,005 steps at Δ = 1 ms), and the same run at
//! Δ = 10 ms, in a world of constant values (`weight_timeout.toml`); and the 1 ms run in a
//! world whose force sensor is a Lua handler of `t` (`weight_timeout_lua.toml`). The 1 ms
//! runs are timed once each, with idle-step skipping and without (`LF_RUN_NO_SKIP=1` skips
//! none anywhere), and with skipping and coverage on (issue 22: at most +20 %); criterion
//! samples the 10 ms run, without and with coverage. `cargo bench -p lf-run`; figures in
//! BENCHMARKS.md.

use criterion::{criterion_group, criterion_main, Criterion};
use lf_run::load::CompiledMachines;
use lf_run::program::Program;
use lf_run::{End, Options, Runner, Value, World};
use std::path::Path;
use std::sync::Arc;

fn setup(world_file: &str) -> (Program, World) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = lf_test_support::corpus("measure_beer/5.3.0/extracted");
    let world = World::load(&root.join("tests/worlds").join(world_file)).expect("world");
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

/// The run's end, its steps and how many conditions and script calls the memo replayed.
fn run(
    program: &Arc<Program>,
    world: &Arc<World>,
    step_ms: u64,
    skip: bool,
    coverage: bool,
) -> (End, u64, u64) {
    let options = Options {
        step_ms,
        ..Options::default()
    };
    let parameter = Value::from_json(&serde_json::json!({ "weight": 0.5 }));
    let mut runner =
        Runner::new(program.clone(), world.clone(), parameter, options).expect("runner");
    runner.set_skip(skip && std::env::var_os("LF_RUN_NO_SKIP").is_none());
    runner.set_coverage(coverage).expect("coverage");
    let end = runner.run(&mut |_| {});
    (end, runner.snapshot().step, runner.memo_hits())
}

/// Times the 121 s run at 1 ms once with and without skipping, and with skipping and coverage.
fn timed_once(world_file: &str) {
    let (program, world) = setup(world_file);
    let (program, world) = (Arc::new(program), Arc::new(world));
    for (skip, coverage) in [(true, false), (true, true), (false, false)] {
        let started = std::time::Instant::now();
        let (end, steps, hits) = run(&program, &world, 1, skip, coverage);
        let wall = started.elapsed().as_secs_f64();
        assert!(
            matches!(end, End::Port { ref port, .. } if port == "Error"),
            "{end:?}"
        );
        eprintln!(
            "measure_beer in {world_file}, 121 s virtual at 1 ms, skipping {skip}, coverage {coverage}: {steps} steps in {wall:.3} s wall ({:.0}× real time, {hits} memo hits)",
            121.0 / wall
        );
    }
}

fn bench(c: &mut Criterion) {
    timed_once("weight_timeout.toml");
    timed_once("weight_timeout_lua.toml");
    let (program, world) = setup("weight_timeout.toml");
    let (program, world) = (Arc::new(program), Arc::new(world));
    let mut group = c.benchmark_group("measure_beer");
    group.sample_size(10);
    group.bench_function("120 s virtual, 10 ms steps", |b| {
        b.iter(|| run(&program, &world, 10, true, false))
    });
    group.bench_function("120 s virtual, 10 ms steps, coverage", |b| {
        b.iter(|| run(&program, &world, 10, true, true))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
