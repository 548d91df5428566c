//! Per-file analysis over a [`Workspace`], kept per file so that a change re-analyses only the
//! changed file and the files whose links see a difference.

use crate::{
    interface::{MachineInterface, Origin},
    links::{self, BundleMachines, Found, LinkIndex, StaticLink},
    lua::ScriptCache,
    model::{Audience, FileModel},
    workspace::{BundleId, BundleKind, FileId, Workspace},
};
use lf_syntax::{ast, Code, Diagnostic, LineIndex, Severity, Span};
use std::{
    path::{Path, PathBuf},
    sync::Arc,
};

/// What the analysis found in one `.lf` file.
#[derive(Clone, Debug, Default)]
pub struct FileAnalysis {
    /// Every diagnostic of the file (syntax included), severities configured, sorted.
    pub diagnostics: Vec<Diagnostic>,
    /// Each static link with where it leads, in source order.
    pub links: Vec<LinkInfo>,
    /// Every definition and use of a name with what it resolves to, and the scopes (`None`
    /// for one-shot runs, `Options::drop_tokens`).
    pub model: Option<Arc<FileModel>>,
}

/// A static link and its resolution, for navigation.
#[derive(Clone, PartialEq, Debug)]
pub struct LinkInfo {
    pub link: StaticLink,
    pub target: LinkTarget,
}

#[derive(Clone, PartialEq, Debug)]
pub enum LinkTarget {
    /// A workspace file; `root` is the span of its root state's name.
    File {
        file: FileId,
        path: PathBuf,
        root: Span,
    },
    /// A machine on the library path.
    Library {
        path: PathBuf,
        bundle: Option<String>,
    },
    Unresolved,
}

/// A file (or folder) with the diagnostics reported against it.
#[derive(Clone, Debug)]
pub struct Document {
    pub path: PathBuf,
    /// The text the spans point into (empty for folders and binary files).
    pub text: Arc<str>,
    /// The lines of `text` (the workspace's own index, shared rather than built again).
    pub line_index: Arc<LineIndex>,
    pub diagnostics: Vec<Diagnostic>,
}

/// The result of checking everything that was asked for.
#[derive(Clone, Debug, Default)]
pub struct Report {
    /// Documents with diagnostics, sorted by path; diagnostics sorted by position.
    pub documents: Vec<Document>,
    /// How many `.lf` files were checked (asked for).
    pub files: usize,
    /// The paths of those files, sorted, with or without diagnostics (a JUnit report lists each).
    pub checked: Vec<PathBuf>,
    /// How many bundles those files belong to.
    pub bundles: usize,
}

impl Report {
    pub fn count(&self, severity: Severity) -> usize {
        self.documents
            .iter()
            .flat_map(|d| &d.diagnostics)
            .filter(|d| d.severity == severity)
            .count()
    }

    pub fn has_errors(&self) -> bool {
        self.count(Severity::Error) > 0
    }
}

/// Everything one file's analysis depends on besides its own text; when it is unchanged after an
/// edit elsewhere, the cached result stays valid.
#[derive(Clone, PartialEq, Debug)]
struct Dependencies {
    revision: u64,
    bundle_name: String,
    dependencies: Vec<String>,
    resources: Vec<String>,
    /// Library machines do not change while a workspace lives, so only files carry one.
    links: Vec<LinkKey>,
    cycles: Vec<Diagnostic>,
    /// What the bundle's scripts know of services (descriptors and worlds).
    services: Arc<crate::services::Catalog>,
}

/// One link as a cache key: target, where it resolved, LF5011 candidates, target interface.
type LinkKey = (String, Found, Vec<FileId>, Option<Arc<MachineInterface>>);

/// A workspace with its analysis cache.
pub struct Analysis {
    workspace: Workspace,
    index: LinkIndex,
    results: Vec<Option<Arc<FileAnalysis>>>,
    dependencies: Vec<Option<Dependencies>>,
    /// Lua's verdicts on scripts, kept across updates (`None` for a one-shot report, where
    /// nothing is compiled twice).
    scripts: Option<ScriptCache>,
}

impl Analysis {
    pub fn new(workspace: Workspace) -> Analysis {
        let index = LinkIndex::build(&workspace);
        let count = workspace.files.len();
        Analysis {
            workspace,
            index,
            results: vec![None; count],
            dependencies: vec![None; count],
            scripts: Some(ScriptCache::default()),
        }
    }

    pub fn workspace(&self) -> &Workspace {
        &self.workspace
    }

    pub fn links(&self) -> &LinkIndex {
        &self.index
    }

    /// The interface of a workspace file's machine (root links followed).
    pub fn interface(&self, file: FileId) -> Option<&MachineInterface> {
        self.index.interface(file)
    }

    /// The interface of `target` as seen from `bundle`, wherever it is found.
    pub fn lookup(&self, bundle: BundleId, target: &str) -> Option<MachineInterface> {
        match self.index.resolve(&self.workspace, bundle, target).found {
            Found::File(file) => self.index.interface(file).cloned(),
            Found::Library => self.workspace.library.interface(target),
            Found::NotFound => None,
        }
    }

    /// Re-reads `path` (a changed, created or deleted `.lf` file or a `manifest.json`) and
    /// returns the files whose diagnostics must be fetched again.
    pub fn update(&mut self, path: &Path) -> Vec<FileId> {
        if !self.workspace.reload(path) {
            return Vec::new();
        }
        self.refresh()
    }

    /// Adds a path after loading (e.g. a file opened outside the workspace) and returns the
    /// files to (re)analyse.
    pub fn add_path(&mut self, path: &Path) -> Result<Vec<FileId>, crate::LoadError> {
        self.workspace.add_path(path)?;
        Ok(self.refresh())
    }

    /// Rebuilds the link index and drops the cached results that it invalidates.
    pub fn refresh(&mut self) -> Vec<FileId> {
        self.index = LinkIndex::rebuild(&self.workspace, &self.index);
        let count = self.workspace.files.len();
        self.results.resize(count, None);
        self.dependencies.resize(count, None);
        let mut stale = Vec::new();
        for index in 0..count {
            let id = FileId(index as u32);
            if self.workspace.file(id).is_none() {
                self.drop_result(index);
                self.dependencies[index] = None;
                continue;
            }
            let now = self.dependencies_of(id);
            if self.dependencies[index].as_ref() != Some(&now) {
                self.drop_result(index);
                stale.push(id);
            }
        }
        stale
    }

    /// Forgets a file's result; the memory is freed off the caller's path (an editor waits for
    /// the next analysis).
    fn drop_result(&mut self, index: usize) {
        if let Some(old) = self.results[index].take() {
            crate::parallel::drop_later(old);
        }
    }

    /// The analysis of one file, computed now if it is not cached.
    pub fn file(&mut self, id: FileId) -> Arc<FileAnalysis> {
        if let Some(Some(result)) = self.results.get(id.0 as usize) {
            return result.clone();
        }
        let result = Arc::new(analyse(
            &self.workspace,
            &self.index,
            self.scripts.as_ref(),
            id,
            Cores::Two,
        ));
        self.store(id, result.clone());
        result
    }

    /// Analyses every file without a cached result, on all cores.
    pub fn analyse_all(&mut self) {
        let pending: Vec<FileId> = self
            .workspace
            .files()
            .map(|(id, _)| id)
            .filter(|id| self.results.get(id.0 as usize).is_none_or(Option::is_none))
            .collect();
        let (workspace, index, scripts) = (&self.workspace, &self.index, self.scripts.as_ref());
        let results = crate::parallel::map(&pending, |id| {
            analyse(workspace, index, scripts, *id, Cores::One)
        });
        for (id, result) in pending.into_iter().zip(results) {
            self.store(id, Arc::new(result));
        }
    }

    fn store(&mut self, id: FileId, result: Arc<FileAnalysis>) {
        let index = id.0 as usize;
        if index >= self.results.len() {
            self.results.resize(index + 1, None);
            self.dependencies.resize(index + 1, None);
        }
        self.dependencies[index] = Some(self.dependencies_of(id));
        self.results[index] = Some(result);
    }

    fn dependencies_of(&self, id: FileId) -> Dependencies {
        let ws = &self.workspace;
        let Some(file) = ws.file(id) else {
            return Dependencies {
                revision: u64::MAX,
                bundle_name: String::new(),
                dependencies: Vec::new(),
                resources: Vec::new(),
                links: Vec::new(),
                cycles: Vec::new(),
                services: Arc::default(),
            };
        };
        let bundle = ws.bundle(file.bundle);
        let links = self
            .index
            .links(id)
            .iter()
            .map(|link| {
                let resolution = self.index.resolve(ws, file.bundle, &link.target);
                let interface = match &resolution.found {
                    Found::File(other) => self.index.shared_interface(*other),
                    Found::Library | Found::NotFound => None,
                };
                (
                    link.target.clone(),
                    resolution.found,
                    resolution.ambiguous,
                    interface,
                )
            })
            .collect();
        Dependencies {
            revision: file.revision,
            bundle_name: bundle.name.clone(),
            dependencies: bundle.manifest.dependencies.clone(),
            resources: bundle.resources.clone(),
            links,
            cycles: self.index.cycles(id).to_vec(),
            services: ws.services(file.bundle),
        }
    }

    /// Like [`Analysis::check`], for a one-shot run: the cache is consumed instead of copied.
    pub fn into_report(mut self) -> Report {
        self.scripts = None;
        self.analyse_all();
        let mut results = std::mem::take(&mut self.results);
        self.report(|index| {
            // Taken, not cloned: the last reference moves its diagnostics out without a copy.
            results
                .get_mut(index)
                .and_then(Option::take)
                .map(|r| match Arc::try_unwrap(r) {
                    Ok(analysis) => analysis.diagnostics,
                    Err(shared) => shared.diagnostics.clone(),
                })
                .unwrap_or_default()
        })
    }

    /// Checks everything that was asked for: every requested file, the manifests of requested
    /// bundles, and the library path.
    pub fn check(&mut self) -> Report {
        self.analyse_all();
        let results = &self.results;
        self.report(|index| {
            results
                .get(index)
                .and_then(|r| r.as_ref())
                .map(|r| r.diagnostics.clone())
                .unwrap_or_default()
        })
    }

    fn report(&self, mut diagnostics_of: impl FnMut(usize) -> Vec<Diagnostic>) -> Report {
        let ws = &self.workspace;
        let mut documents: Vec<Document> = Vec::new();
        let mut files = 0;
        let mut checked = Vec::new();
        let mut bundles = std::collections::BTreeSet::new();
        for (id, file) in ws.files() {
            if !file.requested {
                continue;
            }
            files += 1;
            checked.push(file.path.clone());
            bundles.insert(file.bundle);
            let diagnostics = diagnostics_of(id.0 as usize);
            documents.push(Document {
                path: file.path.clone(),
                text: file.text.clone(),
                line_index: file.line_index.clone(),
                diagnostics,
            });
        }
        for (id, bundle) in ws.bundles() {
            if bundle.requested && bundle.kind == BundleKind::Folder {
                bundles.insert(id);
            }
        }
        for extra in self.bundle_documents() {
            match documents.iter_mut().find(|d| d.path == extra.path) {
                Some(document) => document.diagnostics.extend(extra.diagnostics),
                None => documents.push(extra),
            }
        }
        documents.retain(|d| !d.diagnostics.is_empty());
        for document in &mut documents {
            lf_syntax::diagnostic::sort(&mut document.diagnostics);
        }
        documents.sort_by(|a, b| a.path.cmp(&b.path));
        checked.sort();
        Report {
            documents,
            files,
            checked,
            bundles: bundles.len(),
        }
    }

    /// The diagnostics that belong to no `.lf` file: each requested bundle's manifest (and its
    /// folder), and the library path. One document per path, severities configured.
    pub fn bundle_documents(&self) -> Vec<Document> {
        let ws = &self.workspace;
        let mut extra: Vec<(PathBuf, Diagnostic)> = Vec::new();
        // Descriptors and worlds (LF3113) carry their own text; several bundles of one app
        // see the same descriptors, reported once.
        let mut texts: Vec<(PathBuf, Arc<str>)> = Vec::new();
        for (id, bundle) in ws.bundles() {
            if !bundle.requested {
                continue;
            }
            for problem in &ws.services(id).problems {
                let entry = (problem.path.clone(), problem.diagnostic.clone());
                if !extra.contains(&entry) {
                    extra.push(entry);
                    texts.push((problem.path.clone(), problem.text.clone()));
                }
            }
            if bundle.kind != BundleKind::Folder {
                continue;
            }
            extra.extend(bundle.problems.iter().cloned());
            extra.extend(missing_dependencies(ws, id));
        }
        extra.extend(ws.library.problems.iter().cloned());
        let mut documents: Vec<Document> = Vec::new();
        for (path, diagnostic) in extra {
            let mut diagnostics = vec![diagnostic];
            ws.severities.apply(&mut diagnostics);
            let Some(diagnostic) = diagnostics.pop() else {
                continue;
            };
            match documents.iter_mut().find(|d| d.path == path) {
                Some(document) => document.diagnostics.push(diagnostic),
                None => {
                    let text = ws
                        .bundles
                        .iter()
                        .filter_map(|b| b.manifest_file.as_ref())
                        .chain(texts.iter())
                        .find(|(p, _)| *p == path)
                        .map(|(_, text)| text.clone())
                        .unwrap_or_else(|| Arc::from(""));
                    documents.push(Document {
                        path,
                        line_index: Arc::new(LineIndex::new(&text)),
                        text,
                        diagnostics: vec![diagnostic],
                    });
                }
            }
        }
        for document in &mut documents {
            lf_syntax::diagnostic::sort(&mut document.diagnostics);
        }
        documents
    }
}

/// LF5015: with a library path, a dependency that is neither a workspace bundle nor a library
/// bundle.
fn missing_dependencies(ws: &Workspace, id: BundleId) -> Vec<(PathBuf, Diagnostic)> {
    let bundle = ws.bundle(id);
    let Some((path, text)) = &bundle.manifest_file else {
        return Vec::new();
    };
    if ws.library.is_empty() {
        return Vec::new();
    }
    bundle
        .manifest
        .dependencies
        .iter()
        .filter(|d| !ws.bundles.iter().any(|b| &b.name == *d) && !ws.library.bundles.contains(*d))
        .map(|d| {
            let quoted = format!("\"{d}\"");
            let span = text
                .find(&quoted)
                .map(|at| Span::new(at as u32, (at + quoted.len()) as u32))
                .unwrap_or_default();
            let diagnostic = Diagnostic::new(
                Code::LF5015,
                span,
                format!("dependency `{d}` not found in the workspace or on the library path"),
            );
            (path.clone(), diagnostic)
        })
        .collect()
}

/// What the Desk rules need to know about a file's bundle.
fn bundle_info(ws: &Workspace, id: BundleId) -> crate::desk::BundleInfo {
    let bundle = ws.bundle(id);
    crate::desk::BundleInfo {
        name: bundle.name.clone(),
        dependencies: bundle.manifest.dependencies.clone(),
        resources: bundle.resources.clone(),
        workspace_bundles: ws
            .bundles()
            .filter(|(other, b)| *other != id && b.kind == BundleKind::Folder)
            .map(|(_, b)| (b.name.clone(), b.resources.clone()))
            .collect(),
    }
}

/// Where each static link of file `id` leads (§4.4), in source order.
fn resolve_links(ws: &Workspace, index: &LinkIndex, id: FileId) -> Vec<LinkInfo> {
    let Some(file) = ws.file(id) else {
        return Vec::new();
    };
    index
        .links(id)
        .iter()
        .map(|link| {
            let target = match index.resolve(ws, file.bundle, &link.target).found {
                Found::File(other) => match ws.file(other) {
                    Some(f) => LinkTarget::File {
                        file: other,
                        path: f.path.clone(),
                        root: f.root_span().unwrap_or_default(),
                    },
                    None => LinkTarget::Unresolved,
                },
                Found::Library => match ws.library.interface(&link.target).map(|i| i.origin) {
                    Some(Origin::Library { path, bundle })
                    | Some(Origin::Source { path, bundle }) => LinkTarget::Library { path, bundle },
                    None => LinkTarget::Unresolved,
                },
                Found::NotFound => LinkTarget::Unresolved,
            };
            LinkInfo {
                link: link.clone(),
                target,
            }
        })
        .collect()
}

/// How many cores one file's analysis may use: two when one file is analysed (an editor
/// waiting for an edit's diagnostics), one when the files themselves are spread over the cores.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Cores {
    One,
    Two,
}

/// The per-file pipeline: syntax, names and structure, links, types, Desk, Lua.
fn analyse(
    ws: &Workspace,
    index: &LinkIndex,
    scripts: Option<&ScriptCache>,
    id: FileId,
    cores: Cores,
) -> FileAnalysis {
    let Some(file) = ws.file(id) else {
        return FileAnalysis::default();
    };
    let source: &str = &file.text;
    // Dropped when this function returns if the workspace keeps no ASTs (drop_syntax).
    let parse = file.syntax();
    let ast_file: &ast::File = &parse.file;
    let machines = BundleMachines::new(ws, index, file.bundle, id);
    let mut diagnostics = parse.diagnostics.clone();
    let named = !ws
        .options
        .unnamed
        .iter()
        .any(|p| crate::fs::normalize(p) == file.path);
    let stem = named.then(|| file.stem());
    let links = resolve_links(ws, index, id);
    let resolved: Vec<(String, LinkTarget)> = links
        .iter()
        .map(|info| (info.link.target.clone(), info.target.clone()))
        .collect();
    // Desk's rules and Lua's verdicts on the scripts need no model.
    let independent = || {
        if ast_file.root.is_none() {
            return (Vec::new(), Vec::new());
        }
        let desk = crate::desk::check(ast_file, source, &bundle_info(ws, file.bundle));
        let machine = file.root_name().unwrap_or(file.stem()).to_string();
        let lua = match scripts {
            Some(cache) => crate::lua::check_cached(ast_file, source, &machine, cache),
            None => crate::lua::check(ast_file, source, &machine),
        };
        (desk, lua)
    };
    // The model and the rules that read it.
    let modelled = || {
        // One-shot runs keep no model: its rules need only scopes, references and the
        // scripts' findings. An editor's model builds its other occurrences when a request
        // first reads them.
        let model = match ws.options.drop_tokens {
            true => FileModel::build_for(ast_file, source, &machines, resolved, Audience::Check),
            false => {
                FileModel::build_deferred(parse.clone(), file.text.clone(), &machines, resolved)
            }
        };
        let names = crate::names::check(ast_file, source, stem, &machines, &model);
        let types = match ast_file.root {
            Some(_) => crate::types::check(ast_file, source, &machines, &model),
            None => Vec::new(),
        };
        (model, names, types)
    };
    let ((model, names, types), (desk, lua)) = match cores {
        Cores::One => (modelled(), independent()),
        Cores::Two => std::thread::scope(|scope| {
            let beside = scope.spawn(independent);
            let modelled = modelled();
            match beside.join() {
                Ok(independent) => (modelled, independent),
                Err(panic) => std::panic::resume_unwind(panic),
            }
        }),
    };
    // In the order the rules always ran: equal positions keep it after sorting.
    diagnostics.extend(names);
    diagnostics.extend(links::link_diagnostics(ws, index, id));
    if ast_file.root.is_some() {
        diagnostics.extend(types);
        diagnostics.extend(desk);
        diagnostics.extend(lua);
        diagnostics.extend(model.lua_diagnostics().iter().cloned());
    }
    ws.severities.apply(&mut diagnostics);
    lf_syntax::diagnostic::sort(&mut diagnostics);
    let model = (!ws.options.drop_tokens).then(|| Arc::new(model));
    FileAnalysis {
        diagnostics,
        links,
        model,
    }
}
