//! What every explored run is checked for when it ends: a hang (no root port within the
//! virtual time), a run-time error, the result rule (a port named like an error left with
//! an empty `error_cause`), and the user's properties (the engine ends a run that breaks one
//! with an error of kind `property`).

use crate::engine::{place, Snapshot};
use crate::program::{NodeKind, Program};
use crate::source::{Part, Place};
use crate::trace::{seconds, End, ErrorKind};
use crate::value::Value;
use crate::world::World;

#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Debug)]
pub enum Kind {
    Hang,
    Error,
    Result,
    /// A `[[property]]` of the world or the test does not hold.
    Property,
}

impl Kind {
    pub fn name(self) -> &'static str {
        match self {
            Kind::Hang => "hang",
            Kind::Error => "error",
            Kind::Result => "result",
            Kind::Property => "property",
        }
    }
}

/// A violation of one run, before the search adds its choices and trace.
#[derive(Clone, PartialEq, Debug)]
pub struct Finding {
    pub kind: Kind,
    pub message: String,
    /// The state it is about (the erring state, the root for a result, the first waiting state
    /// for a hang).
    pub state: String,
    pub place: Option<Place>,
    /// For a hang: the states that wait and on what.
    pub waits: Vec<Wait>,
    /// Two runs break the same way when their identities are equal (one report per identity).
    pub identity: String,
}

/// An active state of a hung run with nothing active below it.
#[derive(Clone, PartialEq, Debug)]
pub struct Wait {
    pub state: String,
    /// Its ports (none fired) and where their conditions are written.
    pub ports: Vec<(String, Option<Place>)>,
    /// Its operations: `gripper.grasp: no reply yet` / `replied error`.
    pub operations: Vec<String>,
}

/// Whether a port's name says it is an error exit (`Error`, `error`, `grasp_error`).
pub fn is_error_port(port: &str) -> bool {
    port.to_lowercase().contains("error")
}

/// The violation shown by a run that ended as `end` at `time_ms` in `snapshot`, if any.
pub fn of_end(
    program: &Program,
    world: &World,
    snapshot: &Snapshot,
    end: &End,
    time_ms: u64,
) -> Option<Finding> {
    match end {
        End::Error(error) if error.kind == ErrorKind::Property => Some(Finding {
            kind: Kind::Property,
            message: error.message.clone(),
            state: error.state.clone(),
            place: error.place.clone(),
            waits: Vec::new(),
            // One report per property, whenever and however it broke.
            identity: format!(
                "property {}",
                error
                    .place
                    .as_ref()
                    .map(|p| p.to_string())
                    .unwrap_or_default()
            ),
        }),
        End::Error(error) => Some(Finding {
            kind: Kind::Error,
            message: error.message.clone(),
            state: error.state.clone(),
            place: error.place.clone(),
            waits: Vec::new(),
            identity: format!(
                "error {} {} {}",
                error.state,
                error
                    .place
                    .as_ref()
                    .map(|p| p.to_string())
                    .unwrap_or_default(),
                error.message
            ),
        }),
        End::TimedOut => {
            let waits = waits(program, snapshot);
            let names: Vec<&str> = waits.iter().map(|w| w.state.as_str()).collect();
            let first = waits.first();
            Some(Finding {
                kind: Kind::Hang,
                message: format!(
                    "no root port within {} s; waiting: {}",
                    seconds(time_ms),
                    if names.is_empty() {
                        "nothing".to_string()
                    } else {
                        names.join(", ")
                    }
                ),
                state: first.map_or(program.root().path.clone(), |w| w.state.clone()),
                place: first.and_then(|w| w.ports.iter().find_map(|(_, p)| p.clone())),
                identity: format!("hang {}", names.join(" ")),
                waits,
            })
        }
        End::Port { port, result } => {
            // Only machines whose result can say why: a `resultType` with `error_cause`.
            let declares_cause = program.root().state().is_some_and(|s| {
                matches!(&s.state.result_type, lf_model::model::Type::Struct(fields)
                    if fields.contains_key("error_cause"))
            });
            if !world.explore.checks_error_cause() || !is_error_port(port) || !declares_cause {
                return None;
            }
            let cause = result.field("error_cause");
            let empty = match cause {
                None | Some(Value::Nil) => true,
                Some(Value::String(text)) => text.trim().is_empty(),
                Some(_) => false,
            };
            if !empty {
                return None;
            }
            let root = program.root();
            let index = root
                .state()
                .and_then(|s| s.state.ports.iter().position(|p| p.name == *port));
            Some(Finding {
                kind: Kind::Result,
                message: format!(
                    "left through `{port}` with an empty `error_cause` (result {result})"
                ),
                state: root.path.clone(),
                place: index.and_then(|i| place(program, Program::ROOT, Part::Port(i), None)),
                waits: Vec::new(),
                identity: format!("result {port}"),
            })
        }
    }
}

/// The active states with nothing active below them, and what each waits on.
pub fn waits(program: &Program, snapshot: &Snapshot) -> Vec<Wait> {
    let mut out = Vec::new();
    for (index, node) in program.nodes.iter().enumerate() {
        let instance = &snapshot.instances[index];
        if !instance.active {
            continue;
        }
        let busy_below = node.state().is_some_and(|s| {
            s.children
                .iter()
                .any(|c| snapshot.instances[c.index()].active)
        });
        if busy_below {
            continue;
        }
        let id = crate::program::NodeId(index as u32);
        let ports = match &node.kind {
            NodeKind::State(state) => state
                .state
                .ports
                .iter()
                .enumerate()
                .map(|(i, p)| (p.name.clone(), place(program, id, Part::Port(i), None)))
                .collect(),
            _ => Vec::new(),
        };
        let operations = instance
            .operations
            .iter()
            .map(|o| {
                let status = if o.reply_step > snapshot.step {
                    "no reply yet".to_string()
                } else {
                    format!("replied {}", o.reply.outcome.status())
                };
                format!("{}.{}: {status}", o.service, o.operation)
            })
            .collect();
        out.push(Wait {
            state: node.path.clone(),
            ports,
            operations,
        });
    }
    out
}
