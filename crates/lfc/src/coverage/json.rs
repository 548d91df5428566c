//! `coverage.json`: every counted item, for tools and the editors (schema in
//! the book's `reference/coverage.md` and `reference/coverage.schema.json`).

use super::{part_label, FileReport, Kind, Summary, Tally};
use lf_run::coverage::{Item, Key, Position, Unit, What};
use serde_json::{json, Map, Value};

/// The version of the schema (raised when a field changes meaning).
pub const SCHEMA_VERSION: u32 = 1;

fn tally(t: Tally) -> Value {
    json!({ "covered": t.covered, "total": t.total })
}

pub fn summary(summary: &Summary) -> Value {
    let mut object = Map::new();
    for kind in Kind::ALL {
        object.insert(kind.name().into(), tally(summary.of(kind)));
    }
    object.insert("all".into(), tally(summary.all()));
    let percent = (summary.all().percent() * 100.0).round() / 100.0;
    object.insert("percent".into(), json!(percent));
    Value::Object(object)
}

fn item(key: &Key, item: &Item) -> Value {
    let mut object = Map::new();
    let kind = match key.what {
        What::State => "state",
        What::Port(_) => "port",
        What::Condition(..) => "condition",
        What::Script(_) => "script",
        What::Where => "where",
        What::Line(..) => "line",
    };
    object.insert("kind".into(), json!(kind));
    object.insert("state".into(), json!(key.state));
    match &item.position {
        Position::Source { line, column } => {
            object.insert("line".into(), json!(line));
            object.insert("column".into(), json!(column));
        }
        Position::Compiled { part, .. } => {
            object.insert("compiled_part".into(), json!(part));
        }
    }
    match key.what {
        What::Port(i) => {
            object.insert("part".into(), json!(lf_run::source::Part::Port(i).label()));
        }
        What::Condition(part, outcome) => {
            object.insert("part".into(), json!(part_label(part)));
            object.insert("outcome".into(), json!(outcome));
        }
        What::Script(part) => {
            object.insert("part".into(), json!(part_label(part)));
        }
        What::Line(part, lua_line) => {
            object.insert("part".into(), json!(part_label(part)));
            object.insert("lua_line".into(), json!(lua_line));
        }
        What::State | What::Where => {}
    }
    if !item.port.is_empty() {
        object.insert("port".into(), json!(item.port));
    }
    object.insert("count".into(), json!(item.count));
    if key.what == What::State {
        object.insert("preempted".into(), json!(item.preempted));
    }
    Value::Object(object)
}

pub fn render(files: &[FileReport]) -> String {
    let total = files
        .iter()
        .fold(Summary::default(), |s, f| s.plus(&f.summary()));
    let files: Vec<Value> = files
        .iter()
        .map(|file| {
            let (path, machine) = match &file.unit {
                Unit::File(_) => (json!(file.name), Value::Null),
                Unit::Compiled(machine) => (Value::Null, json!(machine)),
            };
            json!({
                "file": path,
                "machine": machine,
                "bundle": file.bundle,
                "summary": summary(&file.summary()),
                "items": file.items.iter().map(|(k, i)| item(k, i)).collect::<Vec<_>>(),
            })
        })
        .collect();
    let document = json!({
        "version": SCHEMA_VERSION,
        "summary": summary(&total),
        "files": files,
    });
    let mut text = serde_json::to_string_pretty(&document).unwrap_or_default();
    text.push('\n');
    text
}
