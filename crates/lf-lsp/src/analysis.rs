//! Diagnostics for a changed file and the workspace files it affects. The diagnostics are lf-
//! check's (syntax included), for the same text the editor shows; this module picks the files,
//! matches them to open documents and converts the results.

use crate::checker::{self, Checked, Checker};
use crate::convert;
use crate::uri::{self, path_uri};
use lf_ide::snapshot::Snapshot;
use lf_ide::source::Source;
use lf_syntax::{Diagnostic, Encoding};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use tower_lsp_server::ls_types::{self as lsp, Uri};

pub struct Published {
    pub uri: Uri,
    pub version: Option<i32>,
    pub diagnostics: Vec<lsp::Diagnostic>,
}

/// What happened to a file.
pub enum Change<'a> {
    /// Opened or edited: the buffer's text (in the snapshot) is what counts.
    Buffer(&'a Arc<Source>),
    /// Closed: disk counts again.
    Closed(&'a Path),
    /// Changed, created or deleted on disk.
    Disk(&'a Path),
}

/// Re-analyses after `change` and returns the diagnostics of every affected file.
pub fn changed(
    checker: &mut Checker,
    snapshot: &Snapshot,
    change: Change,
    encoding: Encoding,
) -> Vec<Published> {
    let paths: Vec<PathBuf> = match change {
        Change::Buffer(source) => match &source.path {
            Some(path) => checker.set_buffer(path, source),
            // Not a file (e.g. `untitled:`): syntax diagnostics only.
            None => return vec![syntax_only(source, encoding)],
        },
        Change::Closed(path) => checker.close_buffer(path),
        Change::Disk(path) => checker.disk_changed(path),
    };
    let mut out = Vec::new();
    for path in paths {
        if is_manifest(&path) {
            out.extend(publish_bundle_document(checker, &path, encoding));
            continue;
        }
        if checker::is_config(&path) {
            out.extend(publish_config(checker, &path));
            continue;
        }
        if let Some(published) = publish_too_large(checker, &path) {
            out.push(published);
            continue;
        }
        match checker.check(&path) {
            Some(checked) => out.extend(publish(snapshot, checked, encoding)),
            None => {
                // No longer part of the workspace (deleted): clear what was shown.
                let uri = snapshot
                    .by_path(&path)
                    .map(|s| uri::of(s))
                    .or_else(|| path_uri(&path));
                if let Some(uri) = uri {
                    if snapshot.get(uri.as_str()).is_some_and(|s| s.is_open()) {
                        if let Some(source) = snapshot.get(uri.as_str()) {
                            out.push(syntax_only(source, encoding));
                        }
                    } else {
                        out.push(Published {
                            uri,
                            version: None,
                            diagnostics: Vec::new(),
                        });
                    }
                }
            }
        }
    }
    out
}

/// Every workspace file with diagnostics, for the first publish after `initialized`: the
/// `.lf` files, then the manifests and library files with problems. Files without diagnostics
/// are not published, but their snapshot copies take lf-check's model all the same.
pub fn initial(checker: &mut Checker, snapshot: &Snapshot, encoding: Encoding) -> Vec<Published> {
    let mut out: Vec<Published> = Vec::new();
    for checked in checker.all() {
        if checked.analysis.diagnostics.is_empty() {
            adopt(snapshot, &checked);
        } else {
            out.extend(publish(snapshot, checked, encoding));
        }
    }
    for document in checker.bundle_documents() {
        out.extend(convert_document(&document, encoding));
    }
    if let Some((path, _)) = checker.config_problem() {
        out.extend(publish_config(checker, &path));
    }
    for (path, _) in checker.too_large() {
        out.extend(publish_too_large(checker, &path));
    }
    out
}

/// A file over 4 GiB: one error at its start saying why it is not analysed (it is never lexed:
/// spans cannot address it). `None` if `path` is not such a file.
fn publish_too_large(checker: &mut Checker, path: &Path) -> Option<Published> {
    let path = lf_check::fs::normalize(path);
    let (_, reason) = checker.too_large().into_iter().find(|(p, _)| *p == path)?;
    Some(Published {
        uri: path_uri(&path)?,
        version: None,
        diagnostics: vec![lsp::Diagnostic {
            range: lsp::Range::default(),
            severity: Some(lsp::DiagnosticSeverity::ERROR),
            source: Some("lfc".to_string()),
            message: format!("{reason}; this file is not analysed"),
            ..lsp::Diagnostic::default()
        }],
    })
}

/// An `lfc.toml`'s problem (at its start: TOML errors carry no span lf-check keeps), or none.
fn publish_config(checker: &mut Checker, path: &Path) -> Option<Published> {
    let diagnostics = match checker.config_problem() {
        Some((problem, message)) if problem == lf_check::fs::normalize(path) => {
            vec![lsp::Diagnostic {
                range: lsp::Range::default(),
                severity: Some(lsp::DiagnosticSeverity::ERROR),
                source: Some("lfc".to_string()),
                message,
                ..lsp::Diagnostic::default()
            }]
        }
        _ => Vec::new(),
    };
    Some(Published {
        uri: path_uri(path)?,
        version: None,
        diagnostics,
    })
}

fn is_manifest(path: &Path) -> bool {
    path.file_name().is_some_and(|name| name == "manifest.json")
}

/// A manifest's diagnostics after it changed on disk: its problems, or none (which clears what
/// was shown).
fn publish_bundle_document(
    checker: &mut Checker,
    path: &Path,
    encoding: Encoding,
) -> Option<Published> {
    let path = lf_check::fs::normalize(path);
    match checker
        .bundle_documents()
        .into_iter()
        .find(|d| d.path == path)
    {
        Some(document) => convert_document(&document, encoding),
        None => Some(Published {
            uri: path_uri(&path)?,
            version: None,
            diagnostics: Vec::new(),
        }),
    }
}

/// A document that is not a `.lf` file (a manifest, a library bundle), read from disk.
fn convert_document(document: &lf_check::Document, encoding: Encoding) -> Option<Published> {
    let uri = path_uri(&document.path)?;
    let source = uri::buffer(&uri, None, document.text.to_string());
    Some(Published {
        uri,
        version: None,
        diagnostics: convert_all(&source, &document.diagnostics, encoding, &|_| None),
    })
}

pub fn syntax_only(source: &Source, encoding: Encoding) -> Published {
    let diagnostics = &source.parse().diagnostics;
    Published {
        uri: uri::of(source),
        version: source.version,
        diagnostics: convert_all(source, diagnostics, encoding, &|_| None),
    }
}

fn publish(snapshot: &Snapshot, checked: Checked, encoding: Encoding) -> Option<Published> {
    // The open document (or scanned file) with this text, else a view of the checker's text.
    let known = snapshot
        .by_path(&checked.path)
        .filter(|s| s.text.as_str() == &*checked.text)
        .cloned();
    let source = match known {
        Some(source) => source,
        None => {
            let uri = snapshot
                .by_path(&checked.path)
                .map(|s| uri::of(s))
                .or_else(|| path_uri(&checked.path));
            let uri = uri?;
            Arc::new(uri::buffer(&uri, None, checked.text.to_string()))
        }
    };
    source.adopt_analysis(&checked.text, checked.parse.clone(), &checked.analysis);
    let related = |file: &str| related_source(snapshot, file);
    Some(Published {
        uri: uri::of(&source),
        version: source.version,
        diagnostics: convert_all(&source, &checked.analysis.diagnostics, encoding, &related),
    })
}

/// Hands lf-check's analysis to the snapshot's copy of a file with the same text, if any.
fn adopt(snapshot: &Snapshot, checked: &Checked) {
    if let Some(source) = snapshot
        .by_path(&checked.path)
        .filter(|s| s.text.as_str() == &*checked.text)
    {
        source.adopt_analysis(&checked.text, checked.parse.clone(), &checked.analysis);
    }
}

fn convert_all(
    source: &Source,
    diagnostics: &[Diagnostic],
    encoding: Encoding,
    related: &dyn Fn(&str) -> Option<Arc<Source>>,
) -> Vec<lsp::Diagnostic> {
    diagnostics
        .iter()
        .map(|d| convert::diagnostic(source, d, encoding, related))
        .collect()
}

/// A related location's file as lf-check names it (a path).
fn related_source(snapshot: &Snapshot, file: &str) -> Option<Arc<Source>> {
    let path = Path::new(file);
    snapshot
        .files
        .iter()
        .find(|s| {
            s.path
                .as_deref()
                .is_some_and(|p| p == path || p.ends_with(path))
        })
        .cloned()
}
