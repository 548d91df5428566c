//! The document store: open buffers (which always win over disk) and the `.lf` files of the
//! workspace folders (lf-check's walk finds them). Requests work on an immutable [`Snapshot`]
//! taken under a short lock; disk scans run on a blocking thread and never hold the lock.

use crate::uri::{self, path_uri};
use lf_ide::snapshot::{LibraryMachine, Snapshot};
use lf_ide::source::Source;
use std::{
    collections::{BTreeMap, HashMap},
    path::PathBuf,
    sync::Arc,
    time::SystemTime,
};
use tower_lsp_server::ls_types::Uri;

/// Workspace files larger than this are skipped by scans (open buffers have no limit).
const MAX_DISK_FILE: u64 = 64 * 1024 * 1024;
// Spans address at most 4 GiB (lf_syntax::read_file's limit); scans stay well below it.
const _: () = assert!(MAX_DISK_FILE <= lf_syntax::MAX_FILE_LEN);
const MAX_FILES: usize = 20_000;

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

impl Workspace {
    pub fn open(&mut self, uri: Uri, version: i32, text: String) -> Arc<Source> {
        let mut source = uri::buffer(&uri, Some(version), text);
        if let Some(earlier) = self.open.get(&uri) {
            source.inherit(earlier);
        }
        let source = Arc::new(source);
        // The old text's parse and model are freed off the edit's path.
        if let Some(old) = self.open.insert(uri, source.clone()) {
            lf_check::parallel::drop_later(old);
        }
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
            by_uri.insert(entry.source.key.clone(), entry.source.clone());
        }
        for source in self.open.values() {
            by_uri.insert(source.key.clone(), source.clone());
        }
        Snapshot {
            files: by_uri.into_values().collect(),
            library: self.library.clone(),
            roots: self.roots.clone(),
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

/// The workspace folders' `.lf` files, as lf-check's walk finds them (the same files the
/// diagnostics cover), rereading only files whose size or mtime changed. Unreadable files are
/// skipped.
pub fn scan(input: ScanInput) -> ScanOutput {
    let mut paths = lf_check::Workspace::source_paths(&lf_check::DiskFiles, &input.roots);
    paths.truncate(MAX_FILES);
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
        // Over-limit files never get here; read_file refuses over 4 GiB regardless.
        let Ok(bytes) = lf_syntax::read_file(&path) else {
            continue;
        };
        let Some(uri) = path_uri(&path) else {
            continue;
        };
        let source = Arc::new(uri::disk_file(&uri, path.clone(), bytes));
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
