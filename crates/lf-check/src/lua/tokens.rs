//! The lexical classes of a script's Lua tokens (full_moon's lexer, Lua 5.3), at `.lf` byte
//! positions, for semantic highlighting. What names mean comes from the model's occurrences.

use full_moon::tokenizer::{Lexer, LexerResult, TokenType};
use full_moon::LuaVersion;
use lf_syntax::Span;

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum LuaClass {
    Keyword,
    String,
    Number,
    Comment,
    Name,
    Operator,
}

/// `content` as full_moon can read it without panicking: its lexer takes a backtick for a
/// string quote and then, built without the `cfxlua`/`luau` features, reaches `unreachable!`
/// (full_moon 3.0). A backtick is never Lua 5.3 outside strings and comments, so each becomes
/// `$`, another character Lua does not have, of the same width (positions stay).
pub fn lexable(content: &str) -> std::borrow::Cow<'_, str> {
    match content.contains('`') {
        true => content.replace('`', "$").into(),
        false => content.into(),
    }
}

/// The tokens of the Lua text `content` that starts at byte `base` of the `.lf` file, in
/// order, whitespace left out. A text the lexer cannot read at all gives nothing.
pub fn classify(content: &str, base: u32) -> Vec<(Span, LuaClass)> {
    let content = &*lexable(content);
    let tokens = match Lexer::new(content, LuaVersion::lua53()).collect() {
        LexerResult::Ok(tokens) | LexerResult::Recovered(tokens, _) => tokens,
        LexerResult::Fatal(_) => return Vec::new(),
    };
    let mut out = Vec::new();
    for token in tokens {
        let class = match token.token_type() {
            TokenType::Identifier { .. } => LuaClass::Name,
            TokenType::Number { .. } => LuaClass::Number,
            TokenType::StringLiteral { .. } => LuaClass::String,
            TokenType::SingleLineComment { .. } | TokenType::MultiLineComment { .. } => {
                LuaClass::Comment
            }
            TokenType::Symbol { symbol } => {
                let text = symbol.to_string();
                match text.chars().all(|c| c.is_ascii_alphabetic()) {
                    true => LuaClass::Keyword,
                    false => LuaClass::Operator,
                }
            }
            _ => continue,
        };
        let (start, mut end) = (token.start_position().bytes(), token.end_position().bytes());
        // A `--` comment ends before the line break (full_moon keeps the `\r` of CRLF).
        if class == LuaClass::Comment && content.get(..end).is_some_and(|t| t.ends_with('\r')) {
            end -= 1;
        }
        if end > start && end <= content.len() {
            out.push((Span::new(base + start as u32, base + end as u32), class));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_backtick_does_not_crash_the_lexer_or_the_analysis() {
        // In a string and a comment it is text; as code, Lua's error (no panic).
        let text = "x = \"a`b\" -- `c`";
        let classes: Vec<LuaClass> = classify(text, 0).into_iter().map(|(_, c)| c).collect();
        assert_eq!(
            classes,
            [
                LuaClass::Name,
                LuaClass::Operator,
                LuaClass::String,
                LuaClass::Comment
            ]
        );
        let code = classify("print(`x`)", 0);
        assert_eq!(code.first(), Some(&(Span::new(0, 5), LuaClass::Name)));
        let facts = super::super::sema::analyse("print(`x`)", 0, None);
        assert!(!facts.parsed);
    }

    #[test]
    fn classes_and_positions() {
        let text = "local x = \"🤖\" -- hi\r\nif x then return 1 end";
        let got: Vec<(&str, LuaClass)> = classify(text, 4)
            .into_iter()
            .map(|(span, class)| (&text[span.start as usize - 4..span.end as usize - 4], class))
            .collect();
        assert_eq!(
            &got[..5],
            &[
                ("local", LuaClass::Keyword),
                ("x", LuaClass::Name),
                ("=", LuaClass::Operator),
                ("\"🤖\"", LuaClass::String),
                ("-- hi", LuaClass::Comment),
            ]
        );
        assert!(got.contains(&("1", LuaClass::Number)));
    }
}
