//! What a run reports: trace events in virtual time, the end of a run and run-time errors.
//! Events are plain data, so the CLI renders them and a debugger can stream them.

use crate::source::Place;
use crate::value::Value;
use serde_json::json;
use std::fmt;

/// One thing that happened at a step.
#[derive(Clone, PartialEq, Debug)]
pub struct TraceEvent {
    pub step: u64,
    /// Virtual time in milliseconds.
    pub time_ms: u64,
    /// The state (dotted path from the root) it happened in.
    pub state: String,
    pub kind: EventKind,
}

#[derive(Clone, PartialEq, Debug)]
pub enum EventKind {
    /// The state was activated with this parameter.
    Activate { parameter: Value },
    /// The state was left through `port` (`None`: pre-empted by its parent's port).
    Exit { port: Option<String> },
    /// `service(s).operation(o).call(request)`.
    Call {
        service: String,
        operation: String,
        request: Value,
    },
    /// The world's reply became visible.
    Reply {
        service: String,
        operation: String,
        status: String,
        value: Value,
    },
    /// An event the run read for the first time, with its value then.
    Event {
        service: String,
        event: String,
        value: Value,
    },
    /// A `print` or `printf` line.
    Print { text: String },
    /// The state's result changed.
    Result { value: Value },
}

impl EventKind {
    pub fn name(&self) -> &'static str {
        match self {
            EventKind::Activate { .. } => "activate",
            EventKind::Exit { .. } => "exit",
            EventKind::Call { .. } => "call",
            EventKind::Reply { .. } => "reply",
            EventKind::Event { .. } => "event",
            EventKind::Print { .. } => "print",
            EventKind::Result { .. } => "result",
        }
    }
}

/// Seconds with millisecond precision, as the trace prints them.
pub fn seconds(time_ms: u64) -> f64 {
    time_ms as f64 / 1000.0
}

impl TraceEvent {
    /// The `--format json` object (schema in the crate README).
    pub fn to_json(&self) -> serde_json::Value {
        let mut object = json!({
            "t": seconds(self.time_ms),
            "step": self.step,
            "kind": self.kind.name(),
            "state": self.state,
        });
        let extra = match &self.kind {
            EventKind::Activate { parameter } => json!({ "parameter": parameter.to_json() }),
            EventKind::Exit { port } => json!({ "port": port }),
            EventKind::Call {
                service,
                operation,
                request,
            } => {
                json!({ "service": service, "operation": operation, "request": request.to_json() })
            }
            EventKind::Reply {
                service,
                operation,
                status,
                value,
            } => json!({
                "service": service, "operation": operation, "status": status, "value": value.to_json()
            }),
            EventKind::Event {
                service,
                event,
                value,
            } => json!({ "service": service, "event": event, "value": value.to_json() }),
            EventKind::Print { text } => json!({ "text": text }),
            EventKind::Result { value } => json!({ "value": value.to_json() }),
        };
        if let (Some(object), serde_json::Value::Object(extra)) = (object.as_object_mut(), extra) {
            object.extend(extra);
        }
        object
    }
}

impl fmt::Display for TraceEvent {
    /// One human line: `  0.120s  app.pick  exit -> success`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:>9.3}s  {}  ", seconds(self.time_ms), self.state)?;
        match &self.kind {
            EventKind::Activate { parameter } => {
                write!(f, "activate")?;
                if !matches!(parameter, Value::Struct(fields) if fields.is_empty()) {
                    write!(f, " {parameter}")?;
                }
                Ok(())
            }
            EventKind::Exit { port: Some(port) } => write!(f, "exit -> {port}"),
            EventKind::Exit { port: None } => write!(f, "exit (pre-empted)"),
            EventKind::Call {
                service,
                operation,
                request,
            } => write!(f, "call {service}.{operation}({request})"),
            EventKind::Reply {
                service,
                operation,
                status,
                value,
            } => write!(f, "reply {service}.{operation}: {status} {value}"),
            EventKind::Event {
                service,
                event,
                value,
            } => write!(f, "event {service}.{event} = {value}"),
            EventKind::Print { text } => write!(f, "print {text}"),
            EventKind::Result { value } => write!(f, "result = {value}"),
        }
    }
}

/// How a run ended.
#[derive(Clone, PartialEq, Debug)]
pub enum End {
    /// Through a root port.
    Port { port: String, result: Value },
    /// `max_time` passed without a root port.
    TimedOut,
    /// A run-time error.
    Error(RunError),
}

/// A run-time error (spec §7): what went wrong, in which state and where it is written.
#[derive(Clone, PartialEq, Debug, thiserror::Error)]
#[error("{message}")]
pub struct RunError {
    pub message: String,
    /// The state's dotted path from the root.
    pub state: String,
    pub place: Option<Place>,
    pub kind: ErrorKind,
}

/// The kinds of run-time errors, for tests and tools.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum ErrorKind {
    /// A Lua error (also the sandbox's limits).
    Lua,
    /// A parameter value still `nil` where the root's parameterType wants one.
    IncompleteParameter,
    /// A value that does not fit its declared type.
    TypeMismatch,
    /// An operation, event or machine the world does not define.
    Undefined,
    /// Assigning to `parameter`, or using `parent`.
    Forbidden,
    /// A script ran past the instruction limit.
    InstructionLimit,
    /// A script used more memory than allowed.
    MemoryLimit,
    /// The run took longer than its wall-clock bound (`Options::wall_limit`).
    WallClockLimit,
    /// An expression that cannot be evaluated (`nil.x`, `1 + "a"`).
    Expression,
    /// A world's or test's `[[property]]` does not hold ([`crate::properties`]).
    Property,
}

impl ErrorKind {
    pub fn name(self) -> &'static str {
        match self {
            ErrorKind::Lua => "lua",
            ErrorKind::IncompleteParameter => "incomplete-parameter",
            ErrorKind::TypeMismatch => "type-mismatch",
            ErrorKind::Undefined => "undefined",
            ErrorKind::Forbidden => "forbidden",
            ErrorKind::InstructionLimit => "instruction-limit",
            ErrorKind::MemoryLimit => "memory-limit",
            ErrorKind::WallClockLimit => "wall-clock-limit",
            ErrorKind::Expression => "expression",
            ErrorKind::Property => "property",
        }
    }
}

impl RunError {
    pub fn to_json(&self) -> serde_json::Value {
        let mut object = json!({
            "message": self.message,
            "kind": self.kind.name(),
            "state": self.state,
        });
        if let (Some(place), Some(object)) = (&self.place, object.as_object_mut()) {
            place_fields(place, object);
        }
        object
    }
}

/// A place as JSON fields: `file`, `line`, `column`, or for a compiled machine `machine`,
/// `part`, `lua_line` (the `--format json` schemas of `lfc run` and `lfc explore`).
pub fn place_fields(
    place: &crate::source::Place,
    object: &mut serde_json::Map<String, serde_json::Value>,
) {
    match place {
        crate::source::Place::Source(l) | crate::source::Place::World(l) => {
            object.insert("file".into(), json!(l.file.display().to_string()));
            object.insert("line".into(), json!(l.line));
            object.insert("column".into(), json!(l.column));
        }
        crate::source::Place::Compiled {
            machine,
            part,
            line,
        } => {
            object.insert("machine".into(), json!(machine));
            object.insert("part".into(), json!(part));
            object.insert("lua_line".into(), json!(line));
        }
    }
}
