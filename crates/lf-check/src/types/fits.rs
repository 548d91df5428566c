//! Where-values against parameterTypes (spec §4.3, `fits(v, T)`): LF2001–LF2008, LF2018,
//! LF2019.
//!
//! Paths in messages name the state whose parameter is given, then fields and 1-based items:
//! `plug_in.tolerance[2]`; the whole value is the state's name.

use super::expr::{number_literal, number_ty, Inferer, Value};
use super::scope::Scope;
use crate::ty::{InterfaceTy, Ty};
use lf_syntax::ast::{Expr, ExprKind, FieldValue};
use lf_syntax::{Code, Diagnostic, Span};

/// Checks where-values of one position.
pub struct Fitter<'i, 'a, 's> {
    pub inferer: &'i mut Inferer<'a>,
    /// The scope the value is evaluated in; `None` for the root's `where`.
    pub scope: Option<&'s Scope>,
    /// The root's `where`: defaults may be incomplete, only constants are allowed (LF2015 is
    /// reported elsewhere; non-constant parts are not typed again here).
    pub root: bool,
}

/// Where in the parameter a value goes: the state and the path below it.
#[derive(Clone)]
struct Place<'p> {
    state: &'p str,
    /// `""`, `.socket_pose`, `.tolerance[2]`.
    rel: String,
}

impl Place<'_> {
    fn display(&self) -> String {
        format!("{}{}", self.state, self.rel)
    }

    fn field(&self, name: &str) -> Place<'_> {
        Place {
            state: self.state,
            rel: format!("{}.{name}", self.rel),
        }
    }

    fn item(&self, index: &str) -> Place<'_> {
        Place {
            state: self.state,
            rel: format!("{}[{index}]", self.rel),
        }
    }

    /// `a.b` for a missing field `b` below `.a`.
    fn missing(&self, name: &str) -> String {
        let rel = self.rel.strip_prefix('.').unwrap_or(&self.rel);
        if rel.is_empty() {
            format!("`{name}`")
        } else {
            format!("`{rel}.{name}`")
        }
    }
}

/// Whether an expression is a constant (allowed in the root's `where`, spec §4.1).
pub fn is_constant(expr: &Expr) -> bool {
    match &expr.kind {
        ExprKind::Number(_)
        | ExprKind::String(_)
        | ExprKind::Script(_)
        | ExprKind::Bool(_)
        | ExprKind::Nil
        | ExprKind::Error => true,
        ExprKind::Paren(inner) => is_constant(inner),
        ExprKind::Struct(fields) => fields.iter().all(|f| is_constant(&f.value)),
        ExprKind::Array(items) => items.iter().all(is_constant),
        ExprKind::Unary { operand, .. } => is_constant(operand),
        ExprKind::Binary { lhs, rhs, .. } => is_constant(lhs) && is_constant(rhs),
        ExprKind::Name(_)
        | ExprKind::Member { .. }
        | ExprKind::Index { .. }
        | ExprKind::Call { .. }
        | ExprKind::AnonState(_) => false,
    }
}

fn literal_kind(expr: &Expr, source: &str) -> Ty {
    match &expr.unparen().kind {
        ExprKind::String(_) | ExprKind::Script(_) => Ty::String,
        ExprKind::Bool(_) => Ty::Bool,
        _ => match number_literal(expr, source) {
            Some((value, float_spelled, _)) => number_ty(value, float_spelled),
            None => Ty::Unknown,
        },
    }
}

impl<'s> Fitter<'_, '_, 's> {
    fn push(&mut self, code: Code, span: Span, message: String) {
        self.inferer
            .diagnostics
            .push(Diagnostic::new(code, span, message));
    }

    /// Checks the `where` value of the state `state` against its parameterType `target`.
    pub fn check(&mut self, value: &Expr, target: &Ty, state: &str) {
        let place = Place {
            state,
            rel: String::new(),
        };
        self.fits(value, target, &place);
    }

    /// Rule 6: a state without `where` gets `{}`.
    pub fn check_absent(&mut self, target: &Ty, state: &str, span: Span) {
        match target {
            Ty::Struct(fields) if !fields.is_empty() => {
                let missing: Vec<String> = fields.iter().map(|(n, _)| format!("`{n}`")).collect();
                self.push(
                    Code::LF2002,
                    span,
                    format!(
                        "the parameter of `{state}` lacks {}; rejected when run",
                        missing.join(", ")
                    ),
                );
            }
            Ty::Struct(_) | Ty::Unknown => {}
            other => self.push(
                Code::LF2003,
                span,
                format!("expected `{}`, found `{{}}`", other.display_short()),
            ),
        }
    }

    fn infer_rest(&mut self, expr: &Expr) {
        if !self.root || is_constant(expr) {
            self.inferer.infer(expr, self.scope);
        }
    }

    fn fits(&mut self, expr: &Expr, target: &Ty, place: &Place) {
        if target.is_unknown() {
            self.infer_rest(expr);
            return;
        }
        let expr = expr.unparen();
        if let Some((value, float_spelled, text)) = number_literal(expr, self.inferer.source) {
            self.number(expr, value, float_spelled, &text, target, place);
            return;
        }
        match &expr.kind {
            ExprKind::Nil | ExprKind::Error => {}
            ExprKind::String(_) | ExprKind::Script(_) | ExprKind::Bool(_) => {
                let found = literal_kind(expr, self.inferer.source);
                match target {
                    Ty::Interface(_) => self.not_a_reference(expr.span, place),
                    t if *t == found => {}
                    t => self.push(
                        Code::LF2003,
                        expr.span,
                        format!(
                            "expected `{}`, found `{}`",
                            t.display_short(),
                            found.display()
                        ),
                    ),
                }
            }
            ExprKind::Struct(fields) => match target {
                Ty::Struct(expected) => self.structure(expr, fields, expected, place),
                Ty::Interface(interface) => self.reference(expr, fields, interface, place),
                t => {
                    let found = self.inferer.infer(expr, self.scope).ty();
                    self.push(
                        Code::LF2003,
                        expr.span,
                        format!(
                            "expected `{}`, found `{}`",
                            t.display_short(),
                            found.display_short()
                        ),
                    );
                }
            },
            ExprKind::Array(items) => match target {
                Ty::Array { length, element } => {
                    if let Some(n) = length {
                        if *n != items.len() as u64 {
                            self.push(
                                Code::LF2006,
                                expr.span,
                                format!(
                                    "`{}` needs {n} items, found {}",
                                    place.display(),
                                    items.len()
                                ),
                            );
                        }
                    }
                    for (i, item) in items.iter().enumerate() {
                        self.fits(item, element, &place.item(&(i + 1).to_string()));
                    }
                }
                Ty::Interface(_) => {
                    self.infer_rest(expr);
                    self.not_a_reference(expr.span, place);
                }
                t => {
                    let found = self.inferer.infer(expr, self.scope).ty();
                    self.push(
                        Code::LF2003,
                        expr.span,
                        format!(
                            "expected `{}`, found `{}`",
                            t.display_short(),
                            found.display_short()
                        ),
                    );
                }
            },
            _ => {
                if self.root && !is_constant(expr) {
                    return;
                }
                let value = self.inferer.infer(expr, self.scope);
                if let Value::Typed(found) = value {
                    self.compatible(&found, target, place, expr.span);
                }
            }
        }
    }

    fn number(
        &mut self,
        expr: &Expr,
        value: f64,
        float_spelled: bool,
        text: &str,
        target: &Ty,
        place: &Place,
    ) {
        match target {
            Ty::Float => {}
            Ty::Int if value.fract() != 0.0 => self.push(
                Code::LF2004,
                expr.span,
                format!("`{text}` is not whole but `{}` is `int`", place.display()),
            ),
            Ty::Int if float_spelled => self.push(
                Code::LF2005,
                expr.span,
                format!(
                    "`{text}` is float-spelled but `{}` is `int`",
                    place.display()
                ),
            ),
            Ty::Int => {}
            Ty::Interface(_) => self.not_a_reference(expr.span, place),
            t => self.push(
                Code::LF2003,
                expr.span,
                format!(
                    "expected `{}`, found `{}`",
                    t.display_short(),
                    number_ty(value, float_spelled).display()
                ),
            ),
        }
    }

    fn structure(
        &mut self,
        expr: &Expr,
        fields: &[FieldValue],
        expected: &[(String, Ty)],
        place: &Place,
    ) {
        for field in fields {
            match expected.iter().find(|(name, _)| *name == field.name.text) {
                Some((_, ty)) => self.fits(&field.value, ty, &place.field(&field.name.text)),
                None => {
                    self.push(
                        Code::LF2001,
                        field.name.span,
                        format!("`{}` has no field `{}`", place.display(), field.name.text),
                    );
                    self.infer_rest(&field.value);
                }
            }
        }
        if self.root {
            return;
        }
        let missing: Vec<String> = expected
            .iter()
            .filter(|(name, _)| !fields.iter().any(|f| f.name.text == *name))
            .map(|(name, _)| place.missing(name))
            .collect();
        if !missing.is_empty() {
            self.push(
                Code::LF2002,
                expr.span,
                format!(
                    "the parameter of `{}` lacks {}; rejected when run",
                    place.state,
                    missing.join(", ")
                ),
            );
        }
    }

    fn not_a_reference(&mut self, span: Span, place: &Place) {
        self.push(
            Code::LF2018,
            span,
            format!(
                "a value for interface `{}` must be `{{ state: \"<machine>\"; parameter: … }}`",
                place.display()
            ),
        );
    }

    /// A state reference `{ state: "m"; parameter: … }` for an interface type (§3.6).
    fn reference(
        &mut self,
        expr: &Expr,
        fields: &[FieldValue],
        interface: &InterfaceTy,
        place: &Place,
    ) {
        let state = fields.iter().find(|f| f.name.text == "state");
        let parameter = fields.iter().find(|f| f.name.text == "parameter");
        let other = fields
            .iter()
            .any(|f| f.name.text != "state" && f.name.text != "parameter");
        let machine = match state.map(|f| &f.value.unparen().kind) {
            Some(ExprKind::String(name)) if !other => name.clone(),
            _ => {
                self.infer_rest(expr);
                self.not_a_reference(expr.span, place);
                return;
            }
        };
        let state_span = state.map_or(expr.span, |f| f.value.span);
        let machines = self.inferer.machines;
        let Some(found) = machines.interface(&machine) else {
            if let Some(parameter) = parameter {
                let target = interface
                    .parameter
                    .as_deref()
                    .cloned()
                    .unwrap_or(Ty::Unknown);
                self.fits(
                    &parameter.value,
                    &target,
                    &Place {
                        state: &machine,
                        rel: String::new(),
                    },
                );
            }
            return;
        };
        let mut reasons = Vec::new();
        for port in &interface.ports {
            if !found.ports.contains(port) {
                reasons.push(format!("it has no port `{port}`"));
            }
        }
        for (what, wanted, has) in [
            ("parameterType", &interface.parameter, &found.parameter),
            ("resultType", &interface.result, &found.result),
        ] {
            if let Some(wanted) = wanted {
                if !equivalent(has, wanted) {
                    reasons.push(format!(
                        "its {what} is `{}`, not `{}`",
                        has.display_short(),
                        wanted.display_short()
                    ));
                }
            }
        }
        if !reasons.is_empty() {
            self.push(
                Code::LF2019,
                state_span,
                format!(
                    "`{machine}` does not fulfil `{}`: {}",
                    place.display(),
                    reasons.join("; ")
                ),
            );
        }
        let target = found.parameter.clone();
        match parameter {
            Some(parameter) => self.fits(
                &parameter.value,
                &target,
                &Place {
                    state: &machine,
                    rel: String::new(),
                },
            ),
            None => self.check_absent(&target, &machine, expr.span),
        }
    }

    /// Rule 5: a typed value `found` where `target` is expected.
    fn compatible(&mut self, found: &Ty, target: &Ty, place: &Place, span: Span) {
        match (found, target) {
            (Ty::Unknown, _) | (_, Ty::Unknown) => {}
            (Ty::Int, Ty::Int)
            | (Ty::Float, Ty::Float)
            | (Ty::String, Ty::String)
            | (Ty::Bool, Ty::Bool)
            | (Ty::Int, Ty::Float) => {}
            (Ty::Float, Ty::Int) => self.push(
                Code::LF2007,
                span,
                format!(
                    "float value for `int` `{}`; fails unless whole",
                    place.display()
                ),
            ),
            (
                Ty::Array {
                    length: found_length,
                    element: found_element,
                },
                Ty::Array { length, element },
            ) => {
                match (found_length, length) {
                    (Some(m), Some(n)) if m != n => self.push(
                        Code::LF2006,
                        span,
                        format!("`{}` needs {n} items, found {m}", place.display()),
                    ),
                    (None, Some(_)) => self.push(
                        Code::LF2008,
                        span,
                        format!("length of `{}` cannot be checked", place.display()),
                    ),
                    _ => {}
                }
                self.compatible(found_element, element, &place.item("…"), span);
            }
            (Ty::Struct(found_fields), Ty::Struct(fields)) => {
                for (name, ty) in found_fields {
                    match fields.iter().find(|(n, _)| n == name) {
                        Some((_, expected)) => {
                            self.compatible(ty, expected, &place.field(name), span)
                        }
                        None => self.push(
                            Code::LF2001,
                            span,
                            format!("`{}` has no field `{name}`", place.display()),
                        ),
                    }
                }
                let missing: Vec<String> = fields
                    .iter()
                    .filter(|(name, _)| !found_fields.iter().any(|(n, _)| n == name))
                    .map(|(name, _)| place.missing(name))
                    .collect();
                if !missing.is_empty() && !self.root {
                    self.push(
                        Code::LF2002,
                        span,
                        format!(
                            "the parameter of `{}` lacks {}; rejected when run",
                            place.state,
                            missing.join(", ")
                        ),
                    );
                }
            }
            (Ty::Interface(found), Ty::Interface(expected))
                if expected.ports.iter().all(|p| found.ports.contains(p)) => {}
            (_, Ty::Interface(_)) if !matches!(found, Ty::Interface(_)) => {
                self.not_a_reference(span, place)
            }
            _ => self.push(
                Code::LF2003,
                span,
                format!(
                    "expected `{}`, found `{}`",
                    target.display_short(),
                    found.display_short()
                ),
            ),
        }
    }
}

/// Structural equality of types, fields in any order; unknown matches anything.
pub fn equivalent(a: &Ty, b: &Ty) -> bool {
    match (a, b) {
        (Ty::Unknown, _) | (_, Ty::Unknown) => true,
        (
            Ty::Array {
                length: la,
                element: ea,
            },
            Ty::Array {
                length: lb,
                element: eb,
            },
        ) => la == lb && equivalent(ea, eb),
        (Ty::Struct(fa), Ty::Struct(fb)) => {
            fa.len() == fb.len()
                && fa
                    .iter()
                    .all(|(name, ty)| fb.iter().any(|(n, t)| n == name && equivalent(ty, t)))
        }
        (Ty::Interface(ia), Ty::Interface(ib)) => {
            let mut pa = ia.ports.clone();
            let mut pb = ib.ports.clone();
            pa.sort();
            pb.sort();
            pa == pb
        }
        _ => a == b,
    }
}
