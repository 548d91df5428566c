//! Which `.lf` lines a breakpoint can stand on, found from the sources of the program's
//! machines: a state's header (it activates), a port (it fires), an `action` (it runs),
//! `entry`/`exit` (they run) and every line of a block script (a Lua line, through lf-run's
//! [`SourceMap`](lf_run::source::SourceMap), so that the mapping is the one run-time errors use).

use lf_run::source::Part;
use lf_run::Program;
use lf_syntax::ast::{self, Element, ScriptForm, StateKind};
use lf_syntax::{Encoding, LineIndex};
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
            let Ok(text) = std::fs::read_to_string(file) else {
                continue;
            };
            let parse = lf_syntax::parse(&text);
            let Some(root) = &parse.file.root else {
                continue;
            };
            let mut walker = Walker {
                machine: index,
                text: &text,
                index: LineIndex::new(&text),
                map,
                out: Vec::new(),
            };
            walker.state(root, root.name.text.clone());
            let mut targets = walker.out;
            // Structural targets first on a shared line (`action @{ x = 1 }@`).
            targets.sort_by_key(|t| (t.line, matches!(t.target, Target::Lua { .. })));
            let key = canonical(file);
            lines.files.entry(key).or_default().extend(targets);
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

struct Walker<'a> {
    machine: usize,
    text: &'a str,
    index: LineIndex,
    map: &'a lf_run::source::SourceMap,
    out: Vec<LineTarget>,
}

impl Walker<'_> {
    fn line(&self, offset: u32) -> u32 {
        self.index
            .line_col(self.text, offset, Encoding::Scalar)
            .line
            + 1
    }

    fn push(&mut self, state: &str, target: Target, line: u32) {
        self.out.push(LineTarget {
            machine: self.machine,
            state: state.to_string(),
            target,
            line,
        });
    }

    fn state(&mut self, state: &ast::State, path: String) {
        self.push(&path, Target::Header, self.line(state.name.span.start));
        let StateKind::Inline(body) = &state.kind else {
            return;
        };
        let (mut ports, mut actions, mut entry, mut exit) = (0, 0, false, false);
        for element in &body.elements {
            match element {
                Element::Port(port) => {
                    self.push(&path, Target::Port(ports), self.line(port.span.start));
                    ports += 1;
                }
                Element::Action(action) => {
                    self.push(
                        &path,
                        Target::Action(actions),
                        self.line(action.keyword.start),
                    );
                    self.script(&path, Part::Action(actions), &action.script);
                    actions += 1;
                }
                Element::Entry(script) if !entry => {
                    entry = true;
                    self.push(&path, Target::Entry, self.line(script.keyword.start));
                    self.script(&path, Part::Entry, &script.script);
                }
                Element::Exit(script) if !exit => {
                    exit = true;
                    self.push(&path, Target::Exit, self.line(script.keyword.start));
                    self.script(&path, Part::Exit, &script.script);
                }
                Element::Child(child) => {
                    let child_path = format!("{path}.{}", child.name.text);
                    self.state(child, child_path);
                }
                _ => {}
            }
        }
    }

    /// Lua lines 1…n of a block script, placed where lf-run's source map puts them.
    fn script(&mut self, path: &str, part: Part, script: &ast::Script) {
        if script.form == ScriptForm::String {
            return;
        }
        let content = self.text.get(script.content.range()).unwrap_or("");
        let lines = content.split('\n').count() as u32;
        let last = self.line(script.content.end);
        for lua_line in 1..=lines {
            let Some(location) = self.map.locate(path, part, Some(lua_line)) else {
                continue;
            };
            // Lines of blanks after the last statement, and the `}@` line, run nothing.
            if location.line > last {
                break;
            }
            let text = line_text(self.text, &self.index, location.line);
            let code = text.trim();
            if code.is_empty() || code.starts_with("--") || code.starts_with("}@") {
                continue;
            }
            self.push(
                path,
                Target::Lua {
                    part,
                    line: lua_line,
                },
                location.line,
            );
        }
    }
}

fn line_text<'a>(text: &'a str, index: &LineIndex, line: u32) -> &'a str {
    let start = index.line_start(line - 1) as usize;
    text.get(start..)
        .and_then(|t| t.split('\n').next())
        .unwrap_or("")
}
