//! What a stop shows: threads (one per parallel branch), stack frames (the Lua frame, then the
//! active states innermost → root), scopes and expandable variables. References (frame ids,
//! variable references) live until the run moves on.

use crate::lines::Target;
use crate::session::Session;
use lf_run::debug::{Evaluated, Item, Key, Shown};
use lf_run::engine::Instance;
use lf_run::source::{Part, Place};
use lf_run::{End, NodeId, Program, Value};
use serde_json::{json, Value as Json};
use std::collections::HashMap;
use std::rc::Rc;

/// Strings longer than this are cut in a value's summary (the full text: expand the string,
/// or evaluate it in the `clipboard` or `repl` context).
pub const SHORT: usize = 200;

/// What a frame is.
#[derive(Clone, Debug)]
pub struct Frame {
    pub node: NodeId,
    pub lua: bool,
}

/// What a variables reference expands to; `root` says what setVariable changes.
#[derive(Clone, Debug)]
pub enum Settable {
    No,
    Variable(NodeId),
    LuaLocal,
}

/// One variable of a container.
#[derive(Clone, Debug)]
pub struct Child {
    pub key: Key,
    /// As shown (a key's text, or a scope's own name for its roots).
    pub name: String,
    pub item: Item,
    /// An expression giving this value in the frame (`None`: there is none).
    pub evaluate_name: Option<String>,
    /// Shown uncut (a long string's full text).
    pub whole: bool,
}

#[derive(Clone, Debug)]
pub struct Container {
    pub children: Vec<Child>,
    /// The tables the children's items refer to.
    pub shown: Rc<Shown>,
    pub settable: Settable,
    /// The path below the settable root (empty: the children are the roots themselves).
    pub path: Vec<Key>,
}

impl Container {
    /// A scope: `roots` as (name, item, evaluate name), their keys being their names.
    fn scope(
        shown: Rc<Shown>,
        roots: Vec<(String, Item, Option<String>)>,
        settable: Settable,
    ) -> Self {
        let children = roots
            .into_iter()
            .map(|(name, item, evaluate_name)| Child {
                key: Key::Name(name.clone()),
                name,
                item,
                evaluate_name,
                whole: false,
            })
            .collect();
        Container {
            children,
            shown,
            settable,
            path: Vec::new(),
        }
    }

    /// A scope of run-time values, each root evaluated by its name (`None`: not an expression).
    fn of_values(values: Vec<(String, Value, Option<String>)>, settable: Settable) -> Self {
        let mut shown = Shown::default();
        let roots = values
            .into_iter()
            .map(|(name, value, evaluate_name)| {
                let item = shown.add_value(&value);
                (name, item, evaluate_name)
            })
            .collect();
        Container::scope(Rc::new(shown), roots, settable)
    }
}

/// Ids handed out for the current stop. Frame and variables ids are never reused in a session
/// (each list starts after the ids handed out before it), so an id a client kept from an
/// earlier stop gets an error, never another stop's frame or value.
#[derive(Default)]
pub struct Refs {
    frames: Vec<Frame>,
    frames_before: i64,
    containers: Vec<Container>,
    containers_before: i64,
    threads: HashMap<String, i64>,
    next_thread: i64,
}

impl Refs {
    /// Forgets frames and variables (the run moved); thread ids stay.
    pub fn clear(&mut self) {
        self.frames_before += self.frames.len() as i64;
        self.frames.clear();
        self.clear_variables();
    }

    /// Forgets variables only (a value changed; the frames are the same).
    pub fn clear_variables(&mut self) {
        self.containers_before += self.containers.len() as i64;
        self.containers.clear();
    }

    /// The frame a client's id names; `None` for any other id (checked arithmetic: the id is
    /// the client's, `i64::MIN` included).
    pub fn frame(&self, id: i64) -> Option<&Frame> {
        self.frames.get(index_of(id, self.frames_before)?)
    }

    pub fn container_of(&self, reference: i64) -> Option<&Container> {
        self.containers
            .get(index_of(reference, self.containers_before)?)
    }

    fn push_frame(&mut self, frame: Frame) -> i64 {
        self.frames.push(frame);
        self.frames_before + self.frames.len() as i64
    }

    pub fn thread_id(&mut self, path: &str) -> i64 {
        if let Some(id) = self.threads.get(path) {
            return *id;
        }
        self.next_thread += 1;
        self.threads.insert(path.to_string(), self.next_thread);
        self.next_thread
    }

    fn container(&mut self, container: Container) -> i64 {
        self.containers.push(container);
        self.containers_before + self.containers.len() as i64
    }
}

/// The list index of id `id` in a list whose ids start after `before` (ids are 1-based).
fn index_of(id: i64, before: i64) -> Option<usize> {
    usize::try_from(id.checked_sub(before)?.checked_sub(1)?).ok()
}

/// The branches of the active tree: the root, and every active node whose parent has more than
/// one active child (a barrier's fork). Each with its deepest single-line descendant.
pub fn branches(program: &Program, instances: &[Instance]) -> Vec<(NodeId, NodeId)> {
    let mut out = Vec::new();
    walk_branch(program, instances, Program::ROOT, &mut out);
    out
}

fn walk_branch(
    program: &Program,
    instances: &[Instance],
    top: NodeId,
    out: &mut Vec<(NodeId, NodeId)>,
) {
    let mut node = top;
    let index = out.len();
    out.push((top, top));
    loop {
        let active: Vec<NodeId> = program
            .node(node)
            .state()
            .map(|s| {
                s.children
                    .iter()
                    .copied()
                    .filter(|c| instances[c.index()].active)
                    .collect()
            })
            .unwrap_or_default();
        match active.as_slice() {
            [] => break,
            [only] => node = *only,
            many => {
                for child in many {
                    walk_branch(program, instances, *child, out);
                }
                break;
            }
        }
    }
    out[index].1 = node;
}

/// The branch (top node) that `node` is in.
pub fn branch_of(program: &Program, instances: &[Instance], node: NodeId) -> NodeId {
    let branches = branches(program, instances);
    let mut at = node;
    loop {
        if branches.iter().any(|(top, _)| *top == at) {
            return at;
        }
        match program.node(at).parent {
            Some(parent) => at = parent,
            None => return Program::ROOT,
        }
    }
}

impl Session {
    pub fn threads(&self, refs: &mut Refs) -> Json {
        let shown = self.shown();
        let mut threads = Vec::new();
        for (top, _) in branches(&self.program, &shown.instances) {
            let path = &self.program.node(top).path;
            threads.push(json!({ "id": refs.thread_id(path), "name": path }));
        }
        json!({ "threads": threads })
    }

    pub fn stopped_thread(&self, refs: &mut Refs) -> i64 {
        let node = self.stop.as_ref().map_or(Program::ROOT, |s| s.node);
        let top = branch_of(&self.program, &self.shown().instances, node);
        refs.thread_id(&self.program.node(top).path)
    }

    fn source(&self, node: NodeId) -> Option<Json> {
        let machine = self.program.machines.get(self.program.node(node).machine)?;
        let file = machine.file.as_ref()?;
        Some(json!({
            "name": file.file_name().map(|n| n.to_string_lossy().to_string()),
            "path": crate::lines::canonical(file).display().to_string(),
        }))
    }

    fn line(&self, node: NodeId, target: Target) -> Option<u32> {
        let n = self.program.node(node);
        self.lines
            .line_of(n.machine, &n.local_path, target)
            .map(|(_, line)| line)
    }

    pub fn stack_trace(&self, refs: &mut Refs, thread: i64) -> Json {
        let shown = self.shown();
        let branches = branches(&self.program, &shown.instances);
        let Some((top, leaf)) = branches
            .iter()
            .find(|(top, _)| refs.thread_id(&self.program.node(*top).path) == thread)
            .copied()
        else {
            return json!({ "stackFrames": [], "totalFrames": 0 });
        };
        let stop = self.stop.as_ref();
        let stopped_here =
            stop.is_some_and(|s| branch_of(&self.program, &shown.instances, s.node) == top);
        let mut frames = Vec::new();
        let innermost = match stop {
            Some(s) if stopped_here => s.node,
            _ => leaf,
        };
        // The error's own position first, for an exception stop.
        if let (Some(stop), Some(End::Error(error)), true) = (stop, self.runner.end(), stopped_here)
        {
            if stop.reason == crate::session::Reason::Exception {
                if let Some(Place::Source(location)) = &error.place {
                    let id = push_frame(refs, innermost, true);
                    frames.push(json!({
                        "id": id,
                        "name": format!("{} (error)", self.program.node(innermost).path),
                        "source": { "name": location.file.file_name().map(|n| n.to_string_lossy().to_string()),
                                    "path": crate::lines::canonical(&location.file).display().to_string() },
                        "line": location.line,
                        "column": location.column,
                    }));
                }
            }
        }
        if let Some(stop) = stop.filter(|_| stopped_here) {
            if let Some(Target::Lua { part, line }) = stop.target {
                let lf_line = self.line(stop.node, Target::Lua { part, line });
                let id = push_frame(refs, stop.node, true);
                frames.push(json!({
                    "id": id,
                    "name": format!("{}.{} (Lua line {line})", self.program.node(stop.node).name, part_name(part)),
                    "source": self.source(stop.node),
                    "line": lf_line.unwrap_or(0),
                    "column": 1,
                }));
            }
        }
        let mut node = Some(innermost);
        let mut first = true;
        while let Some(id) = node {
            let n = self.program.node(id);
            let target = match stop.and_then(|s| s.target) {
                // Under a Lua frame, the state's frame shows the line of the script's element.
                Some(Target::Lua { part, .. }) if first && stopped_here => element_of(part),
                Some(t) if first && stopped_here => t,
                _ => Target::Header,
            };
            let line = self
                .line(id, target)
                .or_else(|| self.line(id, Target::Header));
            let frame_id = push_frame(refs, id, false);
            let mut frame = json!({
                "id": frame_id,
                "name": n.path,
                "line": line.unwrap_or(0),
                "column": 1,
            });
            if let Some(source) = self.source(id) {
                frame["source"] = source;
            } else {
                frame["presentationHint"] = json!("subtle");
            }
            frames.push(frame);
            first = false;
            node = n.parent;
        }
        let total = frames.len();
        json!({ "stackFrames": frames, "totalFrames": total })
    }

    pub fn scopes(&self, refs: &mut Refs, frame: i64) -> Result<Json, String> {
        let frame = refs
            .frame(frame)
            .cloned()
            .ok_or_else(|| format!("no frame {frame} (the run moved on?)"))?;
        let shown = self.shown().clone();
        let mut scopes = Vec::new();
        if frame.lua {
            if let Some(lua) = self
                .stop
                .as_ref()
                .and_then(|s| s.capture.as_ref())
                .and_then(|c| c.frame.as_ref())
            {
                let shown = Rc::new(lua.shown.clone());
                let named = |list: &[(String, Item)]| -> Vec<(String, Item, Option<String>)> {
                    list.iter()
                        .map(|(n, i)| (n.clone(), i.clone(), Some(n.clone())))
                        .collect()
                };
                let locals = refs.container(Container::scope(
                    shown.clone(),
                    named(&lua.locals),
                    Settable::LuaLocal,
                ));
                let upvalues =
                    refs.container(Container::scope(shown, named(&lua.upvalues), Settable::No));
                scopes.push(scope("Locals", "locals", locals, false));
                scopes.push(scope("Upvalues", "upvalues", upvalues, false));
            }
        }
        let instance = &shown.instances[frame.node.index()];
        let own =
            |name: &str, value: &Value| (name.to_string(), value.clone(), Some(name.to_string()));
        let state = refs.container(Container::of_values(
            vec![
                own("parameter", &instance.parameter),
                own("result", &instance.result),
                own("variable", &instance.variable),
            ],
            Settable::Variable(frame.node),
        ));
        scopes.push(scope("State", "arguments", state, false));
        if !instance.globals.is_empty() {
            let globals = refs.container(Container::of_values(
                instance
                    .globals
                    .iter()
                    .map(|(n, v)| (n.clone(), v.clone(), None))
                    .collect(),
                Settable::No,
            ));
            scopes.push(scope("Lua globals", "registers", globals, true));
        }
        let children = self.children_values(&shown.instances, frame.node);
        if !children.is_empty() {
            let reference = refs.container(Container::of_values(children, Settable::No));
            scopes.push(scope("Children", "registers", reference, false));
        }
        let services = self.services_values(instance, shown.step);
        let reference = refs.container(Container::of_values(services, Settable::No));
        scopes.push(scope("Services", "registers", reference, true));
        Ok(json!({ "scopes": scopes }))
    }

    /// The children (active, port, result), each evaluated as `child("name")`.
    fn children_values(
        &self,
        instances: &[Instance],
        node: NodeId,
    ) -> Vec<(String, Value, Option<String>)> {
        let Some(state) = self.program.node(node).state() else {
            return Vec::new();
        };
        state
            .children
            .iter()
            .map(|c| {
                let i = &instances[c.index()];
                let mut fields = vec![("active".to_string(), Value::Bool(i.active))];
                if let Some(port) = &i.left_through {
                    fields.push(("port".into(), Value::String(port.clone())));
                }
                if !i.result.is_nil() {
                    fields.push(("result".into(), i.result.clone()));
                }
                let name = self.program.node(*c).name.clone();
                let expression = format!("child({})", lua_string(&name));
                (name, Value::Struct(fields), Some(expression))
            })
            .collect()
    }

    /// The node's operations (request, status, reply) and the events the run has read.
    fn services_values(
        &self,
        instance: &Instance,
        step: u64,
    ) -> Vec<(String, Value, Option<String>)> {
        let mut out = Vec::new();
        for op in &instance.operations {
            let arrived = step >= op.reply_step;
            let mut fields = vec![("request".to_string(), op.request.clone())];
            if arrived {
                fields.push((
                    "status".into(),
                    Value::String(op.reply.outcome.status().to_string()),
                ));
                let key = match op.reply.outcome {
                    lf_run::world::Outcome::Success(_) => "result",
                    lf_run::world::Outcome::Error(_) => "error",
                };
                fields.push((key.into(), op.reply.outcome.value().clone()));
            } else {
                fields.push(("status".into(), Value::String("pending".into())));
            }
            out.push((
                format!("{}.operation(\"{}\")", op.service, op.operation),
                Value::Struct(fields),
                Some(format!(
                    "service({}).operation({})",
                    lua_string(&op.service),
                    lua_string(&op.operation)
                )),
            ));
        }
        for (service, event) in &self.runner.snapshot().seen_events {
            let value = self.last_event_value(service, event);
            out.push((
                format!("{service}.event(\"{event}\")"),
                value,
                Some(format!(
                    "service({}).event({})",
                    lua_string(service),
                    lua_string(event)
                )),
            ));
        }
        out
    }

    fn last_event_value(&self, service: &str, event: &str) -> Value {
        self.events
            .iter()
            .rev()
            .find_map(|e| match &e.kind {
                lf_run::EventKind::Event {
                    service: s,
                    event: ev,
                    value,
                } if s == service && ev == event => Some(value.clone()),
                _ => None,
            })
            .unwrap_or(Value::String("(read before this step)".into()))
    }

    pub fn variables(&self, refs: &mut Refs, reference: i64) -> Result<Json, String> {
        let container = refs
            .container_of(reference)
            .cloned()
            .ok_or_else(|| format!("no variables reference {reference} (the run moved on?)"))?;
        let out: Vec<Json> = container
            .children
            .iter()
            .map(|child| {
                let mut path = container.path.clone();
                path.push(child.key.clone());
                variable(refs, child, &container.shown, &container.settable, path)
            })
            .collect();
        Ok(json!({ "variables": out }))
    }

    /// The frame's node (for evaluate, setVariable).
    pub fn frame_node(&self, refs: &Refs, frame: Option<i64>) -> Result<(NodeId, bool), String> {
        match frame {
            None => Ok((
                self.stop.as_ref().map_or(Program::ROOT, |s| s.node),
                self.stop
                    .as_ref()
                    .and_then(|s| s.capture.as_ref())
                    .is_some_and(|c| c.frame.is_some()),
            )),
            Some(id) => refs
                .frame(id)
                .map(|f| (f.node, f.lua))
                .ok_or_else(|| format!("no frame {id} (the run moved on?)")),
        }
    }
}

fn push_frame(refs: &mut Refs, node: NodeId, lua: bool) -> i64 {
    refs.push_frame(Frame { node, lua })
}

fn part_name(part: Part) -> String {
    part.label()
}

fn scope(name: &str, hint: &str, reference: i64, expensive: bool) -> Json {
    json!({
        "name": name,
        "presentationHint": hint,
        "variablesReference": reference,
        "expensive": expensive,
    })
}

/// One variable; tables (and long strings) get a reference to their fields (the full text).
fn variable(
    refs: &mut Refs,
    child: &Child,
    shown: &Rc<Shown>,
    settable: &Settable,
    path: Vec<Key>,
) -> Json {
    let reference = expandable(
        refs,
        &child.item,
        shown,
        child.evaluate_name.as_deref(),
        settable,
        path,
    );
    let mut out = json!({
        "name": child.name,
        "value": match &child.item {
            Item::Data(data) if child.whole => data.to_string(),
            item => summary(shown, item),
        },
        "type": child.item.type_name(),
        "variablesReference": reference,
    });
    if let Some(expression) = &child.evaluate_name {
        out["evaluateName"] = json!(expression);
    }
    out
}

/// A reference for a table's fields, or for a long string's full text (0 for anything else).
pub fn expandable(
    refs: &mut Refs,
    item: &Item,
    shown: &Rc<Shown>,
    expression: Option<&str>,
    settable: &Settable,
    path: Vec<Key>,
) -> i64 {
    let children: Vec<Child> = match item {
        Item::Table(index) => match shown.tables.get(*index) {
            Some(table) if !table.fields.is_empty() => table
                .fields
                .iter()
                .map(|(key, item)| Child {
                    key: key.clone(),
                    name: key_name(key),
                    item: item.clone(),
                    evaluate_name: expression
                        .zip(accessor(key))
                        .map(|(e, a)| format!("{e}{a}")),
                    whole: false,
                })
                .collect(),
            _ => return 0,
        },
        Item::Data(Value::String(text)) if text.chars().count() > SHORT => vec![Child {
            key: Key::Other("(full text)".into()),
            name: "(full text)".into(),
            item: item.clone(),
            evaluate_name: expression.map(str::to_string),
            whole: true,
        }],
        _ => return 0,
    };
    // A long string's full text is not a part of it that can be set.
    let settable = if matches!(item, Item::Table(_)) {
        settable.clone()
    } else {
        Settable::No
    };
    refs.container(Container {
        children,
        shown: shown.clone(),
        settable,
        path,
    })
}

/// An evaluation's answer: its summary (the full text in `full` contexts), type and reference.
pub fn evaluated(refs: &mut Refs, value: &Evaluated, expression: &str, full: bool) -> Json {
    let shown = Rc::new(value.shown.clone());
    let reference = expandable(
        refs,
        &value.item,
        &shown,
        Some(expression),
        &Settable::No,
        Vec::new(),
    );
    let text = match &value.item {
        Item::Data(data) if full => data.to_string(),
        item => summary(&shown, item),
    };
    json!({
        "result": text,
        "type": value.item.type_name(),
        "variablesReference": reference,
    })
}

/// The item's one-line summary: a table by its kind and size, a value as `lfc run` prints it,
/// cut at [`SHORT`] characters; never empty (an empty string shows as `""`).
pub fn summary(shown: &Shown, item: &Item) -> String {
    let text = shown.summary(item);
    if text.is_empty() {
        return "\"\"".into();
    }
    if text.chars().count() > SHORT {
        let cut: String = text.chars().take(SHORT - 1).collect();
        format!("{cut}…")
    } else {
        text
    }
}

/// A value's summary (for `setVariable`'s answer).
pub fn short(value: &Value) -> String {
    summary(&Shown::default(), &Item::Data(value.clone()))
}

fn key_name(key: &Key) -> String {
    match key {
        Key::Index(i) => format!("[{i}]"),
        Key::Name(n) => n.clone(),
        Key::Other(text) => format!("[{text}]"),
    }
}

/// How a key is written after an expression (`.name`, `["a b"]`, `[3]`); `None` for a key
/// no expression can write.
fn accessor(key: &Key) -> Option<String> {
    match key {
        Key::Index(i) => Some(format!("[{i}]")),
        Key::Name(n) => {
            let identifier = n
                .chars()
                .next()
                .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
                && n.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
                && !lf_check::lua::is_lua_keyword(n);
            Some(if identifier {
                format!(".{n}")
            } else {
                format!("[{}]", lua_string(n))
            })
        }
        Key::Other(_) => None,
    }
}

/// `text` as a Lua (and LF) string literal.
fn lua_string(text: &str) -> String {
    let mut out = String::from("\"");
    for c in text.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// Replaces the part of `root` at `path` by `value`.
pub fn set_at(root: &mut Value, path: &[Key], value: Value) -> Result<(), String> {
    let Some((step, rest)) = path.split_first() else {
        *root = value;
        return Ok(());
    };
    match (root, step) {
        (Value::Struct(fields), Key::Name(name)) => {
            match fields.iter_mut().find(|(n, _)| n == name) {
                Some((_, v)) => set_at(v, rest, value),
                None if rest.is_empty() => {
                    fields.push((name.clone(), value));
                    Ok(())
                }
                None => Err(format!("no field `{name}`")),
            }
        }
        (Value::Array(items), Key::Index(i)) => {
            match usize::try_from(*i - 1).ok().and_then(|i| items.get_mut(i)) {
                Some(v) => set_at(v, rest, value),
                None => Err(format!("no item {i}")),
            }
        }
        _ => Err("that part of the value cannot be set".into()),
    }
}

/// The line target of the element a script part belongs to.
fn element_of(part: lf_run::source::Part) -> Target {
    use lf_run::source::Part;
    match part {
        Part::Port(i) => Target::Port(i),
        Part::Action(i) | Part::ActionCondition(i) => Target::Action(i),
        Part::Entry => Target::Entry,
        Part::Exit => Target::Exit,
        Part::Where => Target::Header,
    }
}
