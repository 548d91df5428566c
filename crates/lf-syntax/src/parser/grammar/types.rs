//! Types (spec §3.2).

use super::*;

pub(super) fn type_parser<'s>(cx: &'s Cx<'s>) -> B<'s, Type> {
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
