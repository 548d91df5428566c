//! Checking the world's `[[property]]`s after every step ([`crate::properties`]).
//!
//! Conditions are evaluated in the root state's scope without changing the run (the events a
//! condition reads are not recorded as read, nothing is memoised). `eventually` keeps whether
//! its target was reached in the snapshot (`Snapshot::properties_met`), so that a search's
//! visited states and the debugger's history include it.

use super::{Runner, Snapshot};
use crate::program::Program;
use crate::properties::{broken, Condition, Rule, Target};
use crate::source::Place;
use crate::trace::{seconds, End, ErrorKind, RunError};

impl Runner {
    /// Ends the run with an error when a property is broken after the step that just ran.
    pub(super) fn check_properties(&mut self) {
        let world = self.shared.world.clone();
        if world.properties.is_empty() || matches!(self.state.snapshot.end, Some(End::Error(_))) {
            return;
        }
        let time_ms = self.time_ms();
        for (index, property) in world.properties.iter().enumerate() {
            let why = match &property.rule {
                Rule::Always(condition) => match self.holds(index, condition) {
                    Ok(true) => None,
                    Ok(false) => Some(format!(
                        "`{}` is false at {} s",
                        condition.text(),
                        seconds(time_ms)
                    )),
                    Err(e) => Some(format!("`{}` cannot be evaluated: {e}", condition.text())),
                },
                Rule::Never(condition) => match self.holds(index, condition) {
                    Ok(false) => None,
                    Ok(true) => Some(format!(
                        "`{}` is true at {} s",
                        condition.text(),
                        seconds(time_ms)
                    )),
                    Err(e) => Some(format!("`{}` cannot be evaluated: {e}", condition.text())),
                },
                Rule::Eventually { target, within_ms } => {
                    self.eventually(index, target, *within_ms)
                }
            };
            if let Some(why) = why {
                self.state.snapshot.end = Some(End::Error(RunError {
                    message: broken(property, &why),
                    state: self.shared.program.root().path.clone(),
                    place: Some(Place::World(property.place.clone())),
                    kind: ErrorKind::Property,
                }));
                return;
            }
        }
    }

    fn holds(&mut self, index: usize, condition: &Condition) -> Result<bool, String> {
        let value = match condition {
            Condition::Lf { expr, .. } => {
                let seen = self.state.snapshot.seen_events.clone();
                let events = self.state.events.len();
                let value = self.eval_in(Program::ROOT, expr);
                self.state.snapshot.seen_events = seen;
                self.state.events.truncate(events);
                let native = self.state.take_error();
                value.map_err(|e| native.map_or(e, |n| n.message))
            }
            Condition::Lua { code, expression } => {
                let chunk = format!("=property#{}", index + 1);
                self.eval_lua_cached(Program::ROOT, &chunk, code, *expression)
            }
        }?;
        Ok(value.truthy())
    }

    /// Why an `eventually` is broken now, if it is.
    fn eventually(&mut self, index: usize, target: &Target, within_ms: u64) -> Option<String> {
        let snapshot = &self.state.snapshot;
        if snapshot.properties_met.get(index).copied().unwrap_or(false) {
            return None;
        }
        let late = self.time_ms() > within_ms;
        let reached = match target {
            Target::Port(port) => {
                matches!(&snapshot.end, Some(End::Port { port: p, .. }) if p == port)
            }
            Target::State(path) => {
                let program = &self.shared.program;
                let Some(id) = program.find(&program.full_path(path)) else {
                    return Some(format!(
                        "it names state `{}`, which the machine does not have",
                        program.full_path(path)
                    ));
                };
                snapshot.ever_active.contains(&id)
            }
        } && !late;
        if reached {
            let met = &mut self.state.snapshot.properties_met;
            if met.len() <= index {
                met.resize(index + 1, false);
            }
            met[index] = true;
            return None;
        }
        match &self.state.snapshot.end {
            Some(End::Port { port, .. }) => Some(format!(
                "{} was not reached: the root left through `{port}` at {} s",
                target.describe(),
                seconds(self.time_ms())
            )),
            _ if late => Some(format!(
                "{} was not reached within {} s",
                target.describe(),
                seconds(within_ms)
            )),
            _ => None,
        }
    }
}

/// Whether idle steps may be skipped with these properties: a property is evaluated after
/// executed steps only, so it must not read what changes in skipped ones (the clock, a world
/// Lua handler of `t`).
pub(crate) fn allow_skipping(world: &crate::world::World) -> bool {
    let lua_property = world.properties.iter().any(|p| {
        matches!(
            &p.rule,
            Rule::Always(Condition::Lua { .. }) | Rule::Never(Condition::Lua { .. })
        )
    });
    let handlers = world
        .events
        .values()
        .any(|e| matches!(e, crate::world::EventSource::Lua(_)));
    let reads_handlers = handlers && !world.properties.is_empty();
    !lua_property && !reads_handlers
}

/// The snapshot's `eventually` flags start all unmet.
pub(crate) fn initial(snapshot: &mut Snapshot, world: &crate::world::World) {
    snapshot.properties_met = vec![false; world.properties.len()];
}
