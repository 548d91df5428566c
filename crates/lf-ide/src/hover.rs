//! Hover texts (Markdown): states, links and barriers with their ports and types, builtins, type
//! declarations and fields.

use crate::resolve::{Resolver, Symbol};
use crate::snapshot::Snapshot;
use crate::source::Source;
use lf_check::model::{self, Occurrence, Resolved, Role};
use lf_check::Ty;
use lf_syntax::ast::{self, State, StateKind, TypeDeclKind};
use lf_syntax::Span;

pub struct HoverText {
    pub markdown: String,
    pub span: Span,
}

/// The hover text of a built-in name (lf-check's table).
pub fn builtin_doc(name: &str) -> Option<&'static str> {
    lf_check::builtins::builtin(name).map(|b| b.doc)
}

pub fn hover(resolver: &Resolver, source: &Source, offset: u32) -> Option<HoverText> {
    let parse = source.parse();
    let Some(occurrence) = source.model().at(offset) else {
        return script_builtin(source, offset);
    };
    let span = occurrence.span;
    let markdown = match &occurrence.role {
        Role::Builtin(name) => builtin_doc(name)?.to_string(),
        Role::TypeKeyword { state, decl } => {
            let state_node = model::state_at(&parse.file, state)?;
            let declared = state_node.type_decl(*decl)?;
            format!(
                "```lf\n{} {}\n```\nof `{}`",
                decl.keyword(),
                display_type(&declared.ty),
                state.join(".")
            )
        }
        Role::Member {
            decl,
            fields,
            scope,
        } => match resolver.symbol(source, occurrence) {
            Some(symbol) => field_hover(resolver, &symbol)?,
            None => format!(
                "`{}.{}` — not declared in the {} of `{}`",
                decl_word(*decl),
                fields.join("."),
                decl.keyword(),
                scope.as_ref().map(|s| s.join(".")).unwrap_or_default()
            ),
        },
        Role::LuaGlobal { name } => lua_global_hover(name),
        Role::LuaLocal { name } => lua_local_hover(resolver, source, occurrence, name)?,
        Role::Service { .. } | Role::ServiceItem { .. } | Role::ServiceField { .. } => {
            crate::services::hover(resolver.snapshot, source, occurrence)?
        }
        Role::ChildResult {
            parent,
            child,
            fields,
        } => child_result_hover(
            resolver,
            source,
            occurrence,
            parent.as_ref()?,
            child,
            fields,
        )?,
        _ => {
            let symbol = resolver.symbol(source, occurrence)?;
            match &symbol {
                Symbol::State { .. } => state_hover(resolver, &symbol)?,
                Symbol::Port { .. } => port_hover(resolver, &symbol)?,
                Symbol::Field { .. } => field_hover(resolver, &symbol)?,
                Symbol::Local { .. } => return None,
                Symbol::External { machine, port } => external_hover(
                    machine,
                    port.as_deref(),
                    resolver.snapshot.library_origin(machine, source),
                ),
            }
        }
    };
    Some(HoverText { markdown, span })
}

/// A standard Lua name (`string.format`), a sandboxed one, or a global the scripts set.
fn lua_global_hover(name: &str) -> String {
    use lf_check::lua::stdlib;
    if let Some(std) = stdlib::std_name(name) {
        return match std.signature {
            Some(signature) => format!("```lua\n{signature}\n```\n{} (Lua 5.3)", std.doc),
            None => format!("`{name}` — {} (Lua 5.3)", std.doc),
        };
    }
    if stdlib::is_sandboxed(name) {
        return format!("`{name}` — not available on the robot: scripts cannot reach the host (Lua 5.3's `{name}` is removed).");
    }
    format!("`{name}` — a global set by this file's scripts")
}

/// A local: what it holds when known, and where it is declared.
fn lua_local_hover(
    resolver: &Resolver,
    source: &Source,
    occurrence: &Occurrence,
    name: &str,
) -> Option<String> {
    let Resolved::Local(model::Def::LuaLocal { decl }) = &occurrence.resolved else {
        return None;
    };
    let holds = source
        .model()
        .script_at(decl.start)
        .and_then(|script| script.locals.iter().find(|l| l.decl == *decl))
        .and_then(|local| local.holds.describe());
    let mut text = format!("```lua\nlocal {name}\n```\n");
    if let Some(holds) = holds {
        text.push_str(&format!("holds `{holds}`; "));
    }
    let _ = resolver;
    text.push_str(&format!(
        "declared at line {}",
        source
            .line_index
            .line_col(&source.text, decl.start, lf_syntax::Encoding::Scalar)
            .line
            + 1
    ));
    Some(text)
}

fn decl_word(decl: TypeDeclKind) -> &'static str {
    match decl {
        TypeDeclKind::Parameter => "parameter",
        TypeDeclKind::Result => "result",
        TypeDeclKind::Variable => "variable",
    }
}

/// `setResult` and the other builtins inside a Lua script.
fn script_builtin(source: &Source, offset: u32) -> Option<HoverText> {
    let token = source
        .parse()
        .tokens
        .iter()
        .find(|t| t.span.touches(offset) && t.kind == lf_syntax::TokenKind::Script)?;
    let text = source.text.get(token.span.range())?;
    let relative = (offset - token.span.start) as usize;
    let is_word = |c: char| c.is_ascii_alphanumeric() || c == '_';
    let start = text[..relative]
        .char_indices()
        .rev()
        .take_while(|(_, c)| is_word(*c))
        .last()
        .map(|(i, _)| i)
        .unwrap_or(relative);
    let end = text[relative..]
        .char_indices()
        .find(|(_, c)| !is_word(*c))
        .map(|(i, _)| relative + i)
        .unwrap_or(text.len());
    let word = &text[start..end];
    let doc = builtin_doc(word)?;
    Some(HoverText {
        markdown: doc.to_string(),
        span: Span::new(
            token.span.start + start as u32,
            token.span.start + end as u32,
        ),
    })
}

/// A declared type as hovers show it: lf-check's [`Ty`] in `.lf` syntax on one line (the same
/// text for workspace and library machines).
pub fn display_type(ty: &ast::Type) -> String {
    Ty::from_ast(ty).display()
}

/// A Markdown link to line `offset` of `source`, labelled with its workspace-relative path and
/// line (`[b/sources/x.lf:3](file:///…/x.lf#L3)`); the plain-text rendering keeps the label.
fn location_note(snapshot: &Snapshot, source: &Source, offset: u32) -> String {
    let line = source
        .line_index
        .line_col(&source.text, offset, lf_syntax::Encoding::Utf8)
        .line
        + 1;
    let label = match &source.path {
        Some(path) => snapshot.relative_path(path),
        None => source.key.clone(),
    };
    format!("[{label}:{line}]({}#L{line})", source.key)
}

/// Where the root state of `source` is named (its first line when it has none).
fn root_offset(source: &Source) -> u32 {
    source
        .parse()
        .file
        .root
        .as_ref()
        .map(|root| root.name.span.start)
        .unwrap_or(0)
}

fn state_hover(resolver: &Resolver, symbol: &Symbol) -> Option<String> {
    let Symbol::State { key, path } = symbol else {
        return None;
    };
    let source = resolver.source(key)?;
    let state = model::state_at(&source.parse().file, path)?;
    Some(describe_state(resolver, source, state, path))
}

pub fn describe_state(
    resolver: &Resolver,
    source: &Source,
    state: &State,
    path: &[String],
) -> String {
    let is_root = path.len() == 1;
    let kind = match &state.kind {
        StateKind::Inline(_) if is_root => "state machine",
        StateKind::Inline(_) => "state",
        StateKind::Link(_) => "link",
        StateKind::Barrier(_) => "barrier",
    };
    let mut out = format!("**{kind}** `{}`", state.name.text);
    if path.len() > 1 {
        out.push_str(&format!(" in `{}`", path[..path.len() - 1].join(".")));
    }
    if state.first.is_some() {
        out.push_str(" — first child");
    }
    out.push('\n');
    match &state.kind {
        StateKind::Inline(body) => {
            let ports: Vec<&ast::Port> = body.ports().collect();
            if !ports.is_empty() {
                out.push_str("\nports:\n");
                for port in ports {
                    out.push_str(&port_line(source, port));
                }
            }
            for decl in body.type_decls() {
                out.push_str(&format!(
                    "\n`{} {}`",
                    decl.kind.keyword(),
                    display_type(&decl.ty)
                ));
            }
            let children: Vec<&str> = body.children().map(|c| c.name.text.as_str()).collect();
            if !children.is_empty() {
                out.push_str(&format!("\n\nchildren: {}", backticked(&children)));
            }
        }
        StateKind::Link(link) => match &link.target {
            ast::LinkTarget::Static(name) => {
                out.push_str(&format!("\nlinks to `{}`", name.text));
                match resolver.linked(source, &name.text) {
                    Some(target) => {
                        out.push_str(&format!(
                            ", defined in {}",
                            location_note(resolver.snapshot, target, root_offset(target))
                        ));
                        if let Some(root) = &target.parse().file.root {
                            let ports = root.ports();
                            if !ports.is_empty() {
                                out.push_str("\n\nports of the machine:\n");
                                for port in ports {
                                    out.push_str(&port_line(target, port));
                                }
                            }
                            for kind in [TypeDeclKind::Parameter, TypeDeclKind::Result] {
                                if let Some(decl) = root.type_decl(kind) {
                                    out.push_str(&format!(
                                        "\n`{} {}`",
                                        kind.keyword(),
                                        display_type(&decl.ty)
                                    ));
                                }
                            }
                        }
                    }
                    None => match resolver.snapshot.library_origin(&name.text, source) {
                        Some(origin) => {
                            out.push_str(&format!(", from the library path: {origin}"))
                        }
                        None => out.push_str(
                            " — not a workspace file: a library machine (compiled JSON on the library path) or not found",
                        ),
                    },
                }
                let connected: Vec<String> = link
                    .body
                    .ports()
                    .map(|p| match &p.target {
                        Some(t) => format!("`{}` → `{}`", p.name.text, t.name.text),
                        None => format!("`{}`", p.name.text),
                    })
                    .collect();
                if !connected.is_empty() {
                    out.push_str(&format!("\n\nconnections: {}", connected.join(", ")));
                }
            }
            ast::LinkTarget::Dynamic(expr) => {
                out.push_str(&format!(
                    "\ndynamic link to `{}`",
                    source.text.get(expr.span.range()).unwrap_or("")
                ));
            }
        },
        StateKind::Barrier(barrier) => {
            let targets: Vec<&str> = barrier
                .targets
                .iter()
                .map(|t| t.name.text.as_str())
                .collect();
            out.push_str(&format!("\nstarts in parallel: {}", backticked(&targets)));
        }
    }
    if let Some(where_clause) = &state.where_clause {
        let text = source
            .text
            .get(where_clause.value.span.range())
            .unwrap_or("");
        if text.len() <= 200 && !text.contains('\n') {
            out.push_str(&format!("\n\n`where {text}`"));
        }
    }
    out
}

fn backticked(names: &[&str]) -> String {
    names
        .iter()
        .map(|n| format!("`{n}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn port_line(source: &Source, port: &ast::Port) -> String {
    let mut line = format!("- `{}`", port.name.text);
    if let Some(condition) = &port.condition {
        let text: Vec<&str> = source
            .text
            .get(condition.span.range())
            .unwrap_or("")
            .split_whitespace()
            .collect();
        let mut text = text.join(" ");
        if text.len() > 120 {
            let mut end = 120;
            while !text.is_char_boundary(end) {
                end -= 1;
            }
            text.truncate(end);
            text.push('…');
        }
        line.push_str(&format!(" when `{text}`"));
    }
    if let Some(target) = &port.target {
        line.push_str(&format!(" → `{}`", target.name.text));
    }
    line.push('\n');
    line
}

fn port_hover(resolver: &Resolver, symbol: &Symbol) -> Option<String> {
    let Symbol::Port { key, state, name } = symbol else {
        return None;
    };
    let source = resolver.source(key)?;
    let state_node = model::state_at(&source.parse().file, state)?;
    let port = state_node
        .ports()
        .into_iter()
        .find(|p| &p.name.text == name)?;
    let mut out = format!("**port** `{name}` of `{}`\n\n", state.join("."));
    out.push_str(&port_line(source, port));
    if state.len() == 1 {
        out.push_str(&format!(
            "\ndefined in {}",
            location_note(resolver.snapshot, source, port.name.span.start)
        ));
    }
    Some(out)
}

fn field_hover(resolver: &Resolver, symbol: &Symbol) -> Option<String> {
    let Symbol::Field {
        state,
        decl,
        fields,
        ..
    } = symbol
    else {
        return None;
    };
    let (owner, file_model) = resolver.model_of(symbol)?;
    let def = model::Def::Field {
        state: state.clone(),
        decl: *decl,
        fields: fields.clone(),
    };
    let declared = file_model.declared(&def)?;
    let ty = file_model.ty(declared)?;
    Some(format!(
        "**field** `{}.{}`\n```lf\n{} {};\n```\nin the {} of `{}` ({})",
        decl_word(*decl),
        fields.join("."),
        ty.display(),
        fields.last()?,
        decl.keyword(),
        state.join("."),
        location_note(resolver.snapshot, owner, declared.span.start)
    ))
}

/// `child("x").result` (its type) and `child("x").result.a.b` (the field's), from the model's
/// resolution and static type of the occurrence.
fn child_result_hover(
    resolver: &Resolver,
    source: &Source,
    occurrence: &Occurrence,
    parent: &[String],
    child: &str,
    fields: &[String],
) -> Option<String> {
    let ty = source.model().ty(occurrence);
    let path = if fields.is_empty() {
        format!("child(\"{child}\").result")
    } else {
        format!("child(\"{child}\").result.{}", fields.join("."))
    };
    let mut child_path = parent.to_vec();
    child_path.push(child.to_string());
    let state = model::state_at(&source.parse().file, &child_path)?;
    // Whose result it is (Markdown), the file it is declared in, whether a resultType exists.
    let (of, owner, declared): (String, Option<&Source>, bool) = match &state.kind {
        StateKind::Inline(_) => (
            format!("`{}`", child_path.join(".")),
            Some(source),
            state.type_decl(TypeDeclKind::Result).is_some(),
        ),
        StateKind::Link(link) => {
            match &link.target {
                ast::LinkTarget::Static(target) => match resolver.linked(source, &target.text) {
                    Some(file) => {
                        let root = file.parse().file.root.as_ref()?;
                        (
                            format!("`{}` (linked by `{child}`)", root.name.text),
                            Some(file.as_ref()),
                            root.type_decl(TypeDeclKind::Result).is_some(),
                        )
                    }
                    None => match resolver.snapshot.library_machine(&target.text, source) {
                        Some(machine) => {
                            return Some(library_result_hover(machine, ty, child, &path, fields))
                        }
                        None => {
                            let origin = match resolver.snapshot.library_origin(&target.text, source) {
                            Some(origin) => format!("from the library path: {origin}"),
                            None => "not a `.lf` file of the workspace (a library machine or not found)"
                                .to_string(),
                        };
                            return Some(format!(
                            "`{path}` — the result of `{}`, {origin}; its type is not shown here",
                            target.text
                        ));
                        }
                    },
                },
                ast::LinkTarget::Dynamic(expr) => (
                    format!(
                        "the interface of `{}` (dynamic link `{child}`)",
                        source.text.get(expr.span.range()).unwrap_or("")
                    ),
                    None,
                    matches!(occurrence.resolved, Resolved::InterfaceResult { .. }) || ty.is_some(),
                ),
            }
        }
        StateKind::Barrier(_) => return None,
    };
    let defined_in = match owner {
        Some(file) if file.key != source.key => {
            format!(
                ", defined in {}",
                location_note(resolver.snapshot, file, root_offset(file))
            )
        }
        _ => String::new(),
    };
    if fields.is_empty() {
        if !declared {
            return Some(format!(
                "**result** of child `{child}`\n```lf\nresultType {{}}\n```\nthe resultType of {of}{defined_in} (no `resultType`: the empty struct)"
            ));
        }
        let shape = ty.map(Ty::display).unwrap_or_else(|| "{}".into());
        return Some(format!(
            "**result** of child `{child}`\n```lf\nresultType {shape}\n```\nthe resultType of {of}{defined_in}"
        ));
    }
    let (Some(ty), Some(last)) = (ty, fields.last()) else {
        return Some(format!(
            "`{path}` — not declared in the resultType of {of}{defined_in}"
        ));
    };
    Some(format!(
        "**field** `{path}`\n```lf\n{} {last};\n```\nin the resultType of {of}{defined_in}",
        ty.display(),
    ))
}

/// `child("x").result…` where x links a library machine: the type from its compiled JSON (the
/// model's type of the use; the machine's own before the file is analysed).
fn library_result_hover(
    machine: &crate::snapshot::LibraryMachine,
    ty: Option<&Ty>,
    child: &str,
    path: &str,
    fields: &[String],
) -> String {
    let of = format!(
        "`{}` (linked by `{child}`), from the library path: `{}` (compiled JSON; no source to go to)",
        machine.name, machine.origin
    );
    let ty = ty.or_else(|| machine.result.field_path(fields));
    let Some(last) = fields.last() else {
        return format!(
            "**result** of child `{child}`\n```lf\nresultType {}\n```\nthe resultType of {of}",
            ty.map(Ty::display)
                .unwrap_or_else(|| machine.result.display())
        );
    };
    match ty {
        Some(ty) => format!(
            "**field** `{path}`\n```lf\n{} {last};\n```\nin the resultType of {of}",
            ty.display()
        ),
        None => format!("`{path}` — not declared in the resultType of {of}"),
    }
}

fn external_hover(machine: &str, port: Option<&str>, origin: Option<String>) -> String {
    let what = match port {
        Some(port) => format!("**port** `{port}` of `{machine}`"),
        None => format!("**state machine** `{machine}`"),
    };
    if let Some(origin) = origin {
        return format!(
            "{what}\n\nfrom the library path: {origin} (compiled JSON; no source to go to)"
        );
    }
    format!(
        "{what}\n\n`{machine}` is not a `.lf` file of the workspace: it comes from the library path (compiled JSON or a `.bundle`), or it is not found"
    )
}
