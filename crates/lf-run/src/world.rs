//! The world: everything outside the machine (spec §7.7), written by the user as TOML with
//! optional Lua handlers. See the README for the format and examples.
//!
//! ```toml
//! [events.arm.state]                     # service("arm").event("state")
//! value = { is_singular = false }        # constant …
//! [events.arm.force]
//! at = [{ t = 0, value = 0 }, { t = 5, value = 9.5 }]   # … changing at given times …
//! [events.arm.wrench]
//! lua = "return { force = { 0, 0, -t } }"              # … or computed from the time `t`
//!
//! [operations.gripper.grasp]             # service("gripper").operation("grasp")
//! delay = 0.5
//! success = { width = 0.02 }             # or `error = …`, or `replies = [...]`, or `lua`
//!
//! [stubs.fe_lib_robot__wait]             # a linked machine replaced by a stub
//! lua = "return { port = 'success', after = parameter }"
//! ```

use crate::descriptor::Descriptors;
use crate::properties::{Property, PropertyDef};
use crate::source::Location;
use crate::value::Value;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use toml::Spanned;

/// A validated world.
#[derive(Clone, Debug, Default)]
pub struct World {
    pub events: BTreeMap<(String, String), EventSource>,
    pub operations: BTreeMap<(String, String), OperationSource>,
    pub stubs: BTreeMap<String, StubSource>,
    /// RaceCom descriptors by service (`[services.<name>] descriptors = [...]`).
    pub descriptors: BTreeMap<String, Descriptors>,
    /// `[explore]`: how `lfc explore` may vary this world.
    pub explore: ExploreSpec,
    /// `[[property]]`: what every run must keep ([`crate::properties`]).
    pub properties: Vec<Property>,
}

/// The world's `[explore]` section (README, "The `[explore]` section").
#[derive(Clone, Debug, Default)]
pub struct ExploreSpec {
    /// `fail`: whether operations not listed may fail (default: true).
    pub fail: Option<bool>,
    /// `delays`: the delays tried besides each reply's own (ms); `None`: the default set.
    pub delays_ms: Option<Vec<u64>>,
    /// `error_cause`: report ports named like errors left with an empty `error_cause`
    /// (default: true).
    pub error_cause: Option<bool>,
    pub operations: BTreeMap<(String, String), OperationChoices>,
    pub stubs: BTreeMap<String, StubChoices>,
    /// `[explore.events.S.E] alternatives`: other sources of an event the search tries
    /// (one is chosen for the whole run, before it starts).
    pub events: BTreeMap<(String, String), Vec<EventSource>>,
}

impl ExploreSpec {
    pub fn may_fail(&self, key: &(String, String)) -> bool {
        let own = self.operations.get(key).and_then(|o| o.fail);
        own.or(self.fail).unwrap_or(true)
    }

    pub fn checks_error_cause(&self) -> bool {
        self.error_cause.unwrap_or(true)
    }
}

/// `[explore.operations.S.O]`.
#[derive(Clone, Debug, Default)]
pub struct OperationChoices {
    pub fail: Option<bool>,
    /// Error values to try (default: the world's, the descriptor's type, or a text).
    pub errors: Vec<Value>,
    /// Delays (ms) instead of the section's.
    pub delays_ms: Option<Vec<u64>>,
}

/// `[explore.stubs.M]`.
#[derive(Clone, Debug, Default)]
pub struct StubChoices {
    /// Ports the stub may end through (besides the linked machine's own).
    pub ports: Vec<String>,
    /// Whether it may end earlier than its `after` (at once); default true.
    pub earlier: Option<bool>,
}

#[derive(Clone, Debug, PartialEq)]
pub enum EventSource {
    Constant(Value),
    /// Values from given times on (milliseconds, sorted); `nil` before the first.
    Timeline(Vec<(u64, Value)>),
    /// `lua`: the value computed from `t` (seconds).
    Lua(Handler),
}

#[derive(Clone, Debug)]
pub enum OperationSource {
    /// One reply per call; the last repeats.
    Replies(Vec<Reply>),
    /// `lua`: computed from `request`, `call` (1-based) and `t`.
    Lua(Handler),
}

#[derive(Clone, PartialEq, Debug)]
pub struct Reply {
    /// The delay runs use (a range's `min`).
    pub delay_ms: u64,
    pub outcome: Outcome,
    /// `delay = { min, max }`: the latest the reply may come (`lfc explore` tries both ends);
    /// `None`: exactly `delay_ms`.
    pub latest_ms: Option<u64>,
}

#[derive(Clone, PartialEq, Debug)]
pub enum Outcome {
    Success(Value),
    Error(Value),
}

impl Outcome {
    pub fn status(&self) -> &'static str {
        match self {
            Outcome::Success(_) => "success",
            Outcome::Error(_) => "error",
        }
    }

    pub fn value(&self) -> &Value {
        match self {
            Outcome::Success(v) | Outcome::Error(v) => v,
        }
    }
}

#[derive(Clone, Debug)]
pub enum StubSource {
    Fixed(StubEnd),
    /// `lua`: computed from `parameter` and `t`, returns `{port =, after =, result =}`.
    Lua(Handler),
}

/// How a stub ends: through `port` after `after_ms`, with `result`.
#[derive(Clone, PartialEq, Debug)]
pub struct StubEnd {
    pub port: String,
    pub after_ms: u64,
    pub result: Value,
}

/// A Lua handler of the world.
#[derive(Clone, Debug, PartialEq)]
pub struct Handler {
    pub code: String,
    /// Chunk name: `=world:events.arm.state`.
    pub chunk: String,
    /// Where Lua line 1 of the handler is written.
    pub start: Location,
}

/// A world file problem, with its position.
#[derive(Clone, PartialEq, Debug, thiserror::Error)]
#[error("{location}: {message}")]
pub struct WorldError {
    pub location: Location,
    pub message: String,
}

// ---------------------------------------------------------------------------------------------
// The file format (serde), shared with test files, which embed the same tables.

#[derive(Deserialize, Default, Debug)]
#[serde(deny_unknown_fields)]
pub struct WorldTables {
    #[serde(default)]
    pub events: BTreeMap<String, BTreeMap<String, Spanned<EventDef>>>,
    #[serde(default)]
    pub operations: BTreeMap<String, BTreeMap<String, Spanned<OperationDef>>>,
    #[serde(default)]
    pub stubs: BTreeMap<String, Spanned<StubDef>>,
    #[serde(default)]
    pub services: BTreeMap<String, Spanned<ServiceDef>>,
    #[serde(default)]
    pub explore: Option<Spanned<ExploreDef>>,
    #[serde(default)]
    pub property: Vec<Spanned<PropertyDef>>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct ExploreDef {
    fail: Option<bool>,
    delays: Option<Vec<f64>>,
    error_cause: Option<bool>,
    #[serde(default)]
    operations: BTreeMap<String, BTreeMap<String, Spanned<OperationChoiceDef>>>,
    #[serde(default)]
    stubs: BTreeMap<String, Spanned<StubChoiceDef>>,
    #[serde(default)]
    events: BTreeMap<String, BTreeMap<String, Spanned<EventChoiceDef>>>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct EventChoiceDef {
    /// Each as an `[events.S.E]` table: `value`, `at` or `lua`.
    alternatives: Vec<Spanned<EventDef>>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct OperationChoiceDef {
    fail: Option<bool>,
    #[serde(default)]
    errors: Vec<toml::Value>,
    delays: Option<Vec<f64>>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct StubChoiceDef {
    #[serde(default)]
    ports: Vec<String>,
    earlier: Option<bool>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct ServiceDef {
    /// Folders of `.op`/`.ev` files, relative to the file that names them.
    descriptors: Vec<Spanned<String>>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct EventDef {
    value: Option<toml::Value>,
    at: Option<Vec<Spanned<TimedValue>>>,
    lua: Option<Spanned<String>>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct TimedValue {
    t: f64,
    value: toml::Value,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct OperationDef {
    delay: Option<DelayDef>,
    success: Option<toml::Value>,
    error: Option<toml::Value>,
    replies: Option<Vec<Spanned<ReplyDef>>>,
    lua: Option<Spanned<String>>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct ReplyDef {
    delay: Option<DelayDef>,
    success: Option<toml::Value>,
    error: Option<toml::Value>,
}

/// `delay = 0.5`, or `delay = { min = 0.2, max = 2 }`.
#[derive(Deserialize, Debug, Clone, Copy)]
#[serde(untagged)]
pub enum DelayDef {
    Seconds(f64),
    Range { min: f64, max: f64 },
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct StubDef {
    port: Option<String>,
    after: Option<f64>,
    result: Option<toml::Value>,
    lua: Option<Spanned<String>>,
}

/// Positions in one TOML text.
pub struct TomlText<'a> {
    pub file: &'a Path,
    pub text: &'a str,
}

impl TomlText<'_> {
    pub fn location(&self, offset: usize) -> Location {
        let before = &self.text[..offset.min(self.text.len())];
        let line = before.matches('\n').count() as u32 + 1;
        let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) as u32 + 1;
        Location {
            file: self.file.to_path_buf(),
            line,
            column,
        }
    }

    pub fn error(&self, offset: usize, message: impl Into<String>) -> WorldError {
        WorldError {
            location: self.location(offset),
            message: message.into(),
        }
    }

    /// A TOML syntax or shape error as a [`WorldError`].
    pub fn toml_error(&self, error: &toml::de::Error) -> WorldError {
        let offset = error.span().map_or(0, |s| s.start);
        self.error(offset, error.message().trim().to_string())
    }
}

impl World {
    /// Reads and validates a world file.
    pub fn load(path: &Path) -> Result<World, WorldError> {
        let text = std::fs::read_to_string(path).map_err(|e| WorldError {
            location: Location {
                file: path.to_path_buf(),
                line: 1,
                column: 1,
            },
            message: format!("cannot read the world file: {e}"),
        })?;
        World::parse(path, &text)
    }

    pub fn parse(path: &Path, text: &str) -> Result<World, WorldError> {
        let toml_text = TomlText { file: path, text };
        let tables: WorldTables = toml::from_str(text).map_err(|e| toml_text.toml_error(&e))?;
        let mut world = World::default();
        world.add(&toml_text, tables)?;
        Ok(world)
    }

    /// Adds (and replaces) the entries of `tables`, validating them.
    pub fn add(&mut self, text: &TomlText, tables: WorldTables) -> Result<(), WorldError> {
        for (service, events) in tables.events {
            for (event, def) in events {
                let key = format!("events.{service}.{event}");
                let source = event_source(text, &key, def)?;
                self.events.insert((service.clone(), event), source);
            }
        }
        for (service, operations) in tables.operations {
            for (operation, def) in operations {
                let key = format!("operations.{service}.{operation}");
                let source = operation_source(text, &key, def)?;
                self.operations.insert((service.clone(), operation), source);
            }
        }
        for (machine, def) in tables.stubs {
            let key = format!("stubs.{machine}");
            let source = stub_source(text, &key, def)?;
            self.stubs.insert(machine, source);
        }
        for (service, def) in tables.services {
            let mut descriptors = Descriptors::default();
            for folder in &def.get_ref().descriptors {
                let at = folder.span().start;
                let located = |message: String| text.error(at, message);
                let folder = resolve(text.file, folder.get_ref());
                crate::descriptor::add_folder(&mut descriptors, &folder, &located)?;
            }
            self.descriptors.insert(service, descriptors);
        }
        if let Some(def) = tables.explore {
            self.add_explore(text, def)?;
        }
        for def in tables.property {
            self.properties
                .push(crate::properties::property(text, def)?);
        }
        Ok(())
    }

    /// `[explore]`, validated against the world's operations and stubs.
    fn add_explore(&mut self, text: &TomlText, def: Spanned<ExploreDef>) -> Result<(), WorldError> {
        let offset = def.span().start;
        let def = def.into_inner();
        let delays = |offset: usize, key: &str, list: Option<Vec<f64>>| {
            list.map(|list| {
                list.into_iter()
                    .map(|seconds| millis(text, offset, key, seconds))
                    .collect::<Result<Vec<u64>, WorldError>>()
            })
            .transpose()
        };
        let spec = &mut self.explore;
        spec.fail = def.fail.or(spec.fail);
        spec.error_cause = def.error_cause.or(spec.error_cause);
        if let Some(list) = delays(offset, "explore.delays", def.delays)? {
            spec.delays_ms = Some(list);
        }
        for (service, operations) in def.operations {
            for (operation, choice) in operations {
                let at = choice.span().start;
                let key = format!("explore.operations.{service}.{operation}");
                let pair = (service.clone(), operation);
                if !self.operations.contains_key(&pair) {
                    return Err(text.error(
                        at,
                        format!(
                            "`{key}`: the world does not define operation `{}` of service `{service}`",
                            pair.1
                        ),
                    ));
                }
                let choice = choice.into_inner();
                let errors = choice
                    .errors
                    .iter()
                    .map(|v| toml_value(v).map_err(|m| text.error(at, m)))
                    .collect::<Result<Vec<_>, _>>()?;
                let delays_ms = delays(at, &format!("{key}.delays"), choice.delays)?;
                self.explore.operations.insert(
                    pair,
                    OperationChoices {
                        fail: choice.fail,
                        errors,
                        delays_ms,
                    },
                );
            }
        }
        for (service, events) in def.events {
            for (event, choice) in events {
                let at = choice.span().start;
                let key = format!("explore.events.{service}.{event}");
                let pair = (service.clone(), event);
                if !self.events.contains_key(&pair) {
                    return Err(text.error(
                        at,
                        format!(
                            "`{key}`: the world does not define event `{}` of service `{service}`",
                            pair.1
                        ),
                    ));
                }
                let choice = choice.into_inner();
                if choice.alternatives.is_empty() {
                    return Err(text.error(at, format!("`{key}.alternatives` is empty")));
                }
                let mut sources = Vec::new();
                for def in choice.alternatives {
                    let at = def.span().start;
                    let source = event_source(text, &format!("{key}.alternatives"), def)?;
                    if matches!(source, EventSource::Lua(_)) {
                        return Err(text.error(
                            at,
                            format!("`{key}.alternatives`: give `value` or `at` (a Lua handler is the world's own source only)"),
                        ));
                    }
                    sources.push(source);
                }
                self.explore.events.insert(pair, sources);
            }
        }
        for (machine, choice) in def.stubs {
            let at = choice.span().start;
            if !self.stubs.contains_key(&machine) {
                return Err(text.error(
                    at,
                    format!("`explore.stubs.{machine}`: the world has no stub `{machine}`"),
                ));
            }
            let choice = choice.into_inner();
            if let Some(empty) = choice.ports.iter().find(|p| p.trim().is_empty()) {
                return Err(text.error(
                    at,
                    format!("`explore.stubs.{machine}.ports` holds an empty name {empty:?}"),
                ));
            }
            self.explore.stubs.insert(
                machine,
                StubChoices {
                    ports: choice.ports,
                    earlier: choice.earlier,
                },
            );
        }
        Ok(())
    }
}

fn exactly_one(
    text: &TomlText,
    offset: usize,
    key: &str,
    given: &[(&str, bool)],
) -> Result<usize, WorldError> {
    let names: Vec<&str> = given.iter().map(|(n, _)| *n).collect();
    let set: Vec<usize> = (0..given.len()).filter(|i| given[*i].1).collect();
    match set.as_slice() {
        [one] => Ok(*one),
        [] => Err(text.error(offset, format!("`{key}` needs one of {}", list(&names)))),
        _ => Err(text.error(
            offset,
            format!(
                "`{key}` gives {}; give only one",
                list(&set.iter().map(|i| names[*i]).collect::<Vec<_>>())
            ),
        )),
    }
}

fn list(names: &[&str]) -> String {
    names
        .iter()
        .map(|n| format!("`{n}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn millis(text: &TomlText, offset: usize, what: &str, seconds: f64) -> Result<u64, WorldError> {
    if !seconds.is_finite() || seconds < 0.0 {
        return Err(text.error(offset, format!("`{what}` must be a number of seconds ≥ 0")));
    }
    Ok((seconds * 1000.0).round() as u64)
}

fn handler(text: &TomlText, key: &str, code: &Spanned<String>) -> Result<Handler, WorldError> {
    let span = code.span();
    let raw = &text.text[span.start.min(text.text.len())..];
    // A multi-line string that starts with a line break begins on the next line.
    let skip = ["\"\"\"\n", "'''\n", "\"\"\"\r\n", "'''\r\n"]
        .iter()
        .any(|open| raw.starts_with(open));
    let mut start = text.location(span.start);
    if skip {
        start.line += 1;
        start.column = 1;
    }
    let handler = Handler {
        code: code.get_ref().clone(),
        chunk: format!("=world:{key}"),
        start,
    };
    if let Some((line, message)) = crate::lua::syntax_error(&handler.code, &handler.chunk) {
        let mut location = handler.start.clone();
        location.line += line.saturating_sub(1);
        return Err(WorldError {
            location,
            message: format!("Lua in `{key}.lua`: {message}"),
        });
    }
    Ok(handler)
}

fn event_source(
    text: &TomlText,
    key: &str,
    def: Spanned<EventDef>,
) -> Result<EventSource, WorldError> {
    let offset = def.span().start;
    let def = def.into_inner();
    let given = [
        ("value", def.value.is_some()),
        ("at", def.at.is_some()),
        ("lua", def.lua.is_some()),
    ];
    Ok(match exactly_one(text, offset, key, &given)? {
        0 => EventSource::Constant(value(text, offset, def.value)?),
        1 => {
            let mut timeline = Vec::new();
            for item in def.at.unwrap_or_default() {
                let at = item.span().start;
                let item = item.into_inner();
                let t = millis(text, at, "t", item.t)?;
                if timeline.last().is_some_and(|(last, _)| *last >= t) {
                    return Err(text.error(at, format!("`{key}.at`: times must increase")));
                }
                timeline.push((t, value(text, at, Some(item.value))?));
            }
            EventSource::Timeline(timeline)
        }
        _ => match &def.lua {
            Some(code) => EventSource::Lua(handler(text, key, code)?),
            None => EventSource::Constant(Value::Nil),
        },
    })
}

fn reply(
    text: &TomlText,
    offset: usize,
    key: &str,
    delay: Option<DelayDef>,
    success: Option<toml::Value>,
    error: Option<toml::Value>,
) -> Result<Reply, WorldError> {
    let given = [("success", success.is_some()), ("error", error.is_some())];
    let outcome = match exactly_one(text, offset, key, &given)? {
        0 => Outcome::Success(value(text, offset, success)?),
        _ => Outcome::Error(value(text, offset, error)?),
    };
    let (delay_ms, latest_ms) = match delay.unwrap_or(DelayDef::Seconds(0.0)) {
        DelayDef::Seconds(seconds) => (millis(text, offset, "delay", seconds)?, None),
        DelayDef::Range { min, max } => {
            let (min, max) = (
                millis(text, offset, "delay.min", min)?,
                millis(text, offset, "delay.max", max)?,
            );
            if min > max {
                return Err(text.error(
                    offset,
                    format!("`{key}.delay`: `min` is greater than `max`"),
                ));
            }
            (min, Some(max))
        }
    };
    Ok(Reply {
        delay_ms,
        outcome,
        latest_ms,
    })
}

fn operation_source(
    text: &TomlText,
    key: &str,
    def: Spanned<OperationDef>,
) -> Result<OperationSource, WorldError> {
    let offset = def.span().start;
    let def = def.into_inner();
    if let Some(code) = &def.lua {
        if def.replies.is_some() || def.success.is_some() || def.error.is_some() {
            return Err(text.error(
                offset,
                format!("`{key}` gives `lua` and a reply; give only one"),
            ));
        }
        return Ok(OperationSource::Lua(handler(text, key, code)?));
    }
    if let Some(replies) = def.replies {
        if def.success.is_some() || def.error.is_some() {
            return Err(text.error(
                offset,
                format!("`{key}` gives `replies` and a single reply; give only one"),
            ));
        }
        if replies.is_empty() {
            return Err(text.error(offset, format!("`{key}.replies` is empty")));
        }
        let mut list = Vec::new();
        for item in replies {
            let at = item.span().start;
            let item = item.into_inner();
            list.push(reply(
                text,
                at,
                key,
                item.delay.or(def.delay),
                item.success,
                item.error,
            )?);
        }
        return Ok(OperationSource::Replies(list));
    }
    let given = [
        ("success", def.success.is_some()),
        ("error", def.error.is_some()),
        ("replies", false),
        ("lua", false),
    ];
    if !given[0].1 && !given[1].1 {
        exactly_one(text, offset, key, &given)?;
    }
    Ok(OperationSource::Replies(vec![reply(
        text,
        offset,
        key,
        def.delay,
        def.success,
        def.error,
    )?]))
}

fn stub_source(
    text: &TomlText,
    key: &str,
    def: Spanned<StubDef>,
) -> Result<StubSource, WorldError> {
    let offset = def.span().start;
    let def = def.into_inner();
    if let Some(code) = &def.lua {
        if def.port.is_some() || def.after.is_some() || def.result.is_some() {
            return Err(text.error(
                offset,
                format!(
                    "`{key}` gives `lua` and `port`/`after`/`result`; the handler returns them"
                ),
            ));
        }
        return Ok(StubSource::Lua(handler(text, key, code)?));
    }
    let Some(port) = def.port else {
        return Err(text.error(offset, format!("`{key}` needs `port` (or `lua`)")));
    };
    Ok(StubSource::Fixed(StubEnd {
        port,
        after_ms: millis(text, offset, "after", def.after.unwrap_or(0.0))?,
        result: match def.result {
            Some(v) => value(text, offset, Some(v))?,
            None => Value::Nil,
        },
    }))
}

/// A TOML value as a run-time value (tables become structs, keys sorted as TOML keeps them).
fn value(text: &TomlText, offset: usize, v: Option<toml::Value>) -> Result<Value, WorldError> {
    let Some(v) = v else { return Ok(Value::Nil) };
    toml_value(&v).map_err(|message| text.error(offset, message))
}

pub fn toml_value(v: &toml::Value) -> Result<Value, String> {
    Ok(match v {
        toml::Value::String(s) => Value::String(s.clone()),
        toml::Value::Integer(i) => Value::Number(*i as f64),
        toml::Value::Float(f) => Value::Number(*f),
        toml::Value::Boolean(b) => Value::Bool(*b),
        toml::Value::Datetime(d) => {
            return Err(format!("dates are not values of a machine: `{d}`"))
        }
        toml::Value::Array(items) => {
            Value::Array(items.iter().map(toml_value).collect::<Result<_, _>>()?)
        }
        toml::Value::Table(table) => Value::Struct(
            table
                .iter()
                .map(|(k, v)| Ok((k.clone(), toml_value(v)?)))
                .collect::<Result<_, String>>()?,
        ),
    })
}

/// A world file given relative to `base` (the file that names it).
pub fn resolve(base: &Path, name: &str) -> PathBuf {
    base.parent().unwrap_or(Path::new(".")).join(name)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<World, WorldError> {
        World::parse(Path::new("w.toml"), text)
    }

    #[test]
    fn reads_every_kind_of_entry() {
        let world = parse(
            r#"
[events.arm.state]
value = { is_singular = false }
[events.arm.force]
at = [{ t = 0, value = 1 }, { t = 2.5, value = 2 }]
[events.arm.wrench]
lua = "return t"
[operations.gripper.grasp]
delay = 0.5
success = { width = 0.02 }
[operations.gripper.move]
replies = [{ error = "blocked" }, { success = {} }]
[stubs.fe_lib_robot__wait]
port = "success"
after = 1
"#,
        )
        .unwrap();
        assert_eq!(world.events.len(), 3);
        assert!(matches!(
            &world.events[&("arm".into(), "force".into())],
            EventSource::Timeline(t) if t[1].0 == 2500
        ));
        let OperationSource::Replies(replies) =
            &world.operations[&("gripper".into(), "grasp".into())]
        else {
            panic!("replies expected");
        };
        assert_eq!(replies[0].delay_ms, 500);
        assert!(
            matches!(&world.stubs["fe_lib_robot__wait"], StubSource::Fixed(s) if s.after_ms == 1000)
        );
    }

    #[test]
    fn errors_have_line_and_column() {
        let error = parse("[events.arm.state]\nvalu = 1\n").unwrap_err();
        assert_eq!(error.location.line, 2, "{error}");
        assert!(error.message.contains("valu"), "{error}");
        let error = parse("\n[operations.a.b]\ndelay = 1\n").unwrap_err();
        assert_eq!(error.location.line, 2, "{error}");
        assert!(error.message.contains("`success`"), "{error}");
        let error = parse("[events.a.b]\nvalue = 1\nlua = 'return 1'\n").unwrap_err();
        assert!(error.message.contains("give only one"), "{error}");
        let error = parse("[stubs.x]\nlua = \"\"\"\nreturn {\n\"\"\"\n").unwrap_err();
        assert_eq!(error.location.line, 4, "{error}");
        assert!(error.message.starts_with("Lua in `stubs.x.lua`"), "{error}");
    }
}
