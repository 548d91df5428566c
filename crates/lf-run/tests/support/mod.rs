//! Small machines from `.lf` text, run against a world from TOML text.
#![allow(dead_code)]

use lf_run::program::{Loaded, Machines, Program};
use lf_run::source::SourceMap;
use lf_run::{End, Options, Runner, TraceEvent, Value, World};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

pub struct Sources {
    texts: HashMap<String, String>,
    stubs: Vec<String>,
}

impl Sources {
    pub fn new(texts: &[&str], world: &World) -> Sources {
        let texts = texts
            .iter()
            .map(|text| {
                let name = text
                    .trim_start()
                    .split([' ', '{'])
                    .next()
                    .unwrap_or("")
                    .to_string();
                (name, text.to_string())
            })
            .collect();
        Sources {
            texts,
            stubs: world.stubs.keys().cloned().collect(),
        }
    }
}

impl Machines for Sources {
    fn load(&self, name: &str) -> Result<Option<Loaded>, String> {
        let Some(text) = self.texts.get(name) else {
            return Ok(None);
        };
        let parse = lf_syntax::parse(text);
        let (root, spans) =
            lf_model::lower_with_spans(&parse.file, text).map_err(|_| "lower".to_string())?;
        let file = PathBuf::from(format!("{name}.lf"));
        let text: Arc<str> = Arc::from(text.as_str());
        let index = Arc::new(lf_syntax::line_index::LineIndex::new(&text));
        let source = SourceMap::new(file.clone(), text, index, &spans);
        Ok(Some(Loaded {
            root,
            file: Some(file),
            source: Some(Arc::new(source)),
        }))
    }

    fn is_stubbed(&self, name: &str) -> bool {
        self.stubs.iter().any(|s| s == name)
    }
}

pub struct Run {
    pub end: End,
    pub events: Vec<TraceEvent>,
    pub lines: Vec<String>,
    pub runner: Runner,
}

pub fn world(text: &str) -> World {
    World::parse(Path::new("world.toml"), text).expect("world parses")
}

pub fn runner(
    texts: &[&str],
    world_text: &str,
    parameter: serde_json::Value,
    options: Options,
) -> Runner {
    let world = world(world_text);
    let sources = Sources::new(texts, &world);
    let name = texts[0].trim_start().split([' ', '{']).next().unwrap_or("");
    let program = Program::build(name, &sources).expect("program builds");
    Runner::new(
        Arc::new(program),
        Arc::new(world),
        Value::from_json(&parameter),
        options,
    )
    .expect("runner starts")
}

pub fn run_with(
    texts: &[&str],
    world_text: &str,
    parameter: serde_json::Value,
    options: Options,
) -> Run {
    let mut runner = runner(texts, world_text, parameter, options);
    let mut events = Vec::new();
    let end = runner.run(&mut |e| events.push(e.clone()));
    let lines = events
        .iter()
        .map(|e| e.to_string().trim().to_string())
        .collect();
    Run {
        end,
        events,
        lines,
        runner,
    }
}

pub fn run(texts: &[&str], world_text: &str) -> Run {
    let options = Options {
        max_time_ms: 10_000,
        ..Options::default()
    };
    run_with(texts, world_text, serde_json::json!({}), options)
}

/// The lines of a run's trace that contain `needle`.
pub fn lines_with<'a>(run: &'a Run, needle: &str) -> Vec<&'a str> {
    run.lines
        .iter()
        .filter(|l| l.contains(needle))
        .map(|l| l.as_str())
        .collect()
}

pub fn ended_through(run: &Run) -> Option<&str> {
    match &run.end {
        End::Port { port, .. } => Some(port),
        _ => None,
    }
}

pub fn error(run: &Run) -> &lf_run::RunError {
    match &run.end {
        End::Error(e) => e,
        other => panic!("expected an error, got {other:?}\n{}", run.lines.join("\n")),
    }
}

/// What `lfc explore` searches for the machine `texts[0]` (its root named by its first word)
/// in the world `world_text`.
pub fn explore_setup(texts: &[&str], world_text: &str, max_time_ms: u64) -> lf_run::explore::Setup {
    let world = world(world_text);
    let sources = Sources::new(texts, &world);
    let name = texts[0].trim_start().split([' ', '{']).next().unwrap_or("");
    let program = Program::build(name, &sources).expect("program builds");
    let interfaces = lf_run::explore::stub_interfaces(&sources, &world);
    lf_run::explore::Setup::new(
        Arc::new(program),
        Arc::new(world),
        Value::Nil,
        interfaces,
        max_time_ms,
    )
}

/// The search of `setup` on `jobs` threads, with the default bounds.
pub fn explore(setup: &lf_run::explore::Setup, jobs: usize) -> lf_run::explore::Report {
    let config = lf_run::explore::Config {
        jobs,
        ..lf_run::explore::Config::default()
    };
    lf_run::explore::explore(setup, &config).expect("the search runs")
}

/// A report's JSON lines without the wall time: what two searches with the same inputs must
/// share, whatever their threads.
pub fn report_lines(report: &lf_run::explore::Report) -> Vec<String> {
    lf_run::explore::report::json_lines(report)
        .into_iter()
        .map(|mut line| {
            if let Some(object) = line.as_object_mut() {
                object.remove("wall_s");
            }
            line.to_string()
        })
        .collect()
}
