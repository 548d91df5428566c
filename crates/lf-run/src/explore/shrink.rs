//! Replaying a run with some choices pinned, and shrinking a counterexample to a shortest
//! choice sequence that still breaks the same way.

use super::checks::{self, Finding};
use super::choices::{self, Alternative, Decision};
use super::search::runner;
use super::Setup;
use crate::engine::ChoicePoint;
use crate::trace::{End, EventKind, RunError, TraceEvent};
use crate::world::{Reply, StubEnd};

/// One run from the start with choices pinned.
#[derive(Clone, Debug)]
pub struct Replay {
    pub end: End,
    pub time_ms: u64,
    pub trace: Vec<TraceEvent>,
    /// Trace lines where a pinned choice was taken, and what it was.
    pub marks: Vec<(usize, String)>,
    /// The pins that applied, in the order they were met.
    pub used: Vec<Decision>,
    /// Every call's reply (pinned or the world's), in call order: (service, operation, reply).
    pub calls: Vec<(String, String, Reply)>,
    /// Every stub's end: (machine, activation time ms, end).
    pub stubs: Vec<(String, u64, StubEnd)>,
    pub finding: Option<Finding>,
}

pub fn replay(setup: &Setup, pins: &[Decision]) -> Result<Replay, RunError> {
    let mut runner = runner(setup)?;
    let program = setup.program.clone();
    let step_ms = runner.step_ms();
    let mut trace = Vec::new();
    let mut replay = Replay {
        end: End::TimedOut,
        time_ms: 0,
        trace: Vec::new(),
        marks: Vec::new(),
        used: Vec::new(),
        calls: Vec::new(),
        stubs: Vec::new(),
        finding: None,
    };
    for pin in pins {
        if matches!(pin.key, super::choices::PointKey::Event { .. }) {
            choices::apply_event(&mut runner.state.snapshot, &pin.key, &pin.chosen);
            replay.marks.push((0, choices::describe(&pin.chosen)));
            replay.used.push(pin.clone());
        }
    }
    let mut first = true;
    while runner.end().is_none() {
        let events = if first {
            runner.start()
        } else {
            runner.advance()
        };
        first = false;
        let step_start = trace.len();
        trace.extend(events);
        for point in choices::effective(runner.take_choice_points()) {
            let (key, state, step) = choices::key(&program, &point);
            let nominal = choices::nominal(&point);
            let pinned = pins.iter().find(|d| d.key == key).map(|d| d.chosen.clone());
            let mut taken = nominal.clone();
            if let Some(chosen) = pinned {
                if choices::apply(&mut runner.state.snapshot, &point, &chosen, step_ms) {
                    let line = mark_line(&trace[step_start..], &point, &state)
                        .map_or(trace.len().saturating_sub(1), |i| step_start + i);
                    replay.marks.push((line, choices::describe(&chosen)));
                    replay.used.push(Decision {
                        key,
                        state,
                        step,
                        nominal,
                        chosen: chosen.clone(),
                    });
                    taken = chosen;
                }
            }
            match (&point, taken) {
                (
                    ChoicePoint::Operation {
                        service, operation, ..
                    },
                    Alternative::Reply(reply),
                ) => replay
                    .calls
                    .push((service.clone(), operation.clone(), reply)),
                (ChoicePoint::Stub { machine, step, .. }, Alternative::Stub(end)) => {
                    replay.stubs.push((machine.clone(), step * step_ms, end))
                }
                _ => {}
            }
        }
    }
    replay.end = runner.end().cloned().unwrap_or(End::TimedOut);
    replay.time_ms = runner.time_ms();
    replay.finding = checks::of_end(
        &program,
        &setup.world,
        runner.snapshot(),
        &replay.end,
        replay.time_ms,
    );
    replay.trace = trace;
    Ok(replay)
}

/// The trace line of a choice point: its `call`, or the stub's activation.
fn mark_line(step_events: &[TraceEvent], point: &ChoicePoint, state: &str) -> Option<usize> {
    step_events.iter().rposition(|e| {
        e.state == state
            && match (&e.kind, point) {
                (
                    EventKind::Call {
                        service, operation, ..
                    },
                    ChoicePoint::Operation {
                        service: s,
                        operation: o,
                        ..
                    },
                ) => service == s && operation == o,
                (EventKind::Activate { .. }, ChoicePoint::Stub { .. }) => true,
                _ => false,
            }
    })
}

fn breaks(replay: &Replay, identity: &str) -> bool {
    replay
        .finding
        .as_ref()
        .is_some_and(|f| f.identity == identity)
}

/// A simpler way of the same choice: the chosen outcome or port at the world's time.
fn simpler(decision: &Decision) -> Option<Alternative> {
    match (&decision.nominal, &decision.chosen) {
        (Alternative::Reply(nominal), Alternative::Reply(chosen))
            if chosen.outcome != nominal.outcome && chosen.delay_ms != nominal.delay_ms =>
        {
            Some(Alternative::Reply(Reply {
                delay_ms: nominal.delay_ms,
                outcome: chosen.outcome.clone(),
                latest_ms: None,
            }))
        }
        (Alternative::Stub(nominal), Alternative::Stub(chosen))
            if chosen.port != nominal.port && chosen.after_ms != nominal.after_ms =>
        {
            Some(Alternative::Stub(StubEnd {
                after_ms: nominal.after_ms,
                ..chosen.clone()
            }))
        }
        _ => None,
    }
}

/// Drops choices (and simplifies the rest) while the run still breaks as `identity`; the
/// result is 1-minimal: no single choice can be dropped or simplified.
pub fn shrink(setup: &Setup, decisions: &[Decision], identity: &str) -> Result<Replay, RunError> {
    let mut best = replay(setup, decisions)?;
    if !breaks(&best, identity) {
        return Ok(best);
    }
    'outer: loop {
        for i in 0..best.used.len() {
            let mut fewer = best.used.clone();
            fewer.remove(i);
            let candidate = replay(setup, &fewer)?;
            if breaks(&candidate, identity) {
                best = candidate;
                continue 'outer;
            }
        }
        for i in 0..best.used.len() {
            let Some(alternative) = simpler(&best.used[i]) else {
                continue;
            };
            let mut plainer = best.used.clone();
            plainer[i].chosen = alternative;
            let candidate = replay(setup, &plainer)?;
            if breaks(&candidate, identity) {
                best = candidate;
                continue 'outer;
            }
        }
        return Ok(best);
    }
}
