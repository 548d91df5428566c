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

/// Binary operators with their precedence (spec §3.4); `<-` is `<` `-` run together (LF0008).
pub(super) fn binary_info(kind: K) -> Option<(BinaryOp, u8)> {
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

/// Precedence climbing over [`binary_info`]. Operands are [`ExprParts::operand`]; an operand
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

pub(super) fn expression<'s>(cx: &'s Cx<'s>, body: B<'s, StateBody>) -> B<'s, Expr> {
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
