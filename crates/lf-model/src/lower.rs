//! Lowering a checked AST to the compiled model (spec §5.2, §5.3).
//!
//! The input is expected to be free of errors (the compiler checks first); constructs that have
//! no compiled form yet (state interfaces, dynamic links, anonymous states) are reported as
//! LF5016 and nothing is produced. Lowering never panics on any AST.

use crate::dedent::dedent;
use crate::model::{
    Action, BaseType, Body, Child, ClientData, Connection, Expr, Map, Path, Port, Root, State, Type,
};
use crate::spans::{ActionSpans, PortSpans, ScriptSpans, SourceSpans, StateSpans};
use lf_syntax::ast;
use lf_syntax::{Code, Diagnostic, Span};

/// Why a file could not be lowered: one diagnostic per construct.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{} construct(s) cannot be compiled", diagnostics.len())]
pub struct LowerError {
    pub diagnostics: Vec<Diagnostic>,
}

/// Lowers the root of `file`; `source` is the text the AST was parsed from.
pub fn lower(file: &ast::File, source: &str) -> Result<Root, LowerError> {
    Lowering::new(source, false)
        .file(file)
        .map(|(root, _)| root)
}

/// Lowers as [`lower`] does and also says where each compiled part was written
/// ([`SourceSpans`]), for the runner's and the debugger's positions.
pub fn lower_with_spans(file: &ast::File, source: &str) -> Result<(Root, SourceSpans), LowerError> {
    Lowering::new(source, true)
        .file(file)
        .map(|(root, spans)| (root, spans.unwrap_or_default()))
}

impl<'s> Lowering<'s> {
    fn new(source: &'s str, with_spans: bool) -> Lowering<'s> {
        Lowering {
            source,
            diagnostics: Vec::new(),
            spans: with_spans.then(SourceSpans::default),
            path: Vec::new(),
        }
    }

    fn file(mut self, file: &ast::File) -> Result<(Root, Option<SourceSpans>), LowerError> {
        let root = match &file.root {
            Some(root) => self.root(root),
            None => {
                self.diagnostics.push(Diagnostic::new(
                    Code::LF0014,
                    file.span,
                    "file contains no state",
                ));
                None
            }
        };
        match root {
            Some(root) if self.diagnostics.is_empty() => Ok((root, self.spans)),
            _ => Err(LowerError {
                diagnostics: self.diagnostics,
            }),
        }
    }
}

/// Lowers one expression parsed alone ([`lf_syntax::parse_expression`]): a debugger's watch.
pub fn lower_expression(expr: &ast::Expr, source: &str) -> Result<Expr, LowerError> {
    let mut lowering = Lowering::new(source, false);
    let expr = lowering.expr(expr);
    lowering.finish(expr)
}

/// Lowers one type parsed alone ([`lf_syntax::parse_type`]): a RaceCom descriptor's.
pub fn lower_type(ty: &ast::Type, source: &str) -> Result<Type, LowerError> {
    let mut lowering = Lowering::new(source, false);
    let ty = lowering.ty(ty);
    lowering.finish(ty)
}

struct Lowering<'s> {
    source: &'s str,
    diagnostics: Vec<Diagnostic>,
    /// Recorded only for [`lower_with_spans`].
    spans: Option<SourceSpans>,
    /// The dotted path of the state being lowered.
    path: Vec<String>,
}

impl Lowering<'_> {
    fn finish<T>(self, lowered: T) -> Result<T, LowerError> {
        if self.diagnostics.is_empty() {
            Ok(lowered)
        } else {
            Err(LowerError {
                diagnostics: self.diagnostics,
            })
        }
    }

    fn unsupported(&mut self, span: Span, construct: &str) {
        self.diagnostics.push(Diagnostic::new(
            Code::LF5016,
            span,
            format!("{construct} cannot be compiled yet"),
        ));
    }

    fn text(&self, span: Span) -> &str {
        self.source.get(span.range()).unwrap_or("")
    }

    fn root(&mut self, root: &ast::State) -> Option<Root> {
        let parameter = self.parameter(root.where_clause.as_ref());
        self.path = vec![root.name.text.clone()];
        match &root.kind {
            ast::StateKind::Inline(body) => {
                let state = self.state(root, body);
                let client_data = self.client_data(root);
                Some(Root {
                    parameter,
                    body: Body::State(Box::new(state)),
                    client_data,
                })
            }
            ast::StateKind::Link(link) => {
                self.record_other(root);
                let target = self.link_target(link)?;
                let client_data = self.client_data(root);
                Some(Root {
                    parameter,
                    body: Body::Link(target),
                    client_data,
                })
            }
            ast::StateKind::Barrier(_) => {
                self.unsupported(root.span, "a barrier as the root");
                None
            }
        }
    }

    fn link_target(&mut self, link: &ast::Link) -> Option<String> {
        match &link.target {
            ast::LinkTarget::Static(name) => Some(name.text.clone()),
            ast::LinkTarget::Dynamic(expr) => {
                self.unsupported(expr.span, "a dynamic link");
                None
            }
        }
    }

    fn parameter(&mut self, where_clause: Option<&ast::Where>) -> Expr {
        match where_clause {
            Some(clause) => self.expr(&clause.value),
            None => Expr::empty_struct(),
        }
    }

    /// The state's (first) clientData block; further blocks are LF1009 material.
    fn client_data(&mut self, state: &ast::State) -> ClientData {
        let mut out = Map::new();
        if let Some(block) = state.client_data().first() {
            for entry in &block.entries {
                let value = self.expr(&entry.value);
                if !out.contains_key(&entry.key.text) {
                    out.insert(entry.key.text.clone(), value);
                }
            }
        }
        out
    }

    fn script(&mut self, script: &ast::Script) -> String {
        let content = self.text(script.content);
        match script.form {
            ast::ScriptForm::Block => dedent(content),
            // The legacy string form (LF0020) is compiled verbatim.
            ast::ScriptForm::String => lf_syntax::lexer::string_value(self.text(script.span)),
        }
    }

    /// Where a state that is not lowered by [`Lowering::state`] (a link, a barrier) was written.
    fn record_other(&mut self, node: &ast::State) {
        let header = match &node.kind {
            ast::StateKind::Barrier(barrier) => barrier.keyword,
            _ => node.name.span,
        };
        let link_ports = match &node.kind {
            ast::StateKind::Link(link) => link
                .body
                .ports()
                .map(|port| (port.name.text.clone(), port.span))
                .collect(),
            _ => Vec::new(),
        };
        self.record(StateSpans {
            header,
            where_clause: node.where_clause.as_ref().map(|w| w.value.span),
            link_ports,
            ..StateSpans::default()
        });
    }

    /// Keeps the spans of the state at the current path (the first state of a path wins, as the
    /// first child of a name is the one compiled).
    fn record(&mut self, spans: StateSpans) {
        if let Some(all) = &mut self.spans {
            all.states.entry(self.path.join(".")).or_insert(spans);
        }
    }

    fn state(&mut self, node: &ast::State, body: &ast::StateBody) -> State {
        let mut state = State::default();
        let mut spans = StateSpans {
            header: node.name.span,
            where_clause: node.where_clause.as_ref().map(|w| w.value.span),
            ..StateSpans::default()
        };
        let script_spans = |keyword: Span, script: &ast::Script| ScriptSpans {
            keyword,
            span: script.span,
            content: script.content,
            form: script.form,
        };
        for element in &body.elements {
            match element {
                ast::Element::Port(port) => {
                    spans.ports.push(PortSpans {
                        port: port.span,
                        condition: port.condition.as_ref().map(|c| c.span),
                    });
                    let condition = match &port.condition {
                        Some(condition) => self.expr(condition),
                        None => {
                            self.unsupported(port.span, "a port without a condition");
                            Expr::Null
                        }
                    };
                    state.ports.push(Port {
                        condition,
                        priority: state.ports.len() as u64,
                        name: port.name.text.clone(),
                    });
                }
                ast::Element::Entry(entry) => {
                    if state.entry.is_none() {
                        state.entry = Some(self.script(&entry.script));
                        spans.entry = Some(script_spans(entry.keyword, &entry.script));
                    }
                }
                ast::Element::Exit(exit) => {
                    if state.exit.is_none() {
                        state.exit = Some(self.script(&exit.script));
                        spans.exit = Some(script_spans(exit.keyword, &exit.script));
                    }
                }
                ast::Element::Action(action) => {
                    let condition = match &action.condition {
                        Some(condition) => self.expr(condition),
                        None => {
                            self.unsupported(action.span, "an action without a condition");
                            Expr::Null
                        }
                    };
                    let function = self.script(&action.script);
                    state.actions.push(Action {
                        condition,
                        function,
                    });
                    spans.actions.push(ActionSpans {
                        keyword: action.keyword,
                        condition: action.condition.as_ref().map(|c| c.span),
                        script: script_spans(action.keyword, &action.script),
                    });
                }
                ast::Element::TypeDecl(_) | ast::Element::ClientData(_) => {}
                ast::Element::Child(child) => {
                    self.path.push(child.name.text.clone());
                    self.child(child, &mut state);
                    self.path.pop();
                }
            }
        }
        self.record(spans);
        for kind in [
            ast::TypeDeclKind::Parameter,
            ast::TypeDeclKind::Result,
            ast::TypeDeclKind::Variable,
        ] {
            let Some(decl) = body.type_decls().find(|decl| decl.kind == kind) else {
                continue;
            };
            let ty = self.ty(&decl.ty);
            match kind {
                ast::TypeDeclKind::Parameter => state.parameter_type = ty,
                ast::TypeDeclKind::Result => state.result_type = ty,
                ast::TypeDeclKind::Variable => state.variable_type = ty,
            }
        }
        state
    }

    /// Adds `child` to `parent.children` and its arrows to `parent.connections`.
    fn child(&mut self, child: &ast::State, parent: &mut State) {
        let name = child.name.text.clone();
        if child.first.is_some() && parent.first.is_none() {
            parent.first = Some(name.clone());
        }
        if !matches!(child.kind, ast::StateKind::Inline(_)) {
            self.record_other(child);
        }
        let lowered = match &child.kind {
            ast::StateKind::Inline(body) => {
                let parameter = self.parameter(child.where_clause.as_ref());
                let state = self.state(child, body);
                Some(Child::Machine {
                    parameter,
                    body: Body::State(Box::new(state)),
                    client_data: self.client_data(child),
                })
            }
            ast::StateKind::Link(link) => {
                let parameter = self.parameter(child.where_clause.as_ref());
                self.link_target(link).map(|target| Child::Machine {
                    parameter,
                    body: Body::Link(target),
                    client_data: self.client_data(child),
                })
            }
            ast::StateKind::Barrier(_) => Some(Child::Barrier {
                client_data: Map::new(),
            }),
        };
        match &child.kind {
            ast::StateKind::Barrier(barrier) => {
                for target in &barrier.targets {
                    parent.connections.push(Connection {
                        source: name.clone(),
                        destination: target.name.text.clone(),
                        port: None,
                    });
                }
            }
            _ => {
                for port in child.ports() {
                    if let Some(target) = &port.target {
                        parent.connections.push(Connection {
                            source: name.clone(),
                            destination: target.name.text.clone(),
                            port: Some(port.name.text.clone()),
                        });
                    }
                }
            }
        }
        if let Some(lowered) = lowered {
            if !parent.children.contains_key(&name) {
                parent.children.insert(name, lowered);
            }
        }
    }

    fn ty(&mut self, ty: &ast::Type) -> Type {
        match &ty.kind {
            ast::TypeKind::Base(base) => Type::Base(match base {
                ast::BaseType::Int => BaseType::Int,
                ast::BaseType::Float => BaseType::Float,
                ast::BaseType::String => BaseType::String,
                ast::BaseType::Bool => BaseType::Bool,
            }),
            ast::TypeKind::Array { length, element } => Type::Array {
                length: length.map(|length| length.value),
                element_type: Box::new(self.ty(element)),
            },
            ast::TypeKind::Struct(fields) => {
                let mut out = Map::new();
                for field in fields {
                    let ty = self.ty(&field.ty);
                    if !out.contains_key(&field.name.text) {
                        out.insert(field.name.text.clone(), ty);
                    }
                }
                Type::Struct(out)
            }
            ast::TypeKind::Interface(_) => {
                self.unsupported(ty.span, "a state interface type");
                Type::empty()
            }
            ast::TypeKind::Error => {
                self.unsupported(ty.span, "an unparsable type");
                Type::empty()
            }
        }
    }

    fn call(&mut self, op: &str, arguments: Vec<Expr>) -> Expr {
        Expr::Funcall {
            access_path: Path::Identifier(op.to_string()),
            arguments,
        }
    }

    fn expr(&mut self, expr: &ast::Expr) -> Expr {
        match &expr.kind {
            ast::ExprKind::Number(number) => Expr::Float(number.value),
            ast::ExprKind::String(value) => Expr::String(value.clone()),
            ast::ExprKind::Script(script) => Expr::String(self.script(script)),
            ast::ExprKind::Bool(value) => Expr::Bool(*value),
            ast::ExprKind::Nil => Expr::Null,
            ast::ExprKind::Name(name) => Expr::AccessPath(Path::Identifier(name.text.clone())),
            ast::ExprKind::Struct(fields) => {
                let mut out = Map::new();
                for field in fields {
                    let value = self.expr(&field.value);
                    if !out.contains_key(&field.name.text) {
                        out.insert(field.name.text.clone(), value);
                    }
                }
                Expr::Struct(out)
            }
            ast::ExprKind::Array(items) => {
                Expr::Array(items.iter().map(|item| self.expr(item)).collect())
            }
            ast::ExprKind::Paren(inner) => self.expr(inner),
            ast::ExprKind::Member { .. } | ast::ExprKind::Index { .. } => match self.path(expr) {
                Some(path) => Expr::AccessPath(path),
                None => Expr::Null,
            },
            ast::ExprKind::Call { callee, args } => {
                let arguments = args.iter().map(|arg| self.expr(arg)).collect();
                match self.path(callee.unparen()) {
                    Some(access_path) => Expr::Funcall {
                        access_path,
                        arguments,
                    },
                    None => Expr::Null,
                }
            }
            ast::ExprKind::Unary { op, operand, .. } => {
                if *op == ast::UnaryOp::Neg {
                    if let Some(value) = negated_literal(operand) {
                        return Expr::Float(-value);
                    }
                }
                let operand = self.expr(operand);
                self.call(op.as_str(), vec![operand])
            }
            ast::ExprKind::Binary { op, lhs, rhs, .. } => {
                let lhs = self.expr(lhs);
                let rhs = self.expr(rhs);
                self.call(op.as_str(), vec![lhs, rhs])
            }
            ast::ExprKind::AnonState(_) => {
                self.unsupported(expr.span, "an anonymous state");
                Expr::Null
            }
            ast::ExprKind::Error => {
                self.unsupported(expr.span, "an unparsable expression");
                Expr::Null
            }
        }
    }

    /// The access path of a name, member or index expression (a callee or an operand).
    fn path(&mut self, expr: &ast::Expr) -> Option<Path> {
        match &expr.kind {
            ast::ExprKind::Name(name) => Some(Path::Identifier(name.text.clone())),
            ast::ExprKind::Member { object, name } => Some(Path::Member {
                name: name.text.clone(),
                expression: Box::new(self.expr(object)),
            }),
            ast::ExprKind::Index { object, index } => Some(Path::Index {
                index: Box::new(self.expr(index)),
                expression: Box::new(self.expr(object)),
            }),
            _ => {
                self.unsupported(expr.span, "a call of something other than a name or path");
                None
            }
        }
    }
}

/// The value of a number literal under any number of minus signs and parentheses, negation
/// already applied for the inner signs: `-(-1)` lowers to `1`.
fn negated_literal(expr: &ast::Expr) -> Option<f64> {
    match &expr.unparen().kind {
        ast::ExprKind::Number(number) => Some(number.value),
        ast::ExprKind::Unary {
            op: ast::UnaryOp::Neg,
            operand,
            ..
        } => negated_literal(operand).map(|value| -value),
        _ => None,
    }
}
