//! One debugged run: where it stands (a step and a note in it), moving forwards and backwards
//! on the deterministic runner, and what a stop shows.
//!
//! ```text
//! position = (step s, note k | end of step)      runner state = after step s
//! forward:  debug_step() per step, notes matched against breakpoints; a match is "captured"
//!           by re-running step s from the snapshot before it with capture_at(k)
//! backward: restore the checkpoint at or before the target (one every CHECKPOINT steps),
//!           replay to it — the same steps, so the same notes and values
//! ```

use crate::breakpoints::{self, Breakpoints};
use crate::eval;
use crate::lines::SourceLines;
use lf_run::debug::{Capture, Evaluated, Key, LocalChange, Note};
use lf_run::{End, EventKind, NodeId, Options, Program, Runner, Snapshot, TraceEvent, Value};
use std::collections::{BTreeMap, HashMap};
use std::sync::Arc;

/// Steps between the snapshots kept for stepping back (see README: replay of at most this many
/// steps bounds `stepBack`'s latency; memory is one snapshot per CHECKPOINT steps).
pub const CHECKPOINT: u64 = 1000;

/// Why the run stopped (DAP's `reason`).
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Reason {
    Entry,
    Step,
    Breakpoint,
    FunctionBreakpoint,
    Exception,
    Pause,
    Goto,
}

impl Reason {
    pub fn name(self) -> &'static str {
        match self {
            Reason::Entry => "entry",
            Reason::Step => "step",
            Reason::Breakpoint => "breakpoint",
            Reason::FunctionBreakpoint => "function breakpoint",
            Reason::Exception => "exception",
            Reason::Pause => "pause",
            Reason::Goto => "goto",
        }
    }
}

/// What a motion ended in.
#[derive(Debug)]
#[allow(clippy::large_enum_variant)] // one per request, moved once: boxing buys nothing
pub enum Outcome {
    Stopped(Stop),
    /// The run ended (a root port, max time, or an error with exception breakpoints off).
    Ended(End),
}

/// A stop: the reason and, for a stop at a note, the run captured there.
#[derive(Clone, Debug)]
pub struct Stop {
    pub reason: Reason,
    /// The node the stop is about (its branch is the stopped thread).
    pub node: NodeId,
    pub description: Option<String>,
    pub text: Option<String>,
    pub breakpoints: Vec<i64>,
    /// The run at the note (`None`: at the end of the step, the runner's own state).
    pub capture: Option<Capture>,
    /// The note's kind of line (for the innermost state frame's line).
    pub target: Option<crate::lines::Target>,
}

/// Where the run stands.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct Position {
    pub step: u64,
    /// `None`: after the whole step.
    pub note: Option<usize>,
}

/// Lines for the Debug Console (the run's trace, logpoints).
pub type Output = Vec<(String, String)>;

/// The changes `setVariable` made in one step. They are part of the run from then on: made
/// again whenever the step runs (replays for stepBack, re-runs for captures), so going back
/// and forth shows the changed run, never the original one.
#[derive(Default, Debug)]
struct StepChanges {
    /// Lua locals, set when the step reaches their note.
    locals: Vec<LocalChange>,
    /// A state's `variable` (a path below it), set after the step.
    variables: Vec<(NodeId, Vec<Key>, Value)>,
}

pub struct Session {
    pub runner: Runner,
    pub program: Arc<Program>,
    pub paths: HashMap<String, NodeId>,
    pub lines: SourceLines,
    pub breakpoints: Breakpoints,
    initial: Snapshot,
    checkpoints: BTreeMap<u64, Snapshot>,
    changes: BTreeMap<u64, StepChanges>,
    /// LF expressions parsed so far (conditions, logpoints, evaluations), by their text.
    parsed: HashMap<String, Result<lf_model::model::Expr, String>>,
    started: bool,
    /// The snapshot before the current step (to capture notes of it).
    before: Snapshot,
    pub events: Vec<TraceEvent>,
    pub notes: Vec<Note>,
    pub position: Position,
    pub stop: Option<Stop>,
    /// How far the run's trace went to the console: a step and how many of its events (each
    /// event is printed once, when a forward motion first passes it; replays print nothing).
    printed: Option<(u64, usize)>,
    pub output: Output,
    /// Set by the server when a `pause` arrives during a long motion.
    pub pause_requested: Box<dyn FnMut() -> bool>,
}

/// Predicates for forward motions.
enum Until {
    Breakpoint,
    /// The next position (`stepIn`).
    Any,
    /// The next position of `node` (`next`); once it (or an ancestor) has left, the next
    /// position anywhere. With `besides`, not a Lua line of that script (`stepOut` from Lua).
    Within {
        node: NodeId,
        besides: Option<lf_run::source::Part>,
        left: bool,
    },
    /// The node, or an ancestor, leaves.
    Leaves(NodeId),
}

impl Session {
    pub fn new(
        program: Program,
        world: lf_run::World,
        parameter: Value,
        options: Options,
    ) -> Result<Session, String> {
        let program = Arc::new(program);
        let mut runner = Runner::new(program.clone(), Arc::new(world), parameter, options)
            .map_err(|e| e.to_string())?;
        runner.set_debug(true)?;
        let paths = program
            .nodes
            .iter()
            .enumerate()
            .map(|(i, n)| (n.path.clone(), NodeId(i as u32)))
            .collect();
        let initial = runner.snapshot().clone();
        Ok(Session {
            lines: SourceLines::new(&program),
            runner,
            program,
            paths,
            breakpoints: Breakpoints::default(),
            before: initial.clone(),
            initial,
            checkpoints: BTreeMap::new(),
            changes: BTreeMap::new(),
            parsed: HashMap::new(),
            started: false,
            events: Vec::new(),
            notes: Vec::new(),
            position: Position {
                step: 0,
                note: None,
            },
            stop: None,
            printed: None,
            output: Vec::new(),
            pause_requested: Box::new(|| false),
        })
    }

    pub fn started(&self) -> bool {
        self.started
    }

    /// The data a stop shows: the capture's, else the runner's.
    pub fn shown(&self) -> &Snapshot {
        match self.stop.as_ref().and_then(|s| s.capture.as_ref()) {
            Some(capture) => &capture.snapshot,
            None => self.runner.snapshot(),
        }
    }

    // -----------------------------------------------------------------------------------------
    // Running steps.

    /// Runs the next step (the start first); keeps a checkpoint every CHECKPOINT steps.
    fn run_step(&mut self) -> Result<(), String> {
        self.before = self.runner.snapshot().clone();
        let start = !self.started;
        let step = if start { 0 } else { self.before.step + 1 };
        let locals = self.changes.get(&step).map_or(&[][..], |c| &c.locals[..]);
        let result = self.runner.debug_step(start, None, locals, &[])?;
        self.apply_variable_changes(step)?;
        self.started = true;
        self.events = result.events;
        self.notes = result.notes;
        let step = self.runner.snapshot().step;
        self.position = Position { step, note: None };
        if step.is_multiple_of(CHECKPOINT) && !self.checkpoints.contains_key(&step) {
            self.checkpoints
                .insert(step, self.runner.snapshot().clone());
        }
        Ok(())
    }

    /// Prints the current step's first `passed` trace events that the console has not seen.
    fn print_events(&mut self, passed: usize) {
        let step = self.position.step;
        let from = match self.printed {
            Some((s, n)) if s == step => n,
            Some((s, _)) if s > step => return,
            _ => 0,
        };
        let passed = passed.min(self.events.len());
        for event in self.events.get(from..passed).unwrap_or_default() {
            self.output.push(("stdout".into(), format!("{event}\n")));
        }
        self.printed = Some((step, passed.max(from)));
    }

    /// The number of the current step's trace events that happen at or before note `k`.
    fn events_through(&self, k: usize) -> usize {
        self.notes
            .iter()
            .take(k + 1)
            .filter(|n| matches!(n, Note::Event(_)))
            .count()
    }

    /// Sets the `variable`s changed after step `step` in the runner's state.
    fn apply_variable_changes(&mut self, step: u64) -> Result<(), String> {
        let Some(changes) = self.changes.get(&step).filter(|c| !c.variables.is_empty()) else {
            return Ok(());
        };
        let changed = changes
            .variables
            .iter()
            .map(|(n, p, v)| (*n, p.as_slice(), v));
        set_variables(&mut self.runner, changed)
    }

    /// Re-runs the current step capturing note `k` and evaluating the Lua texts `evaluate`
    /// there (and, with `set`, changing a Lua local, or a field below it, there from now on).
    fn capture(
        &mut self,
        k: usize,
        set: Option<LocalChange>,
        evaluate: &[String],
    ) -> Result<Capture, String> {
        let after = self.runner.snapshot().clone();
        let step = self.position.step;
        let start = step == 0;
        let changed = set.is_some();
        let mut locals = self
            .changes
            .get(&step)
            .map(|c| c.locals.clone())
            .unwrap_or_default();
        if let Some(change) = set {
            locals.retain(|c| !(c.at == k && c.name == change.name && c.path == change.path));
            locals.push(change);
        }
        self.runner.restore(self.before.clone());
        let result = self
            .runner
            .debug_step(start, Some(k), &locals, evaluate)
            .and_then(|result| self.apply_variable_changes(step).map(|()| result));
        if result.is_err() || !changed {
            // The same step again: the same state after it (deterministic).
            self.runner.restore(after);
        }
        let result = result?;
        if changed {
            self.changes.entry(step).or_default().locals = locals;
            self.events = result.events;
            self.notes = result.notes;
            self.forget_future();
        }
        result.capture.ok_or_else(|| {
            format!(
                "internal: note {k} of step {} was not reached",
                self.position.step
            )
        })
    }

    /// After a change to the run, the checkpoints past now describe another future (and its
    /// trace is printed as the run passes it, even where an earlier future was printed).
    fn forget_future(&mut self) {
        let step = self.position.step;
        // The checkpoint of this step is the state after it: changed too.
        self.checkpoints.retain(|s, _| *s < step);
        let passed = match self.position.note {
            Some(k) => self.events_through(k),
            None => self.events.len(),
        };
        self.printed = Some((step, passed));
    }

    /// Puts the run at the end of step `target` (replaying from the nearest checkpoint).
    pub fn goto_step(&mut self, target: u64) -> Result<(), String> {
        let from = if target == 0 {
            None
        } else {
            self.checkpoints.range(..target).next_back()
        };
        match from {
            Some((_, snapshot)) => {
                self.runner.restore(snapshot.clone());
                self.started = true;
            }
            None => {
                self.runner.restore(self.initial.clone());
                self.started = false;
            }
        }
        while !self.started || self.runner.snapshot().step < target {
            self.run_step()?;
            if self.runner.end().is_some() && self.runner.snapshot().step < target {
                break;
            }
        }
        Ok(())
    }

    // -----------------------------------------------------------------------------------------
    // Motions.

    /// The run's first position: the root's activation in step 0.
    pub fn entry(&mut self) -> Result<Outcome, String> {
        self.goto_step(0)?;
        match (0..self.notes.len()).find(|k| self.position_at(*k)) {
            Some(k) => {
                let stop = self.position_stop(k, Reason::Entry)?;
                Ok(self.stopped_at(k, stop))
            }
            None => Ok(self.stop_at_end(Reason::Entry)),
        }
    }

    pub fn continue_(&mut self) -> Result<Outcome, String> {
        self.forward(Until::Breakpoint)
    }

    /// The next position of the stopped state (see [`Until::Within`]); at the end of a step,
    /// the next position.
    #[allow(clippy::should_implement_trait)] // DAP's name for one step, not an iterator
    pub fn next(&mut self) -> Result<Outcome, String> {
        match self.stopped_position() {
            Some((node, _)) => self.forward(Until::Within {
                node,
                besides: None,
                left: false,
            }),
            None => self.forward(Until::Any),
        }
    }

    pub fn step_in(&mut self) -> Result<Outcome, String> {
        self.forward(Until::Any)
    }

    /// From a Lua line: the stopped state's next position outside that script; from a state:
    /// until it (or an ancestor) leaves.
    pub fn step_out(&mut self) -> Result<Outcome, String> {
        match self.stopped_position() {
            Some((node, crate::lines::Target::Lua { part, .. })) => self.forward(Until::Within {
                node,
                besides: Some(part),
                left: false,
            }),
            Some((node, _)) => self.forward(Until::Leaves(node)),
            None => match self.stop.as_ref().map(|s| s.node) {
                Some(node) => self.forward(Until::Leaves(node)),
                None => self.forward(Until::Breakpoint),
            },
        }
    }

    /// The state and target of the stop's position (`None`: not stopped at a position).
    fn stopped_position(&self) -> Option<(NodeId, crate::lines::Target)> {
        let k = self.position.note?;
        let note = self.notes.get(k)?;
        breakpoints::note_target(&self.program, &self.paths, note, &self.events)
    }

    /// Whether note `k` of the current step is a position (a place a breakpoint can take).
    fn position_at(&self, k: usize) -> bool {
        match breakpoints::note_target(&self.program, &self.paths, &self.notes[k], &self.events) {
            // Lua reports lines a breakpoint cannot take (the `}@` of the implicit return).
            Some((node, target @ crate::lines::Target::Lua { .. })) => {
                let n = self.program.node(node);
                self.lines
                    .line_of(n.machine, &n.local_path, target)
                    .is_some()
            }
            Some(_) => true,
            None => false,
        }
    }

    /// [`Session::position_at`] as a backward search's predicate.
    fn is_position(&mut self, k: usize) -> Result<bool, String> {
        Ok(self.position_at(k))
    }

    /// A stop at position `k` of the current step, the run captured there.
    fn position_stop(&mut self, k: usize, reason: Reason) -> Result<Stop, String> {
        let (node, target) =
            breakpoints::note_target(&self.program, &self.paths, &self.notes[k], &self.events)
                .ok_or_else(|| format!("internal: note {k} is not a position"))?;
        let capture = self.capture(k, None, &[])?;
        Ok(Stop {
            reason,
            node,
            description: None,
            text: None,
            breakpoints: Vec::new(),
            capture: Some(capture),
            target: Some(target),
        })
    }

    /// The previous position: the exact inverse of `stepIn`. Before the first one, the first.
    pub fn step_back(&mut self) -> Result<Outcome, String> {
        match self.latest_before(Self::is_position)? {
            Some(k) => {
                let stop = self.position_stop(k, Reason::Step)?;
                Ok(self.stopped_at(k, stop))
            }
            None => self.entry(),
        }
    }

    /// Back to the latest breakpoint hit before the current position (or to the start).
    ///
    /// First the current step's earlier notes (the snapshot before it is at hand: no replay).
    /// Then segment by segment backwards (the steps after a checkpoint, latest segment first):
    /// the segment is replayed forwards once, noting its latest hit and the snapshot before
    /// that hit's step, and the run lands there by running that one step again. A note whose
    /// breakpoints are plain is a sure hit; one with a condition is judged on the way (hit
    /// counts are not: they count forward runs).
    pub fn reverse_continue(&mut self) -> Result<Outcome, String> {
        match self.latest_before(Self::hit_going_back)? {
            Some(k) => {
                let step = self.position.step;
                let stop = self.judge(k, false)?.ok_or_else(|| {
                    format!("internal: the hit at note {k} of step {step} did not recur")
                })?;
                Ok(self.stopped_at(k, stop))
            }
            None => self.entry(),
        }
    }

    /// The latest note before the current position for which `holds` (judged on the notes of
    /// its step, the run at the end of that step); the run is left at that note's step
    /// (`None`: there is none, the run is where it was or at an earlier step).
    fn latest_before(
        &mut self,
        holds: fn(&mut Session, usize) -> Result<bool, String>,
    ) -> Result<Option<usize>, String> {
        let here = self.position;
        let notes_before_here = here.note.unwrap_or(self.notes.len()).min(self.notes.len());
        for k in (0..notes_before_here).rev() {
            if holds(self, k)? {
                return Ok(Some(k));
            }
        }
        let Some(mut segment_end) = here.step.checked_sub(1) else {
            return Ok(None);
        };
        loop {
            // The segment: steps (checkpoint, segment_end], or [0, segment_end] when no
            // checkpoint after the start is before it.
            let checkpoint = self
                .checkpoints
                .range(..segment_end)
                .next_back()
                .map(|(s, _)| *s)
                .filter(|s| *s > 0);
            let first = checkpoint.map_or(0, |s| s + 1);
            let mut latest: Option<(u64, usize, Snapshot)> = None;
            self.goto_step(first)?;
            loop {
                let step = self.position.step;
                for k in 0..self.notes.len() {
                    if holds(self, k)? {
                        match &mut latest {
                            Some((s, note, _)) if *s == step => *note = k,
                            _ => latest = Some((step, k, self.before.clone())),
                        }
                    }
                }
                if step >= segment_end || self.runner.end().is_some() {
                    break;
                }
                self.run_step()?;
            }
            if let Some((step, k, before)) = latest {
                // Land: the step again from the snapshot before it.
                self.runner.restore(before);
                self.started = step > 0;
                self.run_step()?;
                return Ok(Some(k));
            }
            match checkpoint {
                Some(start) => segment_end = start,
                None => return Ok(None),
            }
        }
    }

    /// Whether a backward search stops at note `k` of the current step: a plain breakpoint
    /// there is a sure hit (no capture); a conditional one is judged; logpoints never stop.
    fn hit_going_back(&mut self, k: usize) -> Result<bool, String> {
        let ids =
            self.breakpoints
                .matching(&self.program, &self.paths, &self.notes[k], &self.events);
        let mut conditional = false;
        for id in ids {
            let Some(bp) = self.breakpoints.get_mut(id) else {
                continue;
            };
            match (&bp.options.condition, &bp.options.log_message) {
                (_, Some(_)) => {}
                (None, None) => return Ok(true),
                (Some(_), None) => conditional = true,
            }
        }
        Ok(conditional && self.judge(k, false)?.is_some())
    }

    fn stopped_at(&mut self, k: usize, stop: Stop) -> Outcome {
        self.position.note = Some(k);
        self.stop = Some(stop.clone());
        Outcome::Stopped(stop)
    }

    /// Moves forwards until `until` holds at a note (or the step ends, for StepEnd).
    fn forward(&mut self, mut until: Until) -> Result<Outcome, String> {
        if self.runner.end().is_some() && self.started && self.position.note.is_none() {
            return Ok(self.finish());
        }
        let mut from = match (self.started, self.position.note) {
            (false, _) => None,
            (true, Some(k)) => Some(k + 1),
            (true, None) => None,
        };
        if !self.started || from.is_none() {
            self.run_step()?;
            from = Some(0);
        }
        let mut steps = 0u64;
        loop {
            let start = from.take().unwrap_or(0);
            for k in start..self.notes.len() {
                if let Note::Event(i) = self.notes[k] {
                    self.print_events(i + 1);
                }
                if let Some(stop) = self.check(k, &mut until)? {
                    self.position.note = Some(k);
                    self.stop = Some(stop.clone());
                    return Ok(Outcome::Stopped(stop));
                }
            }
            if let Some(outcome) = self.at_end_of_run() {
                return Ok(outcome);
            }
            steps += 1;
            if steps.is_multiple_of(256) && (self.pause_requested)() {
                return Ok(self.stop_at_end(Reason::Pause));
            }
            self.print_events(self.events.len());
            self.run_step()?;
        }
    }

    /// At a run's end: an exception stop for an error (when asked), else the end.
    fn at_end_of_run(&mut self) -> Option<Outcome> {
        let end = self.runner.end()?.clone();
        self.print_events(self.events.len());
        if let End::Error(error) = &end {
            if self.breakpoints.runtime_errors && self.position.note.is_none() {
                let node = self
                    .paths
                    .get(&error.state)
                    .copied()
                    .unwrap_or(Program::ROOT);
                let stop = Stop {
                    reason: Reason::Exception,
                    node,
                    description: Some(format!("run-time error ({})", error.kind.name())),
                    text: Some(error.message.clone()),
                    breakpoints: Vec::new(),
                    capture: None,
                    target: None,
                };
                self.position.note = Some(self.notes.len());
                self.stop = Some(stop.clone());
                return Some(Outcome::Stopped(stop));
            }
        }
        Some(self.finish())
    }

    fn finish(&mut self) -> Outcome {
        let end = self.runner.end().cloned().unwrap_or(End::TimedOut);
        Outcome::Ended(end)
    }

    fn stop_at_end(&mut self, reason: Reason) -> Outcome {
        self.position.note = None;
        self.print_events(self.events.len());
        let node = self.innermost_active();
        let stop = Stop {
            reason,
            node,
            description: None,
            text: None,
            breakpoints: Vec::new(),
            capture: None,
            target: None,
        };
        self.stop = Some(stop.clone());
        Outcome::Stopped(stop)
    }

    fn innermost_active(&self) -> NodeId {
        let instances = &self.runner.snapshot().instances;
        let mut node = Program::ROOT;
        loop {
            let Some(state) = self.program.node(node).state() else {
                return node;
            };
            match state.children.iter().find(|c| instances[c.index()].active) {
                Some(child) => node = *child,
                None => return node,
            }
        }
    }

    /// Whether note `k` of the current step stops a motion.
    fn check(&mut self, k: usize, until: &mut Until) -> Result<Option<Stop>, String> {
        let note = &self.notes[k];
        match until {
            Until::Breakpoint => {
                if let Some(stop) = self.error_port(k)? {
                    return Ok(Some(stop));
                }
                self.judge(k, true)
            }
            Until::Any => match self.position_at(k) {
                true => self.position_stop(k, Reason::Step).map(Some),
                false => Ok(None),
            },
            Until::Within {
                node,
                besides,
                left,
            } => {
                let (node, besides) = (*node, *besides);
                let note = &self.notes[k].clone();
                // A breakpoint on the way stops first (as `continue` would).
                if let Some(stop) = self.error_port(k)? {
                    return Ok(Some(stop));
                }
                if let Some(stop) = self.judge(k, true)? {
                    return Ok(Some(stop));
                }
                let target =
                    breakpoints::note_target(&self.program, &self.paths, note, &self.events);
                let leaving = match note {
                    Note::Event(i) => self.events.get(*i).is_some_and(|e| {
                        matches!(e.kind, EventKind::Exit { .. })
                            && self
                                .paths
                                .get(&e.state)
                                .is_some_and(|left| self.is_ancestor_or_self(*left, node))
                    }),
                    _ => false,
                };
                let here = match target {
                    _ if !self.position_at(k) => false,
                    None => false,
                    Some(_) if *left => true,
                    Some((n, crate::lines::Target::Lua { part, .. })) => {
                        n == node && Some(part) != besides
                    }
                    Some((n, _)) => n == node,
                };
                // After its own last position (the port it leaves through), the next
                // position anywhere.
                *left |= leaving;
                match here {
                    true => self.position_stop(k, Reason::Step).map(Some),
                    false => Ok(None),
                }
            }
            Until::Leaves(node) => {
                let Note::Event(i) = note else {
                    return Ok(None);
                };
                let Some(event) = self.events.get(*i) else {
                    return Ok(None);
                };
                if !matches!(event.kind, EventKind::Exit { .. }) {
                    return Ok(None);
                }
                let Some(&left) = self.paths.get(&event.state) else {
                    return Ok(None);
                };
                if !self.is_ancestor_or_self(left, *node) {
                    return Ok(None);
                }
                let parent = self.program.node(left).parent.unwrap_or(left);
                let capture = self.capture(k, None, &[])?;
                Ok(Some(Stop {
                    reason: Reason::Step,
                    node: parent,
                    description: None,
                    text: None,
                    breakpoints: Vec::new(),
                    capture: Some(capture),
                    target: None,
                }))
            }
        }
    }

    fn is_ancestor_or_self(&self, ancestor: NodeId, mut node: NodeId) -> bool {
        loop {
            if node == ancestor {
                return true;
            }
            match self.program.node(node).parent {
                Some(parent) => node = parent,
                None => return false,
            }
        }
    }

    /// A port named `Error` fired, with the `error-ports` filter on.
    fn error_port(&mut self, k: usize) -> Result<Option<Stop>, String> {
        if !self.breakpoints.error_ports {
            return Ok(None);
        }
        let note = &self.notes[k];
        let Note::Event(i) = note else {
            return Ok(None);
        };
        let Some(event) = self.events.get(*i) else {
            return Ok(None);
        };
        if !matches!(&event.kind, EventKind::Exit { port: Some(port) } if port == "Error") {
            return Ok(None);
        }
        let text = format!("`{}` left through its `Error` port", event.state);
        // The port's own line: the stack's first frame shows where it fired.
        let Some((node, target)) =
            breakpoints::note_target(&self.program, &self.paths, note, &self.events)
        else {
            return Ok(None);
        };
        let capture = self.capture(k, None, &[])?;
        Ok(Some(Stop {
            reason: Reason::Exception,
            node,
            description: Some("port `Error` fired".into()),
            text: Some(text),
            breakpoints: Vec::new(),
            capture: Some(capture),
            target: Some(target),
        }))
    }

    /// The breakpoints at note `k`, with their conditions, hit counts and logpoints judged;
    /// a stop when one of them breaks. `forward`: a forward run, where hits are counted and
    /// logpoints print (going backwards, hit conditions are ignored and logpoints are quiet).
    fn judge(&mut self, k: usize, forward: bool) -> Result<Option<Stop>, String> {
        let note = self.notes[k].clone();
        let ids = self
            .breakpoints
            .matching(&self.program, &self.paths, &note, &self.events);
        if ids.is_empty() {
            return Ok(None);
        }
        let Some((node, target)) =
            breakpoints::note_target(&self.program, &self.paths, &note, &self.events)
        else {
            return Ok(None);
        };
        // At a Lua line, conditions and logpoint expressions are evaluated in the frame,
        // during the same re-run as the capture.
        let texts: Vec<String> = match note {
            Note::Line { .. } => ids
                .iter()
                .filter_map(|id| self.breakpoints.get_mut(*id).map(|bp| bp.options.clone()))
                .flat_map(|options| {
                    let mut texts: Vec<String> = options.condition.iter().cloned().collect();
                    if let Some(message) = options.log_message {
                        texts.extend(eval::log_pieces(&message).into_iter().filter_map(|piece| {
                            match piece {
                                eval::Piece::Expression(e) => Some(e.to_string()),
                                eval::Piece::Text(_) => None,
                            }
                        }));
                    }
                    texts
                })
                .collect(),
            _ => Vec::new(),
        };
        let capture = self.capture(k, None, &texts)?;
        let mut breaking = Vec::new();
        let mut function = false;
        for id in ids {
            let Some(bp) = self.breakpoints.get_mut(id) else {
                continue;
            };
            let options = bp.options.clone();
            if let Some(condition) = &options.condition {
                match self.evaluate_at(&capture, node, condition) {
                    Ok(value) if !value.item.truthy() => continue,
                    Ok(_) => {}
                    Err(message) => self.output.push((
                        "stderr".into(),
                        format!("breakpoint condition `{condition}`: {message}\n"),
                    )),
                }
            }
            let Some(bp) = self.breakpoints.get_mut(id) else {
                continue;
            };
            if forward {
                bp.hits += 1;
            }
            let hits = bp.hits;
            function |= matches!(bp.target, breakpoints::BreakTarget::Function(_));
            if let Some(hit) = options.hit_condition {
                if forward && !hit.holds(hits) {
                    continue;
                }
            }
            if let Some(message) = &options.log_message {
                if forward {
                    let text = self.log_text(&capture, node, message);
                    self.output.push(("console".into(), format!("{text}\n")));
                }
                continue;
            }
            breaking.push(id);
        }
        if breaking.is_empty() {
            return Ok(None);
        }
        Ok(Some(Stop {
            reason: if function {
                Reason::FunctionBreakpoint
            } else {
                Reason::Breakpoint
            },
            node,
            description: None,
            text: None,
            breakpoints: breaking,
            capture: Some(capture),
            target: Some(target),
        }))
    }

    fn log_text(&mut self, capture: &Capture, node: NodeId, message: &str) -> String {
        let mut text = String::new();
        for piece in eval::log_pieces(message) {
            match piece {
                eval::Piece::Text(t) => text.push_str(t),
                eval::Piece::Expression(e) => match self.evaluate_at(capture, node, e) {
                    Ok(value) => text.push_str(&value.summary()),
                    Err(message) => text.push_str(&format!("<{message}>")),
                },
            }
        }
        text
    }

    // -----------------------------------------------------------------------------------------
    // Evaluation and changes.

    /// Evaluates `text` in `node`'s scope with the run as `capture` shows it. In a Lua frame
    /// (a capture with a frame), the capture's own evaluation of `text` in the frame comes
    /// first (a name is a local first), then `text` as an LF expression; at a state, an LF
    /// expression first, then Lua in the state's script environment.
    pub fn evaluate_at(
        &mut self,
        capture: &Capture,
        node: NodeId,
        text: &str,
    ) -> Result<Evaluated, String> {
        let in_frame = capture
            .frame
            .as_ref()
            .and(capture.evaluation(text))
            .cloned();
        let after = self.runner.snapshot().clone();
        self.runner.restore(capture.snapshot.clone());
        let result = match in_frame {
            Some(Ok(value)) => Ok(value),
            Some(Err(lua_error)) => self.evaluate_lf(node, text).map_err(|_| lua_error),
            None => self.evaluate_lf(node, text).or_else(|lf_error| {
                self.runner
                    .debug_eval_lua(node, text)
                    .map(|v| Evaluated::of_value(&v))
                    .map_err(|lua_error| {
                        // The text's own language's error: Lua's unless it reads as LF.
                        match self.parsed.get(text) {
                            Some(Ok(_)) => lf_error,
                            _ => lua_error,
                        }
                    })
            }),
        };
        self.runner.restore(after);
        result
    }

    /// `text` as an LF expression in `node`'s scope, in the runner's current state.
    fn evaluate_lf(&mut self, node: NodeId, text: &str) -> Result<Evaluated, String> {
        // A condition is judged at every hit: parse each text once.
        let lf = self
            .parsed
            .entry(text.to_string())
            .or_insert_with(|| eval::parse_lf(text));
        match &*lf {
            Ok(expr) => self
                .runner
                .debug_eval(node, expr)
                .map(|v| Evaluated::of_value(&v)),
            Err(e) => Err(e.clone()),
        }
    }

    /// Evaluates in the current stop's view: in the Lua frame (`lua`), the step is run again
    /// to the stop's line and `text` evaluated there; at a state frame, at the state.
    pub fn evaluate(&mut self, node: NodeId, lua: bool, text: &str) -> Result<Evaluated, String> {
        let Some(capture) = self.stop.as_ref().and_then(|s| s.capture.clone()) else {
            let after = self.runner.snapshot().clone();
            let stand_in = Capture {
                snapshot: after,
                frame: None,
                evaluated: Vec::new(),
            };
            return self.evaluate_at(&stand_in, node, text);
        };
        let capture = match (lua, self.position.note) {
            (true, Some(k)) if capture.frame.is_some() && capture.evaluation(text).is_none() => {
                self.capture(k, None, &[text.to_string()])?
            }
            (true, _) => capture,
            (false, _) => Capture {
                frame: None,
                ..capture
            },
        };
        self.evaluate_at(&capture, node, text)
    }

    /// `setVariable` on a state's `variable` (a field path below it, or the whole value): set
    /// in the state after the current step, so the run sees it from the next step on.
    pub fn set_state_variable(
        &mut self,
        node: NodeId,
        path: &[Key],
        value: Value,
    ) -> Result<Value, String> {
        set_variables(&mut self.runner, [(node, path, &value)])?;
        if let Some(capture) = self.stop.as_mut().and_then(|s| s.capture.as_mut()) {
            crate::view::set_at(
                &mut capture.snapshot.instances[node.index()].variable,
                path,
                value.clone(),
            )?;
        }
        let step = self.position.step;
        self.changes
            .entry(step)
            .or_default()
            .variables
            .push((node, path.to_vec(), value.clone()));
        self.forget_future();
        Ok(value)
    }

    /// `setVariable` on a Lua local (or a field at `path` below it): the step is run again
    /// with the change made at the stop's note, so the rest of the script (and the run) sees
    /// it.
    pub fn set_lua_local(
        &mut self,
        name: &str,
        path: &[Key],
        value: Value,
    ) -> Result<Value, String> {
        let Some(k) = self.position.note else {
            return Err("not stopped in a script".into());
        };
        let change = LocalChange {
            at: k,
            name: name.to_string(),
            path: path.to_vec(),
            value: value.clone(),
        };
        let capture = self.capture(k, Some(change), &[])?;
        if let Some(stop) = self.stop.as_mut() {
            stop.capture = Some(capture);
        }
        Ok(value)
    }

    /// Back to the start (`restart`): the same program, world and parameter, without the
    /// changes `setVariable` made (and so without the checkpoints of that changed run).
    pub fn restart(&mut self) {
        self.runner.restore(self.initial.clone());
        self.changes.clear();
        self.checkpoints.clear();
        self.started = false;
        self.position = Position {
            step: 0,
            note: None,
        };
        self.stop = None;
        // A restart is a new run: its trace goes to the console again.
        self.printed = None;
        self.breakpoints.reset_hits();
    }
}

/// Sets fields (or whole values) of states' `variable`s in the runner's current state.
fn set_variables<'c>(
    runner: &mut Runner,
    changes: impl IntoIterator<Item = (NodeId, &'c [Key], &'c Value)>,
) -> Result<(), String> {
    let mut snapshot = runner.snapshot().clone();
    for (node, path, value) in changes {
        crate::view::set_at(
            &mut snapshot.instances[node.index()].variable,
            path,
            value.clone(),
        )?;
    }
    runner.restore(snapshot);
    Ok(())
}
