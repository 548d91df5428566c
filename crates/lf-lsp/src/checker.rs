//! The bridge to lf-check: one `Analysis` over the workspace folders, read through an overlay
//! of the open buffers (unsaved text wins over disk). A change re-analyses the changed file and
//! the files whose links see a difference, exactly as `lfc check` would analyse them.

use lf_check::fs::{DirEntry, EntryKind};
use lf_check::{
    Analysis, DiskFiles, FileAccess, FileAnalysis, FileId, LoadError, MachineInterface, Options,
    Overlay, Workspace,
};
use lf_ide::snapshot::LibraryMachine;
use lf_ide::Source;
use lf_syntax::Parse;
use std::collections::BTreeMap;
use std::io;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

pub struct Checker {
    overlay: Arc<Overlay<GuardedDisk>>,
    roots: Vec<PathBuf>,
    lib_path: Vec<PathBuf>,
    analysis: Option<Analysis>,
    /// An `lfc.toml` that could not be read: its path and the problem. The workspace is then
    /// analysed with the default severities.
    config_problem: Option<(PathBuf, String)>,
}

/// The analysis of one file, with the text and parse it was computed from.
pub struct Checked {
    pub path: PathBuf,
    pub text: Arc<str>,
    pub parse: Arc<Parse>,
    pub analysis: Arc<FileAnalysis>,
}

impl Checker {
    pub fn new(roots: Vec<PathBuf>, lib_path: Vec<PathBuf>) -> Checker {
        Checker {
            overlay: Arc::new(Overlay::new(GuardedDisk::default())),
            roots,
            lib_path,
            analysis: None,
            config_problem: None,
        }
    }

    /// The analysis, loaded on first use. `None` only if not even an empty workspace loads; the
    /// server then reports syntax diagnostics only.
    fn analysis(&mut self) -> Option<&mut Analysis> {
        if self.analysis.is_none() {
            let options = Options {
                lib_path: self.lib_path.clone(),
                read_config_file: true,
                ..Options::default()
            };
            let access: Arc<dyn lf_check::FileAccess> = self.overlay.clone();
            self.config_problem = None;
            let workspace = match Workspace::load(access.clone(), &self.roots, options.clone()) {
                Err(LoadError::Config { path, error }) => {
                    self.config_problem =
                        Some((path, format!("{error}; using the default severities")));
                    let defaults = Options {
                        read_config_file: false,
                        ..options.clone()
                    };
                    Workspace::load(access.clone(), &self.roots, defaults)
                }
                other => other,
            };
            let workspace = workspace.or_else(|_| Workspace::load(access, &[], options));
            self.analysis = workspace.ok().map(Analysis::new);
        }
        self.analysis.as_mut()
    }

    /// The unreadable `lfc.toml` and why, if there is one.
    pub fn config_problem(&mut self) -> Option<(PathBuf, String)> {
        self.analysis();
        self.config_problem.clone()
    }

    /// Sets an open buffer's text and its parse; returns the files to re-publish (the buffer's
    /// file first).
    pub fn set_buffer(&mut self, path: &Path, source: &Source) -> Vec<PathBuf> {
        let text = source.text.as_str();
        if self.overlay.get(path).as_deref() == Some(text) && self.file_id(path).is_some() {
            return vec![path.to_path_buf()];
        }
        let parsed = lf_check::Parsed {
            text: Arc::from(text),
            line_index: source.line_index.clone(),
            parse: source.shared_parse().clone(),
        };
        self.overlay.set_parsed(path, parsed);
        self.reload(path)
    }

    /// Forgets a buffer: the file is read from disk again (or disappears if deleted).
    pub fn close_buffer(&mut self, path: &Path) -> Vec<PathBuf> {
        self.overlay.remove(path);
        self.reload(path)
    }

    /// A file changed, appeared or disappeared on disk. A changed `lfc.toml` reloads the whole
    /// workspace (its severities apply everywhere): every file is re-published.
    pub fn disk_changed(&mut self, path: &Path) -> Vec<PathBuf> {
        if is_config(path) {
            self.analysis = None;
            let mut paths = vec![path.to_path_buf()];
            if let Some(analysis) = self.analysis() {
                paths.extend(analysis.workspace().files().map(|(_, f)| f.path.clone()));
            }
            return paths;
        }
        self.reload(path)
    }

    fn reload(&mut self, path: &Path) -> Vec<PathBuf> {
        let Some(analysis) = self.analysis() else {
            return vec![path.to_path_buf()];
        };
        let mut stale = analysis.update(path);
        let known = analysis.workspace().file_id(path).is_some();
        if !known
            && path.extension().is_some_and(|e| e == "lf")
            && analysis.workspace().access().kind(path).is_some()
        {
            if let Ok(added) = analysis.add_path(path) {
                stale.extend(added);
            }
        }
        let workspace = analysis.workspace();
        let mut paths: Vec<PathBuf> = vec![path.to_path_buf()];
        for id in stale {
            if let Some(file) = workspace.file(id) {
                if !paths.contains(&file.path) {
                    paths.push(file.path.clone());
                }
            }
        }
        paths
    }

    fn file_id(&mut self, path: &Path) -> Option<FileId> {
        self.analysis()?.workspace().file_id(path)
    }

    /// The analysis of the file at `path`, if the workspace holds it.
    pub fn check(&mut self, path: &Path) -> Option<Checked> {
        let id = self.file_id(path)?;
        checked(self.analysis()?, id)
    }

    /// Every workspace file's analysis (for the first publish, and so that every file's
    /// navigation reads lf-check's model).
    pub fn all(&mut self) -> Vec<Checked> {
        let Some(analysis) = self.analysis() else {
            return Vec::new();
        };
        analysis.analyse_all();
        let ids: Vec<FileId> = analysis.workspace().files().map(|(id, _)| id).collect();
        ids.into_iter()
            .filter_map(|id| checked(analysis, id))
            .collect()
    }

    /// The diagnostics of bundle manifests and the library path (documents that are not `.lf`).
    pub fn bundle_documents(&mut self) -> Vec<lf_check::Document> {
        self.analysis()
            .map(|analysis| analysis.bundle_documents())
            .unwrap_or_default()
    }

    /// The interface of link target `target` as seen from the file at `from` (library
    /// machines included).
    pub fn interface(&mut self, from: &Path, target: &str) -> Option<MachineInterface> {
        let id = self.file_id(from)?;
        let analysis = self.analysis()?;
        let bundle = analysis.workspace().file(id)?.bundle;
        analysis.lookup(bundle, target)
    }
}

/// The disk, except that files too large for a span (over 4 GiB) are neither listed nor read:
/// lf-check would refuse the whole workspace for one, as `lfc check` does, but an editor should
/// keep checking the other files. Such a file is remembered with the reason and published by
/// the server as an error on that file; it is never lexed.
#[derive(Default)]
pub struct GuardedDisk {
    too_large: Mutex<BTreeMap<PathBuf, String>>,
}

impl GuardedDisk {
    /// Records (`Some`) or forgets (`None`) that `path` is too large, with the reason.
    fn remember(&self, path: &Path, reason: Option<String>) {
        let Ok(mut too_large) = self.too_large.lock() else {
            return;
        };
        let path = lf_check::fs::normalize(path);
        match reason {
            Some(reason) => too_large.insert(path, reason),
            None => too_large.remove(&path),
        };
    }
}

impl FileAccess for GuardedDisk {
    fn read(&self, path: &Path) -> io::Result<Vec<u8>> {
        let read = DiskFiles.read(path);
        match &read {
            Err(error) if error.kind() == io::ErrorKind::FileTooLarge => {
                self.remember(path, Some(error.to_string()))
            }
            _ => self.remember(path, None),
        }
        read
    }

    fn read_dir(&self, path: &Path) -> io::Result<Vec<DirEntry>> {
        let mut entries = DiskFiles.read_dir(path)?;
        entries.retain(|entry| {
            if entry.kind != EntryKind::File {
                return true;
            }
            let file = path.join(&entry.name);
            let len = std::fs::metadata(&file).map_or(0, |m| m.len());
            let fits = len <= lf_syntax::MAX_FILE_LEN;
            let reason = (!fits).then(|| lf_syntax::too_large(len).to_string());
            self.remember(&file, reason);
            fits
        });
        Ok(entries)
    }

    fn kind(&self, path: &Path) -> Option<EntryKind> {
        DiskFiles.kind(path)
    }
}

impl Checker {
    /// Workspace files left out because they are over 4 GiB, with the reason.
    pub fn too_large(&mut self) -> Vec<(PathBuf, String)> {
        self.analysis();
        match self.overlay.base().too_large.lock() {
            Ok(too_large) => too_large
                .iter()
                .map(|(path, reason)| (path.clone(), reason.clone()))
                .collect(),
            Err(_) => Vec::new(),
        }
    }
}

/// The analysis of file `id` with the text and parse it was computed from.
fn checked(analysis: &mut Analysis, id: FileId) -> Option<Checked> {
    let result = analysis.file(id);
    let file = analysis.workspace().file(id)?;
    Some(Checked {
        path: file.path.clone(),
        text: file.text.clone(),
        parse: file.syntax(),
        analysis: result,
    })
}

/// Whether `path` names a configuration file (`lfc.toml`).
pub fn is_config(path: &Path) -> bool {
    path.file_name().is_some_and(|name| name == "lfc.toml")
}

impl Checker {
    /// The machines of the library path (empty until the workspace is loaded).
    pub fn library(&mut self) -> Vec<LibraryMachine> {
        let Some(analysis) = self.analysis() else {
            return Vec::new();
        };
        analysis
            .workspace()
            .library()
            .machines()
            .iter()
            .map(|machine| {
                let origin = match &machine.interface.origin {
                    lf_check::Origin::Library { path, .. }
                    | lf_check::Origin::Source { path, .. } => path.display().to_string(),
                };
                LibraryMachine {
                    name: machine.interface.name.clone(),
                    origin,
                    ports: machine.interface.ports.clone(),
                    result: machine.interface.result.clone(),
                }
            })
            .collect()
    }
}
