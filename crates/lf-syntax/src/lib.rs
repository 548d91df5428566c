//! The front end of lfc: a lossless lexer, an error-tolerant parser producing a typed AST with
//! byte spans, the line index, the diagnostics model and the formatter. See `README.md` for the
//! map of modules.

pub mod ast;
pub mod codes;
pub mod diagnostic;
pub mod explanations;
pub mod format;
pub mod lexer;
pub mod line_index;
mod parser;
pub mod read;
pub mod sizing;
pub mod span;
pub mod token;
pub mod visit;

pub use codes::Code;
pub use diagnostic::{Diagnostic, Severity};
pub use explanations::Explanation;
pub use line_index::{Encoding, LineCol, LineIndex};
pub use read::{read_file, too_large, MAX_FILE_LEN};
pub use span::Span;
pub use token::{Token, TokenKind};

/// Everything the front end knows about one file.
#[derive(Clone, Debug)]
pub struct Parse {
    pub file: ast::File,
    /// The lossless token stream, trivia included.
    pub tokens: Vec<Token>,
    /// Lexer and parser diagnostics, sorted by position.
    pub diagnostics: Vec<Diagnostic>,
}

impl Parse {
    pub fn has_errors(&self) -> bool {
        self.diagnostics.iter().any(Diagnostic::is_error)
    }
}

/// Parses a file given as text.
pub fn parse(text: &str) -> Parse {
    let lexed = lexer::lex(text);
    finish(text, lexed)
}

/// Parses a file given as bytes; invalid UTF-8 is LF0001 and an empty AST (spec §2.1).
pub fn parse_bytes(bytes: &[u8]) -> Parse {
    match std::str::from_utf8(bytes) {
        Ok(text) => parse(text),
        Err(_) => {
            let lexed = lexer::lex_bytes(bytes);
            let span = Span::new(0, bytes.len() as u32);
            Parse {
                file: ast::File { root: None, span },
                tokens: lexed.tokens,
                diagnostics: lexed.diagnostics,
            }
        }
    }
}

/// One expression or one type parsed alone (see [`parse_expression`], [`parse_type`]).
#[derive(Clone, Debug)]
pub struct Fragment<T> {
    /// `None` when nothing could be read as one (the diagnostics say why).
    pub node: Option<T>,
    /// The lossless token stream, trivia included.
    pub tokens: Vec<Token>,
    /// Lexer and parser diagnostics, sorted by position; text after the fragment is LF0010.
    pub diagnostics: Vec<Diagnostic>,
}

impl<T> Fragment<T> {
    pub fn has_errors(&self) -> bool {
        self.diagnostics.iter().any(Diagnostic::is_error)
    }
}

/// Parses `text` as one expression, by the rules an expression follows in a file (a debugger's
/// watch, `lfc`'s evaluate). Spans are offsets into `text`.
pub fn parse_expression(text: &str) -> Fragment<ast::Expr> {
    let lexed = lexer::lex(text);
    let (node, diagnostics) = parser::parse_expression(text, &lexed.tokens);
    fragment(node, lexed, diagnostics)
}

/// Parses `text` as one type (`int`, `[3]float`, `{ string name; … }`), as a RaceCom
/// descriptor holds one. Spans are offsets into `text`.
pub fn parse_type(text: &str) -> Fragment<ast::Type> {
    let lexed = lexer::lex(text);
    let (node, diagnostics) = parser::parse_type(text, &lexed.tokens);
    fragment(node, lexed, diagnostics)
}

fn fragment<T>(node: Option<T>, lexed: lexer::Lexed, parsed: Vec<Diagnostic>) -> Fragment<T> {
    let mut diagnostics = lexed.diagnostics;
    diagnostics.extend(parsed);
    diagnostic::sort(&mut diagnostics);
    Fragment {
        node,
        tokens: lexed.tokens,
        diagnostics,
    }
}

fn finish(text: &str, lexed: lexer::Lexed) -> Parse {
    let (file, parse_diagnostics) = parser::parse_tokens(text, &lexed.tokens);
    let mut diagnostics = lexed.diagnostics;
    diagnostics.extend(parse_diagnostics);
    diagnostic::sort(&mut diagnostics);
    Parse {
        file,
        tokens: lexed.tokens,
        diagnostics,
    }
}

impl ast::Script {
    /// The script's text: the raw content of a block, the unescaped value of a string form.
    pub fn value<'a>(&self, source: &'a str) -> std::borrow::Cow<'a, str> {
        match self.form {
            ast::ScriptForm::Block => std::borrow::Cow::Borrowed(self.content.text(source)),
            ast::ScriptForm::String => {
                std::borrow::Cow::Owned(lexer::string_value(self.span.text(source)))
            }
        }
    }
}
