//! The Lua 5.3 sandbox of spec §7.8: one Lua state per runner, scripts compiled once, each call
//! in a fresh environment (the state's globals, `parameter` read-only, `result`, `variable`,
//! `setResult`, `setVariable`, `child`, `service`, `print`, `printf`, `abs`, virtual-clock
//! `os.time`/`os.clock`). No `io`, `os`, `debug`, `package`, `require`, `load*`, `dofile`.
//! An instruction budget per call ([`budget`], also charged by the pattern functions of
//! [`patterns`], which replace the C ones) and the run's wall-clock deadline turn an endless loop
//! into an error; a memory limit caps allocations. `string.dump` is removed; `pcall`, `xpcall`
//! and `coroutine.resume` raise a limit's error again, so that no script can catch it and go on.
//!
//! The natives (`setResult`, `service(…)`, …) reach the run through the Lua state's app data
//! ([`crate::engine`] moves its mutable state in for the call and takes it back after).

mod budget;
mod patterns;

use crate::value::Value;
pub(crate) use budget::{Budget, INSTRUCTION_LIMIT, WALL_CLOCK_LIMIT};
use mlua::{Function, HookTriggers, Lua, LuaOptions, MultiValue, StdLib, Table, VmState};
use std::collections::HashMap;
use std::rc::Rc;
use std::time::{Duration, Instant};

/// Name of the prelude chunk, never shown as a script position.
pub(crate) const PRELUDE_CHUNK: &str = "=[lf-run]";

const PRELUDE: &str = r#"
local natives = ...

-- Read-only views of parameter tables, and the tables they show.
local originals = setmetatable({}, { __mode = "k" })

-- A value with every read-only view replaced by the data it shows (for natives).
local function plain(value, depth)
  if type(value) ~= "table" then return value end
  local original = originals[value]
  if original ~= nil then return original end
  depth = (depth or 0) + 1
  if depth > 64 then return value end
  local copy = {}
  for k, v in next, value do copy[k] = plain(v, depth) end
  return copy
end

local function plain_all(...)
  local values = table.pack(...)
  for i = 1, values.n do values[i] = plain(values[i]) end
  return table.unpack(values, 1, values.n)
end

-- Pattern functions that count their steps (`patterns.rs`): they return `true, …` or
-- `false, message`, raised at the caller's position as the C library raises its errors.
local function unwrap(ok, ...)
  if ok then return ... end
  error((...), 2)
end
local find, match, gmatch, gsub = natives.find, natives.match, natives.gmatch, natives.gsub
string.find = function(...) return unwrap(find(...)) end
string.match = function(...) return unwrap(match(...)) end
string.gsub = function(...) return unwrap(gsub(...)) end
string.gmatch = function(...)
  local next_match = unwrap(gmatch(...))
  return function() return unwrap(next_match()) end
end
-- Bytecode of closures (and a way to load it) stays out of the sandbox.
string.dump = nil
-- `string.rep("", 1 << 62)` loops in C without producing anything.
local rep = string.rep
string.rep = function(s, n, sep)
  if s == "" and (sep == nil or sep == "") and math.tointeger(tonumber(n)) then return "" end
  return rep(s, n, sep)
end

-- A limit's error caught by the script is raised again: the call is over.
local stopped = natives.stopped
local function rethrow(ok, ...)
  if not ok then
    local message = stopped()
    if message then error(message, 0) end
  end
  return ok, ...
end

local base = {}
for _, name in ipairs({ "assert", "error", "ipairs", "next", "pairs", "pcall", "rawequal",
    "rawget", "rawlen", "rawset", "select", "setmetatable", "getmetatable", "tonumber",
    "tostring", "type", "xpcall", "_VERSION" }) do
  base[name] = _G[name]
end
base.string, base.table, base.math, base.utf8 = string, table, math, utf8
base.pcall = function(...) return rethrow(pcall(...)) end
base.xpcall = function(...) return rethrow(xpcall(...)) end
base.coroutine = {}
for name, f in pairs(coroutine) do base.coroutine[name] = f end
base.coroutine.resume = function(...) return rethrow(coroutine.resume(...)) end
base.os = { time = natives.time, clock = natives.clock }
base.print = function(...) return natives.print(plain_all(...)) end
base.printf = function(...) return natives.printf(plain_all(...)) end
base.abs = math.abs
base.child = function(name)
  local result = natives.child_result(name)
  return { result = result, port = function(port) return natives.child_port(name, port) end }
end
base.service = function(service)
  return {
    event = function(event) return natives.event(service, event) end,
    operation = function(operation)
      return setmetatable({ call = function(request) natives.call(service, operation, plain(request)) end }, {
        __index = function(_, key) return natives.operation_field(service, operation, key) end,
      })
    end,
  }
end

-- One metatable for every view (a view's data is `originals[view]`): a call makes one table per
-- view it reads, not a table and four closures.
local readonly
local view_meta = {
  __index = function(view, key) return readonly(originals[view][key]) end,
  __newindex = function() error("`parameter` is read-only", 2) end,
  __len = function(view) return #originals[view] end,
  __pairs = function(view)
    local value = originals[view]
    return function(_, key)
      local k, v = next(value, key)
      return k, readonly(v)
    end, nil, nil
  end,
  __metatable = false,
}

readonly = function(value)
  if type(value) ~= "table" then return value end
  local view = {}
  originals[view] = value
  return setmetatable(view, view_meta)
end

local reserved = "`parent` is reserved: its meaning on the robot is unknown (spec §7.8)"

-- The running script's `parameter`, `result`, `variable`, `setResult`, `setVariable`. Scripts
-- never nest (natives run only world handlers), so one slot serves every call and the
-- environment's functions are made once, not per call.
local specials

local function env_index(_, key)
  local v = specials[key]
  if v ~= nil then return v end
  if key == "parent" then error(reserved, 2) end
  return base[key]
end

local function env_newindex(t, key, v)
  if key == "parameter" then error("`parameter` is read-only", 2) end
  if key == "parent" then error(reserved, 2) end
  if key == "result" then error("`result` cannot be assigned: use setResult(value)", 2) end
  if key == "variable" then error("`variable` cannot be assigned: use setVariable(value)", 2) end
  rawset(t, key, v)
end

local function set_result(v) v = plain(v); natives.set_result(v); specials.result = v end
local function set_variable(v) v = plain(v); natives.set_variable(v); specials.variable = v end

-- Runs a state's script; returns its globals table (without the metatable).
local function run_script(fn, parameter, result, variable, globals)
  specials = { parameter = readonly(parameter), result = result, variable = variable,
    setResult = set_result, setVariable = set_variable }
  local env = setmetatable(globals, { __index = env_index, __newindex = env_newindex })
  fn(env)
  return setmetatable(env, nil)
end

-- Runs a world handler with `inputs` as globals; returns what it returns.
local function run_handler(fn, inputs)
  local env = setmetatable({}, { __index = function(_, key)
    local v = inputs[key]
    if v ~= nil then return v end
    return base[key]
  end })
  return fn(env)
end

return run_script, run_handler
"#;

/// A compiled script or handler.
#[derive(Clone)]
pub struct Script(Function);

impl Script {
    pub fn function(&self) -> Function {
        self.0.clone()
    }
}

/// Limits of the sandbox.
#[derive(Clone, Copy, Debug)]
pub struct Limits {
    /// VM instructions per script call.
    pub instructions: u64,
    /// Bytes the Lua state may allocate.
    pub memory: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            instructions: 10_000_000,
            memory: 64 << 20,
        }
    }
}

/// The Lua values of one script call (see [`LuaHost::script_args`]).
pub struct ScriptArgs {
    parameter: mlua::Value,
    result: mlua::Value,
    variable: mlua::Value,
    globals: Table,
}

pub struct LuaHost {
    pub(crate) lua: Lua,
    run_script: Function,
    run_handler: Function,
    scripts: HashMap<String, Script>,
    budget: Rc<Budget>,
    limits: Limits,
}

impl LuaHost {
    /// A sandbox whose natives are made by `natives` (given the Lua state).
    pub fn new(
        limits: Limits,
        natives: impl FnOnce(&Lua) -> mlua::Result<Vec<(&'static str, Function)>>,
    ) -> mlua::Result<LuaHost> {
        let libs = StdLib::TABLE | StdLib::STRING | StdLib::MATH | StdLib::UTF8 | StdLib::COROUTINE;
        let lua = Lua::new_with(libs, LuaOptions::default())?;
        let budget = Rc::new(Budget::default());
        budget.reset(limits.instructions);
        let table = lua.create_table()?;
        for (name, function) in natives(&lua)? {
            table.set(name, function)?;
        }
        for (name, function) in patterns::functions(&lua, budget.clone())? {
            table.set(name, function)?;
        }
        let stopped = budget.clone();
        table.set(
            "stopped",
            lua.create_function(move |_, ()| Ok(stopped.stopped()))?,
        )?;
        // Loaded without its line info: Lua reports a line event only when the line changes,
        // and a stripped function has none, so the line hook (coverage, the debugger) sees the
        // user's scripts and not the wrappers and views they go through (measured in
        // BENCHMARKS.md: most line events of a run were the prelude's).
        let prelude = lua.load(PRELUDE).set_name(PRELUDE_CHUNK).into_function()?;
        let stripped = prelude.dump(true);
        let (run_script, run_handler): (Function, Function) = lua
            .load(stripped)
            .set_name(PRELUDE_CHUNK)
            .set_mode(mlua::chunk::ChunkMode::Binary)
            .call(table)?;
        // For handlers called from inside natives (they only have the Lua state).
        lua.set_named_registry_value("lf_run_handler", run_handler.clone())?;
        lua.set_memory_limit(limits.memory)?;
        install_hook(&lua, budget.clone(), false)?;
        Ok(LuaHost {
            lua,
            run_script,
            run_handler,
            scripts: HashMap::new(),
            budget,
            limits,
        })
    }

    /// Compiles `code` once per chunk name (scripts take their environment as `...`).
    pub fn compile(&mut self, chunk: &str, code: &str) -> mlua::Result<Script> {
        if let Some(script) = self.scripts.get(chunk) {
            return Ok(script.clone());
        }
        // On the first line, so that Lua's line numbers stay the script's.
        let text = format!("local _ENV = ...; {code}");
        let function = self.lua.load(text).set_name(chunk).into_function()?;
        let script = Script(function);
        self.scripts.insert(chunk.to_string(), script.clone());
        Ok(script)
    }

    /// Compiles `code` without keeping it (the debugger's evaluations).
    pub(crate) fn compile_uncached(&self, chunk: &str, code: &str) -> mlua::Result<Script> {
        let text = format!("local _ENV = ...; {code}");
        Ok(Script(self.lua.load(text).set_name(chunk).into_function()?))
    }

    /// Adds (or removes) the debugger's line hook (issue 12) to the instruction budget's.
    pub(crate) fn set_line_hook(&self, on: bool) -> mlua::Result<()> {
        install_hook(&self.lua, self.budget.clone(), on)
    }

    fn reset_budget(&self) {
        self.budget.reset(self.limits.instructions);
    }

    /// Every script and handler call from now on ends with an error once `limit` has passed
    /// after `from` (`None`: no wall-clock bound).
    pub(crate) fn set_deadline(&self, from: Instant, limit: Option<Duration>) {
        self.budget
            .set_deadline(limit.map(|limit| (from + limit, limit)));
    }

    /// Whether the run's deadline has passed (checked between steps, too).
    pub(crate) fn past_deadline(&self) -> Option<String> {
        self.budget.check_clock().err().map(|stop| stop.text())
    }

    /// A state's data and globals as the Lua values a script call takes (made before the call,
    /// while the run's state can still be borrowed, so that nothing is cloned for it).
    pub fn script_args(
        &self,
        parameter: &Value,
        result: &Value,
        variable: &Value,
        globals: &[(String, Value)],
    ) -> mlua::Result<ScriptArgs> {
        let lua = &self.lua;
        let globals_table = lua.create_table_with_capacity(0, globals.len())?;
        for (name, value) in globals {
            globals_table.raw_set(name.as_str(), to_lua(lua, value)?)?;
        }
        Ok(ScriptArgs {
            parameter: to_lua(lua, parameter)?,
            result: to_lua(lua, result)?,
            variable: to_lua(lua, variable)?,
            globals: globals_table,
        })
    }

    /// Runs a state's script with its data and globals; returns the globals after the call.
    pub fn run_script(
        &self,
        script: &Script,
        args: ScriptArgs,
    ) -> mlua::Result<Vec<(String, Value)>> {
        self.reset_budget();
        let env: Table = self.run_script.call((
            script.0.clone(),
            args.parameter,
            args.result,
            args.variable,
            args.globals,
        ))?;
        let mut out = Vec::new();
        for pair in env.pairs::<mlua::Value, mlua::Value>() {
            let (key, value) = pair?;
            let Some(name) = key
                .as_string()
                .and_then(|s| s.to_str().ok().map(|s| s.to_string()))
            else {
                continue;
            };
            match from_lua(&value) {
                Ok(value) => out.push((name, value)),
                Err(_) => {
                    return Err(mlua::Error::RuntimeError(format!(
                        "global `{name}` holds {}: only data (nil, booleans, numbers, strings, \
                         tables of them) lives on between scripts; declare it `local`",
                        value.type_name()
                    )))
                }
            }
        }
        out.sort_by(|a, b| a.0.cmp(&b.0));
        Ok(out)
    }

    /// Runs a world handler with `inputs` as globals; returns its value.
    pub fn run_handler(&self, script: &Script, inputs: &[(&str, Value)]) -> mlua::Result<Value> {
        self.reset_budget();
        let lua = &self.lua;
        let table = lua.create_table()?;
        for (name, value) in inputs {
            table.raw_set(*name, to_lua(lua, value)?)?;
        }
        let returned: MultiValue = self.run_handler.call((script.0.clone(), table))?;
        match returned.into_iter().next() {
            Some(value) => from_lua(&value).map_err(mlua::Error::RuntimeError),
            None => Ok(Value::Nil),
        }
    }
}

/// The library tables scripts share (one Lua state per run).
const LIBRARIES: &[&str] = &["string", "table", "math", "utf8", "coroutine", "os"];

/// Whether `code` may change state that every script of the run sees outside the data the
/// runner passes in: a library table (`string.x = …`, `function math.f() end`, an alias
/// `local s = string`, `rawset(table, …)`), the string metatable (`getmetatable`) or the
/// environment (`_ENV`, `_G`). Deliberately coarse: it reads the text word by word (comments
/// and strings too), so it may say yes for harmless code, never no for a write; only
/// `LIBRARY.name` used as a value (`math.abs(x)`, `math.pi * 2`) passes.
pub fn may_share_state(code: &str) -> bool {
    words(code).any(|(at, word)| {
        if matches!(word, "getmetatable" | "_ENV" | "_G") {
            return true;
        }
        if !LIBRARIES.contains(&word) {
            return false;
        }
        let before = code[..at].trim_end();
        if before.ends_with("function") {
            return true;
        }
        let rest = code[at + word.len()..].trim_start();
        let Some(rest) = rest.strip_prefix('.') else {
            return true;
        };
        let rest = rest.trim_start();
        let name_len = rest
            .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
            .unwrap_or(rest.len());
        if name_len == 0 {
            return true;
        }
        let after = rest[name_len..].trim_start();
        // `LIB.name = …` and `LIB.name, x = …` assign; `==` compares.
        (after.starts_with('=') && !after.starts_with("==")) || after.starts_with(',')
    })
}

/// Whether `code` may give a different outcome for the same inputs: `math.random` keeps its
/// state in the C library.
pub fn may_be_random(code: &str) -> bool {
    words(code).any(|(_, word)| word == "random" || word == "randomseed")
}

/// The identifier-like words of `code` with their byte offsets.
fn words(code: &str) -> impl Iterator<Item = (usize, &str)> {
    let bytes = code.as_bytes();
    let mut at = 0;
    std::iter::from_fn(move || {
        while at < bytes.len() {
            let c = bytes[at];
            if c.is_ascii_alphabetic() || c == b'_' {
                let start = at;
                while at < bytes.len() && (bytes[at].is_ascii_alphanumeric() || bytes[at] == b'_') {
                    at += 1;
                }
                return Some((start, &code[start..at]));
            }
            if c.is_ascii_digit() {
                // A number (`0x1f`, `1e5`) is no word.
                while at < bytes.len() && (bytes[at].is_ascii_alphanumeric() || bytes[at] == b'_') {
                    at += 1;
                }
                continue;
            }
            at += 1;
        }
        None
    })
}

/// The instruction budget's hook; with `lines`, also the debugger's line events for scripts
/// (world handlers and the prelude are not the user's scripts).
fn install_hook(lua: &Lua, budget: Rc<Budget>, lines: bool) -> mlua::Result<()> {
    const EVERY: u32 = 1000;
    let triggers = HookTriggers {
        every_line: lines,
        ..HookTriggers::new().every_nth_instruction(EVERY)
    };
    // A global hook: coroutines the script creates inherit it (a thread hook would be dropped
    // in them, and an endless loop in a coroutine would escape the budget).
    lua.set_global_hook(triggers, move |lua, debug| {
        if debug.event() == mlua::debug::DebugEvent::Line {
            // The line first: the stripped prelude reports none, and coverage may already
            // have this line (the chunk's name costs more to read than the rest).
            let Some(line) = debug.current_line().map(|line| line as u32) else {
                return Ok(VmState::Continue);
            };
            let debugging = crate::debug::is_on(lua);
            if !debugging && !crate::coverage::wants_line(lua, line) {
                return Ok(VmState::Continue);
            }
            let source = debug.source();
            if let Some(chunk) = source.source.as_deref().filter(|c| *c != PRELUDE_CHUNK) {
                crate::coverage::on_line(lua, chunk, line);
                if debugging {
                    let chunk = chunk.to_string();
                    drop(source);
                    crate::debug::on_line(lua, &chunk, line)?;
                }
            }
            return Ok(VmState::Continue);
        }
        if let Err(stop) = budget.charge(i64::from(EVERY)) {
            let source = debug.source();
            let chunk = source
                .source
                .as_deref()
                .unwrap_or("?")
                .trim_start_matches('=');
            let line = debug.current_line().unwrap_or(0);
            let message = format!("{chunk}:{line}: {}", stop.text());
            budget.record(&message);
            return Err(mlua::Error::RuntimeError(message));
        }
        Ok(VmState::Continue)
    })
}

/// A value as Lua sees it (§7.6): whole numbers become Lua integers.
pub fn to_lua(lua: &Lua, value: &Value) -> mlua::Result<mlua::Value> {
    Ok(match value {
        Value::Nil => mlua::Value::Nil,
        Value::Bool(b) => mlua::Value::Boolean(*b),
        Value::Number(n) => {
            if n.fract() == 0.0 && n.abs() < 9.0e15 {
                mlua::Value::Integer(*n as i64)
            } else {
                mlua::Value::Number(*n)
            }
        }
        Value::String(s) => mlua::Value::String(lua.create_string(s)?),
        Value::Array(items) => {
            let table = lua.create_table_with_capacity(items.len(), 0)?;
            for (i, item) in items.iter().enumerate() {
                table.raw_set(i + 1, to_lua(lua, item)?)?;
            }
            mlua::Value::Table(table)
        }
        Value::Struct(fields) => {
            let table = lua.create_table_with_capacity(0, fields.len())?;
            for (name, field) in fields {
                table.raw_set(name.as_str(), to_lua(lua, field)?)?;
            }
            mlua::Value::Table(table)
        }
    })
}

/// A Lua value as a run-time value: a table with keys 1…n is an array, one with string keys a
/// struct (fields sorted, so that runs are deterministic); anything else is an error message.
pub fn from_lua(value: &mlua::Value) -> Result<Value, String> {
    from_lua_depth(value, 0)
}

fn from_lua_depth(value: &mlua::Value, depth: usize) -> Result<Value, String> {
    if depth > 64 {
        return Err("a table nested deeper than 64 levels (a cycle?)".into());
    }
    Ok(match value {
        mlua::Value::Nil => Value::Nil,
        mlua::Value::Boolean(b) => Value::Bool(*b),
        mlua::Value::Integer(i) => Value::Number(*i as f64),
        mlua::Value::Number(n) => Value::Number(*n),
        mlua::Value::String(s) => Value::String(s.to_string_lossy().to_string()),
        mlua::Value::Table(table) => {
            let mut items: Vec<(mlua::Value, mlua::Value)> = Vec::new();
            for pair in table.clone().pairs::<mlua::Value, mlua::Value>() {
                items.push(pair.map_err(|e| e.to_string())?);
            }
            let n = items.len();
            let is_array = n > 0
                && items.iter().all(|(k, _)| match k {
                    mlua::Value::Integer(i) => *i >= 1 && (*i as usize) <= n,
                    _ => false,
                });
            if is_array {
                let mut array = vec![Value::Nil; n];
                for (k, v) in &items {
                    if let mlua::Value::Integer(i) = k {
                        array[*i as usize - 1] = from_lua_depth(v, depth + 1)?;
                    }
                }
                Value::Array(array)
            } else {
                let mut fields = Vec::new();
                for (k, v) in &items {
                    let name = match k {
                        mlua::Value::String(s) => s.to_string_lossy().to_string(),
                        other => {
                            return Err(format!(
                                "a table mixing array items and fields (key {})",
                                describe(other)
                            ))
                        }
                    };
                    let v = from_lua_depth(v, depth + 1)?;
                    if !v.is_nil() {
                        fields.push((name, v));
                    }
                }
                fields.sort_by(|a, b| a.0.cmp(&b.0));
                Value::Struct(fields)
            }
        }
        other => return Err(format!("a Lua {}", other.type_name())),
    })
}

fn describe(value: &mlua::Value) -> String {
    match value {
        mlua::Value::Integer(i) => i.to_string(),
        mlua::Value::Number(n) => n.to_string(),
        other => other.type_name().to_string(),
    }
}

/// Lua's syntax error for `code` (line, message), `None` when it compiles.
pub fn syntax_error(code: &str, chunk: &str) -> Option<(u32, String)> {
    let lua = Lua::new_with(StdLib::NONE, LuaOptions::default()).ok()?;
    match lua.load(code).set_name(chunk).into_function() {
        Ok(_) => None,
        Err(error) => {
            let text = match &error {
                mlua::Error::SyntaxError { message, .. } => message.clone(),
                other => other.to_string(),
            };
            let (line, message) = split_position(&text);
            Some((line.unwrap_or(1), message.to_string()))
        }
    }
}

/// `chunk:L: message` → (L, message).
pub fn split_position(text: &str) -> (Option<u32>, &str) {
    // Chunk names hold no `:` followed by digits and `:` (they are dotted words, `world:key`).
    let mut search = 0;
    while let Some(colon) = text[search..].find(':') {
        let at = search + colon;
        let rest = &text[at + 1..];
        let digits: String = rest.chars().take_while(char::is_ascii_digit).collect();
        if !digits.is_empty() && rest[digits.len()..].starts_with(':') {
            let line = digits.parse().ok();
            return (line, rest[digits.len() + 1..].trim_start());
        }
        search = at + 1;
    }
    (None, text)
}

/// The innermost message of an mlua error (callback errors wrap their cause).
pub fn root_message(error: &mlua::Error) -> String {
    let message = full_message(error);
    // mlua appends Lua's traceback; positions are reported separately.
    match message.find("\nstack traceback:") {
        Some(at) => message[..at].to_string(),
        None => message,
    }
}

fn full_message(error: &mlua::Error) -> String {
    match error {
        mlua::Error::CallbackError { cause, .. } => full_message(cause),
        mlua::Error::RuntimeError(message) => message.clone(),
        mlua::Error::SyntaxError { message, .. } => message.clone(),
        mlua::Error::MemoryError(message) => format!("out of memory ({message})"),
        mlua::Error::ExternalError(error) => error.to_string(),
        other => other.to_string(),
    }
}

/// The chunk name and line of the innermost script (or world handler) running now.
pub fn script_position(lua: &Lua) -> Option<(String, u32)> {
    for level in 0..32 {
        let found = lua.inspect_stack(level, |debug| {
            let source = debug.source();
            let chunk = source.source.as_deref()?.to_string();
            if chunk == PRELUDE_CHUNK || !chunk.starts_with('=') {
                return None;
            }
            Some((chunk[1..].to_string(), debug.current_line()? as u32))
        });
        match found {
            None => return None,
            Some(Some(found)) => return Some(found),
            Some(None) => continue,
        }
    }
    None
}

/// Text of `print`'s arguments: values as the run shows them, tables as structures.
pub fn print_text(args: &MultiValue) -> String {
    args.iter()
        .map(|v| match v {
            mlua::Value::String(s) => s.to_string_lossy().to_string(),
            mlua::Value::Table(_) => from_lua(v).map_or_else(|e| e, |v| v.to_string()),
            other => lua_tostring(other),
        })
        .collect::<Vec<_>>()
        .join("\t")
}

fn lua_tostring(value: &mlua::Value) -> String {
    match value {
        mlua::Value::Nil => "nil".into(),
        mlua::Value::Boolean(b) => b.to_string(),
        mlua::Value::Integer(i) => i.to_string(),
        mlua::Value::Number(n) => {
            if n.fract() == 0.0 && n.abs() < 1e15 {
                format!("{n:.1}")
            } else {
                n.to_string()
            }
        }
        mlua::Value::String(s) => s.to_string_lossy().to_string(),
        other => other.type_name().to_string(),
    }
}

/// `printf(fmt, …)`: `%1`, `%2`, … are the arguments after the format; `%%` is `%`.
pub fn printf_text(args: &MultiValue) -> String {
    let mut iter = args.iter();
    let format = iter.next().map(lua_tostring).unwrap_or_default();
    let rest: Vec<String> = iter
        .map(|v| match v {
            mlua::Value::Table(_) => from_lua(v).map_or_else(|e| e, |v| v.to_string()),
            other => lua_tostring(other),
        })
        .collect();
    let mut out = String::new();
    let mut chars = format.chars().peekable();
    while let Some(c) = chars.next() {
        if c != '%' {
            out.push(c);
            continue;
        }
        let mut digits = String::new();
        while let Some(d) = chars.peek().filter(|d| d.is_ascii_digit()) {
            digits.push(*d);
            chars.next();
        }
        if digits.is_empty() {
            if chars.peek() == Some(&'%') {
                chars.next();
            }
            out.push('%');
        } else {
            let n: usize = digits.parse().unwrap_or(0);
            match n.checked_sub(1).and_then(|i| rest.get(i)) {
                Some(arg) => out.push_str(arg),
                None => out.push_str("nil"),
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_are_split_off_messages() {
        assert_eq!(
            split_position("m.s.action#1:3: attempt to index a nil value"),
            (Some(3), "attempt to index a nil value")
        );
        assert_eq!(split_position("world:stubs.x:2: boom"), (Some(2), "boom"));
        assert_eq!(split_position("no position"), (None, "no position"));
    }

    #[test]
    fn lua_tables_become_arrays_or_structs() {
        let lua = Lua::new();
        let v: mlua::Value = lua.load("return { b = 1, a = { 1, 2 } }").eval().unwrap();
        assert_eq!(from_lua(&v).unwrap().to_string(), r#"{"a":[1,2],"b":1}"#);
        let f: mlua::Value = lua.load("return print").eval().unwrap();
        assert!(from_lua(&f).is_err());
    }

    #[test]
    fn writes_to_shared_tables_are_seen() {
        for code in [
            "string.pad = 1",
            "math.x, y = 1, 2",
            "function string.pad(s) return s end",
            "local m = math",
            "rawset(table, 'x', 1)",
            "getmetatable('').__index = {}",
            "_ENV.x = 1",
            "os . time = nil",
        ] {
            assert!(may_share_state(code), "{code}");
        }
        for code in [
            "local d = math.abs(parameter.x - 1)",
            "setResult(string.format('%d', 3) == '3')",
            "if math.pi * 2 == x then print(utf8.char(72)) end",
            "local t = os.clock()",
        ] {
            assert!(!may_share_state(code), "{code}");
        }
        assert!(may_be_random("setResult(math.random(6))"));
        assert!(!may_be_random("setResult(math.floor(6.5))"));
    }

    #[test]
    fn lua_5_3_is_linked() {
        let lua = Lua::new();
        let version: String = lua.load("return _VERSION").eval().unwrap();
        assert_eq!(version, "Lua 5.3");
    }
}
