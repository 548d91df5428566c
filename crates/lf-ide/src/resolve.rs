//! From an occurrence to the thing it names, across the files of a snapshot: definition,
//! references and rename targets. Still navigation only: a name that does not resolve is left
//! for the checker to report.

use crate::index::{self, Occurrence, Path, Role};
use crate::snapshot::Snapshot;
use crate::source::Source;
use lf_syntax::ast::{self, StateKind, TypeDeclKind};
use lf_syntax::Span;
use std::sync::Arc;

/// What a name denotes, independent of where it is written.
#[derive(Clone, PartialEq, Eq, Debug)]
pub enum Symbol {
    State {
        key: String,
        path: Path,
    },
    Port {
        key: String,
        state: Path,
        name: String,
    },
    /// A field of a type declaration; with no `fields`, the declaration itself (its keyword is
    /// where it is declared; it has no name to find references of or to rename).
    Field {
        key: String,
        state: Path,
        decl: TypeDeclKind,
        fields: Vec<String>,
    },
    /// A machine that is not a workspace file (a library, or not found), and one of its ports.
    External {
        machine: String,
        port: Option<String>,
    },
}

impl Symbol {
    pub fn is_in_workspace(&self) -> bool {
        !matches!(self, Symbol::External { .. })
    }

    /// The name a rename replaces.
    pub fn name(&self) -> &str {
        match self {
            Symbol::State { path, .. } => path.last().map(String::as_str).unwrap_or(""),
            Symbol::Port { name, .. } => name,
            Symbol::Field { fields, .. } => fields.last().map(String::as_str).unwrap_or(""),
            Symbol::External { machine, port } => port.as_deref().unwrap_or(machine),
        }
    }
}

/// Where the value of `child("x").result` gets its type (spec §4.2: x's resultType; a link's:
/// the target's; a dynamic link's: its interface's).
pub enum ChildResult<'x> {
    Declared {
        /// The file and state whose `resultType` it is; `None` for a dynamic link, whose type
        /// is the `resultType` inside an interface type.
        owner: Option<(&'x Source, Path)>,
        /// The declared type; `None` when there is no `resultType` (the empty struct).
        ty: Option<&'x ast::Type>,
        /// Whose result it is, for hovers (Markdown).
        of: String,
    },
    /// x links a machine on the library path (compiled JSON: a type, no source to go to).
    Library {
        machine: &'x crate::snapshot::LibraryMachine,
    },
    /// x links a machine that is not found.
    External { machine: String },
}

pub struct Resolver<'a> {
    pub snapshot: &'a Snapshot,
}

impl<'a> Resolver<'a> {
    pub fn new(snapshot: &'a Snapshot) -> Resolver<'a> {
        Resolver { snapshot }
    }

    /// The symbol an occurrence in `source` names, if it resolves.
    pub fn symbol(&self, source: &Source, role: &Role) -> Option<Symbol> {
        let file = &source.parse().file;
        let key = source.key.clone();
        match role {
            Role::StateDecl(path) => Some(Symbol::State {
                key,
                path: path.clone(),
            }),
            Role::StateRef { parent, name, .. } => {
                let mut path = parent.clone()?;
                path.push(name.clone());
                index::state_at(file, &path)?;
                Some(Symbol::State { key, path })
            }
            Role::PortDecl { state, name } => Some(Symbol::Port {
                key,
                state: state.clone(),
                name: name.clone(),
            }),
            Role::PortRef {
                parent,
                child,
                name,
            } => {
                let mut path = parent.clone()?;
                path.push(child.clone());
                let state = index::state_at(file, &path)?;
                match &state.kind {
                    StateKind::Inline(_) => {
                        state.ports().iter().find(|p| &p.name.text == name)?;
                        Some(Symbol::Port {
                            key,
                            state: path,
                            name: name.clone(),
                        })
                    }
                    StateKind::Link(link) => match &link.target {
                        ast::LinkTarget::Static(target) => {
                            self.machine_port(&target.text, name, source)
                        }
                        ast::LinkTarget::Dynamic(_) => None,
                    },
                    StateKind::Barrier(_) => None,
                }
            }
            Role::LinkPort { machine, name, .. } => {
                self.machine_port(machine.as_deref()?, name, source)
            }
            Role::LinkTarget { machine, .. } => {
                match self.snapshot.machine(machine, Some(source)) {
                    Some(target) => Some(Symbol::State {
                        key: target.key.clone(),
                        path: vec![machine.clone()],
                    }),
                    None => Some(Symbol::External {
                        machine: machine.clone(),
                        port: None,
                    }),
                }
            }
            Role::Member {
                scope,
                decl,
                fields,
            } => {
                let scope = scope.clone()?;
                let state = index::state_at(file, &scope)?;
                let declared = state.type_decl(*decl)?;
                index::field_in(&declared.ty, fields)?;
                Some(Symbol::Field {
                    key,
                    state: scope,
                    decl: *decl,
                    fields: fields.clone(),
                })
            }
            Role::ChildResult {
                parent,
                child,
                fields,
            } => {
                let ChildResult::Declared {
                    owner: Some((owner, state)),
                    ty: Some(ty),
                    ..
                } = self.child_result(source, parent.as_ref()?, child)?
                else {
                    return None;
                };
                // `child("x").result` itself names x's `resultType`.
                if !fields.is_empty() {
                    index::field_in(ty, fields)?;
                }
                Some(Symbol::Field {
                    key: owner.key.clone(),
                    state,
                    decl: TypeDeclKind::Result,
                    fields: fields.clone(),
                })
            }
            Role::FieldDecl {
                state,
                decl,
                fields,
            } => Some(Symbol::Field {
                key,
                state: state.clone(),
                decl: *decl,
                fields: fields.clone(),
            }),
            Role::TypeKeyword { .. } | Role::Builtin(_) => None,
        }
    }

    /// The result of child `child` of the state at `parent` in `here`; `None` for a name that
    /// is not a child, a barrier (which has no result) or an unresolvable dynamic target.
    pub fn child_result<'x>(
        &'x self,
        here: &'x Source,
        parent: &[String],
        child: &str,
    ) -> Option<ChildResult<'x>> {
        let file = &here.parse().file;
        let mut path = parent.to_vec();
        path.push(child.to_string());
        let state = index::state_at(file, &path)?;
        match &state.kind {
            StateKind::Inline(_) => Some(ChildResult::Declared {
                ty: state.type_decl(TypeDeclKind::Result).map(|d| &d.ty),
                of: format!("`{}`", path.join(".")),
                owner: Some((here, path)),
            }),
            StateKind::Link(link) => match &link.target {
                ast::LinkTarget::Static(target) => {
                    // Link resolution is the checker's, recorded on the snapshot's copy of this
                    // file (completion passes a re-parsed copy of it).
                    let from = self
                        .snapshot
                        .get(&here.key)
                        .map(Arc::as_ref)
                        .unwrap_or(here);
                    let Some(machine) = self.snapshot.machine(&target.text, Some(from)) else {
                        if let Some(machine) = self.snapshot.library_machine(&target.text, from) {
                            return Some(ChildResult::Library { machine });
                        }
                        return Some(ChildResult::External {
                            machine: target.text.clone(),
                        });
                    };
                    let root = machine.parse().file.root.as_ref()?;
                    Some(ChildResult::Declared {
                        ty: root.type_decl(TypeDeclKind::Result).map(|d| &d.ty),
                        of: format!("`{}` (linked by `{child}`)", root.name.text),
                        owner: Some((machine.as_ref(), vec![root.name.text.clone()])),
                    })
                }
                ast::LinkTarget::Dynamic(expr) => {
                    let (decl, fields) = index::member_chain(expr)?;
                    let scope = index::state_at(file, parent)?;
                    let declared = scope.type_decl(decl)?;
                    let field = index::field_in(&declared.ty, &fields)?;
                    let ast::TypeKind::Interface(members) = &field.ty.kind else {
                        return None;
                    };
                    let ty = members.iter().find_map(|m| match m {
                        ast::Member::TypeDecl(d) if d.kind == TypeDeclKind::Result => Some(&d.ty),
                        _ => None,
                    });
                    Some(ChildResult::Declared {
                        owner: None,
                        ty,
                        of: format!(
                            "the interface of `{}` (dynamic link `{child}`)",
                            here.text.get(expr.span.range()).unwrap_or("")
                        ),
                    })
                }
            },
            StateKind::Barrier(_) => None,
        }
    }

    fn machine_port(&self, machine: &str, port: &str, from: &Source) -> Option<Symbol> {
        match self.snapshot.machine(machine, Some(from)) {
            Some(target) => {
                let root = target.parse().file.root.as_ref()?;
                root.ports().iter().find(|p| p.name.text == port)?;
                Some(Symbol::Port {
                    key: target.key.clone(),
                    state: vec![machine.to_string()],
                    name: port.to_string(),
                })
            }
            None => Some(Symbol::External {
                machine: machine.to_string(),
                port: Some(port.to_string()),
            }),
        }
    }

    pub fn source(&self, key: &str) -> Option<&Arc<Source>> {
        self.snapshot.get(key)
    }

    /// Where a symbol is declared: its file and the name's span.
    pub fn declaration(&self, symbol: &Symbol) -> Option<(Arc<Source>, Span)> {
        match symbol {
            Symbol::State { key, path } => {
                let source = self.source(key)?;
                let state = index::state_at(&source.parse().file, path)?;
                Some((source.clone(), state.name.span))
            }
            Symbol::Port { key, state, name } => {
                let source = self.source(key)?;
                let state = index::state_at(&source.parse().file, state)?;
                let port = state.ports().into_iter().find(|p| &p.name.text == name)?;
                Some((source.clone(), port.name.span))
            }
            Symbol::Field {
                key,
                state,
                decl,
                fields,
            } => {
                let source = self.source(key)?;
                let state = index::state_at(&source.parse().file, state)?;
                let declared = state.type_decl(*decl)?;
                if fields.is_empty() {
                    return Some((source.clone(), declared.keyword));
                }
                let field = index::field_in(&declared.ty, fields)?;
                Some((source.clone(), field.name.span))
            }
            Symbol::External { .. } => None,
        }
    }

    /// Every occurrence of `symbol` in the snapshot, declaration included, by file.
    pub fn references(&self, symbol: &Symbol) -> Vec<(Arc<Source>, Vec<Span>)> {
        let mut out = Vec::new();
        let name = symbol.name();
        if name.is_empty() {
            return out;
        }
        for source in &self.snapshot.files {
            // Cheap filter: the name must appear in the text at all.
            if !source.text.contains(name) {
                continue;
            }
            let index = source.index();
            let spans: Vec<Span> = index
                .occurrences
                .iter()
                .filter(|o| occurrence_name(source, o) == name)
                .filter(|o| self.symbol(source, &o.role).as_ref() == Some(symbol))
                .map(|o| o.span)
                .collect();
            if !spans.is_empty() {
                out.push((source.clone(), spans));
            }
        }
        out
    }

    /// Every use of `symbol` with whether it is the declaration, file by file.
    pub fn uses(&self, symbol: &Symbol) -> Vec<(Arc<Source>, Span, bool)> {
        let declaration = self.declaration(symbol);
        let is_declaration = |file: &Source, span: Span| {
            declaration
                .as_ref()
                .is_some_and(|(d, s)| d.key == file.key && *s == span)
        };
        let mut out = Vec::new();
        for (file, spans) in self.references(symbol) {
            for span in spans {
                let declared = is_declaration(&file, span);
                out.push((file.clone(), span, declared));
            }
        }
        out
    }

    /// Where `child("x").result.f` at `offset` is declared when x is a dynamic link: the field
    /// inside the `resultType` of the interface type x's target has (in this same file; the
    /// word `result`: that type). Such a field is not a symbol of its own, so it has a
    /// definition but no references or rename.
    pub fn interface_result_field(&self, source: &Source, offset: u32) -> Option<Span> {
        let Role::ChildResult {
            parent,
            child,
            fields,
        } = &source.index().at(offset)?.role
        else {
            return None;
        };
        let ChildResult::Declared {
            owner: None,
            ty: Some(ty),
            ..
        } = self.child_result(source, parent.as_ref()?, child)?
        else {
            return None;
        };
        match fields.is_empty() {
            true => Some(ty.span),
            false => Some(index::field_in(ty, fields)?.name.span),
        }
    }

    /// The symbol named at `offset` of `source`, if any.
    pub fn symbol_at(&self, source: &Source, offset: u32) -> Option<Symbol> {
        self.symbol(source, &source.index().at(offset)?.role)
    }
}

fn occurrence_name<'s>(source: &'s Source, occurrence: &Occurrence) -> &'s str {
    source.text.get(occurrence.span.range()).unwrap_or("")
}
