//! The parser (spec §3): a chumsky grammar over the non-trivia tokens.
//!
//! The lexer's stream is filtered first (trivia and LF0007 error tokens dropped; unclosed scripts,
//! strings and malformed numbers kept as what they were meant to be), a cheap pre-pass enforces
//! the nesting limit (LF0023), and the grammar in [`grammar`] builds the AST while emitting the
//! LF00xx diagnostics. Errors carry token-index spans until they are turned into [`Diagnostic`]s.

mod error;
mod grammar;

use crate::{ast, token::LexError, Code, Diagnostic, Span, Token, TokenKind};
use chumsky::prelude::*;
use error::PError;

/// The deepest nesting of brackets and operators the parser accepts (spec §4.5.1, LF0023).
pub(crate) const MAX_DEPTH: u32 = 256;

/// Nesting above this runs the parser on a thread with a large stack.
const INLINE_DEPTH: u32 = 40;

/// What the grammar closures need besides the tokens: the source and the byte span of each
/// non-trivia token.
pub(crate) struct Cx<'s> {
    pub text: &'s str,
    pub kinds: Vec<TokenKind>,
    pub spans: Vec<Span>,
    pub eof: u32,
    /// The file ends inside an unclosed script (LF0002): unclosed brackets are its fault.
    pub ends_in_script: bool,
    /// Token indices right after a skipped LF0007 character; an LF0010 there is its echo.
    pub after_bad_char: Vec<usize>,
}

impl Cx<'_> {
    /// The byte span covering the tokens `span.start..span.end` (token indices). An empty range
    /// becomes an empty span at the start of the next token (or the end of the file).
    pub fn span(&self, span: SimpleSpan) -> Span {
        let start = self.offset(span.start);
        if span.end > span.start {
            let end = self.spans.get(span.end - 1).map_or(self.eof, |s| s.end);
            Span::new(start, end.max(start))
        } else {
            Span::empty(start)
        }
    }

    fn offset(&self, index: usize) -> u32 {
        self.spans.get(index).map_or(self.eof, |s| s.start)
    }

    pub fn token_span(&self, index: usize) -> Span {
        self.spans
            .get(index)
            .copied()
            .unwrap_or(Span::empty(self.eof))
    }

    pub fn text_of(&self, span: Span) -> &str {
        self.text.get(span.range()).unwrap_or("")
    }

    pub fn name(&self, span: SimpleSpan) -> ast::Name {
        let span = self.span(span);
        ast::Name {
            text: self.text_of(span).to_owned(),
            span,
        }
    }

    /// How a token reads in "found …": names and numbers are quoted, the rest described.
    pub fn found(&self, index: usize) -> String {
        match self.kinds.get(index) {
            None => "end of file".to_owned(),
            Some(kind @ (TokenKind::Ident | TokenKind::Number)) => {
                let text = self.text_of(self.token_span(index));
                if text.chars().count() > 40 {
                    kind.describe().to_owned()
                } else {
                    format!("`{text}`")
                }
            }
            Some(kind) => kind.describe().to_owned(),
        }
    }
}

/// The kind the parser sees for a lexer token, or `None` to skip it.
fn parser_kind(kind: TokenKind) -> Option<TokenKind> {
    match kind {
        kind if kind.is_trivia() => None,
        TokenKind::Error(error) => match error {
            LexError::UnclosedScript => Some(TokenKind::Script),
            LexError::UnclosedString | LexError::UnknownEscape => Some(TokenKind::String),
            LexError::MalformedNumber | LexError::LeadingDot => Some(TokenKind::Number),
            LexError::InvalidUtf8 | LexError::UnexpectedChar => None,
        },
        kind => Some(kind),
    }
}

pub(crate) fn parse_tokens(text: &str, tokens: &[Token]) -> (ast::File, Vec<Diagnostic>) {
    let file_span = Span::new(0, u32::try_from(text.len()).unwrap_or(u32::MAX));
    let mut prepared = prepare(text, tokens);
    if prepared.cx.kinds.is_empty() {
        let diagnostic = Diagnostic::new(Code::LF0014, Span::empty(0), "file contains no state")
            .with_help("a file holds one root state: `name { … }`");
        return (
            ast::File {
                root: None,
                span: file_span,
            },
            vec![diagnostic],
        );
    }
    let root = prepared.run(grammar::file);
    (
        ast::File {
            root,
            span: file_span,
        },
        prepared.diagnostics,
    )
}

/// One expression alone (an empty text is an error at its start).
pub(crate) fn parse_expression(
    text: &str,
    tokens: &[Token],
) -> (Option<ast::Expr>, Vec<Diagnostic>) {
    let mut prepared = prepare(text, tokens);
    let expr = prepared.run(grammar::expression_fragment);
    (expr, prepared.diagnostics)
}

/// One type alone (an empty text is an error at its start).
pub(crate) fn parse_type(text: &str, tokens: &[Token]) -> (Option<ast::Type>, Vec<Diagnostic>) {
    let mut prepared = prepare(text, tokens);
    let ty = prepared.run(grammar::type_fragment);
    (ty, prepared.diagnostics)
}

/// The tokens the grammar sees, with the nesting limit applied.
struct Prepared<'s> {
    cx: Cx<'s>,
    diagnostics: Vec<Diagnostic>,
    /// Too deep: the grammar's own diagnostics would only repeat LF0023.
    quiet: bool,
    depth: u32,
}

impl Prepared<'_> {
    /// Runs `grammar` (on a big stack when the nesting is deep) and keeps its diagnostics.
    fn run<T: Send>(&mut self, grammar: Grammar<T>) -> Option<T> {
        let (output, errors) = if self.depth > INLINE_DEPTH {
            run_with_big_stack(&self.cx, grammar)
        } else {
            run(&self.cx, grammar)
        };
        if !self.quiet {
            self.diagnostics
                .extend(error::to_diagnostics(&self.cx, errors));
        }
        output
    }
}

/// A start rule of the grammar: a file, an expression or a type.
type Grammar<T> = for<'s> fn(&'s Cx<'s>) -> grammar::Start<'s, T>;

fn prepare<'s>(text: &'s str, tokens: &[Token]) -> Prepared<'s> {
    let eof = u32::try_from(text.len()).unwrap_or(u32::MAX);
    let mut kinds = Vec::with_capacity(tokens.len());
    let mut spans = Vec::with_capacity(tokens.len());
    let mut after_bad_char = Vec::new();
    for token in tokens {
        if let Some(kind) = parser_kind(token.kind) {
            kinds.push(kind);
            spans.push(token.span);
        } else if token.kind == TokenKind::Error(LexError::UnexpectedChar)
            && after_bad_char.last() != Some(&kinds.len())
        {
            after_bad_char.push(kinds.len());
        }
    }
    let ends_in_script = tokens
        .last()
        .is_some_and(|t| t.kind == TokenKind::Error(LexError::UnclosedScript));

    let depth = depth_check(&kinds);
    let mut diagnostics = Vec::new();
    let mut quiet = false;
    if let Some(cut) = depth.too_deep {
        diagnostics.push(Diagnostic::new(
            Code::LF0023,
            spans[cut],
            format!("nesting is deeper than {MAX_DEPTH} levels"),
        ));
        // Parse what comes before the offending token for an AST; its diagnostics would only
        // repeat the one above (every opener is unclosed), so they are dropped.
        kinds.truncate(cut);
        spans.truncate(cut);
        quiet = true;
    }
    Prepared {
        cx: Cx {
            text,
            kinds,
            spans,
            eof,
            ends_in_script,
            after_bad_char,
        },
        diagnostics,
        quiet,
        depth: depth.max,
    }
}

fn run<T>(cx: &Cx<'_>, grammar: Grammar<T>) -> (Option<T>, Vec<PError>) {
    let parser = grammar(cx);
    let (output, errors) = parser.parse(&cx.kinds[..]).into_output_errors();
    (output.flatten(), errors)
}

/// Deeply nested input recurses deeply; give it room instead of risking the caller's stack.
fn run_with_big_stack<T: Send>(cx: &Cx<'_>, grammar: Grammar<T>) -> (Option<T>, Vec<PError>) {
    std::thread::scope(|scope| {
        let handle = std::thread::Builder::new()
            .name("lf-parser".into())
            .stack_size(256 << 20)
            .spawn_scoped(scope, || run(cx, grammar));
        match handle {
            Ok(handle) => match handle.join() {
                Ok(result) => result,
                Err(panic) => std::panic::resume_unwind(panic),
            },
            Err(_) => run(cx, grammar),
        }
    })
}

struct Depth {
    max: u32,
    /// The index of the token at which the nesting first exceeds [`MAX_DEPTH`].
    too_deep: Option<usize>,
}

/// Measures the nesting the grammar will recurse through: open brackets plus the operators
/// chained inside each (every operator adds one level to the expression tree). Operator counts
/// reset where an expression must end (`;`, `,`, arrows and element keywords).
fn depth_check(kinds: &[TokenKind]) -> Depth {
    use TokenKind::*;
    let mut frames: Vec<u32> = Vec::new();
    let mut ops: u32 = 0;
    let mut total_ops: u32 = 0;
    let mut max = 0;
    for (index, &kind) in kinds.iter().enumerate() {
        match kind {
            LBrace | LParen | LBracket => {
                frames.push(ops);
                ops = 0;
            }
            RBrace | RParen | RBracket => {
                total_ops -= ops;
                ops = frames.pop().unwrap_or(0);
            }
            Not | Minus | Hash | Or | And | EqEq | NotEq | Lt | LtEq | Gt | GtEq | DotDot
            | Plus | Star | Slash | Percent | LinkArrow => {
                ops += 1;
                total_ops += 1;
            }
            Semicolon | Comma | Arrow | FirstChild | Port | Entry | Exit | Action | Where
            | Barrier | ClientData | ParameterType | ResultType | VariableType => {
                total_ops -= ops;
                ops = 0;
            }
            _ => {}
        }
        let depth = frames.len() as u32 + total_ops;
        max = max.max(depth);
        if depth > MAX_DEPTH {
            return Depth {
                max,
                too_deep: Some(index),
            };
        }
    }
    Depth {
        max,
        too_deep: None,
    }
}
