//! Names and structure (spec §4.5.2, every LF1xxx): file name and root, siblings and the first
//! child, reachability, ports and their targets, barriers, link bodies against the linked
//! machine's interface, `child("x")` / `.port("p")` resolution and unknown names (§4.1).
//!
//! Split with `types` (see lib.rs): this module owns LF1010, LF1011 (incl. `child("b").result`
//! of a barrier), LF1014 and LF1015; `types` owns every LF2xxx and treats `child("x")` that does
//! not resolve as unknown without reporting it again.
//!
//! Whether a reference resolves (`-> x`, a barrier's target, `child("x")`, `.port("p")`, a
//! link body's port) is the semantic model's answer ([`FileModel::resolution`]); this module
//! only says so, with the names that were meant.

use crate::interface::Machines;
use crate::model::{self, string_inner, Def, FileModel, Resolved};
use lf_syntax::{ast, Code, Diagnostic, Severity, Span};

/// Runs every LF1xxx check on one file. `stem` is the file name without `.lf` (None: unnamed
/// input, no file-name rules).
pub fn check(
    file: &ast::File,
    _source: &str,
    stem: Option<&str>,
    machines: &dyn Machines,
    model: &FileModel,
) -> Vec<Diagnostic> {
    let mut checker = Checker {
        machines,
        model,
        file,
        out: Vec::new(),
    };
    let Some(root) = &file.root else {
        return checker.out;
    };
    if let Some(stem) = stem {
        checker.file_name(root, stem);
    }
    if let Some(first) = root.first {
        checker.out.push(Diagnostic::new(
            Code::LF1006,
            first,
            format!(
                "the root `{}` has no siblings; `-->` marks a first child",
                root.name.text
            ),
        ));
    }
    checker.state(root, None);
    checker.out
}

struct Checker<'a> {
    machines: &'a dyn Machines,
    model: &'a FileModel,
    file: &'a ast::File,
    out: Vec<Diagnostic>,
}

/// What an expression is, as far as `child("x")` goes.
enum ChildRef<'s> {
    NotChild,
    /// `child("x")` naming an existing child.
    Resolved(&'s ast::State),
    /// `child(…)` that names nothing checkable (already reported where needed).
    Unresolved,
}

/// What a `child("x")` may name in an expression.
struct Scope<'s> {
    /// The state whose children `child()` names.
    state: &'s ast::State,
    /// In a `where` (or a dynamic link target), where `child()` names siblings.
    in_where: bool,
}

impl<'a> Checker<'a> {
    /// Whether the model found the reference at `span` unresolved.
    fn unresolved(&self, span: Span) -> bool {
        let resolution = self.model.resolution(span);
        debug_assert!(
            resolution.is_some(),
            "the model has no reference at {span:?}"
        );
        matches!(resolution, Some(Resolved::Unresolved))
    }

    fn file_name(&mut self, root: &ast::State, stem: &str) {
        if !is_valid_name(stem) {
            self.out.push(Diagnostic::new(
                Code::LF1002,
                root.name.span,
                format!("file name `{stem}` is not a valid state name"),
            ));
        } else if root.name.text != stem {
            self.out.push(
                Diagnostic::new(
                    Code::LF1001,
                    root.name.span,
                    format!(
                        "root `{}` must be named like its file `{stem}`",
                        root.name.text
                    ),
                )
                .with_fix(
                    format!("Rename the state to `{stem}` (the file's name)"),
                    root.name.span,
                    stem,
                ),
            );
        }
    }

    /// Checks `state`, a child of `parent` (None for the root), and everything below it.
    fn state(&mut self, state: &ast::State, parent: Option<&ast::State>) {
        self.state_name(&state.name);
        match &state.kind {
            ast::StateKind::Inline(body) => self.inline(state, body, parent),
            ast::StateKind::Link(link) => self.link(state, link, parent),
            ast::StateKind::Barrier(barrier) => self.barrier(state, barrier, parent),
        }
        // The root `where` holds constants only (LF2015 in `types`); others see the parent.
        if let (Some(where_clause), Some(parent)) = (&state.where_clause, parent) {
            let scope = Scope {
                state: parent,
                in_where: true,
            };
            self.expr(&where_clause.value, &scope);
        }
    }

    fn state_name(&mut self, name: &ast::Name) {
        if name.text.starts_with('_') {
            self.out.push(Diagnostic::new(
                Code::LF1018,
                name.span,
                format!("names must start with a letter: `{}`", name.text),
            ));
        }
    }

    fn inline(&mut self, state: &ast::State, body: &ast::StateBody, parent: Option<&ast::State>) {
        self.elements_once(state, body);
        let mut ports: Vec<&ast::Name> = Vec::new();
        for port in body.ports() {
            self.port_name(&port.name);
            if let Some(first) = ports.iter().find(|p| p.text == port.name.text) {
                self.out.push(
                    Diagnostic::new(
                        Code::LF1008,
                        port.name.span,
                        format!("port `{}` is declared twice", port.name.text),
                    )
                    .with_related(first.span, "first declared here"),
                );
            } else {
                ports.push(&port.name);
            }
            if let Some(target) = &port.target {
                self.port_target(state, target, parent);
            }
            if let Some(condition) = &port.condition {
                if never_fires(condition) {
                    self.out.push(Diagnostic::new(
                        Code::LF1013,
                        condition.span,
                        format!("port `{}` can never fire", port.name.text),
                    ));
                }
                self.expr(
                    condition,
                    &Scope {
                        state,
                        in_where: false,
                    },
                );
            }
        }
        for action in body.actions() {
            if let Some(condition) = &action.condition {
                self.expr(
                    condition,
                    &Scope {
                        state,
                        in_where: false,
                    },
                );
            }
        }
        for decl in body.type_decls() {
            self.type_fields(&decl.ty);
        }
        self.children(state, body);
        for child in body.children() {
            if let ast::StateKind::Link(link) = &child.kind {
                if let ast::LinkTarget::Dynamic(target) = &link.target {
                    self.expr(
                        target,
                        &Scope {
                            state,
                            in_where: true,
                        },
                    );
                }
            }
            self.state(child, Some(state));
        }
    }

    /// LF1009: entry, exit, each type declaration and clientData at most once.
    fn elements_once(&mut self, state: &ast::State, body: &ast::StateBody) {
        let mut seen: Vec<(&'static str, Span)> = Vec::new();
        for element in &body.elements {
            let (what, span) = match element {
                ast::Element::Entry(e) => ("entry", e.keyword),
                ast::Element::Exit(e) => ("exit", e.keyword),
                ast::Element::TypeDecl(d) => (d.kind.keyword(), d.keyword),
                ast::Element::ClientData(c) => ("clientData", c.keyword),
                _ => continue,
            };
            self.once(state, what, span, &mut seen);
        }
    }

    fn once(
        &mut self,
        state: &ast::State,
        what: &'static str,
        span: Span,
        seen: &mut Vec<(&'static str, Span)>,
    ) {
        match seen.iter().find(|(w, _)| *w == what) {
            Some((_, first)) => self.out.push(
                Diagnostic::new(
                    Code::LF1009,
                    span,
                    format!("`{what}` is given twice in `{}`", state.name.text),
                )
                .with_related(*first, "first given here"),
            ),
            None => seen.push((what, span)),
        }
    }

    fn port_name(&mut self, name: &ast::Name) {
        if name.text.starts_with('_') {
            self.out.push(
                Diagnostic::new(
                    Code::LF1018,
                    name.span,
                    format!("names must start with a letter: `{}`", name.text),
                )
                .with_severity(Severity::Warning),
            );
        }
    }

    fn type_fields(&mut self, ty: &ast::Type) {
        match &ty.kind {
            ast::TypeKind::Struct(fields) => {
                for field in fields {
                    self.port_name(&field.name);
                    self.type_fields(&field.ty);
                }
            }
            ast::TypeKind::Array { element, .. } => self.type_fields(element),
            ast::TypeKind::Interface(members) => {
                for member in members {
                    if let ast::Member::TypeDecl(decl) = member {
                        self.type_fields(&decl.ty);
                    }
                }
            }
            _ => {}
        }
    }

    /// LF1006: a port of `state` leads to a sibling of `state` (itself included).
    fn port_target(
        &mut self,
        state: &ast::State,
        target: &ast::Target,
        parent: Option<&ast::State>,
    ) {
        let Some(parent) = parent else {
            self.out.push(Diagnostic::new(
                Code::LF1006,
                target.name.span,
                format!(
                    "`{}` is not a sibling of `{}`: the root has no siblings",
                    target.name.text, state.name.text
                ),
            ));
            return;
        };
        if !self.unresolved(target.name.span) {
            return;
        }
        let names: Vec<&str> = parent.children().map(|c| c.name.text.as_str()).collect();
        let mut diagnostic = Diagnostic::new(
            Code::LF1006,
            target.name.span,
            format!(
                "`{}` is not a sibling of `{}`",
                target.name.text, state.name.text
            ),
        );
        diagnostic = suggest(diagnostic, &target.name.text, &names, target.name.span);
        self.out.push(diagnostic);
    }

    /// Sibling rules among the children of `state`: LF1003, LF1004, LF1005, LF1012.
    fn children(&mut self, state: &ast::State, body: &ast::StateBody) {
        let children: Vec<&ast::State> = body.children().collect();
        if children.is_empty() {
            return;
        }
        // Name → first child of that name; lookups below must stay O(1) for states with
        // thousands of children.
        let mut by_name: std::collections::HashMap<&str, usize> = std::collections::HashMap::new();
        let mut duplicate = vec![false; children.len()];
        for (index, child) in children.iter().enumerate() {
            let first_index = *by_name.entry(child.name.text.as_str()).or_insert(index);
            if first_index != index {
                duplicate[index] = true;
                let first = children[first_index];
                self.out.push(
                    Diagnostic::new(
                        Code::LF1003,
                        child.name.span,
                        format!(
                            "`{}` already has a child `{}`",
                            state.name.text, child.name.text
                        ),
                    )
                    .with_related(first.name.span, "first defined here"),
                );
            }
        }
        let firsts: Vec<&&ast::State> = children.iter().filter(|c| c.first.is_some()).collect();
        for extra in firsts.iter().skip(1) {
            self.out.push(
                Diagnostic::new(
                    Code::LF1004,
                    extra.first.unwrap_or(extra.name.span),
                    format!("`{}` has more than one first child", state.name.text),
                )
                .with_related(firsts[0].name.span, "first child marked here"),
            );
        }
        let Some(first) = firsts.first() else {
            self.out.push(
                Diagnostic::new(
                    Code::LF1005,
                    state.name.span,
                    format!(
                        "`{}` has children but none is marked `-->`",
                        state.name.text
                    ),
                )
                .with_help(format!(
                    "mark the child to start with: `--> {}`",
                    children[0].name.text
                ))
                .with_fix(
                    format!(
                        "Mark `{}` as the first child (`-->`)",
                        children[0].name.text
                    ),
                    Span::empty(children[0].span.start),
                    "--> ",
                ),
            );
            return;
        };
        // LF1012: children reachable from the first one over ports and barrier edges.
        let position = |name: &str| by_name.get(name).copied();
        let mut reached = vec![false; children.len()];
        let mut queue = Vec::new();
        if let Some(start) = position(&first.name.text) {
            reached[start] = true;
            queue.push(start);
        }
        while let Some(index) = queue.pop() {
            for target in leads_to(children[index]) {
                if let Some(next) = position(target) {
                    if !reached[next] {
                        reached[next] = true;
                        queue.push(next);
                    }
                }
            }
        }
        for (index, child) in children.iter().enumerate() {
            if !reached[index] && !duplicate[index] {
                self.out.push(Diagnostic::new(
                    Code::LF1012,
                    child.name.span,
                    format!(
                        "`{}` is never activated (not first, no port or barrier leads to it)",
                        child.name.text
                    ),
                ));
            }
        }
    }

    fn link(&mut self, state: &ast::State, link: &ast::Link, parent: Option<&ast::State>) {
        if let ast::LinkTarget::Static(target) = &link.target {
            self.state_name(target);
        }
        let target_name = match &link.target {
            ast::LinkTarget::Static(target) => Some(target.text.as_str()),
            ast::LinkTarget::Dynamic(_) => None,
        };
        let interface = target_name.and_then(|t| self.machines.interface(t));
        let mut seen: Vec<&ast::Name> = Vec::new();
        let mut client_data: Vec<(&'static str, Span)> = Vec::new();
        for item in &link.body.items {
            let port = match item {
                ast::LinkItem::Port(port) => port,
                ast::LinkItem::ClientData(data) => {
                    self.once(state, "clientData", data.keyword, &mut client_data);
                    continue;
                }
            };
            if let Some(first) = seen.iter().find(|p| p.text == port.name.text) {
                self.out.push(
                    Diagnostic::new(
                        Code::LF1017,
                        port.name.span,
                        format!(
                            "port `{}` of `{}` is connected twice",
                            port.name.text, state.name.text
                        ),
                    )
                    .with_related(first.span, "first connected here"),
                );
            } else {
                seen.push(&port.name);
            }
            if let (Some(interface), Some(target)) = (interface, target_name) {
                if self.unresolved(port.name.span) {
                    let names: Vec<&str> = interface.ports.iter().map(String::as_str).collect();
                    let mut diagnostic = Diagnostic::new(
                        Code::LF1016,
                        port.name.span,
                        format!(
                            "`{}` is not a port of `{target}`; it has {}",
                            port.name.text,
                            list(&names)
                        ),
                    );
                    if let Some(close) = closest(&port.name.text, &names) {
                        diagnostic =
                            diagnostic.did_you_mean(&port.name.text, close, port.name.span);
                    }
                    self.out.push(diagnostic);
                }
            }
            match &port.target {
                Some(target) => self.port_target(state, target, parent),
                None => self.out.push(Diagnostic::new(
                    Code::LF1020,
                    port.span,
                    format!(
                        "`port {}` without `->` only checks that the port exists",
                        port.name.text
                    ),
                )),
            }
        }
    }

    fn barrier(&mut self, state: &ast::State, barrier: &ast::Barrier, parent: Option<&ast::State>) {
        if barrier.targets.is_empty() {
            self.out.push(Diagnostic::new(
                Code::LF1019,
                state.name.span,
                format!("barrier `{}` starts nothing", state.name.text),
            ));
        }
        let Some(parent) = parent else {
            return;
        };
        let names: Vec<&str> = parent.children().map(|c| c.name.text.as_str()).collect();
        for target in &barrier.targets {
            if !self.unresolved(target.name.span) {
                continue;
            }
            let mut diagnostic = Diagnostic::new(
                Code::LF1007,
                target.name.span,
                format!("barrier target `{}` is not a sibling", target.name.text),
            );
            diagnostic = suggest(diagnostic, &target.name.text, &names, target.name.span);
            self.out.push(diagnostic);
        }
    }

    /// Unknown names (LF1015) and `child("x")` / `.port("p")` resolution in one expression.
    fn expr(&mut self, expr: &ast::Expr, scope: &Scope) {
        match &expr.kind {
            ast::ExprKind::Name(name) => {
                if !crate::builtins::is_root(&name.text) {
                    let mut diagnostic = Diagnostic::new(
                        Code::LF1015,
                        name.span,
                        format!("unknown name `{}`", name.text),
                    );
                    let roots: Vec<&str> = crate::builtins::roots().map(|b| b.name).collect();
                    diagnostic = suggest(diagnostic, &name.text, &roots, name.span);
                    self.out.push(diagnostic);
                }
            }
            ast::ExprKind::Member { object, name } => match self.child_call(object, scope) {
                ChildRef::NotChild => self.expr(object, scope),
                ChildRef::Unresolved => {}
                ChildRef::Resolved(child) => {
                    if name.text == "result" && child.is_barrier() {
                        self.out.push(Diagnostic::new(
                            Code::LF1011,
                            name.span,
                            format!(
                                "`{}` is a barrier; a barrier has no ports or result",
                                child.name.text
                            ),
                        ));
                    }
                }
            },
            ast::ExprKind::Call { callee, args } => {
                if !matches!(self.child_call(expr, scope), ChildRef::NotChild) {
                    return;
                }
                // `child("x").port("p")`.
                if let ast::ExprKind::Member { object, name } = &callee.unparen().kind {
                    if name.text == "port" {
                        let child = self.child_call(object, scope);
                        if !matches!(child, ChildRef::NotChild) {
                            if let (ChildRef::Resolved(child), Some(arg)) = (child, args.first()) {
                                self.port_of_child(child, arg, name.span);
                            }
                            for arg in args {
                                self.expr(arg, scope);
                            }
                            return;
                        }
                    }
                }
                self.expr(callee, scope);
                for arg in args {
                    self.expr(arg, scope);
                }
            }
            ast::ExprKind::Index { object, index } => {
                self.expr(object, scope);
                self.expr(index, scope);
            }
            ast::ExprKind::Struct(fields) => {
                for field in fields {
                    self.expr(&field.value, scope);
                }
            }
            ast::ExprKind::Array(items) => {
                for item in items {
                    self.expr(item, scope);
                }
            }
            ast::ExprKind::Paren(inner) => self.expr(inner, scope),
            ast::ExprKind::Unary { operand, .. } => self.expr(operand, scope),
            ast::ExprKind::Binary { lhs, rhs, .. } => {
                self.expr(lhs, scope);
                self.expr(rhs, scope);
            }
            ast::ExprKind::Number(_)
            | ast::ExprKind::String(_)
            | ast::ExprKind::Script(_)
            | ast::ExprKind::Bool(_)
            | ast::ExprKind::Nil
            | ast::ExprKind::AnonState(_)
            | ast::ExprKind::Error => {}
        }
    }

    /// Whether `expr` is `child(…)`; if so, checks it (LF1010, LF1014, names in its argument)
    /// and says which child it names.
    fn child_call(&mut self, expr: &ast::Expr, scope: &Scope) -> ChildRef<'a> {
        let ast::ExprKind::Call { callee, args } = &expr.unparen().kind else {
            return ChildRef::NotChild;
        };
        let ast::ExprKind::Name(name) = &callee.unparen().kind else {
            return ChildRef::NotChild;
        };
        if name.text != "child" {
            return ChildRef::NotChild;
        }
        let Some(arg) = args.first() else {
            return ChildRef::Unresolved;
        };
        let ast::ExprKind::String(wanted) = &arg.unparen().kind else {
            self.out.push(Diagnostic::new(
                Code::LF1014,
                arg.span,
                "child name is not a string literal; not checked",
            ));
            for arg in args {
                self.expr(arg, scope);
            }
            return ChildRef::Unresolved;
        };
        match self.model.resolution(string_inner(arg.unparen().span)) {
            Some(Resolved::Local(Def::State(path))) => {
                return match model::state_at(self.file, path) {
                    Some(found) => ChildRef::Resolved(found),
                    None => ChildRef::Unresolved,
                };
            }
            Some(_) => {}
            None => {
                debug_assert!(false, "the model has no reference at `child({wanted:?})`");
                return ChildRef::Unresolved;
            }
        }
        let names: Vec<&str> = scope
            .state
            .children()
            .map(|c| c.name.text.as_str())
            .collect();
        let mut message = format!("`{}` has no child `{wanted}`", scope.state.name.text);
        if scope.in_where {
            message.push_str(" (in a `where`, child() names siblings)");
        }
        let mut diagnostic = Diagnostic::new(Code::LF1010, arg.span, message);
        diagnostic = suggest(diagnostic, wanted, &names, string_inner(arg.span));
        self.out.push(diagnostic);
        ChildRef::Unresolved
    }

    /// LF1011: `child("x").port("p")` where x has no port p.
    fn port_of_child(&mut self, child: &ast::State, arg: &ast::Expr, port_span: Span) {
        let ast::ExprKind::String(wanted) = &arg.unparen().kind else {
            return;
        };
        let ports: Vec<String> = match &child.kind {
            ast::StateKind::Barrier(_) => {
                self.out.push(Diagnostic::new(
                    Code::LF1011,
                    port_span,
                    format!(
                        "`{}` is a barrier; a barrier has no ports or result",
                        child.name.text
                    ),
                ));
                return;
            }
            ast::StateKind::Inline(body) => body.ports().map(|p| p.name.text.clone()).collect(),
            ast::StateKind::Link(link) => match &link.target {
                ast::LinkTarget::Static(target) => match self.machines.interface(&target.text) {
                    Some(interface) => interface.ports.clone(),
                    None => return, // unresolved: LF5009 says so
                },
                ast::LinkTarget::Dynamic(_) => return,
            },
        };
        if !self.unresolved(string_inner(arg.unparen().span)) {
            return;
        }
        let names: Vec<&str> = ports.iter().map(String::as_str).collect();
        let mut diagnostic = Diagnostic::new(
            Code::LF1011,
            arg.span,
            format!(
                "`{}` has no port `{wanted}`; it has {}",
                child.name.text,
                list(&names)
            ),
        );
        diagnostic = suggest(diagnostic, wanted, &names, string_inner(arg.span));
        self.out.push(diagnostic);
    }
}

/// The siblings a child's ports (and a barrier's edges) lead to.
fn leads_to(state: &ast::State) -> Vec<&str> {
    match &state.kind {
        ast::StateKind::Barrier(barrier) => barrier
            .targets
            .iter()
            .map(|t| t.name.text.as_str())
            .collect(),
        _ => state
            .ports()
            .into_iter()
            .filter_map(|p| p.target.as_ref())
            .map(|t| t.name.text.as_str())
            .collect(),
    }
}

/// A condition that is literally `false` or `nil`.
fn never_fires(condition: &ast::Expr) -> bool {
    matches!(
        condition.unparen().kind,
        ast::ExprKind::Bool(false) | ast::ExprKind::Nil
    )
}

/// A letter, then letters, digits or `_` (spec §1, [doc]).
pub fn is_valid_name(name: &str) -> bool {
    let mut chars = name.chars();
    chars.next().is_some_and(|c| c.is_ascii_alphabetic())
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// "Did you mean": the help line and the fix replacing `span` (the misspelt name, inside the
/// quotes for a string) with `close`.
pub(crate) trait DidYouMean {
    fn did_you_mean(self, wanted: &str, close: &str, span: Span) -> Self;
}

impl DidYouMean for Diagnostic {
    fn did_you_mean(self, wanted: &str, close: &str, span: Span) -> Diagnostic {
        self.with_help(format!("did you mean `{close}`?")).with_fix(
            format!("Did you mean `{close}`? (`{wanted}` → `{close}`)"),
            span,
            close,
        )
    }
}

/// "`a`, `b`" or "no ports".
fn list(names: &[&str]) -> String {
    if names.is_empty() {
        return "no ports".to_string();
    }
    names
        .iter()
        .map(|n| format!("`{n}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The candidate closest to `name` when it is close enough to be a typo: at most a third of
/// its length (1 to 3) edits, case ignored, an adjacent transposition counting as one edit
/// (`wrok` is one edit from `work`). Ties go to the first candidate. This is the one "did you
/// mean" of the toolchain: the language server's quick fixes are these diagnostics' fixes.
pub fn closest<'n>(name: &str, candidates: &[&'n str]) -> Option<&'n str> {
    let limit = (name.chars().count() / 3).clamp(1, 3);
    let lower = name.to_lowercase();
    candidates
        .iter()
        .filter(|c| **c != name)
        .map(|c| (strsim::osa_distance(&lower, &c.to_lowercase()), *c))
        .filter(|(d, _)| *d <= limit)
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| c)
}

/// `diagnostic` with a "did you mean" fix at `span` when one of `candidates` is [`closest`] to
/// `wanted`.
pub fn suggest(
    diagnostic: Diagnostic,
    wanted: &str,
    candidates: &[&str],
    span: Span,
) -> Diagnostic {
    match closest(wanted, candidates) {
        Some(close) => diagnostic.did_you_mean(wanted, close, span),
        None => diagnostic,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names() {
        assert!(is_valid_name("plug_in"));
        assert!(!is_valid_name("my-app"));
        assert!(!is_valid_name("_tmp"));
        assert!(!is_valid_name("1st"));
        assert_eq!(closest("sucess", &["success", "error"]), Some("success"));
        assert_eq!(closest("zzz", &["success"]), None);
        assert_eq!(
            closest("paramter", &["parameter", "result"]),
            Some("parameter")
        );
        assert_eq!(closest("wrok", &["error", "work"]), Some("work"));
        assert_eq!(closest("Success", &["error", "success"]), Some("success"));
    }
}
