//! Where the parts of a compiled machine are written in its `.lf` file: the compiled model has no
//! positions, so a machine compiled from source keeps the spans its lowering recorded
//! ([`lf_model::spans`]) as a map from each state's path to the positions of its `where`, port
//! and action conditions and scripts. Run-time errors use it to name the file, line and column,
//! and the debugger its breakpoint lines; a machine known only as JSON has no map and errors name
//! the machine and script instead.

use lf_model::spans::{ScriptSpans, SourceSpans};
use lf_syntax::ast::ScriptForm;
use lf_syntax::line_index::{Encoding, LineIndex};
use std::collections::HashMap;
use std::fmt;
use std::path::PathBuf;
use std::sync::Arc;

/// A 1-based line and column in a file.
#[derive(Clone, PartialEq, Eq, Debug)]
pub struct Location {
    pub file: PathBuf,
    pub line: u32,
    pub column: u32,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}", self.file.display(), self.line, self.column)
    }
}

/// What a run-time error points at.
#[derive(Clone, PartialEq, Eq, Debug)]
pub enum Place {
    /// A position in a `.lf` file.
    Source(Location),
    /// A part of a machine known only as compiled JSON: `machine`, the part
    /// (`state.path.action#2`, `state.path.port error`) and the Lua line, if any.
    Compiled {
        machine: String,
        part: String,
        line: Option<u32>,
    },
    /// A world file position.
    World(Location),
}

impl fmt::Display for Place {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Place::Source(location) | Place::World(location) => location.fmt(f),
            Place::Compiled {
                machine,
                part,
                line,
            } => {
                write!(f, "{part} (compiled machine `{machine}`")?;
                if let Some(line) = line {
                    write!(f, ", Lua line {line}")?;
                }
                f.write_str(")")
            }
        }
    }
}

/// A script's position: the 0-based `.lf` line of its first Lua line.
#[derive(Clone, Copy, Debug)]
struct ScriptStart {
    line: u32,
    /// The legacy string form: Lua lines are not `.lf` lines, every error points at the string.
    string_form: bool,
    offset: u32,
    /// Where Lua line 1 starts when it shares the line of `@{`.
    inline_start: Option<u32>,
    /// The `entry`, `exit` or `action` keyword.
    keyword: u32,
    /// Where the content ends, and how many lines it has.
    content_end: u32,
    content_lines: u32,
}

#[derive(Clone, Default, Debug)]
struct StatePositions {
    /// The state's name (a barrier's `barrier` keyword).
    header: u32,
    where_clause: Option<u32>,
    ports: Vec<u32>,
    /// The `port` keyword of each port.
    port_headers: Vec<u32>,
    /// A link's body: the `port` keyword of each port it connects, by name.
    link_ports: Vec<(String, u32)>,
    action_conditions: Vec<u32>,
    actions: Vec<ScriptStart>,
    entry: Option<ScriptStart>,
    exit: Option<ScriptStart>,
}

/// A place of a state a debugger can stop at (besides its Lua lines).
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Spot {
    /// The state's header (it activates).
    Header,
    /// Port `i`'s `port` keyword (it fires).
    Port(usize),
    /// Action `i`'s `action` keyword (it runs).
    Action(usize),
    /// The first `entry`/`exit` keyword (it runs).
    Entry,
    Exit,
}

/// Which part of a state an error is about.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Debug)]
pub enum Part {
    Where,
    /// The condition of the port with this index (source order = priority order).
    Port(usize),
    ActionCondition(usize),
    Action(usize),
    Entry,
    Exit,
}

impl Part {
    /// The part's name after the state path: `entry`, `action#2`, `port#1`.
    pub fn label(self) -> String {
        match self {
            Part::Where => "where".into(),
            Part::Port(i) => format!("port#{}", i + 1),
            Part::ActionCondition(i) => format!("action#{} condition", i + 1),
            Part::Action(i) => format!("action#{}", i + 1),
            Part::Entry => "entry".into(),
            Part::Exit => "exit".into(),
        }
    }
}

/// The positions of one `.lf` file's states, by dotted state path (`root.child`).
#[derive(Clone, Debug)]
pub struct SourceMap {
    file: PathBuf,
    text: Arc<str>,
    index: Arc<LineIndex>,
    states: HashMap<String, StatePositions>,
}

impl SourceMap {
    /// The positions the lowering recorded ([`lf_model::lower_with_spans`]) of `file`, whose
    /// text is `text`.
    pub fn new(
        file: PathBuf,
        text: Arc<str>,
        index: Arc<LineIndex>,
        spans: &SourceSpans,
    ) -> SourceMap {
        let mut map = SourceMap {
            file,
            text,
            index,
            states: HashMap::new(),
        };
        for (path, state) in &spans.states {
            let positions = StatePositions {
                header: state.header.start,
                where_clause: state.where_clause.map(|w| w.start),
                ports: state
                    .ports
                    .iter()
                    .map(|p| p.condition.map_or(p.port.start, |c| c.start))
                    .collect(),
                port_headers: state.ports.iter().map(|p| p.port.start).collect(),
                link_ports: state
                    .link_ports
                    .iter()
                    .map(|(name, span)| (name.clone(), span.start))
                    .collect(),
                action_conditions: state
                    .actions
                    .iter()
                    .map(|a| a.condition.map_or(a.keyword.start, |c| c.start))
                    .collect(),
                actions: state
                    .actions
                    .iter()
                    .map(|a| map.script_start(&a.script))
                    .collect(),
                entry: state.entry.as_ref().map(|s| map.script_start(s)),
                exit: state.exit.as_ref().map(|s| map.script_start(s)),
            };
            map.states.insert(path.clone(), positions);
        }
        map
    }

    fn script_start(&self, script: &ScriptSpans) -> ScriptStart {
        let content = self.text.get(script.content.range()).unwrap_or("");
        let first_line_blank = content
            .split('\n')
            .next()
            .is_some_and(|line| line.trim().is_empty());
        let line = self
            .index
            .line_col(&self.text, script.content.start, Encoding::Scalar)
            .line;
        let leading = content.len() - content.trim_start_matches([' ', '\t']).len();
        ScriptStart {
            line: line + u32::from(first_line_blank && content.contains('\n')),
            string_form: script.form == ScriptForm::String,
            offset: script.span.start,
            inline_start: (!first_line_blank).then_some(script.content.start + leading as u32),
            keyword: script.keyword.start,
            content_end: script.content.end,
            content_lines: content.split('\n').count() as u32,
        }
    }

    fn location(&self, offset: u32) -> Location {
        let at = self.index.line_col(&self.text, offset, Encoding::Scalar);
        Location {
            file: self.file.clone(),
            line: at.line + 1,
            column: at.column + 1,
        }
    }

    /// The file the positions are in.
    pub fn file(&self) -> &std::path::Path {
        &self.file
    }

    /// Every state's spots, with the 1-based `.lf` line and the offset they are written at.
    pub fn spots(&self) -> Vec<(&str, Spot, u32, u32)> {
        let mut out = Vec::new();
        for (path, state) in &self.states {
            let mut push = |spot, offset: u32| {
                out.push((path.as_str(), spot, self.location(offset).line, offset))
            };
            push(Spot::Header, state.header);
            for (i, offset) in state.port_headers.iter().enumerate() {
                push(Spot::Port(i), *offset);
            }
            for (i, script) in state.actions.iter().enumerate() {
                push(Spot::Action(i), script.keyword);
            }
            if let Some(script) = state.entry {
                push(Spot::Entry, script.keyword);
            }
            if let Some(script) = state.exit {
                push(Spot::Exit, script.keyword);
            }
        }
        out
    }

    /// The Lua lines of a block script of `state_path` that hold code (not blank, not only a
    /// comment, not the `}@` line), as (Lua line, `.lf` line, offset of the line's code).
    pub fn code_lines(&self, state_path: &str, part: Part) -> Vec<(u32, u32, u32)> {
        let Some(state) = self.states.get(state_path) else {
            return Vec::new();
        };
        let script = match part {
            Part::Action(i) => state.actions.get(i).copied(),
            Part::Entry => state.entry,
            Part::Exit => state.exit,
            _ => None,
        };
        let Some(script) = script.filter(|s| !s.string_form) else {
            return Vec::new();
        };
        let last = self.location(script.content_end).line;
        let mut out = Vec::new();
        for lua_line in 1..=script.content_lines {
            let Some(location) = self.locate(state_path, part, Some(lua_line)) else {
                continue;
            };
            // Lines of blanks after the last statement, and the `}@` line, run nothing.
            if location.line > last {
                break;
            }
            let start = self.index.line_start(location.line - 1) as usize;
            let text = self
                .text
                .get(start..)
                .and_then(|t| t.split('\n').next())
                .unwrap_or("");
            let code = text.trim();
            if code.is_empty() || code.starts_with("--") || code.starts_with("}@") {
                continue;
            }
            out.push((lua_line, location.line, script.keyword));
        }
        out
    }

    /// Where the state at `state_path` is declared (its name; a barrier's keyword).
    pub fn state_location(&self, state_path: &str) -> Option<Location> {
        self.states.get(state_path).map(|s| self.location(s.header))
    }

    /// Where port `index` (source order) of the state at `state_path` is declared (`port`).
    pub fn port_location(&self, state_path: &str, index: usize) -> Option<Location> {
        let state = self.states.get(state_path)?;
        state.port_headers.get(index).map(|o| self.location(*o))
    }

    /// Where the link at `state_path` connects its machine's port `port` (the body's `port`
    /// keyword; the first when it is connected twice), else the link's name.
    pub fn link_port_location(&self, state_path: &str, port: &str) -> Option<Location> {
        let state = self.states.get(state_path)?;
        let written = state.link_ports.iter().find(|(name, _)| name == port);
        Some(self.location(written.map_or(state.header, |(_, at)| *at)))
    }

    /// Where a script of the state at `state_path` starts (its `@{`).
    pub fn script_location(&self, state_path: &str, part: Part) -> Option<Location> {
        let state = self.states.get(state_path)?;
        let script = match part {
            Part::Action(i) => state.actions.get(i).copied()?,
            Part::Entry => state.entry?,
            Part::Exit => state.exit?,
            _ => return None,
        };
        Some(self.location(script.offset))
    }

    /// The position of a part of the state at `state_path`; for scripts, of Lua line
    /// `lua_line` (1-based), at its first non-blank character.
    pub fn locate(&self, state_path: &str, part: Part, lua_line: Option<u32>) -> Option<Location> {
        let state = self.states.get(state_path)?;
        let script = match part {
            Part::Where => return state.where_clause.map(|o| self.location(o)),
            Part::Port(i) => return state.ports.get(i).map(|o| self.location(*o)),
            Part::ActionCondition(i) => {
                return state.action_conditions.get(i).map(|o| self.location(*o))
            }
            Part::Action(i) => state.actions.get(i).copied()?,
            Part::Entry => state.entry?,
            Part::Exit => state.exit?,
        };
        if script.string_form {
            return Some(self.location(script.offset));
        }
        let lua_line = lua_line.unwrap_or(1);
        if let (1, Some(start)) = (lua_line, script.inline_start) {
            return Some(self.location(start));
        }
        let line = script.line + lua_line.saturating_sub(1);
        let line = line.min(self.index.line_count().saturating_sub(1) as u32);
        let start = self.index.line_start(line);
        let text = &self.text[start as usize..];
        let line_text = text.split('\n').next().unwrap_or("");
        let blank = line_text.len() - line_text.trim_start().len();
        Some(self.location(start + blank as u32))
    }
}
