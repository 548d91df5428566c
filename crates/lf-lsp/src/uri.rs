//! Documents are named by URI on the wire and by key (the URI's text) and path in the editor
//! features: the conversions between them.

use lf_ide::source::Source;
use std::path::{Path, PathBuf};
use std::str::FromStr;
use tower_lsp_server::ls_types::Uri;

/// The path of a `file:` URI.
pub fn uri_path(uri: &Uri) -> Option<PathBuf> {
    if !uri.as_str().starts_with("file:") {
        return None;
    }
    uri.to_file_path().map(|path| path.into_owned())
}

/// The URI of a file on disk, in lf-ide's one encoding (so the keys of files the server finds
/// are the URIs that hovers link to).
pub fn path_uri(path: &Path) -> Option<Uri> {
    Uri::from_str(&lf_ide::uri::file_uri(path)).ok()
}

/// The URI of a file (its key was made from one).
pub fn of(source: &Source) -> Uri {
    Uri::from_str(&source.key).unwrap_or_else(|_| {
        // Keys are URIs the server received or made from paths; a key that does not parse
        // back would be a bug, and a file URI of the path is the best answer then.
        source
            .path
            .as_deref()
            .and_then(path_uri)
            .unwrap_or_else(|| Uri::from_str("untitled:unknown").expect("a valid URI"))
    })
}

/// An editor buffer named by `uri`.
pub fn buffer(uri: &Uri, version: Option<i32>, text: String) -> Source {
    Source::from_text(uri.as_str().to_string(), uri_path(uri), version, text)
}

/// A file read from disk.
pub fn disk_file(uri: &Uri, path: PathBuf, bytes: Vec<u8>) -> Source {
    Source::from_bytes(uri.as_str().to_string(), path, bytes)
}
