//! `--write-tests DIR`: each violation as a `[[test]]` in the `lfc test` format, its world
//! pinned to the run's choices (every call's reply in call order, every stub's end), expecting
//! `no_violation = true`, so `lfc test` fails on it until the app is fixed.

use super::{Report, Violation};
use crate::value::Value;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Component, Path, PathBuf};

/// What the written tests start from.
pub struct Origin<'a> {
    pub machine: &'a str,
    pub parameter: &'a Value,
    /// The world file the search used, if any.
    pub world: Option<&'a Path>,
    pub max_time_ms: u64,
}

/// Writes one file per violation into `dir` (created if missing); returns their paths.
pub fn write(report: &Report, origin: &Origin, dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir)?;
    let mut written = Vec::new();
    for (i, violation) in report.violations.iter().enumerate() {
        let name = format!(
            "explore-{}-{}-{}.toml",
            origin.machine,
            i + 1,
            violation.finding.kind.name()
        );
        let path = dir.join(name);
        let text = test_file(violation, i + 1, origin, dir);
        let temporary = dir.join(format!(".{}.tmp", std::process::id()));
        std::fs::write(&temporary, text)?;
        std::fs::rename(&temporary, &path)?;
        written.push(path);
    }
    Ok(written)
}

/// The text of the test file for violation number `n`, to be written into `dir`.
pub fn test_file(violation: &Violation, n: usize, origin: &Origin, dir: &Path) -> String {
    let finding = &violation.finding;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "# Written by `lfc explore`: a counterexample; `lfc test` fails on it until the app is fixed."
    );
    let _ = writeln!(
        out,
        "# {} in `{}`: {}",
        finding.kind.name(),
        finding.state,
        finding.message.replace('\n', " ")
    );
    for decision in violation.decisions() {
        let _ = writeln!(out, "# choice: {}", decision.describe().replace('\n', " "));
    }
    if let Some(world) = origin.world {
        let _ = writeln!(out, "world = {}", string(&relative(dir, world)));
    }
    let _ = writeln!(out);
    let _ = writeln!(out, "[[test]]");
    let _ = writeln!(
        out,
        "name = {}",
        string(&format!(
            "explore {n}: {} in {}",
            finding.kind.name(),
            finding.state
        ))
    );
    let _ = writeln!(out, "machine = {}", string(origin.machine));
    if !origin.parameter.is_nil() {
        let _ = writeln!(out, "parameter = {}", inline(origin.parameter));
    }
    let _ = writeln!(
        out,
        "max_time = {}",
        number(origin.max_time_ms as f64 / 1000.0)
    );
    let replay = &violation.replay;
    let mut calls: BTreeMap<(&str, &str), Vec<String>> = BTreeMap::new();
    for (service, operation, reply) in &replay.calls {
        let (key, value) = match &reply.outcome {
            crate::world::Outcome::Success(v) => ("success", v),
            crate::world::Outcome::Error(v) => ("error", v),
        };
        calls
            .entry((service.as_str(), operation.as_str()))
            .or_default()
            .push(format!(
                "{{ delay = {}, {key} = {} }}",
                number(reply.delay_ms as f64 / 1000.0),
                inline(value)
            ));
    }
    for ((service, operation), replies) in &calls {
        let _ = writeln!(out, "[test.operations.{}.{}]", key(service), key(operation));
        let _ = writeln!(out, "replies = [{}]", replies.join(", "));
    }
    let mut stubs: BTreeMap<&str, Vec<(u64, &crate::world::StubEnd)>> = BTreeMap::new();
    for (machine, at_ms, end) in &replay.stubs {
        stubs
            .entry(machine.as_str())
            .or_default()
            .push((*at_ms, end));
    }
    for (machine, ends) in &stubs {
        let _ = writeln!(out, "[test.stubs.{}]", key(machine));
        let first = ends[0].1;
        if ends.iter().all(|(_, e)| *e == first) {
            let _ = writeln!(out, "port = {}", string(&first.port));
            let _ = writeln!(out, "after = {}", number(first.after_ms as f64 / 1000.0));
            if !first.result.is_nil() {
                let _ = writeln!(out, "result = {}", inline(&first.result));
            }
        } else {
            // Activations differ: the handler picks the end by the activation time.
            let mut lua = String::from("local ms = math.floor(t * 1000 + 0.5)\n");
            for (at_ms, end) in ends {
                let _ = writeln!(lua, "if ms == {at_ms} then return {} end", lua_end(end));
            }
            let _ = writeln!(lua, "return {}", lua_end(first));
            let _ = writeln!(out, "lua = {}", string(&lua));
        }
    }
    for decision in &replay.used {
        let (
            super::choices::PointKey::Event { service, event },
            super::choices::Alternative::Event(Some(_), source),
        ) = (&decision.key, &decision.chosen)
        else {
            continue;
        };
        let _ = writeln!(out, "[test.events.{}.{}]", key(service), key(event));
        match source {
            crate::world::EventSource::Constant(value) => {
                let _ = writeln!(out, "value = {}", inline(value));
            }
            crate::world::EventSource::Timeline(points) => {
                let points: Vec<String> = points
                    .iter()
                    .map(|(t, v)| {
                        format!(
                            "{{ t = {}, value = {} }}",
                            number(*t as f64 / 1000.0),
                            inline(v)
                        )
                    })
                    .collect();
                let _ = writeln!(out, "at = [{}]", points.join(", "));
            }
            // Alternatives are never Lua (the world reader refuses them).
            crate::world::EventSource::Lua(_) => {}
        }
    }
    let _ = writeln!(out, "[test.expect]");
    let _ = writeln!(out, "no_violation = true");
    out
}

fn lua_end(end: &crate::world::StubEnd) -> String {
    format!(
        "{{ port = {}, after = {}, result = {} }}",
        string(&end.port),
        number(end.after_ms as f64 / 1000.0),
        lua(&end.result)
    )
}

/// A TOML (and Lua) string literal: JSON's escapes are valid in both.
fn string(text: &str) -> String {
    serde_json::to_string(text).unwrap_or_else(|_| "\"\"".to_string())
}

fn number(n: f64) -> String {
    if n.is_nan() {
        "nan".to_string()
    } else if n.is_infinite() {
        if n > 0.0 { "inf" } else { "-inf" }.to_string()
    } else if n.fract() == 0.0 && n.abs() < 1e15 {
        format!("{}", n as i64)
    } else {
        format!("{n:?}")
    }
}

fn key(name: &str) -> String {
    if !name.is_empty()
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
    {
        name.to_string()
    } else {
        string(name)
    }
}

/// A value as a TOML inline value (`nil`, which TOML lacks, as `{}`).
fn inline(value: &Value) -> String {
    match value {
        Value::Nil => "{}".to_string(),
        Value::Bool(b) => b.to_string(),
        Value::Number(n) => number(*n),
        Value::String(s) => string(s),
        Value::Array(items) => format!(
            "[{}]",
            items.iter().map(inline).collect::<Vec<_>>().join(", ")
        ),
        Value::Struct(fields) if fields.is_empty() => "{}".to_string(),
        Value::Struct(fields) => format!(
            "{{ {} }}",
            fields
                .iter()
                .map(|(k, v)| format!("{} = {}", key(k), inline(v)))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// A value as a Lua constructor.
fn lua(value: &Value) -> String {
    match value {
        Value::Nil => "nil".to_string(),
        Value::Bool(b) => b.to_string(),
        Value::Number(n) if n.is_nan() => "(0/0)".to_string(),
        Value::Number(n) if n.is_infinite() => {
            if *n > 0.0 { "math.huge" } else { "-math.huge" }.to_string()
        }
        Value::Number(n) => number(*n),
        Value::String(s) => string(s),
        Value::Array(items) => format!(
            "{{ {} }}",
            items.iter().map(lua).collect::<Vec<_>>().join(", ")
        ),
        Value::Struct(fields) => format!(
            "{{ {} }}",
            fields
                .iter()
                .map(|(k, v)| format!("[{}] = {}", string(k), lua(v)))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// `to` as seen from the folder `from` (`../world.toml`), absolute when they share nothing.
fn relative(from: &Path, to: &Path) -> String {
    let absolute = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
    let (from, to) = (absolute(from), absolute(to));
    let a: Vec<Component> = from.components().collect();
    let b: Vec<Component> = to.components().collect();
    let common = a.iter().zip(&b).take_while(|(x, y)| x == y).count();
    if common == 0 {
        return to.display().to_string();
    }
    let mut path = PathBuf::new();
    for _ in common..a.len() {
        path.push("..");
    }
    for part in &b[common..] {
        path.push(part.as_os_str());
    }
    path.display().to_string().replace('\\', "/")
}
