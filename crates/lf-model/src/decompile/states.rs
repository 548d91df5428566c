//! The states and elements of the AST decompile builds: bodies in their element groups,
//! ports and their targets, scripts, clientData, children, barriers and links.

use super::*;

impl Builder {
    pub(super) fn where_clause(
        &mut self,
        parameter: &Expr,
        level: usize,
    ) -> Result<Option<ast::Where>, DecompileError> {
        if is_default_parameter(parameter) {
            return Ok(None);
        }
        let start = self.mark();
        let keyword = self.token("where");
        let value = self.block_value(parameter, level)?;
        Ok(Some(ast::Where {
            keyword,
            value,
            span: self.since(start),
        }))
    }

    pub(super) fn inline_state(
        &mut self,
        head: Head<'_>,
        state: &State,
    ) -> Result<ast::State, DecompileError> {
        let start = self.mark();
        let first = self.first_marker(head.first);
        let name = self.name(head.name);
        let body = self.state_body(state, head)?;
        let where_clause = self.where_clause(head.parameter, head.level)?;
        Ok(ast::State {
            name,
            first,
            kind: ast::StateKind::Inline(body),
            where_clause,
            span: self.since(start),
        })
    }

    /// The elements of an inline state, in groups (see the module docs).
    pub(super) fn state_body(
        &mut self,
        state: &State,
        head: Head<'_>,
    ) -> Result<ast::StateBody, DecompileError> {
        let start = self.token("{");
        let level = head.level + 1;
        let mut elements = Vec::new();

        let mut ports: Vec<_> = state.ports.iter().collect();
        ports.sort_by_key(|port| port.priority);
        for connection in head.outgoing {
            let port = connection.port.as_deref().unwrap_or("");
            if !state.ports.iter().any(|p| p.name == port) {
                return Err(DecompileError::DanglingConnection {
                    state: connection.source.clone(),
                    port: port.to_string(),
                });
            }
        }
        for port in ports {
            check(is_name(&port.name), &port.name, "a port name")?;
            let targets: Vec<_> = head
                .outgoing
                .iter()
                .filter(|c| c.port.as_deref() == Some(port.name.as_str()))
                .collect();
            let destination = match targets.as_slice() {
                [] => None,
                [target] => Some(target.destination.as_str()),
                _ => {
                    return Err(DecompileError::Inexpressible(format!(
                        "port `{}` of `{}` connected twice",
                        port.name, targets[0].source
                    )))
                }
            };
            let start = self.mark();
            let keyword = self.token("port");
            let name = self.name(&port.name);
            let condition = self.expr(&port.condition, 0)?;
            let target = self.target(destination)?;
            elements.push(ast::Element::Port(ast::Port {
                name,
                condition: Some(condition),
                target,
                span: self.since(keyword.start.min(start)),
            }));
        }

        self.group_break(!elements.is_empty());
        if let Some(data) = self.client_data(head.client_data, level)? {
            elements.push(ast::Element::ClientData(data));
        }

        self.group_break(!elements.is_empty());
        for (kind, ty) in [
            (ast::TypeDeclKind::Parameter, &state.parameter_type),
            (ast::TypeDeclKind::Result, &state.result_type),
            (ast::TypeDeclKind::Variable, &state.variable_type),
        ] {
            if !ty.is_empty_struct() {
                let keyword = self.token(kind.keyword());
                let ty = self.ty(ty)?;
                elements.push(ast::Element::TypeDecl(ast::TypeDecl {
                    kind,
                    keyword,
                    ty,
                    span: self.since(keyword.start),
                }));
            }
        }

        self.group_break(!elements.is_empty());
        for (keyword, script) in [("entry", &state.entry), ("exit", &state.exit)] {
            let Some(text) = script else { continue };
            let keyword_span = self.token(keyword);
            let script = match script_block(text, true, level, keyword.len() + 1) {
                Some(block) => self.script(&block, ast::ScriptForm::Block),
                None => self.script(&quote(text), ast::ScriptForm::String),
            };
            let element = ast::ScriptElement {
                keyword: keyword_span,
                script,
                span: self.since(keyword_span.start),
            };
            elements.push(if keyword == "entry" {
                ast::Element::Entry(element)
            } else {
                ast::Element::Exit(element)
            });
        }

        self.group_break(!elements.is_empty());
        for action in &state.actions {
            let keyword = self.token("action");
            let condition = self.expr(&action.condition, 0)?;
            let condition_width = lf_syntax::format::flat(&condition, &self.src)
                .chars()
                .count();
            let column = "action ".len() + condition_width + 1;
            let block = script_block(&action.function, false, level, column).ok_or_else(|| {
                DecompileError::Inexpressible("an action script containing `}@`".to_string())
            })?;
            let script = self.script(&block, ast::ScriptForm::Block);
            elements.push(ast::Element::Action(ast::Action {
                keyword,
                condition: Some(condition),
                script,
                span: self.since(keyword.start),
            }));
        }

        self.group_break(!elements.is_empty());
        self.children(state, level, &mut elements)?;
        self.token("}");
        Ok(ast::StateBody {
            elements,
            span: self.since(start.start),
        })
    }

    /// `-> destination`.
    pub(super) fn target(
        &mut self,
        destination: Option<&str>,
    ) -> Result<Option<ast::Target>, DecompileError> {
        let Some(destination) = destination else {
            return Ok(None);
        };
        check(is_ident(destination), destination, "a state name")?;
        Ok(Some(ast::Target {
            arrow: self.token("->"),
            name: self.name(destination),
        }))
    }

    /// A script token (`text` already spelled as a block or a string); `content` is what lies
    /// between its two-byte or one-byte delimiters.
    pub(super) fn script(&mut self, text: &str, form: ast::ScriptForm) -> ast::Script {
        let span = self.token(text);
        let delimiter = if form == ast::ScriptForm::Block { 2 } else { 1 };
        ast::Script {
            span,
            content: Span::new(span.start + delimiter, span.end - delimiter),
            form,
        }
    }

    pub(super) fn client_data(
        &mut self,
        client_data: &ClientData,
        level: usize,
    ) -> Result<Option<ast::ClientData>, DecompileError> {
        if client_data.is_empty() {
            return Ok(None);
        }
        let keyword = self.token("clientData");
        self.token("{");
        let mut entries = Vec::new();
        for (key, value) in client_data.iter() {
            let (key, value, span) = self.keyed(
                key,
                "a clientData key",
                |b, v| b.block_value(v, level + 1),
                value,
            )?;
            entries.push(ast::Entry { key, value, span });
        }
        self.token("}");
        Ok(Some(ast::ClientData {
            keyword,
            entries,
            span: self.since(keyword.start),
        }))
    }

    pub(super) fn children(
        &mut self,
        state: &State,
        level: usize,
        elements: &mut Vec<ast::Element>,
    ) -> Result<(), DecompileError> {
        for connection in &state.connections {
            if !state.children.contains_key(&connection.source) {
                return Err(DecompileError::UnknownSource(connection.source.clone()));
            }
        }
        if let Some(first) = &state.first {
            if !state.children.contains_key(first) {
                return Err(DecompileError::Inexpressible(format!(
                    "first child `{first}`, which does not exist"
                )));
            }
        }
        for name in child_order(state) {
            let Some(child) = state.children.get(name) else {
                continue;
            };
            check(is_ident(name), name, "a state name")?;
            let first = state.first.as_deref() == Some(name);
            let outgoing: Vec<&Connection> = state
                .connections
                .iter()
                .filter(|c| c.source == name)
                .collect();
            let child = match child {
                Child::Barrier { client_data } => {
                    if !client_data.is_empty() {
                        return Err(DecompileError::Inexpressible(format!(
                            "clientData on barrier `{name}`"
                        )));
                    }
                    if outgoing.iter().any(|c| c.port.is_some()) {
                        return Err(DecompileError::Inexpressible(format!(
                            "a port connection from barrier `{name}`"
                        )));
                    }
                    self.barrier(name, first, &outgoing)?
                }
                Child::Machine {
                    parameter,
                    body,
                    client_data,
                } => {
                    if outgoing.iter().any(|c| c.port.is_none()) {
                        let what = match body {
                            Body::State(_) => "state",
                            Body::Link(_) => "link",
                        };
                        return Err(DecompileError::Inexpressible(format!(
                            "a port-less connection from {what} `{name}`"
                        )));
                    }
                    let head = Head {
                        name,
                        first,
                        client_data,
                        parameter,
                        outgoing: &outgoing,
                        level,
                    };
                    match body {
                        Body::State(inner) => self.inline_state(head, inner)?,
                        Body::Link(target) => {
                            check(is_ident(target), target, "a link target")?;
                            self.link(head, target)?
                        }
                    }
                }
            };
            elements.push(ast::Element::Child(child));
        }
        Ok(())
    }

    pub(super) fn barrier(
        &mut self,
        name: &str,
        first: bool,
        outgoing: &[&Connection],
    ) -> Result<ast::State, DecompileError> {
        let start = self.mark();
        let first = self.first_marker(first);
        let keyword = self.token("barrier");
        let name = self.name(name);
        let open = self.token("{");
        let mut targets = Vec::new();
        for connection in outgoing {
            targets.extend(self.target(Some(&connection.destination))?);
        }
        self.token("}");
        Ok(ast::State {
            name,
            first,
            kind: ast::StateKind::Barrier(ast::Barrier {
                keyword,
                targets,
                body: self.since(open.start),
            }),
            where_clause: None,
            span: self.since(start),
        })
    }

    /// `name <- target { port p -> sibling … clientData { … } } where …`.
    pub(super) fn link(
        &mut self,
        head: Head<'_>,
        target: &str,
    ) -> Result<ast::State, DecompileError> {
        let start = self.mark();
        let first = self.first_marker(head.first);
        let name = self.name(head.name);
        let arrow = self.token("<-");
        let target = ast::LinkTarget::Static(self.name(target));
        let open = self.token("{");
        let mut items = Vec::new();
        let mut seen: Vec<&str> = Vec::new();
        for connection in head.outgoing {
            let port = connection.port.as_deref().unwrap_or("");
            check(is_name(port), port, "a port name")?;
            if seen.contains(&port) {
                return Err(DecompileError::Inexpressible(format!(
                    "port `{port}` of `{}` connected twice",
                    head.name
                )));
            }
            seen.push(port);
            let keyword = self.token("port");
            let port_name = self.name(port);
            let target = self.target(Some(&connection.destination))?;
            items.push(ast::LinkItem::Port(ast::Port {
                name: port_name,
                condition: None,
                target,
                span: self.since(keyword.start),
            }));
        }
        self.group_break(!items.is_empty());
        if let Some(data) = self.client_data(head.client_data, head.level + 1)? {
            items.push(ast::LinkItem::ClientData(data));
        }
        self.token("}");
        let body = ast::LinkBody {
            items,
            span: self.since(open.start),
        };
        let where_clause = self.where_clause(head.parameter, head.level)?;
        Ok(ast::State {
            name,
            first,
            kind: ast::StateKind::Link(ast::Link {
                arrow,
                target,
                body,
            }),
            where_clause,
            span: self.since(start),
        })
    }
}
