//! The file's outline: document symbols (the state tree with ports and types), workspace symbols
//! and folding ranges (states, script blocks, type blocks, comment runs).

use crate::convert;
use crate::snapshot::Snapshot;
use crate::source::Source;
use lf_syntax::ast::{self, Element, LinkItem, State, StateKind};
use lf_syntax::{Encoding, Span, TokenKind};
use tower_lsp_server::ls_types::{
    DocumentSymbol, FoldingRange, FoldingRangeKind, Location, OneOf, SymbolKind, WorkspaceSymbol,
};

pub fn state_kind(state: &State, is_root: bool) -> (SymbolKind, &'static str) {
    match &state.kind {
        StateKind::Inline(_) if is_root => (SymbolKind::MODULE, "state machine"),
        StateKind::Inline(_) => (SymbolKind::CLASS, "state"),
        StateKind::Link(_) => (SymbolKind::INTERFACE, "link"),
        StateKind::Barrier(_) => (SymbolKind::EVENT, "barrier"),
    }
}

#[allow(deprecated, clippy::too_many_arguments)]
fn symbol(
    source: &Source,
    encoding: Encoding,
    name: String,
    detail: Option<String>,
    kind: SymbolKind,
    span: Span,
    selection: Span,
    children: Vec<DocumentSymbol>,
) -> DocumentSymbol {
    DocumentSymbol {
        name: if name.is_empty() { "?".into() } else { name },
        detail,
        kind,
        tags: None,
        deprecated: None,
        range: convert::range(source, span, encoding),
        selection_range: convert::range(source, selection, encoding),
        children: (!children.is_empty()).then_some(children),
    }
}

pub fn document_symbols(source: &Source, encoding: Encoding) -> Vec<DocumentSymbol> {
    match &source.parse().file.root {
        Some(root) => vec![state_symbol(source, encoding, root, true)],
        None => Vec::new(),
    }
}

fn state_symbol(
    source: &Source,
    encoding: Encoding,
    state: &State,
    is_root: bool,
) -> DocumentSymbol {
    let (kind, label) = state_kind(state, is_root);
    let mut children = Vec::new();
    let mut detail = label.to_string();
    match &state.kind {
        StateKind::Inline(body) => {
            for element in &body.elements {
                match element {
                    Element::Port(port) => children.push(port_symbol(source, encoding, port)),
                    Element::TypeDecl(decl) => {
                        children.push(symbol(
                            source,
                            encoding,
                            decl.kind.keyword().to_string(),
                            Some(lf_check_display(&decl.ty, source)),
                            SymbolKind::STRUCT,
                            decl.span,
                            decl.keyword,
                            field_symbols(source, encoding, &decl.ty),
                        ));
                    }
                    Element::Child(child) => {
                        children.push(state_symbol(source, encoding, child, false))
                    }
                    _ => {}
                }
            }
        }
        StateKind::Link(link) => {
            if let ast::LinkTarget::Static(name) = &link.target {
                detail = format!("link to {}", name.text);
            }
            for item in &link.body.items {
                if let LinkItem::Port(port) = item {
                    children.push(port_symbol(source, encoding, port));
                }
            }
        }
        StateKind::Barrier(barrier) => {
            let targets: Vec<&str> = barrier
                .targets
                .iter()
                .map(|t| t.name.text.as_str())
                .collect();
            detail = format!("barrier → {}", targets.join(", "));
        }
    }
    if state.first.is_some() {
        detail.push_str(" (first)");
    }
    symbol(
        source,
        encoding,
        state.name.text.clone(),
        Some(detail),
        kind,
        state.span,
        state.name.span,
        children,
    )
}

fn port_symbol(source: &Source, encoding: Encoding, port: &ast::Port) -> DocumentSymbol {
    let detail = port.target.as_ref().map(|t| format!("→ {}", t.name.text));
    symbol(
        source,
        encoding,
        port.name.text.clone(),
        detail,
        SymbolKind::PROPERTY,
        port.span,
        port.name.span,
        Vec::new(),
    )
}

fn field_symbols(source: &Source, encoding: Encoding, ty: &ast::Type) -> Vec<DocumentSymbol> {
    let mut ty = ty;
    while let ast::TypeKind::Array { element, .. } = &ty.kind {
        ty = element;
    }
    let ast::TypeKind::Struct(fields) = &ty.kind else {
        return Vec::new();
    };
    fields
        .iter()
        .map(|field| {
            symbol(
                source,
                encoding,
                field.name.text.clone(),
                Some(field.ty.span.text(&source.text).to_string()),
                SymbolKind::FIELD,
                field.span,
                field.name.span,
                field_symbols(source, encoding, &field.ty),
            )
        })
        .collect()
}

/// The type as the source wrote it, whitespace collapsed.
fn lf_check_display(ty: &ast::Type, source: &Source) -> String {
    let text = source.text.get(ty.span.range()).unwrap_or("");
    let collapsed: Vec<&str> = text.split_whitespace().collect();
    let joined = collapsed.join(" ");
    if joined.len() > 80 {
        let mut end = 80;
        while !joined.is_char_boundary(end) {
            end -= 1;
        }
        format!("{}…", &joined[..end])
    } else {
        joined
    }
}

/// Whether every character of `query` appears in `name` in order, ignoring case.
pub fn fuzzy_match(query: &str, name: &str) -> bool {
    let mut chars = name.chars().flat_map(char::to_lowercase);
    query
        .chars()
        .flat_map(char::to_lowercase)
        .all(|q| chars.any(|c| c == q))
}

pub fn workspace_symbols(
    snapshot: &Snapshot,
    query: &str,
    encoding: Encoding,
) -> Vec<WorkspaceSymbol> {
    const LIMIT: usize = 1000;
    let mut out = Vec::new();
    for source in &snapshot.files {
        let Some(root) = &source.parse().file.root else {
            continue;
        };
        let mut stack = vec![(root, None::<String>, true)];
        while let Some((state, container, is_root)) = stack.pop() {
            if fuzzy_match(query, &state.name.text) {
                let (kind, _) = state_kind(state, is_root);
                out.push(WorkspaceSymbol {
                    name: state.name.text.clone(),
                    kind,
                    tags: None,
                    container_name: container.clone(),
                    location: OneOf::Left(Location::new(
                        crate::uri::of(source),
                        convert::range(source, state.name.span, encoding),
                    )),
                    data: None,
                });
                if out.len() >= LIMIT {
                    return out;
                }
            }
            for child in state.children() {
                stack.push((child, Some(state.name.text.clone()), false));
            }
        }
    }
    out
}

pub fn folding_ranges(source: &Source, encoding: Encoding) -> Vec<FoldingRange> {
    let mut spans: Vec<(Span, Option<FoldingRangeKind>)> = Vec::new();
    let parse = source.parse();
    if let Some(root) = &parse.file.root {
        fold_state(root, &mut spans);
    }
    // Script blocks and runs of comment lines, from the token stream.
    let mut comment_run: Option<(Span, u32)> = None;
    for token in &parse.tokens {
        match token.kind {
            TokenKind::Script | TokenKind::Error(lf_syntax::token::LexError::UnclosedScript) => {
                spans.push((token.span, None))
            }
            TokenKind::Comment => {
                let line = source
                    .line_index
                    .line_col(&source.text, token.span.start, Encoding::Utf8)
                    .line;
                comment_run = match comment_run {
                    Some((run, last)) if last + 1 == line => Some((run.cover(token.span), line)),
                    Some((run, _)) => {
                        spans.push((run, Some(FoldingRangeKind::Comment)));
                        Some((token.span, line))
                    }
                    None => Some((token.span, line)),
                };
            }
            _ => {}
        }
    }
    if let Some((run, _)) = comment_run {
        spans.push((run, Some(FoldingRangeKind::Comment)));
    }
    let mut out: Vec<FoldingRange> = spans
        .into_iter()
        .filter_map(|(span, kind)| {
            let start = source
                .line_index
                .line_col(&source.text, span.start, encoding);
            let end = source.line_index.line_col(&source.text, span.end, encoding);
            (end.line > start.line).then_some(FoldingRange {
                start_line: start.line,
                start_character: None,
                end_line: end.line,
                end_character: None,
                kind,
                collapsed_text: None,
            })
        })
        .collect();
    out.sort_by_key(|r| (r.start_line, r.end_line));
    out.dedup_by_key(|r| (r.start_line, r.end_line));
    out
}

fn fold_state(state: &State, out: &mut Vec<(Span, Option<FoldingRangeKind>)>) {
    match &state.kind {
        StateKind::Inline(body) => {
            out.push((state.span, Some(FoldingRangeKind::Region)));
            for element in &body.elements {
                match element {
                    Element::TypeDecl(decl) => out.push((decl.span, None)),
                    Element::ClientData(data) => out.push((data.span, None)),
                    Element::Child(child) => fold_state(child, out),
                    _ => {}
                }
            }
        }
        StateKind::Link(link) => out.push((
            link.body.span.cover(state.name.span),
            Some(FoldingRangeKind::Region),
        )),
        StateKind::Barrier(barrier) => out.push((
            barrier.body.cover(state.name.span),
            Some(FoldingRangeKind::Region),
        )),
    }
    if let Some(where_clause) = &state.where_clause {
        out.push((where_clause.span, None));
    }
}
