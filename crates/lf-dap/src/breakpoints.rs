//! The breakpoints the client set: line breakpoints resolved to [`LineTarget`]s, function
//! breakpoints by state path, exception filters; and how a [`Note`] of a step matches them.

use crate::lines::{LineTarget, SourceLines, Target};
use lf_run::debug::Note;
use lf_run::{EventKind, NodeId, Program, TraceEvent};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// A breakpoint's options (line and function breakpoints alike).
#[derive(Clone, Debug, Default)]
pub struct Options {
    /// An LF expression or Lua, in the state's scope.
    pub condition: Option<String>,
    pub hit_condition: Option<HitCondition>,
    /// A logpoint: `{expression}`s are replaced by their values and the line is printed.
    pub log_message: Option<String>,
}

#[derive(Clone, Debug)]
pub struct Breakpoint {
    pub id: i64,
    pub options: Options,
    pub target: BreakTarget,
    /// Times its condition held (counted on forward runs only).
    pub hits: u64,
}

#[derive(Clone, Debug)]
pub enum BreakTarget {
    Line(LineTarget),
    /// A state path: breaks when that state activates.
    Function(String),
}

/// `hitCondition`: `N` (the Nth hit), `>= N`, `> N`, `== N`, `< N`, `<= N`, `% N`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum HitCondition {
    Eq(u64),
    Ge(u64),
    Gt(u64),
    Lt(u64),
    Le(u64),
    Every(u64),
}

impl HitCondition {
    pub fn parse(text: &str) -> Result<HitCondition, String> {
        let text = text.trim();
        let (op, rest) = ["==", ">=", "<=", ">", "<", "%", "="]
            .iter()
            .find_map(|op| text.strip_prefix(op).map(|rest| (*op, rest)))
            .unwrap_or(("==", text));
        let n: u64 = rest.trim().parse().map_err(|_| {
            format!("hit condition `{text}`: expected N, >= N, > N, == N, < N, <= N or % N")
        })?;
        Ok(match op {
            ">=" => HitCondition::Ge(n),
            ">" => HitCondition::Gt(n),
            "<=" => HitCondition::Le(n),
            "<" => HitCondition::Lt(n),
            "%" if n == 0 => return Err("hit condition `% 0`: divide by what?".into()),
            "%" => HitCondition::Every(n),
            _ => HitCondition::Eq(n),
        })
    }

    pub fn holds(self, hits: u64) -> bool {
        match self {
            HitCondition::Eq(n) => hits == n,
            HitCondition::Ge(n) => hits >= n,
            HitCondition::Gt(n) => hits > n,
            HitCondition::Lt(n) => hits < n,
            HitCondition::Le(n) => hits <= n,
            HitCondition::Every(n) => hits.is_multiple_of(n),
        }
    }
}

/// Exception filters (`setExceptionBreakpoints`).
pub const FILTER_ERRORS: &str = "runtime-errors";
pub const FILTER_ERROR_PORTS: &str = "error-ports";

#[derive(Default, Debug)]
pub struct Breakpoints {
    next_id: i64,
    by_file: HashMap<PathBuf, Vec<Breakpoint>>,
    functions: Vec<Breakpoint>,
    pub runtime_errors: bool,
    pub error_ports: bool,
}

/// What a line breakpoint request gave.
pub struct Placed {
    pub id: i64,
    pub verified: bool,
    pub line: u32,
    pub message: Option<String>,
}

impl Breakpoints {
    fn id(&mut self) -> i64 {
        self.next_id += 1;
        self.next_id
    }

    /// Replaces the breakpoints of `file`.
    pub fn set_lines(
        &mut self,
        lines: &SourceLines,
        file: &Path,
        asked: Vec<(u32, Options)>,
    ) -> Vec<Placed> {
        let mut kept = Vec::new();
        let mut placed = Vec::new();
        for (line, options) in asked {
            let id = self.id();
            match lines.resolve(file, line) {
                Some(target) => {
                    placed.push(Placed {
                        id,
                        verified: true,
                        line: target.line,
                        message: None,
                    });
                    kept.push(Breakpoint {
                        id,
                        options,
                        target: BreakTarget::Line(target.clone()),
                        hits: 0,
                    });
                }
                None => placed.push(Placed {
                    id,
                    verified: false,
                    line,
                    message: Some(if lines.knows(file) {
                        "no state, port, action or script line here or below".into()
                    } else {
                        format!(
                            "`{}` is not a source of the program being debugged",
                            file.display()
                        )
                    }),
                }),
            }
        }
        self.by_file.insert(crate::lines::canonical(file), kept);
        placed
    }

    /// Replaces the function breakpoints; `Err` for a path that names no state.
    pub fn set_functions(
        &mut self,
        program: &Program,
        asked: Vec<(String, Options)>,
    ) -> Vec<(i64, Result<(), String>)> {
        self.functions.clear();
        let mut out = Vec::new();
        for (name, options) in asked {
            let id = self.id();
            if program.find(&name).is_some() {
                self.functions.push(Breakpoint {
                    id,
                    options,
                    target: BreakTarget::Function(name),
                    hits: 0,
                });
                out.push((id, Ok(())));
            } else {
                out.push((
                    id,
                    Err(format!(
                        "no state `{name}` (paths start at the root: `{}.…`)",
                        program.root().path
                    )),
                ));
            }
        }
        out
    }

    pub fn is_empty(&self) -> bool {
        self.functions.is_empty() && self.by_file.values().all(Vec::is_empty)
    }

    /// The breakpoints `note` reaches (their conditions not yet judged).
    pub fn matching(
        &self,
        program: &Program,
        paths: &HashMap<String, NodeId>,
        note: &Note,
        events: &[TraceEvent],
    ) -> Vec<i64> {
        let Some((node, target)) = note_target(program, paths, note, events) else {
            return Vec::new();
        };
        let n = program.node(node);
        let mut out: Vec<i64> = self
            .by_file
            .values()
            .flatten()
            .filter(|b| match &b.target {
                BreakTarget::Line(t) => {
                    t.target == target && t.machine == n.machine && t.state == n.local_path
                }
                BreakTarget::Function(_) => false,
            })
            .map(|b| b.id)
            .collect();
        if target == Target::Header {
            out.extend(
                self.functions
                    .iter()
                    .filter(|b| matches!(&b.target, BreakTarget::Function(p) if *p == n.path))
                    .map(|b| b.id),
            );
        }
        out
    }

    pub fn get_mut(&mut self, id: i64) -> Option<&mut Breakpoint> {
        self.by_file
            .values_mut()
            .flatten()
            .chain(self.functions.iter_mut())
            .find(|b| b.id == id)
    }

    pub fn reset_hits(&mut self) {
        for b in self
            .by_file
            .values_mut()
            .flatten()
            .chain(self.functions.iter_mut())
        {
            b.hits = 0;
        }
    }
}

/// The node and the kind of line a note is at.
pub fn note_target(
    program: &Program,
    paths: &HashMap<String, NodeId>,
    note: &Note,
    events: &[TraceEvent],
) -> Option<(NodeId, Target)> {
    match note {
        Note::Event(i) => {
            let event = events.get(*i)?;
            let node = *paths.get(&event.state)?;
            match &event.kind {
                EventKind::Activate { .. } => Some((node, Target::Header)),
                EventKind::Exit { port: Some(port) } => {
                    let state = program.node(node).state()?;
                    let index = state.state.ports.iter().position(|p| p.name == *port)?;
                    Some((node, Target::Port(index)))
                }
                _ => None,
            }
        }
        Note::Script { node, part } => {
            let target = match part {
                lf_run::source::Part::Action(i) => Target::Action(*i),
                lf_run::source::Part::Entry => Target::Entry,
                lf_run::source::Part::Exit => Target::Exit,
                _ => return None,
            };
            Some((*node, target))
        }
        Note::Line { node, part, line } => Some((
            *node,
            Target::Lua {
                part: *part,
                line: *line,
            },
        )),
    }
}
