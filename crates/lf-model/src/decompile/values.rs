//! The values and types of the AST decompile builds, and how they are spelled: numbers that
//! lex back to the same double, escaped strings, script blocks, and the parentheses the
//! operators need (from the operator table in `lf_syntax::ast`).

use super::*;

impl Builder {
    /// A value standing at element level (`where`, clientData, and the fields and items of a
    /// struct or array there), printed at `level`: a string with line breaks becomes a script
    /// block when that reproduces it.
    pub(super) fn block_value(
        &mut self,
        expr: &Expr,
        level: usize,
    ) -> Result<ast::Expr, DecompileError> {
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
    pub(super) fn keyed(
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
    pub(super) fn fields(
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
    pub(super) fn items(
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
    pub(super) fn expr(&mut self, expr: &Expr, min: u8) -> Result<ast::Expr, DecompileError> {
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
    pub(super) fn wrap(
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

    pub(super) fn number(&mut self, value: f64) -> Result<ast::Expr, DecompileError> {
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
    pub(super) fn path(&mut self, path: &Path) -> Result<ast::Expr, DecompileError> {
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
    pub(super) fn object(&mut self, expr: &Expr) -> Result<ast::Expr, DecompileError> {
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

    pub(super) fn ty(&mut self, ty: &Type) -> Result<ast::Type, DecompileError> {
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
pub(super) fn script_block(text: &str, exact: bool, level: usize, column: usize) -> Option<String> {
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

/// A STRING literal with the escapes of §2.6.
pub(super) fn quote(text: &str) -> String {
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
pub(super) fn number(value: f64) -> Result<String, DecompileError> {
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
pub(super) enum Operator {
    Unary(UnaryOp),
    Binary(BinaryOp),
}

pub(super) fn operator(expr: &Expr) -> Option<Operator> {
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
pub(super) fn precedence(expr: &Expr) -> u8 {
    match (expr, operator(expr)) {
        (Expr::Float(value), _) if *value < 0.0 => UnaryOp::PRECEDENCE,
        (_, Some(Operator::Binary(op))) => op.precedence(),
        (_, Some(Operator::Unary(_))) => UnaryOp::PRECEDENCE,
        _ => POSTFIX,
    }
}
