//! Token classes, look-ahead and the recovery helpers every rule uses.

use super::*;

pub(super) fn is_name(kind: K) -> bool {
    kind == K::Ident || kind.is_structural_keyword()
}

/// Keywords that start an element (and so end a skipped region).
pub(super) fn is_element_keyword(kind: K) -> bool {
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
pub(super) fn is_state_start(a: Option<K>, b: Option<K>) -> bool {
    match (a, b) {
        (Some(K::Ident), Some(K::LBrace | K::LinkArrow)) => true,
        (Some(kind), Some(K::LinkArrow)) => kind.is_structural_keyword(),
        (Some(K::Port | K::Entry | K::Exit | K::Action | K::Where), Some(K::LBrace)) => true,
        _ => false,
    }
}

pub(super) fn is_element_start(a: Option<K>, b: Option<K>) -> bool {
    is_state_start(a, b) || a.is_some_and(is_element_keyword)
}

pub(super) fn index(inp: &Inp<'_, '_>) -> usize {
    *inp.cursor().inner()
}

pub(super) fn kind_at(cx: &Cx<'_>, at: usize) -> Option<K> {
    cx.kinds.get(at).copied()
}

/// Succeeds without consuming when `test` holds for the next two tokens.
pub(super) fn guard<'s>(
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
pub(super) fn quiet<'s>(cx: &'s Cx<'s>, kind: K) -> impl Parser<'s, In<'s>, Span, Ex> + Clone {
    any()
        .filter(move |k: &K| *k == kind)
        .map_with(move |_, e| cx.span(e.span()))
}

/// A token whose absence is reported as "expected `x`".
pub(super) fn token<'s>(cx: &'s Cx<'s>, kind: K) -> impl Parser<'s, In<'s>, Span, Ex> + Clone {
    just(kind).map_with(move |_, e| cx.span(e.span()))
}

/// Skips one token, or a whole `{ … }` group when it starts one.
pub(super) fn skip_one(cx: &Cx<'_>, inp: &mut Inp<'_, '_>) {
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
pub(super) fn skip_element<'s, O: Clone + 's>(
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
pub(super) enum Close {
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
pub(super) fn closer<'s>(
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
pub(super) fn close_end(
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

pub(super) fn error_expr<'s>(cx: &'s Cx<'s>) -> impl Parser<'s, In<'s>, Expr, Ex> + Clone {
    empty().map_with(move |_, e| Expr {
        kind: ExprKind::Error,
        span: cx.span(e.span()),
    })
}

/// `parser`, or (after emitting its error) an error node in place, consuming nothing.
pub(super) fn or_error<'s>(
    cx: &'s Cx<'s>,
    parser: impl Parser<'s, In<'s>, Expr, Ex> + Clone + 's,
    label: Label,
) -> impl Parser<'s, In<'s>, Expr, Ex> + Clone {
    parser
        .labelled(label)
        .recover_with(via_parser(error_expr(cx)))
}

/// A token that must come next; when it is missing the error is reported and parsing goes on.
pub(super) fn expect<'s>(
    cx: &'s Cx<'s>,
    kind: K,
) -> impl Parser<'s, In<'s>, Option<Span>, Ex> + Clone {
    token(cx, kind)
        .map(Some)
        .recover_with(via_parser(empty().to(None)))
}
