//! What the checker reads of a workspace for services: the worlds of each bundle's `tests/`
//! folder (the test files there and the worlds they name) — only which services they bind to
//! descriptor folders and which operations and events they name; lf-run reads the rest and
//! reports malformed worlds (a TOML file the checker cannot read binds nothing) — and the
//! descriptors of the bundle's app folder.

use super::{BoundService, Catalog, DescriptorError, Descriptors, Kind, Named, Problem};
use crate::fs::{normalize, EntryKind, FileAccess};
use crate::workspace::Bundle;
use lf_syntax::{Code, Diagnostic, Span};
use std::collections::{BTreeSet, HashMap};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// How deep `tests/` and `services/` folders are walked.
const MAX_DEPTH: usize = 8;
/// How many folders above a bundle its app folder (the one holding `services/`) may be:
/// Franka's `<app>/statemachines/bundles/<bundle>` is three.
const APP_LEVELS: usize = 3;

/// The catalog of each bundle, in bundle order.
pub(crate) fn load(access: &dyn FileAccess, bundles: &[Bundle]) -> Vec<Arc<Catalog>> {
    let mut folders = Folders {
        access,
        read: HashMap::new(),
    };
    bundles
        .iter()
        .map(|bundle| Arc::new(catalog(&mut folders, &bundle.dir)))
        .collect()
}

/// Descriptor folders read so far (a folder several bundles see is read once).
struct Folders<'a> {
    access: &'a dyn FileAccess,
    read: HashMap<PathBuf, (Descriptors, Vec<DescriptorError>)>,
}

impl Folders<'_> {
    fn get(&mut self, folder: &Path) -> &(Descriptors, Vec<DescriptorError>) {
        let access = self.access;
        self.read.entry(folder.to_path_buf()).or_insert_with(|| {
            let mut descriptors = Descriptors::default();
            let problems = descriptors.add_folder(access, folder);
            (descriptors, problems)
        })
    }
}

/// A world's binding of one service: the folders in the order given, and where each was named.
struct Binding {
    world: PathBuf,
    folders: Vec<(PathBuf, FolderEntry)>,
}

/// Where a world names a folder: the world file, its text and the span of the string.
#[derive(Clone)]
struct FolderEntry {
    world: PathBuf,
    text: Arc<str>,
    span: Span,
}

fn catalog(folders: &mut Folders, dir: &Path) -> Catalog {
    let mut catalog = Catalog::default();
    let bindings = read_worlds(folders.access, dir, &mut catalog);
    let mut bound_folders = BTreeSet::new();
    for (service, binding) in bindings {
        bound_folders.extend(binding.folders.iter().map(|(folder, _)| folder.clone()));
        let bound = bind(folders, service, binding, &mut catalog.problems);
        catalog.bound.push(bound);
    }
    catalog.unbound = Arc::new(unbound(folders, dir, &bound_folders, &mut catalog.problems));
    catalog
}

/// Reads the TOML files of `dir/tests` and the worlds they name (each once): the names they
/// give go into `catalog`, the bindings are returned in the order first seen.
fn read_worlds(
    access: &dyn FileAccess,
    dir: &Path,
    catalog: &mut Catalog,
) -> Vec<(String, Binding)> {
    let mut bindings: Vec<(String, Binding)> = Vec::new();
    let mut queue = toml_files(access, &dir.join("tests"));
    queue.reverse();
    let mut seen = BTreeSet::new();
    while let Some(path) = queue.pop() {
        if !seen.insert(path.clone()) {
            continue;
        }
        let Some(text) = access
            .read(&path)
            .ok()
            .and_then(|b| String::from_utf8(b).ok())
        else {
            continue;
        };
        let Ok(table) = text.parse::<toml::Table>() else {
            continue;
        };
        let text: Arc<str> = text.into();
        let mut world = WorldFile {
            path: &path,
            text: &text,
            catalog,
            bindings: &mut bindings,
            next: Vec::new(),
        };
        world.tables(&table);
        if let Some(tests) = table.get("test").and_then(|t| t.as_array()) {
            for test in tests.iter().filter_map(|t| t.as_table()) {
                world.tables(test);
            }
        }
        let next = world.next;
        queue.extend(next.into_iter().rev());
    }
    bindings
}

/// A service's descriptors from the folders its worlds bind; one name in two of them is
/// LF3113 at the second.
fn bind(
    folders: &mut Folders,
    service: String,
    binding: Binding,
    problems: &mut Vec<Problem>,
) -> BoundService {
    let access = folders.access;
    let mut descriptors = Descriptors::default();
    for (folder, named) in &binding.folders {
        let (read, found) = folders.get(folder);
        problems.extend(found.iter().map(|p| problem_of(access, p, Some(named))));
        for operation in &read.operations {
            match descriptors.operation(&operation.name) {
                Some(earlier) => problems.push(twice(access, &earlier.file, &operation.file)),
                None => descriptors.operations.push(operation.clone()),
            }
        }
        for event in &read.events {
            match descriptors.event(&event.name) {
                Some(earlier) => problems.push(twice(access, &earlier.file, &event.file)),
                None => descriptors.events.push(event.clone()),
            }
        }
    }
    BoundService {
        name: service,
        descriptors,
        world: binding.world,
    }
}

/// The descriptors of the app folder of `dir` that no world of the bundle binds. Two folders
/// describing one name: the first is kept (no check relies on them).
fn unbound(
    folders: &mut Folders,
    dir: &Path,
    bound: &BTreeSet<PathBuf>,
    problems: &mut Vec<Problem>,
) -> Descriptors {
    let access = folders.access;
    let mut unbound = Descriptors::default();
    for folder in app_folders(access, dir) {
        if bound.contains(&folder) {
            continue;
        }
        let (read, found) = folders.get(&folder);
        problems.extend(found.iter().map(|p| problem_of(access, p, None)));
        for operation in &read.operations {
            if unbound.operation(&operation.name).is_none() {
                unbound.operations.push(operation.clone());
            }
        }
        for event in &read.events {
            if unbound.event(&event.name).is_none() {
                unbound.events.push(event.clone());
            }
        }
    }
    unbound
}

/// One world (or test) file being read.
struct WorldFile<'a> {
    path: &'a Path,
    text: &'a Arc<str>,
    catalog: &'a mut Catalog,
    bindings: &'a mut Vec<(String, Binding)>,
    /// The worlds it names (`world = "…"`), to read next.
    next: Vec<PathBuf>,
}

impl WorldFile<'_> {
    /// The tables of a world, or of one `[[test]]` (which holds the same tables).
    fn tables(&mut self, table: &toml::Table) {
        if let Some(name) = table.get("world").and_then(|w| w.as_str()) {
            self.next.push(relative(self.path, name));
        }
        for (key, kind) in [("operations", Kind::Operation), ("events", Kind::Event)] {
            let Some(services) = table.get(key).and_then(|t| t.as_table()) else {
                continue;
            };
            for (service, names) in services {
                for name in names.as_table().into_iter().flat_map(|t| t.keys()) {
                    self.catalog.named.push(Named {
                        service: service.clone(),
                        kind,
                        name: name.clone(),
                        world: self.path.to_path_buf(),
                    });
                }
            }
        }
        let Some(services) = table.get("services").and_then(|t| t.as_table()) else {
            return;
        };
        for (service, def) in services {
            let folders = def
                .get("descriptors")
                .and_then(|d| d.as_array())
                .into_iter()
                .flatten()
                .filter_map(|f| f.as_str());
            let index = match self.bindings.iter().position(|(s, _)| s == service) {
                Some(index) => index,
                None => {
                    self.bindings.push((
                        service.clone(),
                        Binding {
                            world: self.path.to_path_buf(),
                            folders: Vec::new(),
                        },
                    ));
                    self.bindings.len() - 1
                }
            };
            for folder in folders {
                let path = relative(self.path, folder);
                let binding = &mut self.bindings[index].1;
                if binding.folders.iter().any(|(f, _)| *f == path) {
                    continue;
                }
                binding.folders.push((
                    path,
                    FolderEntry {
                        world: self.path.to_path_buf(),
                        text: self.text.clone(),
                        span: string_span(self.text, folder),
                    },
                ));
            }
        }
    }
}

/// `name` relative to the folder of the file `base` that names it.
fn relative(base: &Path, name: &str) -> PathBuf {
    normalize(&base.parent().unwrap_or(Path::new(".")).join(name))
}

/// Where `"value"` (or `'value'`) is written in a TOML text (the first such string), else 0.
fn string_span(text: &str, value: &str) -> Span {
    for quote in ['"', '\''] {
        let quoted = format!("{quote}{value}{quote}");
        if let Some(at) = text.find(&quoted) {
            return Span::new(at as u32 + 1, (at + quoted.len()) as u32 - 1);
        }
    }
    Span::empty(0)
}

/// The `.toml` files under `dir`, sorted, walked to [`MAX_DEPTH`].
fn toml_files(access: &dyn FileAccess, dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    walk(access, dir, 0, &mut |folder, entries| {
        for entry in entries {
            if entry.kind == EntryKind::File && entry.name.ends_with(".toml") {
                out.push(normalize(&folder.join(&entry.name)));
            }
        }
    });
    out
}

/// The folders holding `.op`/`.ev` files under the app folder's `services/`: the nearest of
/// `dir` and its [`APP_LEVELS`] ancestors that has one.
fn app_folders(access: &dyn FileAccess, dir: &Path) -> Vec<PathBuf> {
    let Some(services) = dir
        .ancestors()
        .take(APP_LEVELS + 1)
        .map(|a| a.join("services"))
        .find(|s| access.kind(s) == Some(EntryKind::Dir))
    else {
        return Vec::new();
    };
    let mut out = Vec::new();
    walk(access, &services, 0, &mut |folder, entries| {
        let described = entries.iter().any(|e| {
            e.kind == EntryKind::File && (e.name.ends_with(".op") || e.name.ends_with(".ev"))
        });
        if described {
            out.push(normalize(folder));
        }
    });
    out
}

fn walk(
    access: &dyn FileAccess,
    dir: &Path,
    depth: usize,
    visit: &mut dyn FnMut(&Path, &[crate::fs::DirEntry]),
) {
    if depth > MAX_DEPTH {
        return;
    }
    let Ok(entries) = access.read_dir(dir) else {
        return;
    };
    visit(dir, &entries);
    for entry in &entries {
        if entry.kind == EntryKind::Dir && !entry.name.starts_with('.') {
            walk(access, &dir.join(&entry.name), depth + 1, visit);
        }
    }
}

/// LF3113 for a descriptor problem; a folder that cannot be read is reported where the world
/// names it.
fn problem_of(
    access: &dyn FileAccess,
    problem: &DescriptorError,
    named: Option<&FolderEntry>,
) -> Problem {
    match problem {
        DescriptorError::File {
            file,
            text,
            offset,
            message,
        } => {
            let message = message.strip_prefix("descriptor: ").unwrap_or(message);
            let start = *offset as u32;
            // The token at the offset, so editors underline something.
            let len = text.get(*offset..).map_or(0, |rest| {
                rest.find(|c: char| c.is_whitespace()).unwrap_or(rest.len())
            });
            Problem {
                path: file.clone(),
                text: text.clone(),
                diagnostic: lf3113(Span::new(start, start + len as u32), message),
            }
        }
        DescriptorError::Folder {
            named: Some(file),
            message,
            ..
        } => Problem {
            path: file.clone(),
            text: read_text(access, file),
            diagnostic: lf3113(Span::empty(0), message),
        },
        DescriptorError::Folder {
            folder, message, ..
        } => match named {
            Some(named) => Problem {
                path: named.world.clone(),
                text: named.text.clone(),
                diagnostic: lf3113(named.span, message),
            },
            None => Problem {
                path: folder.clone(),
                text: Arc::from(""),
                diagnostic: lf3113(Span::empty(0), message),
            },
        },
    }
}

/// LF3113 at `second` for a name two folders of one service describe.
fn twice(access: &dyn FileAccess, earlier: &Path, second: &Path) -> Problem {
    let name = second.file_stem().and_then(|s| s.to_str()).unwrap_or("");
    Problem {
        path: second.to_path_buf(),
        text: read_text(access, second),
        diagnostic: lf3113(
            Span::empty(0),
            &format!(
                "`{name}` is described twice: `{}` and `{}`",
                earlier.display(),
                second.display()
            ),
        ),
    }
}

fn read_text(access: &dyn FileAccess, path: &Path) -> Arc<str> {
    access
        .read(path)
        .map(|b| String::from_utf8_lossy(&b).into_owned().into())
        .unwrap_or_else(|_| Arc::from(""))
}

fn lf3113(span: Span, message: &str) -> Diagnostic {
    Diagnostic::new(Code::LF3113, span, format!("RaceCom descriptor: {message}"))
}
