//! Bundle folders on disk (spec §6.1): collecting `resources/**` for packing, and turning a
//! `.bundle`'s contents back into a source bundle folder (`manifest.json`, `sources/`,
//! `resources/`) without writing anything outside it.

use crate::bundle::BundleContents;
use crate::decompile::{decompile, DecompileError};
use crate::read::{from_json, ReadError};
use std::io;
use std::path::{Path, PathBuf};

/// Every regular file under `dir` as `(relative path with '/', bytes)`, sorted by path bytes;
/// dot-files and dot-folders and symbolic links are skipped (§6.3 rule 1). A missing `dir`
/// gives no files.
pub fn resources(dir: &Path) -> io::Result<Vec<(String, Vec<u8>)>> {
    let mut out = Vec::new();
    if dir.is_dir() {
        collect(dir, "", &mut out)?;
    }
    out.sort_by(|a, b| a.0.as_bytes().cmp(b.0.as_bytes()));
    Ok(out)
}

fn collect(dir: &Path, prefix: &str, out: &mut Vec<(String, Vec<u8>)>) -> io::Result<()> {
    for entry in std::fs::read_dir(dir)? {
        let entry = entry?;
        let name = entry.file_name();
        let Some(name) = name.to_str() else {
            return Err(io::Error::new(
                io::ErrorKind::InvalidData,
                format!("file name {name:?} in {} is not UTF-8", dir.display()),
            ));
        };
        if name.starts_with('.') {
            continue;
        }
        let file_type = entry.file_type()?;
        let path = format!("{prefix}{name}");
        if file_type.is_symlink() {
            continue;
        } else if file_type.is_dir() {
            collect(&entry.path(), &format!("{path}/"), out)?;
        } else if file_type.is_file() {
            out.push((path, std::fs::read(entry.path())?));
        }
    }
    Ok(())
}

/// A source bundle held in memory, ready to be written.
#[derive(Clone, Debug, PartialEq)]
pub struct SourceBundle {
    /// `manifest.json` text.
    pub manifest: String,
    /// `(root name, .lf text)`.
    pub sources: Vec<(String, String)>,
    /// `(path under resources/, bytes)`.
    pub resources: Vec<(String, Vec<u8>)>,
}

#[derive(Debug, thiserror::Error)]
pub enum FolderError {
    #[error("statemachines/{name}.json: {error}")]
    Read { name: String, error: ReadError },
    #[error("statemachines/{name}.json: {error}")]
    Decompile { name: String, error: DecompileError },
    #[error("{0} exists and is not empty; choose another output folder")]
    NotEmpty(PathBuf),
    #[error("cannot write {path}: {error}")]
    Io { path: PathBuf, error: io::Error },
}

/// Decompiles every state machine; the manifest keeps its compiled keys, pretty-printed.
pub fn decompile_bundle(contents: &BundleContents) -> Result<SourceBundle, FolderError> {
    let mut sources = Vec::new();
    for (name, bytes) in &contents.state_machines {
        let root = from_json(bytes).map_err(|error| FolderError::Read {
            name: name.clone(),
            error,
        })?;
        let text = decompile(&root, name).map_err(|error| FolderError::Decompile {
            name: name.clone(),
            error,
        })?;
        sources.push((name.clone(), text));
    }
    let mut manifest =
        serde_json::to_string_pretty(&contents.manifest).unwrap_or_else(|_| "{}".to_string());
    manifest.push('\n');
    Ok(SourceBundle {
        manifest,
        sources,
        resources: contents.resources.clone(),
    })
}

/// Writes `bundle` into `out`, which must not exist or be empty. Names come from
/// [`crate::bundle::read`], which already rejected absolute and `..` paths; every path is
/// checked again to stay below `out`.
pub fn write_source_bundle(out: &Path, bundle: &SourceBundle) -> Result<(), FolderError> {
    let io_error = |path: &Path| {
        let path = path.to_path_buf();
        move |error| FolderError::Io { path, error }
    };
    if out.exists() {
        let mut entries = std::fs::read_dir(out).map_err(io_error(out))?;
        if entries.next().is_some() {
            return Err(FolderError::NotEmpty(out.to_path_buf()));
        }
    }
    std::fs::create_dir_all(out).map_err(io_error(out))?;
    let write = |relative: &str, bytes: &[u8]| -> Result<(), FolderError> {
        let mut path = out.to_path_buf();
        for part in relative.split('/') {
            if part.is_empty() || part == "." || part == ".." || part.contains('\\') {
                return Err(FolderError::Io {
                    path: out.join(relative),
                    error: io::Error::new(io::ErrorKind::InvalidInput, "unsafe path"),
                });
            }
            path.push(part);
        }
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).map_err(io_error(parent))?;
        }
        std::fs::write(&path, bytes).map_err(io_error(&path))
    };
    write("manifest.json", bundle.manifest.as_bytes())?;
    std::fs::create_dir_all(out.join("sources")).map_err(io_error(&out.join("sources")))?;
    for (name, text) in &bundle.sources {
        write(&format!("sources/{name}.lf"), text.as_bytes())?;
    }
    for (path, bytes) in &bundle.resources {
        write(&format!("resources/{path}"), bytes)?;
    }
    Ok(())
}
