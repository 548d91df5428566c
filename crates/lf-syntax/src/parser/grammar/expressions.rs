//! Expressions (spec §3.4, §3.5): a hand-written precedence climber over chumsky operands.

use super::*;

pub(super) fn binary(lhs: Expr, op: BinaryOp, op_span: Span, rhs: Expr) -> Expr {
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
pub(super) fn is_path(expr: &Expr) -> bool {
    matches!(
        expr.kind,
        ExprKind::Name(_) | ExprKind::Member { .. } | ExprKind::Index { .. } | ExprKind::Error
    )
}

/// The binary operator a token spells (precedence: [`BinaryOp::precedence`]); `<-` is `<` `-`
/// run together (LF0008).
pub(super) fn binary_op(kind: K) -> Option<BinaryOp> {
    use BinaryOp::*;
    Some(match kind {
        K::Or => Or,
        K::And => And,
        K::EqEq => Eq,
        K::NotEq => NotEq,
        K::Lt | K::LinkArrow => Lt,
        K::LtEq => LtEq,
        K::Gt => Gt,
        K::GtEq => GtEq,
        K::DotDot => Concat,
        K::Plus => Add,
        K::Minus => Sub,
        K::Star => Mul,
        K::Slash => Div,
        K::Percent => Mod,
        _ => return None,
    })
}

/// Parses `parser` here; on failure rewinds and hands back its error.
pub(super) fn attempt<'s, O>(inp: &mut Inp<'s, '_>, parser: &B<'s, O>) -> Result<O, PError> {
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
pub(super) fn error_here(cx: &Cx<'_>, inp: &mut Inp<'_, '_>, error: PError) -> Expr {
    inp.emit(error);
    Expr {
        kind: ExprKind::Error,
        span: Span::empty(cx.token_span(index(inp)).start),
    }
}

/// The expression-level sub-parsers the hand-written precedence climber calls into.
#[derive(Clone)]
pub(super) struct ExprParts<'s> {
    /// A unary operand, labelled "an expression" for errors at its start.
    operand: B<'s, Expr>,
}

/// Precedence climbing over [`BinaryOp::precedence`]. Operands are [`ExprParts::operand`]; an operand
/// missing after an operator is reported once and replaced by an error node.
pub(super) fn climb<'s>(
    cx: &'s Cx<'s>,
    inp: &mut Inp<'s, '_>,
    parts: &ExprParts<'s>,
    min: u8,
) -> Result<Expr, PError> {
    let mut lhs = attempt(inp, &parts.operand)?;
    loop {
        let at = index(inp);
        let Some(kind) = kind_at(cx, at) else { break };
        let Some(op) = binary_op(kind) else {
            break;
        };
        let prec = op.precedence();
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
        let next_min = if op.is_right_associative() {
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

/// The expression rule. `body` parses `{ element… }` (an anonymous state in value position).
pub(super) fn expression<'s>(cx: &'s Cx<'s>, body: B<'s, StateBody>) -> B<'s, Expr> {
    recursive(move |expr| {
        let expr = expr.boxed();
        let expr_or_error = or_error(cx, expr.clone(), Label::Expression).boxed();
        let items = items(cx, expr);
        let primaries = Primaries {
            paren: paren(cx, expr_or_error.clone()),
            array: array(cx, items.clone()),
            struct_lit: struct_literal(cx, expr_or_error.clone()),
            anon_state: anon_state(body.clone()),
        };
        let suffixes = Suffixes {
            index: index_suffix(cx, expr_or_error),
            call: call_suffix(cx, items),
        };
        let postfix = custom(move |inp: &mut Inp<'s, '_>| {
            let expr = primary(cx, inp, &primaries)?;
            postfix_chain(cx, inp, &suffixes, expr)
        })
        .boxed();
        let operand = custom(move |inp: &mut Inp<'s, '_>| prefixed(cx, inp, &postfix)).boxed();
        let parts = ExprParts { operand };
        custom(move |inp: &mut Inp<'s, '_>| climb(cx, inp, &parts, 1))
    })
    .boxed()
}

/// `( e )`.
fn paren<'s>(cx: &'s Cx<'s>, expr_or_error: B<'s, Expr>) -> B<'s, Expr> {
    token(cx, K::LParen)
        .then(expr_or_error)
        .then(closer(cx, K::RParen, "`)`"))
        .validate(move |((open, inner), close), _, emitter| {
            let end = close_end(cx, open, close, emitter);
            Expr {
                span: Span::new(open.start, end.max(inner.span.end)),
                kind: ExprKind::Paren(Box::new(inner)),
            }
        })
        .boxed()
}

/// The items of an array or the arguments of a call: `1, 2,`; an empty item (`[1,,2]`) is
/// reported and kept as an error node.
fn items<'s>(cx: &'s Cx<'s>, expr: B<'s, Expr>) -> B<'s, Vec<Expr>> {
    let item = expr.labelled(Label::Expression).recover_with(via_parser(
        guard(cx, |a, _| a == Some(K::Comma)).ignore_then(error_expr(cx)),
    ));
    item.separated_by(quiet(cx, K::Comma))
        .allow_trailing()
        .collect::<Vec<_>>()
        .boxed()
}

/// `[1, 2]`.
fn array<'s>(cx: &'s Cx<'s>, items: B<'s, Vec<Expr>>) -> B<'s, Expr> {
    token(cx, K::LBracket)
        .then(items)
        .then(closer(cx, K::RBracket, "`,` or `]`|an expression or `]`"))
        .validate(move |((open, items), close), _, emitter| {
            let end = close_end(cx, open, close, emitter);
            Expr {
                span: Span::new(open.start, end),
                kind: ExprKind::Array(items),
            }
        })
        .boxed()
}

/// `{ a: 1; b: 2; }`; a missing `;` between fields is LF0011.
fn struct_literal<'s>(cx: &'s Cx<'s>, expr_or_error: B<'s, Expr>) -> B<'s, Expr> {
    let field = name(cx, Label::FieldName)
        .then(expect(cx, K::Colon))
        .then(expr_or_error)
        .map_with(move |((name, _), value), e| FieldValue {
            name,
            value,
            span: cx.span(e.span()),
        });
    token(cx, K::LBrace)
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
        .boxed()
}

/// `{` before an element: an anonymous state (LF0021), parsed for recovery.
fn anon_state<'s>(body: B<'s, StateBody>) -> B<'s, Expr> {
    body.validate(|body, _, emitter| {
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
    .boxed()
}

/// `[index]` after an operand: the index and the span of the brackets.
fn index_suffix<'s>(cx: &'s Cx<'s>, expr_or_error: B<'s, Expr>) -> B<'s, (Expr, Span)> {
    quiet(cx, K::LBracket)
        .then(expr_or_error)
        .then(closer(cx, K::RBracket, "`]`"))
        .validate(move |((open, index), close), _, emitter| {
            let end = close_end(cx, open, close, emitter);
            (index, Span::new(open.start, end))
        })
        .boxed()
}

/// `(args…)` after a callee: the arguments and the span of the parentheses.
fn call_suffix<'s>(cx: &'s Cx<'s>, items: B<'s, Vec<Expr>>) -> B<'s, (Vec<Expr>, Span)> {
    quiet(cx, K::LParen)
        .then(items)
        .then(closer(cx, K::RParen, "`,` or `)`|an expression or `)`"))
        .validate(move |((open, args), close), _, emitter| {
            let end = close_end(cx, open, close, emitter);
            (args, Span::new(open.start, end))
        })
        .boxed()
}

/// The bracketed primaries, tried by [`primary`] after it has looked at the next token.
struct Primaries<'s> {
    paren: B<'s, Expr>,
    array: B<'s, Expr>,
    struct_lit: B<'s, Expr>,
    anon_state: B<'s, Expr>,
}

/// A literal, a name or a bracketed primary, dispatched on the next token.
fn primary<'s>(
    cx: &'s Cx<'s>,
    inp: &mut Inp<'s, '_>,
    parts: &Primaries<'s>,
) -> Result<Expr, PError> {
    let at = index(inp);
    let span = cx.token_span(at);
    Ok(match kind_at(cx, at) {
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
        Some(K::LParen) => attempt(inp, &parts.paren)?,
        Some(K::LBracket) => attempt(inp, &parts.array)?,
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
                attempt(inp, &parts.anon_state)?
            } else {
                attempt(inp, &parts.struct_lit)?
            }
        }
        _ => return Err(PError::expected(at, Label::Expression)),
    })
}

/// Whether the word at `name_at` after the `.` at `dot_at` is an element keyword on a later line.
fn element_on_next_line(cx: &Cx<'_>, dot_at: usize, name_at: usize, kind: K) -> bool {
    let between = Span {
        start: cx.token_span(dot_at).end,
        end: cx.token_span(name_at).start,
    };
    is_element_keyword(kind) && cx.text_of(between).contains('\n')
}

/// The suffixes [`postfix_chain`] tries after a primary.
struct Suffixes<'s> {
    index: B<'s, (Expr, Span)>,
    call: B<'s, (Vec<Expr>, Span)>,
}

/// `.name`, `[index]` and `(args)` after `expr`, as many as follow; only paths can be called
/// (LF0019).
fn postfix_chain<'s>(
    cx: &'s Cx<'s>,
    inp: &mut Inp<'s, '_>,
    parts: &Suffixes<'s>,
    mut expr: Expr,
) -> Result<Expr, PError> {
    loop {
        let at = index(inp);
        match kind_at(cx, at) {
            Some(K::Dot) => {
                inp.skip();
                let name_at = index(inp);
                match kind_at(cx, name_at) {
                    // A half-typed `result.` at the end of a line leaves the next line's
                    // element (`parameterType {`, `port …`) to the body, not a member name.
                    Some(kind)
                        if kind.is_word() && !element_on_next_line(cx, at, name_at, kind) =>
                    {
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
                let (index, span) = attempt(inp, &parts.index)?;
                expr = Expr {
                    span: expr.span.cover(span),
                    kind: ExprKind::Index {
                        object: Box::new(expr),
                        index: Box::new(index),
                    },
                };
            }
            Some(K::LParen) => {
                let (args, span) = attempt(inp, &parts.call)?;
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
            _ => return Ok(expr),
        }
    }
}

/// Prefix operators, then a postfix chain; an operand missing after them is reported.
fn prefixed<'s>(
    cx: &'s Cx<'s>,
    inp: &mut Inp<'s, '_>,
    postfix: &B<'s, Expr>,
) -> Result<Expr, PError> {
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
        attempt(inp, postfix)?
    } else {
        match attempt(inp, postfix) {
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
}

/// An error at the start of an operand reads "expected an expression".
pub(super) fn relabel(error: PError, at: usize) -> PError {
    match error {
        PError::Expected { at: error_at, .. } if error_at == at => {
            PError::expected(at, Label::Expression)
        }
        other => other,
    }
}

/// After an entry or field value: `;` (consumed), `}` or the end (fine), another entry (a
/// missing `;`, reported by the caller: `true`), or anything else (left for the closer).
pub(super) fn entry_separator<'s>(cx: &'s Cx<'s>) -> impl Parser<'s, In<'s>, bool, Ex> + Clone {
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

pub(super) fn missing_semicolon(after: Span, what: &str) -> PError {
    PError::custom(
        Diagnostic::new(
            Code::LF0011,
            Span::empty(after.end),
            format!("expected `;` after {what}"),
        )
        .with_fix("insert `;`", Span::empty(after.end), ";"),
    )
}
