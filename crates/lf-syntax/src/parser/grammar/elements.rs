//! Elements and states (spec §3.1, §3.3).

use super::*;

pub(super) fn client_data<'s>(cx: &'s Cx<'s>, expr: B<'s, Expr>) -> B<'s, ClientData> {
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

pub(super) fn where_clause<'s>(cx: &'s Cx<'s>, expr: B<'s, Expr>) -> B<'s, Where> {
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
pub(super) fn target<'s>(cx: &'s Cx<'s>) -> B<'s, Option<Target>> {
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
pub(super) fn element_noun(element: &Element) -> &'static str {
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

pub(super) struct Rules<'s> {
    pub element: B<'s, Option<Element>>,
    pub body: B<'s, StateBody>,
    pub expr: B<'s, Expr>,
    pub link_target: B<'s, LinkTarget>,
    pub link_body: B<'s, LinkBody>,
    pub where_clause: B<'s, Where>,
}

pub(super) fn rules<'s>(cx: &'s Cx<'s>) -> Rules<'s> {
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
