//! A file as the CLI shows it: its display path, text and line index.

use lf_syntax::{Encoding, LineIndex};

pub struct SourceFile {
    /// The path as the user should read it (relative when given relative; `-` names stdin).
    pub path: String,
    pub text: String,
    pub line_index: LineIndex,
}

/// A 1-based position for humans: column in Unicode scalars, plus the byte offset.
#[derive(Clone, Copy, serde::Serialize)]
pub struct Position {
    pub line: u32,
    pub column: u32,
    pub offset: u32,
}

impl SourceFile {
    pub fn new(path: impl Into<String>, text: impl Into<String>) -> SourceFile {
        let text = text.into();
        let line_index = LineIndex::new(&text);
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
