//! The file (spec §3.1): one root, `require` lines (LF0022), a second root (LF0013).

use super::*;

/// Skips to the next plausible root start (`IDENT {`, `IDENT <-`) or the end, reporting the
/// first skipped token.
pub(super) fn junk<'s>(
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

pub(super) fn is_require(cx: &Cx<'_>, at: usize) -> bool {
    kind_at(cx, at) == Some(K::Ident)
        && cx.text_of(cx.token_span(at)) == "require"
        && !matches!(kind_at(cx, at + 1), Some(K::LBrace | K::LinkArrow))
}

pub(crate) fn file<'s>(cx: &'s Cx<'s>) -> B<'s, Option<State>> {
    let rules = rules(cx);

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

    let root = quiet(cx, K::FirstChild)
        .or_not()
        .then(state_name(cx))
        .then(rules.state_kind.clone())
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
        // The file parser owns the element rule, which everything above reaches weakly.
        .map(move |root| {
            let _owner = &rules.element;
            root
        })
        .boxed()
}
