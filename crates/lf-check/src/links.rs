//! Link resolution (spec §4.4): interfaces of workspace machines (root links followed), the
//! lookup order bundle → workspace → library path, and the link graph with its cycles (LF5012).

use crate::{
    interface::{MachineInterface, Machines, Origin},
    ty::Ty,
    workspace::{BundleId, BundleKind, FileId, Workspace},
};
use lf_syntax::{ast, Code, Diagnostic, Span};
use std::{
    collections::{HashMap, VecDeque},
    path::PathBuf,
    sync::Arc,
};

/// Where a link target was found.
#[derive(Clone, PartialEq, Debug)]
pub enum Found {
    /// A `.lf` file of the workspace.
    File(FileId),
    /// A machine on the library path (its interface is in [`crate::Library`]).
    Library,
    NotFound,
}

/// The outcome of looking up one target from one bundle.
#[derive(Clone, PartialEq, Debug)]
pub struct Resolution {
    pub found: Found,
    /// Every workspace file outside the bundle that defines the target, when more than one did
    /// (LF5011), in preference order; the first is `found`.
    pub ambiguous: Vec<FileId>,
}

/// A static link of a file: `name <- target { … }` (the root link included).
#[derive(Clone, PartialEq, Debug)]
pub struct StaticLink {
    /// Names from the root to the link state, both included.
    pub state_path: Vec<String>,
    /// The link state's name.
    pub name: Span,
    pub target: String,
    pub target_span: Span,
    /// A root link (`app <- lib {…}`).
    pub is_root: bool,
}

/// Every static link in a file, in source order.
pub fn static_links(file: &ast::File) -> Vec<StaticLink> {
    fn walk(state: &ast::State, path: &mut Vec<String>, is_root: bool, out: &mut Vec<StaticLink>) {
        path.push(state.name.text.clone());
        match &state.kind {
            ast::StateKind::Link(link) => {
                if let ast::LinkTarget::Static(target) = &link.target {
                    out.push(StaticLink {
                        state_path: path.clone(),
                        name: state.name.span,
                        target: target.text.clone(),
                        target_span: target.span,
                        is_root,
                    });
                }
            }
            ast::StateKind::Inline(body) => {
                for child in body.children() {
                    walk(child, path, false, out);
                }
            }
            ast::StateKind::Barrier(_) => {}
        }
        path.pop();
    }
    let mut out = Vec::new();
    if let Some(root) = &file.root {
        walk(root, &mut Vec::new(), true, &mut out);
    }
    out
}

/// The interface a root declares itself, and for a root link the machine it links.
pub fn local_interface(
    root: &ast::State,
    name: &str,
    origin: Origin,
) -> (MachineInterface, Option<String>) {
    let declared = |kind| {
        root.type_decl(kind)
            .map(|decl| Ty::from_ast(&decl.ty))
            .unwrap_or_else(Ty::empty)
    };
    let link = match &root.kind {
        ast::StateKind::Link(link) => match &link.target {
            ast::LinkTarget::Static(target) => Some(target.text.clone()),
            ast::LinkTarget::Dynamic(_) => None,
        },
        _ => None,
    };
    let interface = MachineInterface {
        name: name.to_string(),
        ports: match &root.kind {
            ast::StateKind::Inline(body) => body.ports().map(|p| p.name.text.clone()).collect(),
            _ => Vec::new(),
        },
        parameter: if matches!(root.kind, ast::StateKind::Link(_)) {
            Ty::Unknown
        } else {
            declared(ast::TypeDeclKind::Parameter)
        },
        result: if matches!(root.kind, ast::StateKind::Link(_)) {
            Ty::Unknown
        } else {
            declared(ast::TypeDeclKind::Result)
        },
        origin,
    };
    (interface, link)
}

/// What the link index reads off one file's AST, read once per parse ([`Outline::of`]) and
/// kept with the file, so that the index never walks an AST (a one-shot check drops the ASTs,
/// `Options::drop_syntax`).
#[derive(Clone, Debug, Default)]
pub struct Outline {
    /// Every static link, in source order.
    pub links: Vec<StaticLink>,
    /// The root's interface as declared, and the machine the root links to (if it is a link).
    pub declared: Option<(MachineInterface, Option<String>)>,
    /// The root state's name and the span of that name.
    pub root: Option<(String, Span)>,
}

impl Outline {
    pub fn of(file: &ast::File) -> Outline {
        let declared = file.root.as_ref().map(|root| {
            let origin = Origin::Source {
                path: PathBuf::new(),
                bundle: None,
            };
            local_interface(root, &root.name.text, origin)
        });
        Outline {
            links: static_links(file),
            declared,
            root: file
                .root
                .as_ref()
                .map(|root| (root.name.text.clone(), root.name.span)),
        }
    }
}

/// What the whole workspace knows about links; rebuilt (cheaply, without parsing) after a change.
#[derive(Clone, Debug, Default)]
pub struct LinkIndex {
    /// Files by stem, each list in preference order (bundle name, then path).
    by_stem: HashMap<String, Vec<FileId>>,
    /// Per file: its interface, root links followed.
    interfaces: Vec<Option<Arc<MachineInterface>>>,
    /// Per file: LF5012 diagnostics at its links.
    cycles: Vec<Vec<Diagnostic>>,
    /// Per file: its outline (links, declared interface) with the revision it was read from,
    /// so that a rebuild after an edit keeps the interfaces of unchanged files.
    read: Vec<Option<FileLinks>>,
}

/// One file's outline as the index saw it.
#[derive(Clone, Debug)]
struct FileLinks {
    revision: u64,
    outline: Arc<Outline>,
}

impl LinkIndex {
    pub fn build(ws: &Workspace) -> LinkIndex {
        LinkIndex::rebuild(ws, &LinkIndex::default())
    }

    /// Like [`LinkIndex::build`], reusing what `previous` read off files that did not change.
    pub fn rebuild(ws: &Workspace, previous: &LinkIndex) -> LinkIndex {
        let count = ws.files.len();
        let mut index = LinkIndex {
            by_stem: HashMap::new(),
            interfaces: vec![None; count],
            cycles: vec![Vec::new(); count],
            read: vec![None; count],
        };
        let mut reused = vec![false; count];
        for (id, file) in ws.files() {
            let i = id.0 as usize;
            index
                .by_stem
                .entry(file.stem().to_string())
                .or_default()
                .push(id);
            reused[i] = previous
                .read
                .get(i)
                .and_then(Option::as_ref)
                .is_some_and(|read| read.revision == file.revision);
            index.read[i] = Some(FileLinks {
                revision: file.revision,
                outline: file.outline.clone(),
            });
        }
        for ids in index.by_stem.values_mut() {
            ids.sort_by(|a, b| {
                let fa = ws.file(*a).map(|f| (&ws.bundle(f.bundle).name, &f.path));
                let fb = ws.file(*b).map(|f| (&ws.bundle(f.bundle).name, &f.path));
                fa.cmp(&fb)
            });
        }
        // Interfaces: as declared, or with root links followed (within the workspace, then the
        // library). A file that did not change and is not a link keeps its shared interface, so
        // comparing it later is a pointer comparison.
        let mut interfaces = vec![None; count];
        for (id, file) in ws.files() {
            let i = id.0 as usize;
            let Some(Some((declared, link))) = index.read[i].as_ref().map(|r| &r.outline.declared)
            else {
                continue;
            };
            let origin = Origin::Source {
                path: file.path.clone(),
                bundle: Some(ws.bundle(file.bundle).name.clone()),
            };
            let kept = previous
                .interfaces
                .get(i)
                .and_then(Option::as_ref)
                .filter(|kept| link.is_none() && reused[i] && kept.origin == origin);
            if let Some(kept) = kept {
                interfaces[i] = Some(kept.clone());
                continue;
            }
            let mut interface = declared.clone();
            interface.origin = origin;
            let mut next = link.clone();
            let mut bundle = file.bundle;
            let mut seen = vec![id];
            while let Some(target) = next.take() {
                match index.resolve(ws, bundle, &target).found {
                    Found::File(other) if !seen.contains(&other) => {
                        seen.push(other);
                        let found = index.read[other.0 as usize].as_ref();
                        if let Some(Some((found, link))) = found.map(|r| &r.outline.declared) {
                            interface.ports = found.ports.clone();
                            interface.parameter = found.parameter.clone();
                            interface.result = found.result.clone();
                            next = link.clone();
                            if let Some(f) = ws.file(other) {
                                bundle = f.bundle;
                            }
                        }
                    }
                    Found::Library => {
                        if let Some(found) = ws.library.interface(&target) {
                            interface.ports = found.ports;
                            interface.parameter = found.parameter;
                            interface.result = found.result;
                        }
                    }
                    _ => {
                        interface.ports.clear();
                        interface.parameter = Ty::Unknown;
                        interface.result = Ty::Unknown;
                    }
                }
            }
            interfaces[i] = Some(Arc::new(interface));
        }
        index.interfaces = interfaces;
        index.find_cycles(ws);
        index
    }

    /// Looks `target` up as seen from `bundle` (spec §4.4 order).
    pub fn resolve(&self, ws: &Workspace, bundle: BundleId, target: &str) -> Resolution {
        let candidates = self.by_stem.get(target).map(Vec::as_slice).unwrap_or(&[]);
        if let Some(own) = candidates
            .iter()
            .find(|id| ws.file(**id).is_some_and(|f| f.bundle == bundle))
        {
            return Resolution {
                found: Found::File(*own),
                ambiguous: Vec::new(),
            };
        }
        let mut others: Vec<FileId> = candidates.to_vec();
        if !others.is_empty() {
            let dependencies = &ws.bundle(bundle).manifest.dependencies;
            // Stable: those from dependencies first, otherwise by bundle name.
            others.sort_by_key(|id| {
                let in_deps = ws
                    .file(*id)
                    .is_some_and(|f| dependencies.contains(&ws.bundle(f.bundle).name));
                !in_deps
            });
            let found = Found::File(others[0]);
            let ambiguous = if others.len() > 1 { others } else { Vec::new() };
            return Resolution { found, ambiguous };
        }
        if ws.library.contains(target) {
            return Resolution {
                found: Found::Library,
                ambiguous: Vec::new(),
            };
        }
        Resolution {
            found: Found::NotFound,
            ambiguous: Vec::new(),
        }
    }

    /// The interface of a workspace file's machine (root links followed).
    pub fn interface(&self, file: FileId) -> Option<&MachineInterface> {
        self.interfaces.get(file.0 as usize)?.as_deref()
    }

    /// The shared interface of a workspace file (cheap to keep).
    pub(crate) fn shared_interface(&self, file: FileId) -> Option<Arc<MachineInterface>> {
        self.interfaces.get(file.0 as usize)?.clone()
    }

    /// The static links of a file.
    pub fn links(&self, file: FileId) -> &[StaticLink] {
        self.read
            .get(file.0 as usize)
            .and_then(Option::as_ref)
            .map(|read| read.outline.links.as_slice())
            .unwrap_or(&[])
    }

    pub(crate) fn cycles(&self, file: FileId) -> &[Diagnostic] {
        self.cycles
            .get(file.0 as usize)
            .map(Vec::as_slice)
            .unwrap_or(&[])
    }

    /// LF5012: strongly connected components of the file → linked file graph.
    fn find_cycles(&mut self, ws: &Workspace) {
        let count = ws.files.len();
        let mut edges: Vec<Vec<(usize, usize)>> = vec![Vec::new(); count]; // (target, link index)
        for (id, file) in ws.files() {
            for (link_index, link) in self.links(id).iter().enumerate() {
                if let Found::File(target) = self.resolve(ws, file.bundle, &link.target).found {
                    edges[id.0 as usize].push((target.0 as usize, link_index));
                }
            }
        }
        let component = strongly_connected(&edges);
        for from in 0..count {
            for &(to, link_index) in &edges[from] {
                if component[from] != component[to] {
                    continue;
                }
                // The shortest way back from `to` to `from` inside the component.
                let chain = shortest_path(&edges, &component, to, from);
                let names: Vec<String> = std::iter::once(from)
                    .chain(chain)
                    .map(|i| {
                        ws.file(FileId(i as u32))
                            .map(|f| f.stem().to_string())
                            .unwrap_or_default()
                    })
                    .collect();
                let target_span = self.links(FileId(from as u32))[link_index].target_span;
                self.cycles[from].push(Diagnostic::new(
                    Code::LF5012,
                    target_span,
                    format!("link cycle: {}", names.join(" -> ")),
                ));
            }
        }
    }
}

/// Component ids (Kosaraju, iterative).
fn strongly_connected(edges: &[Vec<(usize, usize)>]) -> Vec<usize> {
    let n = edges.len();
    let mut order = Vec::with_capacity(n);
    let mut visited = vec![false; n];
    for start in 0..n {
        if visited[start] {
            continue;
        }
        visited[start] = true;
        let mut stack = vec![(start, 0usize)];
        while let Some((node, next)) = stack.pop() {
            if let Some(&(to, _)) = edges[node].get(next) {
                stack.push((node, next + 1));
                if !visited[to] {
                    visited[to] = true;
                    stack.push((to, 0));
                }
            } else {
                order.push(node);
            }
        }
    }
    let mut reverse: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (from, targets) in edges.iter().enumerate() {
        for &(to, _) in targets {
            reverse[to].push(from);
        }
    }
    let mut component = vec![usize::MAX; n];
    let mut next_id = 0;
    for &start in order.iter().rev() {
        if component[start] != usize::MAX {
            continue;
        }
        let mut stack = vec![start];
        component[start] = next_id;
        while let Some(node) = stack.pop() {
            for &from in &reverse[node] {
                if component[from] == usize::MAX {
                    component[from] = next_id;
                    stack.push(from);
                }
            }
        }
        next_id += 1;
    }
    component
}

/// Nodes after `from` up to and including `to`, staying in `from`'s component.
fn shortest_path(
    edges: &[Vec<(usize, usize)>],
    component: &[usize],
    from: usize,
    to: usize,
) -> Vec<usize> {
    let mut previous: HashMap<usize, usize> = HashMap::new();
    let mut queue = VecDeque::from([from]);
    let mut reached = from == to;
    while let Some(node) = queue.pop_front() {
        if reached {
            break;
        }
        for &(next, _) in &edges[node] {
            if component[next] != component[from] || previous.contains_key(&next) || next == from {
                continue;
            }
            previous.insert(next, node);
            if next == to {
                reached = true;
                break;
            }
            queue.push_back(next);
        }
    }
    let mut path = vec![to];
    let mut node = to;
    while node != from {
        match previous.get(&node) {
            Some(&p) => {
                node = p;
                path.push(node);
            }
            None => break,
        }
    }
    path.reverse();
    path
}

/// [`Machines`] as seen from one bundle: what `types::check` and the structure checks use.
pub struct BundleMachines<'a> {
    pub(crate) ws: &'a Workspace,
    pub(crate) index: &'a LinkIndex,
    pub(crate) bundle: BundleId,
    /// Library interfaces looked up for this file (owned, so references can be handed out).
    pub(crate) library: HashMap<String, MachineInterface>,
    services: Option<std::sync::Arc<crate::services::Catalog>>,
}

impl<'a> BundleMachines<'a> {
    pub fn new(ws: &'a Workspace, index: &'a LinkIndex, bundle: BundleId, file: FileId) -> Self {
        let mut library = HashMap::new();
        for link in index.links(file) {
            if index.resolve(ws, bundle, &link.target).found == Found::Library {
                if let Some(interface) = ws.library.interface(&link.target) {
                    library.insert(link.target.clone(), interface);
                }
            }
        }
        BundleMachines {
            ws,
            index,
            bundle,
            library,
            services: ws.services.get(bundle.0 as usize).cloned(),
        }
    }
}

impl Machines for BundleMachines<'_> {
    fn interface(&self, target: &str) -> Option<&MachineInterface> {
        match self.index.resolve(self.ws, self.bundle, target).found {
            Found::File(file) => self.index.interface(file),
            Found::Library => self.library.get(target),
            Found::NotFound => None,
        }
    }

    fn services(&self) -> Option<&std::sync::Arc<crate::services::Catalog>> {
        self.services.as_ref()
    }
}

/// LF5009, LF5010, LF5011 for the static links of one file.
pub(crate) fn link_diagnostics(ws: &Workspace, index: &LinkIndex, file: FileId) -> Vec<Diagnostic> {
    let Some(source) = ws.file(file) else {
        return Vec::new();
    };
    let bundle = ws.bundle(source.bundle);
    let mut out = Vec::new();
    for link in index.links(file) {
        let resolution = index.resolve(ws, source.bundle, &link.target);
        let from_bundle: Option<(String, bool)> = match &resolution.found {
            Found::File(other) => ws.file(*other).and_then(|f| {
                let b = ws.bundle(f.bundle);
                (f.bundle != source.bundle).then(|| (b.name.clone(), b.kind == BundleKind::Folder))
            }),
            Found::Library => match ws.library.interface(&link.target).map(|i| i.origin) {
                Some(Origin::Library {
                    bundle: Some(name), ..
                }) if name != bundle.name => Some((name, true)),
                _ => None,
            },
            Found::NotFound => {
                out.push(not_found(ws, source.bundle, link));
                None
            }
        };
        if resolution.ambiguous.len() > 1 {
            let mut names: Vec<&str> = resolution
                .ambiguous
                .iter()
                .filter_map(|id| ws.file(*id))
                .map(|f| ws.bundle(f.bundle).name.as_str())
                .collect();
            names.sort_unstable();
            let list: Vec<String> = names.iter().map(|n| format!("`{n}`")).collect();
            let chosen = resolution
                .ambiguous
                .first()
                .and_then(|id| ws.file(*id))
                .map(|f| ws.bundle(f.bundle).name.clone())
                .unwrap_or_default();
            let mut diagnostic = Diagnostic::new(
                Code::LF5011,
                link.target_span,
                format!(
                    "`{}` is defined by bundles {}; using `{chosen}`",
                    link.target,
                    list.join(", ")
                ),
            );
            for id in &resolution.ambiguous {
                if let Some(f) = ws.file(*id) {
                    if let Some(root) = f.root_span() {
                        diagnostic = diagnostic.with_related_in(
                            f.path.display().to_string(),
                            root,
                            format!("defined in bundle `{}`", ws.bundle(f.bundle).name),
                        );
                    }
                }
            }
            out.push(diagnostic);
        }
        if let Some((other, other_is_bundle)) = from_bundle {
            if bundle.kind == BundleKind::Folder
                && other_is_bundle
                && !bundle.manifest.dependencies.contains(&other)
            {
                out.push(
                    Diagnostic::new(
                        Code::LF5010,
                        link.target_span,
                        format!(
                            "`{}` is from bundle `{other}`, not a dependency of `{}`",
                            link.target, bundle.name
                        ),
                    )
                    .with_help(format!(
                        "add \"{other}\" to `dependencies` in {}'s manifest.json",
                        bundle.name
                    )),
                );
            }
        }
    }
    out.extend(index.cycles(file).iter().cloned());
    out
}

fn not_found(ws: &Workspace, bundle: BundleId, link: &StaticLink) -> Diagnostic {
    let b = ws.bundle(bundle);
    let bundles = ws.bundles.len();
    let mut places = if bundles == 1 {
        format!("bundle `{}`", b.name)
    } else {
        format!("bundle `{}` and {} other bundles", b.name, bundles - 1)
    };
    let folders = ws.library.folders.len();
    match folders {
        0 => places.push_str("; no library path"),
        1 => places.push_str(", 1 library folder"),
        n => places.push_str(&format!(", {n} library folders")),
    }
    let diagnostic = Diagnostic::new(
        Code::LF5009,
        link.target_span,
        format!(
            "cannot find state machine `{}` (searched {places})",
            link.target
        ),
    );
    // `<lib>__<name>` with `<lib>` a dependency: a Franka library that is simply not installed
    // here (decision, spec §4.4 (4)).
    let library_style = link.target.split_once("__").is_some_and(|(lib, name)| {
        !name.is_empty() && b.manifest.dependencies.iter().any(|d| d == lib)
    });
    if library_style {
        diagnostic
            .with_severity(lf_syntax::Severity::Hint)
            .with_help(
                "pass the library's folder with --lib-path or LFC_LIB_PATH to check the link",
            )
    } else {
        diagnostic.with_help("pass library folders with --lib-path or LFC_LIB_PATH")
    }
}
