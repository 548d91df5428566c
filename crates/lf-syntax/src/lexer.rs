//! The lossless lexer (spec §2). Logos recognises the tokens; callbacks handle the rules a regular
//! expression cannot say (first `}@`, string escapes, number endings, comment vs `-->`).
//! Every byte of the input ends up in exactly one token, errors included.

use crate::{
    diagnostic::Diagnostic,
    span::Span,
    token::{LexError, Token, TokenKind},
};
use logos::Logos;

/// The token stream of one file and the diagnostics of its error tokens.
#[derive(Clone, Debug, Default)]
pub struct Lexed {
    pub tokens: Vec<Token>,
    pub diagnostics: Vec<Diagnostic>,
}

#[derive(Logos, Clone, Copy, PartialEq, Eq, Debug)]
#[logos(error = LexError)]
enum Raw {
    #[regex(r"[ \t\r\n\x0B\x0C]+")]
    Whitespace,
    #[token("--", comment)]
    Comment,
    #[token("\u{FEFF}", bom)]
    Bom,
    #[token("@{", script)]
    Script,
    #[token("\"", string)]
    String,
    #[regex(r"[0-9]", number)]
    Number,
    #[regex(r"\.[0-9]", leading_dot)]
    LeadingDot,
    #[regex(r"[A-Za-z_][A-Za-z0-9_]*")]
    Ident,
    #[token("port")]
    Port,
    #[token("entry")]
    Entry,
    #[token("exit")]
    Exit,
    #[token("action")]
    Action,
    #[token("barrier")]
    Barrier,
    #[token("where")]
    Where,
    #[token("clientData")]
    ClientData,
    #[token("parameterType")]
    ParameterType,
    #[token("resultType")]
    ResultType,
    #[token("variableType")]
    VariableType,
    #[token("true")]
    True,
    #[token("false")]
    False,
    #[token("nil")]
    Nil,
    #[token("and")]
    And,
    #[token("or")]
    Or,
    #[token("not")]
    Not,
    #[token("{")]
    LBrace,
    #[token("}")]
    RBrace,
    #[token("[")]
    LBracket,
    #[token("]")]
    RBracket,
    #[token("(")]
    LParen,
    #[token(")")]
    RParen,
    #[token(".")]
    Dot,
    #[token(",")]
    Comma,
    #[token(";")]
    Semicolon,
    #[token(":")]
    Colon,
    #[token("-->")]
    FirstChild,
    #[token("->")]
    Arrow,
    #[token("<-")]
    LinkArrow,
    #[token("==")]
    EqEq,
    #[token("~=")]
    NotEq,
    #[token("<=")]
    LtEq,
    #[token(">=")]
    GtEq,
    #[token("..")]
    DotDot,
    #[token("<")]
    Lt,
    #[token(">")]
    Gt,
    #[token("+")]
    Plus,
    #[token("-")]
    Minus,
    #[token("*")]
    Star,
    #[token("/")]
    Slash,
    #[token("%")]
    Percent,
    #[token("#")]
    Hash,
}

/// `--` runs to the end of the line; a CRLF's CR stays outside the comment. Logos prefers the
/// longer `-->` token, so `-->` never starts a comment (spec §2.4).
fn comment(lex: &mut logos::Lexer<Raw>) {
    let rest = lex.remainder().as_bytes();
    let mut len = rest.iter().position(|&b| b == b'\n').unwrap_or(rest.len());
    if len > 0 && rest[len - 1] == b'\r' && len < rest.len() {
        len -= 1;
    }
    lex.bump(len);
}

fn bom(lex: &mut logos::Lexer<Raw>) -> Result<(), LexError> {
    if lex.span().start == 0 {
        Ok(())
    } else {
        Err(LexError::UnexpectedChar)
    }
}

/// From `@{` to the first `}@` (spec §2.5); unclosed scripts run to the end of the file.
fn script(lex: &mut logos::Lexer<Raw>) -> Result<(), LexError> {
    let rest = lex.remainder();
    match rest.find("}@") {
        Some(end) => {
            lex.bump(end + 2);
            Ok(())
        }
        None => {
            lex.bump(rest.len());
            Err(LexError::UnclosedScript)
        }
    }
}

/// A string on one line with the escapes `\" \\ \n \t \r` (spec §2.6). The token ends at the
/// closing quote or before the line end, so an error never swallows the next line, with one
/// exception: a `\` right before the line end (a continuation in C, Python or shell) takes the
/// next line into the same error token, so the mistake is one LF0003 rather than a cascade of
/// LF0007s for the text and backslashes on the lines after it.
fn string(lex: &mut logos::Lexer<Raw>) -> Result<(), LexError> {
    let rest = lex.remainder().as_bytes();
    let mut error = None;
    let mut continued = false;
    let mut i = 0;
    while i < rest.len() {
        match rest[i] {
            b'"' => {
                lex.bump(i + 1);
                if continued {
                    return Err(LexError::UnclosedString);
                }
                return error.map_or(Ok(()), Err);
            }
            b'\n' => break,
            b'\r' if rest.get(i + 1) == Some(&b'\n') => break,
            b'\\' => match rest.get(i + 1) {
                Some(b'"' | b'\\' | b'n' | b't' | b'r') => i += 2,
                Some(b'\n') => {
                    continued = true;
                    i += 2;
                }
                Some(b'\r') if rest.get(i + 2) == Some(&b'\n') => {
                    continued = true;
                    i += 3;
                }
                None => i += 1,
                Some(_) => {
                    error.get_or_insert(LexError::UnknownEscape);
                    // Step over the whole escaped character, which may be multi-byte.
                    i += 1 + utf8_len(rest[i + 1]);
                }
            },
            _ => i += 1,
        }
    }
    lex.bump(i.min(rest.len()));
    Err(LexError::UnclosedString)
}

fn utf8_len(first: u8) -> usize {
    match first {
        0xF0..=0xFF => 4,
        0xE0..=0xEF => 3,
        0xC0..=0xDF => 2,
        _ => 1,
    }
}

fn is_word_byte(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b == b'_'
}

/// `DIGIT+ ["." DIGIT*] [(e|E) [+|-] DIGIT+]` (spec §2.7), not taking a `.` that starts `..` nor
/// an exponent without digits. A word character right after it makes the run of
/// `[A-Za-z0-9_.]` one malformed number.
fn number(lex: &mut logos::Lexer<Raw>) -> Result<(), LexError> {
    let rest = lex.remainder().as_bytes();
    let digits = |from: usize| {
        from + rest[from..]
            .iter()
            .take_while(|b| b.is_ascii_digit())
            .count()
    };
    let mut end = digits(0);
    if rest.get(end) == Some(&b'.') && rest.get(end + 1) != Some(&b'.') {
        end = digits(end + 1);
    }
    if matches!(rest.get(end), Some(b'e' | b'E')) {
        let sign = usize::from(matches!(rest.get(end + 1), Some(b'+' | b'-')));
        if rest.get(end + 1 + sign).is_some_and(u8::is_ascii_digit) {
            end = digits(end + 1 + sign);
        }
    }
    if rest.get(end).copied().is_some_and(is_word_byte) {
        let run = rest[end..]
            .iter()
            .take_while(|&&b| is_word_byte(b) || b == b'.')
            .count();
        lex.bump(end + run);
        return Err(LexError::MalformedNumber);
    }
    lex.bump(end);
    let text = lex.slice();
    match text.parse::<f64>() {
        Ok(value) if value.is_finite() => Ok(()),
        _ => Err(LexError::MalformedNumber),
    }
}

/// `.5`: the whole would-be number is one error token.
fn leading_dot(lex: &mut logos::Lexer<Raw>) -> Result<(), LexError> {
    let rest = lex.remainder().as_bytes();
    let run = rest
        .iter()
        .take_while(|&&b| is_word_byte(b) || b == b'.')
        .count();
    lex.bump(run);
    Err(LexError::LeadingDot)
}

fn kind(raw: Raw) -> TokenKind {
    use TokenKind as K;
    match raw {
        Raw::Whitespace => K::Whitespace,
        Raw::Comment => K::Comment,
        Raw::Bom => K::Bom,
        Raw::Script => K::Script,
        Raw::String => K::String,
        Raw::Number => K::Number,
        Raw::LeadingDot => K::Error(LexError::LeadingDot),
        Raw::Ident => K::Ident,
        Raw::Port => K::Port,
        Raw::Entry => K::Entry,
        Raw::Exit => K::Exit,
        Raw::Action => K::Action,
        Raw::Barrier => K::Barrier,
        Raw::Where => K::Where,
        Raw::ClientData => K::ClientData,
        Raw::ParameterType => K::ParameterType,
        Raw::ResultType => K::ResultType,
        Raw::VariableType => K::VariableType,
        Raw::True => K::True,
        Raw::False => K::False,
        Raw::Nil => K::Nil,
        Raw::And => K::And,
        Raw::Or => K::Or,
        Raw::Not => K::Not,
        Raw::LBrace => K::LBrace,
        Raw::RBrace => K::RBrace,
        Raw::LBracket => K::LBracket,
        Raw::RBracket => K::RBracket,
        Raw::LParen => K::LParen,
        Raw::RParen => K::RParen,
        Raw::Dot => K::Dot,
        Raw::Comma => K::Comma,
        Raw::Semicolon => K::Semicolon,
        Raw::Colon => K::Colon,
        Raw::FirstChild => K::FirstChild,
        Raw::Arrow => K::Arrow,
        Raw::LinkArrow => K::LinkArrow,
        Raw::EqEq => K::EqEq,
        Raw::NotEq => K::NotEq,
        Raw::LtEq => K::LtEq,
        Raw::GtEq => K::GtEq,
        Raw::DotDot => K::DotDot,
        Raw::Lt => K::Lt,
        Raw::Gt => K::Gt,
        Raw::Plus => K::Plus,
        Raw::Minus => K::Minus,
        Raw::Star => K::Star,
        Raw::Slash => K::Slash,
        Raw::Percent => K::Percent,
        Raw::Hash => K::Hash,
    }
}

/// Lexes raw bytes: invalid UTF-8 is LF0001 at the first bad byte and one error token for the
/// whole file (spec §2.1: "nothing further").
pub fn lex_bytes(bytes: &[u8]) -> Lexed {
    match std::str::from_utf8(bytes) {
        Ok(text) => lex(text),
        Err(error) => {
            let offset = error.valid_up_to() as u32;
            let len = u32::try_from(bytes.len()).unwrap_or(u32::MAX);
            Lexed {
                tokens: vec![Token {
                    kind: TokenKind::Error(LexError::InvalidUtf8),
                    span: Span::new(0, len),
                }],
                diagnostics: vec![Diagnostic::new(
                    crate::Code::LF0001,
                    Span::new(offset, offset + 1),
                    format!(
                        "file is not valid UTF-8 (byte 0x{:02X} at offset {offset})",
                        bytes[offset as usize]
                    ),
                )],
            }
        }
    }
}

/// Lexes a whole file. Files over 4 GiB cannot be addressed by [`Span`] and must be rejected by
/// the caller ([`crate::read_file`] does); this function truncates its view of them.
pub fn lex(text: &str) -> Lexed {
    let mut tokens = Vec::with_capacity(text.len() / 4);
    let mut diagnostics = Vec::new();
    let mut lexer = Raw::lexer(text);
    while let Some(result) = lexer.next() {
        let range = lexer.span();
        let span = Span::from(range.clone());
        let kind = match result {
            Ok(raw) => kind(raw),
            Err(error) => {
                let slice = &text[range];
                diagnostics.push(error_diagnostic(error, span, slice));
                TokenKind::Error(error)
            }
        };
        tokens.push(Token { kind, span });
    }
    // Room for a token per 4 bytes avoids growing the list; ~7.5 bytes per token is typical,
    // and an editor keeps the tokens of every open file.
    Lexed {
        tokens: crate::sizing::exact(tokens),
        diagnostics,
    }
}

fn error_diagnostic(error: LexError, span: Span, text: &str) -> Diagnostic {
    use crate::Code;
    match error {
        LexError::InvalidUtf8 => Diagnostic::new(Code::LF0001, span, "file is not valid UTF-8"),
        LexError::UnclosedScript => Diagnostic::new(
            Code::LF0002,
            Span::new(span.start, span.start + 2),
            "script block is never closed with `}@`",
        )
        .with_help("a script runs from `@{` to the first `}@`"),
        LexError::UnclosedString => match continued_line(text) {
            // The token runs on over `\`-continued lines; the diagnostic marks the first one.
            Some(first_line) => Diagnostic::new(
                Code::LF0003,
                Span::new(span.start, span.start + first_line as u32),
                "string not closed before the end of the line: a `\\` at the end does not \
                 continue it",
            )
            .with_help(
                "strings stay on one line; write multi-line text as a script block `@{ … }@`, \
                 or join one-line strings with `..`",
            ),
            None => Diagnostic::new(
                Code::LF0003,
                span,
                "string not closed before the end of the line",
            ),
        },
        LexError::UnknownEscape => {
            let (offset, escape) = first_unknown_escape(text);
            let start = span.start + offset as u32;
            Diagnostic::new(
                Code::LF0004,
                Span::new(start, start + 1 + escape.len_utf8() as u32),
                format!("unknown escape `\\{escape}`"),
            )
            .with_help("known escapes are \\\" \\\\ \\n \\t \\r")
        }
        LexError::MalformedNumber => {
            Diagnostic::new(Code::LF0005, span, format!("malformed number `{text}`"))
        }
        LexError::LeadingDot => Diagnostic::new(
            Code::LF0006,
            span,
            format!("a number starts with a digit: write `0{text}`"),
        ),
        LexError::UnexpectedChar => {
            let c = text.chars().next().unwrap_or('?');
            let hint = match c {
                '=' => "; compare with `==`, give values with `:`",
                '\'' => "; strings use double quotes",
                '@' => "; scripts are written `@{ … }@`",
                '\u{FEFF}' => "; a byte order mark may only start the file",
                '~' => "; `~=` means not equal",
                _ => "",
            };
            let shown = if c.is_control() || c == '\u{FEFF}' {
                c.escape_unicode().to_string()
            } else {
                c.to_string()
            };
            Diagnostic::new(
                Code::LF0007,
                span,
                format!("unexpected character `{shown}`{hint}"),
            )
        }
    }
}

/// For a string token continued with `\` at a line end: the length of its first line, up to and
/// including the backslash.
fn continued_line(text: &str) -> Option<usize> {
    let newline = text.find('\n')?;
    let line = text[..newline]
        .strip_suffix('\r')
        .unwrap_or(&text[..newline]);
    line.ends_with('\\').then_some(line.len())
}

fn first_unknown_escape(text: &str) -> (usize, char) {
    let mut chars = text.char_indices().peekable();
    while let Some((index, c)) = chars.next() {
        if c == '\\' {
            match chars.next() {
                Some((_, '"' | '\\' | 'n' | 't' | 'r')) => {}
                Some((_, other)) => return (index, other),
                None => break,
            }
        }
    }
    (0, '?')
}

/// The value of a string token: escapes resolved, quotes removed (also for unclosed strings;
/// unknown escapes keep both characters, spec §2.6).
pub fn string_value(token_text: &str) -> String {
    let inner = token_text.strip_prefix('"').unwrap_or(token_text);
    let inner = if !inner.is_empty() && inner.ends_with('"') && !ends_in_escape(inner) {
        &inner[..inner.len() - 1]
    } else {
        inner
    };
    let mut value = String::with_capacity(inner.len());
    let mut chars = inner.chars();
    while let Some(c) = chars.next() {
        if c != '\\' {
            value.push(c);
            continue;
        }
        match chars.next() {
            Some('"') => value.push('"'),
            Some('\\') => value.push('\\'),
            Some('n') => value.push('\n'),
            Some('t') => value.push('\t'),
            Some('r') => value.push('\r'),
            Some(other) => {
                value.push('\\');
                value.push(other);
            }
            None => value.push('\\'),
        }
    }
    value
}

/// Whether the final `"` of `inner` is escaped (an odd run of backslashes before it).
fn ends_in_escape(inner: &str) -> bool {
    let before = &inner.as_bytes()[..inner.len() - 1];
    before.iter().rev().take_while(|&&b| b == b'\\').count() % 2 == 1
}

/// The content of a script token between `@{` and `}@` (to the end for an unclosed one).
pub fn script_content(token_text: &str) -> &str {
    let inner = token_text.strip_prefix("@{").unwrap_or(token_text);
    inner.strip_suffix("}@").unwrap_or(inner)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kinds(text: &str) -> Vec<(&'static str, &str)> {
        lex(text)
            .tokens
            .iter()
            .map(|t| (t.kind.name(), t.span.text(text)))
            .collect()
    }

    #[test]
    fn arrows_and_comments() {
        assert_eq!(
            kinds("x-->y"),
            [("IDENT", "x"), ("FIRST_CHILD", "-->"), ("IDENT", "y")]
        );
        assert_eq!(kinds("a--->b"), [("IDENT", "a"), ("COMMENT", "--->b")]);
        assert_eq!(kinds("-- > x"), [("COMMENT", "-- > x")]);
        assert_eq!(
            kinds("-- a --> b\r\nc"),
            [
                ("COMMENT", "-- a --> b"),
                ("WHITESPACE", "\r\n"),
                ("IDENT", "c")
            ]
        );
        assert_eq!(
            kinds("a<-1"),
            [("IDENT", "a"), ("LINK_ARROW", "<-"), ("NUMBER", "1")]
        );
        assert_eq!(
            kinds("a->b-c"),
            [
                ("IDENT", "a"),
                ("ARROW", "->"),
                ("IDENT", "b"),
                ("MINUS", "-"),
                ("IDENT", "c")
            ]
        );
    }

    #[test]
    fn numbers() {
        assert_eq!(
            kinds("1..2"),
            [("NUMBER", "1"), ("DOT_DOT", ".."), ("NUMBER", "2")]
        );
        for ok in ["1", "1.5", "60.", "0.", "2.5e-3", "1E6"] {
            assert_eq!(kinds(ok), [("NUMBER", ok)], "{ok}");
        }
        assert_eq!(kinds("0x1F;"), [("ERROR", "0x1F"), ("SEMICOLON", ";")]);
        assert_eq!(kinds("1e"), [("ERROR", "1e")]);
        assert_eq!(kinds("3px"), [("ERROR", "3px")]);
        assert_eq!(kinds(".5"), [("ERROR", ".5")]);
        assert_eq!(lex("1e999").diagnostics[0].code, crate::Code::LF0005);
        assert_eq!(kinds("a.b"), [("IDENT", "a"), ("DOT", "."), ("IDENT", "b")]);
    }

    #[test]
    fn scripts_and_strings() {
        assert_eq!(
            kinds("entry@{ \"}\" .. -- }@x"),
            [
                ("ENTRY_KW", "entry"),
                ("SCRIPT", "@{ \"}\" .. -- }@"),
                ("IDENT", "x")
            ]
        );
        let unclosed = lex("entry @{ f()");
        assert_eq!(
            unclosed.tokens.last().unwrap().kind,
            TokenKind::Error(LexError::UnclosedScript)
        );
        assert_eq!(unclosed.diagnostics[0].code, crate::Code::LF0002);
        assert_eq!(
            kinds(r#""a\"b" x"#),
            [("STRING", r#""a\"b""#), ("WHITESPACE", " "), ("IDENT", "x")]
        );
        assert_eq!(
            kinds("\"a\nb"),
            [("ERROR", "\"a"), ("WHITESPACE", "\n"), ("IDENT", "b")]
        );
        let escape = lex(r#""a\qé""#);
        assert_eq!(escape.diagnostics[0].code, crate::Code::LF0004);
        assert_eq!(escape.diagnostics[0].message, "unknown escape `\\q`");
        assert_eq!(string_value(r#""a\qb\n\"""#), "a\\qb\n\"");
        assert_eq!(string_value(r#""a\\""#), "a\\");
    }

    #[test]
    fn backslash_line_end_continues_the_error_token() {
        let text = "x == \"a \\\n  b \\\r\n  c\" y";
        let lexed = lex(text);
        assert_eq!(
            kinds(text)[4..],
            [
                ("ERROR", "\"a \\\n  b \\\r\n  c\""),
                ("WHITESPACE", " "),
                ("IDENT", "y")
            ]
        );
        assert_eq!(lexed.diagnostics.len(), 1, "{:?}", lexed.diagnostics);
        let diagnostic = &lexed.diagnostics[0];
        assert_eq!(diagnostic.code, crate::Code::LF0003);
        assert_eq!(diagnostic.span.text(text), "\"a \\");
        assert!(diagnostic.help.as_deref().unwrap().contains("@{ … }@"));
        // Without a closing quote the token still ends at the first line not continued.
        assert_eq!(
            kinds("\"a \\\nb\nc"),
            [("ERROR", "\"a \\\nb"), ("WHITESPACE", "\n"), ("IDENT", "c")]
        );
        // An escaped backslash before the line end is no continuation.
        assert_eq!(kinds("\"a\\\\\nb")[0], ("ERROR", "\"a\\\\"));
    }

    #[test]
    fn bom_and_unexpected_characters() {
        assert_eq!(kinds("\u{FEFF}a"), [("BOM", "\u{FEFF}"), ("IDENT", "a")]);
        assert_eq!(lex("a\u{FEFF}").diagnostics[0].code, crate::Code::LF0007);
        let eq = lex("a = 1");
        assert_eq!(
            eq.diagnostics[0].message,
            "unexpected character `=`; compare with `==`, give values with `:`"
        );
        assert_eq!(kinds("ä"), [("ERROR", "ä")]);
    }

    #[test]
    fn invalid_utf8_is_one_token() {
        let lexed = lex_bytes(b"ab\xFFcd");
        assert_eq!(lexed.tokens.len(), 1);
        assert_eq!(lexed.tokens[0].span, Span::new(0, 5));
        assert_eq!(lexed.diagnostics[0].span.start, 2);
        assert_eq!(lexed.diagnostics[0].code, crate::Code::LF0001);
    }
}
