//! The debugger's latency on a run of 100,000 steps (`cargo bench -p lf-dap`), figures in
//! BENCHMARKS.md: a breakpoint hit to the stop (one step + the capture re-run), the same plus
//! what the editor asks next (stack, scopes, variables), `stepBack` (checkpoint restore +
//! replay), `reverseContinue` to the latest hit; timed once, for scale: the whole run under the
//! debugger without stopping, and a `reverseContinue` to a conditional hit 50,000 steps back.
//! On a small machine: a `variables` request opening a Lua table of 1,000 fields, and an
//! `evaluate` of a Lua local (the step run again to the stop's line, evaluated there).

use criterion::{criterion_group, criterion_main, Criterion};
use lf_check::{Analysis, DiskFiles, Options, Workspace};
use lf_dap::lines::Target;
use lf_dap::session::{Outcome, Session};
use lf_dap::view::Refs;
use lf_run::load::WorkspaceMachines;
use lf_run::Program;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

const STEPS: u64 = 100_000;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/dap/fixtures")
        .join(name)
}

fn long_lf() -> PathBuf {
    fixture("long.lf")
}

/// A session of machine `name` in fixture `name.lf`.
fn session(name: &str) -> Session {
    let path = std::fs::canonicalize(fixture(&format!("{name}.lf"))).expect("fixture");
    let workspace = Workspace::load(
        Arc::new(DiskFiles),
        std::slice::from_ref(&path),
        Options::from_env(Vec::new()),
    )
    .expect("workspace");
    let mut analysis = Analysis::new(workspace);
    analysis.check();
    let bundle = analysis
        .workspace()
        .files()
        .find(|(_, f)| f.requested)
        .map(|(_, f)| f.bundle)
        .expect("the file");
    let machines = WorkspaceMachines {
        analysis: &analysis,
        bundle,
        stubs: Default::default(),
    };
    let program = Program::build(name, &machines).expect("program");
    Session::new(
        program,
        Default::default(),
        lf_run::Value::Nil,
        lf_run::Options::default(),
    )
    .expect("session")
}

/// A breakpoint on the `.lf` line of `setVariable(n)` (Lua line 3 of the action), hit every
/// step, with an optional condition.
fn breakpoint(session: &mut Session, condition: Option<&str>) {
    breakpoint_at(session, &long_lf(), "setVariable(n)", condition);
}

/// A breakpoint on the Lua line of `file` that contains `text`.
fn breakpoint_at(session: &mut Session, file: &Path, text: &str, condition: Option<&str>) {
    let file = file.to_path_buf();
    let source = std::fs::read_to_string(&file).expect("the fixture");
    let line = source
        .lines()
        .position(|l| l.contains(text))
        .map(|i| i as u32 + 1)
        .expect("the line");
    let target = session.lines.resolve(&file, line).expect("a target");
    assert!(
        target.line == line && matches!(target.target, Target::Lua { .. }),
        "{target:?}"
    );
    let lines = std::mem::take(&mut session.lines);
    session.breakpoints.set_lines(
        &lines,
        &file,
        vec![(
            line,
            lf_dap::breakpoints::Options {
                condition: condition.map(str::to_string),
                ..Default::default()
            },
        )],
    );
    session.lines = lines;
}

fn stopped(outcome: Outcome) {
    assert!(matches!(outcome, Outcome::Stopped(_)), "{outcome:?}");
}

fn latency(c: &mut Criterion) {
    let mut session = session("long");
    // Forward once to the end of step 99,999 (checkpoints on the way), timed for the record.
    let started = Instant::now();
    session.goto_step(STEPS - 1).expect("run");
    eprintln!(
        "forward run of {} steps under the debugger: {:.2?}",
        STEPS - 1,
        started.elapsed()
    );
    // For scale, once: back to a conditional hit half the run away.
    breakpoint(&mut session, Some("n == 50000"));
    let started = Instant::now();
    stopped(session.reverse_continue().expect("reverseContinue"));
    eprintln!(
        "reverseContinue from step {} to a conditional hit (n == 50000) at step {}: {:.2?}",
        STEPS - 1,
        session.position.step,
        started.elapsed()
    );
    breakpoint(&mut session, None);

    let mut group = c.benchmark_group("dap_100k_steps");
    group
        .sample_size(20)
        .measurement_time(Duration::from_secs(10));
    group.bench_function("breakpoint_to_stopped", |b| {
        b.iter_custom(|iterations| {
            let mut total = Duration::ZERO;
            for _ in 0..iterations {
                session.goto_step(STEPS - 2).expect("back");
                let started = Instant::now();
                stopped(session.continue_().expect("continue"));
                total += started.elapsed();
            }
            total
        })
    });
    group.bench_function("breakpoint_to_stack_and_variables", |b| {
        b.iter_custom(|iterations| {
            let mut total = Duration::ZERO;
            for _ in 0..iterations {
                session.goto_step(STEPS - 2).expect("back");
                let started = Instant::now();
                stopped(session.continue_().expect("continue"));
                // What an editor asks on a stop: the stack, each frame's scopes, their variables.
                let mut refs = Refs::default();
                let thread = session.stopped_thread(&mut refs);
                let stack = session.stack_trace(&mut refs, thread);
                for frame in stack["stackFrames"].as_array().expect("frames") {
                    let id = frame["id"].as_i64().expect("frame id");
                    let scopes = session.scopes(&mut refs, id).expect("scopes");
                    for scope in scopes["scopes"].as_array().expect("scopes") {
                        let reference = scope["variablesReference"].as_i64().unwrap_or(0);
                        if reference > 0 {
                            session.variables(&mut refs, reference).expect("variables");
                        }
                    }
                }
                total += started.elapsed();
            }
            total
        })
    });
    // From the first position of step 99,999 to the last of 99,998: the checkpoint at 99,000
    // restored and 998 steps replayed (the most a stepBack replays is 1,000).
    group.bench_function("step_back", |b| {
        b.iter_custom(|iterations| {
            let mut total = Duration::ZERO;
            for _ in 0..iterations {
                session.goto_step(STEPS - 2).expect("back");
                stopped(
                    session
                        .step_in()
                        .expect("the first position of the last step"),
                );
                let started = Instant::now();
                stopped(session.step_back().expect("stepBack"));
                total += started.elapsed();
            }
            total
        })
    });
    // From the hit in step 99,999 back to the hit in step 99,998: the segment after the
    // checkpoint at 99,000 is replayed (998 steps), then the one step landed on again.
    group.bench_function("reverse_continue_to_the_previous_step", |b| {
        b.iter_custom(|iterations| {
            let mut total = Duration::ZERO;
            for _ in 0..iterations {
                session.goto_step(STEPS - 2).expect("back");
                stopped(session.continue_().expect("to the hit in the last step"));
                let started = Instant::now();
                stopped(session.reverse_continue().expect("reverseContinue"));
                total += started.elapsed();
            }
            total
        })
    });
    group.finish();
}

/// Stopped on `print(n)` of wide.lf, beside a local table of 1,000 fields: the `variables`
/// request that opens it, and an `evaluate` of the Lua local `n`.
fn values(c: &mut Criterion) {
    let mut session = session("wide");
    breakpoint_at(&mut session, &fixture("wide.lf"), "print(n)", None);
    stopped(session.continue_().expect("to print(n)"));
    let mut refs = Refs::default();
    let thread = session.stopped_thread(&mut refs);
    let stack = session.stack_trace(&mut refs, thread);
    let lua = stack["stackFrames"][0]["id"]
        .as_i64()
        .expect("the Lua frame");
    let locals = session.scopes(&mut refs, lua).expect("scopes")["scopes"][0]["variablesReference"]
        .as_i64()
        .expect("Locals");
    let wide = session.variables(&mut refs, locals).expect("locals")["variables"]
        .as_array()
        .and_then(|v| v.iter().find(|v| v["name"] == "wide"))
        .and_then(|v| v["variablesReference"].as_i64())
        .expect("the table `wide`");
    let mut group = c.benchmark_group("dap_values");
    group
        .sample_size(50)
        .measurement_time(Duration::from_secs(5));
    group.bench_function("variables_of_a_1000_field_table", |b| {
        b.iter(|| {
            let fields = session.variables(&mut refs, wide).expect("variables");
            assert_eq!(fields["variables"].as_array().map(Vec::len), Some(1000));
        })
    });
    let (node, in_lua) = session.frame_node(&refs, Some(lua)).expect("frame");
    group.bench_function("evaluate_a_lua_local", |b| {
        b.iter(|| {
            let value = session.evaluate(node, in_lua, "n").expect("n");
            assert_eq!(value.value(), Some(lf_run::Value::Number(1.0)));
        })
    });
    group.finish();
}

criterion_group!(benches, values, latency);
criterion_main!(benches);
