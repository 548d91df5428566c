//! The canonical formatter (`lfc fmt`). It prints the AST in the canonical style and weaves the
//! comments back in at their places; script blocks, strings and numbers are copied byte for byte
//! from the source. Files with syntax errors are refused. See the crate README for the style.

use crate::{ast::*, Diagnostic, Span, TokenKind};

/// Lines longer than this are broken where the style allows it.
pub const MAX_WIDTH: usize = 100;

#[derive(Debug, thiserror::Error)]
pub enum FormatError {
    /// The file has syntax errors; formatting it could change its meaning.
    #[error("the file has {} syntax error(s); fix them before formatting", .0.len())]
    SyntaxErrors(Vec<Diagnostic>),
}

/// Formats a whole file. Idempotent: `format(format(x)) == format(x)`.
pub fn format(text: &str) -> Result<String, FormatError> {
    let parse = crate::parse(text);
    if parse.has_errors() {
        return Err(FormatError::SyntaxErrors(
            parse
                .diagnostics
                .into_iter()
                .filter(Diagnostic::is_error)
                .collect(),
        ));
    }
    let comments = collect_comments(text, &parse.tokens);
    let mut printer = Printer::new(text, comments);
    if text.starts_with('\u{FEFF}') {
        printer.out.push('\u{FEFF}');
    }
    if let Some(root) = &parse.file.root {
        printer.comments_before(root.span.start, false);
        let header_end = printer.comments[..printer.next_comment]
            .last()
            .map(|c| c.span.end);
        if header_end.is_some_and(|end| blank_line_between(text, end, root.span.start)) {
            printer.blank_line();
        }
        printer.start_line();
        printer.state(root);
    }
    printer.comments_before(u32::MAX, false);
    Ok(printer.finish())
}

/// Prints a state machine that was built rather than parsed (decompile), in the same style.
///
/// The leaves the formatter copies byte for byte (numbers, strings, scripts, array lengths) take
/// their text from `src` through their spans, as in a parsed tree. Element spans decide the
/// blank lines between elements as in [`format`]: where `src` has an empty line between two
/// elements, one is kept. There are no comments.
pub fn print(root: &State, src: &str) -> String {
    let mut printer = Printer::new(src, Vec::new());
    printer.start_line();
    printer.state(root);
    printer.finish()
}

#[derive(Clone, Copy, Debug)]
struct Comment {
    span: Span,
    /// Something other than whitespace precedes it on its line.
    trailing: bool,
    /// An empty line separates it from what comes before.
    blank_before: bool,
}

fn collect_comments(text: &str, tokens: &[crate::Token]) -> Vec<Comment> {
    let mut comments = Vec::new();
    let mut newlines = 0usize;
    let mut seen_token = false;
    for token in tokens {
        match token.kind {
            TokenKind::Whitespace => {
                newlines += token.span.text(text).matches('\n').count();
            }
            TokenKind::Comment => {
                comments.push(Comment {
                    span: token.span,
                    trailing: seen_token && newlines == 0,
                    blank_before: newlines >= 2,
                });
                newlines = 0;
                seen_token = false;
            }
            TokenKind::Bom => {}
            _ => {
                newlines = 0;
                seen_token = true;
            }
        }
    }
    comments
}

/// Whether the source has an empty line between two offsets. The gap holds only trivia and
/// separators; comment text is skipped, so an empty line after a comment counts too.
fn blank_line_between(text: &str, from: u32, to: u32) -> bool {
    let gap = text
        .get(from as usize..to as usize)
        .unwrap_or("")
        .as_bytes();
    let mut newlines = 0;
    let mut in_comment = false;
    let mut i = 0;
    while i < gap.len() {
        let b = gap[i];
        if in_comment {
            if b == b'\n' {
                in_comment = false;
                newlines = 1;
            }
        } else {
            match b {
                b'\n' => {
                    newlines += 1;
                    if newlines >= 2 {
                        return true;
                    }
                }
                b' ' | b'\t' | b'\r' | 0x0B | 0x0C => {}
                b'-' if gap.get(i + 1) == Some(&b'-') => {
                    in_comment = true;
                    newlines = 0;
                }
                _ => newlines = 0,
            }
        }
        i += 1;
    }
    false
}

struct Printer<'a> {
    src: &'a str,
    out: String,
    indent: usize,
    comments: Vec<Comment>,
    next_comment: usize,
    /// A line comment was written; the next text starts a new line.
    need_newline: bool,
}

/// An expression on one line as [`format`] and [`print`] write it (leaves from `src`, as there).
pub fn flat(expr: &Expr, src: &str) -> String {
    let mut out = String::new();
    Printer::new(src, Vec::new()).flat_into(expr, &mut out);
    out
}

impl<'a> Printer<'a> {
    fn new(src: &'a str, comments: Vec<Comment>) -> Printer<'a> {
        Printer {
            src,
            out: String::with_capacity(src.len() + src.len() / 8),
            indent: 0,
            comments,
            next_comment: 0,
            need_newline: false,
        }
    }

    /// The output, ending in exactly one newline.
    fn finish(self) -> String {
        let mut out = self.out;
        while out.ends_with('\n') {
            out.pop();
        }
        out.push('\n');
        out
    }

    fn text(&self, span: Span) -> &str {
        self.src.get(span.range()).unwrap_or("")
    }

    fn column(&self) -> usize {
        let line = self.out.rsplit('\n').next().unwrap_or("");
        line.chars().count()
    }

    fn at_line_start(&self) -> bool {
        self.out.is_empty() || self.out.ends_with('\n')
    }

    fn newline(&mut self) {
        // No trailing spaces.
        while self.out.ends_with(' ') {
            self.out.pop();
        }
        self.out.push('\n');
        self.need_newline = false;
    }

    fn blank_line(&mut self) {
        if self.out.is_empty() {
            return;
        }
        if !self.at_line_start() {
            self.newline();
        }
        if !self.out.ends_with("\n\n") && !self.out.ends_with("{\n") {
            self.out.push('\n');
        }
    }

    /// Moves to a fresh, indented line.
    fn start_line(&mut self) {
        if !self.at_line_start() {
            self.newline();
        }
        for _ in 0..self.indent {
            self.out.push_str("  ");
        }
    }

    fn write(&mut self, text: &str) {
        if self.need_newline {
            self.newline();
            for _ in 0..self.indent + 1 {
                self.out.push_str("  ");
            }
        }
        self.out.push_str(text);
    }

    fn space(&mut self) {
        if !self.need_newline && !self.at_line_start() && !self.out.ends_with(' ') {
            self.out.push(' ');
        }
    }

    /// Writes the comments that start before `offset`. Trailing comments stay on their line;
    /// others get their own line (with the empty line before them kept). With `inline`, we are
    /// inside an element, so own-line comments continue it on an indented line.
    fn comments_before(&mut self, offset: u32, inline: bool) {
        while let Some(&comment) = self.comments.get(self.next_comment) {
            if comment.span.start >= offset {
                break;
            }
            self.next_comment += 1;
            let text = self.text(comment.span).trim_end().to_owned();
            if comment.trailing && !self.need_newline && !self.at_line_start() {
                self.space();
                self.out.push_str(&text);
            } else {
                if comment.blank_before {
                    self.blank_line();
                }
                if !self.at_line_start() {
                    self.newline();
                }
                let extra = usize::from(inline);
                for _ in 0..self.indent + extra {
                    self.out.push_str("  ");
                }
                self.out.push_str(&text);
            }
            self.need_newline = true;
        }
    }

    fn has_comment_within(&self, span: Span) -> bool {
        self.comments[self.next_comment..]
            .iter()
            .take_while(|c| c.span.start < span.end)
            .any(|c| c.span.start >= span.start)
    }

    // -----------------------------------------------------------------------------------------
    // States and elements.

    fn state(&mut self, state: &State) {
        if state.first.is_some() {
            self.write("--> ");
        }
        match &state.kind {
            StateKind::Inline(body) => {
                self.write(&state.name.text);
                self.write(" ");
                self.body(body);
            }
            StateKind::Link(link) => {
                self.write(&state.name.text);
                self.write(" <- ");
                match &link.target {
                    LinkTarget::Static(name) => self.write(&name.text),
                    LinkTarget::Dynamic(expr) => self.expr(expr),
                }
                self.write(" ");
                self.link_body(&link.body);
            }
            StateKind::Barrier(barrier) => {
                self.write("barrier ");
                self.write(&state.name.text);
                if barrier.targets.is_empty() && !self.has_comment_within(barrier.body) {
                    self.write(" {}");
                } else {
                    self.write(" {");
                    self.indent += 1;
                    for target in &barrier.targets {
                        self.comments_before(target.arrow.start, false);
                        self.start_line();
                        self.write("-> ");
                        self.write(&target.name.text);
                    }
                    self.comments_before(barrier.body.end.saturating_sub(1), false);
                    self.indent -= 1;
                    self.start_line();
                    self.write("}");
                }
            }
        }
        if let Some(clause) = &state.where_clause {
            self.comments_before(clause.keyword.start, true);
            self.space();
            self.write("where ");
            self.comments_before(clause.value.span.start, true);
            self.expr(&clause.value);
        }
    }

    fn body(&mut self, body: &StateBody) {
        let close = body.span.end.saturating_sub(1);
        if body.elements.is_empty() && !self.has_comment_within(body.span) {
            self.write("{}");
            return;
        }
        self.write("{");
        self.indent += 1;
        let mut previous: Option<&Element> = None;
        for element in &body.elements {
            let span = element.span();
            let is_child = matches!(element, Element::Child(_));
            if let Some(prev) = previous {
                let prev_child = matches!(prev, Element::Child(_));
                if is_child
                    || prev_child
                    || blank_line_between(self.src, prev.span().end, span.start)
                {
                    self.comments_before(self.first_own_line_comment_or(span.start), false);
                    self.blank_line();
                }
            }
            self.comments_before(span.start, false);
            self.start_line();
            self.element(element);
            previous = Some(element);
        }
        self.comments_before(close, false);
        self.indent -= 1;
        self.start_line();
        self.write("}");
    }

    /// The start of the first own-line comment before `offset` (trailing ones belong to the
    /// line above and are written before any blank line), or `offset`.
    fn first_own_line_comment_or(&self, offset: u32) -> u32 {
        self.comments[self.next_comment..]
            .iter()
            .take_while(|c| c.span.start < offset)
            .find(|c| !c.trailing)
            .map_or(offset, |c| c.span.start)
    }

    fn link_body(&mut self, body: &LinkBody) {
        let close = body.span.end.saturating_sub(1);
        if body.items.is_empty() && !self.has_comment_within(body.span) {
            self.write("{}");
            return;
        }
        self.write("{");
        self.indent += 1;
        let mut previous_end: Option<u32> = None;
        for item in &body.items {
            let span = match item {
                LinkItem::Port(port) => port.span,
                LinkItem::ClientData(data) => data.span,
            };
            if previous_end.is_some_and(|end| blank_line_between(self.src, end, span.start)) {
                self.comments_before(self.first_own_line_comment_or(span.start), false);
                self.blank_line();
            }
            self.comments_before(span.start, false);
            self.start_line();
            match item {
                LinkItem::Port(port) => self.port(port),
                LinkItem::ClientData(data) => self.client_data(data),
            }
            previous_end = Some(span.end);
        }
        self.comments_before(close, false);
        self.indent -= 1;
        self.start_line();
        self.write("}");
    }

    fn element(&mut self, element: &Element) {
        match element {
            Element::Port(port) => self.port(port),
            Element::Entry(script) => {
                self.write("entry ");
                self.comments_before(script.script.span.start, true);
                self.script(&script.script);
            }
            Element::Exit(script) => {
                self.write("exit ");
                self.comments_before(script.script.span.start, true);
                self.script(&script.script);
            }
            Element::Action(action) => {
                self.write("action ");
                if let Some(condition) = &action.condition {
                    self.comments_before(condition.span.start, true);
                    self.condition(condition);
                    self.write(" ");
                }
                self.comments_before(action.script.span.start, true);
                self.script(&action.script);
            }
            Element::TypeDecl(decl) => {
                self.write(decl.kind.keyword());
                self.write(" ");
                self.comments_before(decl.ty.span.start, true);
                self.ty(&decl.ty);
            }
            Element::ClientData(data) => self.client_data(data),
            Element::Child(state) => self.state(state),
        }
    }

    fn port(&mut self, port: &Port) {
        self.write("port ");
        self.write(&port.name.text);
        if let Some(condition) = &port.condition {
            self.write(" ");
            self.comments_before(condition.span.start, true);
            self.condition(condition);
        }
        if let Some(target) = &port.target {
            self.comments_before(target.arrow.start, true);
            self.space();
            self.write("-> ");
            self.write(&target.name.text);
        }
    }

    fn script(&mut self, script: &Script) {
        let text = self.text(script.span).to_owned();
        self.write(&text);
    }

    fn client_data(&mut self, data: &ClientData) {
        self.write("clientData ");
        if data.entries.is_empty() && !self.has_comment_within(data.span) {
            self.write("{}");
            return;
        }
        self.write("{");
        self.indent += 1;
        let mut previous_end: Option<u32> = None;
        for entry in &data.entries {
            if previous_end.is_some_and(|end| blank_line_between(self.src, end, entry.span.start)) {
                self.comments_before(self.first_own_line_comment_or(entry.span.start), false);
                self.blank_line();
            }
            self.comments_before(entry.span.start, false);
            self.start_line();
            self.write(&entry.key.text);
            self.write(": ");
            self.comments_before(entry.value.span.start, true);
            self.expr(&entry.value);
            self.write(";");
            previous_end = Some(entry.span.end);
        }
        self.comments_before(data.span.end.saturating_sub(1), false);
        self.indent -= 1;
        self.start_line();
        self.write("}");
    }

    // -----------------------------------------------------------------------------------------
    // Types.

    fn ty(&mut self, ty: &Type) {
        match &ty.kind {
            TypeKind::Base(base) => self.write(base.as_str()),
            TypeKind::Array { length, element } => {
                self.write("[");
                if let Some(length) = length {
                    let text = self.text(length.span).to_owned();
                    self.write(&text);
                }
                self.write("]");
                self.comments_before(element.span.start, true);
                self.ty(element);
            }
            TypeKind::Struct(fields) => {
                if fields.is_empty() && !self.has_comment_within(ty.span) {
                    self.write("{}");
                    return;
                }
                self.write("{");
                self.indent += 1;
                for field in fields {
                    self.comments_before(field.span.start, false);
                    self.start_line();
                    self.ty(&field.ty);
                    self.write(" ");
                    self.comments_before(field.name.span.start, true);
                    self.write(&field.name.text);
                    self.write(";");
                }
                self.comments_before(ty.span.end.saturating_sub(1), false);
                self.indent -= 1;
                self.start_line();
                self.write("}");
            }
            TypeKind::Interface(members) => {
                self.write("{");
                self.indent += 1;
                for member in members {
                    let start = match member {
                        Member::Port(name) => name.span.start,
                        Member::TypeDecl(decl) => decl.span.start,
                    };
                    self.comments_before(start, false);
                    self.start_line();
                    match member {
                        Member::Port(name) => {
                            self.write("port ");
                            self.write(&name.text);
                        }
                        Member::TypeDecl(decl) => {
                            self.write(decl.kind.keyword());
                            self.write(" ");
                            self.ty(&decl.ty);
                        }
                    }
                }
                self.comments_before(ty.span.end.saturating_sub(1), false);
                self.indent -= 1;
                self.start_line();
                self.write("}");
            }
            TypeKind::Error => {
                let text = self.text(ty.span).to_owned();
                self.write(&text);
            }
        }
    }

    // -----------------------------------------------------------------------------------------
    // Expressions.

    /// A port or action condition: on one line when it fits, else an `or`/`and` chain broken
    /// after each operator with the operands aligned under the first.
    fn condition(&mut self, expr: &Expr) {
        let flat = self.flat(expr);
        let fits = flat
            .as_ref()
            .is_some_and(|f| self.column() + f.chars().count() <= MAX_WIDTH && !f.contains('\n'));
        if fits || !self.is_chain(expr) {
            self.expr(expr);
            return;
        }
        let op = match &expr.kind {
            ExprKind::Binary { op, .. } => *op,
            _ => BinaryOp::Or,
        };
        let mut operands = Vec::new();
        flatten_chain(expr, op, &mut operands);
        let align = self.column();
        for (i, operand) in operands.iter().enumerate() {
            if i > 0 {
                self.write(" ");
                self.write(op.as_str());
                self.comments_before(operand.span.start, true);
                self.newline();
                self.out.push_str(&" ".repeat(align));
            }
            self.expr(operand);
        }
    }

    fn is_chain(&self, expr: &Expr) -> bool {
        matches!(
            expr.kind,
            ExprKind::Binary {
                op: BinaryOp::Or | BinaryOp::And,
                ..
            }
        )
    }

    /// The expression on one line, or `None` when a comment inside forbids it.
    fn flat(&self, expr: &Expr) -> Option<String> {
        if self.has_comment_within(expr.span) {
            return None;
        }
        let mut out = String::new();
        self.flat_into(expr, &mut out);
        Some(out)
    }

    fn flat_into(&self, expr: &Expr, out: &mut String) {
        match &expr.kind {
            ExprKind::Number(_)
            | ExprKind::String(_)
            | ExprKind::Script(_)
            | ExprKind::Error
            | ExprKind::AnonState(_) => out.push_str(self.text(expr.span)),
            ExprKind::Bool(b) => out.push_str(if *b { "true" } else { "false" }),
            ExprKind::Nil => out.push_str("nil"),
            ExprKind::Name(name) => out.push_str(&name.text),
            ExprKind::Struct(fields) => {
                if fields.is_empty() {
                    out.push_str("{}");
                    return;
                }
                out.push_str("{ ");
                for field in fields {
                    out.push_str(&field.name.text);
                    out.push_str(": ");
                    self.flat_into(&field.value, out);
                    out.push_str("; ");
                }
                out.push('}');
            }
            ExprKind::Array(items) => {
                out.push('[');
                for (i, item) in items.iter().enumerate() {
                    if i > 0 {
                        out.push_str(", ");
                    }
                    self.flat_into(item, out);
                }
                out.push(']');
            }
            ExprKind::Paren(inner) => {
                out.push('(');
                self.flat_into(inner, out);
                out.push(')');
            }
            ExprKind::Member { object, name } => {
                self.flat_into(object, out);
                // `2 .m` must not become the malformed number `2.m`.
                if matches!(object.kind, ExprKind::Number(_)) {
                    out.push(' ');
                }
                out.push('.');
                out.push_str(&name.text);
            }
            ExprKind::Index { object, index } => {
                self.flat_into(object, out);
                out.push('[');
                self.flat_into(index, out);
                out.push(']');
            }
            ExprKind::Call { callee, args } => {
                self.flat_into(callee, out);
                out.push('(');
                for (i, arg) in args.iter().enumerate() {
                    if i > 0 {
                        out.push_str(", ");
                    }
                    self.flat_into(arg, out);
                }
                out.push(')');
            }
            ExprKind::Unary { op, operand, .. } => {
                out.push_str(op.as_str());
                let mut inner = String::new();
                self.flat_into(operand, &mut inner);
                // `not x`; `- -1` must not become the comment `--1`.
                if *op == UnaryOp::Not || inner.starts_with('-') {
                    out.push(' ');
                }
                out.push_str(&inner);
            }
            ExprKind::Binary { op, lhs, rhs, .. } => {
                self.flat_into(lhs, out);
                out.push(' ');
                out.push_str(op.as_str());
                out.push(' ');
                self.flat_into(rhs, out);
            }
        }
    }

    /// An expression in place: flat when it fits (and has no comments), else struct and array
    /// literals one item per line.
    fn expr(&mut self, expr: &Expr) {
        self.comments_before(expr.span.start, true);
        if let Some(flat) = self.flat(expr) {
            let fits = !flat.contains('\n') && self.column() + flat.chars().count() <= MAX_WIDTH;
            if fits || !self.is_breakable(expr) {
                self.write(&flat);
                return;
            }
        }
        match &expr.kind {
            ExprKind::Struct(fields) => {
                self.write("{");
                self.indent += 1;
                let mut previous_end: Option<u32> = None;
                for field in fields {
                    if previous_end
                        .is_some_and(|end| blank_line_between(self.src, end, field.span.start))
                    {
                        self.comments_before(
                            self.first_own_line_comment_or(field.span.start),
                            false,
                        );
                        self.blank_line();
                    }
                    self.comments_before(field.span.start, false);
                    self.start_line();
                    self.write(&field.name.text);
                    self.write(": ");
                    self.comments_before(field.value.span.start, true);
                    self.expr(&field.value);
                    self.write(";");
                    previous_end = Some(field.span.end);
                }
                self.comments_before(expr.span.end.saturating_sub(1), false);
                self.indent -= 1;
                self.start_line();
                self.write("}");
            }
            ExprKind::Array(items) => {
                self.write("[");
                self.indent += 1;
                for item in items {
                    self.comments_before(item.span.start, false);
                    self.start_line();
                    self.expr(item);
                    self.write(",");
                }
                self.comments_before(expr.span.end.saturating_sub(1), false);
                self.indent -= 1;
                self.start_line();
                self.write("]");
            }
            _ => self.expr_parts(expr),
        }
    }

    fn is_breakable(&self, expr: &Expr) -> bool {
        match &expr.kind {
            ExprKind::Struct(fields) => !fields.is_empty(),
            ExprKind::Array(items) => !items.is_empty(),
            _ => false,
        }
    }

    /// Prints an expression piece by piece so that comments inside it keep their places.
    fn expr_parts(&mut self, expr: &Expr) {
        self.comments_before(expr.span.start, true);
        match &expr.kind {
            ExprKind::Paren(inner) => {
                self.write("(");
                self.expr(inner);
                self.comments_before(expr.span.end.saturating_sub(1), true);
                self.write(")");
            }
            ExprKind::Member { object, name } => {
                self.expr(object);
                self.comments_before(name.span.start, true);
                if matches!(object.kind, ExprKind::Number(_)) {
                    self.write(" ");
                }
                self.write(".");
                self.write(&name.text);
            }
            ExprKind::Index { object, index } => {
                self.expr(object);
                self.write("[");
                self.expr(index);
                self.comments_before(expr.span.end.saturating_sub(1), true);
                self.write("]");
            }
            ExprKind::Call { callee, args } => {
                self.expr(callee);
                self.write("(");
                for (i, arg) in args.iter().enumerate() {
                    if i > 0 {
                        self.write(", ");
                    }
                    self.expr(arg);
                }
                self.comments_before(expr.span.end.saturating_sub(1), true);
                self.write(")");
            }
            ExprKind::Unary { op, operand, .. } => {
                self.write(op.as_str());
                let starts_minus = self.flat(operand).is_none_or(|f| f.starts_with('-'));
                if *op == UnaryOp::Not || starts_minus {
                    self.write(" ");
                }
                self.expr(operand);
            }
            ExprKind::Binary { op, lhs, rhs, .. } => {
                self.expr(lhs);
                self.write(" ");
                self.write(op.as_str());
                self.write(" ");
                self.comments_before(rhs.span.start, true);
                self.expr(rhs);
            }
            _ => {
                let mut flat = String::new();
                self.flat_into(expr, &mut flat);
                self.write(&flat);
            }
        }
    }
}

fn flatten_chain<'e>(expr: &'e Expr, op: BinaryOp, out: &mut Vec<&'e Expr>) {
    // Left-nested chains: walk down the left spine iteratively.
    let mut right = Vec::new();
    let mut node = expr;
    loop {
        match &node.kind {
            ExprKind::Binary {
                op: node_op,
                lhs,
                rhs,
                ..
            } if *node_op == op => {
                right.push(rhs.as_ref());
                node = lhs;
            }
            _ => break,
        }
    }
    out.push(node);
    while let Some(rhs) = right.pop() {
        out.push(rhs);
    }
}
