//! Fragments: one expression or one type alone, as the debugger's evaluate and RaceCom
//! descriptors give them, parsed by the same rules as in a file (nothing is wrapped in a fake
//! state). Text after the fragment is one LF0010.

use super::*;

/// Reports and skips whatever follows a complete fragment.
fn rest<'s>(cx: &'s Cx<'s>, what: &'static str) -> impl Parser<'s, In<'s>, (), Ex> + Clone {
    custom(move |inp: &mut Inp<'s, '_>| {
        let at = index(inp);
        if kind_at(cx, at).is_none() {
            return Ok(());
        }
        inp.emit(PError::custom(Diagnostic::new(
            Code::LF0010,
            cx.token_span(at),
            format!("expected the end of the {what}, found {}", cx.found(at)),
        )));
        while kind_at(cx, index(inp)).is_some() {
            skip_one(cx, inp);
        }
        Ok(())
    })
}

pub(crate) fn expression_fragment<'s>(cx: &'s Cx<'s>) -> B<'s, Option<Expr>> {
    let rules = rules(cx);
    rules
        .expression
        .clone()
        .then_ignore(rest(cx, "expression"))
        .then_ignore(end())
        // The fragment parser owns the element rule, which the expression reaches weakly.
        .map(move |expr| {
            let _owner = &rules.element;
            Some(expr)
        })
        .boxed()
}

pub(crate) fn type_fragment<'s>(cx: &'s Cx<'s>) -> B<'s, Option<Type>> {
    type_parser(cx)
        .then_ignore(rest(cx, "type"))
        .then_ignore(end())
        .map(Some)
        .boxed()
}
