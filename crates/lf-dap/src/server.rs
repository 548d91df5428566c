//! The server loop: a reader thread turns frames into messages, the main thread answers them
//! one by one (a long `continue` looks at the inbox between steps, for `pause`).

use crate::breakpoints::{self, HitCondition, Options as BpOptions};
use crate::launch::{LaunchArgs, Loader};
use crate::protocol::{read_frame, FrameError, Request, Writer};
use crate::session::{Outcome, Session};
use crate::types;
use crate::view::{self, Refs, Settable};
use lf_run::debug::{Evaluated, Key};
use lf_run::End;
use serde::de::DeserializeOwned;
use serde_json::{json, Value as Json};
use std::cell::RefCell;
use std::collections::VecDeque;
use std::io::{self, BufRead, Write};
use std::path::PathBuf;
use std::rc::Rc;
use std::sync::mpsc::{self, Receiver, TryRecvError};

/// What the reader thread passes on.
enum Incoming {
    Request(Request),
    /// A frame that was not a request: answered with an error (or an output event).
    Bad {
        seq: Option<i64>,
        command: Option<String>,
        message: String,
    },
    Closed,
}

struct Inbox {
    rx: Receiver<Incoming>,
    pending: VecDeque<Incoming>,
}

impl Inbox {
    /// Moves what arrived into `pending`; true when a `pause` is among it.
    fn pause_arrived(&mut self) -> bool {
        loop {
            match self.rx.try_recv() {
                Ok(message) => self.pending.push_back(message),
                Err(TryRecvError::Empty) => break,
                Err(TryRecvError::Disconnected) => {
                    self.pending.push_back(Incoming::Closed);
                    break;
                }
            }
        }
        self.pending
            .iter()
            .any(|m| matches!(m, Incoming::Request(r) if r.command == "pause" || r.command == "disconnect" || r.command == "terminate"))
    }

    fn next(&mut self) -> Incoming {
        if let Some(message) = self.pending.pop_front() {
            return message;
        }
        self.rx.recv().unwrap_or(Incoming::Closed)
    }
}

fn reader(input: Box<dyn BufRead + Send>, tx: mpsc::Sender<Incoming>) {
    let mut input = input;
    loop {
        let message = match read_frame(&mut input) {
            Ok(body) => parse_request(&body),
            Err(FrameError::Closed) => Incoming::Closed,
            Err(FrameError::Io(e)) if e.kind() == io::ErrorKind::UnexpectedEof => Incoming::Closed,
            Err(FrameError::Io(_)) => Incoming::Closed,
            Err(e @ FrameError::Header(_)) => Incoming::Bad {
                seq: None,
                command: None,
                message: e.to_string(),
            },
        };
        let closed = matches!(message, Incoming::Closed);
        if tx.send(message).is_err() || closed {
            return;
        }
    }
}

fn parse_request(body: &[u8]) -> Incoming {
    let json: Json = match serde_json::from_slice(body) {
        Ok(json) => json,
        Err(e) => {
            return Incoming::Bad {
                seq: None,
                command: None,
                message: format!(
                    "the message is not JSON: line {}, column {}: {e}",
                    e.line(),
                    e.column()
                ),
            }
        }
    };
    let seq = json.get("seq").and_then(Json::as_i64);
    let command = json
        .get("command")
        .and_then(Json::as_str)
        .map(str::to_string);
    match json.get("type").and_then(Json::as_str) {
        Some("request") => {}
        Some("response") | Some("event") => {
            return Incoming::Bad {
                seq: None,
                command: None,
                message: "the adapter sends no reverse requests; a response or event from the client is ignored".into(),
            }
        }
        _ => {
            return Incoming::Bad {
                seq,
                command,
                message: "not a DAP request (`type` must be \"request\")".into(),
            }
        }
    }
    match serde_json::from_value::<Request>(json) {
        Ok(request) => Incoming::Request(request),
        Err(e) => Incoming::Bad {
            seq,
            command,
            message: format!("malformed request: {e}"),
        },
    }
}

/// Serves DAP on `input`/`output` until the client disconnects or the stream ends.
pub fn serve(
    input: Box<dyn BufRead + Send>,
    output: Box<dyn Write>,
    loader: &dyn Loader,
) -> io::Result<()> {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || reader(input, tx));
    let inbox = Rc::new(RefCell::new(Inbox {
        rx,
        pending: VecDeque::new(),
    }));
    let mut server = Server {
        out: Writer::new(output),
        loader,
        session: None,
        refs: Refs::default(),
        launch: None,
        inbox: inbox.clone(),
        configured: false,
        lines_start_at1: true,
    };
    loop {
        let message = inbox.borrow_mut().next();
        match message {
            Incoming::Closed => return Ok(()),
            Incoming::Bad {
                seq,
                command,
                message,
            } => match seq {
                Some(seq) => server.out.respond(
                    seq,
                    command.as_deref().unwrap_or("unknown"),
                    Err(message),
                )?,
                None => server.out.event(
                    "output",
                    Some(json!({ "category": "important", "output": format!("lfc dap: {message}\n") })),
                )?,
            },
            Incoming::Request(request) => {
                if !server.handle(request)? {
                    return Ok(());
                }
            }
        }
    }
}

struct Server<'a> {
    out: Writer<Box<dyn Write>>,
    loader: &'a dyn Loader,
    session: Option<Session>,
    refs: Refs,
    launch: Option<LaunchArgs>,
    inbox: Rc<RefCell<Inbox>>,
    configured: bool,
    lines_start_at1: bool,
}

type Handled = Result<Option<Json>, String>;

fn args<T: DeserializeOwned>(request: &Request) -> Result<T, String> {
    let value = if request.arguments.is_null() {
        json!({})
    } else {
        request.arguments.clone()
    };
    serde_json::from_value(value)
        .map_err(|e| format!("bad arguments for `{}`: {e}", request.command))
}

/// What to do after answering.
/// A way to move the run: continue, a step, a step back, ….
type Motion = fn(&mut Session) -> Result<Outcome, String>;

enum After {
    Nothing,
    Motion(Motion),
    Initialized,
    Exit,
}

impl Server<'_> {
    /// How a run starts (after `configurationDone` and on `restart`): stopped on entry when the
    /// launch asked for it and debugging is on, else running.
    fn first_motion(&self) -> Motion {
        let entry = self
            .launch
            .as_ref()
            .is_some_and(|l| l.stop_on_entry && !l.no_debug);
        if entry {
            Session::entry
        } else {
            Session::continue_
        }
    }

    /// Answers one request; false when the session is over.
    fn handle(&mut self, request: Request) -> io::Result<bool> {
        let (result, after) = self.dispatch(&request);
        self.out.respond(request.seq, &request.command, result)?;
        match after {
            After::Nothing => {}
            After::Initialized => self.out.event("initialized", None)?,
            After::Exit => {
                self.out.event("terminated", None)?;
                return Ok(false);
            }
            After::Motion(motion) => self.run_motion(motion)?,
        }
        Ok(true)
    }

    fn session(&mut self) -> Result<&mut Session, String> {
        self.session
            .as_mut()
            .ok_or_else(|| "no program is being debugged: send `launch` first".to_string())
    }

    fn stopped_session(&mut self) -> Result<&mut Session, String> {
        let session = self.session()?;
        if session.stop.is_none() {
            return Err("the run is not stopped".into());
        }
        Ok(session)
    }

    fn dispatch(&mut self, request: &Request) -> (Handled, After) {
        let nothing = |r: Handled| (r, After::Nothing);
        match request.command.as_str() {
            "initialize" => {
                let a: Result<types::InitializeArguments, _> = args(request);
                match a {
                    Ok(a) => {
                        self.lines_start_at1 = a.lines_start_at1.unwrap_or(true);
                        nothing(Ok(Some(types::capabilities())))
                    }
                    Err(e) => nothing(Err(e)),
                }
            }
            "launch" => match self.launch(request) {
                Ok(()) => (Ok(None), After::Initialized),
                Err(e) => (Err(e), After::Nothing),
            },
            "setBreakpoints" => nothing(self.set_breakpoints(request)),
            "setFunctionBreakpoints" => nothing(self.set_function_breakpoints(request)),
            "setExceptionBreakpoints" => nothing(self.set_exception_breakpoints(request)),
            "configurationDone" => match self.session().map(|_| ()) {
                Ok(()) if self.configured => {
                    nothing(Err("configurationDone was sent already".into()))
                }
                Ok(()) => {
                    self.configured = true;
                    (Ok(None), After::Motion(self.first_motion()))
                }
                Err(e) => nothing(Err(e)),
            },
            "threads" => match self.session.as_ref() {
                Some(session) if session.started() => {
                    nothing(Ok(Some(session.threads(&mut self.refs))))
                }
                _ => nothing(Ok(Some(json!({ "threads": [] })))),
            },
            "stackTrace" => nothing(self.stack_trace(request)),
            "scopes" => nothing(self.scopes(request)),
            "variables" => nothing(self.variables(request)),
            "setVariable" => nothing(self.set_variable(request)),
            "evaluate" => nothing(self.evaluate(request)),
            "continue" | "next" | "stepIn" | "stepOut" | "stepBack" | "reverseContinue" => {
                if let Err(e) = self.stopped_session() {
                    return nothing(Err(e));
                }
                let motion: Motion = match request.command.as_str() {
                    "continue" => Session::continue_,
                    "next" => Session::next,
                    "stepIn" => Session::step_in,
                    "stepOut" => Session::step_out,
                    "stepBack" => Session::step_back,
                    _ => Session::reverse_continue,
                };
                let body =
                    (request.command == "continue").then(|| json!({ "allThreadsContinued": true }));
                (Ok(body), After::Motion(motion))
            }
            "pause" => match self.session() {
                // Motions look for `pause` while they run; once stopped there is nothing to do.
                Ok(_) => nothing(Ok(None)),
                Err(e) => nothing(Err(e)),
            },
            "restart" => match self.session() {
                Ok(session) => {
                    session.restart();
                    self.refs.clear();
                    (Ok(None), After::Motion(self.first_motion()))
                }
                Err(e) => nothing(Err(e)),
            },
            "terminate" | "disconnect" => (Ok(None), After::Exit),
            other => nothing(Err(format!("unknown request `{other}`"))),
        }
    }

    fn launch(&mut self, request: &Request) -> Result<(), String> {
        if self.session.is_some() {
            return Err("a program is being debugged already".into());
        }
        let launch: LaunchArgs = args(request)?;
        let launch = launch.resolved();
        if launch.program.is_none() && launch.state_machine.is_none() && launch.test.is_none() {
            return Err("launch needs `program` (a .lf file, bundle folder, .json or .bundle), `stateMachine` (a machine name) or `test` (an `lfc test` file)".into());
        }
        let max_time_ms = match launch.max_time {
            Some(max_time) if !max_time.is_finite() || max_time < 0.0 => {
                return Err(format!("`maxTime` must be seconds ≥ 0, not {max_time}"));
            }
            Some(max_time) => Some((max_time * 1000.0).round() as u64),
            None => None,
        };
        let loaded = self.loader.load(&launch)?;
        let options = lf_run::Options {
            max_time_ms: max_time_ms.or(loaded.max_time_ms).unwrap_or(600_000),
            ..lf_run::Options::default()
        };
        let mut session = Session::new(loaded.program, loaded.world, loaded.parameter, options)?;
        let inbox = self.inbox.clone();
        session.pause_requested = Box::new(move || inbox.borrow_mut().pause_arrived());
        self.session = Some(session);
        self.launch = Some(launch);
        Ok(())
    }

    fn set_breakpoints(&mut self, request: &Request) -> Handled {
        let a: types::SetBreakpointsArguments = args(request)?;
        let session = self.session()?;
        let Some(path) = a.source.path.clone() else {
            return Err("setBreakpoints needs `source.path`".into());
        };
        let mut asked = Vec::new();
        let mut bad = Vec::new();
        for (i, bp) in a.breakpoints.unwrap_or_default().into_iter().enumerate() {
            let hit_condition = match bp.hit_condition.as_deref().filter(|h| !h.trim().is_empty()) {
                Some(text) => match HitCondition::parse(text) {
                    Ok(h) => Some(h),
                    Err(e) => {
                        bad.push((i, e));
                        None
                    }
                },
                None => None,
            };
            if bp.line < 1 {
                bad.push((i, format!("line {} is not a line", bp.line)));
            }
            asked.push((
                bp.line.max(1) as u32,
                BpOptions {
                    condition: bp.condition.filter(|c| !c.trim().is_empty()),
                    hit_condition,
                    log_message: bp.log_message,
                },
            ));
        }
        let placed = session
            .breakpoints
            .set_lines(&session.lines, &PathBuf::from(&path), asked);
        let breakpoints: Vec<Json> = placed
            .into_iter()
            .enumerate()
            .map(|(i, p)| {
                let problem = bad.iter().find(|(j, _)| *j == i).map(|(_, e)| e.clone());
                let mut breakpoint = json!({
                    "id": p.id,
                    "verified": p.verified && problem.is_none(),
                    "line": p.line,
                    "source": { "path": path },
                });
                // The schema's `message` is a string: absent, not null, when all is well.
                if let Some(message) = problem.or(p.message) {
                    breakpoint["message"] = json!(message);
                }
                breakpoint
            })
            .collect();
        Ok(Some(json!({ "breakpoints": breakpoints })))
    }

    fn set_function_breakpoints(&mut self, request: &Request) -> Handled {
        let a: types::SetFunctionBreakpointsArguments = args(request)?;
        let session = self.session()?;
        let asked = a
            .breakpoints
            .into_iter()
            .map(|b| {
                (
                    b.name,
                    BpOptions {
                        condition: b.condition,
                        hit_condition: b
                            .hit_condition
                            .as_deref()
                            .and_then(|h| HitCondition::parse(h).ok()),
                        log_message: None,
                    },
                )
            })
            .collect();
        let program = session.program.clone();
        let placed = session.breakpoints.set_functions(&program, asked);
        let breakpoints: Vec<Json> = placed
            .into_iter()
            .map(|(id, r)| match r {
                Ok(()) => json!({ "id": id, "verified": true }),
                Err(message) => json!({ "id": id, "verified": false, "message": message }),
            })
            .collect();
        Ok(Some(json!({ "breakpoints": breakpoints })))
    }

    fn set_exception_breakpoints(&mut self, request: &Request) -> Handled {
        let a: types::SetExceptionBreakpointsArguments = args(request)?;
        let session = self.session()?;
        for filter in &a.filters {
            if filter != breakpoints::FILTER_ERRORS && filter != breakpoints::FILTER_ERROR_PORTS {
                return Err(format!(
                    "unknown exception filter `{filter}` (known: `{}`, `{}`)",
                    breakpoints::FILTER_ERRORS,
                    breakpoints::FILTER_ERROR_PORTS
                ));
            }
        }
        session.breakpoints.runtime_errors =
            a.filters.iter().any(|f| f == breakpoints::FILTER_ERRORS);
        session.breakpoints.error_ports = a
            .filters
            .iter()
            .any(|f| f == breakpoints::FILTER_ERROR_PORTS);
        let n = a.filters.len();
        Ok(Some(
            json!({ "breakpoints": (0..n).map(|_| json!({ "verified": true })).collect::<Vec<_>>() }),
        ))
    }

    fn stack_trace(&mut self, request: &Request) -> Handled {
        let a: types::StackTraceArguments = args(request)?;
        let session = self
            .session
            .as_ref()
            .ok_or("no program is being debugged")?;
        if session.stop.is_none() {
            return Err("the run is not stopped".into());
        }
        let mut body = session.stack_trace(&mut self.refs, a.thread_id);
        if let Some(frames) = body["stackFrames"].as_array_mut() {
            let start = a.start_frame.unwrap_or(0).max(0) as usize;
            let levels = a
                .levels
                .filter(|l| *l > 0)
                .map_or(usize::MAX, |l| l as usize);
            let kept: Vec<Json> = frames.iter().skip(start).take(levels).cloned().collect();
            *frames = kept;
        }
        Ok(Some(body))
    }

    fn scopes(&mut self, request: &Request) -> Handled {
        let a: types::ScopesArguments = args(request)?;
        let session = self
            .session
            .as_ref()
            .ok_or("no program is being debugged")?;
        session.scopes(&mut self.refs, a.frame_id).map(Some)
    }

    fn variables(&mut self, request: &Request) -> Handled {
        let a: types::VariablesArguments = args(request)?;
        let session = self
            .session
            .as_ref()
            .ok_or("no program is being debugged")?;
        session
            .variables(&mut self.refs, a.variables_reference)
            .map(Some)
    }

    fn set_variable(&mut self, request: &Request) -> Handled {
        let a: types::SetVariableArguments = args(request)?;
        let session = self
            .session
            .as_mut()
            .ok_or("no program is being debugged")?;
        if session.stop.is_none() {
            return Err("the run is not stopped".into());
        }
        let container = self
            .refs
            .container_of(a.variables_reference)
            .cloned()
            .ok_or_else(|| format!("no variables reference {}", a.variables_reference))?;
        let child = container
            .children
            .iter()
            .find(|c| c.name == a.name)
            .ok_or_else(|| format!("no variable `{}` here", a.name))?;
        let mut path = container.path.clone();
        path.push(child.key.clone());
        let node = match &container.settable {
            Settable::Variable(node) => *node,
            _ => session
                .stop
                .as_ref()
                .map_or(lf_run::Program::ROOT, |s| s.node),
        };
        let value = session
            .evaluate(node, false, &a.value)
            .map_err(|e| format!("`{}`: {e}", a.value))?
            .value()
            .ok_or_else(|| {
                format!(
                    "`{}` is not data (a function, or a table holding one)",
                    a.value
                )
            })?;
        let value = match &container.settable {
            Settable::No => {
                return Err(format!(
                    "`{}` cannot be set (only `variable` and Lua locals can)",
                    a.name
                ))
            }
            Settable::Variable(node) => match path.split_first() {
                Some((Key::Name(root), rest)) if root == "variable" => {
                    session.set_state_variable(*node, rest, value)?
                }
                _ => return Err(format!("only `variable` can be set here, not `{}`", a.name)),
            },
            Settable::LuaLocal => match path.split_first() {
                Some((Key::Name(name), rest)) => session.set_lua_local(name, rest, value)?,
                _ => return Err(format!("`{}` cannot be set", a.name)),
            },
        };
        // The values shown changed; the frames (the same stop) did not.
        self.refs.clear_variables();
        let answer = view::evaluated(&mut self.refs, &Evaluated::of_value(&value), &a.name, false);
        Ok(Some(json!({
            "value": answer["result"],
            "type": answer["type"],
            "variablesReference": answer["variablesReference"],
        })))
    }

    fn evaluate(&mut self, request: &Request) -> Handled {
        let a: types::EvaluateArguments = args(request)?;
        let session = self
            .session
            .as_mut()
            .ok_or("no program is being debugged")?;
        if !session.started() {
            return Err("the run has not started".into());
        }
        let (node, lua) = session.frame_node(&self.refs, a.frame_id)?;
        let expression = a.expression.trim();
        let value = session
            .evaluate(node, lua, expression)
            .map_err(|e| format!("`{expression}`: {e}"))?;
        // Copying a value, or asking for it in the console, wants all of it.
        let full = matches!(a.context.as_deref(), Some("clipboard" | "repl"));
        Ok(Some(view::evaluated(
            &mut self.refs,
            &value,
            expression,
            full,
        )))
    }

    /// Runs a motion and reports how it ended.
    fn run_motion(
        &mut self,
        motion: fn(&mut Session) -> Result<Outcome, String>,
    ) -> io::Result<()> {
        self.refs.clear();
        let no_debug = self.launch.as_ref().is_some_and(|l| l.no_debug);
        let Some(session) = self.session.as_mut() else {
            return Ok(());
        };
        let outcome = if no_debug {
            session.breakpoints = Default::default();
            session.continue_()
        } else {
            motion(session)
        };
        let output = std::mem::take(&mut session.output);
        for (category, text) in output {
            self.out.event(
                "output",
                Some(json!({ "category": category, "output": text })),
            )?;
        }
        match outcome {
            Ok(Outcome::Stopped(stop)) => {
                let Some(session) = self.session.as_ref() else {
                    return Ok(());
                };
                let thread = session.stopped_thread(&mut self.refs);
                let mut body = json!({
                    "reason": stop.reason.name(),
                    "threadId": thread,
                    "allThreadsStopped": true,
                });
                if !stop.breakpoints.is_empty() {
                    body["hitBreakpointIds"] = json!(stop.breakpoints);
                }
                if let Some(d) = &stop.description {
                    body["description"] = json!(d);
                }
                if let Some(t) = &stop.text {
                    body["text"] = json!(t);
                }
                self.out.event("stopped", Some(body))
            }
            Ok(Outcome::Ended(end)) => self.ended(&end),
            Err(message) => {
                self.out.event(
                    "output",
                    Some(
                        json!({ "category": "stderr", "output": format!("lfc dap: {message}\n") }),
                    ),
                )?;
                self.out.event("terminated", None)
            }
        }
    }

    fn ended(&mut self, end: &End) -> io::Result<()> {
        let (text, code) = match end {
            End::Port { port, result } => (
                format!("ended through `{port}`; result: {}\n", result.to_json()),
                0,
            ),
            End::TimedOut => {
                let at = self
                    .session
                    .as_ref()
                    .map(|s| format!(" at {:.3} s", lf_run::trace::seconds(s.runner.time_ms())))
                    .unwrap_or_default();
                (format!("timed out{at}: no root port fired (maxTime)\n"), 3)
            }
            End::Error(error) => {
                let at = error
                    .place
                    .as_ref()
                    .map(|p| format!(" at {p}"))
                    .unwrap_or_default();
                (format!("run-time error{at}: {}\n", error.message), 1)
            }
        };
        let category = if code == 0 { "console" } else { "stderr" };
        self.out.event(
            "output",
            Some(json!({ "category": category, "output": text })),
        )?;
        self.out
            .event("exited", Some(json!({ "exitCode": code })))?;
        self.out.event("terminated", None)
    }
}
