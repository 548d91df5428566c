//! Decompile: the compiled model back to `.lf` source. It builds the `lf_syntax` AST of the
//! machine and prints it with the formatter ([`lf_syntax::format::print`]), so the layout is
//! `lfc fmt`'s; what is decided here is the content: names, element order, the spelling of
//! numbers, strings and scripts, and the parentheses the operators need.
//!
//! Compiling the output gives back an equal JSON value. Element order inside a state is fixed:
//! ports, clientData, types, entry/exit, actions, children, with a blank line between the
//! groups. Children are ordered so that their arrows come out in the order of the parent's
//! `connections` (the first child first where that keeps the order).

use crate::dedent::dedent;
use crate::model::{Body, Child, ClientData, Connection, Expr, Map, Path, Root, State, Type};
use lf_syntax::ast::{self, BinaryOp, UnaryOp};
use lf_syntax::{Span, TokenKind};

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

const WIDTH: usize = lf_syntax::format::MAX_WIDTH;

/// Binding strength of `.name`, `[i]` and calls: above every operator of the table.
const POSTFIX: u8 = UnaryOp::PRECEDENCE + 1;

/// The kind of token `text` lexes to when it is one word.
fn word_kind(text: &str) -> Option<TokenKind> {
    let lexed = lf_syntax::lexer::lex(text);
    match lexed.tokens.as_slice() {
        [token] if token.kind.is_word() && token.span.len() as usize == text.len() => {
            Some(token.kind)
        }
        _ => None,
    }
}

/// IDENT: a word that is no keyword (state names, link targets, identifiers).
fn is_ident(text: &str) -> bool {
    word_kind(text) == Some(TokenKind::Ident)
}

/// Name = IDENT | STRUCT_KW (ports, fields, clientData keys).
fn is_name(text: &str) -> bool {
    word_kind(text).is_some_and(|kind| kind == TokenKind::Ident || kind.is_structural_keyword())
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
    let mut builder = Builder::default();
    let head = Head {
        name,
        first: false,
        client_data: &root.client_data,
        parameter: &root.parameter,
        outgoing: &[],
        level: 0,
    };
    let state = match &root.body {
        Body::State(state) => builder.inline_state(head, state)?,
        Body::Link(target) => {
            check(is_ident(target), target, "a link target")?;
            builder.link(head, target)?
        }
    };
    Ok(lf_syntax::format::print(&state, &builder.src))
}

/// What a state is given by its parent: its name, whether it is the first child, its
/// clientData, its `where` value, its outgoing connections, and its nesting depth.
#[derive(Clone, Copy)]
struct Head<'m> {
    name: &'m str,
    first: bool,
    client_data: &'m ClientData,
    parameter: &'m Expr,
    outgoing: &'m [&'m Connection],
    /// 0 for the root; its elements print at `level + 1`.
    level: usize,
}

/// Builds the AST and the text its leaves point into: every token is appended to `src` (with
/// a space after it) and its node spans what was appended for it, so the tree reads like a
/// parsed one. An empty line in `src` between two elements asks the printer for a blank line.
#[derive(Default)]
struct Builder {
    src: String,
}

impl Builder {
    fn mark(&self) -> u32 {
        self.src.len() as u32
    }

    /// Appends one token's text; its span.
    fn token(&mut self, text: &str) -> Span {
        let start = self.mark();
        self.src.push_str(text);
        let span = Span::new(start, self.mark());
        self.src.push(' ');
        span
    }

    fn name(&mut self, text: &str) -> ast::Name {
        ast::Name {
            text: text.to_string(),
            span: self.token(text),
        }
    }

    /// What was appended since `start`.
    fn since(&self, start: u32) -> Span {
        Span::new(start, self.mark())
    }

    /// Separates element groups: the printer keeps one empty line here.
    fn group_break(&mut self, elements_before: bool) {
        if elements_before {
            self.src.push_str("\n\n");
        }
    }

    fn first_marker(&mut self, first: bool) -> Option<Span> {
        first.then(|| self.token("-->"))
    }

    fn where_clause(
        &mut self,
        parameter: &Expr,
        level: usize,
    ) -> Result<Option<ast::Where>, DecompileError> {
        if is_default_parameter(parameter) {
            return Ok(None);
        }
        let start = self.mark();
        let keyword = self.token("where");
        let value = self.block_value(parameter, level)?;
        Ok(Some(ast::Where {
            keyword,
            value,
            span: self.since(start),
        }))
    }

    fn inline_state(
        &mut self,
        head: Head<'_>,
        state: &State,
    ) -> Result<ast::State, DecompileError> {
        let start = self.mark();
        let first = self.first_marker(head.first);
        let name = self.name(head.name);
        let body = self.state_body(state, head)?;
        let where_clause = self.where_clause(head.parameter, head.level)?;
        Ok(ast::State {
            name,
            first,
            kind: ast::StateKind::Inline(body),
            where_clause,
            span: self.since(start),
        })
    }

    /// The elements of an inline state, in groups (see the module docs).
    fn state_body(
        &mut self,
        state: &State,
        head: Head<'_>,
    ) -> Result<ast::StateBody, DecompileError> {
        let start = self.token("{");
        let level = head.level + 1;
        let mut elements = Vec::new();

        let mut ports: Vec<_> = state.ports.iter().collect();
        ports.sort_by_key(|port| port.priority);
        for connection in head.outgoing {
            let port = connection.port.as_deref().unwrap_or("");
            if !state.ports.iter().any(|p| p.name == port) {
                return Err(DecompileError::DanglingConnection {
                    state: connection.source.clone(),
                    port: port.to_string(),
                });
            }
        }
        for port in ports {
            check(is_name(&port.name), &port.name, "a port name")?;
            let targets: Vec<_> = head
                .outgoing
                .iter()
                .filter(|c| c.port.as_deref() == Some(port.name.as_str()))
                .collect();
            let destination = match targets.as_slice() {
                [] => None,
                [target] => Some(target.destination.as_str()),
                _ => {
                    return Err(DecompileError::Inexpressible(format!(
                        "port `{}` of `{}` connected twice",
                        port.name, targets[0].source
                    )))
                }
            };
            let start = self.mark();
            let keyword = self.token("port");
            let name = self.name(&port.name);
            let condition = self.expr(&port.condition, 0)?;
            let target = self.target(destination)?;
            elements.push(ast::Element::Port(ast::Port {
                name,
                condition: Some(condition),
                target,
                span: self.since(keyword.start.min(start)),
            }));
        }

        self.group_break(!elements.is_empty());
        if let Some(data) = self.client_data(head.client_data, level)? {
            elements.push(ast::Element::ClientData(data));
        }

        self.group_break(!elements.is_empty());
        for (kind, ty) in [
            (ast::TypeDeclKind::Parameter, &state.parameter_type),
            (ast::TypeDeclKind::Result, &state.result_type),
            (ast::TypeDeclKind::Variable, &state.variable_type),
        ] {
            if !ty.is_empty_struct() {
                let keyword = self.token(kind.keyword());
                let ty = self.ty(ty)?;
                elements.push(ast::Element::TypeDecl(ast::TypeDecl {
                    kind,
                    keyword,
                    ty,
                    span: self.since(keyword.start),
                }));
            }
        }

        self.group_break(!elements.is_empty());
        for (keyword, script) in [("entry", &state.entry), ("exit", &state.exit)] {
            let Some(text) = script else { continue };
            let keyword_span = self.token(keyword);
            let script = match script_block(text, true, level, keyword.len() + 1) {
                Some(block) => self.script(&block, ast::ScriptForm::Block),
                None => self.script(&quote(text), ast::ScriptForm::String),
            };
            let element = ast::ScriptElement {
                keyword: keyword_span,
                script,
                span: self.since(keyword_span.start),
            };
            elements.push(if keyword == "entry" {
                ast::Element::Entry(element)
            } else {
                ast::Element::Exit(element)
            });
        }

        self.group_break(!elements.is_empty());
        for action in &state.actions {
            let keyword = self.token("action");
            let condition = self.expr(&action.condition, 0)?;
            let condition_width = lf_syntax::format::flat(&condition, &self.src)
                .chars()
                .count();
            let column = "action ".len() + condition_width + 1;
            let block = script_block(&action.function, false, level, column).ok_or_else(|| {
                DecompileError::Inexpressible("an action script containing `}@`".to_string())
            })?;
            let script = self.script(&block, ast::ScriptForm::Block);
            elements.push(ast::Element::Action(ast::Action {
                keyword,
                condition: Some(condition),
                script,
                span: self.since(keyword.start),
            }));
        }

        self.group_break(!elements.is_empty());
        self.children(state, level, &mut elements)?;
        self.token("}");
        Ok(ast::StateBody {
            elements,
            span: self.since(start.start),
        })
    }

    /// `-> destination`.
    fn target(&mut self, destination: Option<&str>) -> Result<Option<ast::Target>, DecompileError> {
        let Some(destination) = destination else {
            return Ok(None);
        };
        check(is_ident(destination), destination, "a state name")?;
        Ok(Some(ast::Target {
            arrow: self.token("->"),
            name: self.name(destination),
        }))
    }

    /// A script token (`text` already spelled as a block or a string); `content` is what lies
    /// between its two-byte or one-byte delimiters.
    fn script(&mut self, text: &str, form: ast::ScriptForm) -> ast::Script {
        let span = self.token(text);
        let delimiter = if form == ast::ScriptForm::Block { 2 } else { 1 };
        ast::Script {
            span,
            content: Span::new(span.start + delimiter, span.end - delimiter),
            form,
        }
    }

    fn client_data(
        &mut self,
        client_data: &ClientData,
        level: usize,
    ) -> Result<Option<ast::ClientData>, DecompileError> {
        if client_data.is_empty() {
            return Ok(None);
        }
        let keyword = self.token("clientData");
        self.token("{");
        let mut entries = Vec::new();
        for (key, value) in client_data.iter() {
            let (key, value, span) = self.keyed(
                key,
                "a clientData key",
                |b, v| b.block_value(v, level + 1),
                value,
            )?;
            entries.push(ast::Entry { key, value, span });
        }
        self.token("}");
        Ok(Some(ast::ClientData {
            keyword,
            entries,
            span: self.since(keyword.start),
        }))
    }

    fn children(
        &mut self,
        state: &State,
        level: usize,
        elements: &mut Vec<ast::Element>,
    ) -> Result<(), DecompileError> {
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
        for name in child_order(state) {
            let Some(child) = state.children.get(name) else {
                continue;
            };
            check(is_ident(name), name, "a state name")?;
            let first = state.first.as_deref() == Some(name);
            let outgoing: Vec<&Connection> = state
                .connections
                .iter()
                .filter(|c| c.source == name)
                .collect();
            let child = match child {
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
                    self.barrier(name, first, &outgoing)?
                }
                Child::Machine {
                    parameter,
                    body,
                    client_data,
                } => {
                    if outgoing.iter().any(|c| c.port.is_none()) {
                        let what = match body {
                            Body::State(_) => "state",
                            Body::Link(_) => "link",
                        };
                        return Err(DecompileError::Inexpressible(format!(
                            "a port-less connection from {what} `{name}`"
                        )));
                    }
                    let head = Head {
                        name,
                        first,
                        client_data,
                        parameter,
                        outgoing: &outgoing,
                        level,
                    };
                    match body {
                        Body::State(inner) => self.inline_state(head, inner)?,
                        Body::Link(target) => {
                            check(is_ident(target), target, "a link target")?;
                            self.link(head, target)?
                        }
                    }
                }
            };
            elements.push(ast::Element::Child(child));
        }
        Ok(())
    }

    fn barrier(
        &mut self,
        name: &str,
        first: bool,
        outgoing: &[&Connection],
    ) -> Result<ast::State, DecompileError> {
        let start = self.mark();
        let first = self.first_marker(first);
        let keyword = self.token("barrier");
        let name = self.name(name);
        let open = self.token("{");
        let mut targets = Vec::new();
        for connection in outgoing {
            targets.extend(self.target(Some(&connection.destination))?);
        }
        self.token("}");
        Ok(ast::State {
            name,
            first,
            kind: ast::StateKind::Barrier(ast::Barrier {
                keyword,
                targets,
                body: self.since(open.start),
            }),
            where_clause: None,
            span: self.since(start),
        })
    }

    /// `name <- target { port p -> sibling … clientData { … } } where …`.
    fn link(&mut self, head: Head<'_>, target: &str) -> Result<ast::State, DecompileError> {
        let start = self.mark();
        let first = self.first_marker(head.first);
        let name = self.name(head.name);
        let arrow = self.token("<-");
        let target = ast::LinkTarget::Static(self.name(target));
        let open = self.token("{");
        let mut items = Vec::new();
        let mut seen: Vec<&str> = Vec::new();
        for connection in head.outgoing {
            let port = connection.port.as_deref().unwrap_or("");
            check(is_name(port), port, "a port name")?;
            if seen.contains(&port) {
                return Err(DecompileError::Inexpressible(format!(
                    "port `{port}` of `{}` connected twice",
                    head.name
                )));
            }
            seen.push(port);
            let keyword = self.token("port");
            let port_name = self.name(port);
            let target = self.target(Some(&connection.destination))?;
            items.push(ast::LinkItem::Port(ast::Port {
                name: port_name,
                condition: None,
                target,
                span: self.since(keyword.start),
            }));
        }
        self.group_break(!items.is_empty());
        if let Some(data) = self.client_data(head.client_data, head.level + 1)? {
            items.push(ast::LinkItem::ClientData(data));
        }
        self.token("}");
        let body = ast::LinkBody {
            items,
            span: self.since(open.start),
        };
        let where_clause = self.where_clause(head.parameter, head.level)?;
        Ok(ast::State {
            name,
            first,
            kind: ast::StateKind::Link(ast::Link {
                arrow,
                target,
                body,
            }),
            where_clause,
            span: self.since(start),
        })
    }

    /// A value standing at element level (`where`, clientData, and the fields and items of a
    /// struct or array there), printed at `level`: a string with line breaks becomes a script
    /// block when that reproduces it.
    fn block_value(&mut self, expr: &Expr, level: usize) -> Result<ast::Expr, DecompileError> {
        let start = self.mark();
        let kind = match expr {
            Expr::Struct(fields) if !fields.is_empty() => {
                ast::ExprKind::Struct(self.fields(fields, |b, v| b.block_value(v, level + 1))?)
            }
            Expr::Array(items) if !items.is_empty() => {
                ast::ExprKind::Array(self.items(items, |b, v| b.block_value(v, level + 1))?)
            }
            Expr::String(text) if text.contains('\n') => match script_block(text, true, level, 0) {
                Some(block) => {
                    let script = self.script(&block, ast::ScriptForm::Block);
                    return Ok(ast::Expr {
                        span: script.span,
                        kind: ast::ExprKind::Script(script),
                    });
                }
                None => return self.expr(expr, 0),
            },
            other => return self.expr(other, 0),
        };
        Ok(ast::Expr {
            kind,
            span: self.since(start),
        })
    }

    /// `key: value;` of clientData or a struct literal, the value built by `build`.
    fn keyed(
        &mut self,
        key: &str,
        what: &'static str,
        mut build: impl FnMut(&mut Self, &Expr) -> Result<ast::Expr, DecompileError>,
        value: &Expr,
    ) -> Result<(ast::Name, ast::Expr, Span), DecompileError> {
        check(is_name(key), key, what)?;
        let start = self.mark();
        let key = self.name(key);
        self.token(":");
        let value = build(self, value)?;
        self.token(";");
        Ok((key, value, self.since(start)))
    }

    /// The fields of `{ a: 1; b: 2; }`, each value built by `build`.
    fn fields(
        &mut self,
        fields: &Map<Expr>,
        mut build: impl FnMut(&mut Self, &Expr) -> Result<ast::Expr, DecompileError>,
    ) -> Result<Vec<ast::FieldValue>, DecompileError> {
        self.token("{");
        let mut out = Vec::new();
        for (name, value) in fields.iter() {
            let (name, value, span) = self.keyed(name, "a field name", &mut build, value)?;
            out.push(ast::FieldValue { name, value, span });
        }
        self.token("}");
        Ok(out)
    }

    /// The items of `[1, 2]`, each built by `build`.
    fn items(
        &mut self,
        items: &[Expr],
        mut build: impl FnMut(&mut Self, &Expr) -> Result<ast::Expr, DecompileError>,
    ) -> Result<Vec<ast::Expr>, DecompileError> {
        self.token("[");
        let mut out = Vec::new();
        for item in items {
            out.push(build(self, item)?);
            self.token(",");
        }
        self.token("]");
        Ok(out)
    }

    /// An expression in source form, in parentheses when it binds looser than `min`.
    fn expr(&mut self, expr: &Expr, min: u8) -> Result<ast::Expr, DecompileError> {
        let start = self.mark();
        let open = (precedence(expr) < min).then(|| self.token("("));
        let inner_start = self.mark();
        let kind = match expr {
            Expr::Null => {
                self.token("nil");
                ast::ExprKind::Nil
            }
            Expr::Bool(value) => {
                self.token(if *value { "true" } else { "false" });
                ast::ExprKind::Bool(*value)
            }
            Expr::Float(value) if *value < 0.0 => {
                let op_span = self.token("-");
                let operand = self.number(-value)?;
                ast::ExprKind::Unary {
                    op: UnaryOp::Neg,
                    op_span,
                    operand: Box::new(operand),
                }
            }
            Expr::Float(value) => {
                let inner = self.number(*value)?;
                return self.wrap(start, open, inner);
            }
            Expr::String(text) => {
                // A leaf's span is exactly its token: the printer copies that text.
                let inner = ast::Expr {
                    span: self.token(&quote(text)),
                    kind: ast::ExprKind::String(text.clone()),
                };
                return self.wrap(start, open, inner);
            }
            Expr::Struct(fields) => {
                ast::ExprKind::Struct(self.fields(fields, |b, v| b.expr(v, 0))?)
            }
            Expr::Array(items) => ast::ExprKind::Array(self.items(items, |b, v| b.expr(v, 0))?),
            Expr::AccessPath(path) => {
                let inner = self.path(path)?;
                return self.wrap(start, open, inner);
            }
            Expr::Funcall {
                access_path,
                arguments,
            } => match operator(expr) {
                Some(Operator::Binary(op)) => {
                    // Operands as strong as the operator on its associative side, stronger
                    // on the other.
                    let p = op.precedence();
                    let (left, right) = if op.is_right_associative() {
                        (p + 1, p)
                    } else {
                        (p, p + 1)
                    };
                    let lhs = self.expr(&arguments[0], left)?;
                    let op_span = self.token(op.as_str());
                    let rhs = self.expr(&arguments[1], right)?;
                    ast::ExprKind::Binary {
                        op,
                        op_span,
                        lhs: Box::new(lhs),
                        rhs: Box::new(rhs),
                    }
                }
                Some(Operator::Unary(op)) => {
                    let op_span = self.token(op.as_str());
                    let operand = self.expr(&arguments[0], UnaryOp::PRECEDENCE)?;
                    ast::ExprKind::Unary {
                        op,
                        op_span,
                        operand: Box::new(operand),
                    }
                }
                None => {
                    let callee = self.path(access_path)?;
                    self.token("(");
                    let mut args = Vec::new();
                    for argument in arguments {
                        args.push(self.expr(argument, 0)?);
                        self.token(",");
                    }
                    self.token(")");
                    ast::ExprKind::Call {
                        callee: Box::new(callee),
                        args,
                    }
                }
            },
        };
        let inner = ast::Expr {
            kind,
            span: self.since(inner_start),
        };
        self.wrap(start, open, inner)
    }

    /// `inner` in parentheses when `open` (the `(` token) was written before it.
    fn wrap(
        &mut self,
        start: u32,
        open: Option<Span>,
        inner: ast::Expr,
    ) -> Result<ast::Expr, DecompileError> {
        if open.is_none() {
            return Ok(inner);
        }
        self.token(")");
        Ok(ast::Expr {
            kind: ast::ExprKind::Paren(Box::new(inner)),
            span: self.since(start),
        })
    }

    fn number(&mut self, value: f64) -> Result<ast::Expr, DecompileError> {
        let text = number(value)?;
        let float_spelled = text.contains(['.', 'e']);
        Ok(ast::Expr {
            span: self.token(&text),
            kind: ast::ExprKind::Number(ast::Number {
                value,
                float_spelled,
            }),
        })
    }

    /// A name, `object.name` or `object[index]`.
    fn path(&mut self, path: &Path) -> Result<ast::Expr, DecompileError> {
        let start = self.mark();
        let kind = match path {
            Path::Identifier(name) => {
                check(is_ident(name), name, "an identifier")?;
                ast::ExprKind::Name(self.name(name))
            }
            Path::Member { name, expression } => {
                check(word_kind(name).is_some(), name, "a member name")?;
                let object = self.object(expression)?;
                self.token(".");
                ast::ExprKind::Member {
                    object: Box::new(object),
                    name: self.name(name),
                }
            }
            Path::Index {
                index,
                expression: object,
            } => {
                let object = self.object(object)?;
                self.token("[");
                let index = self.expr(index, 0)?;
                self.token("]");
                ast::ExprKind::Index {
                    object: Box::new(object),
                    index: Box::new(index),
                }
            }
        };
        Ok(ast::Expr {
            kind,
            span: self.since(start),
        })
    }

    /// The object of `.name` / `[i]`: paths and calls as they are, anything else (literals
    /// too: `(1)[2]`) in parentheses.
    fn object(&mut self, expr: &Expr) -> Result<ast::Expr, DecompileError> {
        let postfix = match expr {
            Expr::AccessPath(_) => true,
            Expr::Funcall { .. } => operator(expr).is_none(),
            _ => false,
        };
        if postfix {
            self.expr(expr, 0)
        } else {
            let start = self.mark();
            let open = Some(self.token("("));
            let inner = self.expr(expr, 0)?;
            self.wrap(start, open, inner)
        }
    }

    fn ty(&mut self, ty: &Type) -> Result<ast::Type, DecompileError> {
        let start = self.mark();
        let kind = match ty {
            Type::Base(base) => {
                self.token(base.as_str());
                let base = ast::BaseType::from_word(base.as_str()).ok_or_else(|| {
                    DecompileError::Inexpressible(format!("the type `{}`", base.as_str()))
                })?;
                ast::TypeKind::Base(base)
            }
            Type::Array {
                length,
                element_type,
            } => {
                self.token("[");
                let length = length.map(|value| ast::ArrayLength {
                    value,
                    span: self.token(&value.to_string()),
                });
                self.token("]");
                ast::TypeKind::Array {
                    length,
                    element: Box::new(self.ty(element_type)?),
                }
            }
            Type::Struct(fields) => {
                self.token("{");
                let mut out = Vec::new();
                for (name, field) in fields.iter() {
                    check(is_name(name), name, "a field name")?;
                    let start = self.mark();
                    let ty = self.ty(field)?;
                    let name = self.name(name);
                    self.token(";");
                    out.push(ast::Field {
                        ty,
                        name,
                        span: self.since(start),
                    });
                }
                self.token("}");
                ast::TypeKind::Struct(out)
            }
        };
        Ok(ast::Type {
            kind,
            span: self.since(start),
        })
    }
}

/// A script block for `text` printed at indentation `level` after `column` characters of its
/// line, or `None` when no block reproduces the text exactly (with `exact`; `entry`, `exit` and
/// values then use the string form, actions always need a block). Short scripts stay on one
/// line: `@{ f() }@`.
fn script_block(text: &str, exact: bool, level: usize, column: usize) -> Option<String> {
    if text.contains("}@") {
        return None;
    }
    if text.is_empty() {
        return Some("@{}@".to_string());
    }
    if !text.contains('\n') {
        let candidate = format!("@{{ {text} }}@");
        let fits = level * 2 + column + candidate.len() <= WIDTH;
        if (fits || text.trim() != text) && (!exact || dedent(&format!(" {text} ")) == text) {
            return Some(candidate);
        }
    }
    let inner = "  ".repeat(level + 1);
    let mut block = String::from("@{\n");
    for line in text.split('\n') {
        if !line.trim().is_empty() {
            block.push_str(&inner);
        }
        block.push_str(line);
        block.push('\n');
    }
    block.push_str(&"  ".repeat(level));
    block.push_str("}@");
    let content = &block[2..block.len() - 2];
    if !exact || dedent(content) == text {
        Some(block)
    } else {
        None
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

/// An operator call of the compiled form: `{"identifier": "<op>"}` with one or two arguments.
enum Operator {
    Unary(UnaryOp),
    Binary(BinaryOp),
}

fn operator(expr: &Expr) -> Option<Operator> {
    let Expr::Funcall {
        access_path: Path::Identifier(op),
        arguments,
    } = expr
    else {
        return None;
    };
    match arguments.len() {
        2 => BinaryOp::from_symbol(op).map(Operator::Binary),
        1 => UnaryOp::from_symbol(op).map(Operator::Unary),
        _ => None,
    }
}

/// The binding strength of an expression as printed (from the operator table in `ast.rs`).
fn precedence(expr: &Expr) -> u8 {
    match (expr, operator(expr)) {
        (Expr::Float(value), _) if *value < 0.0 => UnaryOp::PRECEDENCE,
        (_, Some(Operator::Binary(op))) => op.precedence(),
        (_, Some(Operator::Unary(_))) => UnaryOp::PRECEDENCE,
        _ => POSTFIX,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn call(op: &str, arguments: Vec<Expr>) -> Expr {
        Expr::Funcall {
            access_path: Path::Identifier(op.to_string()),
            arguments,
        }
    }

    fn name(n: &str) -> Expr {
        Expr::AccessPath(Path::Identifier(n.to_string()))
    }

    /// The expression as the formatter prints it.
    fn expression(expr: &Expr) -> Result<String, DecompileError> {
        let mut builder = Builder::default();
        let ast = builder.expr(expr, 0)?;
        Ok(lf_syntax::format::flat(&ast, &builder.src))
    }

    #[test]
    fn operators_get_parentheses_only_where_needed() {
        let a_or_b = call("or", vec![name("a"), name("b")]);
        let and = call("and", vec![a_or_b.clone(), name("c")]);
        assert_eq!(expression(&and).unwrap(), "(a or b) and c");
        let chain = call("or", vec![a_or_b.clone(), name("c")]);
        assert_eq!(expression(&chain).unwrap(), "a or b or c");
        let right = call("or", vec![name("c"), a_or_b]);
        assert_eq!(expression(&right).unwrap(), "c or (a or b)");
        let not = call("not", vec![call("==", vec![name("a"), name("b")])]);
        assert_eq!(expression(&not).unwrap(), "not (a == b)");
        let neg = call("-", vec![name("x")]);
        assert_eq!(expression(&neg).unwrap(), "-x");
        let minus = call("-", vec![name("x"), Expr::Float(-1.0)]);
        assert_eq!(expression(&minus).unwrap(), "x - -1");
        let negated = call("-", vec![Expr::Float(-1.0)]);
        assert_eq!(expression(&negated).unwrap(), "- -1");
        let cat = call(
            "..",
            vec![call("..", vec![name("a"), name("b")]), name("c")],
        );
        assert_eq!(expression(&cat).unwrap(), "(a .. b) .. c");
        let cat = call(
            "..",
            vec![name("a"), call("..", vec![name("b"), name("c")])],
        );
        assert_eq!(expression(&cat).unwrap(), "a .. b .. c");
    }

    #[test]
    fn numbers_lex_back_to_the_same_value() {
        assert_eq!(number(1.0).unwrap(), "1");
        assert_eq!(number(-0.0).unwrap(), "0");
        assert_eq!(number(0.05).unwrap(), "0.05");
        assert_eq!(number(1e-7).unwrap(), "1e-7");
        assert_eq!(number(1e300).unwrap(), "1e300");
        assert!(number(f64::NAN).is_err());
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
        assert_eq!(expression(&port).unwrap(), "child(\"x\").port(\"p\")");
        let index = Expr::AccessPath(Path::Index {
            index: Box::new(Expr::Float(2.0)),
            expression: Box::new(Expr::Float(1.0)),
        });
        assert_eq!(expression(&index).unwrap(), "(1)[2]");
        let bad = Expr::AccessPath(Path::Identifier("not".into()));
        assert!(expression(&bad).is_err());
        let keyword_member = Expr::AccessPath(Path::Member {
            name: "port".into(),
            expression: Box::new(name("x")),
        });
        assert_eq!(expression(&keyword_member).unwrap(), "x.port");
    }

    #[test]
    fn names_follow_the_lexer() {
        assert!(is_ident("plug_in"));
        assert!(!is_ident("port") && is_name("port"));
        assert!(!is_name("true") && !is_name("and"));
        assert!(!is_name("a b") && !is_name("1a") && !is_name(""));
    }

    #[test]
    fn strings_and_scripts() {
        assert_eq!(quote("a\"b\\\n"), "\"a\\\"b\\\\\\n\"");
        assert_eq!(script_block("f(1)", true, 0, 0).unwrap(), "@{ f(1) }@");
        assert_eq!(
            script_block("a\n  b", true, 0, 0).unwrap(),
            "@{\n  a\n    b\n}@"
        );
        assert_eq!(
            script_block("a", true, 1, 0).unwrap(),
            "@{ a }@",
            "short scripts stay on one line"
        );
        let long = "x".repeat(WIDTH);
        assert_eq!(
            script_block(&long, true, 1, 0).unwrap(),
            format!("@{{\n    {long}\n  }}@")
        );
        assert_eq!(script_block("  a\n  b", true, 0, 0), None);
        assert_eq!(script_block("x }@ y", true, 0, 0), None);
        assert_eq!(script_block("", true, 0, 0).unwrap(), "@{}@");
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
