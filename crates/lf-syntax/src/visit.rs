//! A read-only walk over the AST, in the style of `syn::visit`: one `visit_*` method per node
//! kind, each defaulting to the matching `walk_*` function, which visits the node's children in
//! source order. Override the methods for the nodes you care about and call the `walk_*`
//! function from the override to keep descending (or leave it out to prune the subtree).
//!
//! Context such as the enclosing states is the visitor's own business: push in `visit_state`,
//! call [`walk_state`], pop.
//!
//! ```
//! use lf_syntax::{ast, visit::{self, Visitor}};
//!
//! /// Every state name, outermost first.
//! struct Names<'a>(Vec<&'a str>);
//!
//! impl<'a> Visitor<'a> for Names<'a> {
//!     fn visit_state(&mut self, state: &'a ast::State) {
//!         self.0.push(&state.name.text);
//!         visit::walk_state(self, state);
//!     }
//! }
//!
//! let parse = lf_syntax::parse("m { a { } b <- lib { } barrier c { } }");
//! let mut names = Names(Vec::new());
//! names.visit_file(&parse.file);
//! assert_eq!(names.0, ["m", "a", "b", "c"]);
//! ```

use crate::ast::*;

/// Visits the AST; `'a` is the lifetime of the tree, so visitors may keep references into it.
pub trait Visitor<'a> {
    fn visit_file(&mut self, file: &'a File) {
        walk_file(self, file);
    }

    /// Any state: the root, an inline child, a link or a barrier.
    fn visit_state(&mut self, state: &'a State) {
        walk_state(self, state);
    }

    /// The `{ … }` of an inline state (or of an anonymous state in an expression).
    fn visit_body(&mut self, body: &'a StateBody) {
        walk_body(self, body);
    }

    fn visit_element(&mut self, element: &'a Element) {
        walk_element(self, element);
    }

    /// A port of a state, or of a link body (then without a condition, unless LF0017).
    fn visit_port(&mut self, port: &'a Port) {
        walk_port(self, port);
    }

    /// `-> name` of a port or a barrier.
    fn visit_target(&mut self, target: &'a Target) {
        let _ = target;
    }

    /// `entry …` (`is_entry`) or `exit …`.
    fn visit_script_element(&mut self, element: &'a ScriptElement, is_entry: bool) {
        let _ = is_entry;
        walk_script_element(self, element);
    }

    fn visit_action(&mut self, action: &'a Action) {
        walk_action(self, action);
    }

    /// A script block, or a script in string form: of an entry, exit, action or expression.
    fn visit_script(&mut self, script: &'a Script) {
        let _ = script;
    }

    fn visit_type_decl(&mut self, decl: &'a TypeDecl) {
        walk_type_decl(self, decl);
    }

    fn visit_type(&mut self, ty: &'a Type) {
        walk_type(self, ty);
    }

    /// `T name;` of a struct type.
    fn visit_field(&mut self, field: &'a Field) {
        walk_field(self, field);
    }

    fn visit_client_data(&mut self, data: &'a ClientData) {
        walk_client_data(self, data);
    }

    /// `key: value` of a clientData block.
    fn visit_data_entry(&mut self, entry: &'a Entry) {
        walk_data_entry(self, entry);
    }

    fn visit_link(&mut self, link: &'a Link) {
        walk_link(self, link);
    }

    fn visit_link_target(&mut self, target: &'a LinkTarget) {
        walk_link_target(self, target);
    }

    fn visit_link_body(&mut self, body: &'a LinkBody) {
        walk_link_body(self, body);
    }

    fn visit_barrier(&mut self, barrier: &'a Barrier) {
        walk_barrier(self, barrier);
    }

    fn visit_where(&mut self, clause: &'a Where) {
        walk_where(self, clause);
    }

    /// Every expression, outermost first: conditions, values, operands, arguments.
    fn visit_expr(&mut self, expr: &'a Expr) {
        walk_expr(self, expr);
    }

    /// `name: value` of a struct literal.
    fn visit_field_value(&mut self, field: &'a FieldValue) {
        walk_field_value(self, field);
    }
}

pub fn walk_file<'a, V: Visitor<'a> + ?Sized>(v: &mut V, file: &'a File) {
    if let Some(root) = &file.root {
        v.visit_state(root);
    }
}

pub fn walk_state<'a, V: Visitor<'a> + ?Sized>(v: &mut V, state: &'a State) {
    match &state.kind {
        StateKind::Inline(body) => v.visit_body(body),
        StateKind::Link(link) => v.visit_link(link),
        StateKind::Barrier(barrier) => v.visit_barrier(barrier),
    }
    if let Some(clause) = &state.where_clause {
        v.visit_where(clause);
    }
}

pub fn walk_body<'a, V: Visitor<'a> + ?Sized>(v: &mut V, body: &'a StateBody) {
    for element in &body.elements {
        v.visit_element(element);
    }
}

pub fn walk_element<'a, V: Visitor<'a> + ?Sized>(v: &mut V, element: &'a Element) {
    match element {
        Element::Port(port) => v.visit_port(port),
        Element::Entry(script) => v.visit_script_element(script, true),
        Element::Exit(script) => v.visit_script_element(script, false),
        Element::Action(action) => v.visit_action(action),
        Element::TypeDecl(decl) => v.visit_type_decl(decl),
        Element::ClientData(data) => v.visit_client_data(data),
        Element::Child(state) => v.visit_state(state),
    }
}

pub fn walk_port<'a, V: Visitor<'a> + ?Sized>(v: &mut V, port: &'a Port) {
    if let Some(condition) = &port.condition {
        v.visit_expr(condition);
    }
    if let Some(target) = &port.target {
        v.visit_target(target);
    }
}

pub fn walk_script_element<'a, V: Visitor<'a> + ?Sized>(v: &mut V, element: &'a ScriptElement) {
    v.visit_script(&element.script);
}

pub fn walk_action<'a, V: Visitor<'a> + ?Sized>(v: &mut V, action: &'a Action) {
    if let Some(condition) = &action.condition {
        v.visit_expr(condition);
    }
    v.visit_script(&action.script);
}

pub fn walk_type_decl<'a, V: Visitor<'a> + ?Sized>(v: &mut V, decl: &'a TypeDecl) {
    v.visit_type(&decl.ty);
}

pub fn walk_type<'a, V: Visitor<'a> + ?Sized>(v: &mut V, ty: &'a Type) {
    match &ty.kind {
        TypeKind::Base(_) | TypeKind::Error => {}
        TypeKind::Array { element, .. } => v.visit_type(element),
        TypeKind::Struct(fields) => {
            for field in fields {
                v.visit_field(field);
            }
        }
        TypeKind::Interface(members) => {
            for member in members {
                if let Member::TypeDecl(decl) = member {
                    v.visit_type_decl(decl);
                }
            }
        }
    }
}

pub fn walk_field<'a, V: Visitor<'a> + ?Sized>(v: &mut V, field: &'a Field) {
    v.visit_type(&field.ty);
}

pub fn walk_client_data<'a, V: Visitor<'a> + ?Sized>(v: &mut V, data: &'a ClientData) {
    for entry in &data.entries {
        v.visit_data_entry(entry);
    }
}

pub fn walk_data_entry<'a, V: Visitor<'a> + ?Sized>(v: &mut V, entry: &'a Entry) {
    v.visit_expr(&entry.value);
}

pub fn walk_link<'a, V: Visitor<'a> + ?Sized>(v: &mut V, link: &'a Link) {
    v.visit_link_target(&link.target);
    v.visit_link_body(&link.body);
}

pub fn walk_link_target<'a, V: Visitor<'a> + ?Sized>(v: &mut V, target: &'a LinkTarget) {
    match target {
        LinkTarget::Static(_) => {}
        LinkTarget::Dynamic(expr) => v.visit_expr(expr),
    }
}

pub fn walk_link_body<'a, V: Visitor<'a> + ?Sized>(v: &mut V, body: &'a LinkBody) {
    for item in &body.items {
        match item {
            LinkItem::Port(port) => v.visit_port(port),
            LinkItem::ClientData(data) => v.visit_client_data(data),
        }
    }
}

pub fn walk_barrier<'a, V: Visitor<'a> + ?Sized>(v: &mut V, barrier: &'a Barrier) {
    for target in &barrier.targets {
        v.visit_target(target);
    }
}

pub fn walk_where<'a, V: Visitor<'a> + ?Sized>(v: &mut V, clause: &'a Where) {
    v.visit_expr(&clause.value);
}

pub fn walk_expr<'a, V: Visitor<'a> + ?Sized>(v: &mut V, expr: &'a Expr) {
    match &expr.kind {
        ExprKind::Number(_)
        | ExprKind::String(_)
        | ExprKind::Bool(_)
        | ExprKind::Nil
        | ExprKind::Name(_)
        | ExprKind::Error => {}
        ExprKind::Script(script) => v.visit_script(script),
        ExprKind::Struct(fields) => {
            for field in fields {
                v.visit_field_value(field);
            }
        }
        ExprKind::Array(items) => {
            for item in items {
                v.visit_expr(item);
            }
        }
        ExprKind::Paren(inner) => v.visit_expr(inner),
        ExprKind::Member { object, .. } => v.visit_expr(object),
        ExprKind::Index { object, index } => {
            v.visit_expr(object);
            v.visit_expr(index);
        }
        ExprKind::Call { callee, args } => {
            v.visit_expr(callee);
            for arg in args {
                v.visit_expr(arg);
            }
        }
        ExprKind::Unary { operand, .. } => v.visit_expr(operand),
        ExprKind::Binary { lhs, rhs, .. } => {
            v.visit_expr(lhs);
            v.visit_expr(rhs);
        }
        ExprKind::AnonState(body) => v.visit_body(body),
    }
}

pub fn walk_field_value<'a, V: Visitor<'a> + ?Sized>(v: &mut V, field: &'a FieldValue) {
    v.visit_expr(&field.value);
}
