//! The chumsky grammar of spec §3. Rules are built once per parse around a [`Cx`] (the source and
//! the byte span of every token) and boxed at rule boundaries.
//!
//! Conventions that keep messages precise:
//! - Look-aheads are `custom` parsers that peek before consuming, so a failed look-ahead never
//!   records an error further right than the rule it guards.
//! - Tokens that merely *may* follow (operators, `->`, `where`) are matched silently so that a
//!   finished expression does not pollute the next rule's "expected …" list.
//! - After a committing token (an operator, `->`, `:`, `(`) the rest recovers in place: the error
//!   is emitted and an error node stands in, so one mistake costs one diagnostic.
//! - Elements that fail are skipped up to the next element start or `}` (spec §3.1 table).

use super::{
    error::{Label, PError},
    Cx,
};
use crate::{ast::*, lexer, Code, Diagnostic, Span, TokenKind as K};
use chumsky::{input::InputRef, prelude::*};

type In<'s> = &'s [K];
type Ex = extra::Err<PError>;
type B<'s, O> = Boxed<'s, 's, In<'s>, O, Ex>;
type Inp<'s, 'p> = InputRef<'s, 'p, In<'s>, Ex>;

// ---------------------------------------------------------------------------------------------
// Token classes and look-ahead.

fn is_name(kind: K) -> bool {
    kind == K::Ident || kind.is_structural_keyword()
}

/// Keywords that start an element (and so end a skipped region).
fn is_element_keyword(kind: K) -> bool {
    matches!(
        kind,
        K::Port
            | K::Entry
            | K::Exit
            | K::Action
            | K::ParameterType
            | K::ResultType
            | K::VariableType
            | K::ClientData
            | K::Barrier
            | K::FirstChild
    )
}

/// `IDENT {`, `IDENT <-`, or a keyword misused as a state name (LF0018 table of §3.1).
fn is_state_start(a: Option<K>, b: Option<K>) -> bool {
    match (a, b) {
        (Some(K::Ident), Some(K::LBrace | K::LinkArrow)) => true,
        (Some(kind), Some(K::LinkArrow)) => kind.is_structural_keyword(),
        (Some(K::Port | K::Entry | K::Exit | K::Action | K::Where), Some(K::LBrace)) => true,
        _ => false,
    }
}

fn is_element_start(a: Option<K>, b: Option<K>) -> bool {
    is_state_start(a, b) || a.is_some_and(is_element_keyword)
}

fn index(inp: &Inp<'_, '_>) -> usize {
    *inp.cursor().inner()
}

fn kind_at(cx: &Cx<'_>, at: usize) -> Option<K> {
    cx.kinds.get(at).copied()
}

/// Succeeds without consuming when `test` holds for the next two tokens.
fn guard<'s>(
    cx: &'s Cx<'s>,
    test: impl Fn(Option<K>, Option<K>) -> bool + Clone + 's,
) -> impl Parser<'s, In<'s>, (), Ex> + Clone {
    custom(move |inp: &mut Inp<'s, '_>| {
        let at = index(inp);
        if test(kind_at(cx, at), kind_at(cx, at + 1)) {
            Ok(())
        } else {
            Err(PError::silent(at))
        }
    })
}

/// A token matched without recording an expectation when it is absent.
fn quiet<'s>(cx: &'s Cx<'s>, kind: K) -> impl Parser<'s, In<'s>, Span, Ex> + Clone {
    any()
        .filter(move |k: &K| *k == kind)
        .map_with(move |_, e| cx.span(e.span()))
}

/// A token whose absence is reported as "expected `x`".
fn token<'s>(cx: &'s Cx<'s>, kind: K) -> impl Parser<'s, In<'s>, Span, Ex> + Clone {
    just(kind).map_with(move |_, e| cx.span(e.span()))
}

/// Skips one token, or a whole `{ … }` group when it starts one.
fn skip_one(cx: &Cx<'_>, inp: &mut Inp<'_, '_>) {
    let at = index(inp);
    inp.skip();
    if kind_at(cx, at) == Some(K::LBrace) {
        let mut depth = 1usize;
        while let Some(kind) = kind_at(cx, index(inp)) {
            inp.skip();
            match kind {
                K::LBrace => depth += 1,
                K::RBrace => {
                    depth -= 1;
                    if depth == 0 {
                        break;
                    }
                }
                _ => {}
            }
        }
    }
}

/// Element recovery: skips at least one token, then up to the next element start, `}` or the
/// end. Fails (consuming nothing) at `}` or the end, where the enclosing rule takes over.
///
/// A `{ … }` group ends the broken element (a state's, barrier's or struct's body closes it)
/// unless `where` follows: what comes after the group is checked as a new element, so an
/// independent mistake there (a stray `;`) is reported instead of skipped with it.
fn skip_element<'s, O: Clone + 's>(
    cx: &'s Cx<'s>,
    value: O,
) -> impl Parser<'s, In<'s>, O, Ex> + Clone {
    custom(move |inp: &mut Inp<'s, '_>| {
        let at = index(inp);
        let mut after_group = match kind_at(cx, at) {
            None | Some(K::RBrace) => return Err(PError::silent(at)),
            Some(kind) => {
                skip_one(cx, inp);
                kind == K::LBrace
            }
        };
        loop {
            let at = index(inp);
            let (a, b) = (kind_at(cx, at), kind_at(cx, at + 1));
            let ends = after_group && a != Some(K::Where);
            if ends || a.is_none() || a == Some(K::RBrace) || is_element_start(a, b) {
                return Ok(value.clone());
            }
            after_group = a == Some(K::LBrace);
            skip_one(cx, inp);
        }
    })
}

/// How a bracketed construct ended.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Close {
    /// At its closing token, whose end is given.
    Closed(u32),
    /// At the end of the file: LF0012 for the opener.
    Eof,
    /// Stopped at something else after reporting it.
    Broken(u32),
}

/// The closing token of a bracketed construct. Anything else is reported once ("expected
/// {expected}, found …") and skipped, over nested groups, up to the closer; a closer other than
/// `}` also stops before a `}` or an element keyword, so one bad bracket cannot eat the state.
fn closer<'s>(
    cx: &'s Cx<'s>,
    close: K,
    expected: &'static str,
) -> impl Parser<'s, In<'s>, Close, Ex> + Clone {
    custom(move |inp: &mut Inp<'s, '_>| {
        let at = index(inp);
        match kind_at(cx, at) {
            Some(kind) if kind == close => {
                inp.skip();
                return Ok(Close::Closed(cx.token_span(at).end));
            }
            None => return Ok(Close::Eof),
            Some(_) => {}
        }
        // "after an item|where an item starts": the second reading applies right after the
        // opener or a separator.
        let expected = match expected.split_once('|') {
            Some((after_item, at_item_start)) => {
                let previous = at.checked_sub(1).and_then(|i| kind_at(cx, i));
                if matches!(
                    previous,
                    Some(K::LBrace | K::Semicolon | K::LBracket | K::LParen | K::Comma)
                ) {
                    at_item_start
                } else {
                    after_item
                }
            }
            None => expected,
        };
        inp.emit(PError::custom(Diagnostic::new(
            Code::LF0010,
            cx.token_span(at),
            format!("expected {expected}, found {}", cx.found(at)),
        )));
        let mut depth = 0usize;
        loop {
            let at = index(inp);
            let Some(kind) = kind_at(cx, at) else {
                return Ok(Close::Broken(cx.eof));
            };
            if depth == 0 {
                if kind == close {
                    inp.skip();
                    return Ok(Close::Closed(cx.token_span(at).end));
                }
                if close != K::RBrace && (kind == K::RBrace || is_element_keyword(kind)) {
                    return Ok(Close::Broken(cx.token_span(at).start));
                }
            }
            match kind {
                K::LBrace | K::LParen | K::LBracket => depth += 1,
                K::RBrace | K::RParen | K::RBracket => depth = depth.saturating_sub(1),
                _ => {}
            }
            inp.skip();
        }
    })
}

/// Reports an unclosed opener (LF0012) and gives the end of the construct.
fn close_end(
    cx: &Cx<'_>,
    open: Span,
    close: Close,
    emitter: &mut chumsky::input::Emitter<PError>,
) -> u32 {
    match close {
        Close::Closed(end) | Close::Broken(end) => end,
        // The file ends inside an unclosed script: LF0002 already says so.
        Close::Eof if cx.ends_in_script => cx.eof,
        Close::Eof => {
            let open_text = cx.text_of(open);
            emitter.emit(PError::custom(Diagnostic::new(
                Code::LF0012,
                open,
                format!("`{open_text}` is never closed"),
            )));
            cx.eof
        }
    }
}

fn error_expr<'s>(cx: &'s Cx<'s>) -> impl Parser<'s, In<'s>, Expr, Ex> + Clone {
    empty().map_with(move |_, e| Expr {
        kind: ExprKind::Error,
        span: cx.span(e.span()),
    })
}

/// `parser`, or (after emitting its error) an error node in place, consuming nothing.
fn or_error<'s>(
    cx: &'s Cx<'s>,
    parser: impl Parser<'s, In<'s>, Expr, Ex> + Clone + 's,
    label: Label,
) -> impl Parser<'s, In<'s>, Expr, Ex> + Clone {
    parser
        .labelled(label)
        .recover_with(via_parser(error_expr(cx)))
}

/// A token that must come next; when it is missing the error is reported and parsing goes on.
fn expect<'s>(cx: &'s Cx<'s>, kind: K) -> impl Parser<'s, In<'s>, Option<Span>, Ex> + Clone {
    token(cx, kind)
        .map(Some)
        .recover_with(via_parser(empty().to(None)))
}

// ---------------------------------------------------------------------------------------------
// Names, literals, scripts.

/// `IDENT | STRUCT_KW`: port, field and key names.
fn name<'s>(cx: &'s Cx<'s>, label: Label) -> impl Parser<'s, In<'s>, Name, Ex> + Clone {
    any()
        .filter(|k: &K| is_name(*k))
        .map_with(move |_, e| cx.name(e.span()))
        .labelled(label)
}

/// A state name where one is referred to (`-> x`, barrier and link names): an IDENT, or a
/// structural keyword reported as LF0018.
fn state_ref<'s>(cx: &'s Cx<'s>) -> impl Parser<'s, In<'s>, Name, Ex> + Clone {
    any()
        .filter(|k: &K| is_name(*k))
        .map_with(move |kind, e| (kind, cx.name(e.span())))
        .validate(|(kind, name), _, emitter| {
            if kind != K::Ident {
                emitter.emit(keyword_state_name(&name));
            }
            name
        })
        .labelled(Label::StateName)
}

fn keyword_state_name(name: &Name) -> PError {
    PError::custom(Diagnostic::new(
        Code::LF0018,
        name.span,
        format!("keyword `{}` cannot name a state", name.text),
    ))
}

/// The name that starts a state: `IDENT` before `{`/`<-`, or a keyword there (LF0018).
fn state_name<'s>(cx: &'s Cx<'s>) -> impl Parser<'s, In<'s>, Name, Ex> + Clone {
    guard(cx, is_state_start)
        .ignore_then(state_ref(cx))
        .labelled(Label::StateName)
}

pub(crate) fn number_value(text: &str) -> Number {
    let float_spelled = text.contains(['.', 'e', 'E']);
    let value = text
        .parse::<f64>()
        .ok()
        .or_else(|| format!("0{text}").parse::<f64>().ok())
        .filter(|v| v.is_finite())
        .unwrap_or_else(|| {
            let digits: String = text.chars().take_while(char::is_ascii_digit).collect();
            digits
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .unwrap_or(0.0)
        });
    Number {
        value,
        float_spelled,
    }
}

fn script_of(cx: &Cx<'_>, span: Span) -> Script {
    let text = cx.text_of(span);
    if text.starts_with("@{") {
        let closed = text.len() >= 4 && text.ends_with("}@");
        Script {
            span,
            content: Span::new(span.start + 2, if closed { span.end - 2 } else { span.end }),
            form: ScriptForm::Block,
        }
    } else {
        let inner = &text[1.min(text.len())..];
        let escaped = inner
            .strip_suffix('"')
            .map(|before| before.bytes().rev().take_while(|&b| b == b'\\').count() % 2 == 1);
        let closed = escaped == Some(false);
        Script {
            span,
            content: Span::new(
                (span.start + 1).min(span.end),
                if closed { span.end - 1 } else { span.end },
            ),
            form: ScriptForm::String,
        }
    }
}

/// A SCRIPT, or a STRING with the LF0020 warning (entry and exit).
fn script_element_value<'s>(cx: &'s Cx<'s>) -> impl Parser<'s, In<'s>, Script, Ex> + Clone {
    any()
        .filter(|k: &K| matches!(k, K::Script | K::String))
        .map_with(move |kind, e| (kind, script_of(cx, cx.span(e.span()))))
        .validate(|(kind, script), _, emitter| {
            if kind == K::String {
                emitter.emit(PError::custom(
                    Diagnostic::new(
                        Code::LF0020,
                        script.span,
                        "script given as a string; use `@{ … }@`",
                    )
                    .with_help("the string form is legacy syntax; it is compiled verbatim"),
                ));
            }
            script
        })
        .labelled(Label::Script)
}

fn script_block<'s>(cx: &'s Cx<'s>) -> impl Parser<'s, In<'s>, Script, Ex> + Clone {
    any()
        .filter(|k: &K| *k == K::Script)
        .map_with(move |_, e| script_of(cx, cx.span(e.span())))
        .labelled(Label::Script)
}

// ---------------------------------------------------------------------------------------------
// Expressions (spec §3.4, §3.5).

fn binary(lhs: Expr, op: BinaryOp, op_span: Span, rhs: Expr) -> Expr {
    Expr {
        span: lhs.span.cover(rhs.span),
        kind: ExprKind::Binary {
            op,
            op_span,
            lhs: Box::new(lhs),
            rhs: Box::new(rhs),
        },
    }
}

/// Whether a callee is a path: a name, or a postfix chain ending in `.name` or `[e]` (LF0019).
fn is_path(expr: &Expr) -> bool {
    matches!(
        expr.kind,
        ExprKind::Name(_) | ExprKind::Member { .. } | ExprKind::Index { .. } | ExprKind::Error
    )
}

/// Binary operators with their precedence (spec §3.4); `<-` is `<` `-` run together (LF0008).
fn binary_info(kind: K) -> Option<(BinaryOp, u8)> {
    use BinaryOp::*;
    Some(match kind {
        K::Or => (Or, 1),
        K::And => (And, 2),
        K::EqEq => (Eq, 3),
        K::NotEq => (NotEq, 3),
        K::Lt | K::LinkArrow => (Lt, 3),
        K::LtEq => (LtEq, 3),
        K::Gt => (Gt, 3),
        K::GtEq => (GtEq, 3),
        K::DotDot => (Concat, 4),
        K::Plus => (Add, 5),
        K::Minus => (Sub, 5),
        K::Star => (Mul, 6),
        K::Slash => (Div, 6),
        K::Percent => (Mod, 6),
        _ => return None,
    })
}

/// Parses `parser` here; on failure rewinds and hands back its error.
fn attempt<'s, O>(inp: &mut Inp<'s, '_>, parser: &B<'s, O>) -> Result<O, PError> {
    let before = inp.save();
    match inp.parse(parser) {
        Ok(out) => Ok(out),
        Err(error) => {
            inp.rewind(before);
            Err(error)
        }
    }
}

/// An error node at the current position after reporting `error` (a committed operand).
fn error_here(cx: &Cx<'_>, inp: &mut Inp<'_, '_>, error: PError) -> Expr {
    inp.emit(error);
    Expr {
        kind: ExprKind::Error,
        span: Span::empty(cx.token_span(index(inp)).start),
    }
}

/// The expression-level sub-parsers the hand-written precedence climber calls into.
#[derive(Clone)]
struct ExprParts<'s> {
    /// A unary operand, labelled "an expression" for errors at its start.
    operand: B<'s, Expr>,
}

/// Precedence climbing over [`binary_info`]. Operands are [`ExprParts::operand`]; an operand
/// missing after an operator is reported once and replaced by an error node.
fn climb<'s>(
    cx: &'s Cx<'s>,
    inp: &mut Inp<'s, '_>,
    parts: &ExprParts<'s>,
    min: u8,
) -> Result<Expr, PError> {
    let mut lhs = attempt(inp, &parts.operand)?;
    loop {
        let at = index(inp);
        let Some(kind) = kind_at(cx, at) else { break };
        let Some((op, prec)) = binary_info(kind) else {
            break;
        };
        if prec < min {
            break;
        }
        inp.skip();
        let span = cx.token_span(at);
        let (op_span, negate) =
            if kind == K::LinkArrow {
                inp.emit(PError::custom(
                    Diagnostic::new(Code::LF0008, span, "`<-` in an expression; write `< -`")
                        .with_fix("insert a space", span, "< -"),
                ));
                (
                    Span::new(span.start, span.start + 1),
                    Some(Span::new(span.start + 1, span.end)),
                )
            } else {
                (span, None)
            };
        // `..` is right-associative; the others bind left.
        let next_min = if op == BinaryOp::Concat {
            prec
        } else {
            prec + 1
        };
        let rhs = match climb(cx, inp, parts, next_min) {
            Ok(rhs) => rhs,
            Err(error) => error_here(cx, inp, error),
        };
        let rhs = match negate {
            Some(minus) => Expr {
                span: minus.cover(rhs.span),
                kind: ExprKind::Unary {
                    op: UnaryOp::Neg,
                    op_span: minus,
                    operand: Box::new(rhs),
                },
            },
            None => rhs,
        };
        lhs = binary(lhs, op, op_span, rhs);
    }
    Ok(lhs)
}

fn expression<'s>(cx: &'s Cx<'s>, body: B<'s, StateBody>) -> B<'s, Expr> {
    recursive(move |expr| {
        let expr = expr.boxed();
        let expr_or_error = or_error(cx, expr.clone(), Label::Expression).boxed();

        let paren = token(cx, K::LParen)
            .then(expr_or_error.clone())
            .then(closer(cx, K::RParen, "`)`"))
            .validate(move |((open, inner), close), _, emitter| {
                let end = close_end(cx, open, close, emitter);
                Expr {
                    span: Span::new(open.start, end.max(inner.span.end)),
                    kind: ExprKind::Paren(Box::new(inner)),
                }
            })
            .boxed();

        // `[1, 2,]`; an empty item (`[1,,2]`) is reported and kept as an error node.
        let item = expr
            .clone()
            .labelled(Label::Expression)
            .recover_with(via_parser(
                guard(cx, |a, _| a == Some(K::Comma)).ignore_then(error_expr(cx)),
            ));
        let items = item
            .separated_by(quiet(cx, K::Comma))
            .allow_trailing()
            .collect::<Vec<_>>()
            .boxed();
        let array = token(cx, K::LBracket)
            .then(items.clone())
            .then(closer(cx, K::RBracket, "`,` or `]`|an expression or `]`"))
            .validate(move |((open, items), close), _, emitter| {
                let end = close_end(cx, open, close, emitter);
                Expr {
                    span: Span::new(open.start, end),
                    kind: ExprKind::Array(items),
                }
            })
            .boxed();

        let field = name(cx, Label::FieldName)
            .then(expect(cx, K::Colon))
            .then(expr_or_error.clone())
            .map_with(move |((name, _), value), e| FieldValue {
                name,
                value,
                span: cx.span(e.span()),
            });
        let struct_lit = token(cx, K::LBrace)
            .then(
                field
                    .then(entry_separator(cx))
                    .validate(|(field, missing), _, emitter| {
                        if missing {
                            emitter.emit(missing_semicolon(
                                field.span,
                                &format!("the field `{}`", field.name.text),
                            ));
                        }
                        field
                    })
                    .repeated()
                    .collect::<Vec<_>>(),
            )
            .then(closer(cx, K::RBrace, "`;` or `}`|a field name or `}`"))
            .validate(move |((open, fields), close), _, emitter| {
                let end = close_end(cx, open, close, emitter);
                Expr {
                    span: Span::new(open.start, end),
                    kind: ExprKind::Struct(fields),
                }
            })
            .boxed();

        // `{` before an element: an anonymous state (LF0021), parsed for recovery.
        let anon_state = body
            .validate(|body, _, emitter| {
                emitter.emit(PError::custom(Diagnostic::new(
                    Code::LF0021,
                    body.span,
                    "anonymous states are not supported yet",
                )));
                Expr {
                    span: body.span,
                    kind: ExprKind::AnonState(body),
                }
            })
            .boxed();

        let index_rest = quiet(cx, K::LBracket)
            .then(expr_or_error.clone())
            .then(closer(cx, K::RBracket, "`]`"))
            .validate(move |((open, index), close), _, emitter| {
                let end = close_end(cx, open, close, emitter);
                (index, Span::new(open.start, end))
            })
            .boxed();
        let call_rest = quiet(cx, K::LParen)
            .then(items)
            .then(closer(cx, K::RParen, "`,` or `)`|an expression or `)`"))
            .validate(move |((open, args), close), _, emitter| {
                let end = close_end(cx, open, close, emitter);
                (args, Span::new(open.start, end))
            })
            .boxed();

        // Primary and postfix, dispatched on the next token.
        let postfix = custom(move |inp: &mut Inp<'s, '_>| {
            let at = index(inp);
            let span = cx.token_span(at);
            let mut expr = match kind_at(cx, at) {
                Some(kind @ (K::Number | K::String | K::Script | K::True | K::False | K::Nil)) => {
                    inp.skip();
                    let kind = match kind {
                        K::Number => ExprKind::Number(number_value(cx.text_of(span))),
                        K::String => ExprKind::String(lexer::string_value(cx.text_of(span))),
                        K::Script => ExprKind::Script(script_of(cx, span)),
                        K::True => ExprKind::Bool(true),
                        K::False => ExprKind::Bool(false),
                        _ => ExprKind::Nil,
                    };
                    Expr { kind, span }
                }
                Some(K::Ident) => {
                    // Before `{`, or `<-` and a name, a child starts instead (§3.5).
                    let next = kind_at(cx, at + 1);
                    let starts_child = match next {
                        Some(K::LBrace) => true,
                        Some(K::LinkArrow) => kind_at(cx, at + 2).is_some_and(K::is_word),
                        _ => false,
                    };
                    if starts_child {
                        let arrow = if next == Some(K::LBrace) { "{" } else { "<-" };
                        return Err(PError::custom(Diagnostic::new(
                            Code::LF0010,
                            span.cover(cx.token_span(at + 1)),
                            format!(
                                "expected an expression; `{} {arrow}` starts a child",
                                cx.text_of(span)
                            ),
                        )));
                    }
                    inp.skip();
                    Expr {
                        kind: ExprKind::Name(Name {
                            text: cx.text_of(span).to_owned(),
                            span,
                        }),
                        span,
                    }
                }
                Some(K::LParen) => attempt(inp, &paren)?,
                Some(K::LBracket) => attempt(inp, &array)?,
                Some(K::LBrace) => {
                    // `{ port: 1 }` is a struct literal (tested first, §3.4).
                    let (b, c) = (kind_at(cx, at + 1), kind_at(cx, at + 2));
                    let anon = match b {
                        Some(K::FirstChild) => true,
                        Some(K::Ident) => matches!(c, Some(K::LBrace | K::LinkArrow)),
                        Some(kind) => kind.is_structural_keyword() && c != Some(K::Colon),
                        None => false,
                    };
                    if anon {
                        attempt(inp, &anon_state)?
                    } else {
                        attempt(inp, &struct_lit)?
                    }
                }
                _ => return Err(PError::expected(at, Label::Expression)),
            };
            loop {
                let at = index(inp);
                match kind_at(cx, at) {
                    Some(K::Dot) => {
                        inp.skip();
                        let name_at = index(inp);
                        match kind_at(cx, name_at) {
                            Some(kind) if kind.is_word() => {
                                inp.skip();
                                let span = cx.token_span(name_at);
                                let name = Name {
                                    text: cx.text_of(span).to_owned(),
                                    span,
                                };
                                expr = Expr {
                                    span: expr.span.cover(span),
                                    kind: ExprKind::Member {
                                        object: Box::new(expr),
                                        name,
                                    },
                                };
                            }
                            _ => inp.emit(PError::expected(name_at, Label::MemberName)),
                        }
                    }
                    Some(K::LBracket) => {
                        let (index, span) = attempt(inp, &index_rest)?;
                        expr = Expr {
                            span: expr.span.cover(span),
                            kind: ExprKind::Index {
                                object: Box::new(expr),
                                index: Box::new(index),
                            },
                        };
                    }
                    Some(K::LParen) => {
                        let (args, span) = attempt(inp, &call_rest)?;
                        if !is_path(&expr) {
                            inp.emit(PError::custom(Diagnostic::new(
                                Code::LF0019,
                                expr.span,
                                "only names and member paths can be called",
                            )));
                        }
                        expr = Expr {
                            span: expr.span.cover(span),
                            kind: ExprKind::Call {
                                callee: Box::new(expr),
                                args,
                            },
                        };
                    }
                    _ => break,
                }
            }
            Ok(expr)
        });

        // Prefix operators, then a postfix chain; an operand missing after them is reported.
        let postfix = postfix.boxed();
        let postfix_for_unary = postfix.clone();
        let operand = custom(move |inp: &mut Inp<'s, '_>| {
            let mut ops = Vec::new();
            loop {
                let at = index(inp);
                let op = match kind_at(cx, at) {
                    Some(K::Not) => UnaryOp::Not,
                    Some(K::Minus) => UnaryOp::Neg,
                    Some(K::Hash) => UnaryOp::Len,
                    _ => break,
                };
                inp.skip();
                ops.push((op, cx.token_span(at)));
            }
            let mut expr = if ops.is_empty() {
                attempt(inp, &postfix_for_unary)?
            } else {
                match attempt(inp, &postfix_for_unary) {
                    Ok(expr) => expr,
                    Err(error) => error_here(cx, inp, relabel(error, index(inp))),
                }
            };
            while let Some((op, op_span)) = ops.pop() {
                expr = Expr {
                    span: op_span.cover(expr.span),
                    kind: ExprKind::Unary {
                        op,
                        op_span,
                        operand: Box::new(expr),
                    },
                };
            }
            Ok(expr)
        })
        .boxed();

        let parts = ExprParts { operand };
        custom(move |inp: &mut Inp<'s, '_>| climb(cx, inp, &parts, 1))
    })
    .boxed()
}

/// An error at the start of an operand reads "expected an expression".
fn relabel(error: PError, at: usize) -> PError {
    match error {
        PError::Expected { at: error_at, .. } if error_at == at => {
            PError::expected(at, Label::Expression)
        }
        other => other,
    }
}

/// After an entry or field value: `;` (consumed), `}` or the end (fine), another entry (a
/// missing `;`, reported by the caller: `true`), or anything else (left for the closer).
fn entry_separator<'s>(cx: &'s Cx<'s>) -> impl Parser<'s, In<'s>, bool, Ex> + Clone {
    custom(move |inp: &mut Inp<'s, '_>| {
        let at = index(inp);
        match kind_at(cx, at) {
            Some(K::Semicolon) => {
                inp.skip();
                Ok(false)
            }
            Some(kind) if is_name(kind) && kind_at(cx, at + 1) == Some(K::Colon) => Ok(true),
            _ => Ok(false),
        }
    })
}

fn missing_semicolon(after: Span, what: &str) -> PError {
    PError::custom(
        Diagnostic::new(
            Code::LF0011,
            Span::empty(after.end),
            format!("expected `;` after {what}"),
        )
        .with_fix("insert `;`", Span::empty(after.end), ";"),
    )
}

// ---------------------------------------------------------------------------------------------
// Types (spec §3.2).

fn type_parser<'s>(cx: &'s Cx<'s>) -> B<'s, Type> {
    recursive(move |ty| {
        let ty = ty.boxed();
        let base = any()
            .filter(|k: &K| *k == K::Ident)
            .map_with(move |_, e| cx.span(e.span()))
            .validate(move |span, _, emitter| {
                let word = cx.text_of(span);
                let kind = match crate::ast::BaseType::from_word(word) {
                    Some(base) => TypeKind::Base(base),
                    None => {
                        emitter.emit(PError::custom(
                            Diagnostic::new(
                                Code::LF0010,
                                span,
                                format!("expected a type, found `{word}`"),
                            )
                            .with_help("types are `int`, `float`, `string`, `bool`, `[N]T`, `[]T` and `{ T name; … }`"),
                        ));
                        TypeKind::Error
                    }
                };
                Type { kind, span }
            });

        let length = any()
            .filter(|k: &K| *k == K::Number)
            .map_with(move |_, e| cx.span(e.span()))
            .validate(move |span, _, emitter| {
                let text = cx.text_of(span);
                let whole = !text.is_empty() && text.bytes().all(|b| b.is_ascii_digit());
                if !whole {
                    emitter.emit(PError::custom(Diagnostic::new(
                        Code::LF0025,
                        span,
                        "array length must be a whole number",
                    )));
                }
                let value = number_value(text).value;
                let value = if value.is_finite() && value >= 0.0 {
                    value.trunc().min(u64::MAX as f64) as u64
                } else {
                    0
                };
                ArrayLength { value, span }
            });
        // `[N]T`: after a broken `[…]` (already reported) the element type is not looked for.
        let close_bracket = closer(cx, K::RBracket, "`]`|an array length or `]`").boxed();
        let element_ty = ty.clone().labelled(Label::Type).boxed();
        let array_rest = custom(move |inp: &mut Inp<'s, '_>| {
            let close = attempt(inp, &close_bracket)?;
            let at = index(inp);
            let missing = Type {
                kind: TypeKind::Error,
                span: Span::empty(cx.token_span(at).start),
            };
            if matches!(close, Close::Broken(_)) {
                return Ok(missing);
            }
            match attempt(inp, &element_ty) {
                Ok(element) => Ok(element),
                Err(error) => {
                    inp.emit(error);
                    Ok(missing)
                }
            }
        });
        let array = token(cx, K::LBracket)
            .then(length.or_not())
            .then(array_rest)
            .map(|((open, length), element)| Type {
                span: open.cover(element.span),
                kind: TypeKind::Array {
                    length,
                    element: Box::new(element),
                },
            });

        let type_decl_kind = any().try_map(|kind: K, span: SimpleSpan| match kind {
            K::ParameterType => Ok(TypeDeclKind::Parameter),
            K::ResultType => Ok(TypeDeclKind::Result),
            K::VariableType => Ok(TypeDeclKind::Variable),
            _ => Err(PError::silent(span.start)),
        });
        let member = choice((
            quiet(cx, K::Port)
                .ignore_then(name(cx, Label::PortName))
                .map(Member::Port),
            type_decl_kind
                .map_with(move |kind, e| (kind, cx.span(e.span())))
                .then(ty.clone().labelled(Label::Type))
                .map(|((kind, keyword), ty)| {
                    Member::TypeDecl(TypeDecl {
                        kind,
                        keyword,
                        span: keyword.cover(ty.span),
                        ty,
                    })
                }),
        ));
        let interface = guard(cx, |_, b| {
            matches!(
                b,
                Some(K::Port | K::ParameterType | K::ResultType | K::VariableType)
            )
        })
        .ignore_then(token(cx, K::LBrace))
        .then(member.repeated().collect::<Vec<_>>())
        .then(closer(
            cx,
            K::RBrace,
            "`port`, `parameterType`, `resultType`, `variableType` or `}`",
        ))
        .validate(move |((open, members), close), _, emitter| {
            let end = close_end(cx, open, close, emitter);
            Type {
                span: Span::new(open.start, end),
                kind: TypeKind::Interface(members),
            }
        });

        // `T name;` — every field ends with `;`, the last too (LF0011).
        let field = ty
            .clone()
            .then(
                name(cx, Label::FieldName)
                    .map(Some)
                    .recover_with(via_parser(empty().to(None))),
            )
            .then(custom(move |inp: &mut Inp<'s, '_>| {
                let at = index(inp);
                if kind_at(cx, at) == Some(K::Semicolon) {
                    inp.skip();
                    Ok(true)
                } else {
                    Ok(false)
                }
            }))
            .validate(|((ty, name), terminated), _, emitter| {
                let name = name?;
                let span = ty.span.cover(name.span);
                if !terminated {
                    emitter.emit(missing_semicolon(
                        name.span,
                        &format!("the field `{}`", name.text),
                    ));
                }
                Some(Field { ty, name, span })
            });
        let structure = token(cx, K::LBrace)
            .then(field.repeated().collect::<Vec<_>>())
            .then(closer(cx, K::RBrace, "a type or `}`"))
            .validate(move |((open, fields), close), _, emitter| {
                let end = close_end(cx, open, close, emitter);
                Type {
                    span: Span::new(open.start, end),
                    kind: TypeKind::Struct(fields.into_iter().flatten().collect()),
                }
            });

        choice((base, array, interface, structure))
            .labelled(Label::Type)
            .boxed()
    })
    .boxed()
}

// ---------------------------------------------------------------------------------------------
// Elements and states (spec §3.1, §3.3).

fn client_data<'s>(cx: &'s Cx<'s>, expr: B<'s, Expr>) -> B<'s, ClientData> {
    let entry = name(cx, Label::Key)
        .then(expect(cx, K::Colon))
        .then(or_error(cx, expr, Label::Expression))
        .map_with(move |((key, _), value), e| Entry {
            key,
            value,
            span: cx.span(e.span()),
        })
        .then(entry_separator(cx))
        .validate(|(entry, missing), _, emitter| {
            if missing {
                emitter.emit(missing_semicolon(
                    entry.span,
                    &format!("the entry `{}`", entry.key.text),
                ));
            }
            entry
        });
    quiet(cx, K::ClientData)
        .then(token(cx, K::LBrace))
        .then(entry.repeated().collect::<Vec<_>>())
        .then(closer(cx, K::RBrace, "`;` or `}`|a clientData key or `}`"))
        .validate(move |(((keyword, open), entries), close), _, emitter| {
            let end = close_end(cx, open, close, emitter);
            ClientData {
                keyword,
                entries,
                span: Span::new(keyword.start, end),
            }
        })
        .boxed()
}

fn where_clause<'s>(cx: &'s Cx<'s>, expr: B<'s, Expr>) -> B<'s, Where> {
    quiet(cx, K::Where)
        .then(or_error(cx, expr, Label::Expression))
        .map(|(keyword, value)| Where {
            keyword,
            span: keyword.cover(value.span),
            value,
        })
        .boxed()
}

/// `-> name`; a missing name is reported and the target dropped.
fn target<'s>(cx: &'s Cx<'s>) -> B<'s, Option<Target>> {
    quiet(cx, K::Arrow)
        .then(
            state_ref(cx)
                .map(Some)
                .recover_with(via_parser(empty().to(None))),
        )
        .map(|(arrow, name)| name.map(|name| Target { arrow, name }))
        .boxed()
}

/// What an element is called in LF0017 ("… is not allowed in a link body").
fn element_noun(element: &Element) -> &'static str {
    match element {
        Element::Port(_) => "a port with a condition",
        Element::Entry(_) => "`entry`",
        Element::Exit(_) => "`exit`",
        Element::Action(_) => "an action",
        Element::TypeDecl(decl) => match decl.kind {
            TypeDeclKind::Parameter => "`parameterType`",
            TypeDeclKind::Result => "`resultType`",
            TypeDeclKind::Variable => "`variableType`",
        },
        Element::ClientData(_) => "`clientData`",
        Element::Child(state) if state.is_barrier() => "a barrier",
        Element::Child(_) => "a child state",
    }
}

struct Rules<'s> {
    element: B<'s, Option<Element>>,
    body: B<'s, StateBody>,
    expr: B<'s, Expr>,
    link_target: B<'s, LinkTarget>,
    link_body: B<'s, LinkBody>,
    where_clause: B<'s, Where>,
}

fn rules<'s>(cx: &'s Cx<'s>) -> Rules<'s> {
    let mut element: Recursive<chumsky::recursive::Indirect<'s, 's, In<'s>, Option<Element>, Ex>> =
        Recursive::declare();

    let body = token(cx, K::LBrace)
        .then(element.clone().repeated().collect::<Vec<_>>())
        .then(closer(cx, K::RBrace, "an element or `}`"))
        .validate(move |((open, elements), close), _, emitter| {
            let end = close_end(cx, open, close, emitter);
            StateBody {
                elements: elements.into_iter().flatten().collect(),
                span: Span::new(open.start, end),
            }
        })
        .boxed();
    let expr = expression(cx, body.clone());
    let ty = type_parser(cx);
    let where_clause = where_clause(cx, expr.clone());
    let target = target(cx);
    let client_data = client_data(cx, expr.clone());

    // Ports: a condition is required in a state, absent in a link body.
    let condition_absent = guard(cx, |a, b| {
        a.is_none() || a == Some(K::Arrow) || a == Some(K::RBrace) || is_element_start(a, b)
    });
    let port = quiet(cx, K::Port)
        .then(name(cx, Label::PortName))
        .then(
            choice((expr.clone().map(Some), condition_absent.to(None)))
                .labelled(Label::PortCondition),
        )
        .then(target.clone().or_not().map(Option::flatten))
        .validate(|(((keyword, name), condition), target), _, emitter| {
            if condition.is_none() {
                emitter.emit(PError::custom(
                    Diagnostic::new(
                        Code::LF0015,
                        name.span,
                        format!("port `{}` needs a condition", name.text),
                    )
                    .with_help("a port of a state fires when its condition holds: `port done result ~= nil`"),
                ));
            }
            let end = target
                .as_ref()
                .map(|t| t.name.span)
                .or(condition.as_ref().map(|c| c.span))
                .unwrap_or(name.span);
            Port {
                span: keyword.cover(end),
                name,
                condition,
                target,
            }
        })
        .boxed();

    let script_element = |kind: K| {
        quiet(cx, kind)
            .then(script_element_value(cx))
            .map(|(keyword, script)| ScriptElement {
                keyword,
                span: keyword.cover(script.span),
                script,
            })
    };
    let entry = script_element(K::Entry).map(Element::Entry);
    let exit = script_element(K::Exit).map(Element::Exit);

    let action = quiet(cx, K::Action)
        .then(choice((
            script_block(cx).validate(|script, _, emitter| {
                emitter.emit(PError::custom(
                    Diagnostic::new(Code::LF0016, script.span, "action needs a condition")
                        .with_help(
                        "an action runs while its condition holds: `action result == nil @{ … }@`",
                    ),
                ));
                (None, script)
            }),
            expr.clone()
                .labelled(Label::ActionCondition)
                .then(script_block(cx))
                .map(|(condition, script)| (Some(condition), script)),
        )))
        .map(|(keyword, (condition, script))| Action {
            keyword,
            span: keyword.cover(script.span),
            condition,
            script,
        })
        .map(Element::Action);

    let type_decl = any()
        .try_map(|kind: K, span: SimpleSpan| match kind {
            K::ParameterType => Ok(TypeDeclKind::Parameter),
            K::ResultType => Ok(TypeDeclKind::Result),
            K::VariableType => Ok(TypeDeclKind::Variable),
            _ => Err(PError::silent(span.start)),
        })
        .map_with(move |kind, e| (kind, cx.span(e.span())))
        .then(ty.clone())
        .map(|((kind, keyword), ty)| {
            Element::TypeDecl(TypeDecl {
                kind,
                keyword,
                span: keyword.cover(ty.span),
                ty,
            })
        });

    // Link bodies: condition-less ports and clientData; anything else is LF0017.
    let link_port = quiet(cx, K::Port)
        .then(name(cx, Label::PortName))
        .then(expr.clone().or_not())
        .then(target.clone().or_not().map(Option::flatten))
        .validate(|(((keyword, name), condition), target), _, emitter| {
            if let Some(condition) = &condition {
                emitter.emit(PError::custom(Diagnostic::new(
                    Code::LF0017,
                    condition.span,
                    "a port condition is not allowed in a link body",
                ).with_help("a link's ports are the linked machine's; connect them with `port name -> sibling`")));
            }
            let end = target
                .as_ref()
                .map(|t| t.name.span)
                .or(condition.as_ref().map(|c| c.span))
                .unwrap_or(name.span);
            LinkItem::Port(Port {
                span: keyword.cover(end),
                name,
                condition,
                target,
            })
        });
    let misplaced = element.clone().validate(|element, _, emitter| {
        if let Some(element) = &element {
            emitter.emit(PError::custom(Diagnostic::new(
                Code::LF0017,
                element.span(),
                format!("{} is not allowed in a link body", element_noun(element)),
            )));
        }
        None
    });
    let link_item = choice((
        link_port.map(Some),
        client_data
            .clone()
            .map(|data| Some(LinkItem::ClientData(data))),
        misplaced,
    ))
    .labelled(Label::LinkItem)
    .recover_with(via_parser(skip_element(cx, None)))
    .boxed();
    let link_body = token(cx, K::LBrace)
        .then(link_item.repeated().collect::<Vec<_>>())
        .then(closer(cx, K::RBrace, "`port`, `clientData` or `}`"))
        .validate(move |((open, items), close), _, emitter| {
            let end = close_end(cx, open, close, emitter);
            LinkBody {
                items: items.into_iter().flatten().collect(),
                span: Span::new(open.start, end),
            }
        })
        .boxed();

    // A static target is a name directly followed by `{`; anything else is dynamic (§3.6).
    let link_target = choice((
        guard(cx, |a, b| a == Some(K::Ident) && b == Some(K::LBrace))
            .ignore_then(any())
            .map_with(move |_, e| LinkTarget::Static(cx.name(e.span()))),
        // `x <- {` lacks its target; the `{` is the body, not an anonymous state.
        guard(cx, |a, _| a != Some(K::LBrace))
            .ignore_then(expr.clone())
            .map(LinkTarget::Dynamic),
    ))
    .labelled(Label::LinkTarget)
    .boxed();

    let kind = choice((
        body.clone().map(StateKind::Inline),
        quiet(cx, K::LinkArrow)
            .then(link_target.clone())
            .then(link_body.clone())
            .map(|((arrow, target), body)| {
                StateKind::Link(Link {
                    arrow,
                    target,
                    body,
                })
            }),
    ));
    let named_state = state_name(cx)
        .then(kind)
        .then(where_clause.clone().or_not())
        .map_with(move |((name, kind), where_clause), e| State {
            name,
            first: None,
            kind,
            where_clause,
            span: cx.span(e.span()),
        });

    let barrier = quiet(cx, K::Barrier)
        .then(state_ref(cx))
        .then(token(cx, K::LBrace))
        .then(target.clone().repeated().collect::<Vec<_>>())
        .then(closer(cx, K::RBrace, "`->` or `}`"))
        .then(where_clause.clone().or_not())
        .validate(
            move |(((((keyword, name), open), targets), close), where_clause), _, emitter| {
                let end = close_end(cx, open, close, emitter);
                if let Some(clause) = &where_clause {
                    emitter.emit(PError::custom(Diagnostic::new(
                        Code::LF0017,
                        clause.span,
                        "`where` is not allowed after a barrier",
                    )));
                }
                State {
                    name,
                    first: None,
                    kind: StateKind::Barrier(Barrier {
                        keyword,
                        targets: targets.into_iter().flatten().collect(),
                        body: Span::new(open.start, end),
                    }),
                    where_clause: None,
                    span: Span::new(keyword.start, end),
                }
            },
        );
    let child = choice((named_state, barrier)).boxed();

    // Most frequent first; the first token decides, so order only matters for speed.
    let element_core = choice((
        port.map(Element::Port),
        action,
        child.clone().map(Element::Child),
        type_decl,
        entry,
        exit,
        client_data.map(Element::ClientData),
    ))
    .boxed();

    let at_close = guard(cx, |a, _| a.is_none() || a == Some(K::RBrace));
    let first_marked = quiet(cx, K::FirstChild)
        .then(choice((element_core.clone().map(Some), at_close.to(None))))
        .validate(|(arrow, element), _, emitter| match element {
            Some(Element::Child(mut state)) => {
                state.first = Some(arrow);
                state.span = arrow.cover(state.span);
                Some(Element::Child(state))
            }
            other => {
                emitter.emit(PError::custom(Diagnostic::new(
                    Code::LF0024,
                    arrow,
                    "`-->` must precede a child",
                )));
                other
            }
        });
    element.define(
        choice((first_marked, element_core.map(Some)))
            .labelled(Label::Element)
            .recover_with(via_parser(skip_element(cx, None))),
    );

    Rules {
        element: element.boxed(),
        body,
        expr,
        link_target,
        link_body,
        where_clause,
    }
}

// ---------------------------------------------------------------------------------------------
// The file (spec §3.1): one root, `require` lines (LF0022), a second root (LF0013).

/// Skips to the next plausible root start (`IDENT {`, `IDENT <-`) or the end, reporting the
/// first skipped token.
fn junk<'s>(
    cx: &'s Cx<'s>,
    expected: &'static str,
    root_found: bool,
) -> impl Parser<'s, In<'s>, (), Ex> + Clone {
    custom(move |inp: &mut Inp<'s, '_>| {
        let start = index(inp);
        let (a, b) = (kind_at(cx, start), kind_at(cx, start + 1));
        let marked_root = a == Some(K::FirstChild) && is_state_start(b, kind_at(cx, start + 2));
        if a.is_none() || is_state_start(a, b) || marked_root {
            return Err(PError::silent(start));
        }
        // `name` without a body: say what the name lacks rather than that it is one.
        let (at, expected) = if a == Some(K::Ident) && !root_found {
            (start + 1, "`{` or `<-` after the state name")
        } else {
            (start, expected)
        };
        inp.emit(PError::custom(Diagnostic::new(
            Code::LF0010,
            cx.token_span(at),
            format!("expected {expected}, found {}", cx.found(at)),
        )));
        skip_one(cx, inp);
        loop {
            let at = index(inp);
            let (a, b) = (kind_at(cx, at), kind_at(cx, at + 1));
            if a.is_none() || is_state_start(a, b) || is_require(cx, at) {
                return Ok(());
            }
            skip_one(cx, inp);
        }
    })
}

fn is_require(cx: &Cx<'_>, at: usize) -> bool {
    kind_at(cx, at) == Some(K::Ident)
        && cx.text_of(cx.token_span(at)) == "require"
        && !matches!(kind_at(cx, at + 1), Some(K::LBrace | K::LinkArrow))
}

pub(crate) fn file<'s>(cx: &'s Cx<'s>) -> B<'s, Option<State>> {
    let rules = rules(cx);
    let _ = &rules.element;

    let require = custom(move |inp: &mut Inp<'s, '_>| {
        let at = index(inp);
        if !is_require(cx, at) {
            return Err(PError::silent(at));
        }
        inp.skip();
        let mut span = cx.token_span(at);
        if kind_at(cx, at + 1).is_some_and(K::is_word)
            && !is_state_start(kind_at(cx, at + 1), kind_at(cx, at + 2))
        {
            inp.skip();
            span = span.cover(cx.token_span(at + 1));
        }
        inp.emit(PError::custom(
            Diagnostic::new(Code::LF0022, span, "`require` lines are legacy syntax")
                .with_help("link a library state machine with `name <- library { … }` instead"),
        ));
        Ok(())
    });

    let root_kind = choice((
        rules.body.clone().map(StateKind::Inline),
        quiet(cx, K::LinkArrow)
            .then(rules.link_target.clone())
            .then(rules.link_body.clone())
            .map(|((arrow, target), body)| {
                StateKind::Link(Link {
                    arrow,
                    target,
                    body,
                })
            }),
    ));
    let root = quiet(cx, K::FirstChild)
        .or_not()
        .then(state_name(cx))
        .then(root_kind)
        .then(rules.where_clause.clone().or_not())
        .map_with(move |(((first, name), kind), where_clause), e| State {
            name,
            first,
            kind,
            where_clause,
            span: cx.span(e.span()),
        })
        .boxed();

    let second_root = root.clone().validate(|state, _, emitter| {
        emitter.emit(PError::custom(
            Diagnostic::new(
                Code::LF0013,
                state.name.span,
                "only one root state per file",
            )
            .with_help("each state machine goes into its own file, named like its root"),
        ));
    });

    let _ = &rules.expr;
    require
        .or(junk(cx, "a state name", false))
        .repeated()
        .ignore_then(
            root.map(Some)
                .recover_with(via_parser(custom(move |inp: &mut Inp<'s, '_>| {
                    // A root that broke off: skip to the next root start or the end.
                    let at = index(inp);
                    if kind_at(cx, at).is_none() {
                        return Err(PError::silent(at));
                    }
                    skip_one(cx, inp);
                    loop {
                        let at = index(inp);
                        let (a, b) = (kind_at(cx, at), kind_at(cx, at + 1));
                        if a.is_none() || is_state_start(a, b) {
                            return Ok(None);
                        }
                        skip_one(cx, inp);
                    }
                })))
                .or_not()
                .map(Option::flatten),
        )
        .then_ignore(choice((second_root, require, junk(cx, "end of file", true))).repeated())
        .then_ignore(end())
        .boxed()
}
