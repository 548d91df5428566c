//! A contention-proof companion to `parse.rs`: throughput per CPU-second of this thread
//! (from `/proc/thread-self/schedstat`), next to wall-clock throughput. On a shared machine
//! the wall clock also counts time the thread spent waiting for a core.
//! Run with `cargo bench -p lf-syntax --bench throughput`.

use std::hint::black_box;
use std::time::{Duration, Instant};

fn cpu_time() -> Option<Duration> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let nanos: u64 = text.split_whitespace().next()?.parse().ok()?;
    Some(Duration::from_nanos(nanos))
}

fn measure(name: &str, bytes: usize, runs: usize, mut f: impl FnMut()) {
    f(); // warm up
    let (wall0, cpu0) = (Instant::now(), cpu_time());
    for _ in 0..runs {
        f();
    }
    let wall = wall0.elapsed();
    let mb = (bytes * runs) as f64 / (1024.0 * 1024.0);
    match (cpu0, cpu_time()) {
        (Some(a), Some(b)) => println!(
            "{name:<28} {:>8.1} MiB/s per CPU-second   {:>8.1} MiB/s wall",
            mb / (b - a).as_secs_f64(),
            mb / wall.as_secs_f64()
        ),
        _ => println!("{name:<28} {:>8.1} MiB/s wall", mb / wall.as_secs_f64()),
    }
}

fn main() {
    if std::env::args().any(|a| a == "--list") {
        return;
    }
    let text = lf_gen::state_machine("bench", 10 << 20, 42);
    let lexed = lf_syntax::lexer::lex(&text);
    let significant = lexed.tokens.iter().filter(|t| !t.kind.is_trivia()).count();
    println!(
        "input: {} bytes, {} tokens ({} non-trivia)",
        text.len(),
        lexed.tokens.len(),
        significant
    );
    measure("lex (10 MiB generated)", text.len(), 10, || {
        black_box(lf_syntax::lexer::lex(black_box(&text)));
    });
    measure("lex+parse (10 MiB generated)", text.len(), 5, || {
        black_box(lf_syntax::parse(black_box(&text)));
    });
}
