//! Elements and states (spec §3.1, §3.3).

use super::*;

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

/// The rules the file level needs: what follows a state's name, and a `where` clause.
pub(super) struct Rules<'s> {
    /// `{ … }` or `<- target { … }` (barriers are children only).
    pub state_kind: B<'s, StateKind>,
    pub where_clause: B<'s, Where>,
    /// An expression (for fragments: the debugger's evaluate).
    pub expression: B<'s, Expr>,
    /// The element rule itself: the rules above reach it through weak references, so whoever
    /// parses with them must keep it (the file parser does).
    pub element: ElementRule<'s>,
}

type ElementRule<'s> = Recursive<chumsky::recursive::Direct<'s, 's, In<'s>, Option<Element>, Ex>>;

/// Builds the mutually recursive element rules: an element may hold a child state, whose body
/// holds elements, and an expression may hold an anonymous state's body.
///
/// Built with `recursive`, whose inner references to the rule are weak. `Recursive::declare`
/// made them strong: the rules referred to themselves in a cycle that no drop could free, and
/// every parse leaked its grammar (~4 KB; 7.9 MB over the 2,000 parses of a 1,000-file check,
/// and a little more on every edit in the language server).
pub(super) fn rules<'s>(cx: &'s Cx<'s>) -> Rules<'s> {
    let mut exported = None;
    let element: ElementRule<'s> = recursive(|element| {
        let body = state_body(cx, element.clone());
        let expr = expression(cx, body.clone());
        let exported_expr = expr.clone();
        let where_clause = where_clause(cx, expr.clone());
        let target = target(cx);
        let client_data = client_data(cx, expr.clone());
        let link_body = link_body(
            cx,
            element.clone(),
            client_data.clone(),
            expr.clone(),
            target.clone(),
        );
        let state_kind = state_kind(cx, body, link_target(cx, expr.clone()), link_body);
        let child = choice((
            named_state(cx, state_kind.clone(), where_clause.clone()),
            barrier(cx, target.clone(), where_clause.clone()),
        ))
        .boxed();

        // Most frequent first; the first token decides, so order only matters for speed.
        let element_core = choice((
            port(cx, expr.clone(), target).map(Element::Port),
            action(cx, expr).map(Element::Action),
            child.map(Element::Child),
            type_decl(cx, type_parser(cx)).map(Element::TypeDecl),
            script_element(cx, K::Entry).map(Element::Entry),
            script_element(cx, K::Exit).map(Element::Exit),
            client_data.map(Element::ClientData),
        ))
        .boxed();
        exported = Some((state_kind.clone(), where_clause.clone(), exported_expr));
        choice((
            first_marked(cx, element_core.clone()),
            element_core.map(Some),
        ))
        .labelled(Label::Element)
        .recover_with(via_parser(skip_element(cx, None)))
    });
    // `recursive` calls the closure before it returns, so `exported` is always set.
    let (state_kind, where_clause, expression) = match exported {
        Some(rules) => rules,
        None => unreachable!("recursive() runs its closure at once"),
    };
    Rules {
        state_kind,
        where_clause,
        expression,
        element,
    }
}

/// `{ element… }` of an inline state.
fn state_body<'s>(cx: &'s Cx<'s>, element: ElementRule<'s>) -> B<'s, StateBody> {
    token(cx, K::LBrace)
        .then(element.repeated().collect::<Vec<_>>())
        .then(closer(cx, K::RBrace, "an element or `}`"))
        .validate(move |((open, elements), close), _, emitter| {
            let end = close_end(cx, open, close, emitter);
            StateBody {
                elements: elements.into_iter().flatten().collect(),
                span: Span::new(open.start, end),
            }
        })
        .boxed()
}

/// `port name condition [-> target]`: a condition is required in a state (LF0015).
fn port<'s>(
    cx: &'s Cx<'s>,
    expr: B<'s, Expr>,
    target: B<'s, Option<Target>>,
) -> impl Parser<'s, In<'s>, Port, Ex> + Clone {
    let condition_absent = guard(cx, |a, b| {
        a.is_none() || a == Some(K::Arrow) || a == Some(K::RBrace) || is_element_start(a, b)
    });
    quiet(cx, K::Port)
        .then(name(cx, Label::PortName))
        .then(
            choice((expr.map(Some), condition_absent.to(None)))
                .labelled(Label::PortCondition),
        )
        .then(target.or_not().map(Option::flatten))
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
            port_node(keyword, name, condition, target)
        })
}

/// A port from its parts; it ends at its target, else its condition, else its name.
fn port_node(keyword: Span, name: Name, condition: Option<Expr>, target: Option<Target>) -> Port {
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
}

/// `entry …` or `exit …` (`kind` is the keyword).
fn script_element<'s>(
    cx: &'s Cx<'s>,
    kind: K,
) -> impl Parser<'s, In<'s>, ScriptElement, Ex> + Clone {
    quiet(cx, kind)
        .then(script_element_value(cx))
        .map(|(keyword, script)| ScriptElement {
            keyword,
            span: keyword.cover(script.span),
            script,
        })
}

/// `action condition @{ … }@`; a script right after `action` is LF0016.
fn action<'s>(cx: &'s Cx<'s>, expr: B<'s, Expr>) -> impl Parser<'s, In<'s>, Action, Ex> + Clone {
    quiet(cx, K::Action)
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
            expr.labelled(Label::ActionCondition)
                .then(script_block(cx))
                .map(|(condition, script)| (Some(condition), script)),
        )))
        .map(|(keyword, (condition, script))| Action {
            keyword,
            span: keyword.cover(script.span),
            condition,
            script,
        })
}

/// `parameterType T`, `resultType T`, `variableType T`.
fn type_decl<'s>(cx: &'s Cx<'s>, ty: B<'s, Type>) -> impl Parser<'s, In<'s>, TypeDecl, Ex> + Clone {
    any()
        .try_map(|kind: K, span: SimpleSpan| match kind {
            K::ParameterType => Ok(TypeDeclKind::Parameter),
            K::ResultType => Ok(TypeDeclKind::Result),
            K::VariableType => Ok(TypeDeclKind::Variable),
            _ => Err(PError::silent(span.start)),
        })
        .map_with(move |kind, e| (kind, cx.span(e.span())))
        .then(ty)
        .map(|((kind, keyword), ty)| TypeDecl {
            kind,
            keyword,
            span: keyword.cover(ty.span),
            ty,
        })
}

/// A port in a link body: condition-less; a condition written there is kept with LF0017.
fn link_port<'s>(
    cx: &'s Cx<'s>,
    expr: B<'s, Expr>,
    target: B<'s, Option<Target>>,
) -> impl Parser<'s, In<'s>, Port, Ex> + Clone {
    quiet(cx, K::Port)
        .then(name(cx, Label::PortName))
        .then(expr.or_not())
        .then(target.or_not().map(Option::flatten))
        .validate(|(((keyword, name), condition), target), _, emitter| {
            if let Some(condition) = &condition {
                emitter.emit(PError::custom(Diagnostic::new(
                    Code::LF0017,
                    condition.span,
                    "a port condition is not allowed in a link body",
                ).with_help("a link's ports are the linked machine's; connect them with `port name -> sibling`")));
            }
            port_node(keyword, name, condition, target)
        })
}

/// Link bodies: condition-less ports and clientData; any other element is parsed for recovery
/// and reported as LF0017.
fn link_body<'s>(
    cx: &'s Cx<'s>,
    element: ElementRule<'s>,
    client_data: B<'s, ClientData>,
    expr: B<'s, Expr>,
    target: B<'s, Option<Target>>,
) -> B<'s, LinkBody> {
    let misplaced = element.validate(|element, _, emitter| {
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
        link_port(cx, expr, target).map(|port| Some(LinkItem::Port(port))),
        client_data.map(|data| Some(LinkItem::ClientData(data))),
        misplaced,
    ))
    .labelled(Label::LinkItem)
    .recover_with(via_parser(skip_element(cx, None)))
    .boxed();
    token(cx, K::LBrace)
        .then(link_item.repeated().collect::<Vec<_>>())
        .then(closer(cx, K::RBrace, "`port`, `clientData` or `}`"))
        .validate(move |((open, items), close), _, emitter| {
            let end = close_end(cx, open, close, emitter);
            LinkBody {
                items: items.into_iter().flatten().collect(),
                span: Span::new(open.start, end),
            }
        })
        .boxed()
}

/// A static target is a name directly followed by `{`; anything else is dynamic (§3.6).
fn link_target<'s>(cx: &'s Cx<'s>, expr: B<'s, Expr>) -> B<'s, LinkTarget> {
    choice((
        guard(cx, |a, b| a == Some(K::Ident) && b == Some(K::LBrace))
            .ignore_then(any())
            .map_with(move |_, e| LinkTarget::Static(cx.name(e.span()))),
        // `x <- {` lacks its target; the `{` is the body, not an anonymous state.
        guard(cx, |a, _| a != Some(K::LBrace))
            .ignore_then(expr)
            .map(LinkTarget::Dynamic),
    ))
    .labelled(Label::LinkTarget)
    .boxed()
}

/// What follows a state's name: an inline body, or `<- target { … }`.
fn state_kind<'s>(
    cx: &'s Cx<'s>,
    body: B<'s, StateBody>,
    link_target: B<'s, LinkTarget>,
    link_body: B<'s, LinkBody>,
) -> B<'s, StateKind> {
    choice((
        body.map(StateKind::Inline),
        quiet(cx, K::LinkArrow)
            .then(link_target)
            .then(link_body)
            .map(|((arrow, target), body)| {
                StateKind::Link(Link {
                    arrow,
                    target,
                    body,
                })
            }),
    ))
    .boxed()
}

/// `name { … }` or `name <- target { … }`, with an optional `where` clause.
fn named_state<'s>(
    cx: &'s Cx<'s>,
    kind: B<'s, StateKind>,
    where_clause: B<'s, Where>,
) -> impl Parser<'s, In<'s>, State, Ex> + Clone {
    state_name(cx)
        .then(kind)
        .then(where_clause.or_not())
        .map_with(move |((name, kind), where_clause), e| State {
            name,
            first: None,
            kind,
            where_clause,
            span: cx.span(e.span()),
        })
}

/// `barrier name { -> a -> b }`; a `where` after it is parsed and reported (LF0017).
fn barrier<'s>(
    cx: &'s Cx<'s>,
    target: B<'s, Option<Target>>,
    where_clause: B<'s, Where>,
) -> impl Parser<'s, In<'s>, State, Ex> + Clone {
    quiet(cx, K::Barrier)
        .then(state_ref(cx))
        .then(token(cx, K::LBrace))
        .then(target.repeated().collect::<Vec<_>>())
        .then(closer(cx, K::RBrace, "`->` or `}`"))
        .then(where_clause.or_not())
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
        )
}

/// `--> child`: the first-child marker; before anything but a child it is LF0024.
fn first_marked<'s>(
    cx: &'s Cx<'s>,
    element: B<'s, Element>,
) -> impl Parser<'s, In<'s>, Option<Element>, Ex> + Clone {
    let at_close = guard(cx, |a, _| a.is_none() || a == Some(K::RBrace));
    quiet(cx, K::FirstChild)
        .then(choice((element.map(Some), at_close.to(None))))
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
        })
}
