//! The parser (spec §3). Placeholder until the chumsky grammar lands: returns no root.

use crate::{ast, Diagnostic, Span, Token};

pub(crate) fn parse_tokens(text: &str, _tokens: &[Token]) -> (ast::File, Vec<Diagnostic>) {
    (
        ast::File {
            root: None,
            span: Span::new(0, text.len() as u32),
        },
        Vec::new(),
    )
}
