//! Building `.bundle` files from bundle folders (spec §6): what `lfc bundle` and `lfc push` do.
//! The folders are checked together (so links between them resolve); when nothing blocks, each
//! folder's `sources/*.lf` are lowered and packed with its compiled manifest and `resources/**`.
//! Everything the user must see comes back as diagnostics per document, for the caller to render.

use crate::{Analysis, DiskFiles, Document, LoadError, Options, Workspace};
use lf_model::bundle::{BundleContents, BundleError};
use lf_syntax::{Diagnostic, Severity};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// One packed bundle: its name (the folder's) and its `.bundle` bytes.
#[derive(Clone, Debug, PartialEq)]
pub struct Packed {
    pub name: String,
    /// The folder it was built from, as given.
    pub dir: PathBuf,
    pub bytes: Vec<u8>,
}

/// The outcome of [`build`]: every diagnostic, and the bundles when nothing blocked.
#[derive(Clone, Debug, Default)]
pub struct Build {
    /// The check's documents, then lowering's (LF5016), each with the text its spans point into.
    pub documents: Vec<Document>,
    /// One per folder, in the order given; empty when any diagnostic blocks packing (an error,
    /// or a warning with `deny_warnings`): either every bundle is built or none is.
    pub bundles: Vec<Packed>,
}

/// What stops a build other than diagnostics.
#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    #[error(transparent)]
    Load(#[from] LoadError),
    #[error("`{}` is not a bundle folder", .0.display())]
    NotABundle(PathBuf),
    #[error("cannot read `{}`: {source}", path.display())]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot pack bundle `{name}`: {source}")]
    Pack { name: String, source: BundleError },
}

/// Checks the bundle folders `dirs` as one workspace and packs each of them.
pub fn build(dirs: &[PathBuf], options: Options, deny_warnings: bool) -> Result<Build, BuildError> {
    for dir in dirs {
        if !dir.is_dir() {
            return Err(BuildError::NotABundle(dir.clone()));
        }
    }
    let workspace = Workspace::load(Arc::new(DiskFiles), dirs, options)?;
    let mut analysis = Analysis::new(workspace);
    let mut documents = analysis.check().documents;
    let blocks = |diagnostics: &[Diagnostic]| {
        diagnostics.iter().any(|d| {
            d.severity == Severity::Error || (deny_warnings && d.severity == Severity::Warning)
        })
    };
    if documents.iter().any(|d| blocks(&d.diagnostics)) {
        return Ok(Build {
            documents,
            bundles: Vec::new(),
        });
    }
    let mut bundles = Vec::new();
    for dir in dirs {
        let (name, contents) = lower_folder(&analysis, dir, &mut documents)?;
        if let Some(contents) = contents {
            let bytes = lf_model::bundle::write(&contents).map_err(|source| BuildError::Pack {
                name: name.clone(),
                source,
            })?;
            bundles.push(Packed {
                name,
                dir: dir.clone(),
                bytes,
            });
        }
    }
    if bundles.len() < dirs.len() {
        bundles.clear();
    }
    Ok(Build { documents, bundles })
}

/// The contents of the bundle folder `dir` (checked without blocking diagnostics), or `None`
/// when lowering refused a file (its diagnostics appended to `documents`).
fn lower_folder(
    analysis: &Analysis,
    dir: &Path,
    documents: &mut Vec<Document>,
) -> Result<(String, Option<BundleContents>), BuildError> {
    let read_error = |path: &Path| {
        let path = path.to_path_buf();
        move |source| BuildError::Read { path, source }
    };
    let absolute = std::fs::canonicalize(dir).map_err(read_error(dir))?;
    let name = absolute
        .file_name()
        .and_then(|n| n.to_str())
        .ok_or_else(|| BuildError::NotABundle(dir.to_path_buf()))?
        .to_string();
    let workspace = analysis.workspace();
    let same_folder =
        |candidate: &Path| std::fs::canonicalize(candidate).ok() == Some(absolute.clone());
    let Some((_, bundle)) = workspace.bundles().find(|(_, b)| same_folder(&b.dir)) else {
        return Err(BuildError::NotABundle(dir.to_path_buf()));
    };
    // A manifest without a version has an error diagnostic, so it never gets here.
    let manifest = bundle
        .manifest
        .compiled(&name)
        .ok_or_else(|| BuildError::NotABundle(dir.to_path_buf()))?;

    let sources = absolute.join("sources");
    let mut state_machines = Vec::new();
    let mut refused = false;
    for file in bundle.files.iter().filter_map(|&id| workspace.file(id)) {
        // Only `sources/*.lf` compile (§6.1); the checker warns about the rest (LF5013).
        let in_sources = file
            .path
            .parent()
            .and_then(|p| std::fs::canonicalize(p).ok())
            .is_some_and(|p| p == sources);
        if !in_sources {
            continue;
        }
        match lf_model::lower(&file.syntax().file, &file.text) {
            Ok(root) => {
                let root_name = file.root_name().unwrap_or_else(|| file.stem()).to_string();
                state_machines.push((root_name, lf_model::to_json(&root).into_bytes()));
            }
            Err(error) => {
                refused = true;
                documents.push(Document {
                    path: file.path.clone(),
                    text: file.text.clone(),
                    line_index: file.line_index.clone(),
                    diagnostics: error.diagnostics,
                });
            }
        }
    }
    if refused {
        return Ok((name, None));
    }
    let resources_dir = dir.join("resources");
    let resources =
        lf_model::folder::resources(&resources_dir).map_err(read_error(&resources_dir))?;
    let contents = BundleContents {
        manifest,
        state_machines,
        resources,
    };
    Ok((name, Some(contents)))
}
