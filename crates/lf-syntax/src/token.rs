//! Token kinds (spec §2.2). Trivia and errors are tokens too, so the stream is lossless.

use crate::span::Span;
use serde::Serialize;

/// Why the lexer could not form a regular token. Each maps to one LF0xxx code; the parser still
/// treats the token as what it was meant to be (an unclosed script is a script, and so on).
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug, Default, Serialize)]
pub enum LexError {
    /// LF0001: the file is not UTF-8; one token covers the whole file.
    InvalidUtf8,
    /// LF0002: `@{` without `}@`; runs to the end of the file.
    UnclosedScript,
    /// LF0003: a line end (or the end of the file) came before the closing `"`.
    UnclosedString,
    /// LF0004: a string with an unknown escape such as `\q`.
    UnknownEscape,
    /// LF0005: a number run into letters, digits or dots (`0x1F`, `3px`), or out of range.
    MalformedNumber,
    /// LF0006: a number starting with `.` (`.5`).
    LeadingDot,
    /// LF0007: a character that starts no token (also a BOM after offset 0).
    #[default]
    UnexpectedChar,
}

impl LexError {
    pub fn code(self) -> crate::Code {
        use crate::Code::*;
        match self {
            LexError::InvalidUtf8 => LF0001,
            LexError::UnclosedScript => LF0002,
            LexError::UnclosedString => LF0003,
            LexError::UnknownEscape => LF0004,
            LexError::MalformedNumber => LF0005,
            LexError::LeadingDot => LF0006,
            LexError::UnexpectedChar => LF0007,
        }
    }
}

/// Declares [`TokenKind`] and [`TokenKind::SIGNIFICANT`] from one list, so that the parser's
/// expectation set (one bit per significant kind) can never miss a kind.
macro_rules! token_kinds {
    ($($kind:ident,)*) => {
        #[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
        pub enum TokenKind {
            // Trivia.
            Whitespace,
            Comment,
            Bom,
            $($kind,)*
            Error(LexError),
        }

        impl TokenKind {
            /// Every kind that is neither trivia nor an error, in declaration order.
            pub const SIGNIFICANT: &'static [TokenKind] = &[$(TokenKind::$kind,)*];
        }
    };
}

token_kinds! {
    // Literals and words.
    Script,
    String,
    Number,
    Ident,
    // Structural keywords (also usable as port, field and member names).
    Port,
    Entry,
    Exit,
    Action,
    Barrier,
    Where,
    ClientData,
    ParameterType,
    ResultType,
    VariableType,
    // Value keywords.
    True,
    False,
    Nil,
    And,
    Or,
    Not,
    // Punctuation.
    LBrace,
    RBrace,
    LBracket,
    RBracket,
    LParen,
    RParen,
    Dot,
    Comma,
    Semicolon,
    Colon,
    // Operators.
    FirstChild,
    Arrow,
    LinkArrow,
    EqEq,
    NotEq,
    LtEq,
    GtEq,
    DotDot,
    Lt,
    Gt,
    Plus,
    Minus,
    Star,
    Slash,
    Percent,
    Hash,
}

impl TokenKind {
    pub fn is_trivia(self) -> bool {
        matches!(
            self,
            TokenKind::Whitespace | TokenKind::Comment | TokenKind::Bom
        )
    }

    /// `port`, `entry`, … `variableType`: words that may also name ports, fields and members.
    pub fn is_structural_keyword(self) -> bool {
        use TokenKind::*;
        matches!(
            self,
            Port | Entry
                | Exit
                | Action
                | Barrier
                | Where
                | ClientData
                | ParameterType
                | ResultType
                | VariableType
        )
    }

    /// Any word: identifiers and all keywords.
    pub fn is_word(self) -> bool {
        use TokenKind::*;
        self == Ident
            || self.is_structural_keyword()
            || matches!(self, True | False | Nil | And | Or | Not)
    }

    /// The stable upper-case name used in `lfc parse --format tokens`.
    pub fn name(self) -> &'static str {
        use TokenKind::*;
        match self {
            Whitespace => "WHITESPACE",
            Comment => "COMMENT",
            Bom => "BOM",
            Script => "SCRIPT",
            String => "STRING",
            Number => "NUMBER",
            Ident => "IDENT",
            Port => "PORT_KW",
            Entry => "ENTRY_KW",
            Exit => "EXIT_KW",
            Action => "ACTION_KW",
            Barrier => "BARRIER_KW",
            Where => "WHERE_KW",
            ClientData => "CLIENT_DATA_KW",
            ParameterType => "PARAMETER_TYPE_KW",
            ResultType => "RESULT_TYPE_KW",
            VariableType => "VARIABLE_TYPE_KW",
            True => "TRUE_KW",
            False => "FALSE_KW",
            Nil => "NIL_KW",
            And => "AND_KW",
            Or => "OR_KW",
            Not => "NOT_KW",
            LBrace => "L_BRACE",
            RBrace => "R_BRACE",
            LBracket => "L_BRACKET",
            RBracket => "R_BRACKET",
            LParen => "L_PAREN",
            RParen => "R_PAREN",
            Dot => "DOT",
            Comma => "COMMA",
            Semicolon => "SEMICOLON",
            Colon => "COLON",
            FirstChild => "FIRST_CHILD",
            Arrow => "ARROW",
            LinkArrow => "LINK_ARROW",
            EqEq => "EQ_EQ",
            NotEq => "NOT_EQ",
            LtEq => "LT_EQ",
            GtEq => "GT_EQ",
            DotDot => "DOT_DOT",
            Lt => "LT",
            Gt => "GT",
            Plus => "PLUS",
            Minus => "MINUS",
            Star => "STAR",
            Slash => "SLASH",
            Percent => "PERCENT",
            Hash => "HASH",
            Error(_) => "ERROR",
        }
    }

    /// How the token reads in a message: `` `{` ``, `a name`, `a string`, `end of file`.
    pub fn describe(self) -> &'static str {
        use TokenKind::*;
        match self {
            Whitespace => "whitespace",
            Comment => "a comment",
            Bom => "a byte order mark",
            Script => "a script block",
            String => "a string",
            Number => "a number",
            Ident => "a name",
            Port => "`port`",
            Entry => "`entry`",
            Exit => "`exit`",
            Action => "`action`",
            Barrier => "`barrier`",
            Where => "`where`",
            ClientData => "`clientData`",
            ParameterType => "`parameterType`",
            ResultType => "`resultType`",
            VariableType => "`variableType`",
            True => "`true`",
            False => "`false`",
            Nil => "`nil`",
            And => "`and`",
            Or => "`or`",
            Not => "`not`",
            LBrace => "`{`",
            RBrace => "`}`",
            LBracket => "`[`",
            RBracket => "`]`",
            LParen => "`(`",
            RParen => "`)`",
            Dot => "`.`",
            Comma => "`,`",
            Semicolon => "`;`",
            Colon => "`:`",
            FirstChild => "`-->`",
            Arrow => "`->`",
            LinkArrow => "`<-`",
            EqEq => "`==`",
            NotEq => "`~=`",
            LtEq => "`<=`",
            GtEq => "`>=`",
            DotDot => "`..`",
            Lt => "`<`",
            Gt => "`>`",
            Plus => "`+`",
            Minus => "`-`",
            Star => "`*`",
            Slash => "`/`",
            Percent => "`%`",
            Hash => "`#`",
            Error(_) => "an invalid token",
        }
    }
}

/// One token: its kind and the bytes it covers. Text is sliced from the source when needed.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct Token {
    pub kind: TokenKind,
    pub span: Span,
}
