//! A contention-proof companion to `parse.rs`: throughput per CPU-second of this thread
//! (from `/proc/thread-self/schedstat`), next to wall-clock throughput. On a shared machine
//! the wall clock also counts time the thread spent waiting for a core.
//! Run with `cargo bench -p lf-syntax --bench throughput`.

// The allocator `lfc` ships with (see crates/lfc/src/main.rs): the figures are what users get.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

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
    measure("format (10 MiB generated)", text.len(), 2, || {
        black_box(lf_syntax::format::format(black_box(&text)).ok());
    });
    luac(&text);
}

/// The Lua of `entry`, `exit` and `action` (clientData scripts are not Lua).
fn lua_scripts(text: &str) -> Vec<String> {
    use lf_syntax::ast::{Element, State, StateKind};
    fn walk(state: &State, text: &str, out: &mut Vec<String>) {
        if let StateKind::Inline(body) = &state.kind {
            for element in &body.elements {
                let script = match element {
                    Element::Entry(s) | Element::Exit(s) => Some(&s.script),
                    Element::Action(a) => Some(&a.script),
                    Element::Child(child) => {
                        walk(child, text, out);
                        None
                    }
                    _ => None,
                };
                if let Some(script) = script {
                    out.push(script.content.text(text).to_owned());
                }
            }
        }
    }
    let parse = lf_syntax::parse(text);
    let mut out = Vec::new();
    if let Some(root) = &parse.file.root {
        walk(root, text, &mut out);
    }
    out
}

/// CPU seconds used by waited-for children (`cutime + cstime` of `/proc/self/stat`).
fn children_cpu() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let fields: Vec<&str> = stat.rsplit_once(')')?.1.split_whitespace().collect();
    // After the command name: state is field 3, so cutime (16) and cstime (17) are at 13, 14.
    let ticks: f64 = fields.get(13)?.parse::<f64>().ok()? + fields.get(14)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

/// `luac5.3 -p` over the same scripts, as a reference point (skipped when it is not installed).
fn luac(text: &str) {
    let scripts = lua_scripts(text);
    let bytes: usize = scripts.iter().map(String::len).sum();
    let dir = std::env::temp_dir().join(format!("lf-bench-lua-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    if std::fs::create_dir_all(&dir).is_err() {
        return;
    }
    let files: Vec<std::path::PathBuf> = scripts
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let path = dir.join(format!("{i}.lua"));
            let _ = std::fs::write(&path, s);
            path
        })
        .collect();
    let cpu0 = children_cpu();
    let wall0 = Instant::now();
    for batch in files.chunks(500) {
        match std::process::Command::new("luac5.3")
            .arg("-p")
            .args(batch)
            .status()
        {
            Ok(status) if status.success() => {}
            Ok(status) => {
                println!("luac5.3 -p failed: {status}");
                break;
            }
            Err(_) => {
                println!(
                    "luac5.3 not installed; skipping the Lua reference (apt-get install lua5.3)"
                );
                let _ = std::fs::remove_dir_all(&dir);
                return;
            }
        }
    }
    let wall = wall0.elapsed().as_secs_f64();
    let mb = bytes as f64 / (1024.0 * 1024.0);
    let cpu = match (cpu0, children_cpu()) {
        (Some(a), Some(b)) if b > a => format!("{:>8.1} MiB/s per CPU-second", mb / (b - a)),
        _ => String::from("(no CPU time)"),
    };
    println!(
        "{:<28} {cpu}   {:>8.1} MiB/s wall  ({} scripts, {} bytes)",
        "luac5.3 -p (same scripts)",
        mb / wall,
        scripts.len(),
        bytes
    );
    let _ = std::fs::remove_dir_all(&dir);
}
