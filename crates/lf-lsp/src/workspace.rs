//! The files the server knows: open buffers (which always win over disk) and the `.lf` files
//! under the workspace folders. Requests work on an immutable [`Snapshot`] taken under a short
//! lock; disk scans run on a blocking thread and never hold the lock.

use crate::checker::LibraryMachine;
use crate::source::{path_uri, Source};
use std::{
    collections::{BTreeMap, HashMap},
    path::{Path, PathBuf},
    sync::Arc,
    time::SystemTime,
};
use tower_lsp_server::ls_types::Uri;

/// Workspace files larger than this are skipped by scans (open buffers have no limit).
const MAX_DISK_FILE: u64 = 64 * 1024 * 1024;
// Spans address at most 4 GiB (lf_syntax::read_file's limit); scans stay well below it.
const _: () = assert!(MAX_DISK_FILE <= lf_syntax::MAX_FILE_LEN);
const MAX_FILES: usize = 20_000;
const MAX_DEPTH: usize = 12;

#[derive(Clone)]
struct DiskEntry {
    modified: Option<SystemTime>,
    len: u64,
    source: Arc<Source>,
}

#[derive(Default)]
pub struct Workspace {
    pub roots: Vec<PathBuf>,
    open: HashMap<Uri, Arc<Source>>,
    disk: BTreeMap<PathBuf, DiskEntry>,
    /// Set when disk may have changed (start, save, watched-file events, close).
    pub dirty: bool,
    /// The library path's machines as of the last finished analysis, so that requests never
    /// wait for (nor miss them during) a running analysis.
    pub library: Arc<Vec<LibraryMachine>>,
}

/// An immutable view of every known file.
#[derive(Clone, Default)]
pub struct Snapshot {
    /// Sorted by URI; an open buffer replaces the disk file at the same path.
    pub files: Vec<Arc<Source>>,
    pub library: Arc<Vec<LibraryMachine>>,
}

impl Workspace {
    pub fn open(&mut self, uri: Uri, version: i32, text: String) -> Arc<Source> {
        let source = Arc::new(Source::from_text(uri.clone(), Some(version), text));
        self.open.insert(uri, source.clone());
        source
    }

    pub fn close(&mut self, uri: &Uri) {
        self.open.remove(uri);
        self.dirty = true;
    }

    pub fn document(&self, uri: &Uri) -> Option<Arc<Source>> {
        self.open.get(uri).cloned()
    }

    /// Whether `version` is still the open buffer's version.
    pub fn is_current(&self, uri: &Uri, version: Option<i32>) -> bool {
        match self.open.get(uri) {
            Some(source) => source.version == version,
            None => version.is_none(),
        }
    }

    pub fn snapshot(&self) -> Snapshot {
        let mut by_uri: BTreeMap<String, Arc<Source>> = BTreeMap::new();
        for entry in self.disk.values() {
            by_uri.insert(entry.source.uri.as_str().to_string(), entry.source.clone());
        }
        for source in self.open.values() {
            by_uri.insert(source.uri.as_str().to_string(), source.clone());
        }
        Snapshot {
            files: by_uri.into_values().collect(),
            library: self.library.clone(),
        }
    }

    /// What a scan needs, taken under the lock.
    pub fn scan_input(&self) -> ScanInput {
        ScanInput {
            roots: self.roots.clone(),
            previous: self.disk.clone(),
        }
    }

    pub fn apply_scan(&mut self, scan: ScanOutput) {
        self.disk = scan.disk;
        self.dirty = false;
    }
}

pub struct ScanInput {
    roots: Vec<PathBuf>,
    previous: BTreeMap<PathBuf, DiskEntry>,
}

pub struct ScanOutput {
    disk: BTreeMap<PathBuf, DiskEntry>,
}

/// Walks the workspace folders for `.lf` files, rereading only files whose size or mtime
/// changed. Unreadable files and folders are skipped.
pub fn scan(input: ScanInput) -> ScanOutput {
    let mut paths = Vec::new();
    for root in &input.roots {
        walk(root, 0, &mut paths);
    }
    paths.sort();
    paths.dedup();
    let mut disk = BTreeMap::new();
    for path in paths {
        let Ok(metadata) = std::fs::metadata(&path) else {
            continue;
        };
        let modified = metadata.modified().ok();
        let len = metadata.len();
        if len > MAX_DISK_FILE {
            continue;
        }
        if let Some(entry) = input.previous.get(&path) {
            if entry.modified == modified && entry.len == len && modified.is_some() {
                disk.insert(path, entry.clone());
                continue;
            }
        }
        let Ok(bytes) = std::fs::read(&path) else {
            continue;
        };
        let Some(uri) = path_uri(&path) else {
            continue;
        };
        let source = Arc::new(Source::from_bytes(uri, bytes));
        disk.insert(
            path,
            DiskEntry {
                modified,
                len,
                source,
            },
        );
    }
    ScanOutput { disk }
}

fn walk(dir: &Path, depth: usize, out: &mut Vec<PathBuf>) {
    if depth > MAX_DEPTH || out.len() >= MAX_FILES {
        return;
    }
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut entries: Vec<_> = entries.filter_map(Result::ok).collect();
    entries.sort_by_key(|e| e.file_name());
    for entry in entries {
        let name = entry.file_name();
        let name = name.to_string_lossy();
        if name.starts_with('.') || name == "target" || name == "node_modules" {
            continue;
        }
        let Ok(kind) = entry.file_type() else {
            continue;
        };
        let path = entry.path();
        // A symbolic link to a `.lf` file counts, as it does for lf-check; links to folders are
        // not followed (no loops).
        let is_file = kind.is_file()
            || (kind.is_symlink() && std::fs::metadata(&path).is_ok_and(|m| m.is_file()));
        if kind.is_dir() {
            walk(&path, depth + 1, out);
        } else if is_file && name.ends_with(".lf") {
            out.push(path);
            if out.len() >= MAX_FILES {
                return;
            }
        }
    }
}

impl Snapshot {
    pub fn by_path(&self, path: &Path) -> Option<&Arc<Source>> {
        self.files.iter().find(|s| s.path.as_deref() == Some(path))
    }

    /// Where a library machine comes from, if the checker found it on the library path.
    pub fn library_origin(&self, name: &str, from: &Source) -> Option<String> {
        match from.link_target(name)? {
            lf_check::LinkTarget::Library { path, bundle } => Some(match bundle {
                Some(bundle) => format!("`{}` (bundle `{bundle}`)", path.display()),
                None => format!("`{}`", path.display()),
            }),
            _ => None,
        }
    }
    /// The library machine a static link to `name` from `from` reaches: the checker resolved it
    /// to the library path (or, before the file was analysed, no workspace file defines it).
    pub fn library_machine(&self, name: &str, from: &Source) -> Option<&LibraryMachine> {
        let reaches_library = match from.link_target(name) {
            Some(target) => matches!(target, lf_check::LinkTarget::Library { .. }),
            None => self.machine(name, Some(from)).is_none(),
        };
        reaches_library
            .then(|| self.library.iter().find(|m| m.name == name))
            .flatten()
    }

    pub fn get(&self, uri: &Uri) -> Option<&Arc<Source>> {
        self.files
            .binary_search_by(|s| s.uri.as_str().cmp(uri.as_str()))
            .ok()
            .map(|i| &self.files[i])
    }

    /// The workspace file defining state machine `name`, as a link from `from` sees it: a file
    /// named `name.lf` whose root is `name`, preferring one in the same folder.
    pub fn machine(&self, name: &str, from: Option<&Source>) -> Option<&Arc<Source>> {
        // The checker's resolution (spec §4.4) when the file has been analysed.
        if let Some(target) = from.and_then(|f| f.link_target(name)) {
            return match target {
                lf_check::LinkTarget::File { path, .. } => self.by_path(path),
                _ => None,
            };
        }
        let from_dir = from.and_then(|s| s.path.as_deref()).and_then(Path::parent);
        let mut best: Option<&Arc<Source>> = None;
        for source in &self.files {
            if source.stem().as_deref() != Some(name) || source.machine_name() != Some(name) {
                continue;
            }
            let same_dir =
                from_dir.is_some() && source.path.as_deref().and_then(Path::parent) == from_dir;
            if same_dir {
                return Some(source);
            }
            if best.is_none() {
                best = Some(source);
            }
        }
        best
    }
}
