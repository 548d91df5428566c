//! An immutable view of every file the editor features may look at (open buffers over the
//! workspace's files) and the library path's machines: what each request works on.

use crate::source::Source;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// An immutable view of every known file.
#[derive(Clone, Default)]
pub struct Snapshot {
    /// Sorted by key; an open buffer replaces the disk file at the same path.
    pub files: Vec<Arc<Source>>,
    pub library: Arc<Vec<LibraryMachine>>,
    /// The workspace folders, for naming files relative to them.
    pub roots: Vec<PathBuf>,
}

/// A machine on the library path, for completion and hovers: name, where it was found, its
/// ports and result type.
#[derive(Clone, Debug)]
pub struct LibraryMachine {
    pub name: String,
    pub origin: String,
    pub ports: Vec<String>,
    pub result: lf_check::Ty,
}

impl Snapshot {
    /// `path` relative to the workspace folder holding it (`/`-separated), else as it is.
    pub fn relative_path(&self, path: &Path) -> String {
        let relative = self
            .roots
            .iter()
            .find_map(|root| path.strip_prefix(root).ok())
            .unwrap_or(path);
        let parts: Vec<String> = relative
            .components()
            .map(|c| c.as_os_str().to_string_lossy().into_owned())
            .collect();
        if relative.is_absolute() {
            relative.display().to_string()
        } else {
            parts.join("/")
        }
    }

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
    /// The library machine a static link to `name` from `from` reaches (spec §4.4, as the
    /// checker resolved it).
    pub fn library_machine(&self, name: &str, from: &Source) -> Option<&LibraryMachine> {
        match from.link_target(name)? {
            lf_check::LinkTarget::Library { .. } => self.library.iter().find(|m| m.name == name),
            _ => None,
        }
    }

    /// The file whose key is `key`.
    pub fn get(&self, key: &str) -> Option<&Arc<Source>> {
        self.files
            .binary_search_by(|s| s.key.as_str().cmp(key))
            .ok()
            .map(|i| &self.files[i])
    }

    /// The workspace file a static link to `name` from `from` reaches (spec §4.4, as the
    /// checker resolved it; before the first analysis of `from`, nothing).
    pub fn machine(&self, name: &str, from: Option<&Source>) -> Option<&Arc<Source>> {
        match from?.link_target(name)? {
            lf_check::LinkTarget::File { path, .. } => self.by_path(path),
            _ => None,
        }
    }
}
