//! Scopes, static types and where-values (spec §4.1–§4.3): every LF2xxx of §4.5.3.
//!
//! - `scope.rs`: what `parameter`, `result`, `variable`, `child("x")` mean in a state.
//! - `expr.rs`: the static type of an expression, with the checks made while typing.
//! - `fits.rs`: where-values against parameterTypes.
//! - this file: the walk over a file, type declarations (LF2012, LF2013), duplicate literal
//!   fields (LF2014), root constants (LF2015), always-true conditions (LF2017), and [`type_at`] (the type of
//!   any expression, in the model's scope).

pub mod expr;
pub mod fits;
pub mod scope;

pub use expr::{Inferer, Value};
pub use scope::{ChildKind, ChildScope, Scope};

use crate::interface::Machines;
use crate::model::FileModel;
use crate::ty::Ty;
use fits::{is_constant, Fitter};
use lf_syntax::ast::{self, Element, Expr, ExprKind, LinkItem, StateKind};
use lf_syntax::{Code, Diagnostic, Span};

/// Every LF2xxx diagnostic of one file. `machines` gives the interfaces of link targets
/// (unresolved targets are of unknown type and never diagnosed here).
/// The scopes come from the file's [`FileModel`] (built with the same `machines`).
pub fn check(
    file: &ast::File,
    source: &str,
    machines: &dyn Machines,
    model: &FileModel,
) -> Vec<Diagnostic> {
    let Some(root) = &file.root else {
        return Vec::new();
    };
    let mut diagnostics = Vec::new();
    declarations(root, &mut diagnostics);
    visit_state_exprs(root, &mut |expr| duplicate_fields(expr, &mut diagnostics));

    let mut inferer = Inferer::new(source, machines);
    if let Some(where_clause) = &root.where_clause {
        root_constants(&where_clause.value, &mut diagnostics);
        let target = match &root.kind {
            StateKind::Inline(_) => root
                .type_decl(ast::TypeDeclKind::Parameter)
                .map_or_else(Ty::empty, |decl| Ty::from_ast(&decl.ty)),
            StateKind::Link(ast::Link {
                target: ast::LinkTarget::Static(target),
                ..
            }) => machines
                .interface(&target.text)
                .map_or(Ty::Unknown, |interface| interface.parameter.clone()),
            _ => Ty::Unknown,
        };
        let mut fitter = Fitter {
            inferer: &mut inferer,
            scope: None,
            root: true,
        };
        fitter.check(&where_clause.value, &target, &root.name.text);
    }
    state(root, &mut inferer, model);
    diagnostics.append(&mut inferer.diagnostics);
    lf_syntax::diagnostic::sort(&mut diagnostics);
    diagnostics.dedup();
    diagnostics
}

fn state(state_node: &ast::State, inferer: &mut Inferer, model: &FileModel) {
    let StateKind::Inline(body) = &state_node.kind else {
        return;
    };
    let source = inferer.source;
    let Some(scope) = model
        .state_named_at(state_node.name.span.start)
        .and_then(|info| info.scope.as_deref())
    else {
        return;
    };
    for element in &body.elements {
        match element {
            Element::Port(port) => {
                if let Some(condition) = &port.condition {
                    inferer.infer(condition, Some(scope));
                    if always_true(condition) {
                        inferer.diagnostics.push(Diagnostic::new(
                            Code::LF2017,
                            condition.span,
                            "condition is always true",
                        ));
                    }
                }
            }
            Element::Action(action) => {
                if let Some(condition) = &action.condition {
                    inferer.infer(condition, Some(scope));
                }
            }
            _ => {}
        }
    }
    for (child, child_scope) in state_node.children().zip(&scope.children) {
        if let StateKind::Link(ast::Link {
            target: ast::LinkTarget::Dynamic(target),
            ..
        }) = &child.kind
        {
            let ty = inferer.infer(target, Some(scope)).ty();
            if !matches!(ty, Ty::Interface(_) | Ty::Unknown) {
                inferer.diagnostics.push(Diagnostic::new(
                    Code::LF2011,
                    target.span,
                    format!(
                        "`{}` is `{}`; linking to it is not possible",
                        expr::path_text(target, source),
                        ty.display_short()
                    ),
                ));
            }
        }
        let mut fitter = Fitter {
            inferer: &mut *inferer,
            scope: Some(scope),
            root: false,
        };
        match &child.where_clause {
            Some(where_clause) => fitter.check(
                &where_clause.value,
                &child_scope.parameter,
                &child.name.text,
            ),
            None if !child.is_barrier() => {
                fitter.check_absent(&child_scope.parameter, &child.name.text, child.name.span)
            }
            None => {}
        }
        state(child, inferer, model);
    }
}

/// LF2017: a port condition that is a literal other than `nil`/`false` (Lua truthiness). The
/// literal `true` is left alone: `port done true` is how Franka's own files leave a state at once,
/// so it is meant, not a slip (a constant such as `"yes"` or `1` is the suspicious case).
fn always_true(condition: &Expr) -> bool {
    let literal_true = matches!(condition.kind, ExprKind::Bool(true));
    !literal_true
        && matches!(
            condition.unparen().kind,
            ExprKind::Number(_)
                | ExprKind::String(_)
                | ExprKind::Script(_)
                | ExprKind::Bool(true)
                | ExprKind::Struct(_)
                | ExprKind::Array(_)
        )
}

/// LF2015: the outermost non-constant parts of the root's `where`.
fn root_constants(expr: &Expr, diagnostics: &mut Vec<Diagnostic>) {
    if is_constant(expr) {
        return;
    }
    match &expr.kind {
        ExprKind::Paren(inner) => root_constants(inner, diagnostics),
        ExprKind::Struct(fields) => {
            for field in fields {
                root_constants(&field.value, diagnostics);
            }
        }
        ExprKind::Array(items) => {
            for item in items {
                root_constants(item, diagnostics);
            }
        }
        ExprKind::Unary { operand, .. } => root_constants(operand, diagnostics),
        ExprKind::Binary { lhs, rhs, .. } => {
            root_constants(lhs, diagnostics);
            root_constants(rhs, diagnostics);
        }
        _ => diagnostics.push(Diagnostic::new(
            Code::LF2015,
            expr.span,
            "root defaults must be constants",
        )),
    }
}

/// LF2012 and LF2013 in every type declaration of the file.
fn declarations(state: &ast::State, diagnostics: &mut Vec<Diagnostic>) {
    if let StateKind::Inline(body) = &state.kind {
        for element in &body.elements {
            match element {
                Element::TypeDecl(decl) => declared_type(&decl.ty, diagnostics),
                Element::Child(child) => declarations(child, diagnostics),
                _ => {}
            }
        }
    }
}

fn declared_type(ty: &ast::Type, diagnostics: &mut Vec<Diagnostic>) {
    match &ty.kind {
        ast::TypeKind::Array { length, element } => {
            if let Some(length) = length {
                if length.value == 0 {
                    diagnostics.push(Diagnostic::new(
                        Code::LF2012,
                        length.span,
                        "array length must be at least 1",
                    ));
                }
            }
            declared_type(element, diagnostics);
        }
        ast::TypeKind::Struct(fields) => {
            for (i, field) in fields.iter().enumerate() {
                if fields[..i].iter().any(|f| f.name.text == field.name.text) {
                    diagnostics.push(
                        Diagnostic::new(
                            Code::LF2013,
                            field.name.span,
                            format!("field `{}` is declared twice", field.name.text),
                        )
                        .with_related(
                            fields[..i]
                                .iter()
                                .find(|f| f.name.text == field.name.text)
                                .map_or(field.name.span, |f| f.name.span),
                            "first declared here",
                        ),
                    );
                }
                declared_type(&field.ty, diagnostics);
            }
        }
        ast::TypeKind::Interface(members) => {
            for member in members {
                if let ast::Member::TypeDecl(decl) = member {
                    declared_type(&decl.ty, diagnostics);
                }
            }
        }
        ast::TypeKind::Base(_) | ast::TypeKind::Error => {}
    }
}

/// LF2014 for one expression tree.
fn duplicate_fields(expr: &Expr, diagnostics: &mut Vec<Diagnostic>) {
    walk_expr(expr, &mut |e| {
        if let ExprKind::Struct(fields) = &e.kind {
            for (i, field) in fields.iter().enumerate() {
                if let Some(first) = fields[..i].iter().find(|f| f.name.text == field.name.text) {
                    diagnostics.push(
                        Diagnostic::new(
                            Code::LF2014,
                            field.name.span,
                            format!("field `{}` is given twice", field.name.text),
                        )
                        .with_related(first.name.span, "first given here"),
                    );
                }
            }
        }
    });
}

/// Calls `f` on every expression node of `expr`, outermost first.
pub fn walk_expr(expr: &Expr, f: &mut dyn FnMut(&Expr)) {
    f(expr);
    match &expr.kind {
        ExprKind::Paren(inner) => walk_expr(inner, f),
        ExprKind::Struct(fields) => fields.iter().for_each(|field| walk_expr(&field.value, f)),
        ExprKind::Array(items) => items.iter().for_each(|item| walk_expr(item, f)),
        ExprKind::Member { object, .. } => walk_expr(object, f),
        ExprKind::Index { object, index } => {
            walk_expr(object, f);
            walk_expr(index, f);
        }
        ExprKind::Call { callee, args } => {
            walk_expr(callee, f);
            args.iter().for_each(|arg| walk_expr(arg, f));
        }
        ExprKind::Unary { operand, .. } => walk_expr(operand, f),
        ExprKind::Binary { lhs, rhs, .. } => {
            walk_expr(lhs, f);
            walk_expr(rhs, f);
        }
        _ => {}
    }
}

/// Calls `f` on every top-level expression of a state and its children: conditions, `where`
/// values, clientData values and dynamic link targets.
pub fn visit_state_exprs<'a>(state: &'a ast::State, f: &mut dyn FnMut(&'a Expr)) {
    if let Some(where_clause) = &state.where_clause {
        f(&where_clause.value);
    }
    match &state.kind {
        StateKind::Inline(body) => {
            for element in &body.elements {
                match element {
                    Element::Port(port) => port.condition.iter().for_each(&mut *f),
                    Element::Action(action) => action.condition.iter().for_each(&mut *f),
                    Element::ClientData(data) => {
                        data.entries.iter().for_each(|entry| f(&entry.value))
                    }
                    Element::Child(child) => visit_state_exprs(child, f),
                    Element::Entry(_) | Element::Exit(_) | Element::TypeDecl(_) => {}
                }
            }
        }
        StateKind::Link(link) => {
            if let ast::LinkTarget::Dynamic(target) = &link.target {
                f(target);
            }
            for item in &link.body.items {
                match item {
                    LinkItem::Port(port) => port.condition.iter().for_each(&mut *f),
                    LinkItem::ClientData(data) => {
                        data.entries.iter().for_each(|entry| f(&entry.value))
                    }
                }
            }
        }
        StateKind::Barrier(_) => {}
    }
}

/// The innermost typed expression at `offset` (a name, member, index or call in a condition
/// or `where` value) and its static type, typed in the model's scope there. `None` outside
/// such expressions.
pub fn type_at(
    file: &ast::File,
    source: &str,
    offset: u32,
    machines: &dyn Machines,
    model: &FileModel,
) -> Option<(Span, Ty)> {
    let root = file.root.as_ref()?;
    let mut top: Option<&Expr> = None;
    visit_state_exprs(root, &mut |e| {
        if e.span.touches(offset) && top.is_none_or(|t| e.span.len() <= t.span.len()) {
            top = Some(e);
        }
    });
    let expr = top?;
    let mut best: Option<Span> = None;
    walk_expr(expr, &mut |e| {
        let interesting = matches!(
            e.kind,
            ExprKind::Name(_)
                | ExprKind::Member { .. }
                | ExprKind::Index { .. }
                | ExprKind::Call { .. }
        );
        if interesting && e.span.touches(offset) && best.is_none_or(|b| e.span.len() <= b.len()) {
            best = Some(e.span);
        }
    });
    let span = best?;
    let node = find_by_span(expr, span)?;
    let mut quiet = Inferer::quiet(source, machines);
    let ty = quiet.infer(node, model.scope_at(offset)).ty();
    Some((span, ty))
}

fn find_by_span(expr: &Expr, span: Span) -> Option<&Expr> {
    if expr.span == span {
        return Some(expr);
    }
    let children: Vec<&Expr> = match &expr.kind {
        ExprKind::Paren(inner) => vec![inner],
        ExprKind::Struct(fields) => fields.iter().map(|f| &f.value).collect(),
        ExprKind::Array(items) => items.iter().collect(),
        ExprKind::Member { object, .. } => vec![object],
        ExprKind::Index { object, index } => vec![object, index],
        ExprKind::Call { callee, args } => std::iter::once(&**callee).chain(args).collect(),
        ExprKind::Unary { operand, .. } => vec![operand],
        ExprKind::Binary { lhs, rhs, .. } => vec![lhs, rhs],
        _ => Vec::new(),
    };
    children
        .into_iter()
        .filter(|child| child.span.cover(span) == child.span)
        .find_map(|child| find_by_span(child, span))
}
