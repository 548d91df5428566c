//! Which `.lf` lines a breakpoint can stand on: a state's header (it activates), a port (it
//! fires), an `action` (it runs), `entry`/`exit` (they run) and every line of a block script that
//! holds code (a Lua line). All come from lf-run's [`SourceMap`](lf_run::source::SourceMap) —
//! the spans the lowering recorded — so the numbering of ports and actions and the mapping of
//! Lua lines are the ones the compiler and run-time errors use, and no file is read again.

use lf_run::source::{Part, Spot};
use lf_run::Program;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// What a breakpoint line stands for.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Target {
    Header,
    Port(usize),
    Action(usize),
    Entry,
    Exit,
    /// Lua line `line` (1-based, the script's own numbering) of a script part.
    Lua {
        part: Part,
        line: u32,
    },
}

/// One breakpointable line: a target of state `state` (its path inside machine `machine`).
#[derive(Clone, PartialEq, Debug)]
pub struct LineTarget {
    pub machine: usize,
    pub state: String,
    pub target: Target,
    /// 1-based `.lf` line.
    pub line: u32,
}

/// The breakpointable lines of every machine that has a `.lf` source, by file.
#[derive(Default, Debug)]
pub struct SourceLines {
    files: BTreeMap<PathBuf, Vec<LineTarget>>,
}

impl SourceLines {
    pub fn new(program: &Program) -> SourceLines {
        let mut lines = SourceLines::default();
        for (index, machine) in program.machines.iter().enumerate() {
            let (Some(file), Some(map)) = (&machine.file, &machine.source) else {
                continue;
            };
            // (target, line, offset): sorted so that structural targets come first on a shared
            // line (`action @{ x = 1 }@`), then in source order.
            let mut found: Vec<(LineTarget, u32)> = Vec::new();
            for (state, spot, line, offset) in map.spots() {
                let target = match spot {
                    Spot::Header => Target::Header,
                    Spot::Port(i) => Target::Port(i),
                    Spot::Action(i) => Target::Action(i),
                    Spot::Entry => Target::Entry,
                    Spot::Exit => Target::Exit,
                };
                let part = match spot {
                    Spot::Action(i) => Some(Part::Action(i)),
                    Spot::Entry => Some(Part::Entry),
                    Spot::Exit => Some(Part::Exit),
                    _ => None,
                };
                let target_of = |target, line| LineTarget {
                    machine: index,
                    state: state.to_string(),
                    target,
                    line,
                };
                found.push((target_of(target, line), offset));
                for (lua_line, line, offset) in
                    part.map(|p| map.code_lines(state, p)).unwrap_or_default()
                {
                    let part = part.expect("a script part");
                    found.push((
                        target_of(
                            Target::Lua {
                                part,
                                line: lua_line,
                            },
                            line,
                        ),
                        offset,
                    ));
                }
            }
            found.sort_by_key(|(t, offset)| {
                let lua_line = match t.target {
                    Target::Lua { line, .. } => line,
                    _ => 0,
                };
                (
                    t.line,
                    matches!(t.target, Target::Lua { .. }),
                    *offset,
                    lua_line,
                )
            });
            let key = canonical(file);
            lines
                .files
                .entry(key)
                .or_default()
                .extend(found.into_iter().map(|(t, _)| t));
        }
        lines
    }

    /// The target for a breakpoint asked on `line` of `file`: the first target on that line,
    /// else on the next line that has one (DAP's "adjusted" breakpoint).
    pub fn resolve(&self, file: &Path, line: u32) -> Option<&LineTarget> {
        let targets = self.files.get(&canonical(file))?;
        targets.iter().find(|t| t.line >= line)
    }

    /// Every target on `line` of `file` (a line can be an action and its script's first line).
    pub fn on_line(&self, file: &Path, line: u32) -> impl Iterator<Item = &LineTarget> {
        self.files
            .get(&canonical(file))
            .into_iter()
            .flatten()
            .filter(move |t| t.line == line)
    }

    /// The `.lf` line of a target of `state` in `machine`.
    pub fn line_of(&self, machine: usize, state: &str, target: Target) -> Option<(&Path, u32)> {
        self.files.iter().find_map(|(file, targets)| {
            targets
                .iter()
                .find(|t| t.machine == machine && t.state == state && t.target == target)
                .map(|t| (file.as_path(), t.line))
        })
    }

    pub fn knows(&self, file: &Path) -> bool {
        self.files.contains_key(&canonical(file))
    }
}

pub fn canonical(file: &Path) -> PathBuf {
    std::fs::canonicalize(file).unwrap_or_else(|_| file.to_path_buf())
}
