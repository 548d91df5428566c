//! Idle-step skipping (issue 26): when a step changed nothing (no trace event, the snapshot
//! equal but for the step number), every later step is the same function of the same snapshot
//! until one of its time-dependent inputs changes, so the clock can jump to the first step at
//! which one may: a pending reply, a stub's end, a timeline's next point, the run's timeout,
//! an unmet `eventually` property's deadline, or the first millisecond at which a world Lua handler of `t` the step read gives another
//! value (the handlers are called for each skipped step; they are cheap next to a step).
//!
//! What a step reads of time is recorded in [`Reads`] (natives and event reads). A step that
//! read the clock (`os.clock`, `os.time`) is never skipped, nor are runs whose scripts keep
//! state outside the snapshot (a library table, `math.random`). `Runner::step` never skips
//! (the debugger's unit); `Runner::advance` and `Runner::run` do.

use super::{EventKey, Runner, Shared, Snapshot};
use crate::lua;
use crate::value::Value;
use crate::world::{EventSource, World};

/// The time-dependent inputs a step read.
#[derive(Clone, Debug, Default)]
pub(crate) struct Reads {
    /// `os.clock()` or `os.time()` was called.
    pub(crate) clock: bool,
    /// Events computed by a world Lua handler, with the value they had.
    pub(crate) handlers: Vec<(EventKey, Value)>,
}

impl Reads {
    pub(crate) fn event(
        &mut self,
        shared: &Shared,
        snapshot: &Snapshot,
        key: &EventKey,
        value: &Value,
    ) {
        let from_handler = shared
            .events
            .get(&key.0)
            .and_then(|events| events.get(&key.1))
            .is_some_and(|(_, own)| {
                matches!(
                    super::event_source(shared, snapshot, key, own),
                    EventSource::Lua(_)
                )
            });
        if from_handler && !self.handlers.iter().any(|(k, _)| k == key) {
            self.handlers.push((key.clone(), value.clone()));
        }
    }
}

/// Whether a run's steps may be skipped at all: no script or world handler keeps state outside
/// the snapshot (a shared library table, the random generator's state).
pub(crate) fn allowed(program: &crate::program::Program, world: &World) -> bool {
    !super::lua_sources(program, world)
        .any(|code| lua::may_share_state(code) || lua::may_be_random(code))
}

impl Runner {
    /// The first step after `step` at which something the machine reads may change, not
    /// counting world Lua handlers (`None`: nothing ever will but the timeout).
    fn next_change(&self, step: u64) -> Option<u64> {
        let step_ms = self.shared.step_ms;
        let snapshot = &self.state.snapshot;
        let replies = snapshot
            .instances
            .iter()
            .filter(|i| i.active)
            .flat_map(|i| i.operations.iter().map(|o| o.reply_step));
        let stubs = snapshot
            .instances
            .iter()
            .filter(|i| i.active)
            .filter_map(|i| i.stub.as_ref().map(|(at, _)| *at));
        let now_ms = step * step_ms;
        let timelines = self
            .shared
            .world
            .events
            .iter()
            .map(|(key, own)| super::event_source(&self.shared, snapshot, key, own))
            .filter_map(|source| match source {
                EventSource::Timeline(points) => points
                    .iter()
                    .map(|(t, _)| *t)
                    .find(|t| *t > now_ms)
                    .map(|t| t.div_ceil(step_ms)),
                _ => None,
            });
        // The first step past an unmet `eventually`'s deadline, where it breaks.
        let deadlines = self
            .shared
            .world
            .properties
            .iter()
            .enumerate()
            .filter(|(i, _)| !snapshot.properties_met.get(*i).copied().unwrap_or(false))
            .filter_map(|(_, p)| match p.rule {
                crate::properties::Rule::Eventually { within_ms, .. } => {
                    Some(within_ms / step_ms + 1)
                }
                _ => None,
            });
        replies
            .chain(stubs)
            .chain(timelines)
            .chain(deadlines)
            .filter(|at| *at > step)
            .min()
    }

    /// After an idle step: moves the clock to just before the next step that can differ.
    pub(super) fn skip_idle(&mut self) {
        let reads = std::mem::take(&mut self.state.reads);
        if reads.clock {
            return;
        }
        let step = self.state.snapshot.step;
        let step_ms = self.shared.step_ms;
        // The step after which the run times out (`Runner::step`'s check).
        let timeout = self.options.max_time_ms.div_ceil(step_ms).max(step + 1);
        let limit = self.next_change(step).map_or(timeout, |at| at.min(timeout));
        let mut target = step + 1;
        if reads.handlers.is_empty() {
            target = limit;
        }
        while target < limit && self.handlers_unchanged(&reads.handlers, target) {
            target += 1;
        }
        self.state.snapshot.step = target - 1;
    }

    /// Whether every handler-computed event gives at `step` the value it gave before.
    fn handlers_unchanged(&self, handlers: &[(EventKey, Value)], step: u64) -> bool {
        let t = Value::Number((step * self.shared.step_ms) as f64 / 1000.0);
        handlers.iter().all(|(key, value)| {
            let Some((_, EventSource::Lua(handler))) =
                self.shared.events.get(&key.0).and_then(|e| e.get(&key.1))
            else {
                return false;
            };
            self.handler(&handler.chunk, &[("t", t.clone())])
                .is_ok_and(|now| now == *value)
        })
    }
}
