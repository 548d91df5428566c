//! The step function of spec §7 over one cloneable [`Snapshot`].
//!
//! ```text
//! Runner::new(program, world, parameter, options)
//!   start()  activates the root at step 0 (time 0)
//!   step()   one step: replies that arrive, then every active state, parents first:
//!            actions (in order), then ports (by priority), then its active children
//!   snapshot() / restore(snapshot)   everything a run depends on, for replay and stepping back
//! ```
//!
//! Lua scripts reach the run through natives (`setResult`, `service(…)`, …): for the call the
//! mutable [`RunState`] is moved into the Lua state's app data and taken back after.

use crate::coverage;
use crate::debug::{DebugLog, Note};
mod idle;
mod memo;
mod properties;

use crate::expr::{self, Scope};
use crate::lua::{self, Limits, LuaHost, Script};
use crate::program::{Node, NodeId, NodeKind, Program};
use crate::source::{Part, Place};
use crate::trace::{End, ErrorKind, EventKind, RunError, TraceEvent};
use crate::value::{fits, Nil, Value};
use crate::world::{EventSource, OperationSource, Outcome, Reply, StubEnd, StubSource, World};
use lf_model::model::Type;
use memo::{Access, Memo, Own, Tape};
use mlua::{Lua, MultiValue};
use std::borrow::Cow;
use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::rc::Rc;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// The wall-clock bound of a run when nothing else is said (`Options::wall_limit`).
pub const DEFAULT_WALL_LIMIT: Duration = Duration::from_secs(60);

/// The switches of spec §7.9 and the run's limits.
#[derive(Clone, Debug)]
pub struct Options {
    /// Δ, the virtual time of one step (§7.1; the core's real rate is not public).
    pub step_ms: u64,
    /// Stop (timed out) when this much virtual time has passed without a root port.
    pub max_time_ms: u64,
    pub limits: Limits,
    /// §7.9 "whether `where` is re-evaluated": `false` evaluates a child's parameter once, at
    /// activation (§7.2); `true` re-evaluates it before each step the child is evaluated in.
    pub reevaluate_where: bool,
    /// Real time one call of `start`, `step` or `run` may take (a whole `run` counts as one;
    /// see [`Runner::set_wall_clock`]); past it the run ends with a `wall-clock-limit` error.
    /// `None`: unbounded.
    pub wall_limit: Option<Duration>,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            step_ms: 1,
            max_time_ms: 600_000,
            limits: Limits::default(),
            reevaluate_where: false,
            wall_limit: Some(DEFAULT_WALL_LIMIT),
        }
    }
}

/// One node's run-time data.
#[derive(Clone, PartialEq, Debug, Default)]
pub struct Instance {
    pub active: bool,
    /// The step it was last activated in (its conditions are first evaluated one step later).
    pub activated_step: u64,
    /// Whether its `entry` ran (then its `exit` runs when it is left).
    pub entered: bool,
    pub parameter: Value,
    pub result: Value,
    /// Kept across activations (§7.2).
    pub variable: Value,
    /// The port it was left through, until the parent is deactivated or it is activated again.
    pub left_through: Option<String>,
    /// Operations called in this activation (§7.7).
    pub operations: Vec<Operation>,
    /// For a join barrier: the incoming connections taken since the parent was activated.
    pub joined: usize,
    /// For a stub: how and when it ends.
    pub stub: Option<(u64, StubEnd)>,
    /// Lua globals the state's scripts set (data only), kept like `variable`.
    pub globals: Vec<(String, Value)>,
}

/// An operation call and the world's reply.
#[derive(Clone, PartialEq, Debug)]
pub struct Operation {
    pub service: String,
    pub operation: String,
    pub request: Value,
    /// The step from which the reply is visible.
    pub reply_step: u64,
    pub reply: Reply,
}

/// Everything a run depends on besides the program and the world: cloning it and restoring
/// the clone replays the run exactly.
#[derive(Clone, PartialEq, Debug, Default)]
pub struct Snapshot {
    pub step: u64,
    pub instances: Vec<Instance>,
    /// Events read at least once (for the trace's first-read events).
    pub seen_events: BTreeSet<(String, String)>,
    /// Calls of each operation so far (for reply sequences).
    pub calls: BTreeMap<(String, String), u64>,
    pub end: Option<End>,
    /// Nodes activated so far, for tests (`activated` / `not_activated`).
    pub ever_active: BTreeSet<NodeId>,
    /// Per world property: whether its `eventually` target was reached ([`properties`]).
    pub properties_met: Vec<bool>,
    /// Events whose source is one of `[explore.events]`'s alternatives (an index into them)
    /// instead of the world's own: chosen by `lfc explore` before the run starts.
    pub event_variants: BTreeMap<(String, String), usize>,
}

/// The mutable part of a run during a step.
#[derive(Default)]
pub(crate) struct RunState {
    pub(crate) snapshot: Snapshot,
    pub(crate) events: Vec<TraceEvent>,
    pub(crate) current: Option<(NodeId, Part)>,
    /// A structured error a native raised (Lua only sees its message).
    error: Option<RunError>,
    /// What the running script reads and does, when its call may be memoised.
    tape: Option<Tape>,
    /// The debugger's log (issue 12), `None` unless debugging.
    pub(crate) debug: Option<Box<DebugLog>>,
    /// The coverage recorder (issue 22), `None` unless coverage is on.
    pub(crate) coverage: Option<Box<coverage::Recorder>>,
    /// The choice points met in this step, `None` unless `lfc explore` records them.
    choices: Option<Vec<ChoicePoint>>,
    /// What the step read of time, for idle-step skipping ([`idle`]).
    reads: idle::Reads,
}

/// Where a run could have gone otherwise (`lfc explore`): recorded when the engine takes the
/// world's nominal behaviour. The alternative is applied to the snapshot after the step, which
/// is exact because neither a reply nor a stub's end is visible in the step that made it.
#[derive(Clone, PartialEq, Debug)]
pub enum ChoicePoint {
    /// Call `call` (1-based, per operation) of `service.operation` by `node`, in step `step`.
    Operation {
        node: NodeId,
        service: String,
        operation: String,
        call: u64,
        step: u64,
        reply: Reply,
    },
    /// Stub `node` (replacing `machine`) activated in step `step`, ending as `end`.
    Stub {
        node: NodeId,
        machine: String,
        step: u64,
        end: StubEnd,
    },
}

impl RunState {
    pub(crate) fn take_error(&mut self) -> Option<RunError> {
        self.error.take()
    }
}

/// An event's name: (service, event).
pub(crate) type EventKey = (String, String);

/// What natives share with the engine (constant for a run).
struct Shared {
    program: Arc<Program>,
    world: Arc<World>,
    handlers: HashMap<String, Script>,
    /// The world's events by service and name, looked up without making strings.
    events: HashMap<String, HashMap<String, (EventKey, EventSource)>>,
    step_ms: u64,
}

pub struct Runner {
    pub(crate) host: LuaHost,
    shared: Rc<Shared>,
    pub(crate) state: RunState,
    user_parameter: Value,
    options: Options,
    /// Each state part's compiled script, so that a step builds no chunk name, and whether
    /// it may use `math.random`.
    scripts: HashMap<(NodeId, Part), (Script, bool)>,
    /// Whether script calls are memoised ([`memo`]).
    memoise: bool,
    /// The last memoisable call of each state part.
    memos: HashMap<(NodeId, Part), Memo>,
    /// Script calls replayed from a memo so far.
    memo_hits: u64,
    /// Where the wall-clock bound counts from (`None`: from each call's entry).
    wall_from: Option<Instant>,
    /// Whether `advance`/`run` skip idle steps ([`idle`]).
    skip: bool,
    /// Whether the last `advance` emitted nothing (only then is the next one a candidate).
    quiet: bool,
}

type Fail = Box<RunError>;

impl Runner {
    pub fn new(
        program: Arc<Program>,
        world: Arc<World>,
        parameter: Value,
        options: Options,
    ) -> Result<Runner, RunError> {
        let lua_error = |e: mlua::Error| RunError {
            message: format!("cannot start Lua: {e}"),
            state: program.root().path.clone(),
            place: None,
            kind: ErrorKind::Lua,
        };
        let mut host = LuaHost::new(options.limits, natives).map_err(lua_error)?;
        let mut handlers = HashMap::new();
        let sources = world
            .events
            .values()
            .filter_map(|e| match e {
                EventSource::Lua(h) => Some(h),
                _ => None,
            })
            .chain(world.operations.values().filter_map(|o| match o {
                OperationSource::Lua(h) => Some(h),
                _ => None,
            }))
            .chain(world.stubs.values().filter_map(|s| match s {
                StubSource::Lua(h) => Some(h),
                _ => None,
            }));
        for handler in sources {
            let script = host
                .compile(&handler.chunk, &handler.code)
                .map_err(lua_error)?;
            handlers.insert(handler.chunk.clone(), script);
        }
        let memoise = memo_allowed(&program, &world);
        let mut events: HashMap<String, HashMap<String, (EventKey, EventSource)>> = HashMap::new();
        for (key, source) in &world.events {
            events
                .entry(key.0.clone())
                .or_default()
                .insert(key.1.clone(), (key.clone(), source.clone()));
        }
        let skip = idle::allowed(&program, &world) && properties::allow_skipping(&world);
        let shared = Rc::new(Shared {
            program: program.clone(),
            world,
            handlers,
            events,
            step_ms: options.step_ms.max(1),
        });
        host.lua.set_app_data(shared.clone());
        let mut state = RunState {
            snapshot: Snapshot {
                instances: vec![Instance::default(); program.nodes.len()],
                ..Snapshot::default()
            },
            ..RunState::default()
        };
        properties::initial(&mut state.snapshot, &shared.world);
        Ok(Runner {
            host,
            shared,
            state,
            user_parameter: parameter,
            options,
            scripts: HashMap::new(),
            memoise,
            memos: HashMap::new(),
            memo_hits: 0,
            wall_from: None,
            skip,
            quiet: false,
        })
    }

    /// Memoised script calls ([`memo`]) are on by default (script calls where
    /// the run's scripts allow it); `false` runs every call (for
    /// tests that compare both: the traces are the same).
    pub fn set_memo(&mut self, enabled: bool) {
        self.memoise = enabled && memo_allowed(&self.shared.program, &self.shared.world);
        self.memos.clear();
    }

    /// Idle-step skipping ([`idle`]) in `advance` and `run` is on by default (where the run's
    /// scripts allow it); `false` steps every Δ (for tests that compare both: the traces are
    /// the same).
    pub fn set_skip(&mut self, enabled: bool) {
        self.skip = enabled && idle::allowed(&self.shared.program, &self.shared.world);
    }

    /// How many script calls were replayed from a memo (for tests and benches).
    pub fn memo_hits(&self) -> u64 {
        self.memo_hits
    }

    pub fn program(&self) -> &Program {
        &self.shared.program
    }

    pub(crate) fn program_arc(&self) -> Arc<Program> {
        self.shared.program.clone()
    }

    pub fn world(&self) -> &World {
        &self.shared.world
    }

    /// Records the choice points of each step (for `lfc explore`); off by default.
    pub fn record_choices(&mut self, enabled: bool) {
        self.state.choices = enabled.then(Vec::new);
    }

    /// The choice points met since the last call (empty unless recording).
    pub fn take_choice_points(&mut self) -> Vec<ChoicePoint> {
        match &mut self.state.choices {
            Some(points) => std::mem::take(points),
            None => Vec::new(),
        }
    }

    pub fn snapshot(&self) -> &Snapshot {
        &self.state.snapshot
    }

    /// Puts the run back to `snapshot` (from this runner's program and world).
    pub fn restore(&mut self, snapshot: Snapshot) {
        self.state.snapshot = snapshot;
        self.quiet = false;
    }

    /// Δ, the virtual milliseconds of one step.
    pub fn step_ms(&self) -> u64 {
        self.shared.step_ms
    }

    pub fn time_ms(&self) -> u64 {
        self.state.snapshot.step * self.shared.step_ms
    }

    pub fn end(&self) -> Option<&End> {
        self.state.snapshot.end.as_ref()
    }

    /// Where `Options::wall_limit` counts from: `Some(instant)` for every later call (an
    /// explorer bounding each explored run, or its whole search), `None` (the default) from the
    /// entry of each `start`, `step` and `run` call (a debugger's steps are bounded one by one,
    /// never by the time a user spends between them).
    pub fn set_wall_clock(&mut self, from: Option<Instant>) {
        self.wall_from = from;
    }

    fn arm_wall_clock(&self) {
        let from = self.wall_from.unwrap_or_else(Instant::now);
        self.host.set_deadline(from, self.options.wall_limit);
    }

    /// Activates the root (step 0). Returns the step's events.
    pub fn start(&mut self) -> Vec<TraceEvent> {
        self.arm_wall_clock();
        let root = Program::ROOT;
        let result = self.activate_root(root);
        self.finish_step(result)
    }

    /// Runs one step; nothing happens once the run has ended.
    pub fn step(&mut self) -> Vec<TraceEvent> {
        self.arm_wall_clock();
        self.step_armed()
    }

    /// One step like [`Runner::step`]; when it changed nothing, the clock then jumps past the
    /// steps that would change nothing either ([`idle`]), so the next call runs the next step
    /// that can. Returns the step's events (skipped steps have none). For `run`, searches and
    /// tests; the debugger uses `step`.
    pub fn advance(&mut self) -> Vec<TraceEvent> {
        self.arm_wall_clock();
        self.advance_armed()
    }

    fn advance_armed(&mut self) -> Vec<TraceEvent> {
        let candidate = self.skip && self.quiet && self.state.debug.is_none();
        let before = candidate.then(|| self.state.snapshot.clone());
        self.state.reads = idle::Reads::default();
        let events = self.step_armed();
        self.quiet = events.is_empty();
        if let Some(mut before) = before {
            let after = &self.state.snapshot;
            before.step = after.step;
            if events.is_empty() && after.end.is_none() && before == *after {
                self.skip_idle();
            }
        }
        events
    }

    fn step_armed(&mut self) -> Vec<TraceEvent> {
        if self.state.snapshot.end.is_some() {
            return Vec::new();
        }
        self.state.snapshot.step += 1;
        let result = self
            .announce_replies()
            .and_then(|()| self.visit(Program::ROOT));
        let events = self.finish_step(result);
        if self.state.snapshot.end.is_none() && self.time_ms() >= self.options.max_time_ms {
            self.state.snapshot.end = Some(End::TimedOut);
        }
        events
    }

    /// Starts (if not started) and steps until the run ends; every event goes to `sink`.
    pub fn run(&mut self, sink: &mut dyn FnMut(&TraceEvent)) -> End {
        if self.state.snapshot.step == 0 && !self.state.snapshot.instances[0].active {
            for event in self.start() {
                sink(&event);
            }
        }
        self.arm_wall_clock();
        while self.state.snapshot.end.is_none() {
            for event in self.advance_armed() {
                sink(&event);
            }
            self.check_wall_clock();
        }
        self.state.snapshot.end.clone().unwrap_or(End::TimedOut)
    }

    /// Ends the run when the wall-clock bound passed between scripts (scripts and handlers
    /// check it themselves, with their position); the error names the innermost active state.
    fn check_wall_clock(&mut self) {
        if self.state.snapshot.end.is_some() {
            return;
        }
        let Some(text) = self.host.past_deadline() else {
            return;
        };
        let innermost = (0..self.shared.program.nodes.len())
            .rev()
            .find(|&i| self.state.snapshot.instances[i].active)
            .map_or(Program::ROOT, |i| NodeId(i as u32));
        let error = RunError {
            message: format!("{text}, at {} s", crate::trace::seconds(self.time_ms())),
            state: self.node(innermost).path.clone(),
            place: None,
            kind: ErrorKind::WallClockLimit,
        };
        self.state.snapshot.end = Some(End::Error(error));
    }

    fn finish_step(&mut self, result: Result<(), Fail>) -> Vec<TraceEvent> {
        if let Err(error) = result {
            self.state.snapshot.end = Some(End::Error(*error));
        }
        self.check_properties();
        std::mem::take(&mut self.state.events)
    }

    // -----------------------------------------------------------------------------------------
    // Helpers.

    fn node(&self, id: NodeId) -> &Node {
        self.shared.program.node(id)
    }

    fn instance(&mut self, id: NodeId) -> &mut Instance {
        &mut self.state.snapshot.instances[id.index()]
    }

    fn emit(&mut self, id: NodeId, kind: EventKind) {
        coverage::event(&mut self.state, id, &kind);
        let step = self.state.snapshot.step;
        let time_ms = step * self.shared.step_ms;
        let state = self.shared.program.node(id).path.clone();
        self.state.events.push(TraceEvent {
            step,
            time_ms,
            state,
            kind,
        });
        if let Some(log) = self.state.debug.as_deref_mut() {
            log.flush(&self.state.events, &self.state.snapshot);
        }
    }

    fn error(&self, id: NodeId, part: Option<Part>, kind: ErrorKind, message: String) -> Fail {
        Box::new(RunError {
            message,
            state: self.node(id).path.clone(),
            place: part.and_then(|p| place(&self.shared.program, id, p, None)),
            kind,
        })
    }

    // -----------------------------------------------------------------------------------------
    // Activation (§7.2) and leaving (§7.4).

    fn activate_root(&mut self, root: NodeId) -> Result<(), Fail> {
        let program = self.shared.program.clone();
        let node = program.node(root);
        let mut parameter = Value::Nil;
        for default in &node.defaults {
            let value = self.eval_constant(root, default)?;
            parameter = parameter.merged(value);
        }
        let parameter = parameter.merged(self.user_parameter.clone());
        self.enter(root, parameter, true)
    }

    fn eval_constant(&mut self, id: NodeId, expr: &lf_model::model::Expr) -> Result<Value, Fail> {
        let mut scope = NoScope;
        expr::eval(expr, &mut scope)
            .map_err(|m| self.error(id, Some(Part::Where), ErrorKind::Expression, m))
    }

    /// Activates child `id` of an active state: its parameter is its `where` in the parent's
    /// scope, merged over the linked machine's defaults.
    fn activate(&mut self, id: NodeId) -> Result<(), Fail> {
        let program = self.shared.program.clone();
        let node = program.node(id);
        match &node.kind {
            NodeKind::Barrier { incoming, targets } => {
                let joined = {
                    let instance = self.instance(id);
                    instance.joined += 1;
                    instance.joined
                };
                self.state.snapshot.ever_active.insert(id);
                if *incoming <= 1 || joined >= *incoming {
                    self.instance(id).joined = 0;
                    self.emit(
                        id,
                        EventKind::Activate {
                            parameter: Value::Struct(Vec::new()),
                        },
                    );
                    for target in targets {
                        self.activate(*target)?;
                    }
                }
                Ok(())
            }
            _ => {
                let parameter = self.where_value(id)?;
                self.enter(id, parameter, false)
            }
        }
    }

    fn where_value(&mut self, id: NodeId) -> Result<Value, Fail> {
        let program = self.shared.program.clone();
        let node = program.node(id);
        let mut parameter = Value::Nil;
        for default in &node.defaults {
            let value = self.eval_constant(id, default)?;
            parameter = parameter.merged(value);
        }
        let parent = node.parent.unwrap_or(id);
        let value = self.eval_in(parent, &node.parameter).map_err(|m| {
            let mut e = self.error(id, None, ErrorKind::Expression, m);
            e.place = where_place(&self.shared.program, id);
            e
        })?;
        Ok(parameter.merged(value))
    }

    fn parameter_type(&self, id: NodeId) -> Option<&Type> {
        self.node(id).state().map(|s| &s.state.parameter_type)
    }

    fn enter(&mut self, id: NodeId, parameter: Value, is_root: bool) -> Result<(), Fail> {
        let program = self.shared.program.clone();
        let node = program.node(id);
        let step = self.state.snapshot.step;
        // Typed parameter (§7.2.4 for roots and linked machines, §7.6).
        let linked = !node.defaults.is_empty();
        if let Some(ty) = self.parameter_type(id).cloned() {
            let nil = if is_root || linked {
                Nil::Rejected
            } else {
                Nil::Allowed
            };
            if let Err(misfit) = fits(&parameter, &ty, nil) {
                let kind = if misfit.message.starts_with("is missing") {
                    ErrorKind::IncompleteParameter
                } else {
                    ErrorKind::TypeMismatch
                };
                let what = if misfit.message.starts_with("is missing") {
                    "incomplete parameter: "
                } else {
                    "parameter "
                };
                let mut e = self.error(
                    id,
                    None,
                    kind,
                    format!("{what}`{}{}` {}", node.name, misfit.path, misfit.message),
                );
                e.place = where_place(&self.shared.program, id);
                return Err(e);
            }
        }
        {
            let instance = self.instance(id);
            instance.active = true;
            instance.activated_step = step;
            instance.entered = false;
            instance.parameter = parameter.clone();
            instance.result = Value::Nil;
            instance.left_through = None;
            instance.operations.clear();
            instance.stub = None;
        }
        self.state.snapshot.ever_active.insert(id);
        self.emit(
            id,
            EventKind::Activate {
                parameter: parameter.clone(),
            },
        );
        match &node.kind {
            NodeKind::Missing { machine } => {
                let mut e = self.error(
                    id,
                    None,
                    ErrorKind::Undefined,
                    format!(
                        "machine `{machine}` (linked by `{}`) is not available and the world has no stub for it",
                        node.name
                    ),
                );
                e.place = where_place(&self.shared.program, id);
                Err(e)
            }
            NodeKind::Stub { machine } => {
                let end = self.stub_end(id, machine, &parameter)?;
                let at = arrival_step(step, end.after_ms, self.shared.step_ms);
                if let Some(points) = &mut self.state.choices {
                    points.push(ChoicePoint::Stub {
                        node: id,
                        machine: machine.clone(),
                        step,
                        end: end.clone(),
                    });
                }
                self.instance(id).stub = Some((at, end));
                Ok(())
            }
            NodeKind::Barrier { .. } => Ok(()),
            NodeKind::State(state) => {
                // The children start afresh (§7.4: their ports and results are forgotten).
                for child in &state.children {
                    let instance = self.instance(*child);
                    instance.active = false;
                    instance.left_through = None;
                    instance.result = Value::Nil;
                    instance.joined = 0;
                }
                if let Some(entry) = &state.state.entry {
                    self.run_script(id, Part::Entry, entry)?;
                }
                // Entered: from now on leaving it runs its `exit` (§7.4).
                self.instance(id).entered = true;
                if let Some(first) = state.first {
                    self.activate(first)?;
                }
                Ok(())
            }
        }
    }

    fn stub_end(&mut self, id: NodeId, machine: &str, parameter: &Value) -> Result<StubEnd, Fail> {
        let Some(source) = self.shared.world.stubs.get(machine).cloned() else {
            return Err(self.error(
                id,
                None,
                ErrorKind::Undefined,
                format!("the world has no stub for `{machine}`"),
            ));
        };
        match source {
            StubSource::Fixed(end) => Ok(end),
            StubSource::Lua(handler) => {
                let t = Value::Number(self.time_ms() as f64 / 1000.0);
                let value = self.handler(
                    &handler.chunk,
                    &[("parameter", parameter.clone()), ("t", t)],
                );
                let value = value.map_err(|m| {
                    let kind = limit_kind(&m).unwrap_or(ErrorKind::Lua);
                    self.error(id, None, kind, m)
                })?;
                let port = match value.field("port") {
                    Some(Value::String(p)) => p.clone(),
                    _ => {
                        return Err(self.error(
                            id,
                            None,
                            ErrorKind::TypeMismatch,
                            format!(
                                "the stub `{machine}` returned {value}; it must return a table with `port` (a string), `after` (seconds) and `result`"
                            ),
                        ))
                    }
                };
                let after = match value.field("after") {
                    None => 0.0,
                    Some(Value::Number(n)) if *n >= 0.0 && n.is_finite() => *n,
                    Some(other) => {
                        return Err(self.error(
                            id,
                            None,
                            ErrorKind::TypeMismatch,
                            format!(
                            "the stub `{machine}` returned `after = {other}`; seconds ≥ 0 expected"
                        ),
                        ))
                    }
                };
                Ok(StubEnd {
                    port,
                    after_ms: (after * 1000.0).round() as u64,
                    result: value.field("result").cloned().unwrap_or(Value::Nil),
                })
            }
        }
    }

    fn handler(&self, chunk: &str, inputs: &[(&str, Value)]) -> Result<Value, String> {
        let script = self
            .shared
            .handlers
            .get(chunk)
            .ok_or_else(|| format!("internal: handler {chunk} not compiled"))?;
        self.host
            .run_handler(script, inputs)
            .map_err(|e| format!("world handler: {}", lua::root_message(&e)))
    }

    /// Deactivates the active descendants of `id`, innermost first, running their exits.
    fn preempt_children(&mut self, id: NodeId) -> Result<(), Fail> {
        let Some(state) = self.node(id).state() else {
            return Ok(());
        };
        for child in state.children.clone().into_iter().rev() {
            if self.state.snapshot.instances[child.index()].active {
                self.preempt_children(child)?;
                self.deactivate(child)?;
                self.emit(child, EventKind::Exit { port: None });
            }
        }
        Ok(())
    }

    /// Marks `id` inactive and runs its `exit` if its `entry` ran.
    fn deactivate(&mut self, id: NodeId) -> Result<(), Fail> {
        let entered = self.instance(id).entered;
        self.instance(id).active = false;
        if let Some(exit) = self.node(id).state().and_then(|s| s.state.exit.clone()) {
            if entered {
                self.run_script(id, Part::Exit, &exit)?;
            }
        }
        Ok(())
    }

    /// Port `port` of `id` fired (§7.4).
    fn leave(&mut self, id: NodeId, port: &str) -> Result<(), Fail> {
        self.preempt_children(id)?;
        self.deactivate(id)?;
        self.instance(id).left_through = Some(port.to_string());
        self.emit(
            id,
            EventKind::Exit {
                port: Some(port.to_string()),
            },
        );
        let Some(parent) = self.node(id).parent else {
            let result = self.instance(id).result.clone();
            self.state.snapshot.end = Some(End::Port {
                port: port.to_string(),
                result,
            });
            return Ok(());
        };
        let destination = self.node(parent).state().and_then(|s| {
            s.connections
                .iter()
                .find(|(source, p, _)| *source == id && p.as_deref() == Some(port))
                .map(|c| c.2)
        });
        if let Some(destination) = destination {
            self.activate(destination)?;
        }
        Ok(())
    }

    // -----------------------------------------------------------------------------------------
    // One step (§7.3).

    fn announce_replies(&mut self) -> Result<(), Fail> {
        let step = self.state.snapshot.step;
        let mut arrived = Vec::new();
        for (i, instance) in self.state.snapshot.instances.iter().enumerate() {
            if !instance.active {
                continue;
            }
            for operation in &instance.operations {
                if operation.reply_step == step {
                    arrived.push((NodeId(i as u32), operation.clone()));
                }
            }
        }
        for (id, operation) in arrived {
            self.emit(
                id,
                EventKind::Reply {
                    service: operation.service,
                    operation: operation.operation,
                    status: operation.reply.outcome.status().to_string(),
                    value: operation.reply.outcome.value().clone(),
                },
            );
        }
        Ok(())
    }

    fn visit(&mut self, id: NodeId) -> Result<(), Fail> {
        let step = self.state.snapshot.step;
        {
            let instance = &self.state.snapshot.instances[id.index()];
            if !instance.active || instance.activated_step >= step {
                return Ok(());
            }
        }
        let program = self.shared.program.clone();
        let node = program.node(id);
        match &node.kind {
            NodeKind::Stub { .. } => {
                if let Some((at, end)) = self.instance(id).stub.clone() {
                    if step >= at {
                        self.instance(id).result = end.result.clone();
                        if !end.result.is_nil() {
                            self.emit(
                                id,
                                EventKind::Result {
                                    value: end.result.clone(),
                                },
                            );
                        }
                        self.leave(id, &end.port)?;
                    }
                }
                Ok(())
            }
            NodeKind::Barrier { .. } | NodeKind::Missing { .. } => Ok(()),
            NodeKind::State(state) => {
                if self.options.reevaluate_where && node.parent.is_some() {
                    let parameter = self.where_value(id)?;
                    self.instance(id).parameter = parameter;
                }
                for (i, action) in state.state.actions.iter().enumerate() {
                    let holds = self.condition(id, Part::ActionCondition(i), &action.condition)?;
                    if holds {
                        self.run_script(id, Part::Action(i), &action.function)?;
                    }
                }
                let mut ports: Vec<(usize, &lf_model::model::Port)> =
                    state.state.ports.iter().enumerate().collect();
                ports.sort_by_key(|(_, p)| p.priority);
                for (i, port) in ports {
                    if self.condition(id, Part::Port(i), &port.condition)? {
                        return self.leave(id, &port.name);
                    }
                }
                for child in &state.children {
                    self.visit(*child)?;
                    if self.state.snapshot.end.is_some() {
                        break;
                    }
                }
                Ok(())
            }
        }
    }

    fn condition(
        &mut self,
        id: NodeId,
        part: Part,
        expr: &lf_model::model::Expr,
    ) -> Result<bool, Fail> {
        match self.eval_in(id, expr) {
            Ok(value) => Ok(coverage::condition(
                &mut self.state,
                id,
                part,
                value.truthy(),
            )),
            Err(message) => Err(self.located(id, part, message)),
        }
    }

    /// A structured error from a native wins over the message it produced.
    fn located(&mut self, id: NodeId, part: Part, message: String) -> Fail {
        if let Some(error) = self.state.error.take() {
            return Box::new(error);
        }
        let kind = classify(&message);
        Box::new(RunError {
            message,
            state: self.node(id).path.clone(),
            place: place(&self.shared.program, id, part, None),
            kind,
        })
    }

    pub(crate) fn eval_in(
        &mut self,
        id: NodeId,
        expr: &lf_model::model::Expr,
    ) -> Result<Value, String> {
        let host = &self.host;
        let shared = &self.shared;
        let handler =
            |chunk: &str, inputs: &[(&str, Value)]| world_handler(host, shared, chunk, inputs);
        let mut scope = EngineScope {
            shared,
            state: &mut self.state,
            node: id,
            handler: &handler,
        };
        expr::eval(expr, &mut scope)
    }

    // -----------------------------------------------------------------------------------------
    // Scripts.

    /// Replays the memoised call of `id`'s `part` when its inputs are unchanged ([`memo`]).
    fn replay_memo(&mut self, id: NodeId, part: Part) -> bool {
        let Some(memo) = self.memos.get(&(id, part)) else {
            return false;
        };
        let (host, shared) = (&self.host, &*self.shared);
        let snapshot = &self.state.snapshot;
        let handler =
            |chunk: &str, inputs: &[(&str, Value)]| world_handler(host, shared, chunk, inputs);
        let mut same_event = |key: &EventKey, value: &Value| {
            event_value(shared, snapshot, &key.0, &key.1, &handler)
                .is_ok_and(|(_, now)| *now == *value)
        };
        if !memo::unchanged(memo, shared, &self.state, id, &mut same_event) {
            return false;
        }
        for access in &memo.accesses {
            match access {
                Access::Event { key, value } => {
                    let snapshot = &self.state.snapshot;
                    self.state.reads.event(shared, snapshot, key, value)
                }
                Access::Time { .. } => self.state.reads.clock = true,
                _ => {}
            }
        }
        memo::replay(memo, shared, &mut self.state, id);
        self.memo_hits += 1;
        true
    }

    fn run_script(&mut self, id: NodeId, part: Part, code: &str) -> Result<(), Fail> {
        let program = self.shared.program.clone();
        let node = program.node(id);
        let compiled = match self.scripts.get(&(id, part)) {
            Some((script, random)) => Ok((script.clone(), *random, false)),
            None => {
                let chunk = chunk_name(&program, id, part);
                self.host
                    .compile(&chunk, code)
                    .map(|script| (script, lua::may_be_random(code), true))
            }
        };
        let (script, random) = match compiled {
            Ok((script, random, new)) => {
                if new {
                    self.scripts.insert((id, part), (script.clone(), random));
                }
                (script, random)
            }
            Err(e) => {
                let message = lua::root_message(&e);
                let (line, text) = lua::split_position(&message);
                return Err(Box::new(RunError {
                    message: format!("Lua: {text}"),
                    state: node.path.clone(),
                    place: place(&self.shared.program, id, part, line),
                    kind: ErrorKind::Lua,
                }));
            }
        };
        coverage::script(&mut self.state, id, part);
        if let Some(log) = self.state.debug.as_deref_mut() {
            log.chunk = Some(chunk_name(&program, id, part));
            let note = Note::Script { node: id, part };
            log.note(note, &self.state.events, &self.state.snapshot);
        }
        let memoise = self.memoise && !random && self.state.debug.is_none();
        if memoise && self.replay_memo(id, part) {
            coverage::memo_replayed(&mut self.state, id, part);
            return Ok(());
        }
        let instance = &self.state.snapshot.instances[id.index()];
        let inputs = memoise.then(|| {
            (
                instance.parameter.clone(),
                instance.result.clone(),
                instance.variable.clone(),
                instance.globals.clone(),
            )
        });
        let args = self.host.script_args(
            &instance.parameter,
            &instance.result,
            &instance.variable,
            &instance.globals,
        );
        self.state.current = Some((id, part));
        self.state.tape = memoise.then(Tape::default);
        self.host.lua.set_app_data(std::mem::take(&mut self.state));
        let outcome = args.and_then(|args| self.host.run_script(&script, args));
        if let Some(state) = self.host.lua.remove_app_data::<RunState>() {
            self.state = state;
        }
        self.state.current = None;
        let tape = self.state.tape.take();
        if let Some(log) = self.state.debug.as_deref_mut() {
            log.chunk = None;
        }
        match outcome {
            Ok(globals) => {
                if let (Some(tape), Some((parameter, result, variable, before))) = (tape, inputs) {
                    if !tape.spoiled {
                        let memo = Memo {
                            parameter,
                            result,
                            variable,
                            globals: before,
                            accesses: tape.accesses,
                            globals_after: globals.clone(),
                        };
                        self.memos.insert((id, part), memo);
                        coverage::memo_stored(&mut self.state, id, part);
                    }
                }
                self.instance(id).globals = globals;
                Ok(())
            }
            Err(e) => {
                if let Some(error) = self.state.error.take() {
                    return Err(Box::new(error));
                }
                let memory = matches!(&e, mlua::Error::MemoryError(_))
                    || matches!(&e, mlua::Error::CallbackError { cause, .. } if matches!(**cause, mlua::Error::MemoryError(_)));
                let message = lua::root_message(&e);
                let (line, text) = lua::split_position(&message);
                // Lua's own allocation failures inside the C library (`luaL_Buffer`) are
                // plain messages.
                let memory = memory || text.contains("not enough memory");
                let kind = if memory {
                    ErrorKind::MemoryLimit
                } else if let Some(kind) = limit_kind(text) {
                    kind
                } else {
                    match classify(text) {
                        ErrorKind::Expression => ErrorKind::Lua,
                        other => other,
                    }
                };
                Err(Box::new(RunError {
                    message: format!("Lua: {text}"),
                    state: node.path.clone(),
                    place: place(&self.shared.program, id, part, line),
                    kind,
                }))
            }
        }
    }
}

/// The first step at or after `step` + `delay_ms` and after `step`: when a reply made or a stub
/// activated in `step` is seen.
pub(crate) fn arrival_step(step: u64, delay_ms: u64, step_ms: u64) -> u64 {
    step + delay_ms.div_ceil(step_ms.max(1)).max(1)
}

/// Runs the world's Lua handler `chunk` (outside scripts: events read by conditions).
fn world_handler(
    host: &LuaHost,
    shared: &Shared,
    chunk: &str,
    inputs: &[(&str, Value)],
) -> Result<Value, String> {
    let script = shared
        .handlers
        .get(chunk)
        .ok_or_else(|| format!("internal: handler {chunk} not compiled"))?;
    host.run_handler(script, inputs)
        .map_err(|e| format!("world handler: {}", lua::root_message(&e)))
}

/// Whether the run's scripts and world handlers allow memoised script calls ([`memo`]).
fn memo_allowed(program: &Program, world: &World) -> bool {
    memo::allowed(lua_sources(program, world))
}

/// The text of every Lua chunk a run may execute: the states' entry, exit and action scripts,
/// then the world's event, operation and stub handlers (read by the memo's and idle skipping's
/// word scans).
pub(crate) fn lua_sources<'a>(
    program: &'a Program,
    world: &'a World,
) -> impl Iterator<Item = &'a str> + 'a {
    let scripts = program.nodes.iter().filter_map(Node::state).flat_map(|s| {
        let state = &s.state;
        (state.entry.iter().chain(state.exit.iter()))
            .map(String::as_str)
            .chain(state.actions.iter().map(|a| a.function.as_str()))
    });
    let events = world.events.values().filter_map(|e| match e {
        EventSource::Lua(h) => Some(h.code.as_str()),
        _ => None,
    });
    let operations = world.operations.values().filter_map(|o| match o {
        OperationSource::Lua(h) => Some(h.code.as_str()),
        _ => None,
    });
    let stubs = world.stubs.values().filter_map(|s| match s {
        StubSource::Lua(h) => Some(h.code.as_str()),
        _ => None,
    });
    scripts.chain(events).chain(operations).chain(stubs)
}

/// The kind of an error the world gave a script's native (an event read, an operation call or
/// field): an undefined entry, a value that does not fit its descriptor, or else a Lua error.
fn world_error_kind(message: &str) -> ErrorKind {
    if let Some(kind) = limit_kind(message) {
        kind
    } else if message.contains("does not define") {
        ErrorKind::Undefined
    } else if message.contains("its descriptor") || message.contains("has descriptors") {
        ErrorKind::TypeMismatch
    } else {
        ErrorKind::Lua
    }
}

/// The limit a message reports (a script's or a world handler's), if any.
fn limit_kind(message: &str) -> Option<ErrorKind> {
    if message.contains(lua::INSTRUCTION_LIMIT) {
        Some(ErrorKind::InstructionLimit)
    } else if message.contains(lua::WALL_CLOCK_LIMIT) {
        Some(ErrorKind::WallClockLimit)
    } else {
        None
    }
}

fn classify(message: &str) -> ErrorKind {
    if let Some(kind) = limit_kind(message) {
        kind
    } else if message.contains("read-only")
        || message.contains("reserved")
        || message.contains("cannot be assigned")
    {
        ErrorKind::Forbidden
    } else if message.contains("does not define") {
        ErrorKind::Undefined
    } else if message.contains("its descriptor") || message.contains("has descriptors") {
        ErrorKind::TypeMismatch
    } else {
        ErrorKind::Expression
    }
}

/// The chunk name of node `id`'s script `part` (`=machine.path.entry`), as errors show it.
pub(crate) fn chunk_name(program: &Program, id: NodeId, part: Part) -> String {
    let node = program.node(id);
    let machine = &program.machines[node.machine].name;
    format!(
        "={}.{}",
        dotted_local(machine, &node.local_path),
        part.label()
    )
}

/// `machine` + the node's path inside it, without repeating the machine name.
pub(crate) fn dotted_local(machine: &str, local_path: &str) -> String {
    if local_path == machine || local_path.starts_with(&format!("{machine}.")) {
        local_path.to_string()
    } else {
        format!("{machine}.{local_path}")
    }
}

/// Where part `part` of node `id` is written.
pub(crate) fn place(
    program: &Program,
    id: NodeId,
    part: Part,
    lua_line: Option<u32>,
) -> Option<Place> {
    let node = program.node(id);
    let machine = program.machines.get(node.machine)?;
    if part == Part::Where {
        return where_place(program, id);
    }
    match &machine.source {
        Some(map) => map
            .locate(&node.local_path, part, lua_line)
            .map(Place::Source),
        None => Some(Place::Compiled {
            machine: machine.name.clone(),
            part: format!(
                "{}.{}",
                dotted_local(&machine.name, &node.local_path),
                part.label()
            ),
            line: lua_line,
        }),
    }
}

/// Where node `id`'s `where` is written (in its parent's machine).
fn where_place(program: &Program, id: NodeId) -> Option<Place> {
    let node = program.node(id);
    let (machine, parent_path) = node.where_machine.as_ref()?;
    let machine = program.machines.get(*machine)?;
    let child_path = format!("{parent_path}.{}", node.name);
    match &machine.source {
        Some(map) => map
            .locate(&child_path, Part::Where, None)
            .map(Place::Source),
        None => Some(Place::Compiled {
            machine: machine.name.clone(),
            part: format!("{}.where", dotted_local(&machine.name, &child_path)),
            line: None,
        }),
    }
}

/// Root `where` values are constants.
struct NoScope;

impl Scope for NoScope {
    fn parameter(&mut self) -> Result<Value, String> {
        Err("a root `where` holds constants only".into())
    }
    fn result(&mut self) -> Result<Value, String> {
        self.parameter()
    }
    fn variable(&mut self) -> Result<Value, String> {
        self.parameter()
    }
    fn child_port(&mut self, _: &str, _: &str) -> Result<bool, String> {
        Err("a root `where` holds constants only".into())
    }
    fn child_result(&mut self, _: &str) -> Result<Value, String> {
        self.parameter()
    }
    fn event(&mut self, _: &str, _: &str) -> Result<Value, String> {
        self.parameter()
    }
    fn operation_field(&mut self, _: &str, _: &str, _: &str) -> Result<Value, String> {
        self.parameter()
    }
}

type HandlerFn<'a> = &'a dyn Fn(&str, &[(&str, Value)]) -> Result<Value, String>;

/// The scope of a state for conditions and `where` values.
struct EngineScope<'a> {
    shared: &'a Shared,
    state: &'a mut RunState,
    node: NodeId,
    handler: HandlerFn<'a>,
}

impl EngineScope<'_> {
    /// Records a read for a memoised condition.
    fn record(&mut self, access: impl FnOnce() -> Access) {
        if let Some(tape) = &mut self.state.tape {
            tape.push(access());
        }
    }

    fn own(&mut self, data: Own) -> Result<Value, String> {
        let instance = &self.state.snapshot.instances[self.node.index()];
        let value = match data {
            Own::Parameter => &instance.parameter,
            Own::Result => &instance.result,
            Own::Variable => &instance.variable,
        }
        .clone();
        self.record(|| Access::Own {
            data,
            value: value.clone(),
        });
        Ok(value)
    }
}

impl Scope for EngineScope<'_> {
    fn parameter(&mut self) -> Result<Value, String> {
        self.own(Own::Parameter)
    }
    fn result(&mut self) -> Result<Value, String> {
        self.own(Own::Result)
    }
    fn variable(&mut self) -> Result<Value, String> {
        self.own(Own::Variable)
    }
    fn child_port(&mut self, child: &str, port: &str) -> Result<bool, String> {
        let id = child_of(&self.shared.program, self.node, child)?;
        let instance = &self.state.snapshot.instances[id.index()];
        let value = !instance.active && instance.left_through.as_deref() == Some(port);
        self.record(|| Access::ChildPort {
            child: id,
            port: port.to_string(),
            value,
        });
        Ok(value)
    }
    fn child_result(&mut self, child: &str) -> Result<Value, String> {
        let id = child_of(&self.shared.program, self.node, child)?;
        let value = self.state.snapshot.instances[id.index()].result.clone();
        self.record(|| Access::ChildResult {
            child: id,
            value: value.clone(),
        });
        Ok(value)
    }
    fn event(&mut self, service: &str, event: &str) -> Result<Value, String> {
        let handler = self.handler;
        read_event(self.shared, self.state, self.node, service, event, handler)
    }
    fn operation_field(
        &mut self,
        service: &str,
        operation: &str,
        field: &str,
    ) -> Result<Value, String> {
        operation_field(
            self.shared,
            self.state,
            self.node,
            service,
            operation,
            field,
        )
    }
}

fn child_of(program: &Program, parent: NodeId, name: &str) -> Result<NodeId, String> {
    program
        .child(parent, name)
        .ok_or_else(|| format!("`{}` has no child `{name}`", program.node(parent).name))
}

fn read_event(
    shared: &Shared,
    state: &mut RunState,
    node: NodeId,
    service: &str,
    event: &str,
    handler: HandlerFn<'_>,
) -> Result<Value, String> {
    let (key, value) = event_value(shared, &state.snapshot, service, event, handler)?;
    state.reads.event(shared, &state.snapshot, key, &value);
    emit_event_read(shared, state, node, key, &value);
    if let Some(tape) = &mut state.tape {
        tape.push(Access::Event {
            key: key.clone(),
            value: value.clone().into_owned(),
        });
    }
    Ok(value.into_owned())
}

/// The value of `service`'s `event` at `step` (checked against its descriptor), and its key;
/// nothing is recorded.
fn event_value<'s>(
    shared: &'s Shared,
    snapshot: &Snapshot,
    service: &str,
    event: &str,
    handler: HandlerFn<'_>,
) -> Result<(&'s EventKey, Cow<'s, Value>), String> {
    let Some((key, source)) = shared.events.get(service).and_then(|e| e.get(event)) else {
        return Err(format!(
            "the world does not define event `{event}` of service `{service}`"
        ));
    };
    let source = event_source(shared, snapshot, key, source);
    let time_ms = snapshot.step * shared.step_ms;
    let value = match source {
        EventSource::Constant(value) => Cow::Borrowed(value),
        EventSource::Timeline(points) => points
            .iter()
            .rev()
            .find(|(t, _)| *t <= time_ms)
            .map_or(Cow::Owned(Value::Nil), |(_, v)| Cow::Borrowed(v)),
        EventSource::Lua(h) => Cow::Owned(handler(
            &h.chunk,
            &[("t", Value::Number(time_ms as f64 / 1000.0))],
        )?),
    };
    // `nil` is "no value yet" (before a timeline's first point), not a message to check.
    if let Some(descriptors) = shared.world.descriptors.get(service) {
        if !value.is_nil() {
            let Some(d) = descriptors.event(event) else {
                return Err(format!(
                    "service `{service}` has descriptors but none for event `{event}` (no `{event}.ev`)"
                ));
            };
            against_descriptor(
                &format!("event `{event}` of service `{service}`"),
                event,
                &value,
                &d.ty,
                &d.file,
            )?;
        }
    }
    Ok((key, value))
}

/// The source of event `key` in this run: an `[explore.events]` alternative when the explorer
/// chose one, else the world's own.
fn event_source<'s>(
    shared: &'s Shared,
    snapshot: &Snapshot,
    key: &EventKey,
    own: &'s EventSource,
) -> &'s EventSource {
    snapshot
        .event_variants
        .get(key)
        .and_then(|i| shared.world.explore.events.get(key)?.get(*i))
        .unwrap_or(own)
}

/// The trace's event for the first read of an event in the run.
fn emit_event_read(
    shared: &Shared,
    state: &mut RunState,
    node: NodeId,
    key: &EventKey,
    value: &Value,
) {
    if state.snapshot.seen_events.contains(key) {
        return;
    }
    state.snapshot.seen_events.insert(key.clone());
    let step = state.snapshot.step;
    state.events.push(TraceEvent {
        step,
        time_ms: step * shared.step_ms,
        state: shared.program.node(node).path.clone(),
        kind: EventKind::Event {
            service: key.0.clone(),
            event: key.1.clone(),
            value: value.clone(),
        },
    });
}

fn operation_field(
    shared: &Shared,
    state: &RunState,
    node: NodeId,
    service: &str,
    operation: &str,
    field: &str,
) -> Result<Value, String> {
    if !shared
        .world
        .operations
        .contains_key(&(service.to_string(), operation.to_string()))
    {
        return Err(format!(
            "the world does not define operation `{operation}` of service `{service}`"
        ));
    }
    let instance = &state.snapshot.instances[node.index()];
    let call = instance
        .operations
        .iter()
        .find(|o| o.service == service && o.operation == operation);
    let Some(call) = call.filter(|c| state.snapshot.step >= c.reply_step) else {
        return Ok(Value::Nil);
    };
    Ok(match (field, &call.reply.outcome) {
        ("status", outcome) => Value::String(outcome.status().to_string()),
        ("result", Outcome::Success(v)) | ("error", Outcome::Error(v)) => v.clone(),
        ("result", _) | ("error", _) => Value::Nil,
        ("call", _) => Value::Nil,
        (other, _) => {
            return Err(format!(
                "operations have `status`, `result` and `error`, not `{other}`"
            ))
        }
    })
}

// ---------------------------------------------------------------------------------------------
// Natives: the Rust side of the Lua globals.

fn natives(lua: &Lua) -> mlua::Result<Vec<(&'static str, mlua::Function)>> {
    Ok(vec![
        (
            "set_result",
            lua.create_function(|lua, value: mlua::Value| set_data(lua, value, true))?,
        ),
        (
            "set_variable",
            lua.create_function(|lua, value: mlua::Value| set_data(lua, value, false))?,
        ),
        ("child_result", lua.create_function(native_child_result)?),
        ("child_port", lua.create_function(native_child_port)?),
        ("event", lua.create_function(native_event)?),
        ("call", lua.create_function(native_call)?),
        (
            "operation_field",
            lua.create_function(native_operation_field)?,
        ),
        (
            "print",
            lua.create_function(|lua, args: MultiValue| print(lua, lua::print_text(&args)))?,
        ),
        (
            "printf",
            lua.create_function(|lua, args: MultiValue| print(lua, lua::printf_text(&args)))?,
        ),
        (
            "time",
            lua.create_function(|lua, ()| Ok(clock_ms(lua)? / 1000))?,
        ),
        (
            "clock",
            lua.create_function(|lua, ()| Ok(clock_ms(lua)? as f64 / 1000.0))?,
        ),
    ])
}

fn shared(lua: &Lua) -> mlua::Result<Rc<Shared>> {
    lua.app_data_ref::<Rc<Shared>>()
        .map(|s| s.clone())
        .ok_or_else(|| mlua::Error::RuntimeError("internal: no run".into()))
}

/// Runs `f` on the run's state; in world handlers (no state) it is an error.
fn with_state<R>(
    lua: &Lua,
    what: &str,
    f: impl FnOnce(&Shared, &mut RunState, NodeId, Part) -> Result<R, (ErrorKind, String)>,
) -> mlua::Result<R> {
    let shared = shared(lua)?;
    let mut state = match lua.try_app_data_mut::<RunState>() {
        Ok(Some(state)) => state,
        _ => {
            return Err(mlua::Error::RuntimeError(format!(
                "{what} is not available in world handlers"
            )))
        }
    };
    let Some((node, part)) = state.current else {
        return Err(mlua::Error::RuntimeError(format!(
            "{what} outside a script"
        )));
    };
    match f(&shared, &mut state, node, part) {
        Ok(value) => Ok(value),
        Err((kind, message)) => {
            if let Some(tape) = &mut state.tape {
                tape.spoil();
            }
            let line = lua::script_position(lua).map(|(_, line)| line);
            let message = match kind {
                ErrorKind::Lua | ErrorKind::Expression => format!("Lua: {message}"),
                _ => message,
            };
            state.error = Some(RunError {
                message: message.clone(),
                state: shared.program.node(node).path.clone(),
                place: place(&shared.program, node, part, line),
                kind,
            });
            Err(mlua::Error::RuntimeError(message))
        }
    }
}

fn now_ms(lua: &Lua) -> mlua::Result<u64> {
    let shared = shared(lua)?;
    let step = match lua.try_app_data_ref::<RunState>() {
        Ok(Some(state)) => state.snapshot.step,
        _ => 0,
    };
    Ok(step * shared.step_ms)
}

/// The virtual time for `os.time`/`os.clock`: an input of the running script.
fn clock_ms(lua: &Lua) -> mlua::Result<u64> {
    let ms = now_ms(lua)?;
    if let Ok(Some(mut state)) = lua.try_app_data_mut::<RunState>() {
        state.reads.clock = true;
        if let Some(tape) = &mut state.tape {
            tape.push(Access::Time { ms });
        }
    }
    Ok(ms)
}

/// Marks the running script's call as not memoisable.
fn spoil_tape(lua: &Lua) {
    if let Ok(Some(mut state)) = lua.try_app_data_mut::<RunState>() {
        if let Some(tape) = &mut state.tape {
            tape.spoil();
        }
    }
}

/// Sets `node`'s result; a change is a trace event.
fn store_result(shared: &Shared, state: &mut RunState, node: NodeId, value: Value) {
    let instance = &mut state.snapshot.instances[node.index()];
    if instance.result == value {
        return;
    }
    instance.result = value.clone();
    let step = state.snapshot.step;
    state.events.push(TraceEvent {
        step,
        time_ms: step * shared.step_ms,
        state: shared.program.node(node).path.clone(),
        kind: EventKind::Result { value },
    });
}

fn push_print(shared: &Shared, state: &mut RunState, node: NodeId, text: String) {
    let step = state.snapshot.step;
    state.events.push(TraceEvent {
        step,
        time_ms: step * shared.step_ms,
        state: shared.program.node(node).path.clone(),
        kind: EventKind::Print { text },
    });
}

fn set_data(lua: &Lua, value: mlua::Value, is_result: bool) -> mlua::Result<()> {
    let name = if is_result {
        "setResult"
    } else {
        "setVariable"
    };
    with_state(lua, name, |shared, state, node, _| {
        let value = lua::from_lua(&value).map_err(|m| {
            (
                ErrorKind::TypeMismatch,
                format!("{name}: {m} is not a value"),
            )
        })?;
        let program = &shared.program;
        let declared = program.node(node).state().map(|s| {
            if is_result {
                &s.state.result_type
            } else {
                &s.state.variable_type
            }
        });
        if let Some(ty) = declared {
            if let Err(misfit) = fits(&value, ty, Nil::Allowed) {
                let what = if is_result { "result" } else { "variable" };
                return Err((
                    ErrorKind::TypeMismatch,
                    format!(
                        "{name}: `{}.{what}{}` {} (resultType {})",
                        program.node(node).name,
                        misfit.path,
                        misfit.message,
                        crate::value::type_name(ty)
                    ),
                ));
            }
        }
        if let Some(tape) = &mut state.tape {
            tape.push(if is_result {
                Access::SetResult(value.clone())
            } else {
                Access::SetVariable(value.clone())
            });
        }
        if is_result {
            store_result(shared, state, node, value);
        } else {
            state.snapshot.instances[node.index()].variable = value;
        }
        Ok(())
    })
}

fn native_child_result(lua: &Lua, name: String) -> mlua::Result<mlua::Value> {
    let value = with_state(lua, "child", |shared, state, node, _| {
        let id = child_of(&shared.program, node, &name).map_err(|m| (ErrorKind::Undefined, m))?;
        let value = state.snapshot.instances[id.index()].result.clone();
        if let Some(tape) = &mut state.tape {
            tape.push(Access::ChildResult {
                child: id,
                value: value.clone(),
            });
        }
        Ok(value)
    })?;
    lua::to_lua(lua, &value)
}

fn native_child_port(lua: &Lua, (name, port): (String, String)) -> mlua::Result<bool> {
    with_state(lua, "child", |shared, state, node, _| {
        let id = child_of(&shared.program, node, &name).map_err(|m| (ErrorKind::Undefined, m))?;
        let instance = &state.snapshot.instances[id.index()];
        let value = !instance.active && instance.left_through.as_deref() == Some(port.as_str());
        if let Some(tape) = &mut state.tape {
            tape.push(Access::ChildPort {
                child: id,
                port: port.clone(),
                value,
            });
        }
        Ok(value)
    })
}

fn native_event(lua: &Lua, (service, event): (String, String)) -> mlua::Result<mlua::Value> {
    // A Lua handler runs outside the state's borrow.
    let shared = shared(lua)?;
    let key = (service, event);
    let computed = match shared.world.events.get(&key) {
        Some(EventSource::Lua(h)) => {
            let t = Value::Number(now_ms(lua)? as f64 / 1000.0);
            let script = shared
                .handlers
                .get(&h.chunk)
                .ok_or_else(|| mlua::Error::RuntimeError("internal: handler".into()))?;
            Some(run_handler_nested(lua, script, &[("t", t)]))
        }
        _ => None,
    };
    let value = with_state(lua, "service", |shared, state, node, _| {
        let handler = |_: &str, _: &[(&str, Value)]| -> Result<Value, String> {
            match &computed {
                Some(Ok(v)) => Ok(v.clone()),
                Some(Err(m)) => Err(m.clone()),
                None => Err("internal: no handler value".into()),
            }
        };
        read_event(shared, state, node, &key.0, &key.1, &handler)
            .map_err(|m| (world_error_kind(&m), m))
    })?;
    lua::to_lua(lua, &value)
}

/// A world handler called from inside a script's native.
fn run_handler_nested(
    lua: &Lua,
    script: &Script,
    inputs: &[(&str, Value)],
) -> Result<Value, String> {
    let run: mlua::Function = lua
        .named_registry_value("lf_run_handler")
        .map_err(|e| e.to_string())?;
    let table = lua.create_table().map_err(|e| e.to_string())?;
    for (name, value) in inputs {
        table
            .raw_set(*name, lua::to_lua(lua, value).map_err(|e| e.to_string())?)
            .map_err(|e| e.to_string())?;
    }
    let returned: MultiValue = run
        .call((script.function(), table))
        .map_err(|e| format!("world handler: {}", lua::root_message(&e)))?;
    match returned.into_iter().next() {
        Some(v) => lua::from_lua(&v),
        None => Ok(Value::Nil),
    }
}

fn native_call(
    lua: &Lua,
    (service, operation, request): (String, String, mlua::Value),
) -> mlua::Result<()> {
    // The reply depends on how often the operation was called.
    spoil_tape(lua);
    let shared = shared(lua)?;
    let request = lua::from_lua(&request).map_err(|m| {
        mlua::Error::RuntimeError(format!("the request of {service}.{operation}: {m}"))
    })?;
    let key = (service.clone(), operation.clone());
    // The reply: computed before borrowing the state (a Lua handler may run).
    let count = match lua.try_app_data_ref::<RunState>() {
        Ok(Some(state)) => state.snapshot.calls.get(&key).copied().unwrap_or(0) + 1,
        _ => 1,
    };
    let reply: Result<Reply, String> = match shared.world.operations.get(&key) {
        None => Err(format!(
            "the world does not define operation `{operation}` of service `{service}`"
        )),
        Some(OperationSource::Replies(replies)) => Ok(replies
            .get(count as usize - 1)
            .or(replies.last())
            .cloned()
            .unwrap_or(Reply {
                delay_ms: 0,
                outcome: Outcome::Success(Value::Nil),
                latest_ms: None,
            })),
        Some(OperationSource::Lua(h)) => {
            let t = Value::Number(now_ms(lua)? as f64 / 1000.0);
            let script = shared
                .handlers
                .get(&h.chunk)
                .ok_or_else(|| mlua::Error::RuntimeError("internal: handler".into()))?;
            let inputs = [
                ("request", request.clone()),
                ("call", Value::Number(count as f64)),
                ("t", t),
            ];
            run_handler_nested(lua, script, &inputs)
                .and_then(|v| reply_from(&v, &service, &operation))
        }
    };
    with_state(lua, "service", |shared, state, node, _| {
        let reply = reply.map_err(|m| (world_error_kind(&m), m))?;
        check_call(shared, &service, &operation, &request, &reply)
            .map_err(|m| (ErrorKind::TypeMismatch, m))?;
        state.snapshot.calls.insert(key, count);
        let step = state.snapshot.step;
        let reply_step = arrival_step(step, reply.delay_ms, shared.step_ms);
        if let Some(points) = &mut state.choices {
            points.push(ChoicePoint::Operation {
                node,
                service: service.clone(),
                operation: operation.clone(),
                call: count,
                step,
                reply: reply.clone(),
            });
        }
        let instance = &mut state.snapshot.instances[node.index()];
        instance
            .operations
            .retain(|o| !(o.service == service && o.operation == operation));
        instance.operations.push(Operation {
            service: service.clone(),
            operation: operation.clone(),
            request: request.clone(),
            reply_step,
            reply,
        });
        state.events.push(TraceEvent {
            step,
            time_ms: step * shared.step_ms,
            state: shared.program.node(node).path.clone(),
            kind: EventKind::Call {
                service: service.clone(),
                operation: operation.clone(),
                request: request.clone(),
            },
        });
        Ok(())
    })
}

/// A call's request and the world's reply checked against the operation's `.op` descriptor,
/// when the world gives the service descriptors.
fn check_call(
    shared: &Shared,
    service: &str,
    operation: &str,
    request: &Value,
    reply: &Reply,
) -> Result<(), String> {
    let Some(descriptors) = shared.world.descriptors.get(service) else {
        return Ok(());
    };
    let Some(d) = descriptors.operation(operation) else {
        return Err(format!(
            "service `{service}` has descriptors but none for operation `{operation}` (no `{operation}.op`)"
        ));
    };
    let what = format!("operation `{operation}` of service `{service}`");
    against_descriptor(
        &format!("the request of {what}"),
        "request",
        request,
        &d.request,
        &d.file,
    )?;
    let (root, ty) = match &reply.outcome {
        Outcome::Success(_) => ("result", &d.result),
        Outcome::Error(_) => ("error", &d.error),
    };
    against_descriptor(
        &format!("the world's reply to {what}"),
        root,
        reply.outcome.value(),
        ty,
        &d.file,
    )
}

/// The message names what was checked, the field path and the descriptor file.
fn against_descriptor(
    what: &str,
    root: &str,
    value: &Value,
    ty: &Type,
    file: &std::path::Path,
) -> Result<(), String> {
    crate::descriptor::check(value, ty).map_err(|misfit| {
        format!(
            "{what} does not fit its descriptor {}: `{root}{}` {}",
            file.display(),
            misfit.path,
            misfit.message
        )
    })
}

fn reply_from(value: &Value, service: &str, operation: &str) -> Result<Reply, String> {
    let delay = match value.field("delay") {
        None => 0.0,
        Some(Value::Number(n)) if *n >= 0.0 && n.is_finite() => *n,
        Some(other) => {
            return Err(format!(
            "the handler of {service}.{operation} returned `delay = {other}`; seconds ≥ 0 expected"
        ))
        }
    };
    let outcome = match (value.field("success"), value.field("error")) {
        (Some(v), None) => Outcome::Success(v.clone()),
        (None, Some(v)) => Outcome::Error(v.clone()),
        _ => {
            return Err(format!(
                "the handler of {service}.{operation} returned {value}; it must return `{{success = …}}` or `{{error = …}}` (and optionally `delay`)"
            ))
        }
    };
    Ok(Reply {
        delay_ms: (delay * 1000.0).round() as u64,
        outcome,
        latest_ms: None,
    })
}

fn native_operation_field(
    lua: &Lua,
    (service, operation, field): (String, String, String),
) -> mlua::Result<mlua::Value> {
    let value = with_state(lua, "service", |shared, state, node, _| {
        let value = operation_field(shared, state, node, &service, &operation, &field)
            .map_err(|m| (world_error_kind(&m), m))?;
        if let Some(tape) = &mut state.tape {
            tape.push(Access::OperationField {
                service: service.clone(),
                operation: operation.clone(),
                field: field.clone(),
                value: value.clone(),
            });
        }
        Ok(value)
    })?;
    lua::to_lua(lua, &value)
}

fn print(lua: &Lua, text: String) -> mlua::Result<()> {
    with_state(lua, "print", |shared, state, node, _| {
        if let Some(tape) = &mut state.tape {
            tape.push(Access::Print(text.clone()));
        }
        push_print(shared, state, node, text);
        Ok(())
    })
}
