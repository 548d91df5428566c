//! Diagnostics for a changed file and the workspace files it affects. The diagnostics come from
//! the shared front end (and, through it, the checker); this module only chooses the files and
//! converts the results.

use crate::convert;
use crate::source::Source;
use crate::workspace::Snapshot;
use lf_syntax::{ast, Diagnostic, Encoding};
use std::sync::Arc;
use tower_lsp_server::ls_types::{self as lsp, Uri};

pub struct Published {
    pub uri: Uri,
    pub version: Option<i32>,
    pub diagnostics: Vec<lsp::Diagnostic>,
}

/// The files whose diagnostics may change when `changed` changes: itself, and every file that
/// links the machine it defines (a changed library re-checks the files that link it).
pub fn affected(snapshot: &Snapshot, changed: &Uri) -> Vec<Arc<Source>> {
    let mut out = Vec::new();
    let Some(source) = snapshot.get(changed) else {
        return out;
    };
    out.push(source.clone());
    let mut names: Vec<String> = source.stem().into_iter().collect();
    if let Some(name) = source.machine_name() {
        names.push(name.to_string());
    }
    names.sort();
    names.dedup();
    for other in &snapshot.files {
        if other.uri == *changed {
            continue;
        }
        if names.iter().any(|n| links_to(other, n)) {
            out.push(other.clone());
        }
    }
    out
}

fn links_to(source: &Source, machine: &str) -> bool {
    if !source.text.contains(machine) {
        return false;
    }
    fn visit(state: &ast::State, machine: &str) -> bool {
        if let ast::StateKind::Link(link) = &state.kind {
            if let ast::LinkTarget::Static(name) = &link.target {
                if name.text == machine {
                    return true;
                }
            }
        }
        state.children().any(|child| visit(child, machine))
    }
    source
        .parse()
        .file
        .root
        .as_ref()
        .is_some_and(|root| visit(root, machine))
}

/// Every diagnostic of one file, in lf-syntax form.
pub fn file_diagnostics(_snapshot: &Snapshot, source: &Source) -> Vec<Diagnostic> {
    source.parse().diagnostics.clone()
}

pub fn publish(snapshot: &Snapshot, sources: &[Arc<Source>], encoding: Encoding) -> Vec<Published> {
    sources
        .iter()
        .map(|source| {
            let diagnostics = file_diagnostics(snapshot, source);
            let related = |file: &str| related_source(snapshot, source, file);
            Published {
                uri: source.uri.clone(),
                version: source.version,
                diagnostics: diagnostics
                    .iter()
                    .map(|d| convert::diagnostic(source, d, encoding, &related))
                    .collect(),
            }
        })
        .collect()
}

/// A related location's file as lf-check names it (a path, relative or absolute).
fn related_source(snapshot: &Snapshot, from: &Source, file: &str) -> Option<Arc<Source>> {
    let path = std::path::Path::new(file);
    snapshot
        .files
        .iter()
        .find(|s| match &s.path {
            Some(p) => p == path || p.ends_with(path),
            None => false,
        })
        .cloned()
        .or_else(|| {
            (from.path.as_deref() == Some(path)).then(|| snapshot.get(&from.uri).cloned())?
        })
}
