//! The parser's error type. Chumsky creates one for every failed alternative, so the common case
//! (an expectation) is a few words with bit sets and no allocation; diagnostics the grammar
//! builds itself ride along boxed.

use super::Cx;
use crate::{Code, Diagnostic, TokenKind};
use chumsky::{error::LabelError, prelude::*, util::MaybeRef, DefaultExpected};

type In<'s> = &'s [TokenKind];

/// What the grammar names in "expected …" instead of listing tokens.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
#[repr(u8)]
pub(crate) enum Label {
    StateName,
    Element,
    LinkItem,
    PortName,
    PortCondition,
    ActionCondition,
    Expression,
    Script,
    LinkTarget,
    Type,
    FieldName,
    Key,
    MemberName,
    BarrierTarget,
}

impl Label {
    fn describe(self) -> &'static str {
        match self {
            Label::StateName => "a state name",
            Label::Element => "an element or `}`",
            Label::LinkItem => "`port`, `clientData` or `}`",
            Label::PortName => "a port name",
            Label::PortCondition => "a port condition",
            Label::ActionCondition => "an action condition",
            Label::Expression => "an expression",
            Label::Script => "a script block `@{ … }@`",
            Label::LinkTarget => "a state machine name",
            Label::Type => "a type",
            Label::FieldName => "a field name",
            Label::Key => "a clientData key",
            Label::MemberName => "a member name",
            Label::BarrierTarget => "`->` or `}`",
        }
    }

    const ALL: [Label; 14] = [
        Label::StateName,
        Label::Element,
        Label::LinkItem,
        Label::PortName,
        Label::PortCondition,
        Label::ActionCondition,
        Label::Expression,
        Label::Script,
        Label::LinkTarget,
        Label::Type,
        Label::FieldName,
        Label::Key,
        Label::MemberName,
        Label::BarrierTarget,
    ];
}

/// The non-trivia token kinds in a fixed order, for the expectation bit set.
const KINDS: &[TokenKind] = TokenKind::SIGNIFICANT;
const _: () = assert!(KINDS.len() <= 64, "the expectation set is a u64");

fn kind_bit(kind: TokenKind) -> u64 {
    KINDS
        .iter()
        .position(|&k| k == kind)
        .map_or(0, |index| 1u64 << index)
}

#[derive(Clone, Debug)]
pub(crate) enum PError {
    /// "expected …, found …" at the token `at` (token indices; `at.start == len` is the end).
    Expected {
        at: usize,
        tokens: u64,
        labels: u32,
        eof: bool,
    },
    /// A diagnostic the grammar phrased itself (byte spans).
    Custom(Box<Diagnostic>),
}

impl PError {
    pub fn custom(diagnostic: Diagnostic) -> PError {
        PError::Custom(Box::new(diagnostic))
    }

    pub fn expected(at: usize, label: Label) -> PError {
        PError::Expected {
            at,
            tokens: 0,
            labels: 1 << label as u32,
            eof: false,
        }
    }

    /// An error that adds nothing to the expectations it merges with (failed look-aheads).
    pub fn silent(at: usize) -> PError {
        PError::Expected {
            at,
            tokens: 0,
            labels: 0,
            eof: false,
        }
    }
}

impl<'s> chumsky::error::Error<'s, In<'s>> for PError {
    fn merge(self, other: Self) -> Self {
        match (self, other) {
            (
                PError::Expected {
                    at,
                    tokens,
                    labels,
                    eof,
                },
                PError::Expected {
                    tokens: t2,
                    labels: l2,
                    eof: e2,
                    ..
                },
            ) => PError::Expected {
                at,
                tokens: tokens | t2,
                labels: labels | l2,
                eof: eof || e2,
            },
            (custom @ PError::Custom(_), _) => custom,
            (_, custom @ PError::Custom(_)) => custom,
        }
    }
}

impl<'s> LabelError<'s, In<'s>, DefaultExpected<'s, TokenKind>> for PError {
    fn expected_found<E: IntoIterator<Item = DefaultExpected<'s, TokenKind>>>(
        expected: E,
        _found: Option<MaybeRef<'s, TokenKind>>,
        span: SimpleSpan,
    ) -> Self {
        let mut tokens = 0;
        let mut eof = false;
        for item in expected {
            match item {
                DefaultExpected::Token(kind) => tokens |= kind_bit(*kind),
                DefaultExpected::EndOfInput => eof = true,
                _ => {}
            }
        }
        PError::Expected {
            at: span.start,
            tokens,
            labels: 0,
            eof,
        }
    }
}

impl<'s> LabelError<'s, In<'s>, Label> for PError {
    fn expected_found<E: IntoIterator<Item = Label>>(
        expected: E,
        _found: Option<MaybeRef<'s, TokenKind>>,
        span: SimpleSpan,
    ) -> Self {
        let labels = expected
            .into_iter()
            .fold(0, |bits, label| bits | 1 << label as u32);
        PError::Expected {
            at: span.start,
            tokens: 0,
            labels,
            eof: false,
        }
    }

    fn label_with(&mut self, label: Label) {
        if let PError::Expected {
            tokens,
            labels,
            eof,
            ..
        } = self
        {
            *tokens = 0;
            *labels = 1 << label as u32;
            *eof = false;
        }
    }
}

/// "a, b or c".
pub(crate) fn join_or(items: &[&str]) -> String {
    match items {
        [] => String::new(),
        [one] => (*one).to_owned(),
        [init @ .., last] => format!("{} or {last}", init.join(", ")),
    }
}

impl PError {
    fn into_diagnostic(self, cx: &Cx<'_>) -> Diagnostic {
        match self {
            PError::Custom(diagnostic) => *diagnostic,
            PError::Expected {
                at,
                tokens,
                labels,
                eof,
            } => {
                let mut items: Vec<&str> = Label::ALL
                    .iter()
                    .filter(|&&label| labels & (1 << label as u32) != 0)
                    .map(|label| label.describe())
                    .collect();
                if items.is_empty() {
                    items.extend(
                        KINDS
                            .iter()
                            .enumerate()
                            .filter(|(index, _)| tokens & (1 << index) != 0)
                            .map(|(_, kind)| kind.describe()),
                    );
                    if eof {
                        items.push("end of file");
                    }
                }
                if items.len() > 6 {
                    items.truncate(6);
                }
                let expected = if items.is_empty() {
                    "something else".to_owned()
                } else {
                    join_or(&items)
                };
                Diagnostic::new(
                    Code::LF0010,
                    cx.token_span(at),
                    format!("expected {expected}, found {}", cx.found(at)),
                )
            }
        }
    }
}

/// Turns the grammar's errors into diagnostics, keeping only the first one at any position (a
/// mistake reported once, not once per rule that stumbled over it).
pub(crate) fn to_diagnostics(cx: &Cx<'_>, errors: Vec<PError>) -> Vec<Diagnostic> {
    let mut seen = std::collections::HashSet::new();
    let mut out = Vec::with_capacity(errors.len());
    for error in errors {
        let diagnostic = error.into_diagnostic(cx);
        let position = diagnostic.span.start;
        let syntax_error = diagnostic.code == Code::LF0010 || diagnostic.code == Code::LF0011;
        if syntax_error && !seen.insert(position) {
            continue;
        }
        let echo = cx
            .after_bad_char
            .binary_search_by(|&i| cx.token_span(i).start.cmp(&position))
            .is_ok();
        if diagnostic.code == Code::LF0010 && echo {
            continue;
        }
        out.push(diagnostic);
    }
    out
}
