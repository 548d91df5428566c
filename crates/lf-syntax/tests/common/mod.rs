//! Helpers shared by the integration tests: corpus and fixture discovery, a compact AST printer
//! and a diagnostics renderer with exact positions.
#![allow(dead_code)]

use lf_syntax::ast::*;
use std::fmt::Write;
use std::path::{Path, PathBuf};

pub const FIXTURES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures");

/// The 11 reference `.lf` files, sorted by path.
pub fn corpus_files() -> Vec<PathBuf> {
    let mut files = lf_test_support::corpus_lf_files("the_reference_platform");
    files.retain(|p| p.parent().is_some_and(|d| d.ends_with("sources")));
    files
}

pub fn fixture_files(area: &str) -> Vec<PathBuf> {
    lf_test_support::lf_files(&Path::new(FIXTURES).join(area))
}

#[allow(unused_imports)] // not every test file renders diagnostics
pub use lf_test_support::render_diagnostics;

/// A compact, readable form of the AST: one line per state and element, expressions as
/// S-expressions. With `spans`, states and elements carry their byte ranges.
pub fn print_file(file: &File, source: &str, spans: bool) -> String {
    let mut p = Printer {
        out: String::new(),
        source,
        spans,
    };
    match &file.root {
        Some(root) => p.state(root, 0),
        None => p.out.push_str("(no root)\n"),
    }
    p.out
}

struct Printer<'a> {
    out: String,
    source: &'a str,
    spans: bool,
}

impl Printer<'_> {
    fn line(&mut self, depth: usize, text: &str, span: lf_syntax::Span) {
        for _ in 0..depth {
            self.out.push_str("  ");
        }
        self.out.push_str(text);
        if self.spans {
            let _ = write!(self.out, " @{}..{}", span.start, span.end);
        }
        self.out.push('\n');
    }

    fn state(&mut self, state: &State, depth: usize) {
        let first = if state.first.is_some() { "--> " } else { "" };
        match &state.kind {
            StateKind::Inline(body) => {
                self.line(
                    depth,
                    &format!("{first}state {}", state.name.text),
                    state.span,
                );
                self.elements(&body.elements, depth + 1);
            }
            StateKind::Link(link) => {
                let target = match &link.target {
                    LinkTarget::Static(name) => name.text.clone(),
                    LinkTarget::Dynamic(expr) => format!("dynamic {}", self.expr(expr)),
                };
                self.line(
                    depth,
                    &format!("{first}link {} <- {target}", state.name.text),
                    state.span,
                );
                for item in &link.body.items {
                    match item {
                        LinkItem::Port(port) => self.port(port, depth + 1),
                        LinkItem::ClientData(data) => self.client_data(data, depth + 1),
                    }
                }
            }
            StateKind::Barrier(barrier) => {
                let targets: Vec<&str> = barrier
                    .targets
                    .iter()
                    .map(|t| t.name.text.as_str())
                    .collect();
                self.line(
                    depth,
                    &format!(
                        "{first}barrier {} -> [{}]",
                        state.name.text,
                        targets.join(", ")
                    ),
                    state.span,
                );
            }
        }
        if let Some(clause) = &state.where_clause {
            let value = self.expr(&clause.value);
            self.line(depth + 1, &format!("where {value}"), clause.span);
        }
    }

    fn elements(&mut self, elements: &[Element], depth: usize) {
        for element in elements {
            match element {
                Element::Port(port) => self.port(port, depth),
                Element::Entry(script) => {
                    let text = format!("entry {}", self.script(&script.script));
                    self.line(depth, &text, script.span)
                }
                Element::Exit(script) => {
                    let text = format!("exit {}", self.script(&script.script));
                    self.line(depth, &text, script.span)
                }
                Element::Action(action) => {
                    let condition = match &action.condition {
                        Some(c) => self.expr(c),
                        None => "(none)".into(),
                    };
                    let text = format!("action {condition} {}", self.script(&action.script));
                    self.line(depth, &text, action.span)
                }
                Element::TypeDecl(decl) => {
                    let ty = self.ty(&decl.ty, depth);
                    self.line(depth, &format!("{} {ty}", decl.kind.keyword()), decl.span)
                }
                Element::ClientData(data) => self.client_data(data, depth),
                Element::Child(state) => self.state(state, depth),
            }
        }
    }

    fn port(&mut self, port: &Port, depth: usize) {
        let mut text = format!("port {}", port.name.text);
        if let Some(condition) = &port.condition {
            let _ = write!(text, " {}", self.expr(condition));
        }
        if let Some(target) = &port.target {
            let _ = write!(text, " -> {}", target.name.text);
        }
        self.line(depth, &text, port.span);
    }

    fn client_data(&mut self, data: &ClientData, depth: usize) {
        self.line(depth, "clientData", data.span);
        for entry in &data.entries {
            let value = self.expr(&entry.value);
            self.line(
                depth + 1,
                &format!("{}: {value}", entry.key.text),
                entry.span,
            );
        }
    }

    fn script(&self, script: &Script) -> String {
        let form = match script.form {
            ScriptForm::Block => "script",
            ScriptForm::String => "string-script",
        };
        let content = script.content.text(self.source);
        let lines = content.lines().count();
        format!("{form}[{} bytes, {lines} lines]", content.len())
    }

    /// Types print inline; struct types with several fields print one field per line.
    fn ty(&self, ty: &Type, depth: usize) -> String {
        match &ty.kind {
            TypeKind::Base(base) => base.as_str().to_owned(),
            TypeKind::Array { length, element } => {
                let n = length.map(|l| l.value.to_string()).unwrap_or_default();
                format!("[{n}]{}", self.ty(element, depth))
            }
            TypeKind::Struct(fields) if fields.len() <= 2 => {
                let inner: Vec<String> = fields
                    .iter()
                    .map(|f| format!("{} {};", self.ty(&f.ty, depth), f.name.text))
                    .collect();
                format!("{{ {} }}", inner.join(" "))
            }
            TypeKind::Struct(fields) => {
                let pad = "  ".repeat(depth + 1);
                let mut s = String::from("{\n");
                for f in fields {
                    let _ = writeln!(s, "{pad}{} {};", self.ty(&f.ty, depth + 1), f.name.text);
                }
                let _ = write!(s, "{}}}", "  ".repeat(depth));
                s
            }
            TypeKind::Interface(members) => {
                let inner: Vec<String> = members
                    .iter()
                    .map(|m| match m {
                        Member::Port(name) => format!("port {}", name.text),
                        Member::TypeDecl(d) => {
                            format!("{} {}", d.kind.keyword(), self.ty(&d.ty, depth))
                        }
                    })
                    .collect();
                format!("interface {{ {} }}", inner.join(" "))
            }
            TypeKind::Error => "<error>".into(),
        }
    }

    fn expr(&self, expr: &Expr) -> String {
        match &expr.kind {
            ExprKind::Number(n) => {
                let text = expr.span.text(self.source);
                if n.float_spelled {
                    format!("{text}f")
                } else {
                    text.to_owned()
                }
            }
            ExprKind::String(s) => format!("{s:?}"),
            ExprKind::Script(script) => self.script(script),
            ExprKind::Bool(b) => b.to_string(),
            ExprKind::Nil => "nil".into(),
            ExprKind::Name(name) => name.text.clone(),
            ExprKind::Struct(fields) => {
                let inner: Vec<String> = fields
                    .iter()
                    .map(|f| format!("{}: {}", f.name.text, self.expr(&f.value)))
                    .collect();
                format!("{{{}}}", inner.join("; "))
            }
            ExprKind::Array(items) => {
                let inner: Vec<String> = items.iter().map(|e| self.expr(e)).collect();
                format!("[{}]", inner.join(", "))
            }
            ExprKind::Paren(inner) => format!("(paren {})", self.expr(inner)),
            ExprKind::Member { object, name } => format!("(. {} {})", self.expr(object), name.text),
            ExprKind::Index { object, index } => {
                format!("(index {} {})", self.expr(object), self.expr(index))
            }
            ExprKind::Call { callee, args } => {
                let mut s = format!("(call {}", self.expr(callee));
                for arg in args {
                    let _ = write!(s, " {}", self.expr(arg));
                }
                s.push(')');
                s
            }
            ExprKind::Unary { op, operand, .. } => {
                format!("({} {})", op.as_str(), self.expr(operand))
            }
            ExprKind::Binary { op, lhs, rhs, .. } => {
                format!("({} {} {})", op.as_str(), self.expr(lhs), self.expr(rhs))
            }
            ExprKind::AnonState(body) => format!("(anon-state {} elements)", body.elements.len()),
            ExprKind::Error => "<error>".into(),
        }
    }
}
