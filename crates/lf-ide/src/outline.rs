//! The file's outline: document symbols (the state tree with ports and types), workspace symbols
//! and folding ranges (states, script blocks, type blocks, comment runs).

use crate::snapshot::Snapshot;
use crate::source::Source;
use lf_syntax::ast::{self, Element, LinkItem, State, StateKind};
use lf_syntax::visit::{self, Visitor};
use lf_syntax::{Encoding, Span, TokenKind};
use std::sync::Arc;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SymbolKind {
    /// The root: the state machine.
    Machine,
    State,
    Link,
    Barrier,
    Port,
    TypeDecl,
    Field,
}

/// One entry of a file's outline: byte spans of the whole element and of its name.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DocumentSymbol {
    pub name: String,
    pub detail: Option<String>,
    pub kind: SymbolKind,
    pub span: Span,
    pub selection: Span,
    pub children: Vec<DocumentSymbol>,
}

/// A state anywhere in the workspace whose name matches a query.
pub struct WorkspaceSymbol {
    pub name: String,
    pub kind: SymbolKind,
    /// The parent state's name.
    pub container: Option<String>,
    pub file: Arc<Source>,
    pub span: Span,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FoldKind {
    Region,
    Comment,
}

/// A foldable range of lines (0-based, `end_line` included).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Fold {
    pub start_line: u32,
    pub end_line: u32,
    pub kind: Option<FoldKind>,
}

pub fn state_kind(state: &State, is_root: bool) -> (SymbolKind, &'static str) {
    match &state.kind {
        StateKind::Inline(_) if is_root => (SymbolKind::Machine, "state machine"),
        StateKind::Inline(_) => (SymbolKind::State, "state"),
        StateKind::Link(_) => (SymbolKind::Link, "link"),
        StateKind::Barrier(_) => (SymbolKind::Barrier, "barrier"),
    }
}

fn symbol(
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
        span,
        selection,
        children,
    }
}

pub fn document_symbols(source: &Source) -> Vec<DocumentSymbol> {
    match &source.parse().file.root {
        Some(root) => vec![state_symbol(source, root, true)],
        None => Vec::new(),
    }
}

fn state_symbol(source: &Source, state: &State, is_root: bool) -> DocumentSymbol {
    let (kind, label) = state_kind(state, is_root);
    let mut children = Vec::new();
    let mut detail = label.to_string();
    match &state.kind {
        StateKind::Inline(body) => {
            for element in &body.elements {
                match element {
                    Element::Port(port) => children.push(port_symbol(port)),
                    Element::TypeDecl(decl) => {
                        children.push(symbol(
                            decl.kind.keyword().to_string(),
                            Some(lf_check_display(&decl.ty, source)),
                            SymbolKind::TypeDecl,
                            decl.span,
                            decl.keyword,
                            field_symbols(source, &decl.ty),
                        ));
                    }
                    Element::Child(child) => children.push(state_symbol(source, child, false)),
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
                    children.push(port_symbol(port));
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
        state.name.text.clone(),
        Some(detail),
        kind,
        state.span,
        state.name.span,
        children,
    )
}

fn port_symbol(port: &ast::Port) -> DocumentSymbol {
    let detail = port.target.as_ref().map(|t| format!("→ {}", t.name.text));
    symbol(
        port.name.text.clone(),
        detail,
        SymbolKind::Port,
        port.span,
        port.name.span,
        Vec::new(),
    )
}

fn field_symbols(source: &Source, ty: &ast::Type) -> Vec<DocumentSymbol> {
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
                field.name.text.clone(),
                Some(field.ty.span.text(&source.text).to_string()),
                SymbolKind::Field,
                field.span,
                field.name.span,
                field_symbols(source, &field.ty),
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

pub fn workspace_symbols(snapshot: &Snapshot, query: &str) -> Vec<WorkspaceSymbol> {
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
                    container: container.clone(),
                    file: source.clone(),
                    span: state.name.span,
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

pub fn folding_ranges(source: &Source) -> Vec<Fold> {
    let mut spans: Vec<(Span, Option<FoldKind>)> = Vec::new();
    let parse = source.parse();
    Folds(&mut spans).visit_file(&parse.file);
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
                        spans.push((run, Some(FoldKind::Comment)));
                        Some((token.span, line))
                    }
                    None => Some((token.span, line)),
                };
            }
            _ => {}
        }
    }
    if let Some((run, _)) = comment_run {
        spans.push((run, Some(FoldKind::Comment)));
    }
    let line = |offset: u32| {
        source
            .line_index
            .line_col(&source.text, offset, Encoding::Utf8)
            .line
    };
    let mut out: Vec<Fold> = spans
        .into_iter()
        .filter_map(|(span, kind)| {
            let (start_line, end_line) = (line(span.start), line(span.end));
            (end_line > start_line).then_some(Fold {
                start_line,
                end_line,
                kind,
            })
        })
        .collect();
    out.sort_by_key(|r| (r.start_line, r.end_line));
    out.dedup_by_key(|r| (r.start_line, r.end_line));
    out
}

/// The foldable regions of the tree: every state, and in inline states their type
/// declarations, clientData blocks and `where` clauses.
struct Folds<'o>(&'o mut Vec<(Span, Option<FoldKind>)>);

impl<'a> Visitor<'a> for Folds<'_> {
    fn visit_state(&mut self, state: &'a State) {
        let region = match &state.kind {
            StateKind::Inline(_) => state.span,
            StateKind::Link(link) => link.body.span.cover(state.name.span),
            StateKind::Barrier(barrier) => barrier.body.cover(state.name.span),
        };
        self.0.push((region, Some(FoldKind::Region)));
        visit::walk_state(self, state);
    }
    fn visit_type_decl(&mut self, decl: &'a ast::TypeDecl) {
        self.0.push((decl.span, None));
    }
    fn visit_client_data(&mut self, data: &'a ast::ClientData) {
        self.0.push((data.span, None));
    }
    fn visit_where(&mut self, clause: &'a ast::Where) {
        self.0.push((clause.span, None));
    }
    // A link folds as a whole; values hold no regions of their own.
    fn visit_link(&mut self, _: &'a ast::Link) {}
    fn visit_expr(&mut self, _: &'a ast::Expr) {}
}
