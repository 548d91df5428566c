//! Decompile: the compiled model back to `.lf` source in the canonical style (2-space indent,
//! one element per line, a blank line between children and between element groups, `-->`
//! before the first child, struct fields and clientData entries one per line ending in `;`).
//!
//! Compiling the output gives back an equal JSON value. Element order inside a state is fixed:
//! ports, clientData, types, entry/exit, actions, children. Children are ordered so that their
//! arrows come out in the order of the parent's `connections` (the first child first where
//! that keeps the order).

use crate::dedent::dedent;
use crate::model::{Body, Child, ClientData, Connection, Expr, Path, Root, State, Type};
use std::fmt::Write as _;

/// Why a model has no source form.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum DecompileError {
    #[error("`{name}` cannot be written as {what} in .lf source")]
    Name { name: String, what: &'static str },
    #[error("connection from `{state}` via port `{port}`, which `{state}` does not have")]
    DanglingConnection { state: String, port: String },
    #[error("connection from `{0}`, which is not a child")]
    UnknownSource(String),
    #[error("{0} cannot be written in .lf source")]
    Inexpressible(String),
}

const STRUCTURAL: &[&str] = &[
    "port",
    "entry",
    "exit",
    "action",
    "barrier",
    "where",
    "clientData",
    "parameterType",
    "resultType",
    "variableType",
];
const VALUE_KEYWORDS: &[&str] = &["true", "false", "nil", "and", "or", "not"];
const WIDTH: usize = 100;

fn is_word(text: &str) -> bool {
    let mut chars = text.chars();
    chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// IDENT: a word that is no keyword.
fn is_ident(text: &str) -> bool {
    is_word(text) && !STRUCTURAL.contains(&text) && !VALUE_KEYWORDS.contains(&text)
}

/// Name = IDENT | STRUCT_KW (ports, fields, clientData keys).
fn is_name(text: &str) -> bool {
    is_word(text) && !VALUE_KEYWORDS.contains(&text)
}

fn check(ok: bool, name: &str, what: &'static str) -> Result<(), DecompileError> {
    if ok {
        Ok(())
    } else {
        Err(DecompileError::Name {
            name: name.to_string(),
            what,
        })
    }
}

/// The source of the machine `name` (the file stem of its JSON).
pub fn decompile(root: &Root, name: &str) -> Result<String, DecompileError> {
    check(is_ident(name), name, "a state name")?;
    let mut printer = Printer::default();
    match &root.body {
        Body::State(state) => {
            printer.open(name);
            printer.state_body(state, &root.client_data, &[])?;
            printer.close(&root.parameter)?;
        }
        Body::Link(target) => {
            check(is_ident(target), target, "a link target")?;
            printer.link(name, false, target, &[], &root.client_data, &root.parameter)?;
        }
    }
    // The canonical formatter has the last word on layout; the printer's output is already
    // close to it and is kept if the formatter refuses it.
    match lf_syntax::format::format(&printer.out) {
        Ok(formatted) => Ok(formatted),
        Err(_) => Ok(printer.out),
    }
}

#[derive(Default)]
struct Printer {
    out: String,
    indent: usize,
}

impl Printer {
    fn line(&mut self, text: &str) {
        for _ in 0..self.indent {
            self.out.push_str("  ");
        }
        self.out.push_str(text);
        self.out.push('\n');
    }

    fn blank(&mut self) {
        if !self.out.ends_with("{\n") && !self.out.is_empty() {
            self.out.push('\n');
        }
    }

    fn column(&self) -> usize {
        self.indent * 2
    }

    fn open(&mut self, head: &str) {
        self.line(&format!("{head} {{"));
        self.indent += 1;
    }

    /// Closes a body, with ` where value` unless the parameter is the empty default.
    fn close(&mut self, parameter: &Expr) -> Result<(), DecompileError> {
        self.indent = self.indent.saturating_sub(1);
        if is_default_parameter(parameter) {
            self.line("}");
        } else {
            let value = self.block_value(parameter, "} where ".len())?;
            self.line(&format!("}} where {value}"));
        }
        Ok(())
    }

    /// `ports` are this state's outgoing connections in the parent (used for link bodies and
    /// inline children alike).
    fn state_body(
        &mut self,
        state: &State,
        client_data: &ClientData,
        outgoing: &[&Connection],
    ) -> Result<(), DecompileError> {
        let mut ports: Vec<_> = state.ports.iter().collect();
        ports.sort_by_key(|port| port.priority);
        for connection in outgoing {
            let port = connection.port.as_deref().unwrap_or("");
            if !state.ports.iter().any(|p| p.name == port) {
                return Err(DecompileError::DanglingConnection {
                    state: connection.source.clone(),
                    port: port.to_string(),
                });
            }
        }
        for port in &ports {
            check(is_name(&port.name), &port.name, "a port name")?;
            let head = format!("port {} ", port.name);
            let condition = self.condition(&port.condition, head.len())?;
            let targets: Vec<_> = outgoing
                .iter()
                .filter(|c| c.port.as_deref() == Some(port.name.as_str()))
                .collect();
            match targets.as_slice() {
                [] => self.line(&format!("{head}{condition}")),
                [target] => {
                    check(
                        is_ident(&target.destination),
                        &target.destination,
                        "a state name",
                    )?;
                    self.line(&format!("{head}{condition} -> {}", target.destination));
                }
                _ => {
                    return Err(DecompileError::Inexpressible(format!(
                        "port `{}` of `{}` connected twice",
                        port.name, targets[0].source
                    )))
                }
            }
        }
        self.group_break(!ports.is_empty());
        let had = self.client_data(client_data)?;
        self.group_break(had);

        let mut had_types = false;
        for (keyword, ty) in [
            ("parameterType", &state.parameter_type),
            ("resultType", &state.result_type),
            ("variableType", &state.variable_type),
        ] {
            if !ty.is_empty_struct() {
                let text = self.block_type(ty, keyword.len() + 1)?;
                self.line(&format!("{keyword} {text}"));
                had_types = true;
            }
        }
        self.group_break(had_types);

        let mut had_scripts = false;
        for (keyword, script) in [("entry", &state.entry), ("exit", &state.exit)] {
            if let Some(script) = script {
                match self.script(script, true, keyword.len() + 1) {
                    Some(text) => self.line_block(&format!("{keyword} {text}")),
                    None => self.line(&format!("{keyword} {}", quote(script))),
                }
                had_scripts = true;
            }
        }
        self.group_break(had_scripts);

        for action in &state.actions {
            let condition = self.inline_expr(&action.condition, "action ".len())?;
            let column = "action ".len() + condition.len() + 1;
            let script = self
                .script(&action.function, false, column)
                .ok_or_else(|| {
                    DecompileError::Inexpressible("an action script containing `}@`".to_string())
                })?;
            self.line_block(&format!("action {condition} {script}"));
        }
        self.group_break(!state.actions.is_empty());

        self.children(state)?;
        // Drop a trailing blank line before the closing brace.
        while self.out.ends_with("\n\n") {
            self.out.pop();
        }
        Ok(())
    }

    fn group_break(&mut self, had: bool) {
        if had {
            self.blank();
        }
    }

    /// Writes a possibly multi-line text, indenting every line after the first as given.
    fn line_block(&mut self, text: &str) {
        let mut lines = text.split('\n');
        if let Some(first) = lines.next() {
            self.line(first);
        }
        for line in lines {
            // Continuation lines carry their own indentation already.
            self.out.push_str(line);
            self.out.push('\n');
        }
    }

    fn client_data(&mut self, client_data: &ClientData) -> Result<bool, DecompileError> {
        if client_data.is_empty() {
            return Ok(false);
        }
        self.open("clientData");
        for (key, value) in client_data.iter() {
            check(is_name(key), key, "a clientData key")?;
            let head = format!("{key}: ");
            let text = self.block_value(value, head.len())?;
            self.line_block(&format!("{head}{text};"));
        }
        self.indent -= 1;
        self.line("}");
        Ok(true)
    }

    fn children(&mut self, state: &State) -> Result<(), DecompileError> {
        for connection in &state.connections {
            if !state.children.contains_key(&connection.source) {
                return Err(DecompileError::UnknownSource(connection.source.clone()));
            }
        }
        if let Some(first) = &state.first {
            if !state.children.contains_key(first) {
                return Err(DecompileError::Inexpressible(format!(
                    "first child `{first}`, which does not exist"
                )));
            }
        }
        for (i, name) in child_order(state).into_iter().enumerate() {
            let Some(child) = state.children.get(name) else {
                continue;
            };
            if i > 0 {
                self.blank();
            }
            check(is_ident(name), name, "a state name")?;
            let first = state.first.as_deref() == Some(name);
            let outgoing: Vec<&Connection> = state
                .connections
                .iter()
                .filter(|c| c.source == name)
                .collect();
            let marker = if first { "--> " } else { "" };
            match child {
                Child::Barrier { client_data } => {
                    if !client_data.is_empty() {
                        return Err(DecompileError::Inexpressible(format!(
                            "clientData on barrier `{name}`"
                        )));
                    }
                    if outgoing.iter().any(|c| c.port.is_some()) {
                        return Err(DecompileError::Inexpressible(format!(
                            "a port connection from barrier `{name}`"
                        )));
                    }
                    if outgoing.is_empty() {
                        self.line(&format!("{marker}barrier {name} {{}}"));
                    } else {
                        self.open(&format!("{marker}barrier {name}"));
                        for connection in &outgoing {
                            check(
                                is_ident(&connection.destination),
                                &connection.destination,
                                "a state name",
                            )?;
                            self.line(&format!("-> {}", connection.destination));
                        }
                        self.indent -= 1;
                        self.line("}");
                    }
                }
                Child::Machine {
                    parameter,
                    body: Body::State(inner),
                    client_data,
                } => {
                    if outgoing.iter().any(|c| c.port.is_none()) {
                        return Err(DecompileError::Inexpressible(format!(
                            "a port-less connection from state `{name}`"
                        )));
                    }
                    self.open(&format!("{marker}{name}"));
                    self.state_body(inner, client_data, &outgoing)?;
                    self.close(parameter)?;
                }
                Child::Machine {
                    parameter,
                    body: Body::Link(target),
                    client_data,
                } => {
                    check(is_ident(target), target, "a link target")?;
                    if outgoing.iter().any(|c| c.port.is_none()) {
                        return Err(DecompileError::Inexpressible(format!(
                            "a port-less connection from link `{name}`"
                        )));
                    }
                    self.link(name, first, target, &outgoing, client_data, parameter)?;
                }
            }
        }
        Ok(())
    }

    fn link(
        &mut self,
        name: &str,
        first: bool,
        target: &str,
        outgoing: &[&Connection],
        client_data: &ClientData,
        parameter: &Expr,
    ) -> Result<(), DecompileError> {
        let marker = if first { "--> " } else { "" };
        let head = format!("{marker}{name} <- {target}");
        if outgoing.is_empty() && client_data.is_empty() {
            if is_default_parameter(parameter) {
                self.line(&format!("{head} {{}}"));
            } else {
                let value = self.block_value(parameter, head.len() + " {} where ".len())?;
                self.line_block(&format!("{head} {{}} where {value}"));
            }
            return Ok(());
        }
        self.open(&head);
        let mut seen: Vec<&str> = Vec::new();
        for connection in outgoing {
            let port = connection.port.as_deref().unwrap_or("");
            check(is_name(port), port, "a port name")?;
            check(
                is_ident(&connection.destination),
                &connection.destination,
                "a state name",
            )?;
            if seen.contains(&port) {
                return Err(DecompileError::Inexpressible(format!(
                    "port `{port}` of `{name}` connected twice"
                )));
            }
            seen.push(port);
            self.line(&format!("port {port} -> {}", connection.destination));
        }
        if !outgoing.is_empty() && !client_data.is_empty() {
            self.blank();
        }
        self.client_data(client_data)?;
        self.close(parameter)
    }

    /// A script block, or `None` when no block reproduces the text exactly (then `entry` and
    /// `exit` use the string form; `lossy` is false for actions, which need a block).
    fn script(&self, text: &str, exact: bool, column: usize) -> Option<String> {
        if text.contains("}@") {
            return None;
        }
        if text.is_empty() {
            return Some("@{}@".to_string());
        }
        if !text.contains('\n') {
            let candidate = format!("@{{ {text} }}@");
            let fits = self.column() + column + candidate.len() <= WIDTH;
            if (fits || text.trim() != text) && (!exact || dedent(&format!(" {text} ")) == text) {
                return Some(candidate);
            }
        }
        let inner = "  ".repeat(self.indent + 1);
        let mut block = String::from("@{\n");
        for line in text.split('\n') {
            if !line.trim().is_empty() {
                block.push_str(&inner);
                block.push_str(line);
            } else {
                block.push_str(line);
            }
            block.push('\n');
        }
        block.push_str(&"  ".repeat(self.indent));
        block.push_str("}@");
        let content = &block[2..block.len() - 2];
        if !exact || dedent(content) == text {
            Some(block)
        } else {
            None
        }
    }

    /// A value standing at element level (`where`, clientData): structs one field per line.
    fn block_value(&self, expr: &Expr, column: usize) -> Result<String, DecompileError> {
        match expr {
            Expr::Struct(fields) if !fields.is_empty() => {
                let inner = "  ".repeat(self.indent + 1);
                let mut out = String::from("{\n");
                for (name, value) in fields.iter() {
                    check(is_name(name), name, "a field name")?;
                    let head = format!("{name}: ");
                    let sub = Printer {
                        out: String::new(),
                        indent: self.indent + 1,
                    };
                    let text = sub.block_value(value, inner.len() + head.len())?;
                    let _ = writeln!(out, "{inner}{head}{text};");
                }
                out.push_str(&"  ".repeat(self.indent));
                out.push('}');
                Ok(out)
            }
            Expr::String(text) if text.contains('\n') => match self.script(text, true, column) {
                Some(block) => Ok(block),
                None => Ok(quote(text)),
            },
            Expr::Array(items) if !items.is_empty() => {
                let inline = expression(expr, 0)?;
                if self.column() + column + inline.len() < WIDTH {
                    return Ok(inline);
                }
                let inner = "  ".repeat(self.indent + 1);
                let sub = Printer {
                    out: String::new(),
                    indent: self.indent + 1,
                };
                let mut out = String::from("[\n");
                for (i, item) in items.iter().enumerate() {
                    let inline = expression(item, 0)?;
                    let text = if sub.column() + inline.len() < WIDTH {
                        inline
                    } else {
                        sub.block_value(item, 0)?
                    };
                    let comma = if i + 1 < items.len() { "," } else { "" };
                    let _ = writeln!(out, "{inner}{text}{comma}");
                }
                out.push_str(&"  ".repeat(self.indent));
                out.push(']');
                Ok(out)
            }
            other => self.inline_expr(other, column),
        }
    }

    /// An expression on one line; nested structs stay inline when they fit, else they break.
    fn inline_expr(&self, expr: &Expr, column: usize) -> Result<String, DecompileError> {
        let text = expression(expr, 0)?;
        if self.column() + column + text.len() <= WIDTH || !matches!(expr, Expr::Struct(_)) {
            Ok(text)
        } else {
            self.block_value(expr, column)
        }
    }

    /// A port condition; a long `or`/`and` chain breaks after each operator, the continuation
    /// lines indented two levels.
    fn condition(&self, expr: &Expr, column: usize) -> Result<String, DecompileError> {
        let inline = expression(expr, 0)?;
        // Leave room for a ` -> target`.
        if self.column() + column + inline.len() + 24 <= WIDTH {
            return Ok(inline);
        }
        let Some((op, _, _)) = operator(expr).filter(|(op, _, _)| *op == "or" || *op == "and")
        else {
            return Ok(inline);
        };
        let mut operands = Vec::new();
        let mut rest = expr;
        while let Some((this, _, args)) = operator(rest) {
            if this != op || args.len() != 2 {
                break;
            }
            operands.push(&args[1]);
            rest = &args[0];
        }
        operands.push(rest);
        operands.reverse();
        let p = binary_precedence(op).unwrap_or(1);
        let continuation = format!("\n{}", "  ".repeat(self.indent + 2));
        let mut out = String::new();
        for (i, operand) in operands.iter().enumerate() {
            let min = if i == 0 { p } else { p + 1 };
            if i > 0 {
                out.push_str(&format!(" {op}{continuation}"));
            }
            out.push_str(&expression(operand, min)?);
        }
        Ok(out)
    }

    /// A type at element level: struct types one field per line.
    fn block_type(&self, ty: &Type, column: usize) -> Result<String, DecompileError> {
        let inline = type_text(ty)?;
        match ty {
            Type::Struct(fields)
                if !fields.is_empty()
                    && (fields.len() > 1 || self.column() + column + inline.len() > WIDTH) =>
            {
                let inner = "  ".repeat(self.indent + 1);
                let mut out = String::from("{\n");
                for (name, field) in fields.iter() {
                    check(is_name(name), name, "a field name")?;
                    let sub = Printer {
                        out: String::new(),
                        indent: self.indent + 1,
                    };
                    let text = sub.block_type(field, inner.len())?;
                    let _ = writeln!(out, "{inner}{text} {name};");
                }
                out.push_str(&"  ".repeat(self.indent));
                out.push('}');
                Ok(out)
            }
            _ => Ok(inline),
        }
    }
}

fn is_default_parameter(parameter: &Expr) -> bool {
    matches!(parameter, Expr::Struct(fields) if fields.is_empty())
}

/// Children in an order that keeps the parent's connection order (see the module docs).
fn child_order(state: &State) -> Vec<&str> {
    let names: Vec<&str> = state.children.keys().collect();
    // Keep the stored order when it already gives the connections back (lfc's own output),
    // so that decompiling and compiling again reproduces the bytes.
    if emitted_connections(state, &names) == state.connections.iter().collect::<Vec<_>>() {
        return names;
    }
    let source_at = |name: &str| state.connections.iter().position(|c| c.source == name);
    let destination_at = |name: &str| state.connections.iter().position(|c| c.destination == name);
    let first_source = state.connections.first().map(|c| c.source.as_str());
    let mut keyed: Vec<(f64, usize, &str)> = names
        .iter()
        .enumerate()
        .map(|(i, &name)| {
            let key = if state.first.as_deref() == Some(name)
                && (source_at(name).is_none() || first_source == Some(name))
            {
                -1.0
            } else if let Some(at) = source_at(name) {
                at as f64
            } else if let Some(at) = destination_at(name) {
                at as f64 + 0.5
            } else {
                f64::MAX
            };
            (key, i, name)
        })
        .collect();
    keyed.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    keyed.into_iter().map(|(_, _, name)| name).collect()
}

/// The connections as the printer emits them for children in `order`: an inline child's in
/// port priority order, a link's and a barrier's in stored order.
fn emitted_connections<'s>(state: &'s State, order: &[&str]) -> Vec<&'s Connection> {
    let mut out = Vec::new();
    for &name in order {
        let outgoing = state.connections.iter().filter(|c| c.source == name);
        match state.children.get(name) {
            Some(Child::Machine {
                body: Body::State(inner),
                ..
            }) => {
                let mut ports: Vec<_> = inner.ports.iter().collect();
                ports.sort_by_key(|port| port.priority);
                let outgoing: Vec<_> = outgoing.collect();
                for port in ports {
                    out.extend(
                        outgoing
                            .iter()
                            .copied()
                            .filter(|c| c.port.as_deref() == Some(port.name.as_str())),
                    );
                }
            }
            _ => out.extend(outgoing),
        }
    }
    out
}

fn type_text(ty: &Type) -> Result<String, DecompileError> {
    Ok(match ty {
        Type::Base(base) => base.as_str().to_string(),
        Type::Array {
            length,
            element_type,
        } => match length {
            Some(length) => format!("[{length}]{}", type_text(element_type)?),
            None => format!("[]{}", type_text(element_type)?),
        },
        Type::Struct(fields) if fields.is_empty() => "{}".to_string(),
        Type::Struct(fields) => {
            let mut out = String::from("{ ");
            for (name, field) in fields.iter() {
                check(is_name(name), name, "a field name")?;
                let _ = write!(out, "{} {name}; ", type_text(field)?);
            }
            out.push('}');
            out
        }
    })
}

/// A STRING literal with the escapes of §2.6.
fn quote(text: &str) -> String {
    let mut out = String::with_capacity(text.len() + 2);
    out.push('"');
    for c in text.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\t' => out.push_str("\\t"),
            '\r' => out.push_str("\\r"),
            other => out.push(other),
        }
    }
    out.push('"');
    out
}

/// Number text that lexes back to the same double: integral values without a dot.
fn number(value: f64) -> Result<String, DecompileError> {
    if !value.is_finite() {
        return Err(DecompileError::Inexpressible(format!("the number {value}")));
    }
    if value == value.trunc() && value.abs() < 1e15 {
        return Ok(format!("{}", value as i64));
    }
    let debug = format!("{value:?}");
    Ok(if debug.contains('e') {
        debug
    } else {
        format!("{value}")
    })
}

const UNARY: &[&str] = &["not", "-", "#"];

fn binary_precedence(op: &str) -> Option<u8> {
    Some(match op {
        "or" => 1,
        "and" => 2,
        "==" | "~=" | "<" | "<=" | ">" | ">=" => 3,
        ".." => 4,
        "+" | "-" => 5,
        "*" | "/" | "%" => 6,
        _ => return None,
    })
}

/// Operator form of a call, if it is one: (op, precedence, arity).
fn operator(expr: &Expr) -> Option<(&str, u8, &[Expr])> {
    let Expr::Funcall {
        access_path: Path::Identifier(op),
        arguments,
    } = expr
    else {
        return None;
    };
    match arguments.len() {
        2 => binary_precedence(op).map(|p| (op.as_str(), p, arguments.as_slice())),
        1 if UNARY.contains(&op.as_str()) => Some((op.as_str(), 7, arguments.as_slice())),
        _ => None,
    }
}

/// The binding strength of an expression as printed: 8 for postfix-level operands.
fn precedence(expr: &Expr) -> u8 {
    match expr {
        Expr::Float(value) if *value < 0.0 => 7,
        _ => operator(expr).map(|(_, p, _)| p).unwrap_or(8),
    }
}

/// An expression in source form; `min` is the precedence the context needs.
fn expression(expr: &Expr, min: u8) -> Result<String, DecompileError> {
    let text = match expr {
        Expr::Null => "nil".to_string(),
        Expr::Float(value) => number(*value)?,
        Expr::String(text) => quote(text),
        Expr::Bool(value) => value.to_string(),
        Expr::Struct(fields) if fields.is_empty() => "{}".to_string(),
        Expr::Struct(fields) => {
            let mut out = String::from("{ ");
            for (name, value) in fields.iter() {
                check(is_name(name), name, "a field name")?;
                let _ = write!(out, "{name}: {}; ", expression(value, 0)?);
            }
            out.push('}');
            out
        }
        Expr::Array(items) => {
            let items: Result<Vec<_>, _> = items.iter().map(|item| expression(item, 0)).collect();
            format!("[{}]", items?.join(", "))
        }
        Expr::AccessPath(path) => path_text(path)?,
        Expr::Funcall {
            access_path,
            arguments,
        } => match operator(expr) {
            Some((op, p, args)) if args.len() == 2 => {
                // `..` is right-associative, the others left.
                let (left_min, right_min) = if op == ".." { (p + 1, p) } else { (p, p + 1) };
                let lhs = expression(&args[0], left_min)?;
                let rhs = expression(&args[1], right_min)?;
                format!("{lhs} {op} {rhs}")
            }
            Some((op, _, args)) => {
                let operand = expression(&args[0], 7)?;
                if op == "not" || operand.starts_with('-') {
                    format!("{op} {operand}")
                } else {
                    format!("{op}{operand}")
                }
            }
            None => {
                let callee = path_text(access_path)?;
                let arguments: Result<Vec<_>, _> =
                    arguments.iter().map(|arg| expression(arg, 0)).collect();
                format!("{callee}({})", arguments?.join(", "))
            }
        },
    };
    if precedence(expr) < min {
        Ok(format!("({text})"))
    } else {
        Ok(text)
    }
}

/// The object of `.name` / `[i]`: postfix-level expressions as they are, others in parentheses.
fn object_text(expr: &Expr) -> Result<String, DecompileError> {
    let text = expression(expr, 0)?;
    let postfix = match expr {
        Expr::AccessPath(_) => true,
        Expr::Funcall { .. } => operator(expr).is_none(),
        _ => false,
    };
    Ok(if postfix { text } else { format!("({text})") })
}

fn path_text(path: &Path) -> Result<String, DecompileError> {
    match path {
        Path::Identifier(name) => {
            check(is_ident(name), name, "an identifier")?;
            Ok(name.clone())
        }
        Path::Member { name, expression } => {
            check(is_word(name), name, "a member name")?;
            Ok(format!("{}.{name}", object_text(expression)?))
        }
        Path::Index {
            index,
            expression: object,
        } => Ok(format!(
            "{}[{}]",
            object_text(object)?,
            expression(index, 0)?
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Map;

    fn call(op: &str, arguments: Vec<Expr>) -> Expr {
        Expr::Funcall {
            access_path: Path::Identifier(op.to_string()),
            arguments,
        }
    }

    fn name(n: &str) -> Expr {
        Expr::AccessPath(Path::Identifier(n.to_string()))
    }

    #[test]
    fn operators_get_parentheses_only_where_needed() {
        let a_or_b = call("or", vec![name("a"), name("b")]);
        let and = call("and", vec![a_or_b.clone(), name("c")]);
        assert_eq!(expression(&and, 0).unwrap(), "(a or b) and c");
        let chain = call("or", vec![a_or_b.clone(), name("c")]);
        assert_eq!(expression(&chain, 0).unwrap(), "a or b or c");
        let right = call("or", vec![name("c"), a_or_b]);
        assert_eq!(expression(&right, 0).unwrap(), "c or (a or b)");
        let not = call("not", vec![call("==", vec![name("a"), name("b")])]);
        assert_eq!(expression(&not, 0).unwrap(), "not (a == b)");
        let neg = call("-", vec![name("x")]);
        assert_eq!(expression(&neg, 0).unwrap(), "-x");
        let minus = call("-", vec![name("x"), Expr::Float(-1.0)]);
        assert_eq!(expression(&minus, 0).unwrap(), "x - -1");
        let cat = call(
            "..",
            vec![call("..", vec![name("a"), name("b")]), name("c")],
        );
        assert_eq!(expression(&cat, 0).unwrap(), "(a .. b) .. c");
    }

    #[test]
    fn numbers_lex_back_to_the_same_value() {
        assert_eq!(number(1.0).unwrap(), "1");
        assert_eq!(number(-0.0).unwrap(), "0");
        assert_eq!(number(0.05).unwrap(), "0.05");
        assert_eq!(number(1e-7).unwrap(), "1e-7");
        assert_eq!(number(1e300).unwrap(), "1e300");
    }

    #[test]
    fn paths_and_calls() {
        let child = Expr::Funcall {
            access_path: Path::Identifier("child".into()),
            arguments: vec![Expr::String("x".into())],
        };
        let port = Expr::Funcall {
            access_path: Path::Member {
                name: "port".into(),
                expression: Box::new(child),
            },
            arguments: vec![Expr::String("p".into())],
        };
        assert_eq!(expression(&port, 0).unwrap(), "child(\"x\").port(\"p\")");
        let index = Expr::AccessPath(Path::Index {
            index: Box::new(Expr::Float(2.0)),
            expression: Box::new(Expr::Float(1.0)),
        });
        assert_eq!(expression(&index, 0).unwrap(), "(1)[2]");
        let bad = Expr::AccessPath(Path::Identifier("not".into()));
        assert!(expression(&bad, 0).is_err());
    }

    #[test]
    fn strings_and_scripts() {
        assert_eq!(quote("a\"b\\\n"), "\"a\\\"b\\\\\\n\"");
        let printer = Printer::default();
        assert_eq!(printer.script("f(1)", true, 0).unwrap(), "@{ f(1) }@");
        assert_eq!(
            printer.script("a\n  b", true, 0).unwrap(),
            "@{\n  a\n    b\n}@"
        );
        assert_eq!(printer.script("  a\n  b", true, 0), None);
        assert_eq!(printer.script("x }@ y", true, 0), None);
        assert_eq!(printer.script("", true, 0).unwrap(), "@{}@");
    }

    #[test]
    fn a_small_machine() {
        let mut children = Map::new();
        children.insert(
            "a",
            Child::Machine {
                parameter: Expr::Float(1.0),
                body: Body::Link("lib".into()),
                client_data: Map::new(),
            },
        );
        let state = State {
            children,
            first: Some("a".into()),
            ports: vec![crate::model::Port {
                condition: Expr::Bool(true),
                priority: 0,
                name: "done".into(),
            }],
            ..State::default()
        };
        let root = Root {
            parameter: Expr::empty_struct(),
            body: Body::State(Box::new(state)),
            client_data: Map::new(),
        };
        assert_eq!(
            decompile(&root, "m").unwrap(),
            "m {\n  port done true\n\n  --> a <- lib {} where 1\n}\n"
        );
        assert!(decompile(&root, "port").is_err());
    }
}
