//! From an occurrence to the thing it names, across the files of a snapshot: definition,
//! references and rename targets. Names are resolved by lf-check (its [`FileModel`] says what
//! each use denotes); this module only turns a resolution into a file of the snapshot.

use crate::snapshot::Snapshot;
use crate::source::Source;
use lf_check::model::{Def, Fields, FileModel, Occurrence, Part, Path, Resolved, Role};
use lf_syntax::ast::TypeDeclKind;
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
        fields: Fields,
    },
    /// A Lua local of a script in the file `key`, declared at `decl`.
    Local {
        key: String,
        name: String,
        decl: Span,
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
            Symbol::Local { name, .. } => name,
            Symbol::External { machine, port } => port.as_deref().unwrap_or(machine),
        }
    }

    /// The symbol of a definition in the file `key`.
    fn local(key: &str, def: &Def, source: &str) -> Symbol {
        let key = key.to_string();
        match def.clone() {
            Def::State(path) => Symbol::State { key, path },
            Def::Port { state, name } => Symbol::Port {
                key,
                state,
                name: name.to_string(),
            },
            Def::Field {
                state,
                decl,
                fields,
            } => Symbol::Field {
                key,
                state,
                decl,
                fields,
            },
            Def::LuaLocal { decl } => Symbol::Local {
                key,
                name: source.get(decl.range()).unwrap_or("").to_string(),
                decl,
            },
        }
    }

    /// The definition a symbol of a workspace file names.
    fn def(&self) -> Option<Def> {
        Some(match self.clone() {
            Symbol::State { path, .. } => Def::State(path),
            Symbol::Port { state, name, .. } => Def::Port {
                state,
                name: name.into(),
            },
            Symbol::Field {
                state,
                decl,
                fields,
                ..
            } => Def::Field {
                state,
                decl,
                fields,
            },
            Symbol::Local { decl, .. } => Def::LuaLocal { decl },
            Symbol::External { .. } => return None,
        })
    }

    fn key(&self) -> Option<&str> {
        match self {
            Symbol::State { key, .. }
            | Symbol::Port { key, .. }
            | Symbol::Field { key, .. }
            | Symbol::Local { key, .. } => Some(key),
            Symbol::External { .. } => None,
        }
    }
}

pub struct Resolver<'a> {
    pub snapshot: &'a Snapshot,
}

impl<'a> Resolver<'a> {
    pub fn new(snapshot: &'a Snapshot) -> Resolver<'a> {
        Resolver { snapshot }
    }

    /// The symbol an occurrence in `source` names, if it resolves.
    pub fn symbol(&self, source: &Source, occurrence: &Occurrence) -> Option<Symbol> {
        if matches!(occurrence.role, Role::TypeKeyword { .. }) {
            return None; // a keyword, not a name
        }
        match &occurrence.resolved {
            Resolved::Local(def) => Some(Symbol::local(&source.key, def, &source.text)),
            Resolved::Linked { machine, part } => match self.linked(source, machine) {
                Some(target) => {
                    let key = target.key.clone();
                    let root = Path::from([machine.to_string()]);
                    Some(match part {
                        Part::Root => Symbol::State {
                            key,
                            path: root.clone(),
                        },
                        Part::Port(name) => Symbol::Port {
                            key,
                            state: root.clone(),
                            name: name.to_string(),
                        },
                        Part::Result(fields) => Symbol::Field {
                            key,
                            state: root.clone(),
                            decl: TypeDeclKind::Result,
                            fields: fields.clone(),
                        },
                        Part::Parameter(fields) => Symbol::Field {
                            key,
                            state: root,
                            decl: TypeDeclKind::Parameter,
                            fields: fields.clone(),
                        },
                    })
                    // A part the target does not declare names nothing.
                    .filter(|symbol| self.declaration(symbol).is_some())
                }
                None => match part {
                    Part::Root => Some(Symbol::External {
                        machine: machine.to_string(),
                        port: None,
                    }),
                    Part::Port(name) => Some(Symbol::External {
                        machine: machine.to_string(),
                        port: Some(name.to_string()),
                    }),
                    Part::Result(_) | Part::Parameter(_) => None,
                },
            },
            Resolved::InterfaceResult { .. } | Resolved::Unresolved => None,
        }
    }

    /// The workspace file defining the machine a static link to `machine` in `from` names.
    pub fn linked(&self, from: &Source, machine: &str) -> Option<&'a Arc<Source>> {
        // Link resolution is the checker's, recorded on the snapshot's copy of this file
        // (completion passes a re-parsed copy of it).
        let from = self
            .snapshot
            .get(&from.key)
            .map(Arc::as_ref)
            .unwrap_or(from);
        self.snapshot.machine(machine, Some(from))
    }

    pub fn source(&self, key: &str) -> Option<&Arc<Source>> {
        self.snapshot.get(key)
    }

    /// The model of the file holding a workspace symbol.
    pub fn model_of(&self, symbol: &Symbol) -> Option<(&Arc<Source>, &FileModel)> {
        let source = self.source(symbol.key()?)?;
        Some((source, source.model()))
    }

    /// Where a symbol is declared: its file and the name's span.
    pub fn declaration(&self, symbol: &Symbol) -> Option<(Arc<Source>, Span)> {
        let (source, model) = self.model_of(symbol)?;
        let span = model.declaration(&symbol.def()?)?;
        Some((source.clone(), span))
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
            let spans: Vec<Span> = source
                .model()
                .occurrences()
                .iter()
                .filter(|o| source.text.get(o.span.range()) == Some(name))
                .filter(|o| self.symbol(source, o).as_ref() == Some(symbol))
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
    /// inside the `resultType` of the interface type x's target has (in this same file). Such a
    /// field is not a symbol of its own, so it has a definition but no references or rename.
    pub fn interface_result_field(&self, source: &Source, offset: u32) -> Option<Span> {
        match source.model().at(offset)?.resolved {
            Resolved::InterfaceResult { span } => Some(span),
            _ => None,
        }
    }

    /// The symbol named at `offset` of `source`, if any.
    pub fn symbol_at(&self, source: &Source, offset: u32) -> Option<Symbol> {
        self.symbol(source, source.model().at(offset)?)
    }
}
