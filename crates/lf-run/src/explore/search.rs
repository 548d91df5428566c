//! The depth-first search over the runner's choice points.
//!
//! ```text
//! start ─steps─▶ choice points of a step ─▶ one child per combination of alternatives
//!                (nominal first), each a snapshot with its choices put in, hashed:
//!                a state reached twice is explored once
//! ```
//!
//! A prelude expands the first choice points breadth-first into up to [`SPLIT`] subtrees; the
//! subtrees are searched on `jobs` threads, each with its own runner and its own copy of the
//! prelude's visited states, and their results merged in subtree order. The split does not
//! depend on `jobs`, so one thread and many report the same runs, states and violations.

use super::checks::{self, Finding};
use super::choices::{self, Alternative, Decision};
use super::Setup;
use crate::engine::{ChoicePoint, Runner, Snapshot};
use crate::program::NodeId;
use crate::trace::{EventKind, RunError, TraceEvent};
use std::collections::{BTreeSet, HashSet};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

/// Subtrees the prelude makes (at most).
pub const SPLIT: usize = 16;
/// Above this many combinations of one step's choices, each point is varied alone.
const MAX_COMBINATIONS: usize = 256;
/// Steps between two looks at the clock.
const CLOCK_EVERY: u64 = 2048;

/// How far a search may go.
#[derive(Clone, Debug)]
pub struct Bounds {
    /// Choice points along one run beyond which only the world's nominal way is taken.
    pub depth: usize,
    /// Wall-clock deadline.
    pub deadline: Instant,
    /// Distinct states after which the search stops.
    pub max_states: usize,
    pub jobs: usize,
}

/// A point of the search: a snapshot with the choices that led to it.
#[derive(Clone)]
pub(crate) struct Frame {
    snapshot: Snapshot,
    decisions: Vec<Decision>,
    depth: usize,
    /// Late replies of this frame's last step, watched for a timer that beats them.
    watches: Vec<Watch>,
}

/// A reply delayed past the world's (`late`, a range's `max`): when its call is dropped before
/// it arrives (a timer fired and the state was left), the replies just before that step and in
/// it (a tie the ports' order decides) are the points that matter, and become frames too.
#[derive(Clone)]
struct Watch {
    node: NodeId,
    service: String,
    operation: String,
    /// The step of the call and the step the late reply would be seen in.
    call_step: u64,
    reply_step: u64,
    /// The frame's snapshot before it ran, and which of its decisions is this reply's.
    start: Snapshot,
    decision: usize,
}

/// What a (part of a) search saw.
#[derive(Default)]
pub struct Tally {
    pub runs: u64,
    pub states: u64,
    pub steps: u64,
    /// The longest virtual time of a run (ms).
    pub longest_ms: u64,
    /// Alternatives were left out because of the depth bound.
    pub depth_cut: bool,
    /// Stopped by the wall budget or the state bound.
    pub stopped: Option<String>,
    /// One per identity, the first found, with how many runs showed it.
    pub found: Vec<(Finding, Vec<Decision>, u64)>,
    pub reached_states: BTreeSet<NodeId>,
    /// (state path, port) left through.
    pub reached_ports: BTreeSet<(String, String)>,
}

impl Tally {
    fn observe(&mut self, events: &[TraceEvent]) {
        for event in events {
            if let EventKind::Exit { port: Some(port) } = &event.kind {
                if !self
                    .reached_ports
                    .contains(&(event.state.clone(), port.clone()))
                {
                    self.reached_ports
                        .insert((event.state.clone(), port.clone()));
                }
            }
        }
    }

    fn add(&mut self, finding: Finding, decisions: &[Decision], runs: u64) {
        match self
            .found
            .iter_mut()
            .find(|(f, _, _)| f.identity == finding.identity)
        {
            Some(slot) => slot.2 += runs,
            None => self.found.push((finding, decisions.to_vec(), runs)),
        }
    }

    /// `other` after `self` (subtree order).
    fn merge(&mut self, other: Tally) {
        self.runs += other.runs;
        self.states += other.states;
        self.steps += other.steps;
        self.longest_ms = self.longest_ms.max(other.longest_ms);
        self.depth_cut |= other.depth_cut;
        if self.stopped.is_none() {
            self.stopped = other.stopped;
        }
        for (finding, decisions, runs) in other.found {
            self.add(finding, &decisions, runs);
        }
        self.reached_states.extend(other.reached_states);
        self.reached_ports.extend(other.reached_ports);
    }
}

enum Advance {
    Ended,
    Branch(Vec<ChoicePoint>),
    Stopped,
}

/// A runner for the search: recording choice points, bounded by the search's virtual time.
pub(crate) fn runner(setup: &Setup) -> Result<Runner, RunError> {
    let mut runner = Runner::new(
        setup.program.clone(),
        setup.world.clone(),
        setup.parameter.clone(),
        setup.options.clone(),
    )?;
    runner.record_choices(true);
    Ok(runner)
}

fn started(snapshot: &Snapshot) -> bool {
    snapshot.step > 0
        || snapshot.instances.first().is_some_and(|i| i.active)
        || snapshot.end.is_some()
}

/// Steps until the run ends or meets choice points; a watched call dropped on the way gives
/// its timer's step.
fn advance(
    runner: &mut Runner,
    tally: &mut Tally,
    bounds: &Bounds,
    watches: &mut Vec<Watch>,
    timers: &mut Vec<(Watch, u64)>,
) -> Advance {
    let mut since_clock = 0;
    let outcome = loop {
        if runner.end().is_some() {
            break Advance::Ended;
        }
        // `advance` skips idle steps exactly (`engine::idle`): a search runs as `lfc run` does.
        let events = if started(runner.snapshot()) {
            runner.advance()
        } else {
            runner.start()
        };
        tally.steps += 1;
        tally.observe(&events);
        if !watches.is_empty() {
            watch(runner.snapshot(), watches, timers);
        }
        let points = choices::effective(runner.take_choice_points());
        if runner.end().is_some() {
            break Advance::Ended;
        }
        if !points.is_empty() {
            break Advance::Branch(points);
        }
        since_clock += 1;
        if since_clock >= CLOCK_EVERY {
            since_clock = 0;
            if Instant::now() >= bounds.deadline {
                break Advance::Stopped;
            }
        }
    };
    tally
        .reached_states
        .extend(runner.snapshot().ever_active.iter().copied());
    outcome
}

/// Moves each watch whose call was dropped before its reply into `timers`, with that step;
/// drops the watches whose reply came.
fn watch(snapshot: &Snapshot, watches: &mut Vec<Watch>, timers: &mut Vec<(Watch, u64)>) {
    let step = snapshot.step;
    watches.retain(|w| {
        if step >= w.reply_step {
            return false;
        }
        let instance = &snapshot.instances[w.node.index()];
        let waiting = instance.active
            && instance.operations.iter().any(|o| {
                o.service == w.service && o.operation == w.operation && o.reply_step == w.reply_step
            });
        if !waiting {
            timers.push((w.clone(), step));
        }
        waiting
    });
}

/// The frames a timer found by `watch` adds: the late reply seen one step before the timer's
/// step, and in it.
fn timer_frames(
    frame_decisions: &[Decision],
    depth: usize,
    found: Vec<(Watch, u64)>,
    step_ms: u64,
    visited: &mut HashSet<u64>,
    tally: &mut Tally,
) -> Vec<Frame> {
    let mut frames = Vec::new();
    for (watch, timer_step) in found {
        for seen in [timer_step.saturating_sub(1), timer_step] {
            if seen <= watch.call_step || seen >= watch.reply_step {
                continue;
            }
            let mut snapshot = watch.start.clone();
            let instance = &mut snapshot.instances[watch.node.index()];
            let Some(call) = instance
                .operations
                .iter_mut()
                .find(|o| o.service == watch.service && o.operation == watch.operation)
            else {
                continue;
            };
            call.reply_step = seen;
            call.reply.delay_ms = (seen - watch.call_step) * step_ms;
            let reply = call.reply.clone();
            let mut decisions = frame_decisions.to_vec();
            if let Some(decision) = decisions.get_mut(watch.decision) {
                decision.chosen = Alternative::Reply(reply);
            }
            if !visited.insert(super::hash::of(&snapshot)) {
                continue;
            }
            tally.states += 1;
            frames.push(Frame {
                snapshot,
                decisions,
                depth,
                watches: Vec::new(),
            });
        }
    }
    frames
}

/// The children of `frame` at `points`, in search order (the world's nominal way first).
fn branch(
    setup: &Setup,
    runner: &Runner,
    points: &[ChoicePoint],
    frame: &Frame,
    visited: &mut HashSet<u64>,
    tally: &mut Tally,
    bounds: &Bounds,
) -> Vec<Frame> {
    let program = &setup.program;
    let nominal: Vec<Alternative> = points.iter().map(choices::nominal).collect();
    let alternatives: Vec<Vec<Alternative>> = if frame.depth < bounds.depth {
        points
            .iter()
            .map(|p| setup.choices.alternatives(p))
            .collect()
    } else {
        if points
            .iter()
            .any(|p| setup.choices.alternatives(p).len() > 1)
        {
            tally.depth_cut = true;
        }
        nominal.iter().map(|n| vec![n.clone()]).collect()
    };
    let combinations = combinations(&alternatives);
    let base = runner.snapshot();
    let step_ms = runner.step_ms();
    let mut children = Vec::new();
    for combination in combinations {
        let mut snapshot = base.clone();
        let mut decisions = frame.decisions.clone();
        let mut applies = true;
        let mut late = Vec::new();
        for (i, choice) in combination.iter().enumerate() {
            if *choice == 0 {
                continue;
            }
            let alternative = &alternatives[i][*choice];
            if !choices::apply(&mut snapshot, &points[i], alternative, step_ms) {
                applies = false;
                break;
            }
            if let (
                ChoicePoint::Operation {
                    node,
                    service,
                    operation,
                    step,
                    ..
                },
                Alternative::Reply(reply),
                Alternative::Reply(world),
            ) = (&points[i], alternative, &nominal[i])
            {
                if reply.delay_ms > world.delay_ms {
                    late.push((
                        *node,
                        service.clone(),
                        operation.clone(),
                        *step,
                        crate::engine::arrival_step(*step, reply.delay_ms, step_ms),
                        decisions.len(),
                    ));
                }
            }
            let (key, state, step) = choices::key(program, &points[i]);
            decisions.push(Decision {
                key,
                state,
                step,
                nominal: nominal[i].clone(),
                chosen: alternative.clone(),
            });
        }
        if !applies || !visited.insert(super::hash::of(&snapshot)) {
            continue;
        }
        tally.states += 1;
        let watches = late
            .into_iter()
            .map(
                |(node, service, operation, call_step, reply_step, decision)| Watch {
                    node,
                    service,
                    operation,
                    call_step,
                    reply_step,
                    start: snapshot.clone(),
                    decision,
                },
            )
            .collect();
        children.push(Frame {
            snapshot,
            decisions,
            depth: frame.depth + 1,
            watches,
        });
    }
    children
}

/// Index vectors over the alternatives, lexicographic (all nominal first); each point alone
/// when the product is too large.
fn combinations(alternatives: &[Vec<Alternative>]) -> Vec<Vec<usize>> {
    let product = alternatives
        .iter()
        .try_fold(1usize, |acc, a| acc.checked_mul(a.len().max(1)));
    let n = alternatives.len();
    match product {
        Some(total) if total <= MAX_COMBINATIONS => {
            let mut out = Vec::with_capacity(total);
            let mut index = vec![0; n];
            loop {
                out.push(index.clone());
                let mut i = n;
                loop {
                    if i == 0 {
                        return out;
                    }
                    i -= 1;
                    index[i] += 1;
                    if index[i] < alternatives[i].len() {
                        break;
                    }
                    index[i] = 0;
                }
            }
        }
        _ => {
            let mut out = vec![vec![0; n]];
            for (i, a) in alternatives.iter().enumerate() {
                for choice in 1..a.len() {
                    let mut index = vec![0; n];
                    index[i] = choice;
                    out.push(index);
                }
            }
            out
        }
    }
}

/// Runs `frame` on until it ends or branches; a finished run is checked.
fn visit(
    setup: &Setup,
    runner: &mut Runner,
    frame: Frame,
    visited: &mut HashSet<u64>,
    tally: &mut Tally,
    bounds: &Bounds,
) -> Option<Vec<Frame>> {
    let Frame {
        snapshot,
        decisions,
        depth,
        mut watches,
    } = frame;
    runner.restore(snapshot);
    let mut timers = Vec::new();
    let outcome = advance(runner, tally, bounds, &mut watches, &mut timers);
    let mut extra = timer_frames(&decisions, depth, timers, runner.step_ms(), visited, tally);
    match outcome {
        Advance::Ended => {
            tally.runs += 1;
            tally.longest_ms = tally.longest_ms.max(runner.time_ms());
            if let Some(end) = runner.end().cloned() {
                let finding = checks::of_end(
                    &setup.program,
                    &setup.world,
                    runner.snapshot(),
                    &end,
                    runner.time_ms(),
                );
                if let Some(finding) = finding {
                    tally.add(finding, &decisions, 1);
                }
            }
            Some(extra)
        }
        Advance::Branch(points) => {
            let frame = Frame {
                snapshot: Snapshot::default(),
                decisions,
                depth,
                watches: Vec::new(),
            };
            let mut children = branch(setup, runner, &points, &frame, visited, tally, bounds);
            children.append(&mut extra);
            Some(children)
        }
        Advance::Stopped => None,
    }
}

fn over_budget(visited: &HashSet<u64>, bounds: &Bounds) -> Option<String> {
    if visited.len() >= bounds.max_states {
        return Some(format!("the state bound ({} states)", bounds.max_states));
    }
    if Instant::now() >= bounds.deadline {
        return Some("the wall-time budget (--budget)".to_string());
    }
    None
}

/// Depth-first from `frame`.
fn subtree(
    setup: &Setup,
    runner: &mut Runner,
    frame: Frame,
    mut visited: HashSet<u64>,
    bounds: &Bounds,
) -> Tally {
    let mut tally = Tally::default();
    let mut stack = vec![frame];
    while let Some(frame) = stack.pop() {
        if let Some(why) = over_budget(&visited, bounds) {
            tally.stopped = Some(why);
            break;
        }
        match visit(setup, runner, frame, &mut visited, &mut tally, bounds) {
            Some(children) => stack.extend(children.into_iter().rev()),
            None => {
                tally.stopped = Some("the wall-time budget (--budget)".to_string());
                break;
            }
        }
    }
    tally
}

/// The first frames: one per combination of `[explore.events]` choices (the world's own
/// sources first), before the run starts.
fn starts(
    setup: &Setup,
    start: &Snapshot,
    visited: &mut HashSet<u64>,
    tally: &mut Tally,
) -> Vec<Frame> {
    let points = choices::event_choices(&setup.world);
    let root = setup.program.root().path.clone();
    let alternatives: Vec<Vec<Alternative>> = points.iter().map(|(_, a)| a.clone()).collect();
    let mut frames = Vec::new();
    for combination in combinations(&alternatives) {
        let mut snapshot = start.clone();
        let mut decisions = Vec::new();
        for (i, choice) in combination.iter().enumerate() {
            if *choice == 0 {
                continue;
            }
            let (key, alternatives) = &points[i];
            choices::apply_event(&mut snapshot, key, &alternatives[*choice]);
            decisions.push(Decision {
                key: key.clone(),
                state: root.clone(),
                step: 0,
                nominal: alternatives[0].clone(),
                chosen: alternatives[*choice].clone(),
            });
        }
        if !visited.insert(super::hash::of(&snapshot)) {
            continue;
        }
        if !decisions.is_empty() {
            tally.states += 1;
        }
        frames.push(Frame {
            snapshot,
            decisions,
            depth: 0,
            watches: Vec::new(),
        });
    }
    frames
}

/// The whole search.
pub fn search(setup: &Setup, bounds: &Bounds) -> Result<Tally, RunError> {
    let mut runner = runner(setup)?;
    let mut tally = Tally::default();
    let mut visited = HashSet::new();
    let mut queue: std::collections::VecDeque<Frame> =
        starts(setup, runner.snapshot(), &mut visited, &mut tally).into();
    // The prelude, breadth-first, until there are enough subtrees.
    while queue.len() < SPLIT {
        let Some(frame) = queue.pop_front() else {
            break;
        };
        match visit(setup, &mut runner, frame, &mut visited, &mut tally, bounds) {
            Some(children) => queue.extend(children),
            None => {
                tally.stopped = Some("the wall-time budget (--budget)".to_string());
                return Ok(tally);
            }
        }
    }
    let frames: Vec<Frame> = queue.into();
    let results: Vec<Mutex<Option<Tally>>> = frames.iter().map(|_| Mutex::new(None)).collect();
    let next = AtomicUsize::new(0);
    let jobs = bounds.jobs.clamp(1, frames.len().max(1));
    let work = |runner: &mut Runner| loop {
        let i = next.fetch_add(1, Ordering::Relaxed);
        let Some(frame) = frames.get(i) else {
            break;
        };
        let part = subtree(setup, runner, frame.clone(), visited.clone(), bounds);
        if let Ok(mut slot) = results[i].lock() {
            *slot = Some(part);
        }
    };
    if jobs == 1 {
        work(&mut runner);
    } else {
        let failed = Mutex::new(None);
        std::thread::scope(|scope| {
            for _ in 0..jobs {
                scope.spawn(|| match self::runner(setup) {
                    Ok(mut runner) => work(&mut runner),
                    Err(e) => {
                        if let Ok(mut slot) = failed.lock() {
                            *slot = Some(e);
                        }
                    }
                });
            }
        });
        if let Some(e) = failed.into_inner().ok().flatten() {
            return Err(e);
        }
    }
    for slot in results {
        if let Some(part) = slot.into_inner().ok().flatten() {
            tally.merge(part);
        }
    }
    Ok(tally)
}
