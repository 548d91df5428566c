//! The sandbox against hostile scripts and worlds (issue 26): every way out of the sandbox is
//! closed, and every way to hang the run (a backtracking pattern in C, a caught limit, an
//! endless loop in a coroutine or a world handler, a slow run) ends with an error in time.

mod support;

use lf_run::{ErrorKind, Options, Place};
use std::time::{Duration, Instant};
use support::{error, run_with, Run};

/// The pattern of the issue: exponential backtracking inside `string.find`.
const HOSTILE: &str = r#"string.find(string.rep("a", 5000), string.rep("a*", 30) .. "b")"#;

/// Runs a machine whose `entry` is `script` (one line, on line 3) with `options`.
fn entry_with(script: &str, world: &str, options: Options) -> Run {
    let text = format!("m {{\n  port done true\n  entry @{{\n{script}\n  }}@\n}}");
    run_with(&[&text], world, serde_json::json!({}), options)
}

/// A tenth of the default instruction limit keeps the debug build's tests quick.
fn entry(script: &str) -> Run {
    entry_with(script, "", quick())
}

fn quick() -> Options {
    Options {
        limits: lf_run::lua::Limits {
            instructions: 1_000_000,
            ..Default::default()
        },
        ..Options::default()
    }
}

fn line(error: &lf_run::RunError) -> u32 {
    match &error.place {
        Some(Place::Source(location)) => location.line,
        other => panic!("no source position: {other:?}"),
    }
}

/// Asserts that `run` ended with `kind` within `seconds` of `started`.
fn ended_in_time(run: &Run, kind: ErrorKind, started: Instant, seconds: f64) {
    let error = error(run);
    assert_eq!(error.kind, kind, "{}", error.message);
    let took = started.elapsed().as_secs_f64();
    assert!(took < seconds, "took {took} s: {}", error.message);
}

#[test]
fn a_backtracking_pattern_in_an_entry_is_an_instruction_limit_error() {
    for script in [
        HOSTILE.to_string(),
        // Through the string metatable, and in the other three functions.
        r#"local s = ("a"):rep(5000); s:find(("a*"):rep(30) .. "b")"#.to_string(),
        r#"string.match(("a"):rep(5000), ("a*"):rep(30) .. "b")"#.to_string(),
        r#"string.gsub(("a"):rep(5000), ("a*"):rep(30) .. "b", "")"#.to_string(),
        r#"for _ in string.gmatch(("a"):rep(5000), ("a*"):rep(30) .. "b") do end"#.to_string(),
    ] {
        let started = Instant::now();
        let run = entry(&script);
        ended_in_time(&run, ErrorKind::InstructionLimit, started, 10.0);
        let error = error(&run);
        assert_eq!(line(error), 4, "{script}: {}", error.message);
        assert!(
            error.message.contains("instruction limit"),
            "{}",
            error.message
        );
    }
}

#[test]
fn a_backtracking_pattern_in_a_world_handler_is_an_error() {
    let world =
        format!("[events.arm.state]\nlua = '''\nlocal found = {HOSTILE}\nreturn found\n'''\n");
    let text = "m {\n  port done service(\"arm\").event(\"state\") ~= nil\n}";
    let started = Instant::now();
    let run = run_with(&[text], &world, serde_json::json!({}), quick());
    ended_in_time(&run, ErrorKind::InstructionLimit, started, 10.0);
    assert!(
        error(&run).message.contains("world handler"),
        "{}",
        error(&run).message
    );
}

#[test]
fn a_caught_limit_is_raised_again() {
    for script in [
        "while true do pcall(function() while true do end end) end",
        "while true do xpcall(function() while true do end end, function(m) return m end) end",
        &format!("while true do pcall(function() {HOSTILE} end) end"),
        "while true do coroutine.resume(coroutine.create(function() while true do end end)) end",
    ] {
        let started = Instant::now();
        let run = entry(script);
        ended_in_time(&run, ErrorKind::InstructionLimit, started, 10.0);
    }
}

#[test]
fn an_endless_loop_in_a_coroutine_is_an_error() {
    let started = Instant::now();
    let run = entry("coroutine.wrap(function() while true do end end)()");
    ended_in_time(&run, ErrorKind::InstructionLimit, started, 10.0);
}

#[test]
fn the_wall_clock_ends_a_script_naming_its_state_and_line() {
    let options = Options {
        wall_limit: Some(Duration::from_millis(200)),
        limits: lf_run::lua::Limits {
            instructions: u64::MAX,
            ..Default::default()
        },
        ..Options::default()
    };
    let started = Instant::now();
    let run = entry_with(
        "local i = 0\nwhile true do i = i + 1 end",
        "",
        options.clone(),
    );
    ended_in_time(&run, ErrorKind::WallClockLimit, started, 5.0);
    let error = error(&run);
    assert_eq!(error.state, "m");
    assert_eq!(line(error), 5, "{}", error.message);
    assert!(
        error.message.contains("wall-clock limit of 0.2 s"),
        "{}",
        error.message
    );

    // In a world handler, and between steps of a run that never ends.
    let world = "[events.arm.state]\nlua = 'while true do end'\n";
    let text = "m {\n  port done service(\"arm\").event(\"state\") ~= nil\n}";
    let started = Instant::now();
    let run = run_with(&[text], world, serde_json::json!({}), options.clone());
    ended_in_time(&run, ErrorKind::WallClockLimit, started, 5.0);
    let slow = Options {
        max_time_ms: u64::MAX / 2,
        ..options
    };
    // (A step that changes nothing would be skipped to the timeout: this one prints.)
    let text = "m {\n  port done false\n  action true @{ print(1) }@\n}";
    let started = Instant::now();
    let run = run_with(&[text], "", serde_json::json!({}), slow);
    ended_in_time(&run, ErrorKind::WallClockLimit, started, 5.0);
    assert_eq!(support::error(&run).state, "m");
}

#[test]
fn unsafe_names_are_not_reachable() {
    let names = [
        "io",
        "os.execute",
        "os.getenv",
        "os.exit",
        "os.remove",
        "require",
        "load",
        "loadstring",
        "dofile",
        "loadfile",
        "debug",
        "string.dump",
        "getmetatable('').__index.dump",
        "collectgarbage",
        "package",
        "_G",
    ];
    let types: Vec<String> = names.iter().map(|n| format!("type({n})")).collect();
    let run = entry(&format!("print({})", types.join(", ")));
    assert_eq!(
        printed(&run),
        vec!["nil"; names.len()].join("\t"),
        "{names:?}"
    );
    // What is left works.
    let run = entry("print(type(os.clock), type(os.time), type(rawequal), type(string.rep))");
    assert_eq!(printed(&run), "function\tfunction\tfunction\tfunction");
}

/// The text of the run's only `print`.
fn printed(run: &Run) -> String {
    let texts: Vec<&str> = run
        .events
        .iter()
        .filter_map(|e| match &e.kind {
            lf_run::EventKind::Print { text } => Some(text.as_str()),
            _ => None,
        })
        .collect();
    assert_eq!(texts.len(), 1, "{}", run.lines.join("\n"));
    texts[0].to_string()
}

#[test]
fn the_string_metatable_serves_the_bounded_functions() {
    let run = entry(
        "local meta = getmetatable('')\n\
         print(meta.__index.find == string.find, ('ab'):rep(2), ('hello'):find('l+'))",
    );
    assert_eq!(printed(&run), "true\tabab\t3\t4");
}

#[test]
fn deep_recursion_is_a_lua_error() {
    let started = Instant::now();
    let options = Options {
        limits: lf_run::lua::Limits {
            instructions: u64::MAX,
            ..Default::default()
        },
        ..Options::default()
    };
    let run = entry_with(
        "local function f(n) return 1 + f(n + 1) end\nf(1)",
        "",
        options,
    );
    let error = error(&run);
    assert!(
        matches!(error.kind, ErrorKind::Lua | ErrorKind::MemoryLimit),
        "{error:?}"
    );
    assert!(started.elapsed() < Duration::from_secs(10));
}

#[test]
fn huge_allocations_end_with_the_memory_limit() {
    for script in [
        "local s = string.rep('x', 1 << 30)",
        "local t = {} for i = 1, 1 << 26 do t[i] = i end",
        "local s = 'x' for i = 1, 40 do s = s .. s end",
    ] {
        let started = Instant::now();
        let options = Options {
            limits: lf_run::lua::Limits {
                instructions: u64::MAX,
                ..Default::default()
            },
            ..Options::default()
        };
        let run = entry_with(script, "", options);
        ended_in_time(&run, ErrorKind::MemoryLimit, started, 10.0);
    }
    // Nothing to allocate, yet C's `string.rep` would loop 2^62 times.
    let run = entry("print(#string.rep('', 1 << 62), string.rep('ab', 2, ','))");
    assert_eq!(printed(&run), "0\tab,ab");
}
