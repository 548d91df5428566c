//! The workspace model: the paths given → bundles → files, loaded through a [`FileAccess`].
//! All paths given together form one workspace, so links resolve across them (spec §4.4, §6.1).

use crate::{
    config::{ConfigError, ConfigFile, Severities},
    fs::{normalize, EntryKind, FileAccess},
    library::Library,
    links::Outline,
    manifest::{self, Manifest},
    services::Catalog,
};
use lf_syntax::{Code, Diagnostic, LineIndex, Parse, Span};
use std::{
    collections::HashMap,
    path::{Path, PathBuf},
    sync::Arc,
};

/// Index of a `.lf` file in a [`Workspace`]; stable while the workspace lives.
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub struct FileId(pub u32);

/// Index of a bundle in a [`Workspace`].
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub struct BundleId(pub u32);

/// How the workspace is configured.
#[derive(Clone, Debug, Default)]
pub struct Options {
    /// Library folders in search order (`--lib-path`, then `LFC_LIB_PATH`).
    pub lib_path: Vec<PathBuf>,
    /// Severity overrides from the command line; they win over `lfc.toml`.
    pub severities: Severities,
    /// Read `[lints]` from an `lfc.toml` in the first given folder or one of its ancestors.
    pub read_config_file: bool,
    /// Files whose name means nothing (stdin without a name): no file-name rules (LF1001/LF1002).
    pub unnamed: Vec<PathBuf>,
    /// Forget what only an editor needs: each file's token stream after parsing (the CLI needs
    /// only the AST; the language server keeps tokens for highlighting; saves about half the
    /// memory) and its semantic model once its checks ran (`FileAnalysis::model` is `None`).
    pub drop_tokens: bool,
    /// Keep no AST after loading (a one-shot check): each file is parsed once to read its
    /// [`Outline`], and again by its own analysis, which drops it when its rules ran. At most
    /// one AST per core is alive instead of every file's (the AST is ~5 × the source text).
    pub drop_syntax: bool,
}

impl Options {
    /// Options whose library path is `lib_path` (the command line's or the editor's folders)
    /// followed by the folders of `LFC_LIB_PATH`: the one place the environment is read.
    pub fn from_env(lib_path: Vec<PathBuf>) -> Options {
        let mut lib_path = lib_path;
        if let Some(value) = std::env::var_os("LFC_LIB_PATH") {
            lib_path.extend(crate::library::paths_from_env(&value.to_string_lossy()));
        }
        Options {
            lib_path,
            ..Options::default()
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    #[error("`{0}` does not exist")]
    Missing(PathBuf),
    #[error("`{0}` is neither a .lf file, a bundle folder nor a workspace folder")]
    NotSource(PathBuf),
    #[error("cannot read `{path}`: {error}")]
    Io {
        path: PathBuf,
        error: std::io::Error,
    },
    #[error("{path}: {error}")]
    Config { path: PathBuf, error: ConfigError },
}

/// A `.lf` file with its text and parse.
#[derive(Clone, Debug)]
pub struct SourceFile {
    /// The path as found (relative when given relative), normalised.
    pub path: PathBuf,
    pub bundle: BundleId,
    /// Whether the user asked for this file (its diagnostics are reported); other files are
    /// context that links resolve against.
    pub requested: bool,
    pub text: Arc<str>,
    pub line_index: Arc<LineIndex>,
    /// `None` after loading with [`Options::drop_syntax`]: [`SourceFile::syntax`] parses again.
    parse: Option<Arc<Parse>>,
    /// What links need of the AST (links, declared interface, root name), kept either way.
    pub(crate) outline: Arc<Outline>,
    /// Changes whenever the text is re-read (unique within the workspace).
    pub revision: u64,
}

impl SourceFile {
    /// The file name without `.lf`.
    pub fn stem(&self) -> &str {
        self.path.file_stem().and_then(|s| s.to_str()).unwrap_or("")
    }

    /// The root state's name, if the file has one.
    pub fn root_name(&self) -> Option<&str> {
        self.outline.root.as_ref().map(|(name, _)| name.as_str())
    }

    /// The span of the root state's name, if the file has one.
    pub fn root_span(&self) -> Option<Span> {
        self.outline.root.as_ref().map(|(_, span)| *span)
    }

    /// The file's parse: the one kept since loading, or (after [`Options::drop_syntax`]) a
    /// new parse of the same text, without tokens, which the caller drops when done.
    pub fn syntax(&self) -> Arc<Parse> {
        match &self.parse {
            Some(parse) => parse.clone(),
            None => {
                let mut parse = lf_syntax::parse(&self.text);
                parse.tokens = Vec::new();
                Arc::new(parse)
            }
        }
    }
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum BundleKind {
    /// A folder with `manifest.json` and/or `sources/`.
    Folder,
    /// The `.lf` files of a folder that is not a bundle (single-file mode, spec §4.4).
    Loose,
}

/// A bundle: a folder of sources with a manifest, or a loose folder of `.lf` files.
#[derive(Clone, Debug)]
pub struct Bundle {
    pub name: String,
    pub dir: PathBuf,
    pub kind: BundleKind,
    /// The manifest file's path and text, when it exists.
    pub manifest_file: Option<(PathBuf, Arc<str>)>,
    pub manifest: Manifest,
    /// Problems of the bundle itself: manifest rules (against the manifest file), LF5001
    /// (against the folder) and LF5013 (against the ignored file).
    pub problems: Vec<(PathBuf, Diagnostic)>,
    pub files: Vec<FileId>,
    /// Paths under `resources/`, `/`-separated, sorted.
    pub resources: Vec<String>,
    /// Whether the whole bundle was asked for (its manifest problems are reported).
    pub requested: bool,
    /// Set when the bundle was not given but found beside the bundle named here, which declares
    /// it as a dependency (the parent folder is taken as the workspace).
    pub beside: Option<String>,
}

/// Where a declared dependency was found (`lfc check --verbose` prints it).
#[derive(Clone, PartialEq, Eq, Debug)]
pub enum DependencyFound {
    /// Among the paths given (or the bundles of their workspace folders).
    Workspace(PathBuf),
    /// In the parent folder of the bundle that declares it.
    Beside(PathBuf),
    /// On the library path.
    Library,
    Missing,
}

/// Loaded files and bundles; analysis lives in [`crate::Analysis`].
pub struct Workspace {
    pub(crate) access: Arc<dyn FileAccess>,
    pub(crate) options: Options,
    /// Command-line severities over the `lfc.toml` ones.
    pub(crate) severities: Severities,
    pub(crate) config_file: Option<PathBuf>,
    pub(crate) files: Vec<Option<SourceFile>>,
    pub(crate) bundles: Vec<Bundle>,
    pub(crate) library: Library,
    pub(crate) next_revision: u64,
    /// What each bundle's scripts know of services (by bundle index; `services::load`).
    pub(crate) services: Vec<Arc<Catalog>>,
}

const SKIPPED_DIRS: &[&str] = &["target", "node_modules"];
const MAX_DEPTH: usize = 24;

impl Workspace {
    /// Loads every path (files, bundle folders, workspace folders) into one workspace.
    pub fn load(
        access: Arc<dyn FileAccess>,
        paths: &[PathBuf],
        options: Options,
    ) -> Result<Workspace, LoadError> {
        let mut loader = Loader {
            access: access.as_ref(),
            bundles: Vec::new(),
            pending: Pending::default(),
        };
        for path in paths {
            loader.add(&normalize(path))?;
        }
        let library = Library::scan(access.as_ref(), &options.lib_path);
        loader.add_declared_dependencies(&library);
        let Loader {
            mut bundles,
            pending,
            ..
        } = loader;
        let pending = pending.files;

        let parsed = parse_all(access.as_ref(), &pending, &options);
        let mut files = Vec::with_capacity(parsed.len());
        for (index, (pending, file)) in pending.into_iter().zip(parsed).enumerate() {
            let Loaded {
                text,
                line_index,
                parse,
                outline,
            } = match file {
                Ok(file) => file,
                // A file too large to address is refused even inside a folder: skipping it
                // would check the workspace without it and say nothing.
                Err(error)
                    if pending.requested || error.kind() == std::io::ErrorKind::FileTooLarge =>
                {
                    return Err(LoadError::Io {
                        path: pending.path.clone(),
                        error,
                    });
                }
                Err(_) => {
                    files.push(None);
                    continue;
                }
            };
            bundles[pending.bundle.0 as usize]
                .files
                .push(FileId(index as u32));
            files.push(Some(SourceFile {
                line_index,
                text,
                parse,
                outline,
                path: pending.path,
                bundle: pending.bundle,
                requested: pending.requested,
                revision: index as u64,
            }));
        }
        let next_revision = files.len() as u64;

        let (config_file, mut severities) = if options.read_config_file {
            find_config(access.as_ref(), paths)?
        } else {
            (None, Severities::default())
        };
        severities.extend(&options.severities);
        let services = crate::services::load(access.as_ref(), &bundles);
        Ok(Workspace {
            access,
            options,
            severities,
            config_file,
            files,
            bundles,
            library,
            next_revision,
            services,
        })
    }

    /// The `.lf` files that [`Workspace::load`] of `paths` would hold, found by the same walk
    /// (bundles' `sources/`, loose folders, the same skipped folders and depth) without parsing
    /// them: the language server's file set for navigation, so that it and the diagnostics see
    /// the same files. Paths that do not exist are skipped. Sorted.
    pub fn source_paths(access: &dyn FileAccess, paths: &[PathBuf]) -> Vec<PathBuf> {
        let mut loader = Loader {
            access,
            bundles: Vec::new(),
            pending: Pending::default(),
        };
        for path in paths {
            // A missing or unreadable root contributes nothing; load() reports it.
            let _ = loader.add(&normalize(path));
        }
        let mut found: Vec<PathBuf> = loader.pending.files.into_iter().map(|p| p.path).collect();
        found.sort();
        found.dedup();
        found
    }

    /// The file access the workspace reads through.
    pub fn access(&self) -> &Arc<dyn FileAccess> {
        &self.access
    }

    pub fn options(&self) -> &Options {
        &self.options
    }

    /// The effective severity overrides (`lfc.toml`, then the command line).
    pub fn severities(&self) -> &Severities {
        &self.severities
    }

    /// The `lfc.toml` that was read, if any.
    pub fn config_file(&self) -> Option<&Path> {
        self.config_file.as_deref()
    }

    pub fn file(&self, id: FileId) -> Option<&SourceFile> {
        self.files.get(id.0 as usize)?.as_ref()
    }

    /// Every live file with its id, in load order (bundles in path order, files by name).
    pub fn files(&self) -> impl Iterator<Item = (FileId, &SourceFile)> {
        self.files
            .iter()
            .enumerate()
            .filter_map(|(i, f)| Some((FileId(i as u32), f.as_ref()?)))
    }

    /// The file at `path` (compared after normalisation).
    pub fn file_id(&self, path: &Path) -> Option<FileId> {
        let path = normalize(path);
        self.files().find(|(_, f)| f.path == path).map(|(id, _)| id)
    }

    pub fn bundle(&self, id: BundleId) -> &Bundle {
        &self.bundles[id.0 as usize]
    }

    /// Every declared dependency of every bundle that was asked for, with where it was found:
    /// `(bundle, dependency, found)`, in bundle order.
    pub fn dependency_locations(&self) -> Vec<(String, String, DependencyFound)> {
        let mut out = Vec::new();
        for bundle in self.bundles.iter().filter(|b| b.requested) {
            for dependency in &bundle.manifest.dependencies {
                let loaded = self.bundles.iter().find(|b| &b.name == dependency);
                let found = match loaded {
                    Some(found) if found.beside.is_some() => {
                        DependencyFound::Beside(found.dir.clone())
                    }
                    Some(found) => DependencyFound::Workspace(found.dir.clone()),
                    None if self.library.bundles.contains(dependency) => DependencyFound::Library,
                    None => DependencyFound::Missing,
                };
                out.push((bundle.name.clone(), dependency.clone(), found));
            }
        }
        out
    }

    pub fn bundles(&self) -> impl Iterator<Item = (BundleId, &Bundle)> {
        self.bundles
            .iter()
            .enumerate()
            .map(|(i, b)| (BundleId(i as u32), b))
    }

    /// The bundle whose folder is `dir`.
    pub fn bundle_at(&self, dir: &Path) -> Option<BundleId> {
        let dir = normalize(dir);
        self.bundles().find(|(_, b)| b.dir == dir).map(|(id, _)| id)
    }

    pub fn library(&self) -> &Library {
        &self.library
    }

    /// What the scripts of `bundle` know of services (descriptors, worlds).
    pub fn services(&self, bundle: BundleId) -> Arc<Catalog> {
        self.services
            .get(bundle.0 as usize)
            .cloned()
            .unwrap_or_default()
    }

    /// Reads the services of every bundle again (descriptors and worlds are small).
    fn reload_services(&mut self) {
        self.services = crate::services::load(self.access.as_ref(), &self.bundles);
    }

    /// Whether a change of `path` can change what scripts know of services: a descriptor or
    /// a TOML file (a world or a test file).
    fn is_service_file(path: &Path) -> bool {
        matches!(
            path.extension().and_then(|e| e.to_str()),
            Some("op" | "ev" | "toml")
        ) && path.file_name().and_then(|n| n.to_str()) != Some("lfc.toml")
    }

    /// Re-reads one path after a change on disk or in a buffer: a `.lf` file (changed, created
    /// or deleted), a `manifest.json`, or a RaceCom descriptor or world (`.op`, `.ev`, `.toml`).
    /// Returns whether anything in the workspace changed.
    /// Call [`crate::Analysis::refresh`] afterwards to learn which files need re-analysis.
    pub fn reload(&mut self, path: &Path) -> bool {
        let path = normalize(path);
        if Workspace::is_service_file(&path) {
            let before = self.services.clone();
            self.reload_services();
            return before != self.services;
        }
        if path.file_name().and_then(|n| n.to_str()) == Some("manifest.json") {
            let Some(dir) = path.parent() else {
                return false;
            };
            let Some(bundle) = self.bundle_at(dir) else {
                return false;
            };
            let b = &mut self.bundles[bundle.0 as usize];
            let (file, manifest, problems) = read_manifest(self.access.as_ref(), &b.dir, &b.name);
            b.manifest_file = file;
            b.manifest = manifest;
            b.problems.retain(|(_, d)| !is_manifest_code(d.code));
            b.problems.extend(problems);
            return true;
        }
        if path.extension().and_then(|e| e.to_str()) != Some("lf") {
            return false;
        }
        let exists = self.access.kind(&path) == Some(EntryKind::File);
        match self.file_id(&path) {
            Some(id) if !exists => {
                let bundle = self.files[id.0 as usize].as_ref().map(|f| f.bundle);
                self.files[id.0 as usize] = None;
                if let Some(bundle) = bundle {
                    self.bundles[bundle.0 as usize].files.retain(|f| *f != id);
                }
                true
            }
            Some(id) => {
                let Some(loaded) = read_and_parse(self.access.as_ref(), &path) else {
                    return false;
                };
                let revision = self.bump();
                if let Some(file) = self.files[id.0 as usize].as_mut() {
                    file.revision = revision;
                    file.line_index = loaded.line_index;
                    file.text = loaded.text;
                    file.parse = loaded.parse;
                    file.outline = loaded.outline;
                }
                true
            }
            None if exists => {
                let Some(bundle) = self.bundle_for_new_file(&path) else {
                    return false;
                };
                let Some(Loaded {
                    text,
                    line_index,
                    parse,
                    outline,
                }) = read_and_parse(self.access.as_ref(), &path)
                else {
                    return false;
                };
                let id = FileId(self.files.len() as u32);
                let requested = self.bundles[bundle.0 as usize].requested;
                let revision = self.bump();
                self.files.push(Some(SourceFile {
                    path,
                    bundle,
                    requested,
                    revision,
                    line_index,
                    text,
                    parse,
                    outline,
                }));
                let files = &mut self.bundles[bundle.0 as usize].files;
                files.push(id);
                true
            }
            None => false,
        }
    }

    /// Adds a path to the workspace after loading (an editor opening a file outside it).
    pub fn add_path(&mut self, path: &Path) -> Result<Vec<FileId>, LoadError> {
        let path = normalize(path);
        let mut loader = Loader {
            access: self.access.as_ref(),
            bundles: std::mem::take(&mut self.bundles),
            pending: Pending::default(),
        };
        let result = loader.add(&path);
        let Loader {
            bundles, pending, ..
        } = loader;
        let pending = pending.files;
        self.bundles = bundles;
        result?;
        self.reload_services();
        let mut added = Vec::new();
        for pending in pending {
            if let Some(id) = self.file_id(&pending.path) {
                if pending.requested {
                    if let Some(f) = self.files[id.0 as usize].as_mut() {
                        f.requested = true;
                    }
                }
                continue;
            }
            let Some(Loaded {
                text,
                line_index,
                parse,
                outline,
            }) = read_and_parse(self.access.as_ref(), &pending.path)
            else {
                continue;
            };
            let id = FileId(self.files.len() as u32);
            self.bundles[pending.bundle.0 as usize].files.push(id);
            let revision = self.bump();
            self.files.push(Some(SourceFile {
                path: pending.path,
                bundle: pending.bundle,
                requested: pending.requested,
                revision,
                line_index,
                text,
                parse,
                outline,
            }));
            added.push(id);
        }
        Ok(added)
    }

    fn bump(&mut self) -> u64 {
        self.next_revision += 1;
        self.next_revision
    }

    fn bundle_for_new_file(&self, path: &Path) -> Option<BundleId> {
        let dir = path.parent()?;
        if let Some(id) = self.bundle_at(dir) {
            if self.bundle(id).kind == BundleKind::Loose {
                return Some(id);
            }
        }
        if dir.file_name()?.to_str()? == "sources" {
            let id = self.bundle_at(dir.parent()?)?;
            return (self.bundle(id).kind == BundleKind::Folder).then_some(id);
        }
        None
    }
}

fn is_manifest_code(code: Code) -> bool {
    matches!(
        code,
        Code::LF5001
            | Code::LF5002
            | Code::LF5003
            | Code::LF5004
            | Code::LF5005
            | Code::LF5006
            | Code::LF5007
            | Code::LF5008
            | Code::LF5017
    )
}

struct PendingFile {
    path: PathBuf,
    bundle: BundleId,
    requested: bool,
}

/// The files found so far, in the order found, each once. Indexed by path: a workspace of a
/// thousand files asked `any()` over the list for each new one, a quadratic walk of path
/// components on the loader's one thread.
#[derive(Default)]
struct Pending {
    files: Vec<PendingFile>,
    index: HashMap<PathBuf, usize>,
}

impl Pending {
    /// Queues `path` unless it is queued already; returns its entry either way.
    fn add(&mut self, path: PathBuf, bundle: BundleId, requested: bool) -> &mut PendingFile {
        let next = self.files.len();
        let at = *self.index.entry(path.clone()).or_insert(next);
        if at == next {
            self.files.push(PendingFile {
                path,
                bundle,
                requested,
            });
        }
        &mut self.files[at]
    }
}

struct Loader<'a> {
    access: &'a dyn FileAccess,
    bundles: Vec<Bundle>,
    pending: Pending,
}

impl Loader<'_> {
    fn add(&mut self, path: &Path) -> Result<(), LoadError> {
        match self.access.kind(path) {
            None => Err(LoadError::Missing(path.to_path_buf())),
            Some(EntryKind::File) => self.add_file(path),
            Some(EntryKind::Dir) => {
                if is_bundle_dir(self.access, path) {
                    self.add_bundle(path, BundleKind::Folder, true);
                    return Ok(());
                }
                if dir_name(path) == "sources" {
                    if let Some(parent) = path.parent() {
                        self.add_bundle(&normalize(parent), BundleKind::Folder, true);
                        return Ok(());
                    }
                }
                self.walk(path, 0);
                Ok(())
            }
        }
    }

    fn add_file(&mut self, path: &Path) -> Result<(), LoadError> {
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
        let parent = path
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .map(Path::to_path_buf)
            .unwrap_or_else(|| PathBuf::from("."));
        if name == "manifest.json" {
            self.add_bundle(&parent, BundleKind::Folder, true);
            return Ok(());
        }
        if !name.ends_with(".lf") {
            return Err(LoadError::NotSource(path.to_path_buf()));
        }
        let bundle = match parent.parent() {
            Some(grand) if dir_name(&parent) == "sources" => {
                let grand = if grand.as_os_str().is_empty() {
                    PathBuf::from(".")
                } else {
                    grand.to_path_buf()
                };
                let id = self.add_bundle(&grand, BundleKind::Folder, false);
                self.add_sibling_bundles(&grand);
                id
            }
            _ if is_bundle_dir(self.access, &parent) => {
                // A .lf beside manifest.json: not a source (LF5013), but checked as asked,
                // with the folder as its bundle.
                self.add_bundle(&parent, BundleKind::Folder, false)
            }
            _ => self.add_bundle(&parent, BundleKind::Loose, false),
        };
        self.pending.add(path.to_path_buf(), bundle, true).requested = true;
        Ok(())
    }

    /// Declared dependencies that are neither loaded nor on the library path are looked up in
    /// the parent folder of the bundle that declares them (its workspace), as context only:
    /// `lfc check pick_and_place` then sees `motion_lib` beside it, as `lfc check .` does.
    /// Dependencies of bundles found this way are looked up the same way.
    fn add_declared_dependencies(&mut self, library: &Library) {
        let mut index = 0;
        while index < self.bundles.len() {
            let bundle = &self.bundles[index];
            index += 1;
            if bundle.kind != BundleKind::Folder {
                continue;
            }
            let Some(parent) = bundle.dir.parent() else {
                continue;
            };
            let parent = if parent.as_os_str().is_empty() {
                PathBuf::from(".")
            } else {
                parent.to_path_buf()
            };
            let declarer = bundle.name.clone();
            for dependency in bundle.manifest.dependencies.clone() {
                // Only plain folder names: a dependency is a bundle name, never a path.
                let plain = !dependency.is_empty()
                    && dependency != "."
                    && dependency != ".."
                    && !dependency.contains(['/', '\\']);
                let known = self.bundles.iter().any(|b| b.name == dependency)
                    || library.bundles.contains(&dependency);
                if !plain || known {
                    continue;
                }
                let candidate = normalize(&parent.join(&dependency));
                if is_bundle_dir(self.access, &candidate) {
                    let id = self.add_bundle(&candidate, BundleKind::Folder, false);
                    self.bundles[id.0 as usize].beside = Some(declarer.clone());
                }
            }
        }
    }

    /// A file given alone sees the other bundles of its workspace folder (the folder holding its
    /// bundle), as context only.
    fn add_sibling_bundles(&mut self, bundle_dir: &Path) {
        let Some(parent) = bundle_dir.parent() else {
            return;
        };
        let parent = if parent.as_os_str().is_empty() {
            PathBuf::from(".")
        } else {
            parent.to_path_buf()
        };
        let Ok(entries) = self.access.read_dir(&parent) else {
            return;
        };
        for entry in entries {
            if entry.kind != EntryKind::Dir || entry.name.starts_with('.') {
                continue;
            }
            let sub = normalize(&parent.join(&entry.name));
            if sub != normalize(bundle_dir) && is_bundle_dir(self.access, &sub) {
                self.add_bundle(&sub, BundleKind::Folder, false);
            }
        }
    }

    fn walk(&mut self, dir: &Path, depth: usize) {
        if depth > MAX_DEPTH {
            return;
        }
        let Ok(entries) = self.access.read_dir(dir) else {
            return;
        };
        if entries
            .iter()
            .any(|e| e.kind == EntryKind::File && e.name.ends_with(".lf"))
        {
            self.add_bundle(dir, BundleKind::Loose, true);
        }
        for entry in entries {
            if entry.kind != EntryKind::Dir
                || entry.name.starts_with('.')
                || SKIPPED_DIRS.contains(&entry.name.as_str())
            {
                continue;
            }
            let sub = normalize(&dir.join(&entry.name));
            if is_bundle_dir(self.access, &sub) {
                self.add_bundle(&sub, BundleKind::Folder, true);
            } else {
                self.walk(&sub, depth + 1);
            }
        }
    }

    /// Adds (or finds) the bundle at `dir` and queues its files. `requested`: the whole bundle
    /// was asked for.
    fn add_bundle(&mut self, dir: &Path, kind: BundleKind, requested: bool) -> BundleId {
        let dir = normalize(dir);
        if let Some(index) = self.bundles.iter().position(|b| b.dir == dir) {
            let id = BundleId(index as u32);
            if requested && !self.bundles[index].requested {
                self.bundles[index].requested = true;
                for pending in self.pending.files.iter_mut().filter(|p| p.bundle == id) {
                    pending.requested = true;
                }
            }
            return id;
        }
        let id = BundleId(self.bundles.len() as u32);
        let name = bundle_name(&dir);
        let mut bundle = Bundle {
            name: name.clone(),
            dir: dir.clone(),
            kind,
            manifest_file: None,
            manifest: Manifest::default(),
            problems: Vec::new(),
            files: Vec::new(),
            resources: Vec::new(),
            requested,
            beside: None,
        };
        let sources: Vec<PathBuf> = match kind {
            BundleKind::Loose => lf_files(self.access, &dir),
            BundleKind::Folder => {
                let (file, manifest, problems) = read_manifest(self.access, &dir, &name);
                bundle.manifest_file = file;
                bundle.manifest = manifest;
                bundle.problems = problems;
                bundle.resources = list_resources(self.access, &dir.join("resources"));
                let mut sources = Vec::new();
                let sources_dir = dir.join("sources");
                if let Ok(entries) = self.access.read_dir(&sources_dir) {
                    for entry in entries {
                        if entry.name.starts_with('.') {
                            continue;
                        }
                        let path = normalize(&sources_dir.join(&entry.name));
                        if entry.kind == EntryKind::File && entry.name.ends_with(".lf") {
                            sources.push(path);
                        } else {
                            bundle.problems.push((path.clone(), ignored(&path)));
                        }
                    }
                }
                for stray in lf_files(self.access, &dir) {
                    bundle.problems.push((stray.clone(), ignored(&stray)));
                }
                sources
            }
        };
        for path in sources {
            self.pending.add(path, id, requested);
        }
        self.bundles.push(bundle);
        id
    }
}

fn ignored(path: &Path) -> Diagnostic {
    Diagnostic::new(
        Code::LF5013,
        Span::empty(0),
        format!(
            "`{}` is ignored: only `sources/*.lf` compile",
            path.display()
        ),
    )
}

fn dir_name(path: &Path) -> &str {
    path.file_name().and_then(|n| n.to_str()).unwrap_or("")
}

/// The bundle name: the folder's name (for `.`, the name of the current directory).
fn bundle_name(dir: &Path) -> String {
    if let Some(name) = dir.file_name().and_then(|n| n.to_str()) {
        return name.to_string();
    }
    std::env::current_dir()
        .ok()
        .and_then(|cwd| cwd.join(dir).canonicalize().ok())
        .and_then(|p| p.file_name().and_then(|n| n.to_str()).map(str::to_string))
        .unwrap_or_else(|| "bundle".to_string())
}

/// A bundle folder holds `manifest.json` or `sources/` (spec §6.1).
pub(crate) fn is_bundle_dir(access: &dyn FileAccess, dir: &Path) -> bool {
    access.kind(&dir.join("manifest.json")) == Some(EntryKind::File)
        || access.kind(&dir.join("sources")) == Some(EntryKind::Dir)
}

fn lf_files(access: &dyn FileAccess, dir: &Path) -> Vec<PathBuf> {
    access
        .read_dir(dir)
        .map(|entries| {
            entries
                .into_iter()
                .filter(|e| e.kind == EntryKind::File && e.name.ends_with(".lf"))
                .map(|e| normalize(&dir.join(e.name)))
                .collect()
        })
        .unwrap_or_default()
}

fn list_resources(access: &dyn FileAccess, dir: &Path) -> Vec<String> {
    fn walk(
        access: &dyn FileAccess,
        dir: &Path,
        prefix: &str,
        out: &mut Vec<String>,
        depth: usize,
    ) {
        if depth > MAX_DEPTH {
            return;
        }
        let Ok(entries) = access.read_dir(dir) else {
            return;
        };
        for entry in entries {
            if entry.name.starts_with('.') {
                continue;
            }
            let path = format!("{prefix}{}", entry.name);
            match entry.kind {
                EntryKind::File => out.push(path),
                EntryKind::Dir => walk(
                    access,
                    &dir.join(&entry.name),
                    &format!("{path}/"),
                    out,
                    depth + 1,
                ),
            }
        }
    }
    let mut out = Vec::new();
    walk(access, dir, "", &mut out, 0);
    out.sort();
    out
}

type ManifestRead = (
    Option<(PathBuf, Arc<str>)>,
    Manifest,
    Vec<(PathBuf, Diagnostic)>,
);

fn read_manifest(access: &dyn FileAccess, dir: &Path, name: &str) -> ManifestRead {
    let path = normalize(&dir.join("manifest.json"));
    match access.read(&path) {
        Ok(bytes) => {
            let text: Arc<str> = String::from_utf8_lossy(&bytes).into();
            let (manifest, diagnostics) = manifest::parse(&text, name);
            let problems = diagnostics.into_iter().map(|d| (path.clone(), d)).collect();
            (Some((path, text)), manifest, problems)
        }
        Err(_) => {
            let diagnostic = Diagnostic::new(
                Code::LF5001,
                Span::empty(0),
                format!("bundle `{name}` has no manifest.json"),
            );
            (
                None,
                Manifest::default(),
                vec![(dir.to_path_buf(), diagnostic)],
            )
        }
    }
}

/// A file as read: its text and lines, its parse (unless dropped) and its outline.
struct Loaded {
    text: Arc<str>,
    line_index: Arc<LineIndex>,
    parse: Option<Arc<Parse>>,
    outline: Arc<Outline>,
}

fn read_and_parse(access: &dyn FileAccess, path: &Path) -> Option<Loaded> {
    read_and_parse_with(access, path, &Options::default()).ok()
}

fn read_and_parse_with(
    access: &dyn FileAccess,
    path: &Path,
    options: &Options,
) -> std::io::Result<Loaded> {
    if let Some(parsed) = access.parsed(path) {
        let outline = Arc::new(Outline::of(&parsed.parse.file));
        return Ok(Loaded {
            text: parsed.text,
            line_index: parsed.line_index,
            parse: (!options.drop_syntax).then_some(parsed.parse),
            outline,
        });
    }
    let bytes = access.read(path)?;
    let mut parse = lf_syntax::parse_bytes(&bytes);
    if options.drop_tokens {
        parse.tokens = Vec::new();
    }
    let (text, valid_utf8): (Arc<str>, bool) = match String::from_utf8(bytes) {
        Ok(text) => (text.into(), true),
        Err(error) => (String::from_utf8_lossy(error.as_bytes()).into(), false),
    };
    let outline = Arc::new(Outline::of(&parse.file));
    // Text that is not UTF-8 keeps its parse (LF0001, an empty AST): parsing the lossy text
    // again would give a different answer.
    let parse = (!options.drop_syntax || !valid_utf8).then(|| Arc::new(parse));
    Ok(Loaded {
        line_index: Arc::new(LineIndex::new(&text)),
        text,
        parse,
        outline,
    })
}

/// Reads and parses files on all cores, keeping their order.
fn parse_all(
    access: &dyn FileAccess,
    pending: &[PendingFile],
    options: &Options,
) -> Vec<std::io::Result<Loaded>> {
    crate::parallel::map(pending, |p| read_and_parse_with(access, &p.path, options))
}

/// Looks for `lfc.toml` in the first given folder (or a file's folder) and its ancestors.
fn find_config(
    access: &dyn FileAccess,
    paths: &[PathBuf],
) -> Result<(Option<PathBuf>, Severities), LoadError> {
    let Some(first) = paths.first() else {
        return Ok((None, Severities::default()));
    };
    let first = normalize(first);
    let start = if access.kind(&first) == Some(EntryKind::Dir) {
        first
    } else {
        first
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .map(Path::to_path_buf)
            .unwrap_or_else(|| PathBuf::from("."))
    };
    let config = |(path, error)| LoadError::Config { path, error };
    let Some(file) = ConfigFile::find(access, &start).map_err(config)? else {
        return Ok((None, Severities::default()));
    };
    let severities = file
        .lints()
        .map_err(|error| config((file.path.clone(), error)))?;
    Ok((Some(file.path), severities))
}
