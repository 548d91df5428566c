//! What a search may vary at each choice point the engine records, and how a choice is put
//! into a snapshot.
//!
//! ```text
//! operation call (reply r, delay d)  → {r, error e…} × {d, 0, 10·d + 1 s}   (nominal first;
//!                                       a timer that beats the late reply adds the steps
//!                                       just before it and at it)
//! delay = {min, max}                   → {r, error e…} × {min, max}  (and the timers' steps)
//! stub (port p, after a)             → {p, the linked machine's ports…} × {a, 0}
//! ```
//!
//! The `[explore]` section of the world narrows or widens both (README, "The `[explore]`
//! section").

use crate::engine::{arrival_step, ChoicePoint, Snapshot};
use crate::program::Program;
use crate::value::Value;
use crate::world::{EventSource, OperationSource, Outcome, Reply, StubEnd, World};
use lf_model::model::{BaseType, Type};
use std::collections::BTreeMap;

/// A choice point's name that stays the same across runs that reach it: an operation's n-th
/// call, or a stub's activation (its state and step).
#[derive(Clone, PartialEq, Eq, PartialOrd, Ord, Hash, Debug)]
pub enum PointKey {
    Call {
        service: String,
        operation: String,
        call: u64,
    },
    Stub {
        state: String,
        step: u64,
    },
    /// An event's source for the whole run (`[explore.events]`), chosen before it starts.
    Event {
        service: String,
        event: String,
    },
}

/// What happens at a choice point.
#[derive(Clone, PartialEq, Debug)]
pub enum Alternative {
    Reply(Reply),
    Stub(StubEnd),
    /// `None`: the world's own source; `Some(i)`: `[explore.events]`'s alternative `i`.
    Event(Option<usize>, EventSource),
}

/// A choice that differs from the world's nominal behaviour.
#[derive(Clone, PartialEq, Debug)]
pub struct Decision {
    pub key: PointKey,
    /// The state that called, or the stub.
    pub state: String,
    /// The step of the call or the stub's activation.
    pub step: u64,
    pub nominal: Alternative,
    pub chosen: Alternative,
}

impl Decision {
    /// `gripper.grasp call 1: error "…" after 0.5 s (world: success after 0.5 s)`.
    pub fn describe(&self) -> String {
        let what = match &self.key {
            PointKey::Call {
                service,
                operation,
                call,
            } => format!("{service}.{operation} call {call}"),
            PointKey::Stub { state, .. } => format!("stub {state}"),
            PointKey::Event { service, event } => format!("event {service}.{event}"),
        };
        format!(
            "{what}: {} (world: {})",
            describe(&self.chosen),
            describe(&self.nominal)
        )
    }
}

pub fn describe(alternative: &Alternative) -> String {
    match alternative {
        Alternative::Reply(reply) => format!(
            "{} {} after {} s",
            reply.outcome.status(),
            reply.outcome.value(),
            crate::trace::seconds(reply.delay_ms)
        ),
        Alternative::Stub(end) => format!(
            "port `{}` after {} s",
            end.port,
            crate::trace::seconds(end.after_ms)
        ),
        Alternative::Event(index, source) => {
            let which = index.map_or("the world's".to_string(), |i| {
                format!("alternative {}", i + 1)
            });
            format!("{which}, {}", describe_source(source))
        }
    }
}

/// `value {…}` / `at 0 s: …, 2.5 s: …`.
pub fn describe_source(source: &EventSource) -> String {
    match source {
        EventSource::Constant(value) => format!("value {value}"),
        EventSource::Timeline(points) => format!(
            "at {}",
            points
                .iter()
                .map(|(t, v)| format!("{} s: {v}", crate::trace::seconds(*t)))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        EventSource::Lua(_) => "its Lua handler".to_string(),
    }
}

/// The run-long event choices of `world` (`[explore.events]`), in key order: each event's
/// key, the world's own source and the alternatives.
pub fn event_choices(world: &World) -> Vec<(PointKey, Vec<Alternative>)> {
    world
        .explore
        .events
        .iter()
        .filter_map(|((service, event), alternatives)| {
            let own = world.events.get(&(service.clone(), event.clone()))?;
            let mut all = vec![Alternative::Event(None, own.clone())];
            all.extend(
                alternatives
                    .iter()
                    .enumerate()
                    .map(|(i, source)| Alternative::Event(Some(i), source.clone())),
            );
            Some((
                PointKey::Event {
                    service: service.clone(),
                    event: event.clone(),
                },
                all,
            ))
        })
        .collect()
}

/// Puts an event choice into a snapshot that has not started.
pub fn apply_event(snapshot: &mut Snapshot, key: &PointKey, alternative: &Alternative) {
    if let (PointKey::Event { service, event }, Alternative::Event(index, _)) = (key, alternative) {
        let key = (service.clone(), event.clone());
        match index {
            Some(i) => {
                snapshot.event_variants.insert(key, *i);
            }
            None => {
                snapshot.event_variants.remove(&key);
            }
        }
    }
}

/// A linked machine's interface, for the ports a stub of it may take.
#[derive(Clone, Debug, Default)]
pub struct StubInterface {
    pub ports: Vec<String>,
    pub result_type: Option<Type>,
}

/// The alternatives of every choice point of one search.
#[derive(Clone, Debug, Default)]
pub struct Choices {
    pub world: World,
    /// By stubbed machine name.
    pub interfaces: BTreeMap<String, StubInterface>,
    /// The runs' virtual-time bound: a late reply still comes before it (else every wait
    /// would look like a hang).
    pub max_time_ms: u64,
}

/// The default extra delays: at once, and late (ten times the world's, plus a second, but
/// within nine tenths of the time left before `max_time_ms`). When a timer beats the late
/// reply, the search adds the reply just before the timer's step and in it
/// (`search::Watch`). (Later replies by default cost too much: timers polled with `os.clock`
/// keep idle steps from being skipped; `[explore] delays` reaches them.)
pub fn default_delays(nominal_ms: u64, left_ms: u64) -> Vec<u64> {
    let late = nominal_ms
        .saturating_mul(10)
        .saturating_add(1000)
        .min(left_ms / 10 * 9);
    if late > nominal_ms {
        vec![0, late]
    } else {
        vec![0]
    }
}

impl Choices {
    /// Every way `point` can go, the world's nominal way first, without repeats.
    pub fn alternatives(&self, point: &ChoicePoint) -> Vec<Alternative> {
        match point {
            ChoicePoint::Operation {
                service,
                operation,
                reply,
                step,
                ..
            } => self
                .replies(service, operation, reply, *step)
                .into_iter()
                .map(Alternative::Reply)
                .collect(),
            ChoicePoint::Stub { machine, end, .. } => self
                .stub_ends(machine, end)
                .into_iter()
                .map(Alternative::Stub)
                .collect(),
        }
    }

    /// `step`: the call's (Δ = 1 ms in searches).
    fn replies(&self, service: &str, operation: &str, nominal: &Reply, step: u64) -> Vec<Reply> {
        let key = (service.to_string(), operation.to_string());
        let spec = &self.world.explore;
        let own = spec.operations.get(&key);
        let extra = own
            .and_then(|o| o.delays_ms.clone())
            .or_else(|| spec.delays_ms.clone())
            .unwrap_or_else(|| match nominal.latest_ms {
                // A range: its two ends (and, found on the way, the competing timers' steps).
                Some(latest) => vec![latest],
                None => default_delays(nominal.delay_ms, self.max_time_ms.saturating_sub(step)),
            });
        let delays = unique(std::iter::once(nominal.delay_ms).chain(extra));
        let mut outcomes = vec![nominal.outcome.clone()];
        if spec.may_fail(&key) && matches!(nominal.outcome, Outcome::Success(_)) {
            outcomes.extend(self.errors(&key).into_iter().map(Outcome::Error));
        }
        let mut replies = Vec::new();
        for outcome in &outcomes {
            for delay_ms in &delays {
                let reply = Reply {
                    delay_ms: *delay_ms,
                    outcome: outcome.clone(),
                    latest_ms: None,
                };
                if !replies.contains(&reply) {
                    replies.push(reply);
                }
            }
        }
        replies
    }

    /// The error values to try: `[explore]`'s, else the world's own, else one fitting the
    /// descriptor's error type, else a text naming the choice.
    fn errors(&self, key: &(String, String)) -> Vec<Value> {
        if let Some(own) = self.world.explore.operations.get(key) {
            if !own.errors.is_empty() {
                return own.errors.clone();
            }
        }
        let text = format!("explore: {}.{} failed", key.0, key.1);
        if let Some(OperationSource::Replies(replies)) = self.world.operations.get(key) {
            let given: Vec<Value> = replies
                .iter()
                .filter_map(|r| match &r.outcome {
                    Outcome::Error(v) => Some(v.clone()),
                    Outcome::Success(_) => None,
                })
                .collect();
            if !given.is_empty() {
                return unique(given);
            }
        }
        let described = self
            .world
            .descriptors
            .get(&key.0)
            .and_then(|d| d.operation(&key.1))
            .map(|d| exemplar(&d.error, &text));
        vec![described.unwrap_or(Value::String(text))]
    }

    fn stub_ends(&self, machine: &str, nominal: &StubEnd) -> Vec<StubEnd> {
        let spec = self.world.explore.stubs.get(machine);
        let interface = self.interfaces.get(machine);
        let ports = unique(
            std::iter::once(nominal.port.clone())
                .chain(interface.into_iter().flat_map(|i| i.ports.iter().cloned()))
                .chain(spec.into_iter().flat_map(|s| s.ports.iter().cloned())),
        );
        let earlier = spec.and_then(|s| s.earlier).unwrap_or(true);
        let times = if earlier {
            unique([nominal.after_ms, 0])
        } else {
            vec![nominal.after_ms]
        };
        let mut ends = Vec::new();
        for port in &ports {
            let result = if *port == nominal.port {
                nominal.result.clone()
            } else {
                let text = format!("explore: {machine} left through {port}");
                interface
                    .and_then(|i| i.result_type.as_ref())
                    .map_or(Value::Nil, |ty| exemplar(ty, &text))
            };
            for after_ms in &times {
                ends.push(StubEnd {
                    port: port.clone(),
                    after_ms: *after_ms,
                    result: result.clone(),
                });
            }
        }
        ends
    }
}

/// The key of `point` (for pins and reports) and the path of its state.
pub fn key(program: &Program, point: &ChoicePoint) -> (PointKey, String, u64) {
    match point {
        ChoicePoint::Operation {
            node,
            service,
            operation,
            call,
            step,
            ..
        } => (
            PointKey::Call {
                service: service.clone(),
                operation: operation.clone(),
                call: *call,
            },
            program.node(*node).path.clone(),
            *step,
        ),
        ChoicePoint::Stub { node, step, .. } => {
            let state = program.node(*node).path.clone();
            (
                PointKey::Stub {
                    state: state.clone(),
                    step: *step,
                },
                state,
                *step,
            )
        }
    }
}

pub fn nominal(point: &ChoicePoint) -> Alternative {
    match point {
        ChoicePoint::Operation { reply, .. } => Alternative::Reply(reply.clone()),
        ChoicePoint::Stub { end, .. } => Alternative::Stub(end.clone()),
    }
}

/// The points of one step that still matter: a later call of the same operation by the same
/// state in the step replaces the earlier one (the engine keeps one call per operation).
pub fn effective(points: Vec<ChoicePoint>) -> Vec<ChoicePoint> {
    let mut kept: Vec<ChoicePoint> = Vec::new();
    for point in points {
        if let ChoicePoint::Operation {
            node,
            service,
            operation,
            ..
        } = &point
        {
            kept.retain(|p| {
                !matches!(p, ChoicePoint::Operation { node: n, service: s, operation: o, .. }
                    if n == node && s == service && o == operation)
            });
        }
        kept.push(point);
    }
    kept
}

/// Puts `alternative` into `snapshot` for `point`; false when it no longer applies (the state
/// was left, or activated again, in the same step).
pub fn apply(
    snapshot: &mut Snapshot,
    point: &ChoicePoint,
    alternative: &Alternative,
    step_ms: u64,
) -> bool {
    match (point, alternative) {
        (
            ChoicePoint::Operation {
                node,
                service,
                operation,
                step,
                ..
            },
            Alternative::Reply(reply),
        ) => {
            let instance = &mut snapshot.instances[node.index()];
            let Some(call) = instance
                .operations
                .iter_mut()
                .find(|o| o.service == *service && o.operation == *operation)
            else {
                return false;
            };
            call.reply_step = arrival_step(*step, reply.delay_ms, step_ms);
            call.reply = reply.clone();
            true
        }
        (ChoicePoint::Stub { node, step, .. }, Alternative::Stub(end)) => {
            let instance = &mut snapshot.instances[node.index()];
            if instance.stub.is_none() || !instance.active {
                return false;
            }
            instance.stub = Some((arrival_step(*step, end.after_ms, step_ms), end.clone()));
            true
        }
        _ => false,
    }
}

/// A value that fits `ty`, its strings saying `text` (an error or a stub's result).
pub fn exemplar(ty: &Type, text: &str) -> Value {
    match ty {
        Type::Base(BaseType::String) => Value::String(text.to_string()),
        Type::Base(BaseType::Bool) => Value::Bool(false),
        Type::Base(BaseType::Int | BaseType::Float) => Value::Number(0.0),
        Type::Struct(fields) => Value::Struct(
            fields
                .iter()
                .map(|(name, ty)| (name.to_string(), exemplar(ty, text)))
                .collect(),
        ),
        Type::Array {
            length,
            element_type,
        } => Value::Array(
            (0..length.unwrap_or(0))
                .map(|_| exemplar(element_type, text))
                .collect(),
        ),
    }
}

fn unique<T: PartialEq>(items: impl IntoIterator<Item = T>) -> Vec<T> {
    let mut out: Vec<T> = Vec::new();
    for item in items {
        if !out.contains(&item) {
            out.push(item);
        }
    }
    out
}
