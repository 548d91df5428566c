//! `lfc test`'s test files: TOML files in a bundle's `tests/` folder, each with one or more
//! `[[test]]` tables (format in the README), and the checks of what must hold after a run.

use crate::engine::{Options, Runner};
use crate::program::Program;
use crate::properties::PropertyDef;
use crate::trace::{End, EventKind, TraceEvent};
use crate::value::Value;
use crate::world::{
    resolve, toml_value, EventDef, OperationDef, StubDef, TomlText, World, WorldError, WorldTables,
};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Duration;
use toml::Spanned;

/// A test, ready to run.
#[derive(Clone, Debug)]
pub struct TestCase {
    pub name: String,
    pub file: PathBuf,
    /// 1-based line of its `[[test]]` table.
    pub line: u32,
    pub machine: String,
    pub parameter: Value,
    pub world: World,
    pub expect: Expect,
    pub max_time_ms: u64,
    /// The test's `max_wall_time` (`None`: not given; `lfc test --max-wall-time` or
    /// [`crate::engine::DEFAULT_WALL_LIMIT`] then bounds it); zero is unbounded.
    pub wall_limit: Option<Duration>,
}

/// What must hold after the run.
#[derive(Clone, Debug, Default)]
pub struct Expect {
    pub port: Option<String>,
    pub result: Option<Value>,
    pub tolerance: f64,
    pub calls: Option<Vec<CallMatch>>,
    pub activated: Vec<String>,
    pub not_activated: Vec<String>,
    /// A run-time error whose message contains this text.
    pub error: Option<String>,
    /// The run must pass `max_time` without a root port.
    pub timeout: bool,
    /// The run must show none of `lfc explore`'s violations (`explore::checks`): written into
    /// the counterexamples of `lfc explore --write-tests`.
    pub no_violation: bool,
}

#[derive(Clone, Debug)]
pub struct CallMatch {
    pub service: String,
    pub operation: String,
    /// Fields the request must hold (a subset match; numbers within the tolerance).
    pub request: Option<Value>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TestFile {
    /// A world shared by the file's tests (relative to the file).
    world: Option<String>,
    #[serde(default)]
    test: Vec<Spanned<TestDef>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TestDef {
    name: String,
    machine: String,
    parameter: Option<toml::Value>,
    world: Option<String>,
    /// Virtual seconds the run may take (default 600).
    max_time: Option<f64>,
    /// Real seconds the run may take (default 60; 0: unbounded).
    max_wall_time: Option<f64>,
    #[serde(default)]
    events: BTreeMap<String, BTreeMap<String, Spanned<EventDef>>>,
    #[serde(default)]
    operations: BTreeMap<String, BTreeMap<String, Spanned<OperationDef>>>,
    #[serde(default)]
    stubs: BTreeMap<String, Spanned<StubDef>>,
    /// `[[test.property]]`: properties of this test, besides its world's.
    #[serde(default)]
    property: Vec<Spanned<PropertyDef>>,
    expect: Spanned<ExpectDef>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ExpectDef {
    port: Option<String>,
    result: Option<toml::Value>,
    tolerance: Option<f64>,
    calls: Option<Vec<CallDef>>,
    #[serde(default)]
    activated: Vec<String>,
    #[serde(default)]
    not_activated: Vec<String>,
    error: Option<String>,
    #[serde(default)]
    timeout: bool,
    #[serde(default)]
    no_violation: bool,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CallDef {
    service: String,
    operation: String,
    request: Option<toml::Value>,
}

/// Reads the tests of one file; errors name the file, line and column.
pub fn parse_file(path: &Path, text: &str) -> Result<Vec<TestCase>, WorldError> {
    let toml_text = TomlText { file: path, text };
    let file: TestFile = toml::from_str(text).map_err(|e| toml_text.toml_error(&e))?;
    let shared = match &file.world {
        Some(name) => Some(World::load(&resolve(path, name))?),
        None => None,
    };
    let mut cases = Vec::new();
    for def in file.test {
        let offset = def.span().start;
        let line = toml_text.location(offset).line;
        let def = def.into_inner();
        let mut world = match (&def.world, &shared) {
            (Some(name), _) => World::load(&resolve(path, name))?,
            (None, Some(shared)) => shared.clone(),
            (None, None) => World::default(),
        };
        // The test's own tables, over the shared world.
        let inline = WorldTables {
            events: def.events,
            operations: def.operations,
            stubs: def.stubs,
            services: Default::default(),
            explore: None,
            property: def.property,
        };
        world.add(&toml_text, inline)?;
        let expect_offset = def.expect.span().start;
        let expect = def.expect.into_inner();
        if expect.port.is_none()
            && expect.error.is_none()
            && !expect.timeout
            && !expect.no_violation
        {
            return Err(toml_text.error(
                expect_offset,
                format!(
                    "test `{}`: `expect` needs `port`, `error`, `timeout = true` or `no_violation = true`",
                    def.name
                ),
            ));
        }
        let value = |v: Option<toml::Value>| -> Result<Option<Value>, WorldError> {
            v.map(|v| toml_value(&v).map_err(|m| toml_text.error(expect_offset, m)))
                .transpose()
        };
        let calls = match expect.calls {
            Some(calls) => Some(
                calls
                    .into_iter()
                    .map(|c| {
                        Ok(CallMatch {
                            service: c.service,
                            operation: c.operation,
                            request: value(c.request)?,
                        })
                    })
                    .collect::<Result<Vec<_>, WorldError>>()?,
            ),
            None => None,
        };
        let max_time = def.max_time.unwrap_or(600.0);
        if !max_time.is_finite() || max_time < 0.0 {
            return Err(toml_text.error(offset, "`max_time` must be a number of seconds ≥ 0"));
        }
        let wall_limit = match def.max_wall_time {
            None => None,
            Some(seconds) => Some(wall_seconds(seconds).ok_or_else(|| {
                toml_text.error(offset, "`max_wall_time` must be a number of seconds ≥ 0")
            })?),
        };
        cases.push(TestCase {
            wall_limit,
            name: def.name,
            file: path.to_path_buf(),
            line,
            machine: def.machine,
            parameter: match def.parameter {
                Some(v) => toml_value(&v).map_err(|m| toml_text.error(offset, m))?,
                None => Value::Nil,
            },
            world,
            expect: Expect {
                port: expect.port,
                result: value(expect.result)?,
                tolerance: expect.tolerance.unwrap_or(1e-9),
                calls,
                activated: expect.activated,
                not_activated: expect.not_activated,
                error: expect.error,
                timeout: expect.timeout,
                no_violation: expect.no_violation,
            },
            max_time_ms: (max_time * 1000.0).round() as u64,
        });
    }
    Ok(cases)
}

/// The case named `name`; without a name, the only case. `Err` holds the names to choose from
/// (none found, or several and no name given).
pub fn pick(cases: Vec<TestCase>, name: Option<&str>) -> Result<TestCase, Vec<String>> {
    let found = match name {
        Some(name) => cases.iter().position(|c| c.name == name),
        None => (cases.len() == 1).then_some(0),
    };
    match found {
        Some(i) => Ok(cases.into_iter().nth(i).expect("a found case")),
        None => Err(cases.into_iter().map(|c| c.name).collect()),
    }
}

/// A wall-clock bound from seconds (the test key and the `--max-wall-time` flags), `None`
/// when it is not a number ≥ 0.
pub fn wall_seconds(seconds: f64) -> Option<Duration> {
    Duration::try_from_secs_f64(seconds).ok()
}

/// `Options::wall_limit` for a bound where zero means unbounded.
pub fn wall_limit(bound: Duration) -> Option<Duration> {
    (!bound.is_zero()).then_some(bound)
}

/// The result of one test.
#[derive(Clone, Debug)]
pub struct TestResult {
    pub failures: Vec<String>,
    pub end: End,
    pub time_ms: u64,
    pub steps: u64,
    pub trace: Vec<TraceEvent>,
    /// The run's coverage, when asked for (issue 22).
    pub coverage: Option<crate::coverage::Coverage>,
}

impl TestResult {
    pub fn passed(&self) -> bool {
        self.failures.is_empty()
    }
}

/// Runs `case` with `program` (built for its machine and world) and checks its expectations;
/// with `coverage`, records the run's coverage.
pub fn run(case: &TestCase, program: Program, coverage: bool) -> TestResult {
    let root = program.root().path.clone();
    let program = Arc::new(program);
    let options = Options {
        max_time_ms: case.max_time_ms,
        wall_limit: wall_limit(case.wall_limit.unwrap_or(crate::engine::DEFAULT_WALL_LIMIT)),
        ..Options::default()
    };
    let mut runner = match Runner::new(
        program.clone(),
        Arc::new(case.world.clone()),
        case.parameter.clone(),
        options,
    ) {
        Ok(runner) => runner,
        Err(error) => {
            return TestResult {
                failures: vec![error.message.clone()],
                end: End::Error(error),
                time_ms: 0,
                steps: 0,
                trace: Vec::new(),
                coverage: None,
            }
        }
    };
    if coverage {
        if let Err(message) = runner.set_coverage(true) {
            let error = crate::trace::RunError {
                message: format!("cannot record coverage: {message}"),
                state: root,
                place: None,
                kind: crate::trace::ErrorKind::Lua,
            };
            return TestResult {
                failures: vec![error.message.clone()],
                end: End::Error(error),
                time_ms: 0,
                steps: 0,
                trace: Vec::new(),
                coverage: None,
            };
        }
    }
    let mut trace = Vec::new();
    let end = runner.run(&mut |event| trace.push(event.clone()));
    let mut failures = Vec::new();
    let expect = &case.expect;
    match (&end, expect) {
        (End::Port { port, result }, _) => {
            if expect.error.is_some() || expect.timeout {
                failures.push(format!(
                    "expected {}, the run ended through `{port}`",
                    expected_end(expect)
                ));
            } else if let Some(want) = &expect.port {
                if want != port {
                    failures.push(format!("port: expected `{want}`, got `{port}`"));
                }
            }
            if let Some(want) = &expect.result {
                if !matches(want, result, expect.tolerance, false) {
                    failures.push(format!("result: expected {want}, got {result}"));
                }
            }
        }
        (End::Error(_) | End::TimedOut, _)
            if expect.no_violation && expect.error.is_none() && !expect.timeout => {}
        (End::Error(error), _) => match &expect.error {
            Some(text) if error.message.contains(text.as_str()) => {}
            Some(text) => failures.push(format!(
                "error: expected a message containing {text:?}, got {:?}",
                error.message
            )),
            None => failures.push(format!(
                "expected {}, the run stopped: {}",
                expected_end(expect),
                describe_error(error)
            )),
        },
        (End::TimedOut, _) => {
            if !expect.timeout {
                failures.push(format!(
                    "expected {}, no root port fired within {} s",
                    expected_end(expect),
                    crate::trace::seconds(case.max_time_ms)
                ));
            }
        }
    }
    if let Some(calls) = &expect.calls {
        let actual: Vec<(&str, &str, &Value)> = trace
            .iter()
            .filter_map(|e| match &e.kind {
                EventKind::Call {
                    service,
                    operation,
                    request,
                } => Some((service.as_str(), operation.as_str(), request)),
                _ => None,
            })
            .collect();
        let shown: Vec<String> = actual
            .iter()
            .map(|(s, o, r)| format!("{s}.{o}({r})"))
            .collect();
        let ok = actual.len() == calls.len()
            && calls.iter().zip(&actual).all(|(want, (s, o, r))| {
                want.service == *s
                    && want.operation == *o
                    && want
                        .request
                        .as_ref()
                        .is_none_or(|m| matches(m, r, expect.tolerance, true))
            });
        if !ok {
            let wanted: Vec<String> = calls
                .iter()
                .map(|c| {
                    format!(
                        "{}.{}({})",
                        c.service,
                        c.operation,
                        c.request
                            .as_ref()
                            .map_or("…".to_string(), |r| format!("{r} ⊆"))
                    )
                })
                .collect();
            failures.push(format!(
                "calls: expected [{}], got [{}]",
                wanted.join(", "),
                shown.join(", ")
            ));
        }
    }
    let full = |path: &str| program.full_path(path);
    let snapshot = runner.snapshot();
    if expect.no_violation {
        let found =
            crate::explore::checks::of_end(&program, &case.world, snapshot, &end, runner.time_ms());
        if let Some(finding) = found {
            failures.push(format!(
                "lfc explore's {} check: {}",
                finding.kind.name(),
                finding.message
            ));
        }
    }
    for path in &expect.activated {
        match program.find(&full(path)) {
            Some(id) if snapshot.ever_active.contains(&id) => {}
            Some(_) => failures.push(format!("state `{}` was never activated", full(path))),
            None => failures.push(format!("there is no state `{}`", full(path))),
        }
    }
    for path in &expect.not_activated {
        match program.find(&full(path)) {
            Some(id) if snapshot.ever_active.contains(&id) => {
                failures.push(format!("state `{}` was activated", full(path)))
            }
            Some(_) => {}
            None => failures.push(format!("there is no state `{}`", full(path))),
        }
    }
    TestResult {
        failures,
        end,
        time_ms: runner.time_ms(),
        steps: runner.snapshot().step,
        trace,
        coverage: runner.coverage(),
    }
}

fn expected_end(expect: &Expect) -> String {
    match (&expect.port, &expect.error, expect.timeout) {
        (_, Some(text), _) => format!("a run-time error containing {text:?}"),
        (_, _, true) => "a timeout".to_string(),
        (Some(port), _, _) => format!("port `{port}`"),
        _ => "an end".to_string(),
    }
}

fn describe_error(error: &crate::RunError) -> String {
    match &error.place {
        Some(place) => format!("{} (at {place}, state {})", error.message, error.state),
        None => format!("{} (state {})", error.message, error.state),
    }
}

/// Whether `actual` matches `want`: equal, numbers within `tolerance`; with `subset`, structs
/// may hold more fields than `want` names.
pub fn matches(want: &Value, actual: &Value, tolerance: f64, subset: bool) -> bool {
    match (want, actual) {
        (Value::Number(a), Value::Number(b)) => (a - b).abs() <= tolerance,
        (Value::Array(a), Value::Array(b)) => {
            a.len() == b.len()
                && a.iter()
                    .zip(b)
                    .all(|(x, y)| matches(x, y, tolerance, subset))
        }
        (Value::Struct(a), Value::Struct(b)) => {
            (subset || a.len() == b.len())
                && a.iter().all(|(k, v)| {
                    actual
                        .field(k)
                        .is_some_and(|w| matches(v, w, tolerance, subset))
                })
        }
        (a, b) => a == b,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_tests_with_inline_worlds() {
        let text = r#"
[[test]]
name = "ok"
machine = "m"
parameter = { x = 1 }
[test.operations.arm.move]
success = {}
[test.expect]
port = "done"
calls = [{ service = "arm", operation = "move", request = { q = 1 } }]
"#;
        let cases = parse_file(Path::new("t.toml"), text).unwrap();
        assert_eq!(cases.len(), 1);
        assert_eq!(cases[0].line, 2);
        assert!(cases[0]
            .world
            .operations
            .contains_key(&("arm".into(), "move".into())));
        let error = parse_file(
            Path::new("t.toml"),
            "[[test]]\nname = \"x\"\nmachine = \"m\"\n[test.expect]\nresult = 1\n",
        )
        .unwrap_err();
        assert_eq!(error.location.line, 4, "{error}");
    }

    #[test]
    fn matching_allows_tolerance_and_subsets() {
        let want = Value::from_json(&serde_json::json!({"w": 0.02}));
        let got = Value::from_json(&serde_json::json!({"w": 0.0200001, "extra": 1}));
        assert!(matches(&want, &got, 1e-3, true));
        assert!(!matches(&want, &got, 1e-3, false));
        assert!(!matches(&want, &got, 1e-9, true));
    }
}
