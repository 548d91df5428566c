//! Pure navigation over one file's AST: every name occurrence (declarations and uses of states,
//! ports, fields, link targets, builtins) with its role. Definition, references, rename, hover
//! and highlights all start here; nothing in this module checks anything.

use lf_syntax::ast::{
    self, Element, ExprKind, LinkItem, LinkTarget, State, StateKind, TypeDeclKind,
};
use lf_syntax::Span;

/// A state's position in its file: the names from the root to it, root included.
pub type Path = Vec<String>;

#[derive(Clone, PartialEq, Eq, Debug)]
pub enum Role {
    /// A state's name where it is declared.
    StateDecl(Path),
    /// `-> x`, a barrier's `-> x` or `child("x")`: the child `name` of `parent` (`None`: the
    /// root, which has no siblings).
    StateRef {
        parent: Option<Path>,
        name: String,
        via: Via,
    },
    /// `port p …` in an inline state or the root.
    PortDecl { state: Path, name: String },
    /// `port p` in a link body: port p of the machine the link names.
    LinkPort {
        link: Path,
        machine: Option<String>,
        name: String,
    },
    /// `.port("p")` on `child("x")`, seen from `parent`.
    PortRef {
        parent: Option<Path>,
        child: String,
        name: String,
    },
    /// The static target of `x <- target`.
    LinkTarget { link: Path, machine: String },
    /// `parameter.a.b` / `result.a` / `variable.a` in the scope of `scope`; `fields` runs from
    /// the first member to this one.
    Member {
        scope: Option<Path>,
        decl: TypeDeclKind,
        fields: Vec<String>,
    },
    /// `child("x").result` (`fields` empty: the word `result`) and `child("x").result.a.b`,
    /// seen from `parent`; `fields` runs from the first member after `result` to this one.
    ChildResult {
        parent: Option<Path>,
        child: String,
        fields: Vec<String>,
    },
    /// A field name in a type declaration of `state`; `fields` is the path through nested
    /// structs.
    FieldDecl {
        state: Path,
        decl: TypeDeclKind,
        fields: Vec<String>,
    },
    /// The keyword of a type declaration (`parameterType` …) of `state`.
    TypeKeyword { state: Path, decl: TypeDeclKind },
    /// A known name: `child`, `service`, `parameter`, `port`, `setResult` …
    Builtin(&'static str),
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Via {
    Target,
    Barrier,
    Child,
}

#[derive(Clone, PartialEq, Eq, Debug)]
pub struct Occurrence {
    /// The name itself; inside a string literal, without the quotes.
    pub span: Span,
    pub role: Role,
}

/// The occurrences of one file, sorted by position.
#[derive(Debug, Default)]
pub struct FileIndex {
    pub occurrences: Vec<Occurrence>,
}

impl FileIndex {
    pub fn new(file: &ast::File) -> FileIndex {
        let mut walker = Walker { out: Vec::new() };
        if let Some(root) = &file.root {
            let mut path = Vec::new();
            walker.state(root, &mut path, None);
        }
        walker.out.sort_by_key(|o| (o.span.start, o.span.end));
        FileIndex {
            occurrences: walker.out,
        }
    }

    /// The occurrence under a cursor at `offset` (a cursor right after a name counts).
    pub fn at(&self, offset: u32) -> Option<&Occurrence> {
        let first = self.occurrences.partition_point(|o| o.span.end < offset);
        let mut best: Option<&Occurrence> = None;
        for occurrence in &self.occurrences[first..] {
            if occurrence.span.start > offset {
                break;
            }
            if occurrence.span.touches(offset) {
                // Prefer the innermost (shortest) and, at a boundary, the one starting here.
                match best {
                    Some(b)
                        if b.span.len() <= occurrence.span.len()
                            && b.span.start >= occurrence.span.start => {}
                    _ => best = Some(occurrence),
                }
            }
        }
        best
    }
}

/// The built-in called `word` (lf-check's table), as a `'static` name.
pub fn builtin(word: &str) -> Option<&'static str> {
    lf_check::builtins::builtin(word).map(|b| b.name)
}

struct Walker {
    out: Vec<Occurrence>,
}

impl Walker {
    fn push(&mut self, span: Span, role: Role) {
        self.out.push(Occurrence { span, role });
    }

    fn state(&mut self, state: &State, path: &mut Path, parent: Option<&Path>) {
        path.push(state.name.text.clone());
        self.push(state.name.span, Role::StateDecl(path.clone()));
        match &state.kind {
            StateKind::Inline(body) => {
                for element in &body.elements {
                    match element {
                        Element::Port(port) => {
                            self.push(
                                port.name.span,
                                Role::PortDecl {
                                    state: path.clone(),
                                    name: port.name.text.clone(),
                                },
                            );
                            if let Some(condition) = &port.condition {
                                self.expr(condition, Some(path));
                            }
                            if let Some(target) = &port.target {
                                self.target(target, parent, Via::Target);
                            }
                        }
                        Element::Action(action) => {
                            if let Some(condition) = &action.condition {
                                self.expr(condition, Some(path));
                            }
                            self.script(&action.script);
                        }
                        Element::Entry(script) | Element::Exit(script) => {
                            self.script(&script.script)
                        }
                        Element::TypeDecl(decl) => {
                            self.push(
                                decl.keyword,
                                Role::TypeKeyword {
                                    state: path.clone(),
                                    decl: decl.kind,
                                },
                            );
                            self.ty(&decl.ty, path, decl.kind, &mut Vec::new());
                        }
                        Element::ClientData(_) => {}
                        Element::Child(child) => {
                            let own = path.clone();
                            self.state(child, path, Some(&own));
                        }
                    }
                }
            }
            StateKind::Link(link) => {
                let machine = match &link.target {
                    LinkTarget::Static(name) => {
                        self.push(
                            name.span,
                            Role::LinkTarget {
                                link: path.clone(),
                                machine: name.text.clone(),
                            },
                        );
                        Some(name.text.clone())
                    }
                    LinkTarget::Dynamic(expr) => {
                        self.expr(expr, parent);
                        None
                    }
                };
                for item in &link.body.items {
                    if let LinkItem::Port(port) = item {
                        self.push(
                            port.name.span,
                            Role::LinkPort {
                                link: path.clone(),
                                machine: machine.clone(),
                                name: port.name.text.clone(),
                            },
                        );
                        if let Some(target) = &port.target {
                            self.target(target, parent, Via::Target);
                        }
                    }
                }
            }
            StateKind::Barrier(barrier) => {
                for target in &barrier.targets {
                    self.target(target, parent, Via::Barrier);
                }
            }
        }
        if let Some(where_clause) = &state.where_clause {
            self.expr(&where_clause.value, parent);
        }
        path.pop();
    }

    fn target(&mut self, target: &ast::Target, parent: Option<&Path>, via: Via) {
        self.push(
            target.name.span,
            Role::StateRef {
                parent: parent.cloned(),
                name: target.name.text.clone(),
                via,
            },
        );
    }

    /// `setResult` inside a script is the only name of a script the server knows.
    fn script(&mut self, script: &ast::Script) {
        let _ = script;
    }

    fn ty(&mut self, ty: &ast::Type, state: &Path, decl: TypeDeclKind, prefix: &mut Vec<String>) {
        match &ty.kind {
            ast::TypeKind::Struct(fields) => {
                for field in fields {
                    prefix.push(field.name.text.clone());
                    self.push(
                        field.name.span,
                        Role::FieldDecl {
                            state: state.clone(),
                            decl,
                            fields: prefix.clone(),
                        },
                    );
                    self.ty(&field.ty, state, decl, prefix);
                    prefix.pop();
                }
            }
            ast::TypeKind::Array { element, .. } => self.ty(element, state, decl, prefix),
            _ => {}
        }
    }

    fn expr(&mut self, expr: &ast::Expr, scope: Option<&Path>) {
        match &expr.kind {
            ExprKind::Call { callee, args } => {
                if let Some(name) = child_call(expr) {
                    if let Some(arg) = args.first() {
                        self.push(
                            string_inner(arg.span),
                            Role::StateRef {
                                parent: scope.cloned(),
                                name: name.to_string(),
                                via: Via::Child,
                            },
                        );
                    }
                } else if let Some((child, port)) = port_call(expr) {
                    if let Some(arg) = args.first() {
                        self.push(
                            string_inner(arg.span),
                            Role::PortRef {
                                parent: scope.cloned(),
                                child: child.to_string(),
                                name: port.to_string(),
                            },
                        );
                    }
                }
                self.expr(callee, scope);
                for arg in args {
                    self.expr(arg, scope);
                }
            }
            ExprKind::Member { object, name } => {
                if let Some((decl, mut fields)) = member_chain(object) {
                    fields.push(name.text.clone());
                    self.push(
                        name.span,
                        Role::Member {
                            scope: scope.cloned(),
                            decl,
                            fields,
                        },
                    );
                } else if let Some((child, fields)) = child_result_chain(expr) {
                    self.push(
                        name.span,
                        Role::ChildResult {
                            parent: scope.cloned(),
                            child: child.to_string(),
                            fields,
                        },
                    );
                } else if let Some(word) = builtin(&name.text) {
                    if matches!(word, "port" | "operation" | "event") {
                        self.push(name.span, Role::Builtin(word));
                    }
                }
                self.expr(object, scope);
            }
            ExprKind::Name(name) => {
                if let Some(word) = builtin(&name.text) {
                    self.push(name.span, Role::Builtin(word));
                }
            }
            ExprKind::Index { object, index } => {
                self.expr(object, scope);
                self.expr(index, scope);
            }
            ExprKind::Unary { operand, .. } => self.expr(operand, scope),
            ExprKind::Binary { lhs, rhs, .. } => {
                self.expr(lhs, scope);
                self.expr(rhs, scope);
            }
            ExprKind::Paren(inner) => self.expr(inner, scope),
            ExprKind::Struct(fields) => {
                for field in fields {
                    self.expr(&field.value, scope);
                }
            }
            ExprKind::Array(items) => {
                for item in items {
                    self.expr(item, scope);
                }
            }
            ExprKind::Number(_)
            | ExprKind::String(_)
            | ExprKind::Script(_)
            | ExprKind::Bool(_)
            | ExprKind::Nil
            | ExprKind::AnonState(_)
            | ExprKind::Error => {}
        }
    }
}

/// The span inside a string literal's quotes.
pub fn string_inner(span: Span) -> Span {
    if span.len() >= 2 {
        Span::new(span.start + 1, span.end - 1)
    } else {
        span
    }
}

/// `child("x")` → `x`.
pub fn child_call(expr: &ast::Expr) -> Option<&str> {
    let ExprKind::Call { callee, args } = &expr.unparen().kind else {
        return None;
    };
    let ExprKind::Name(name) = &callee.unparen().kind else {
        return None;
    };
    if name.text != "child" || args.len() != 1 {
        return None;
    }
    match &args[0].kind {
        ExprKind::String(value) => Some(value),
        _ => None,
    }
}

/// `child("x").port("p")` → (`x`, `p`).
pub fn port_call(expr: &ast::Expr) -> Option<(&str, &str)> {
    let ExprKind::Call { callee, args } = &expr.unparen().kind else {
        return None;
    };
    let ExprKind::Member { object, name } = &callee.unparen().kind else {
        return None;
    };
    if name.text != "port" || args.len() != 1 {
        return None;
    }
    let child = child_call(object)?;
    match &args[0].kind {
        ExprKind::String(value) => Some((child, value)),
        _ => None,
    }
}

/// `parameter.a[1].b` → (Parameter, [a, b]).
pub fn member_chain(expr: &ast::Expr) -> Option<(TypeDeclKind, Vec<String>)> {
    match &expr.kind {
        ExprKind::Name(name) => {
            let decl = match name.text.as_str() {
                "parameter" => TypeDeclKind::Parameter,
                "result" => TypeDeclKind::Result,
                "variable" => TypeDeclKind::Variable,
                _ => return None,
            };
            Some((decl, Vec::new()))
        }
        ExprKind::Member { object, name } => {
            let (decl, mut fields) = member_chain(object)?;
            fields.push(name.text.clone());
            Some((decl, fields))
        }
        ExprKind::Index { object, .. } => member_chain(object),
        ExprKind::Paren(inner) => member_chain(inner),
        _ => None,
    }
}

/// `child("x").result` → (`x`, []); `child("x").result.a[1].b` → (`x`, [a, b]).
pub fn child_result_chain(expr: &ast::Expr) -> Option<(&str, Vec<String>)> {
    match &expr.kind {
        ExprKind::Member { object, name } => {
            if name.text == "result" {
                if let Some(child) = child_call(object) {
                    return Some((child, Vec::new()));
                }
            }
            let (child, mut fields) = child_result_chain(object)?;
            fields.push(name.text.clone());
            Some((child, fields))
        }
        ExprKind::Index { object, .. } => child_result_chain(object),
        ExprKind::Paren(inner) => child_result_chain(inner),
        _ => None,
    }
}

/// The state at `path` (root name first) in a file.
pub fn state_at<'a>(file: &'a ast::File, path: &[String]) -> Option<&'a State> {
    let root = file.root.as_ref()?;
    let (first, rest) = path.split_first()?;
    if &root.name.text != first {
        return None;
    }
    let mut state = root;
    for name in rest {
        state = state.children().find(|c| &c.name.text == name)?;
    }
    Some(state)
}

/// The innermost state whose span contains `offset`, with the path to it.
pub fn state_containing(file: &ast::File, offset: u32) -> Option<(Path, &State)> {
    let mut state = file.root.as_ref()?;
    if !state.span.touches(offset) {
        return None;
    }
    let mut path = vec![state.name.text.clone()];
    'descend: loop {
        for child in state.children() {
            if child.span.touches(offset) && !(child.span.end == offset && is_closed(child)) {
                path.push(child.name.text.clone());
                state = child;
                continue 'descend;
            }
        }
        return Some((path, state));
    }
}

fn is_closed(state: &State) -> bool {
    // A cursor right after a closing `}` belongs to the parent.
    !state.span.is_empty()
}

/// The type a member path leads to inside a declared type, with the field declaration's name.
pub fn field_in<'a>(ty: &'a ast::Type, fields: &[String]) -> Option<&'a ast::Field> {
    let mut current = ty;
    let mut found = None;
    for name in fields {
        while let ast::TypeKind::Array { element, .. } = &current.kind {
            current = element;
        }
        let ast::TypeKind::Struct(list) = &current.kind else {
            return None;
        };
        let field = list.iter().find(|f| &f.name.text == name)?;
        found = Some(field);
        current = &field.ty;
    }
    found
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn occurrences_know_their_roles_and_scopes() {
        let text = "r {\n  port ok child(\"a\").port(\"p\") and parameter.x.y\n  parameterType { { float y; } x; }\n  --> a { port p true -> b }\n  b <- lib { port q -> a } where parameter.x\n}\n";
        let parse = lf_syntax::parse(text);
        let index = FileIndex::new(&parse.file);
        let role_at = |needle: &str, delta: usize| {
            let offset = (text.find(needle).unwrap() + delta) as u32;
            index.at(offset).map(|o| o.role.clone())
        };
        let r = vec!["r".to_string()];
        assert_eq!(
            role_at("\"a\"", 1),
            Some(Role::StateRef {
                parent: Some(r.clone()),
                name: "a".into(),
                via: Via::Child
            })
        );
        assert_eq!(
            role_at("\"p\"", 1),
            Some(Role::PortRef {
                parent: Some(r.clone()),
                child: "a".into(),
                name: "p".into()
            })
        );
        assert_eq!(
            role_at("x.y", 2),
            Some(Role::Member {
                scope: Some(r.clone()),
                decl: TypeDeclKind::Parameter,
                fields: vec!["x".into(), "y".into()]
            })
        );
        assert_eq!(
            role_at("-> b", 3),
            Some(Role::StateRef {
                parent: Some(r.clone()),
                name: "b".into(),
                via: Via::Target
            })
        );
        assert_eq!(
            role_at("lib", 0),
            Some(Role::LinkTarget {
                link: vec!["r".into(), "b".into()],
                machine: "lib".into()
            })
        );
        assert_eq!(
            role_at("port q", 5),
            Some(Role::LinkPort {
                link: vec!["r".into(), "b".into()],
                machine: Some("lib".into()),
                name: "q".into()
            })
        );
        // The `where` of child b is in the parent's scope.
        assert_eq!(
            role_at("where parameter.x", 16),
            Some(Role::Member {
                scope: Some(r),
                decl: TypeDeclKind::Parameter,
                fields: vec!["x".into()]
            })
        );
        assert_eq!(role_at("child", 1), Some(Role::Builtin("child")));
    }

    #[test]
    fn child_result_paths_through_members_indexes_and_parens() {
        let text = "r {\n  port ok (child(\"a\").result).p[2].q > 1\n  --> a { port p true }\n  b {} where { v: child(\"a\").result; }\n}\n";
        let parse = lf_syntax::parse(text);
        let index = FileIndex::new(&parse.file);
        let role_at = |needle: &str, delta: usize| {
            let offset = (text.find(needle).unwrap() + delta) as u32;
            index.at(offset).map(|o| o.role.clone())
        };
        let r = Some(vec!["r".to_string()]);
        let child_result = |fields: &[&str]| Role::ChildResult {
            parent: r.clone(),
            child: "a".into(),
            fields: fields.iter().map(|f| f.to_string()).collect(),
        };
        assert_eq!(role_at("result)", 1), Some(child_result(&[])));
        assert_eq!(role_at(".p[", 1), Some(child_result(&["p"])));
        assert_eq!(role_at(".q", 1), Some(child_result(&["p", "q"])));
        // In the `where` of b: the parent's scope, like every `child()` there.
        assert_eq!(role_at("result;", 2), Some(child_result(&[])));
        // `.port` after `child()` stays a builtin, not a result path.
        let text = "r {\n  port ok child(\"a\").port(\"p\")\n  --> a { port p true }\n}\n";
        let parse = lf_syntax::parse(text);
        let index = FileIndex::new(&parse.file);
        let offset = (text.find(".port").unwrap() + 2) as u32;
        assert_eq!(
            index.at(offset).map(|o| o.role.clone()),
            Some(Role::Builtin("port"))
        );
    }
}
