//! File access through one trait: the disk for the CLI, the disk plus open buffers for the
//! language server (an open buffer's unsaved text wins over the file on disk).

use lf_syntax::{LineIndex, Parse};
use std::{
    collections::BTreeMap,
    io,
    path::{Component, Path, PathBuf},
    sync::{Arc, RwLock},
};

/// What a path names.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum EntryKind {
    File,
    Dir,
}

/// One entry of a folder listing.
#[derive(Clone, PartialEq, Eq, Debug)]
pub struct DirEntry {
    /// The file name only (no folder).
    pub name: String,
    pub kind: EntryKind,
}

/// How the analysis reads files. Implementations must be cheap to share between threads.
pub trait FileAccess: Send + Sync {
    /// The bytes of a file.
    fn read(&self, path: &Path) -> io::Result<Vec<u8>>;
    /// The entries of a folder, sorted by name (byte order).
    fn read_dir(&self, path: &Path) -> io::Result<Vec<DirEntry>>;
    /// Whether `path` is a file or folder; `None` if it does not exist.
    fn kind(&self, path: &Path) -> Option<EntryKind>;
    /// The text of `path` with its lines and a parse of exactly that text, if the
    /// implementation already has them (the language server parses a buffer before analysing
    /// it); the workspace then skips both.
    fn parsed(&self, _path: &Path) -> Option<Parsed> {
        None
    }
}

/// The real file system. Symbolic links are followed; entries that cannot be read are skipped.
#[derive(Clone, Copy, Default, Debug)]
pub struct DiskFiles;

impl FileAccess for DiskFiles {
    fn read(&self, path: &Path) -> io::Result<Vec<u8>> {
        // Refuses files over 4 GiB from their length, before reading (spans are u32).
        lf_syntax::read_file(path)
    }

    fn read_dir(&self, path: &Path) -> io::Result<Vec<DirEntry>> {
        let mut entries = Vec::new();
        for entry in std::fs::read_dir(path)? {
            let Ok(entry) = entry else { continue };
            let Ok(name) = entry.file_name().into_string() else {
                continue;
            };
            let kind = match std::fs::metadata(entry.path()) {
                Ok(meta) if meta.is_dir() => EntryKind::Dir,
                Ok(meta) if meta.is_file() => EntryKind::File,
                _ => continue,
            };
            entries.push(DirEntry { name, kind });
        }
        entries.sort_by(|a, b| a.name.cmp(&b.name));
        Ok(entries)
    }

    fn kind(&self, path: &Path) -> Option<EntryKind> {
        let meta = std::fs::metadata(path).ok()?;
        if meta.is_dir() {
            Some(EntryKind::Dir)
        } else if meta.is_file() {
            Some(EntryKind::File)
        } else {
            None
        }
    }
}

/// Another [`FileAccess`] plus in-memory texts that win over it: open editor buffers, or the
/// text of `lfc check -` named by `--stdin-filename`. A buffer for a file that does not exist yet
/// makes it appear in its folder's listing.
#[derive(Debug)]
pub struct Overlay<F> {
    base: F,
    buffers: RwLock<BTreeMap<PathBuf, Buffer>>,
}

#[derive(Debug)]
struct Buffer {
    text: Arc<str>,
    /// The lines and a parse of `text`, when the owner of the buffer had them.
    parsed: Option<(Arc<LineIndex>, Arc<Parse>)>,
}

/// A text with its lines and its parse, as the owner of a buffer already has them.
#[derive(Clone, Debug)]
pub struct Parsed {
    pub text: Arc<str>,
    pub line_index: Arc<LineIndex>,
    pub parse: Arc<Parse>,
}

impl<F: FileAccess> Overlay<F> {
    pub fn new(base: F) -> Overlay<F> {
        Overlay {
            base,
            buffers: RwLock::new(BTreeMap::new()),
        }
    }

    /// Sets the text of `path` (an opened or changed buffer).
    pub fn set(&self, path: impl AsRef<Path>, text: impl Into<Arc<str>>) {
        self.insert(path.as_ref(), text.into(), None);
    }

    /// Sets the text of `path` with its lines and parse, which the workspace then reuses.
    pub fn set_parsed(&self, path: impl AsRef<Path>, parsed: Parsed) {
        let Parsed {
            text,
            line_index,
            parse,
        } = parsed;
        self.insert(path.as_ref(), text, Some((line_index, parse)));
    }

    fn insert(&self, path: &Path, text: Arc<str>, parsed: Option<(Arc<LineIndex>, Arc<Parse>)>) {
        let key = normalize(path);
        if let Ok(mut buffers) = self.buffers.write() {
            buffers.insert(key, Buffer { text, parsed });
        }
    }

    /// Forgets the buffer of `path` (a closed buffer): the disk is read again.
    pub fn remove(&self, path: impl AsRef<Path>) -> Option<Arc<str>> {
        let key = normalize(path.as_ref());
        self.buffers.write().ok()?.remove(&key).map(|b| b.text)
    }

    /// The buffer text of `path`, if one is open.
    pub fn get(&self, path: impl AsRef<Path>) -> Option<Arc<str>> {
        let key = normalize(path.as_ref());
        Some(self.buffers.read().ok()?.get(&key)?.text.clone())
    }

    pub fn base(&self) -> &F {
        &self.base
    }
}

impl<F: FileAccess> FileAccess for Overlay<F> {
    fn read(&self, path: &Path) -> io::Result<Vec<u8>> {
        if let Some(text) = self.get(path) {
            return Ok(text.as_bytes().to_vec());
        }
        self.base.read(path)
    }

    fn parsed(&self, path: &Path) -> Option<Parsed> {
        let buffers = self.buffers.read().ok()?;
        let buffer = buffers.get(&normalize(path))?;
        let (line_index, parse) = buffer.parsed.clone()?;
        Some(Parsed {
            text: buffer.text.clone(),
            line_index,
            parse,
        })
    }

    fn read_dir(&self, path: &Path) -> io::Result<Vec<DirEntry>> {
        let listed = self.base.read_dir(path);
        let folder = normalize(path);
        let extra: Vec<String> = match self.buffers.read() {
            Ok(buffers) => buffers
                .keys()
                .filter(|key| key.parent() == Some(folder.as_path()))
                .filter_map(|key| key.file_name()?.to_str().map(str::to_string))
                .collect(),
            Err(_) => Vec::new(),
        };
        let mut entries = match listed {
            Ok(entries) => entries,
            Err(error) if extra.is_empty() => return Err(error),
            Err(_) => Vec::new(),
        };
        for name in extra {
            if !entries.iter().any(|e| e.name == name) {
                entries.push(DirEntry {
                    name,
                    kind: EntryKind::File,
                });
            }
        }
        entries.sort_by(|a, b| a.name.cmp(&b.name));
        Ok(entries)
    }

    fn kind(&self, path: &Path) -> Option<EntryKind> {
        if self.get(path).is_some() {
            return Some(EntryKind::File);
        }
        if let Some(kind) = self.base.kind(path) {
            return Some(kind);
        }
        // A folder that holds only unsaved buffers.
        let folder = normalize(path);
        let buffers = self.buffers.read().ok()?;
        buffers
            .keys()
            .any(|key| key.starts_with(&folder) && key != &folder)
            .then_some(EntryKind::Dir)
    }
}

impl<T: FileAccess + ?Sized> FileAccess for std::sync::Arc<T> {
    fn read(&self, path: &Path) -> io::Result<Vec<u8>> {
        (**self).read(path)
    }
    fn read_dir(&self, path: &Path) -> io::Result<Vec<DirEntry>> {
        (**self).read_dir(path)
    }
    fn kind(&self, path: &Path) -> Option<EntryKind> {
        (**self).kind(path)
    }
    fn parsed(&self, path: &Path) -> Option<Parsed> {
        (**self).parsed(path)
    }
}

/// A path with `.` components removed and `a/..` folded where that is purely lexical, so that
/// one file given twice (`./a.lf`, `a.lf`) is one workspace file.
pub fn normalize(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for component in path.components() {
        match component {
            Component::CurDir => {}
            Component::ParentDir => {
                let last_is_normal =
                    matches!(out.components().next_back(), Some(Component::Normal(_)));
                if last_is_normal {
                    out.pop();
                } else {
                    out.push("..");
                }
            }
            other => out.push(other.as_os_str()),
        }
    }
    if out.as_os_str().is_empty() {
        out.push(".");
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normalize_folds_dots() {
        assert_eq!(normalize(Path::new("./a/./b.lf")), PathBuf::from("a/b.lf"));
        assert_eq!(normalize(Path::new("a/../b.lf")), PathBuf::from("b.lf"));
        assert_eq!(normalize(Path::new("../x/y")), PathBuf::from("../x/y"));
        assert_eq!(normalize(Path::new(".")), PathBuf::from("."));
    }

    #[test]
    fn overlay_text_wins_and_appears_in_listings() {
        let dir = std::env::temp_dir().join(format!("lf-check-fs-{}", std::process::id()));
        let _ = std::fs::create_dir_all(&dir);
        std::fs::write(dir.join("a.lf"), "disk").unwrap();
        let files = Overlay::new(DiskFiles);
        files.set(dir.join("a.lf"), "buffer");
        files.set(dir.join("new.lf"), "fresh");
        assert_eq!(files.read(&dir.join("a.lf")).unwrap(), b"buffer");
        let names: Vec<String> = files
            .read_dir(&dir)
            .unwrap()
            .into_iter()
            .map(|e| e.name)
            .collect();
        assert_eq!(names, ["a.lf", "new.lf"]);
        assert_eq!(files.kind(&dir.join("new.lf")), Some(EntryKind::File));
        files.remove(dir.join("a.lf"));
        assert_eq!(files.read(&dir.join("a.lf")).unwrap(), b"disk");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
