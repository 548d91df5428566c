//! criterion: a 120-second virtual run of Franka's measure_beer (5.3.0) whose weight never
//! arrives (so it runs the full timeout: 121,005 steps at Δ = 1 ms), and the same run at
//! Δ = 10 ms. The 1 ms run is timed once (it takes seconds); criterion samples the 10 ms run.
//! `cargo bench -p lf-run`; figures in BENCHMARKS.md.

use criterion::{criterion_group, criterion_main, Criterion};
use lf_run::load::CompiledMachines;
use lf_run::program::Program;
use lf_run::{End, Options, Runner, Value, World};
use std::path::Path;
use std::sync::Arc;

fn setup() -> (Program, World) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = lf_test_support::corpus("measure_beer/5.3.0/extracted");
    let world = World::load(&root.join("tests/worlds/weight_timeout.toml")).expect("world");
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
fn run(program: &Arc<Program>, world: &Arc<World>, step_ms: u64) -> (End, u64, u64) {
    let options = Options {
        step_ms,
        ..Options::default()
    };
    let parameter = Value::from_json(&serde_json::json!({ "weight": 0.5 }));
    let mut runner =
        Runner::new(program.clone(), world.clone(), parameter, options).expect("runner");
    let end = runner.run(&mut |_| {});
    (end, runner.snapshot().step, runner.memo_hits())
}

fn bench(c: &mut Criterion) {
    let (program, world) = setup();
    let (program, world) = (Arc::new(program), Arc::new(world));
    let started = std::time::Instant::now();
    let (end, steps, hits) = run(&program, &world, 1);
    let wall = started.elapsed().as_secs_f64();
    assert!(
        matches!(end, End::Port { ref port, .. } if port == "Error"),
        "{end:?}"
    );
    eprintln!(
        "measure_beer, 121 s virtual at 1 ms: {steps} steps in {wall:.2} s wall ({:.0} steps/s, {hits} memo hits)",
        steps as f64 / wall
    );
    let mut group = c.benchmark_group("measure_beer");
    group.sample_size(10);
    group.bench_function("120 s virtual, 10 ms steps", |b| {
        b.iter(|| run(&program, &world, 10))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
