//! A file as the CLI shows it: its display path, text and line index.

use lf_syntax::{Encoding, LineIndex};
use std::sync::Arc;

/// Text and line index are shared with the workspace that read them (`lfc check` shows every
/// file with diagnostics at once; copies would double their memory).
pub struct SourceFile {
    /// The path as the user should read it (relative when given relative; `-` names stdin).
    pub path: String,
    pub text: Arc<str>,
    pub line_index: Arc<LineIndex>,
}

/// A 1-based position for humans: column in Unicode scalars, plus the byte offset.
#[derive(Clone, Copy, serde::Serialize)]
pub struct Position {
    pub line: u32,
    pub column: u32,
    pub offset: u32,
}

impl SourceFile {
    pub fn new(path: impl Into<String>, text: impl Into<Arc<str>>) -> SourceFile {
        let text = text.into();
        let line_index = Arc::new(LineIndex::new(&text));
        SourceFile {
            path: path.into(),
            text,
            line_index,
        }
    }

    /// A file whose text and line index were already made (by a workspace).
    pub fn shared(path: impl Into<String>, text: Arc<str>, line_index: Arc<LineIndex>) -> Self {
        SourceFile {
            path: path.into(),
            text,
            line_index,
        }
    }

    pub fn position(&self, offset: u32) -> Position {
        let at = self
            .line_index
            .line_col(&self.text, offset, Encoding::Scalar);
        Position {
            line: at.line + 1,
            column: at.column + 1,
            offset: offset.min(self.text.len() as u32),
        }
    }

    pub fn line_text(&self, line: u32) -> &str {
        self.line_index.line_span(line, &self.text).text(&self.text)
    }
}
