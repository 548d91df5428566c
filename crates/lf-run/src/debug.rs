//! What a debugger needs from a run (issue 12), off unless [`Runner::set_debug`] turns it on:
//! a log of [`Note`]s per step (every trace event, every script call, every Lua line a script
//! runs, in the order they happen), and on request a [`Capture`] of the run at one note — the
//! run's data at that moment and, at a Lua line, the script's locals and upvalues — with an
//! optional change to a Lua local applied there.
//!
//! A step runs its scripts to completion, so a debugger "stops" at note k of step s by
//! restoring the snapshot before s and running s again with `capture_at(k)`: the run is
//! deterministic, so the re-run passes the same notes and the capture is exact.

mod shown;

pub use shown::{Item, Key, Shown, ShownTable, TableKind, MAX_FIELDS};

use crate::engine::{RunState, Runner, Snapshot};
use crate::lua::{self};
use crate::program::NodeId;
use crate::source::Part;
use crate::trace::TraceEvent;
use crate::value::Value;
use mlua::{Lua, Table};
use std::ffi::{CStr, CString};

/// One thing that happened during a step, in order.
#[derive(Clone, PartialEq, Debug)]
pub enum Note {
    /// The step's trace event with this index (activate, exit, call, …).
    Event(usize),
    /// A state's script starts (`entry`, `exit` or an action).
    Script { node: NodeId, part: Part },
    /// A script is about to run Lua line `line` (1-based, the script's own numbering).
    Line { node: NodeId, part: Part, line: u32 },
}

/// The run at one note.
#[derive(Clone, Debug)]
pub struct Capture {
    pub snapshot: Snapshot,
    /// At a [`Note::Line`]: the innermost script frame.
    pub frame: Option<LuaFrame>,
    /// At a [`Note::Line`]: the requested Lua texts evaluated there, in the frame (its locals,
    /// upvalues and environment, as the next line would see them), with their texts.
    pub evaluated: Vec<(String, Result<Evaluated, String>)>,
}

/// A Lua frame's visible variables (temporaries and `_ENV` left out), in declaration order;
/// their tables in `shown`.
#[derive(Clone, PartialEq, Debug, Default)]
pub struct LuaFrame {
    pub locals: Vec<(String, Item)>,
    pub upvalues: Vec<(String, Item)>,
    pub shown: Shown,
}

/// A value with its tables.
#[derive(Clone, PartialEq, Debug)]
pub struct Evaluated {
    pub item: Item,
    pub shown: Shown,
}

impl Capture {
    /// What the capture's evaluation of `text` gave (`None`: it was not asked for).
    pub fn evaluation(&self, text: &str) -> Option<&Result<Evaluated, String>> {
        self.evaluated
            .iter()
            .find(|(t, _)| t == text)
            .map(|(_, result)| result)
    }
}

impl Evaluated {
    pub fn of_value(value: &Value) -> Evaluated {
        let mut shown = Shown::default();
        let item = shown.add_value(value);
        Evaluated { item, shown }
    }

    /// The run-time value, when it is data (see [`Shown::plain`]).
    pub fn value(&self) -> Option<Value> {
        self.shown.plain(&self.item)
    }

    /// As the debugger prints it (see [`Shown::summary`]).
    pub fn summary(&self) -> String {
        self.shown.summary(&self.item)
    }
}

/// A change of a Lua local (or of a field below it, by `path`), made when the step reaches
/// note `at` (a [`Note::Line`]): the debugger's `setVariable`, made again each time the step
/// is run.
#[derive(Clone, PartialEq, Debug)]
pub struct LocalChange {
    pub at: usize,
    pub name: String,
    pub path: Vec<Key>,
    pub value: Value,
}

/// The debugger's state inside a run (kept out of [`Snapshot`]: it is not part of the run).
#[derive(Default)]
pub(crate) struct DebugLog {
    pub(crate) notes: Vec<Note>,
    /// The chunk name of the script running now (line hooks for other chunks are ignored).
    pub(crate) chunk: Option<String>,
    capture_at: Option<usize>,
    changes: Vec<LocalChange>,
    evaluate: Vec<String>,
    capture: Option<Capture>,
    /// Why a requested change of a local could not be made.
    set_error: Option<String>,
    events_noted: usize,
}

impl DebugLog {
    /// Records `note` after the trace events not noted yet; captures the run if it is the
    /// requested one.
    pub(crate) fn note(&mut self, note: Note, events: &[TraceEvent], snapshot: &Snapshot) {
        self.flush(events, snapshot);
        self.push(note, snapshot);
    }

    /// Notes the trace events not noted yet (natives add events without telling the engine).
    pub(crate) fn flush(&mut self, events: &[TraceEvent], snapshot: &Snapshot) {
        while self.events_noted < events.len() {
            let index = self.events_noted;
            self.events_noted += 1;
            self.push(Note::Event(index), snapshot);
        }
    }

    fn push(&mut self, note: Note, snapshot: &Snapshot) {
        let index = self.notes.len();
        self.notes.push(note);
        if self.capture_at == Some(index) {
            self.capture = Some(Capture {
                snapshot: snapshot.clone(),
                frame: None,
                evaluated: Vec::new(),
            });
        }
    }
}

/// Whether a debug session is recording (the line hook's cheap test before reading a chunk).
pub(crate) fn is_on(lua: &Lua) -> bool {
    matches!(lua.try_app_data_ref::<RunState>(), Ok(Some(state)) if state.debug.is_some())
}

/// Called by the Lua hook on every line event while debugging.
pub(crate) fn on_line(lua: &Lua, chunk: &str, line: u32) -> mlua::Result<()> {
    let (capture, changes, evaluate) = {
        let Ok(Some(mut state)) = lua.try_app_data_mut::<RunState>() else {
            return Ok(());
        };
        let Some((node, part)) = state.current else {
            return Ok(());
        };
        let state = &mut *state;
        let Some(log) = state.debug.as_deref_mut() else {
            return Ok(());
        };
        if log.chunk.as_deref() != Some(chunk) {
            return Ok(());
        }
        log.flush(&state.events, &state.snapshot);
        let index = log.notes.len();
        log.notes.push(Note::Line { node, part, line });
        let capture = log.capture_at == Some(index);
        let changes: Vec<LocalChange> = log
            .changes
            .iter()
            .filter(|c| c.at == index)
            .cloned()
            .collect();
        if !capture && changes.is_empty() {
            return Ok(());
        }
        let evaluate = if capture {
            log.evaluate.clone()
        } else {
            Vec::new()
        };
        (capture, changes, evaluate)
    };
    // Changes first, then the capture (so it shows them): outside the state's borrow
    // (setting and reading locals converts Lua values).
    let mut set_error = None;
    for change in &changes {
        if let Err(e) = set_frame_local(lua, chunk, change) {
            set_error.get_or_insert(e.to_string());
        }
    }
    let mut frame_and_evaluated = None;
    if capture {
        let raw = frame_tables(lua, chunk)?;
        let frame = frame_values(lua, &raw)?;
        // The frame is read before anything is evaluated (an evaluation may change tables).
        let evaluated = evaluate
            .iter()
            .map(|code| (code.clone(), evaluate_in_frame(lua, &raw, code)))
            .collect();
        frame_and_evaluated = Some((frame, evaluated));
    }
    if let Ok(Some(mut state)) = lua.try_app_data_mut::<RunState>() {
        let snapshot = frame_and_evaluated
            .is_some()
            .then(|| state.snapshot.clone());
        if let Some(log) = state.debug.as_deref_mut() {
            if set_error.is_some() {
                log.set_error = set_error;
            }
            if let (Some(snapshot), Some((frame, evaluated))) = (snapshot, frame_and_evaluated) {
                log.capture = Some(Capture {
                    snapshot,
                    frame: Some(frame),
                    evaluated,
                });
            }
        }
    }
    Ok(())
}

/// Evaluates Lua `code` (an expression, else statements) where the frame stands: a name is
/// the frame's local, else its upvalue, else what the script's `_ENV` gives (its globals,
/// `parameter`, `service`, …). A native's error is taken back from the run (it is the
/// evaluation's, not the script's).
fn evaluate_in_frame(lua: &Lua, raw: &FrameTables, code: &str) -> Result<Evaluated, String> {
    let outcome = (|| -> mlua::Result<mlua::Value> {
        let names = lua.create_table()?;
        for pair in raw
            .upvalues
            .sequence_values::<Table>()
            .chain(raw.locals.sequence_values::<Table>())
        {
            let pair = pair?;
            names.raw_set(
                pair.get::<mlua::Value>("name")?,
                pair.get::<mlua::Value>("value")?,
            )?;
        }
        // The script's environment: its `local _ENV` once that ran, before it (line 1) the
        // chunk's argument; in a nested function, its `_ENV` upvalue.
        let local_env = raw
            .locals
            .sequence_values::<Table>()
            .filter_map(Result::ok)
            .filter(|pair| pair.get::<String>("name").ok().as_deref() == Some("_ENV"))
            .filter_map(|pair| pair.get::<mlua::Value>("value").ok())
            .last();
        let script_env = match (local_env, &raw.vararg) {
            (Some(env), _) => env,
            (None, mlua::Value::Table(arg)) => mlua::Value::Table(arg.clone()),
            (None, _) => names.raw_get("_ENV")?,
        };
        let scope: Table = lua
            .load(SCOPE)
            .set_name("=[lf-run debugger]")
            .call((names, script_env))?;
        match lua
            .load(format!("return ({code})"))
            .set_name("=eval")
            .set_environment(scope.clone())
            .into_function()
        {
            Ok(function) => function.call(()),
            Err(_) => lua
                .load(code)
                .set_name("=eval")
                .set_environment(scope)
                .exec()
                .map(|()| mlua::Value::Nil),
        }
    })();
    let native_error = match lua.try_app_data_mut::<RunState>() {
        Ok(Some(mut state)) => state.take_error(),
        _ => None,
    };
    match outcome {
        Ok(value) => {
            let mut shown = Shown::default();
            let mut reader = shown::Reader::new(lua, &mut shown);
            let item = reader.item(&value);
            reader.finish();
            Ok(Evaluated { item, shown })
        }
        Err(e) => Err(native_error
            .map(|e| e.message)
            .unwrap_or_else(|| lua::split_position(&lua::root_message(&e)).1.to_string())),
    }
}

/// The environment of an evaluation: `names` (the frame's locals and upvalues) over `env`.
const SCOPE: &str = r#"
local names, env = ...
return setmetatable({}, {
  __index = function(_, key)
    local value = names[key]
    if value ~= nil then return value end
    if env ~= nil then return env[key] end
  end,
  __newindex = function(_, key, value)
    if names[key] ~= nil or env == nil then names[key] = value else env[key] = value end
  end,
})
"#;

const SOURCE: &CStr = c"S";

/// Moves `ar` to the next stack frame (from `level` outwards) that runs `chunk`; false when
/// there is none left.
///
/// # Safety
/// `state` must be a live Lua state inside a call (as in mlua's `exec_raw`).
unsafe fn next_frame_of(
    state: *mut mlua::ffi::lua_State,
    chunk: &CStr,
    level: &mut i32,
    ar: &mut mlua::ffi::lua_Debug,
) -> bool {
    use mlua::ffi;
    // SAFETY: the caller's; `ar` is filled by lua_getstack before lua_getinfo reads it.
    unsafe {
        while ffi::lua_getstack(state, *level, ar) != 0 {
            *level += 1;
            if ffi::lua_getinfo(state, SOURCE.as_ptr(), ar) != 0
                && !ar.source.is_null()
                && CStr::from_ptr(ar.source) == chunk
            {
                return true;
            }
        }
    }
    false
}
const FUNCTION: &CStr = c"f";

/// A frame's locals and upvalues as Lua sees them: two sequences of `{name = …, value = …}`
/// (temporaries left out, `_ENV` kept).
struct FrameTables {
    locals: Table,
    upvalues: Table,
    /// The frame's first vararg: a main chunk's `...`, the script's environment before its
    /// `local _ENV = ...` has run (on Lua line 1).
    vararg: mlua::Value,
}

/// The locals and upvalues of the innermost running function of chunk `chunk`.
fn frame_tables(lua: &Lua, chunk: &str) -> mlua::Result<FrameTables> {
    let chunk = CString::new(chunk).map_err(mlua::Error::external)?;
    // SAFETY: the closure only uses the Lua C API on the stack it is given: it walks the call
    // stack with lua_getstack/lua_getinfo, pushes copies of locals and upvalues into two new
    // tables, pushes the first vararg (or nil), and leaves exactly those three values as its
    // results (exec_raw counts them).
    let (locals, upvalues, vararg): (Table, Table, mlua::Value) = unsafe {
        lua.exec_raw((), |state| {
            use mlua::ffi;
            ffi::lua_createtable(state, 0, 0);
            let locals = ffi::lua_gettop(state);
            ffi::lua_createtable(state, 0, 0);
            let upvalues = ffi::lua_gettop(state);
            let mut ar: ffi::lua_Debug = std::mem::zeroed();
            let mut level = 0;
            if next_frame_of(state, &chunk, &mut level, &mut ar) {
                let mut n = 1;
                let mut out = 1;
                loop {
                    let name = ffi::lua_getlocal(state, &ar, n);
                    if name.is_null() {
                        break;
                    }
                    n += 1;
                    push_pair(state, name, locals, &mut out);
                }
                if ffi::lua_getlocal(state, &ar, -1).is_null() {
                    ffi::lua_pushnil(state);
                }
                ffi::lua_getinfo(state, FUNCTION.as_ptr(), &mut ar);
                let function = ffi::lua_gettop(state);
                let mut n = 1;
                let mut out = 1;
                loop {
                    let name = ffi::lua_getupvalue(state, function, n);
                    if name.is_null() {
                        break;
                    }
                    n += 1;
                    push_pair(state, name, upvalues, &mut out);
                }
                ffi::lua_pop(state, 1);
            } else {
                ffi::lua_pushnil(state);
            }
        })
    }?;
    Ok(FrameTables {
        locals,
        upvalues,
        vararg,
    })
}

/// The frame as the debugger shows it (`_ENV` left out), its tables read into one graph.
fn frame_values(lua: &Lua, raw: &FrameTables) -> mlua::Result<LuaFrame> {
    let mut shown = Shown::default();
    let mut reader = shown::Reader::new(lua, &mut shown);
    let mut read = |table: &Table| -> mlua::Result<Vec<(String, Item)>> {
        let mut out = Vec::new();
        for pair in table.sequence_values::<Table>() {
            let pair = pair?;
            let name: String = pair.get("name")?;
            if name != "_ENV" {
                out.push((name, reader.item(&pair.get::<mlua::Value>("value")?)));
            }
        }
        Ok(out)
    };
    let locals = read(&raw.locals)?;
    let upvalues = read(&raw.upvalues)?;
    reader.finish();
    Ok(LuaFrame {
        locals,
        upvalues,
        shown,
    })
}

/// Pops the value on top of the stack into `{name = …, value = …}` appended to the table at
/// `into`, unless `name` is a temporary (`(…)`).
///
/// # Safety
/// `state` must be a valid Lua state with the value on top and a table at `into`.
unsafe fn push_pair(
    state: *mut mlua::ffi::lua_State,
    name: *const std::ffi::c_char,
    into: std::ffi::c_int,
    out: &mut i64,
) {
    use mlua::ffi;
    let text = CStr::from_ptr(name).to_bytes();
    if text.starts_with(b"(") {
        ffi::lua_pop(state, 1);
        return;
    }
    ffi::lua_createtable(state, 0, 2);
    ffi::lua_rotate(state, -2, 1); // pair, value
    ffi::lua_setfield(state, -2, c"value".as_ptr());
    ffi::lua_pushstring(state, name);
    ffi::lua_setfield(state, -2, c"name".as_ptr());
    ffi::lua_rawseti(state, into, *out);
    *out += 1;
}

/// Sets local `change.name` of the innermost running function of `chunk` (the last local of
/// that name, as Lua resolves it at the current line), or the field at `change.path` below it.
fn set_frame_local(lua: &Lua, chunk: &str, change: &LocalChange) -> mlua::Result<()> {
    let name = &change.name;
    let value = lua::to_lua(lua, &change.value)?;
    if let Some((last, within)) = change.path.split_last() {
        let raw = frame_tables(lua, chunk)?;
        let mut at: Option<mlua::Value> = None;
        for pair in raw.locals.sequence_values::<Table>() {
            let pair = pair?;
            if pair.get::<String>("name")? == *name {
                at = Some(pair.get("value")?);
            }
        }
        let mut at =
            at.ok_or_else(|| mlua::Error::RuntimeError(format!("no local `{name}` at this line")))?;
        for key in within {
            at = match at {
                mlua::Value::Table(table) => table.raw_get(lua_key(lua, key)?)?,
                _ => {
                    return Err(mlua::Error::RuntimeError(format!(
                        "that part of `{name}` is not a table"
                    )))
                }
            };
        }
        let mlua::Value::Table(table) = at else {
            return Err(mlua::Error::RuntimeError(format!(
                "that part of `{name}` is not a table"
            )));
        };
        return table.raw_set(lua_key(lua, last)?, value);
    }
    let chunk = CString::new(chunk).map_err(mlua::Error::external)?;
    let wanted = CString::new(name.as_str()).map_err(mlua::Error::external)?;
    // SAFETY: as in `frame_values`; the value to set is the closure's one argument (index 1),
    // copied on top before lua_setlocal pops it; nothing is left on the stack but the result.
    let found: bool = unsafe {
        lua.exec_raw(value, |state| {
            use mlua::ffi;
            let mut ar: ffi::lua_Debug = std::mem::zeroed();
            let mut level = 0;
            let mut found = false;
            if next_frame_of(state, &chunk, &mut level, &mut ar) {
                let mut n = 1;
                let mut last = None;
                loop {
                    let local = ffi::lua_getlocal(state, &ar, n);
                    if local.is_null() {
                        break;
                    }
                    ffi::lua_pop(state, 1);
                    if CStr::from_ptr(local) == wanted.as_c_str() {
                        last = Some(n);
                    }
                    n += 1;
                }
                if let Some(n) = last {
                    ffi::lua_pushvalue(state, 1);
                    ffi::lua_setlocal(state, &ar, n);
                    found = true;
                }
            }
            ffi::lua_settop(state, 0);
            ffi::lua_pushboolean(state, i32::from(found));
        })
    }?;
    if found {
        Ok(())
    } else {
        Err(mlua::Error::RuntimeError(format!(
            "no local `{name}` at this line"
        )))
    }
}

fn lua_key(lua: &Lua, key: &Key) -> mlua::Result<mlua::Value> {
    match key {
        Key::Index(i) => Ok(mlua::Value::Integer(*i)),
        Key::Name(n) => Ok(mlua::Value::String(lua.create_string(n)?)),
        Key::Other(text) => Err(mlua::Error::RuntimeError(format!(
            "the key {text} cannot be set from the debugger"
        ))),
    }
}

/// What one debugged step gave.
pub struct DebugStep {
    pub events: Vec<crate::trace::TraceEvent>,
    pub notes: Vec<Note>,
    pub capture: Option<Capture>,
}

/// The global an evaluated Lua expression is assigned to.
const EVAL_GLOBAL: &str = "__lfc_dap_value";

impl Runner {
    /// Turns the debug log on (notes for every step, Lua line hooks) or off.
    pub fn set_debug(&mut self, on: bool) -> Result<(), String> {
        let lines = on || self.state.coverage.is_some();
        self.host.set_line_hook(lines).map_err(|e| e.to_string())?;
        self.state.debug = on.then(Box::default);
        Ok(())
    }

    /// Runs the root's activation (`start`) or one step, logging notes; makes `changes` to Lua
    /// locals at their notes and captures the run at note `capture_at` (after the changes made
    /// there), evaluating the Lua texts `evaluate` there if it is a Lua line. Debugging must be
    /// on ([`Runner::set_debug`]).
    pub fn debug_step(
        &mut self,
        start: bool,
        capture_at: Option<usize>,
        changes: &[LocalChange],
        evaluate: &[String],
    ) -> Result<DebugStep, String> {
        if let Some(log) = self.state.debug.as_deref_mut() {
            *log = DebugLog {
                capture_at,
                changes: changes.to_vec(),
                evaluate: evaluate.to_vec(),
                ..DebugLog::default()
            };
        }
        let events = if start { self.start() } else { self.step() };
        let mut log = self
            .state
            .debug
            .as_deref_mut()
            .map(std::mem::take)
            .unwrap_or_default();
        log.flush(&events, &self.state.snapshot);
        if let Some(error) = log.set_error {
            return Err(error);
        }
        Ok(DebugStep {
            events,
            notes: log.notes,
            capture: log.capture,
        })
    }

    /// Evaluates a compiled LF expression in `node`'s scope, as its conditions are, without
    /// changing the run (an event read for the first time is not recorded).
    pub fn debug_eval(
        &mut self,
        node: NodeId,
        expr: &lf_model::model::Expr,
    ) -> Result<Value, String> {
        let saved = self.state.snapshot.clone();
        let events = self.state.events.len();
        let value = self.eval_in(node, expr);
        self.state.snapshot = saved;
        self.state.events.truncate(events);
        value
    }

    /// Evaluates Lua `code` (an expression, else statements) in `node`'s script environment
    /// (outside any script: a state frame), without changing the run.
    pub fn debug_eval_lua(&mut self, node: NodeId, code: &str) -> Result<Value, String> {
        let script = self
            .host
            .compile_uncached("=eval", &format!("{EVAL_GLOBAL} = ({code})"))
            .or_else(|_| self.host.compile_uncached("=eval", code))
            .map_err(|e| lua::root_message(&e))?;
        self.eval_script(node, &script)
    }

    /// Like [`Runner::debug_eval_lua`], compiled once per `chunk` (a property's condition,
    /// evaluated after every step).
    /// `expression`: `code` is an expression, else a chunk that returns the value.
    pub(crate) fn eval_lua_cached(
        &mut self,
        node: NodeId,
        chunk: &str,
        code: &str,
        expression: bool,
    ) -> Result<Value, String> {
        let text = if expression {
            format!("{EVAL_GLOBAL} = ({code})")
        } else {
            format!("{EVAL_GLOBAL} = (function() {code}\nend)()")
        };
        let script = self
            .host
            .compile(chunk, &text)
            .map_err(|e| lua::root_message(&e))?;
        self.eval_script(node, &script)
    }

    /// Runs a compiled evaluation in `node`'s script environment without changing the run.
    fn eval_script(&mut self, node: NodeId, script: &lua::Script) -> Result<Value, String> {
        let saved = self.state.snapshot.clone();
        let events = self.state.events.len();
        let debug = self.state.debug.take();
        let instance = &self.state.snapshot.instances[node.index()];
        let globals = instance.globals.clone();
        let args = self.host.script_args(
            &instance.parameter,
            &instance.result,
            &instance.variable,
            &globals,
        );
        self.state.current = Some((node, Part::Entry));
        self.host.lua.set_app_data(std::mem::take(&mut self.state));
        let outcome = args.and_then(|args| self.host.run_script(script, args));
        if let Some(state) = self.host.lua.remove_app_data::<RunState>() {
            self.state = state;
        }
        let native_error = self.state.take_error();
        self.state.current = None;
        self.state.snapshot = saved;
        self.state.events.truncate(events);
        self.state.debug = debug;
        match outcome {
            Ok(globals) => Ok(globals
                .into_iter()
                .find(|(n, _)| n == EVAL_GLOBAL)
                .map_or(Value::Nil, |(_, v)| v)),
            Err(e) => Err(native_error
                .map(|e| e.message)
                .unwrap_or_else(|| lua::split_position(&lua::root_message(&e)).1.to_string())),
        }
    }
}
