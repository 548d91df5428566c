//! Script calls and conditions that are not run again when their inputs did not change.
//!
//! A state's script is a function of what it reads: the state's `parameter`, `result`,
//! `variable` and Lua globals, and what its natives return (`child(…)`, `service(…).event(…)`,
//! operation fields, the virtual clock). While a script runs, its natives write a [`Tape`]:
//! each read with the value it gave, each effect (`setResult`, `setVariable`, `print`, an
//! event's first read) in order. The next call of the same script part first re-reads
//! everything on the tape (in Rust, without side effects); when every value is the same, the
//! call would run the same way, so the effects are replayed instead of running Lua.
//!
//! Conditions (evaluated in Rust) are memoised the same way: a condition whose reads (its
//! state's data, child ports and results, events, operation fields) give what they gave last
//! time has the same value; only the first reads of events (trace events) are replayed.
//!
//! Not memoised (the run is exactly as without the cache):
//! - a call that calls an operation (its reply depends on the call count), raises an error,
//!   or whose natives failed (even when the script caught the error with `pcall`);
//! - a script that may use `math.random` ([`lua::may_be_random`]);
//! - every script of a run in which some script or world handler may write a table that all
//!   scripts share ([`lua::may_share_state`]): then a script's outcome could depend on more
//!   than its tape.

use super::{emit_event_read, EventKey, RunState, Shared};
use crate::lua;
use crate::program::NodeId;
use crate::value::Value;

/// A state's own data, as a condition reads it.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Own {
    Parameter,
    Result,
    Variable,
}

/// One read or effect of a script call or condition, in the order it happened.
#[derive(Clone, Debug)]
pub(crate) enum Access {
    Own {
        data: Own,
        value: Value,
    },
    ChildResult {
        child: NodeId,
        value: Value,
    },
    ChildPort {
        child: NodeId,
        port: String,
        value: bool,
    },
    /// An event read (also an effect: its first read is a trace event).
    Event {
        key: EventKey,
        value: Value,
    },
    OperationField {
        service: String,
        operation: String,
        field: String,
        value: Value,
    },
    /// `os.time()` / `os.clock()` at this virtual time.
    Time {
        ms: u64,
    },
    SetResult(Value),
    SetVariable(Value),
    Print(String),
}

/// What a running script's natives record.
#[derive(Default, Debug)]
pub(crate) struct Tape {
    pub accesses: Vec<Access>,
    /// Set when the call must not be memoised.
    pub spoiled: bool,
}

impl Tape {
    pub fn push(&mut self, access: Access) {
        if !self.spoiled {
            self.accesses.push(access);
        }
    }

    pub fn spoil(&mut self) {
        self.spoiled = true;
        self.accesses.clear();
    }
}

/// The last memoisable call of one script part.
#[derive(Debug)]
pub(crate) struct Memo {
    pub parameter: Value,
    pub result: Value,
    pub variable: Value,
    pub globals: Vec<(String, Value)>,
    pub accesses: Vec<Access>,
    pub globals_after: Vec<(String, Value)>,
}

/// Re-reads `memo`'s inputs for state `node` now; `true` when all are the same as then.
/// `same_event` says whether an event has the given value now (a Lua handler may run).
pub(crate) fn unchanged(
    memo: &Memo,
    shared: &Shared,
    state: &RunState,
    node: NodeId,
    same_event: &mut dyn FnMut(&EventKey, &Value) -> bool,
) -> bool {
    let instance = &state.snapshot.instances[node.index()];
    instance.parameter == memo.parameter
        && instance.result == memo.result
        && instance.variable == memo.variable
        && instance.globals == memo.globals
        && reads_unchanged(&memo.accesses, shared, state, node, same_event)
}

/// Whether every read of `accesses` gives the same value now.
pub(crate) fn reads_unchanged(
    accesses: &[Access],
    shared: &Shared,
    state: &RunState,
    node: NodeId,
    same_event: &mut dyn FnMut(&EventKey, &Value) -> bool,
) -> bool {
    let instances = &state.snapshot.instances;
    accesses.iter().all(|access| match access {
        Access::Own { data, value } => {
            let instance = &instances[node.index()];
            *value
                == *match data {
                    Own::Parameter => &instance.parameter,
                    Own::Result => &instance.result,
                    Own::Variable => &instance.variable,
                }
        }
        Access::ChildResult { child, value } => instances[child.index()].result == *value,
        Access::ChildPort { child, port, value } => {
            let child = &instances[child.index()];
            (!child.active && child.left_through.as_deref() == Some(port.as_str())) == *value
        }
        Access::Event { key, value } => same_event(key, value),
        Access::OperationField {
            service,
            operation,
            field,
            value,
        } => super::operation_field(shared, state, node, service, operation, field)
            .is_ok_and(|now| now == *value),
        Access::Time { ms } => state.snapshot.step * shared.step_ms == *ms,
        Access::SetResult(_) | Access::SetVariable(_) | Access::Print(_) => true,
    })
}

/// Applies `memo`'s effects to state `node` as the call made them.
pub(crate) fn replay(memo: &Memo, shared: &Shared, state: &mut RunState, node: NodeId) {
    for access in &memo.accesses {
        match access {
            Access::Event { key, value } => emit_event_read(shared, state, node, key, value),
            Access::SetResult(value) => super::store_result(shared, state, node, value.clone()),
            Access::SetVariable(value) => {
                state.snapshot.instances[node.index()].variable = value.clone()
            }
            Access::Print(text) => super::push_print(shared, state, node, text.clone()),
            Access::Own { .. }
            | Access::ChildResult { .. }
            | Access::ChildPort { .. }
            | Access::OperationField { .. }
            | Access::Time { .. } => {}
        }
    }
    let instance = &mut state.snapshot.instances[node.index()];
    if instance.globals != memo.globals_after {
        instance.globals = memo.globals_after.clone();
    }
}

/// Replays the first reads of events among `accesses` (a memoised condition's only effects).
pub(crate) fn replay_reads(
    accesses: &[Access],
    shared: &Shared,
    state: &mut RunState,
    node: NodeId,
) {
    for access in accesses {
        if let Access::Event { key, value } = access {
            emit_event_read(shared, state, node, key, value);
        }
    }
}

/// Whether scripts of a run may be memoised at all: no script (`scripts`) nor world handler may
/// write state that every script sees.
pub(crate) fn allowed<'a>(mut codes: impl Iterator<Item = &'a str>) -> bool {
    !codes.any(lua::may_share_state)
}
