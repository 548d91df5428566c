//! The semantic model of one file, built with its analysis: every definition and every use of a
//! name (states, children, ports, type fields, link targets, built-ins) with what it resolves
//! to, the static type of member paths, and the scope of every inline state. The type rules
//! read their scopes from here and the editor features (lf-ide) answer from it, so a name is
//! resolved once, by one resolver.
//!
//! A use of a name is an [`Occurrence`]: what is written ([`Role`]) and what it denotes
//! ([`Resolved`]). Uses inside Lua scripts (issue 4/5) will be more roles of the same list.

use crate::analysis::LinkTarget;
use crate::interface::{MachineInterface, Machines, Origin};
use crate::lua::sema::{self, LocalInfo, LuaUse};
use crate::services::{self, Catalog, Kind};
use crate::ty::Ty;
use crate::types::scope::{state_scope, Scope};
use lf_syntax::ast::{self, Element, ExprKind, LinkItem, State, StateKind, TypeDeclKind};
use lf_syntax::{Diagnostic, Parse, Span};
use std::collections::HashMap;
use std::sync::{Arc, OnceLock};

/// A state's position in its file: the names from the root to it, root included. Shared: each
/// occurrence inside a state holds its state's path, so holding one is a reference count, not a
/// copy of its names (the model is rebuilt on every keystroke).
pub type Path = Arc<[String]>;

/// The fields from a declaration's root to a member (`parameter.a.b`: `[a, b]`), shared by an
/// occurrence's role and what it resolves to.
pub type Fields = Arc<[String]>;

/// What is written at an occurrence (independent of whether it resolves).
#[derive(Clone, PartialEq, Eq, Debug)]
pub enum Role {
    /// A state's name where it is declared.
    StateDecl(Path),
    /// `-> x`, a barrier's `-> x` or `child("x")`: the child `name` of `parent` (`None`: the
    /// root, which has no siblings).
    StateRef {
        parent: Option<Path>,
        name: Box<str>,
        via: Via,
    },
    /// `port p …` in an inline state or the root.
    PortDecl { state: Path, name: Box<str> },
    /// `port p` in a link body: port p of the machine the link names.
    LinkPort {
        link: Path,
        machine: Option<Box<str>>,
        name: Box<str>,
    },
    /// `.port("p")` on `child("x")`, seen from `parent`.
    PortRef {
        parent: Option<Path>,
        child: Box<str>,
        name: Box<str>,
    },
    /// The static target of `x <- target`.
    LinkTarget { link: Path, machine: Box<str> },
    /// `parameter.a.b` / `result.a` / `variable.a` in the scope of `scope`; `fields` runs from
    /// the first member to this one.
    Member {
        scope: Option<Path>,
        decl: TypeDeclKind,
        fields: Fields,
    },
    /// `child("x").result` (`fields` empty: the word `result`) and `child("x").result.a.b`,
    /// seen from `parent`; `fields` runs from the first member after `result` to this one.
    ChildResult {
        parent: Option<Path>,
        child: Box<str>,
        fields: Fields,
    },
    /// A field name in a type declaration of `state`; `fields` is the path through nested
    /// structs.
    FieldDecl {
        state: Path,
        decl: TypeDeclKind,
        fields: Fields,
    },
    /// The keyword of a type declaration (`parameterType` …) of `state`.
    TypeKeyword { state: Path, decl: TypeDeclKind },
    /// A known name: `child`, `service`, `parameter`, `port`, `setResult` …
    Builtin(&'static str),
    /// A field name in the `where` value of `state`: it gives the field `fields` of the
    /// state's parameterType.
    WhereField { state: Path, fields: Fields },
    /// A Lua local in a script: its declaration (resolved to itself) or a use.
    LuaLocal { name: Box<str> },
    /// A Lua global that is not the robot's: a standard name (`string.format` at `format`,
    /// `name` is the dotted path) or one that scripts set.
    LuaGlobal { name: Box<str> },
    /// The name inside `service("s")` (in a script).
    Service { name: Box<str> },
    /// The name inside `service("s").operation("o")` / `.event("e")` (in a script); its
    /// descriptor, when known, is [`FileModel::services`]' `described(service, kind, name)`.
    ServiceItem {
        service: Box<str>,
        kind: Kind,
        name: Box<str>,
    },
    /// A member after an operation (`.status`, `.result.x`, `.error`, `.call`) or an event's
    /// value (`.x`); `fields` from the first member to this one.
    ServiceField {
        service: Box<str>,
        kind: Kind,
        name: Box<str>,
        fields: Box<[String]>,
    },
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Via {
    Target,
    Barrier,
    Child,
}

/// A definition in a file: what a declaration declares and a local use names.
#[derive(Clone, PartialEq, Eq, Debug)]
pub enum Def {
    State(Path),
    Port {
        state: Path,
        name: Box<str>,
    },
    /// A field of a type declaration; with no `fields`, the declaration itself (declared at its
    /// keyword).
    Field {
        state: Path,
        decl: TypeDeclKind,
        fields: Fields,
    },
    /// A Lua local, declared at `decl` (a span of this file: each local's is unique).
    LuaLocal {
        decl: Span,
    },
}

/// What an occurrence denotes.
#[derive(Clone, PartialEq, Eq, Debug)]
pub enum Resolved {
    /// A definition of this file.
    Local(Def),
    /// A part of the machine a static link names (where the machine is: [`FileModel::link`]).
    Linked { machine: Box<str>, part: Part },
    /// `child("x").result…` where x is a dynamic link: the `resultType` (field) inside the
    /// interface type of x's target, declared at `span` in this file. Not a definition of its
    /// own: it has a declaration but no references.
    InterfaceResult { span: Span },
    /// A built-in name, or nothing known.
    Unresolved,
}

/// The part of a linked machine a use names.
#[derive(Clone, PartialEq, Eq, Debug)]
pub enum Part {
    /// The machine (its root state).
    Root,
    Port(Box<str>),
    /// Its `resultType` (`fields` empty) or a field of it.
    Result(Fields),
    /// A field of its `parameterType` (given by a `where` value).
    Parameter(Fields),
}

#[derive(Clone, PartialEq, Eq, Debug)]
pub struct Occurrence {
    /// The name itself; inside a string literal, without the quotes.
    pub span: Span,
    pub role: Role,
    pub resolved: Resolved,
}

/// One state of the file, in source order (a parent before its children).
#[derive(Clone, Debug)]
pub struct StateInfo {
    pub path: Path,
    /// The whole state, `where` clause included.
    pub span: Span,
    pub name: Span,
    /// Where its `where` keyword starts: from there on, the parent's scope applies.
    pub where_start: Option<u32>,
    /// The scope of its conditions (and of its children's `where` values); inline states only.
    /// Shared with the Lua facts cache, which keys each script's facts by its state's scope.
    pub scope: Option<Arc<Scope>>,
}

/// One `entry`/`exit`/`action` script block of a state, as the Lua analysis saw it.
#[derive(Clone, Debug)]
pub struct ScriptInfo {
    /// Between `@{` and `}@`.
    pub content: Span,
    /// The state whose script it is.
    pub state: Path,
    pub locals: Vec<LocalInfo>,
    /// Whether full_moon parsed it without errors.
    pub parsed: bool,
    /// What the analysis found, at base 0 (shared with the process's cache).
    facts: Arc<sema::ScriptFacts>,
}

/// The semantic model of one file.
#[derive(Clone, Debug, Default)]
pub struct FileModel {
    /// The script blocks, in source order.
    scripts: Vec<ScriptInfo>,
    /// LF31xx: what the scripts' Lua means (spec §4.5.4: warnings at most).
    lua_diagnostics: Vec<Diagnostic>,
    /// Sorted by position. Built on first use in a deferred model.
    occurrences: OnceLock<Vec<Occurrence>>,
    /// The occurrences the name rules check, always built: `-> x`, a barrier's targets,
    /// `child("x")`, `.port("p")` and a link body's ports. Sorted by position.
    references: Vec<Occurrence>,
    /// What building the occurrences on first use needs ([`FileModel::build_deferred`]).
    deferred: Option<Arc<Deferred>>,
    /// Sorted by the start of the state's name (which is source order).
    states: Vec<StateInfo>,
    /// How each static link target resolved (§4.4), as the analysis found it.
    links: Vec<(String, LinkTarget)>,
    /// What the file's bundle knows of services, when the model was built with it.
    services: Option<Arc<Catalog>>,
}

/// The file and the machines its links reached, kept for the occurrences of a deferred model.
#[derive(Debug)]
struct Deferred {
    parse: Arc<Parse>,
    text: Arc<str>,
    machines: ResolvedLinks,
}

/// Who a model is built for.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Audience {
    /// An editor: every occurrence, and script facts shared through the process's cache (the
    /// next keystroke builds the model again).
    Editor,
    /// A one-shot check: only what the rules read (the states' scopes and the scripts'
    /// findings). No occurrences, and no cache: each script is seen once.
    Check,
}

/// No machine is known: a model built before any analysis, or for a file on its own.
pub struct NoMachines;

/// The link resolutions of an earlier analysis ([`FileModel::resolved_links`]).
#[derive(Clone, Debug, Default)]
pub struct ResolvedLinks {
    interfaces: HashMap<String, MachineInterface>,
    pub links: Vec<(String, LinkTarget)>,
    services: Option<Arc<Catalog>>,
}

impl Machines for ResolvedLinks {
    fn interface(&self, target: &str) -> Option<&MachineInterface> {
        self.interfaces.get(target)
    }

    fn services(&self) -> Option<&Arc<Catalog>> {
        self.services.as_ref()
    }
}

impl Machines for NoMachines {
    fn interface(&self, _target: &str) -> Option<&MachineInterface> {
        None
    }
}

impl FileModel {
    /// Walks `file` once; link targets resolve through `machines` and, for navigation,
    /// `links` (target name → where the analysis found it).
    pub fn build(
        file: &ast::File,
        source: &str,
        machines: &dyn Machines,
        links: Vec<(String, LinkTarget)>,
    ) -> FileModel {
        FileModel::build_for(file, source, machines, links, Audience::Editor)
    }

    /// [`FileModel::build`] for `audience`.
    pub fn build_for(
        file: &ast::File,
        source: &str,
        machines: &dyn Machines,
        links: Vec<(String, LinkTarget)>,
        audience: Audience,
    ) -> FileModel {
        let editor = audience == Audience::Editor;
        let walk = Walk {
            all: editor,
            references: true,
            cache_scripts: editor,
        };
        FileModel::walk(file, source, machines, links, walk, None).0
    }

    /// The model of an analysed file that an editor holds: the scopes and the scripts'
    /// findings now, which the checks need, and the occurrences, which only requests read
    /// and which are most of the work, on first use ([`FileModel::occurrences`]). So an edit's
    /// diagnostics do not wait for them.
    pub fn build_deferred(
        parse: Arc<Parse>,
        text: Arc<str>,
        machines: &dyn Machines,
        links: Vec<(String, LinkTarget)>,
    ) -> FileModel {
        let walk = Walk {
            all: false,
            references: true,
            cache_scripts: true,
        };
        let (mut model, linked) = FileModel::walk(&parse.file, &text, machines, links, walk, None);
        let interfaces = linked
            .into_iter()
            .filter_map(|name| Some((name.clone(), machines.interface(&name)?.clone())))
            .collect();
        model.occurrences = OnceLock::new();
        model.deferred = Some(Arc::new(Deferred {
            parse,
            text,
            machines: ResolvedLinks {
                interfaces,
                links: Vec::new(),
                services: machines.services().cloned(),
            },
        }));
        model
    }

    /// One walk over `file`; also returns the machines its static links name. With a `prior`
    /// model of the same text, its states' scopes and its scripts' facts are taken, not made
    /// again (the states and scripts of the result are then empty).
    fn walk(
        file: &ast::File,
        source: &str,
        machines: &dyn Machines,
        links: Vec<(String, LinkTarget)>,
        walk: Walk,
        prior: Option<&FileModel>,
    ) -> (FileModel, Vec<String>) {
        let mut builder = Builder {
            walk,
            prior,
            next_state: 0,
            next_script: 0,
            source,
            machines,
            occurrences: Vec::new(),
            references: Vec::new(),
            states: Vec::new(),
            scripts: Vec::new(),
            lua: LuaFile::default(),
            linked: Vec::new(),
        };
        if let Some(root) = &file.root {
            builder.state(root, Path::from([root.name.text.clone()]), None);
        }
        let occurrences = sort_by_position(builder.occurrences);
        let references = sort_by_position(builder.references);
        let mut lua_diagnostics = builder.lua.diagnostics;
        let mut given: HashMap<&Path, Vec<(TypeDeclKind, String)>> = HashMap::new();
        for (state, field) in &builder.lua.given {
            given.entry(state).or_default().push(field.clone());
        }
        for (state, missing) in &builder.lua.missing {
            let fields = given.get(state).map(Vec::as_slice).unwrap_or_default();
            lua_diagnostics.extend(missing.diagnostic(fields));
        }
        lua_diagnostics.extend(sema::undefined_globals(
            &builder.lua.global_reads,
            &builder.lua.global_writes,
        ));
        let model = FileModel {
            occurrences: OnceLock::from(occurrences),
            references,
            deferred: None,
            states: lf_syntax::sizing::exact(builder.states),
            links,
            scripts: lf_syntax::sizing::exact(builder.scripts),
            lua_diagnostics,
            services: machines.services().cloned(),
        };
        (model, builder.linked)
    }

    /// What the file's bundle knows of services (descriptors, worlds); `None` when the model
    /// was built without a workspace.
    pub fn services(&self) -> Option<&Catalog> {
        self.services.as_deref()
    }

    /// What this analysis resolved its links to: the interfaces of the machines its static
    /// links reached, and where each target was found. An editor builds the model of a
    /// just-edited text with these until the new text is analysed, so links keep resolving
    /// as they did a keystroke ago.
    pub fn resolved_links(&self) -> ResolvedLinks {
        // Hash lookups: a generated machine can link thousands of children.
        let found: HashMap<&str, &LinkTarget> = self
            .links
            .iter()
            .map(|(name, target)| (name.as_str(), target))
            .collect();
        let mut interfaces: HashMap<String, MachineInterface> = HashMap::new();
        for scope in self
            .states
            .iter()
            .filter_map(|state| state.scope.as_deref())
        {
            for child in &scope.children {
                let crate::types::ChildKind::Link(target) = &child.kind else {
                    continue;
                };
                let (Some(ports), Some(found)) = (&child.ports, found.get(target.as_str())) else {
                    continue;
                };
                if interfaces.contains_key(target) {
                    continue;
                }
                let origin = match found {
                    LinkTarget::File { path, .. } => Origin::Source {
                        path: path.clone(),
                        bundle: None,
                    },
                    LinkTarget::Library { path, bundle } => Origin::Library {
                        path: path.clone(),
                        bundle: bundle.clone(),
                    },
                    LinkTarget::Unresolved => continue,
                };
                let interface = MachineInterface {
                    name: target.clone(),
                    ports: ports.clone(),
                    parameter: child.parameter.clone(),
                    result: child.result.clone(),
                    origin,
                };
                interfaces.insert(target.clone(), interface);
            }
        }
        ResolvedLinks {
            interfaces,
            links: self.links.clone(),
            services: self.services.clone(),
        }
    }

    /// What a static link to `target` reached, as a child's scope (ports and types), if a link
    /// of this file names it and it resolved.
    pub fn linked(&self, target: &str) -> Option<&crate::types::ChildScope> {
        self.states
            .iter()
            .filter_map(|state| state.scope.as_deref())
            .flat_map(|scope| &scope.children)
            .find(|child| {
                child.ports.is_some()
                    && matches!(&child.kind, crate::types::ChildKind::Link(name) if name == target)
            })
    }

    /// Every use and declaration of a name, by position (in a deferred model, built by the
    /// first call; other callers wait for it).
    pub fn occurrences(&self) -> &[Occurrence] {
        self.occurrences.get_or_init(|| match &self.deferred {
            Some(d) => {
                let walk = Walk {
                    all: true,
                    references: false,
                    cache_scripts: true,
                };
                let file = &d.parse.file;
                let (full, _) =
                    FileModel::walk(file, &d.text, &d.machines, Vec::new(), walk, Some(self));
                full.occurrences.into_inner().unwrap_or_default()
            }
            None => Vec::new(),
        })
    }

    /// The script blocks of the file, in source order.
    pub fn scripts(&self) -> &[ScriptInfo] {
        &self.scripts
    }

    /// The script block whose content holds `offset` (its ends included).
    pub fn script_at(&self, offset: u32) -> Option<&ScriptInfo> {
        let index = self.scripts.partition_point(|s| s.content.end < offset);
        self.scripts
            .get(index)
            .filter(|s| s.content.start <= offset && offset <= s.content.end)
    }

    /// The LF31xx diagnostics of the scripts (severities not yet configured).
    pub fn lua_diagnostics(&self) -> &[Diagnostic] {
        &self.lua_diagnostics
    }

    pub fn states(&self) -> &[StateInfo] {
        &self.states
    }

    /// What the reference written at exactly `span` resolves to (`-> x`, a barrier's target,
    /// the name in `child("x")` or `.port("p")`, a link body's port); `None` if there is none.
    /// The name rules ask this instead of resolving names again.
    pub fn resolution(&self, span: Span) -> Option<&Resolved> {
        let key = (span.start, span.end);
        let index = self
            .references
            .partition_point(|o| (o.span.start, o.span.end) < key);
        self.references
            .get(index)
            .filter(|o| o.span == span)
            .map(|o| &o.resolved)
    }

    /// The occurrence under a cursor at `offset` (a cursor right after a name counts).
    pub fn at(&self, offset: u32) -> Option<&Occurrence> {
        let occurrences = self.occurrences();
        let first = occurrences.partition_point(|o| o.span.end < offset);
        let mut best: Option<&Occurrence> = None;
        for occurrence in &occurrences[first..] {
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

    /// Where the analysis found the machine a static link to `machine` names; `None` before
    /// the file was analysed.
    pub fn link(&self, machine: &str) -> Option<&LinkTarget> {
        self.links
            .iter()
            .find(|(name, _)| name == machine)
            .map(|(_, target)| target)
    }

    /// Whether link resolutions are known (the model was built by the analysis).
    pub fn has_links(&self) -> bool {
        !self.links.is_empty()
    }

    /// The state at `path`.
    pub fn state(&self, path: &[String]) -> Option<&StateInfo> {
        self.states.iter().find(|s| *s.path == *path)
    }

    /// The state whose name starts at `name_start` (each state's is unique).
    pub fn state_named_at(&self, name_start: u32) -> Option<&StateInfo> {
        let index = self
            .states
            .binary_search_by_key(&name_start, |s| s.name.start)
            .ok()?;
        self.states.get(index)
    }

    /// The scope of the conditions of the state at `path`.
    pub fn scope(&self, path: &[String]) -> Option<&Scope> {
        self.state(path)?.scope.as_deref()
    }

    /// The innermost state containing `offset` (a cursor right after a closing `}` belongs to
    /// the parent).
    pub fn state_containing(&self, offset: u32) -> Option<&StateInfo> {
        let mut found: Option<&StateInfo> = None;
        for state in &self.states {
            if state.name.start > offset {
                break;
            }
            let inside = state.span.touches(offset)
                && (state.span.end != offset || state.span.is_empty() || found.is_none());
            if inside {
                found = Some(state);
            }
        }
        found
    }

    /// The path of the state whose scope applies at `offset`: the state whose conditions hold
    /// it, or the parent of the state whose `where` holds it.
    /// A link's target and body are in the parent's scope too.
    pub fn scope_path_at(&self, offset: u32) -> Option<&[String]> {
        let state = self.state_containing(offset)?;
        let in_where = state.where_start.is_some_and(|start| offset >= start);
        if in_where || state.scope.is_none() {
            let parent = &state.path[..state.path.len() - 1];
            return (!parent.is_empty()).then_some(parent);
        }
        Some(&state.path)
    }

    /// The scope at `offset` (see [`FileModel::scope_path_at`]).
    pub fn scope_at(&self, offset: u32) -> Option<&Scope> {
        self.scope(self.scope_path_at(offset)?)
    }

    /// The static type of a member path (`parameter.a`, `child("x").result.b`) or of a
    /// declared field, when known: read from the scope it was resolved in, not kept per use.
    pub fn ty(&self, occurrence: &Occurrence) -> Option<&Ty> {
        match &occurrence.role {
            Role::Member {
                scope: Some(scope),
                decl,
                fields,
            } => self.scope(scope)?.declared(*decl).field_path(fields),
            Role::ChildResult {
                parent: Some(parent),
                child,
                fields,
            } => self.scope(parent)?.child(child)?.result.field_path(fields),
            Role::FieldDecl {
                state,
                decl,
                fields,
            } => self.scope(state)?.declared(*decl).field_path(fields),
            _ => None,
        }
    }

    /// The occurrence declaring a definition of this file (the name, or a declaration's
    /// keyword); a field's type is [`FileModel::ty`].
    pub fn declared(&self, def: &Def) -> Option<&Occurrence> {
        self.occurrences().iter().find(|o| {
            matches!(
                o.role,
                Role::StateDecl(_)
                    | Role::PortDecl { .. }
                    | Role::FieldDecl { .. }
                    | Role::TypeKeyword { .. }
            ) && matches!(&o.resolved, Resolved::Local(d) if d == def)
                || matches!((&o.role, def), (Role::LuaLocal { .. }, Def::LuaLocal { decl }) if *decl == o.span)
        })
    }

    /// Where a definition of this file is declared.
    pub fn declaration(&self, def: &Def) -> Option<Span> {
        self.declared(def).map(|o| o.span)
    }
}

/// One inline state or link being walked: its path, and its children by name with theirs.
struct Frame<'a> {
    path: Path,
    state: &'a State,
    children: HashMap<&'a str, (&'a State, Path)>,
    /// The index of its [`StateInfo`], whose scope is set when the state is entered.
    info: usize,
}

impl Frame<'_> {
    /// The path of the child `name`, if the state has one.
    fn child_path(&self, name: &str) -> Option<Path> {
        self.children.get(name).map(|(_, path)| path.clone())
    }
}

/// What one walk records.
#[derive(Clone, Copy)]
struct Walk {
    /// Every occurrence; the walks that find only other ones than references return at once
    /// otherwise.
    all: bool,
    /// The references the name rules check ([`FileModel::resolution`]).
    references: bool,
    /// Whether script facts come from (and go into) the process's cache.
    cache_scripts: bool,
}

struct Builder<'a> {
    walk: Walk,
    /// A model of the same text whose states and scripts are reused ([`FileModel::walk`]).
    prior: Option<&'a FileModel>,
    /// The index of the next state and script in walk order (which is source order).
    next_state: usize,
    next_script: usize,
    source: &'a str,
    machines: &'a dyn Machines,
    occurrences: Vec<Occurrence>,
    references: Vec<Occurrence>,
    states: Vec<StateInfo>,
    scripts: Vec<ScriptInfo>,
    lua: LuaFile,
    /// The machines static links name.
    linked: Vec<String>,
}

/// What the scripts of a file found, gathered for the checks that need the whole file.
#[derive(Default)]
struct LuaFile {
    diagnostics: Vec<Diagnostic>,
    global_reads: Vec<(Span, String)>,
    global_writes: Vec<String>,
    /// Per state: the top-level fields its `setResult{…}`/`setVariable{…}` literals give, and
    /// the literals that lack some.
    given: Vec<(Path, (TypeDeclKind, String))>,
    missing: Vec<(Path, sema::Missing)>,
}

impl<'a> Builder<'a> {
    fn push(&mut self, span: Span, role: Role, resolved: Resolved) {
        let reference = matches!(
            role,
            Role::StateRef { .. } | Role::PortRef { .. } | Role::LinkPort { .. }
        );
        let occurrence = Occurrence {
            span,
            role,
            resolved,
        };
        match (self.walk.all, reference && self.walk.references) {
            (true, true) => {
                self.references.push(occurrence.clone());
                self.occurrences.push(occurrence);
            }
            (true, false) => self.occurrences.push(occurrence),
            (false, true) => self.references.push(occurrence),
            (false, false) => {}
        }
    }

    fn shared_scope(&self, frame: &Frame) -> Option<&Arc<Scope>> {
        let states = self
            .prior
            .map_or(&self.states[..], |prior| &prior.states[..]);
        states.get(frame.info)?.scope.as_ref()
    }

    fn state(&mut self, state: &'a State, path: Path, parent: Option<&Frame<'a>>) {
        let info = self.next_state;
        self.next_state += 1;
        if self.prior.is_none() {
            let scope = state
                .body()
                .map(|_| Arc::new(state_scope(state, self.source, self.machines)));
            self.states.push(StateInfo {
                path: path.clone(),
                span: state.span,
                name: state.name.span,
                where_start: state.where_clause.as_ref().map(|w| w.keyword.start),
                scope,
            });
        }
        self.push(
            state.name.span,
            Role::StateDecl(path.clone()),
            Resolved::Local(Def::State(path.clone())),
        );
        let frame = Frame {
            children: state
                .children()
                .map(|c| (c.name.text.as_str(), (c, child_path(&path, &c.name.text))))
                .collect(),
            path,
            state,
            info,
        };
        match &state.kind {
            StateKind::Inline(body) => {
                for element in &body.elements {
                    self.element(element, &frame, parent);
                }
            }
            StateKind::Link(link) => self.link(link, &frame, parent),
            StateKind::Barrier(barrier) => {
                for target in &barrier.targets {
                    self.target(target, parent, Via::Barrier);
                }
            }
        }
        if let Some(where_clause) = &state.where_clause {
            self.condition(&where_clause.value, parent);
            self.where_fields(&where_clause.value, state, &frame.path, &mut Vec::new());
        }
    }

    fn element(&mut self, element: &'a Element, frame: &Frame<'a>, parent: Option<&Frame<'a>>) {
        let path = &frame.path;
        match element {
            Element::Port(port) => {
                self.push(
                    port.name.span,
                    Role::PortDecl {
                        state: path.clone(),
                        name: port.name.text.clone().into(),
                    },
                    Resolved::Local(Def::Port {
                        state: path.clone(),
                        name: port.name.text.clone().into(),
                    }),
                );
                if let Some(condition) = &port.condition {
                    self.condition(condition, Some(frame));
                }
                if let Some(target) = &port.target {
                    self.target(target, parent, Via::Target);
                }
            }
            Element::Action(action) => {
                if let Some(condition) = &action.condition {
                    self.condition(condition, Some(frame));
                }
                self.script(&action.script, frame);
            }
            Element::Entry(entry) | Element::Exit(entry) => self.script(&entry.script, frame),
            Element::TypeDecl(decl) => {
                self.push(
                    decl.keyword,
                    Role::TypeKeyword {
                        state: path.clone(),
                        decl: decl.kind,
                    },
                    Resolved::Local(Def::Field {
                        state: path.clone(),
                        decl: decl.kind,
                        fields: Fields::default(),
                    }),
                );
                self.fields(&decl.ty, path, decl.kind, &mut Vec::new());
            }
            Element::Child(child) => {
                let path = frame
                    .child_path(&child.name.text)
                    .unwrap_or_else(|| child_path(&frame.path, &child.name.text));
                self.state(child, path, Some(frame))
            }
            Element::ClientData(_) => {}
        }
    }

    fn link(&mut self, link: &'a ast::Link, frame: &Frame<'a>, parent: Option<&Frame<'a>>) {
        if let ast::LinkTarget::Static(name) = &link.target {
            self.linked.push(name.text.clone());
        }
        let machine = match &link.target {
            ast::LinkTarget::Static(name) => {
                self.push(
                    name.span,
                    Role::LinkTarget {
                        link: frame.path.clone(),
                        machine: name.text.clone().into(),
                    },
                    Resolved::Linked {
                        machine: name.text.clone().into(),
                        part: Part::Root,
                    },
                );
                Some(name.text.as_str())
            }
            ast::LinkTarget::Dynamic(expr) => {
                self.condition(expr, parent);
                None
            }
        };
        for item in &link.body.items {
            if let LinkItem::Port(port) = item {
                let resolved = match machine {
                    Some(machine) => self.machine_port(machine, &port.name.text),
                    None => Resolved::Unresolved,
                };
                self.push(
                    port.name.span,
                    Role::LinkPort {
                        link: frame.path.clone(),
                        machine: machine.map(Box::from),
                        name: port.name.text.clone().into(),
                    },
                    resolved,
                );
                if let Some(target) = &port.target {
                    self.target(target, parent, Via::Target);
                }
            }
        }
    }

    /// The uses of the robot API in a script block of the state `frame`, resolved like the
    /// same names in conditions. The string form (`entry "…"`, LF0020) is not analysed: its
    /// positions are those of an escaped string.
    fn script(&mut self, script: &ast::Script, frame: &Frame<'a>) {
        if script.form != ast::ScriptForm::Block {
            return;
        }
        let Some(content) = self.source.get(script.content.range()) else {
            return;
        };
        let base = script.content.start;
        let at = |span: Span| Span::new(span.start + base, span.end + base);
        let index = self.next_script;
        self.next_script += 1;
        if let Some(prior) = self.prior {
            // The same text walked before: only its uses are new here.
            let facts = prior.scripts.get(index).map(|s| s.facts.clone());
            debug_assert!(prior
                .scripts
                .get(index)
                .is_some_and(|s| s.content == script.content));
            for used in facts.iter().flat_map(|f| &f.uses) {
                self.lua_use(used, at, frame);
            }
            return;
        }
        // Facts at base 0, shared with the cache: only what this file keeps is moved to `base`.
        let scope = self.shared_scope(frame);
        let services = self.machines.services();
        let facts = match self.walk.cache_scripts {
            true => sema::analyse_cached(content, scope, services),
            false => Arc::new(sema::analyse_in(
                content,
                0,
                scope.map(Arc::as_ref),
                services.map(Arc::as_ref),
            )),
        };
        if self.walk.all {
            for used in &facts.uses {
                self.lua_use(used, at, frame);
            }
        }
        self.lua.diagnostics.extend(
            facts
                .diagnostics
                .iter()
                .map(|d| sema::shift_diagnostic(d, base)),
        );
        self.lua.global_reads.extend(
            facts
                .global_reads
                .iter()
                .map(|(span, name)| (at(*span), name.clone())),
        );
        self.lua
            .global_writes
            .extend(facts.global_writes.iter().cloned());
        let state = &frame.path;
        self.lua
            .given
            .extend(facts.given.iter().map(|g| (state.clone(), g.clone())));
        self.lua.missing.extend(
            facts
                .missing
                .iter()
                .map(|m| (state.clone(), m.shifted(base))),
        );
        self.scripts.push(ScriptInfo {
            content: script.content,
            state: frame.path.clone(),
            locals: facts.locals.iter().map(|l| l.shifted(base)).collect(),
            parsed: facts.parsed,
            facts,
        });
    }

    fn lua_use(&mut self, used: &LuaUse, at: impl Fn(Span) -> Span, frame: &Frame<'a>) {
        match used {
            LuaUse::Member { span, decl, fields } => {
                self.member(at(*span), *decl, fields.as_slice().into(), Some(frame))
            }
            LuaUse::ChildRef { span, name } => self.child_ref(at(*span), name, Some(frame)),
            LuaUse::PortRef { span, child, name } => {
                self.port_ref(at(*span), child, name, Some(frame))
            }
            LuaUse::ChildResult {
                span,
                child,
                fields,
            } => self.child_result(at(*span), child, fields.as_slice().into(), Some(frame)),
            LuaUse::Builtin { span, name } => {
                self.push(at(*span), Role::Builtin(name), Resolved::Unresolved)
            }
            LuaUse::Local { span, name, decl } => self.push(
                at(*span),
                Role::LuaLocal {
                    name: name.clone().into(),
                },
                Resolved::Local(Def::LuaLocal { decl: at(*decl) }),
            ),
            LuaUse::Global { span, name } => self.push(
                at(*span),
                Role::LuaGlobal {
                    name: name.clone().into(),
                },
                Resolved::Unresolved,
            ),
            LuaUse::ServiceRef { span, name } => self.push(
                at(*span),
                Role::Service {
                    name: name.clone().into(),
                },
                Resolved::Unresolved,
            ),
            LuaUse::ServiceItemRef {
                span,
                service,
                kind,
                name,
            } => {
                // LF3112 inside scripts comes with the script's facts (sema).
                let role = Role::ServiceItem {
                    service: service.clone().into(),
                    kind: *kind,
                    name: name.clone().into(),
                };
                self.push(at(*span), role, Resolved::Unresolved)
            }
            LuaUse::ServiceItemField {
                span,
                service,
                kind,
                name,
                fields,
            } => {
                let role = Role::ServiceField {
                    service: service.clone().into(),
                    kind: *kind,
                    name: name.clone().into(),
                    fields: fields.clone().into(),
                };
                self.push(at(*span), role, Resolved::Unresolved)
            }
        }
    }

    /// The name inside `.operation("o")`/`.event("e")` of `service(s)` in a condition; LF3112
    /// if the service is bound to descriptors and none describes it (inside scripts, sema
    /// reports it with the script's facts).
    fn service_item(&mut self, span: Span, service: &str, kind: Kind, name: &str) {
        let catalog = self.machines.services().map(Arc::as_ref);
        if let Some(diagnostic) =
            catalog.and_then(|c| services::unknown_item(c, span, service, kind, name))
        {
            self.lua.diagnostics.push(diagnostic);
        }
        let role = Role::ServiceItem {
            service: service.into(),
            kind,
            name: name.into(),
        };
        self.push(span, role, Resolved::Unresolved)
    }

    /// The field names of a `where` value: uses of the fields of `state`'s parameterType (its
    /// own declaration, or a linked machine's), so that renaming a field renames them.
    fn where_fields(
        &mut self,
        value: &ast::Expr,
        state: &State,
        path: &Path,
        prefix: &mut Vec<String>,
    ) {
        if !self.walk.all {
            return;
        }
        match &value.kind {
            ExprKind::Struct(fields) => {
                for field in fields {
                    prefix.push(field.name.text.clone());
                    let shared: Fields = prefix.as_slice().into();
                    let resolved = match &state.kind {
                        StateKind::Inline(_) => match state
                            .type_decl(TypeDeclKind::Parameter)
                            .and_then(|d| field_in(&d.ty, prefix))
                        {
                            Some(_) => Resolved::Local(Def::Field {
                                state: path.clone(),
                                decl: TypeDeclKind::Parameter,
                                fields: shared.clone(),
                            }),
                            None => Resolved::Unresolved,
                        },
                        StateKind::Link(ast::Link {
                            target: ast::LinkTarget::Static(target),
                            ..
                        }) => Resolved::Linked {
                            machine: target.text.clone().into(),
                            part: Part::Parameter(shared.clone()),
                        },
                        _ => Resolved::Unresolved,
                    };
                    self.push(
                        field.name.span,
                        Role::WhereField {
                            state: path.clone(),
                            fields: shared,
                        },
                        resolved,
                    );
                    self.where_fields(&field.value, state, path, prefix);
                    prefix.pop();
                }
            }
            ExprKind::Array(items) => {
                for item in items {
                    self.where_fields(item, state, path, prefix);
                }
            }
            ExprKind::Paren(inner) => self.where_fields(inner, state, path, prefix),
            _ => {}
        }
    }

    /// Port `port` of the machine `machine`: unresolved only when the machine is known and has
    /// no such port.
    fn machine_port(&self, machine: &str, port: &str) -> Resolved {
        match self.machines.interface(machine) {
            Some(interface) if !interface.ports.iter().any(|p| p == port) => Resolved::Unresolved,
            _ => Resolved::Linked {
                machine: machine.into(),
                part: Part::Port(port.into()),
            },
        }
    }

    /// `-> x` (or a barrier's): a sibling, i.e. a child of `parent`.
    fn target(&mut self, target: &ast::Target, parent: Option<&Frame>, via: Via) {
        let name = &target.name.text;
        let resolved = match parent.and_then(|p| p.child_path(name)) {
            Some(path) => Resolved::Local(Def::State(path)),
            None => Resolved::Unresolved,
        };
        self.push(
            target.name.span,
            Role::StateRef {
                parent: parent.map(|p| p.path.clone()),
                name: name.clone().into(),
                via,
            },
            resolved,
        );
    }

    fn fields(
        &mut self,
        ty: &ast::Type,
        state: &Path,
        decl: TypeDeclKind,
        prefix: &mut Vec<String>,
    ) {
        if !self.walk.all {
            return;
        }
        match &ty.kind {
            ast::TypeKind::Struct(fields) => {
                for field in fields {
                    prefix.push(field.name.text.clone());
                    let shared: Fields = prefix.as_slice().into();
                    self.push(
                        field.name.span,
                        Role::FieldDecl {
                            state: state.clone(),
                            decl,
                            fields: shared.clone(),
                        },
                        Resolved::Local(Def::Field {
                            state: state.clone(),
                            decl,
                            fields: shared,
                        }),
                    );
                    self.fields(&field.ty, state, decl, prefix);
                    prefix.pop();
                }
            }
            ast::TypeKind::Array { element, .. } => self.fields(element, state, decl, prefix),
            _ => {}
        }
    }

    /// A condition, `where` value or dynamic link target: [`Builder::expr`]. A walk without
    /// every occurrence wants only the references and services in calls, so it skips the
    /// expressions whose text names neither `child` nor `service`.
    fn condition(&mut self, expr: &'a ast::Expr, scope: Option<&Frame<'a>>) {
        let text = self.source.get(expr.span.range()).unwrap_or_default();
        if self.walk.all || text.contains("child") || text.contains("service") {
            self.expr(expr, scope);
        }
    }

    /// The names of an expression typed in the scope of `scope` (`None`: the root's `where`,
    /// where nothing is in scope).
    fn expr(&mut self, expr: &'a ast::Expr, scope: Option<&Frame<'a>>) {
        match &expr.kind {
            ExprKind::Call { callee, args } => {
                if let Some(name) = child_call(expr) {
                    if let Some(arg) = args.first() {
                        self.child_ref(string_inner(arg.unparen().span), name, scope);
                    }
                } else if let Some((child, port)) = port_call(expr) {
                    if let Some(arg) = args.first() {
                        self.port_ref(string_inner(arg.unparen().span), child, port, scope);
                    }
                } else if let (Some(name), Some(arg)) = (services::service_call(expr), args.first())
                {
                    let role = Role::Service { name: name.into() };
                    self.push(string_inner(arg.span), role, Resolved::Unresolved);
                } else if let (Some((service, kind, name)), Some(arg)) =
                    (services::item_call(expr), args.first())
                {
                    self.service_item(string_inner(arg.span), service, kind, name);
                }
                self.expr(callee, scope);
                for arg in args {
                    self.expr(arg, scope);
                }
            }
            // Without every occurrence, only the references in calls are wanted.
            ExprKind::Member { object, .. } if !self.walk.all => self.expr(object, scope),
            ExprKind::Member { object, name } => {
                if let Some((decl, mut fields)) = member_chain(object) {
                    fields.push(name.text.clone());
                    self.member(name.span, decl, fields.into(), scope);
                } else if let Some((child, fields)) = child_result_chain(expr) {
                    self.child_result(name.span, child, fields.into(), scope);
                } else if let Some((service, kind, item, fields)) = services::item_chain(expr) {
                    let role = Role::ServiceField {
                        service: service.into(),
                        kind,
                        name: item.into(),
                        fields: fields.into(),
                    };
                    self.push(name.span, role, Resolved::Unresolved);
                } else if let Some(word) = builtin(&name.text) {
                    if matches!(word, "port" | "operation" | "event") {
                        self.push(name.span, Role::Builtin(word), Resolved::Unresolved);
                    }
                }
                self.expr(object, scope);
            }
            ExprKind::Name(name) => {
                if let Some(word) = builtin(&name.text) {
                    self.push(name.span, Role::Builtin(word), Resolved::Unresolved);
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

    fn child_ref(&mut self, span: Span, name: &str, scope: Option<&Frame>) {
        let resolved = match scope.and_then(|frame| frame.child_path(name)) {
            Some(path) => Resolved::Local(Def::State(path)),
            None => Resolved::Unresolved,
        };
        self.push(
            span,
            Role::StateRef {
                parent: scope.map(|f| f.path.clone()),
                name: name.into(),
                via: Via::Child,
            },
            resolved,
        );
    }

    fn port_ref(&mut self, span: Span, child: &str, port: &str, scope: Option<&Frame>) {
        let child_state = scope.and_then(|frame| frame.children.get(child));
        let resolved = match child_state.map(|(state, path)| (&state.kind, path)) {
            Some((StateKind::Inline(body), path)) => {
                match body.ports().any(|p| p.name.text == port) {
                    true => Resolved::Local(Def::Port {
                        state: path.clone(),
                        name: port.into(),
                    }),
                    false => Resolved::Unresolved,
                }
            }
            Some((
                StateKind::Link(ast::Link {
                    target: ast::LinkTarget::Static(target),
                    ..
                }),
                _,
            )) => self.machine_port(&target.text, port),
            _ => Resolved::Unresolved,
        };
        self.push(
            span,
            Role::PortRef {
                parent: scope.map(|f| f.path.clone()),
                child: child.into(),
                name: port.into(),
            },
            resolved,
        );
    }

    fn member(&mut self, span: Span, decl: TypeDeclKind, fields: Fields, scope: Option<&Frame>) {
        if !self.walk.all {
            return;
        }
        let declared = scope.and_then(|frame| {
            let ty = &frame.state.type_decl(decl)?.ty;
            field_in(ty, &fields)?;
            Some(frame.path.clone())
        });
        let resolved = match declared {
            Some(state) => Resolved::Local(Def::Field {
                state,
                decl,
                fields: fields.clone(),
            }),
            None => Resolved::Unresolved,
        };
        let role = Role::Member {
            scope: scope.map(|f| f.path.clone()),
            decl,
            fields,
        };
        self.push(span, role, resolved);
    }

    fn child_result(&mut self, span: Span, child: &str, fields: Fields, scope: Option<&Frame>) {
        if !self.walk.all {
            return;
        }
        let resolved = match scope {
            Some(frame) => self.child_result_target(frame, child, &fields),
            None => Resolved::Unresolved,
        };
        let role = Role::ChildResult {
            parent: scope.map(|f| f.path.clone()),
            child: child.into(),
            fields,
        };
        self.push(span, role, resolved);
    }

    /// What `child("x").result.<fields>` names (spec §4.2): x's resultType, a linked machine's,
    /// or the resultType in the interface type of a dynamic link's target.
    fn child_result_target(&self, frame: &Frame, child: &str, fields: &Fields) -> Resolved {
        let Some((state, path)) = frame.children.get(child) else {
            return Resolved::Unresolved;
        };
        match &state.kind {
            StateKind::Inline(_) => {
                let Some(declared) = state.type_decl(TypeDeclKind::Result) else {
                    return Resolved::Unresolved;
                };
                if !fields.is_empty() && field_in(&declared.ty, fields).is_none() {
                    return Resolved::Unresolved;
                }
                Resolved::Local(Def::Field {
                    state: path.clone(),
                    decl: TypeDeclKind::Result,
                    fields: fields.clone(),
                })
            }
            StateKind::Link(link) => match &link.target {
                ast::LinkTarget::Static(target) => {
                    if let Some(interface) = self.machines.interface(&target.text) {
                        if !fields.is_empty() && interface.result.field_path(fields).is_none() {
                            return Resolved::Unresolved;
                        }
                    }
                    Resolved::Linked {
                        machine: target.text.clone().into(),
                        part: Part::Result(fields.clone()),
                    }
                }
                ast::LinkTarget::Dynamic(expr) => {
                    match interface_result(frame.state, expr, fields) {
                        Some(span) => Resolved::InterfaceResult { span },
                        None => Resolved::Unresolved,
                    }
                }
            },
            StateKind::Barrier(_) => Resolved::Unresolved,
        }
    }
}

/// Where the `resultType` (or its field `fields`) is declared inside the interface type of a
/// dynamic link target `parameter.a.b` of a state `scope`.
fn interface_result(scope: &State, target: &ast::Expr, fields: &[String]) -> Option<Span> {
    let (decl, path) = member_chain(target)?;
    let declared = scope.type_decl(decl)?;
    let field = field_in(&declared.ty, &path)?;
    let ast::TypeKind::Interface(members) = &field.ty.kind else {
        return None;
    };
    let result = members.iter().find_map(|m| match m {
        ast::Member::TypeDecl(d) if d.kind == TypeDeclKind::Result => Some(&d.ty),
        _ => None,
    })?;
    match fields.is_empty() {
        true => Some(result.span),
        false => Some(field_in(result, fields)?.name.span),
    }
}

fn child_path(parent: &[String], name: &str) -> Path {
    parent.iter().cloned().chain([name.to_string()]).collect()
}

/// The built-in called `word` (lf-check's table), as a `'static` name.
pub fn builtin(word: &str) -> Option<&'static str> {
    crate::builtins::builtin(word).map(|b| b.name)
}

/// The span inside a string literal's quotes.
pub fn string_inner(span: Span) -> Span {
    if span.len() >= 2 {
        Span::new(span.start + 1, span.end - 1)
    } else {
        span
    }
}

/// `child("x")` → `x`: like the name rules, the first argument, which must be a string
/// (LF1014 otherwise).
pub fn child_call(expr: &ast::Expr) -> Option<&str> {
    expr.string_call("child")
}

/// `child("x").port("p")` → (`x`, `p`).
pub fn port_call(expr: &ast::Expr) -> Option<(&str, &str)> {
    let (object, port) = expr.method_string_call("port")?;
    Some((child_call(object)?, port))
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
    descendant(root, rest)
}

/// The state at a path of child names below `state` (`state` itself for an empty path).
pub fn descendant<'a>(state: &'a State, path: &[String]) -> Option<&'a State> {
    let mut state = state;
    for name in path {
        state = state.children().find(|c| &c.name.text == name)?;
    }
    Some(state)
}

/// The field declaration a member path leads to inside a declared type (through arrays).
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

/// Occurrences by position (a stable order), in place and at their exact size. The positions
/// are sorted, and each (large) occurrence is then swapped along its cycle of the permutation:
/// a sort of the occurrences themselves was a fifth of a 2 MB file's analysis, mostly
/// `memmove`, and sorting into a second list held three lists of them at once (10 MB file:
/// ~400 MB at the peak).
fn sort_by_position(mut occurrences: Vec<Occurrence>) -> Vec<Occurrence> {
    let key = |o: &Occurrence| (o.span.start, o.span.end);
    if !occurrences.is_sorted_by_key(key) {
        // Stable: equal keys keep their index order.
        let mut order: Vec<(u32, u32, u32)> = occurrences
            .iter()
            .enumerate()
            .map(|(index, o)| (o.span.start, o.span.end, index as u32))
            .collect();
        order.sort_unstable();
        let from: Vec<u32> = order.into_iter().map(|(_, _, index)| index).collect();
        permute(&mut occurrences, &from);
    }
    lf_syntax::sizing::exact(occurrences)
}

/// Reorders `items` so that position `k` holds what was at `from[k]` (`from` is a permutation),
/// following each cycle once with swaps: no second list.
fn permute<T>(items: &mut [T], from: &[u32]) {
    let mut placed = vec![false; items.len()];
    for start in 0..items.len() {
        if placed[start] {
            continue;
        }
        // Along the cycle start ← from[start] ← from[from[start]] … back to start.
        let mut at = start;
        loop {
            placed[at] = true;
            let next = from[at] as usize;
            if next == start {
                break;
            }
            items.swap(at, next);
            at = next;
        }
    }
}

#[cfg(test)]
mod tests;
