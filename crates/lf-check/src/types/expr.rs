//! Static expression types (spec §4.2) and the checks made while typing: LF2009, LF2010,
//! LF2011, LF2016, LF2020, LF2021.
//!
//! Name resolution (`child("x")` naming a child, `.port("p")` naming a port, unknown names) is
//! reported by the structure checks (LF1010, LF1011, LF1014, LF1015); here an unresolved name
//! is simply of unknown type, so nothing is reported twice.

use super::scope::{ChildScope, Scope};
use crate::interface::Machines;
use crate::ty::Ty;
use lf_syntax::ast::{BinaryOp, Expr, ExprKind, UnaryOp};
use lf_syntax::{Code, Diagnostic};

/// The static value of an expression.
#[derive(Clone, PartialEq, Debug)]
pub enum Value<'s> {
    /// A value of a known (or explicitly unknown) type.
    Typed(Ty),
    /// `nil`: fits every type.
    Nil,
    /// `child("x")`; `None` when x is not a child of the scope state.
    Child(Option<&'s ChildScope>),
    /// `child("x").port` before it is called.
    PortOf,
}

impl Value<'_> {
    /// The type, unknown for nil and references.
    pub fn ty(self) -> Ty {
        match self {
            Value::Typed(ty) => ty,
            _ => Ty::Unknown,
        }
    }
}

/// Types expressions in a scope, collecting diagnostics (or dropping them when quiet).
pub struct Inferer<'a> {
    pub source: &'a str,
    pub machines: &'a dyn Machines,
    pub diagnostics: Vec<Diagnostic>,
    report: bool,
}

/// The source text of an expression with its whitespace collapsed, for messages.
pub fn path_text(expr: &Expr, source: &str) -> String {
    let text = source.get(expr.span.range()).unwrap_or("");
    let mut out = String::with_capacity(text.len());
    for (i, part) in text.split_whitespace().enumerate() {
        if i > 0 && !(part.starts_with('.') || out.ends_with('.')) {
            out.push(' ');
        }
        out.push_str(part);
    }
    out
}

/// A number literal, possibly negated (`-1`): its value and its spelling.
pub fn number_literal(expr: &Expr, source: &str) -> Option<(f64, bool, String)> {
    match &expr.unparen().kind {
        ExprKind::Number(number) => Some((
            number.value,
            number.float_spelled,
            source.get(expr.span.range()).unwrap_or("").to_string(),
        )),
        ExprKind::Unary {
            op: UnaryOp::Neg,
            operand,
            ..
        } => {
            let (value, float_spelled, _) = number_literal(operand, source)?;
            Some((-value, float_spelled, path_text(expr, source)))
        }
        _ => None,
    }
}

/// The type a literal number has when it stands for itself: `int` if written whole.
pub fn number_ty(value: f64, float_spelled: bool) -> Ty {
    if value.fract() == 0.0 && !float_spelled {
        Ty::Int
    } else {
        Ty::Float
    }
}

/// Kinds that can be compared with each other without surprise (LF2020).
fn comparable_kind(ty: &Ty) -> Option<u8> {
    Some(match ty {
        Ty::Int | Ty::Float => 0,
        Ty::String => 1,
        Ty::Bool => 2,
        Ty::Array { .. } => 3,
        Ty::Struct(_) => 4,
        Ty::Interface(_) => 5,
        Ty::Unknown => return None,
    })
}

impl<'a> Inferer<'a> {
    pub fn new(source: &'a str, machines: &'a dyn Machines) -> Inferer<'a> {
        Inferer {
            source,
            machines,
            diagnostics: Vec::new(),
            report: true,
        }
    }

    /// An inferer whose diagnostics are dropped (for typing the same expression twice).
    pub fn quiet(source: &'a str, machines: &'a dyn Machines) -> Inferer<'a> {
        Inferer {
            report: false,
            ..Inferer::new(source, machines)
        }
    }

    fn push(&mut self, diagnostic: Diagnostic) {
        if self.report {
            self.diagnostics.push(diagnostic);
        }
    }

    /// The static value of `expr` in `scope` (`None`: the root's `where`, constants only).
    pub fn infer<'s>(&mut self, expr: &Expr, scope: Option<&'s Scope>) -> Value<'s> {
        match &expr.kind {
            ExprKind::Number(number) => Value::Typed(number_ty(number.value, number.float_spelled)),
            ExprKind::String(_) | ExprKind::Script(_) => Value::Typed(Ty::String),
            ExprKind::Bool(_) => Value::Typed(Ty::Bool),
            ExprKind::Nil => Value::Nil,
            ExprKind::Paren(inner) => self.infer(inner, scope),
            ExprKind::Name(name) => self.name(expr, &name.text, scope),
            ExprKind::Struct(fields) => {
                let mut out: Vec<(String, Ty)> = Vec::new();
                for field in fields {
                    let ty = self.infer(&field.value, scope).ty();
                    if !out.iter().any(|(n, _)| *n == field.name.text) {
                        out.push((field.name.text.clone(), ty));
                    }
                }
                Value::Typed(Ty::Struct(out))
            }
            ExprKind::Array(items) => {
                let mut element: Option<Ty> = None;
                for item in items {
                    let ty = self.infer(item, scope).ty();
                    element = Some(match (element, ty) {
                        (None, ty) => ty,
                        (Some(Ty::Int), Ty::Float) | (Some(Ty::Float), Ty::Int) => Ty::Float,
                        (Some(a), b) if a == b => a,
                        _ => Ty::Unknown,
                    });
                }
                Value::Typed(Ty::Array {
                    length: Some(items.len() as u64),
                    element: Box::new(element.unwrap_or(Ty::Unknown)),
                })
            }
            ExprKind::Member { object, name } => {
                let value = self.infer(object, scope);
                self.member(object, value, &name.text, name.span)
            }
            ExprKind::Index { object, index } => {
                let value = self.infer(object, scope);
                let index_value = self.infer(index, scope);
                self.index(expr, object, value, index, index_value)
            }
            ExprKind::Call { callee, args } => self.call(callee, args, scope),
            ExprKind::Unary { op, operand, .. } => {
                let operand = self.infer(operand, scope).ty();
                Value::Typed(match op {
                    UnaryOp::Not => Ty::Bool,
                    UnaryOp::Len => Ty::Int,
                    UnaryOp::Neg => match operand {
                        Ty::Int => Ty::Int,
                        Ty::Float => Ty::Float,
                        _ => Ty::Unknown,
                    },
                })
            }
            ExprKind::Binary {
                op,
                op_span,
                lhs,
                rhs,
            } => {
                let left = self.infer(lhs, scope);
                let right = self.infer(rhs, scope);
                if matches!(op, BinaryOp::Mod | BinaryOp::Concat) {
                    self.push(Diagnostic::new(
                        Code::LF2021,
                        *op_span,
                        format!("operator `{}` is not known to the core", op.as_str()),
                    ));
                }
                Value::Typed(self.binary(*op, expr, left, right))
            }
            ExprKind::AnonState(_) | ExprKind::Error => Value::Typed(Ty::Unknown),
        }
    }

    fn name<'s>(&mut self, expr: &Expr, name: &str, scope: Option<&'s Scope>) -> Value<'s> {
        let Some(scope) = scope else {
            return Value::Typed(Ty::Unknown);
        };
        match name {
            "parameter" => Value::Typed(scope.parameter.clone()),
            "variable" => Value::Typed(scope.variable.clone()),
            "result" => {
                if !scope.declares_result || scope.result.is_empty_struct() {
                    self.push(Diagnostic::new(
                        Code::LF2009,
                        expr.span,
                        format!(
                            "`{}` declares no resultType; its result stays empty",
                            scope.state
                        ),
                    ));
                }
                Value::Typed(scope.result.clone())
            }
            _ => Value::Typed(Ty::Unknown),
        }
    }

    fn member<'s>(
        &mut self,
        object: &Expr,
        value: Value<'s>,
        name: &str,
        name_span: lf_syntax::Span,
    ) -> Value<'s> {
        match value {
            Value::Child(Some(child)) if name == "result" => {
                if child.result_empty {
                    self.push(Diagnostic::new(
                        Code::LF2009,
                        object.span.cover(name_span),
                        format!(
                            "`{}` declares no resultType; its result stays empty",
                            child.name
                        ),
                    ));
                }
                Value::Typed(child.result.clone())
            }
            Value::Child(_) if name == "port" => Value::PortOf,
            Value::Child(_) | Value::PortOf | Value::Nil => Value::Typed(Ty::Unknown),
            Value::Typed(ty) => match &ty {
                Ty::Unknown => Value::Typed(Ty::Unknown),
                Ty::Struct(_) => match ty.field(name) {
                    Some(field) => Value::Typed(field.clone()),
                    None => {
                        let path = path_text(object, self.source);
                        self.push(Diagnostic::new(
                            Code::LF2010,
                            name_span,
                            format!("`{path}` has no field `{name}`"),
                        ));
                        Value::Typed(Ty::Unknown)
                    }
                },
                // Members of a state interface value are the core's business.
                Ty::Interface(_) => Value::Typed(Ty::Unknown),
                other => {
                    let path = path_text(object, self.source);
                    self.push(Diagnostic::new(
                        Code::LF2011,
                        name_span,
                        format!(
                            "`{path}` is `{}`; field access `.{name}` is not possible",
                            other.display_short()
                        ),
                    ));
                    Value::Typed(Ty::Unknown)
                }
            },
        }
    }

    fn index<'s>(
        &mut self,
        expr: &Expr,
        object: &Expr,
        value: Value<'s>,
        index: &Expr,
        index_value: Value<'s>,
    ) -> Value<'s> {
        let Value::Typed(ty) = value else {
            return Value::Typed(Ty::Unknown);
        };
        match ty {
            Ty::Unknown => Value::Typed(Ty::Unknown),
            Ty::Array { length, element } => {
                if let Some((i, _, text)) = number_literal(index, self.source) {
                    let outside =
                        i.fract() != 0.0 || i < 1.0 || length.is_some_and(|n| i > n as f64);
                    if outside {
                        let upper = length.map_or_else(
                            || format!("#{}", path_text(object, self.source)),
                            |n| n.to_string(),
                        );
                        self.push(Diagnostic::new(
                            Code::LF2016,
                            index.span,
                            format!("index {text} is outside 1..{upper}"),
                        ));
                    }
                } else if let Value::Typed(index_ty) = &index_value {
                    if !index_ty.is_number() && !index_ty.is_unknown() {
                        let path = path_text(object, self.source);
                        self.push(Diagnostic::new(
                            Code::LF2011,
                            index.span,
                            format!(
                                "`{path}` is `{}`; indexing with `{}` is not possible",
                                Ty::Array {
                                    length,
                                    element: element.clone()
                                }
                                .display_short(),
                                index_ty.display_short()
                            ),
                        ));
                    }
                }
                Value::Typed(*element)
            }
            Ty::Struct(_) => match &index.unparen().kind {
                // `parameter["end"]`: how Lua reaches fields named like keywords.
                ExprKind::String(name) => match ty.field(name) {
                    Some(field) => Value::Typed(field.clone()),
                    None => {
                        let path = path_text(object, self.source);
                        self.push(Diagnostic::new(
                            Code::LF2010,
                            index.span,
                            format!("`{path}` has no field `{name}`"),
                        ));
                        Value::Typed(Ty::Unknown)
                    }
                },
                _ => {
                    self.not_indexable(expr, object, &ty);
                    Value::Typed(Ty::Unknown)
                }
            },
            Ty::Interface(_) => Value::Typed(Ty::Unknown),
            other => {
                self.not_indexable(expr, object, &other);
                Value::Typed(Ty::Unknown)
            }
        }
    }

    fn not_indexable(&mut self, expr: &Expr, object: &Expr, ty: &Ty) {
        let path = path_text(object, self.source);
        let span = lf_syntax::Span::new(object.span.end, expr.span.end);
        self.push(Diagnostic::new(
            Code::LF2011,
            span,
            format!(
                "`{path}` is `{}`; indexing `[…]` is not possible",
                ty.display_short()
            ),
        ));
    }

    fn call<'s>(&mut self, callee: &Expr, args: &[Expr], scope: Option<&'s Scope>) -> Value<'s> {
        match &callee.unparen().kind {
            ExprKind::Name(name) if name.text == "child" => {
                for arg in args {
                    self.infer(arg, scope);
                }
                let Some(scope) = scope else {
                    return Value::Typed(Ty::Unknown);
                };
                match args {
                    [arg] => match &arg.unparen().kind {
                        ExprKind::String(name) => Value::Child(scope.child(name)),
                        _ => Value::Child(None),
                    },
                    _ => Value::Child(None),
                }
            }
            ExprKind::Member { object, name } if name.text == "port" => {
                let value = self.infer(object, scope);
                for arg in args {
                    self.infer(arg, scope);
                }
                match value {
                    Value::Child(_) => Value::Typed(Ty::Bool),
                    _ => Value::Typed(Ty::Unknown),
                }
            }
            _ => {
                // `service(…)…`, `parent…` and other calls: unknown, never diagnosed; only the
                // arguments are typed (they may read `parameter`).
                for arg in args {
                    self.infer(arg, scope);
                }
                Value::Typed(Ty::Unknown)
            }
        }
    }

    fn binary(&mut self, op: BinaryOp, expr: &Expr, left: Value, right: Value) -> Ty {
        use BinaryOp::*;
        match op {
            Or | And => match (&left, &right) {
                (Value::Typed(Ty::Bool), Value::Typed(Ty::Bool)) => Ty::Bool,
                _ => Ty::Unknown,
            },
            Eq | NotEq | Lt | LtEq | Gt | GtEq => {
                if let (Value::Typed(a), Value::Typed(b)) = (&left, &right) {
                    if let (Some(ka), Some(kb)) = (comparable_kind(a), comparable_kind(b)) {
                        if ka != kb {
                            self.push(Diagnostic::new(
                                Code::LF2020,
                                expr.span,
                                format!(
                                    "comparing `{}` with `{}`",
                                    a.display_short(),
                                    b.display_short()
                                ),
                            ));
                        }
                    }
                }
                Ty::Bool
            }
            Concat => Ty::String,
            Add | Sub | Mul | Mod => match (left.ty(), right.ty()) {
                (Ty::Int, Ty::Int) => Ty::Int,
                (a, b) if a.is_number() && b.is_number() => Ty::Float,
                _ => Ty::Unknown,
            },
            // Lua's `/` always gives a float.
            Div => match (left.ty(), right.ty()) {
                (a, b) if a.is_number() && b.is_number() => Ty::Float,
                _ => Ty::Unknown,
            },
        }
    }
}
