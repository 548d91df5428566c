//! Names, literals and scripts.

use super::*;

/// `IDENT | STRUCT_KW`: port, field and key names.
pub(super) fn name<'s>(cx: &'s Cx<'s>, label: Label) -> impl Parser<'s, In<'s>, Name, Ex> + Clone {
    any()
        .filter(|k: &K| is_name(*k))
        .map_with(move |_, e| cx.name(e.span()))
        .labelled(label)
}

/// A state name where one is referred to (`-> x`, barrier and link names): an IDENT, or a
/// structural keyword reported as LF0018.
pub(super) fn state_ref<'s>(cx: &'s Cx<'s>) -> impl Parser<'s, In<'s>, Name, Ex> + Clone {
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

pub(super) fn keyword_state_name(name: &Name) -> PError {
    PError::custom(Diagnostic::new(
        Code::LF0018,
        name.span,
        format!("keyword `{}` cannot name a state", name.text),
    ))
}

/// The name that starts a state: `IDENT` before `{`/`<-`, or a keyword there (LF0018).
pub(super) fn state_name<'s>(cx: &'s Cx<'s>) -> impl Parser<'s, In<'s>, Name, Ex> + Clone {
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

pub(super) fn script_of(cx: &Cx<'_>, span: Span) -> Script {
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
pub(super) fn script_element_value<'s>(
    cx: &'s Cx<'s>,
) -> impl Parser<'s, In<'s>, Script, Ex> + Clone {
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

pub(super) fn script_block<'s>(cx: &'s Cx<'s>) -> impl Parser<'s, In<'s>, Script, Ex> + Clone {
    any()
        .filter(|k: &K| *k == K::Script)
        .map_with(move |_, e| script_of(cx, cx.span(e.span())))
        .labelled(Label::Script)
}
