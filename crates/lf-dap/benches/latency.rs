//! The debugger's latency on a run of 100,000 steps (`cargo bench -p lf-dap`), figures in
//! BENCHMARKS.md: a breakpoint hit to the stop (one step + the capture re-run), `stepBack`
//! (checkpoint restore + replay), `reverseContinue` to the latest hit, and, for scale, running
//! the whole run under the debugger without stopping.

use criterion::{criterion_group, criterion_main, Criterion};
use lf_check::{Analysis, DiskFiles, Options, Workspace};
use lf_dap::lines::Target;
use lf_dap::session::{Outcome, Session};
use lf_run::load::WorkspaceMachines;
use lf_run::Program;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

const STEPS: u64 = 100_000;

fn long_lf() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../lfc/tests/fixtures/dap/long.lf")
}

fn session() -> Session {
    let path = std::fs::canonicalize(long_lf()).expect("long.lf");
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
    let program = Program::build("long", &machines).expect("program");
    Session::new(
        program,
        Default::default(),
        lf_run::Value::Nil,
        lf_run::Options::default(),
    )
    .expect("session")
}

/// The `.lf` line of `setVariable(n)`: Lua line 3 of the action.
fn breakpoint(session: &mut Session) {
    let file = long_lf();
    let line = session
        .lines
        .line_of(
            0,
            "long",
            Target::Lua {
                part: lf_run::source::Part::Action(0),
                line: 3,
            },
        )
        .map(|(_, l)| l)
        .expect("the action's line 3");
    let lines = std::mem::take(&mut session.lines);
    session
        .breakpoints
        .set_lines(&lines, &file, vec![(line, Default::default())]);
    session.lines = lines;
}

fn stopped(outcome: Outcome) {
    assert!(matches!(outcome, Outcome::Stopped(_)), "{outcome:?}");
}

fn latency(c: &mut Criterion) {
    let mut session = session();
    // Forward once to the end of step 99,999 (checkpoints on the way), timed for the record.
    let started = Instant::now();
    session.goto_step(STEPS - 1).expect("run");
    eprintln!(
        "forward run of {} steps under the debugger: {:.2?}",
        STEPS - 1,
        started.elapsed()
    );
    breakpoint(&mut session);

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
    group.bench_function("step_back", |b| {
        b.iter_custom(|iterations| {
            let mut total = Duration::ZERO;
            for _ in 0..iterations {
                session.goto_step(STEPS - 1).expect("forward");
                let started = Instant::now();
                stopped(session.step_back().expect("stepBack"));
                total += started.elapsed();
            }
            total
        })
    });
    group.bench_function("reverse_continue", |b| {
        b.iter_custom(|iterations| {
            let mut total = Duration::ZERO;
            for _ in 0..iterations {
                session.goto_step(STEPS - 1).expect("forward");
                let started = Instant::now();
                stopped(session.reverse_continue().expect("reverseContinue"));
                total += started.elapsed();
            }
            total
        })
    });
    group.finish();
}

criterion_group!(benches, latency);
criterion_main!(benches);
