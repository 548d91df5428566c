//! Model coverage of a run (issue 22), off unless [`Runner::set_coverage`] turns it on (then
//! `lfc run` pays nothing): which states were activated, which ports taken, which condition
//! outcomes seen, which scripts and `where` values run, which Lua lines executed.
//!
//! Items belong to the program's machines, not to its nodes: a linked machine's items are
//! counted in its own file, once for every node that runs it; a machine known only as compiled
//! JSON is a [`Unit::Compiled`] unit with compiled positions. Every count is a number of
//! *activations* in which the item was reached (a port taken, a condition seen false, a Lua
//! line run at least once in that activation), so counts depend neither on the step rate nor on
//! idle steps being skipped, and a memoised call counts the lines its first call ran.
//!
//! The engine calls in at its events: [`event`] (activation, a port taken, pre-emption),
//! [`condition`], [`script`], [`memo_stored`] / [`memo_replayed`], and the Lua line hook
//! calls [`on_line`].

use crate::engine::{chunk_name, RunState, Runner};
use crate::lua::LuaHost;
use crate::program::{NodeId, NodeKind, Program};
use crate::source::{Location, Part};
use crate::trace::EventKind;
use mlua::Lua;
use std::collections::{BTreeMap, HashMap};
use std::path::PathBuf;

mod lines;

/// Where items are written: a `.lf` file, or a machine known only as compiled JSON.
#[derive(Clone, PartialEq, Eq, PartialOrd, Ord, Hash, Debug)]
pub enum Unit {
    File(PathBuf),
    Compiled(String),
}

/// What an item is, inside its state.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Debug)]
pub enum What {
    /// The state (or barrier) activated.
    State,
    /// The port with this index (source order) taken.
    Port(usize),
    /// A port's or an action's condition (`Part::Port`, `Part::ActionCondition`) seen with
    /// this outcome.
    Condition(Part, bool),
    /// An action, `entry` or `exit` run.
    Script(Part),
    /// The state's `where` value evaluated (for a machine's root: its defaults).
    Where,
    /// A script's executable Lua line (1-based, the script's own numbering) run.
    Line(Part, u32),
}

/// One counted item's identity: stable across runs, programs and processes.
#[derive(Clone, PartialEq, Eq, PartialOrd, Ord, Hash, Debug)]
pub struct Key {
    pub unit: Unit,
    /// The state's dotted path inside its machine (`move_to.motion`).
    pub state: String,
    pub what: What,
}

/// Where an item is written.
#[derive(Clone, PartialEq, Eq, PartialOrd, Ord, Debug)]
pub enum Position {
    /// 1-based line and column in the unit's file.
    Source { line: u32, column: u32 },
    /// In a compiled machine: the part (`move_to.motion.entry`) and the Lua line, if any.
    Compiled { part: String, lua_line: Option<u32> },
}

/// One counted item.
#[derive(Clone, PartialEq, Debug)]
pub struct Item {
    pub position: Position,
    /// A port's name (empty for other items).
    pub port: String,
    /// Activations in which the item was reached.
    pub count: u64,
    /// For states: how often they were pre-empted (left without a port of their own).
    pub preempted: u64,
}

/// The coverage of one or more runs: every item of their programs with its counts. Plain
/// data: runs are merged by adding counts ([`Coverage::merge`]).
#[derive(Clone, PartialEq, Debug, Default)]
pub struct Coverage {
    pub items: BTreeMap<Key, Item>,
}

impl Coverage {
    /// Adds `other`'s items and counts.
    pub fn merge(&mut self, other: Coverage) {
        for (key, item) in other.items {
            match self.items.get_mut(&key) {
                Some(mine) => {
                    mine.count += item.count;
                    mine.preempted += item.preempted;
                }
                None => {
                    self.items.insert(key, item);
                }
            }
        }
    }
}

/// Counts per node: the slots of the items a node reaches.
#[derive(Default)]
struct NodeSlots {
    /// The node's state item, and for a linked machine also the link's state in the parent's
    /// file.
    states: Vec<usize>,
    /// `where` items evaluated at activation (the link's `where`, the machine's defaults).
    wheres: Vec<usize>,
    /// By port name (stubs and missing machines have none); a link's port has two slots, the
    /// linked machine's and the link's in the parent's file.
    ports: Vec<(String, usize)>,
    /// (part, outcome) → slot.
    conditions: Vec<((Part, bool), usize)>,
    scripts: Vec<(Part, usize)>,
}

/// A script's executable lines.
struct ScriptLines {
    chunk: String,
    /// Lua line → slot.
    slots: Vec<Option<usize>>,
}

/// The recorder kept in the run's state.
pub(crate) struct Recorder {
    keys: Vec<Key>,
    items: Vec<Item>,
    nodes: Vec<NodeSlots>,
    scripts: HashMap<(NodeId, Part), ScriptLines>,
    /// The activation each node is in (a serial number unique in the run).
    serial: Vec<u64>,
    next_serial: u64,
    /// The activation each item was last counted in.
    stamps: Vec<u64>,
    /// The script running now, its call's serial and the slots its lines reached.
    running: Option<(NodeId, Part)>,
    call: u64,
    call_stamps: Vec<u64>,
    call_slots: Vec<usize>,
    /// The lines of the call each memo was stored from (a replay runs no Lua).
    memo_slots: HashMap<(NodeId, Part), Vec<usize>>,
}

struct Builder<'a> {
    program: &'a Program,
    keys: Vec<Key>,
    items: Vec<Item>,
    index: HashMap<Key, usize>,
}

impl Builder<'_> {
    fn slot(&mut self, key: Key, position: Position, port: &str) -> usize {
        if let Some(slot) = self.index.get(&key) {
            return *slot;
        }
        self.keys.push(key.clone());
        self.items.push(Item {
            position,
            port: port.to_string(),
            count: 0,
            preempted: 0,
        });
        self.index.insert(key, self.items.len() - 1);
        self.items.len() - 1
    }

    /// The unit of machine `machine` and how to place its parts.
    fn unit(&self, machine: usize) -> (Unit, Option<&crate::source::SourceMap>) {
        let info = &self.program.machines[machine];
        match &info.source {
            Some(map) => (Unit::File(map.file().to_path_buf()), Some(map)),
            None => (Unit::Compiled(info.name.clone()), None),
        }
    }

    /// A slot in machine `machine`'s state `state`: at `located` in a source (none when the
    /// source has no such part), else at the compiled part.
    fn item(
        &mut self,
        machine: usize,
        state: &str,
        what: What,
        port: &str,
        located: impl FnOnce(&crate::source::SourceMap) -> Option<Location>,
    ) -> Option<usize> {
        let (unit, map) = self.unit(machine);
        let position = match map {
            Some(map) => {
                let at = located(map)?;
                Position::Source {
                    line: at.line,
                    column: at.column,
                }
            }
            None => {
                let name = &self.program.machines[machine].name;
                let (part, lua_line) = compiled_part(name, state, what);
                Position::Compiled { part, lua_line }
            }
        };
        let key = Key {
            unit,
            state: state.to_string(),
            what,
        };
        Some(self.slot(key, position, port))
    }
}

/// A compiled part's name: `machine.path.entry`, `machine.path.port#1`.
fn compiled_part(machine: &str, state: &str, what: What) -> (String, Option<u32>) {
    let path = crate::engine::dotted_local(machine, state);
    match what {
        What::State => (path, None),
        What::Where => (format!("{path}.where"), None),
        What::Port(i) => (format!("{path}.{}", Part::Port(i).label()), None),
        What::Condition(part, _) | What::Script(part) => (format!("{path}.{}", part.label()), None),
        What::Line(part, line) => (format!("{path}.{}", part.label()), Some(line)),
    }
}

impl Recorder {
    /// The recorder of a run of `program`, its scripts compiled by `host` (as the run will:
    /// the same chunk names, so the run reuses them) for their executable lines.
    pub(crate) fn new(program: &Program, host: &mut LuaHost) -> Recorder {
        let mut builder = Builder {
            program,
            keys: Vec::new(),
            items: Vec::new(),
            index: HashMap::new(),
        };
        let mut nodes = Vec::new();
        let mut scripts = HashMap::new();
        for (index, node) in program.nodes.iter().enumerate() {
            let id = NodeId(index as u32);
            let mut slots = NodeSlots::default();
            let machine = node.machine;
            let path = node.local_path.as_str();
            let stand_in = matches!(node.kind, NodeKind::Stub { .. } | NodeKind::Missing { .. });
            if !stand_in {
                let slot = builder.item(machine, path, What::State, "", |m| m.state_location(path));
                slots.states.extend(slot);
            }
            if let Some((parent_machine, parent_path)) = &node.where_machine {
                let child_path = format!("{parent_path}.{}", node.name);
                // A link (or a stub) is also a state of its parent's file.
                if child_path != path || *parent_machine != machine {
                    let slot = builder.item(*parent_machine, &child_path, What::State, "", |m| {
                        m.state_location(&child_path)
                    });
                    slots.states.extend(slot);
                }
                // A link's ports are also its parent's file's: taken through this link.
                let linked = child_path != path || *parent_machine != machine;
                if let (true, Some(state)) = (linked, node.state()) {
                    for (i, port) in state.state.ports.iter().enumerate() {
                        let name = port.name.as_str();
                        let slot =
                            builder.item(*parent_machine, &child_path, What::Port(i), name, |m| {
                                m.link_port_location(&child_path, name)
                            });
                        slots
                            .ports
                            .extend(slot.map(|slot| (port.name.clone(), slot)));
                    }
                }
                let written = program.machines[*parent_machine].source.is_some()
                    || node.parameter != lf_model::model::Expr::empty_struct();
                if !matches!(node.kind, NodeKind::Barrier { .. }) && written {
                    let slot = builder.item(*parent_machine, &child_path, What::Where, "", |m| {
                        m.locate(&child_path, Part::Where, None)
                    });
                    slots.wheres.extend(slot);
                }
            }
            // A machine's root `where` gives its defaults (the run's root, linked machines).
            if !node.defaults.is_empty() && !stand_in {
                let slot = builder.item(machine, path, What::Where, "", |m| {
                    m.locate(path, Part::Where, None)
                });
                slots.wheres.extend(slot);
            }
            if let Some(state) = node.state() {
                let state = &state.state;
                for (i, port) in state.ports.iter().enumerate() {
                    let name = port.name.as_str();
                    let slot = builder.item(machine, path, What::Port(i), name, |m| {
                        m.port_location(path, i)
                    });
                    slots
                        .ports
                        .extend(slot.map(|slot| (port.name.clone(), slot)));
                    for outcome in [true, false] {
                        let what = What::Condition(Part::Port(i), outcome);
                        let slot = builder.item(machine, path, what, name, |m| {
                            m.locate(path, Part::Port(i), None)
                        });
                        slots
                            .conditions
                            .extend(slot.map(|s| ((Part::Port(i), outcome), s)));
                    }
                }
                let mut parts: Vec<(Part, &str)> = Vec::new();
                for (i, action) in state.actions.iter().enumerate() {
                    let part = Part::ActionCondition(i);
                    for outcome in [true, false] {
                        let what = What::Condition(part, outcome);
                        let slot =
                            builder.item(machine, path, what, "", |m| m.locate(path, part, None));
                        slots.conditions.extend(slot.map(|s| ((part, outcome), s)));
                    }
                    parts.push((Part::Action(i), &action.function));
                }
                parts.extend(state.entry.as_deref().map(|code| (Part::Entry, code)));
                parts.extend(state.exit.as_deref().map(|code| (Part::Exit, code)));
                for (part, code) in parts {
                    let slot = builder.item(machine, path, What::Script(part), "", |m| {
                        m.script_location(path, part)
                    });
                    slots.scripts.extend(slot.map(|s| (part, s)));
                    let chunk = chunk_name(program, id, part);
                    let executable = lines::cached(code, || {
                        host.compile(&chunk, code)
                            .map(|script| lines::executable(&script.function(), code))
                            .unwrap_or_default()
                    });
                    let mut line_slots = Vec::new();
                    for &line in executable.iter() {
                        let what = What::Line(part, line);
                        let Some(slot) = builder.item(machine, path, what, "", |m| {
                            m.locate(path, part, Some(line))
                        }) else {
                            continue;
                        };
                        let at = line as usize;
                        if line_slots.len() <= at {
                            line_slots.resize(at + 1, None);
                        }
                        line_slots[at] = Some(slot);
                    }
                    let lines = ScriptLines {
                        chunk,
                        slots: line_slots,
                    };
                    scripts.insert((id, part), lines);
                }
            }
            nodes.push(slots);
        }
        let count = builder.items.len();
        Recorder {
            keys: builder.keys,
            items: builder.items,
            serial: vec![0; nodes.len()],
            nodes,
            scripts,
            next_serial: 0,
            stamps: vec![0; count],
            running: None,
            call: 0,
            call_stamps: vec![0; count],
            call_slots: Vec::new(),
            memo_slots: HashMap::new(),
        }
    }

    /// The counts so far.
    pub(crate) fn coverage(&self) -> Coverage {
        Coverage {
            items: self
                .keys
                .iter()
                .cloned()
                .zip(self.items.iter().cloned())
                .collect(),
        }
    }

    /// Counts `slot` once in activation `serial`.
    fn hit(&mut self, slot: usize, serial: u64) {
        if self.stamps[slot] != serial {
            self.stamps[slot] = serial;
            self.items[slot].count += 1;
        }
    }

    fn hit_in(&mut self, id: NodeId, slot: usize) {
        let serial = self.serial[id.index()];
        self.hit(slot, serial);
    }

    fn event(&mut self, id: NodeId, kind: &EventKind) {
        let slots = &self.nodes[id.index()];
        match kind {
            EventKind::Activate { .. } => {
                self.next_serial += 1;
                self.serial[id.index()] = self.next_serial;
                let reached: Vec<usize> =
                    slots.states.iter().chain(&slots.wheres).copied().collect();
                for slot in reached {
                    self.hit_in(id, slot);
                }
            }
            EventKind::Exit { port: Some(port) } => {
                // The machine's port, and a link's in its parent's file.
                let taken: Vec<usize> = (slots.ports.iter())
                    .filter(|(name, _)| name == port)
                    .map(|(_, slot)| *slot)
                    .collect();
                for slot in taken {
                    self.hit_in(id, slot);
                }
            }
            EventKind::Exit { port: None } => {
                for slot in slots.states.clone() {
                    self.items[slot].preempted += 1;
                }
            }
            _ => {}
        }
    }

    fn condition(&mut self, id: NodeId, part: Part, outcome: bool) {
        let slots = &self.nodes[id.index()];
        if let Some((_, slot)) = slots.conditions.iter().find(|(c, _)| *c == (part, outcome)) {
            let slot = *slot;
            self.hit_in(id, slot);
        }
    }

    fn script(&mut self, id: NodeId, part: Part) {
        let slots = &self.nodes[id.index()];
        if let Some((_, slot)) = slots.scripts.iter().find(|(p, _)| *p == part) {
            let slot = *slot;
            self.hit_in(id, slot);
        }
        self.running = Some((id, part));
        self.call += 1;
        self.call_slots.clear();
    }

    /// See [`wants_line`].
    fn wants(&self, line: u32) -> bool {
        let Some(lines) = self.running.and_then(|running| self.scripts.get(&running)) else {
            return false;
        };
        match lines.slots.get(line as usize) {
            Some(Some(slot)) => self.call_stamps[*slot] != self.call,
            _ => false,
        }
    }

    fn line(&mut self, chunk: &str, line: u32) {
        let Some((id, part)) = self.running else {
            return;
        };
        let Some(lines) = self.scripts.get(&(id, part)) else {
            return;
        };
        if lines.chunk != chunk {
            return;
        }
        let Some(Some(slot)) = lines.slots.get(line as usize).copied() else {
            return;
        };
        self.hit_in(id, slot);
        if self.call_stamps[slot] != self.call {
            self.call_stamps[slot] = self.call;
            self.call_slots.push(slot);
        }
    }
}

/// The engine's calls: each does nothing unless coverage is on.
pub(crate) fn event(state: &mut RunState, id: NodeId, kind: &EventKind) {
    if let Some(recorder) = state.coverage.as_deref_mut() {
        recorder.event(id, kind);
    }
}

/// A condition's outcome, returned (so that the engine's call stays one expression).
pub(crate) fn condition(state: &mut RunState, id: NodeId, part: Part, outcome: bool) -> bool {
    if let Some(recorder) = state.coverage.as_deref_mut() {
        recorder.condition(id, part, outcome);
    }
    outcome
}

/// A script call of `id`'s `part` starts (run or replayed from its memo).
pub(crate) fn script(state: &mut RunState, id: NodeId, part: Part) {
    if let Some(recorder) = state.coverage.as_deref_mut() {
        recorder.script(id, part);
    }
}

/// The call that just ran became `id`'s `part`'s memo: its lines are what a replay reaches.
pub(crate) fn memo_stored(state: &mut RunState, id: NodeId, part: Part) {
    if let Some(recorder) = state.coverage.as_deref_mut() {
        let slots = recorder.call_slots.clone();
        recorder.memo_slots.insert((id, part), slots);
    }
}

/// `id`'s `part`'s memo was replayed instead of running its Lua.
pub(crate) fn memo_replayed(state: &mut RunState, id: NodeId, part: Part) {
    if let Some(recorder) = state.coverage.as_deref_mut() {
        let slots = recorder
            .memo_slots
            .get(&(id, part))
            .cloned()
            .unwrap_or_default();
        for slot in slots {
            recorder.hit_in(id, slot);
        }
    }
}

/// Whether the line hook should read the chunk of this `line` event for coverage: a script is
/// running, the line is one of its executable lines, and this call has not reached it yet.
/// (False for the repeats of a loop, and for lines of other chunks whose numbers the running
/// script does not have; [`on_line`] checks the chunk of the rest.)
pub(crate) fn wants_line(lua: &Lua, line: u32) -> bool {
    let Ok(Some(state)) = lua.try_app_data_ref::<RunState>() else {
        return false;
    };
    state.coverage.as_deref().is_some_and(|r| r.wants(line))
}

/// Called by the Lua hook on every line event while coverage (or debugging) is on.
pub(crate) fn on_line(lua: &Lua, chunk: &str, line: u32) {
    let Ok(Some(mut state)) = lua.try_app_data_mut::<RunState>() else {
        return;
    };
    if let Some(recorder) = state.coverage.as_deref_mut() {
        recorder.line(chunk, line);
    }
}

impl Runner {
    /// Turns coverage on (a recorder with every item of the program, Lua line hooks) or off.
    pub fn set_coverage(&mut self, on: bool) -> Result<(), String> {
        self.state.coverage = if on {
            let program = self.program_arc();
            Some(Box::new(Recorder::new(&program, &mut self.host)))
        } else {
            None
        };
        let lines = on || self.state.debug.is_some();
        self.host.set_line_hook(lines).map_err(|e| e.to_string())
    }

    /// The coverage so far (`None` unless [`Runner::set_coverage`] turned it on).
    pub fn coverage(&self) -> Option<Coverage> {
        self.state.coverage.as_deref().map(Recorder::coverage)
    }
}
