//! Scopes (spec §4.1): what `parameter`, `result`, `variable` and `child("x")` mean at a
//! position, built from a state and its children (links through [`Machines`]).

use super::expr::Inferer;
use crate::interface::Machines;
use crate::ty::Ty;
use lf_syntax::ast::{self, StateKind, TypeDeclKind};
use lf_syntax::Span;

/// The names visible in the conditions of a state, and in the `where` values of its children.
#[derive(Clone, PartialEq, Debug)]
pub struct Scope {
    /// The state whose `parameter`, `result` and `variable` these are.
    pub state: String,
    pub parameter: Ty,
    pub result: Ty,
    pub variable: Ty,
    /// Whether the state declares a resultType (LF2009 when `result` is read without one).
    pub declares_result: bool,
    /// The children `child("x")` can name, in source order.
    pub children: Vec<ChildScope>,
}

/// What `child("x")` refers to.
#[derive(Clone, PartialEq, Debug)]
pub struct ChildScope {
    pub name: String,
    pub kind: ChildKind,
    /// The type its `where` value must fit (§4.3); unknown for unresolved links.
    pub parameter: Ty,
    /// The type of `child("x").result`; unknown for unresolved links and barriers.
    pub result: Ty,
    /// Whether the result is known to stay empty (an inline state or a known machine without
    /// a resultType): LF2009 when it is read.
    pub result_empty: bool,
    /// Port names, when known (inline states, resolved links, typed dynamic links).
    pub ports: Option<Vec<String>>,
    pub span: Span,
}

#[derive(Clone, PartialEq, Eq, Debug)]
pub enum ChildKind {
    Inline,
    /// A static link to the named machine.
    Link(String),
    /// A link to a state given by a parameter (spec §3.6).
    DynamicLink,
    Barrier,
}

impl Scope {
    /// The type `parameter`, `result` or `variable` names here.
    pub fn declared(&self, decl: TypeDeclKind) -> &Ty {
        match decl {
            TypeDeclKind::Parameter => &self.parameter,
            TypeDeclKind::Result => &self.result,
            TypeDeclKind::Variable => &self.variable,
        }
    }

    pub fn child(&self, name: &str) -> Option<&ChildScope> {
        self.children.iter().find(|child| child.name == name)
    }
}

fn declared(state: &ast::State, kind: TypeDeclKind) -> Option<Ty> {
    state.type_decl(kind).map(|decl| Ty::from_ast(&decl.ty))
}

/// The scope of an inline state's conditions (and its children's `where` values). For a link
/// state (a root link), the scope of the linked machine's interface without children.
pub fn state_scope(state: &ast::State, source: &str, machines: &dyn Machines) -> Scope {
    let mut scope = Scope {
        state: state.name.text.clone(),
        parameter: declared(state, TypeDeclKind::Parameter).unwrap_or_else(Ty::empty),
        result: declared(state, TypeDeclKind::Result).unwrap_or_else(Ty::empty),
        variable: declared(state, TypeDeclKind::Variable).unwrap_or_else(Ty::empty),
        declares_result: state.type_decl(TypeDeclKind::Result).is_some(),
        children: Vec::new(),
    };
    let children: Vec<ChildScope> = state
        .children()
        .map(|child| child_scope(child, &scope, source, machines))
        .collect();
    scope.children = children;
    scope
}

fn child_scope(
    child: &ast::State,
    parent: &Scope,
    source: &str,
    machines: &dyn Machines,
) -> ChildScope {
    let name = child.name.text.clone();
    let span = child.name.span;
    match &child.kind {
        StateKind::Inline(body) => {
            let result = declared(child, TypeDeclKind::Result);
            ChildScope {
                name,
                kind: ChildKind::Inline,
                parameter: declared(child, TypeDeclKind::Parameter).unwrap_or_else(Ty::empty),
                result_empty: result.as_ref().is_none_or(Ty::is_empty_struct),
                result: result.unwrap_or_else(Ty::empty),
                ports: Some(body.ports().map(|port| port.name.text.clone()).collect()),
                span,
            }
        }
        StateKind::Link(link) => match &link.target {
            ast::LinkTarget::Static(target) => match machines.interface(&target.text) {
                Some(interface) => ChildScope {
                    name,
                    kind: ChildKind::Link(target.text.clone()),
                    parameter: interface.parameter.clone(),
                    result: interface.result.clone(),
                    result_empty: interface.result.is_empty_struct(),
                    ports: Some(interface.ports.clone()),
                    span,
                },
                None => ChildScope {
                    name,
                    kind: ChildKind::Link(target.text.clone()),
                    parameter: Ty::Unknown,
                    result: Ty::Unknown,
                    result_empty: false,
                    ports: None,
                    span,
                },
            },
            ast::LinkTarget::Dynamic(expr) => {
                // The target is typed in the parent's scope; its children are not needed there.
                let mut quiet = Inferer::quiet(source, machines);
                let ty = quiet.infer(expr, Some(parent)).ty();
                match ty {
                    Ty::Interface(interface) => {
                        let result = interface.result.as_deref().cloned();
                        ChildScope {
                            name,
                            kind: ChildKind::DynamicLink,
                            parameter: interface
                                .parameter
                                .as_deref()
                                .cloned()
                                .unwrap_or_else(Ty::empty),
                            result_empty: result.as_ref().is_none_or(Ty::is_empty_struct),
                            result: result.unwrap_or_else(Ty::empty),
                            ports: Some(interface.ports.clone()),
                            span,
                        }
                    }
                    _ => ChildScope {
                        name,
                        kind: ChildKind::DynamicLink,
                        parameter: Ty::Unknown,
                        result: Ty::Unknown,
                        result_empty: false,
                        ports: None,
                        span,
                    },
                }
            }
        },
        StateKind::Barrier(_) => ChildScope {
            name,
            kind: ChildKind::Barrier,
            parameter: Ty::empty(),
            result: Ty::Unknown,
            result_empty: false,
            ports: Some(Vec::new()),
            span,
        },
    }
}
