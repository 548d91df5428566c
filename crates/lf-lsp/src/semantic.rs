//! Semantic tokens (full, range, delta): lexical classes from the token stream, refined by the
//! roles of names in the AST (state names, ports, fields, builtins, types). Deltas compare the
//! previous and the new token arrays (common prefix and suffix → one edit); the cache keeps only
//! the last result of each document.

use crate::convert;
use crate::index::Role;
use crate::source::Source;
use lf_syntax::ast::{self, Element, LinkItem, State, StateKind};
use lf_syntax::{Encoding, Span, TokenKind};
use std::collections::HashMap;
use std::sync::{Arc, Mutex};
use tower_lsp_server::ls_types::{
    Range, SemanticToken, SemanticTokenModifier, SemanticTokenType, SemanticTokensEdit,
    SemanticTokensLegend,
};

pub const TYPES: &[SemanticTokenType] = &[
    SemanticTokenType::KEYWORD,
    SemanticTokenType::COMMENT,
    SemanticTokenType::STRING,
    SemanticTokenType::NUMBER,
    SemanticTokenType::OPERATOR,
    SemanticTokenType::TYPE,
    SemanticTokenType::CLASS,
    SemanticTokenType::PROPERTY,
    SemanticTokenType::FUNCTION,
    SemanticTokenType::VARIABLE,
    SemanticTokenType::NAMESPACE,
    SemanticTokenType::MACRO,
];

const KEYWORD: u32 = 0;
const COMMENT: u32 = 1;
const STRING: u32 = 2;
const NUMBER: u32 = 3;
const OPERATOR: u32 = 4;
const TYPE: u32 = 5;
const CLASS: u32 = 6;
const PROPERTY: u32 = 7;
const FUNCTION: u32 = 8;
const VARIABLE: u32 = 9;
const NAMESPACE: u32 = 10;
const MACRO: u32 = 11;

pub const MODIFIERS: &[SemanticTokenModifier] = &[
    SemanticTokenModifier::DECLARATION,
    SemanticTokenModifier::DEFAULT_LIBRARY,
];
const DECLARATION: u32 = 1;
const DEFAULT_LIBRARY: u32 = 2;

pub fn legend() -> SemanticTokensLegend {
    SemanticTokensLegend {
        token_types: TYPES.to_vec(),
        token_modifiers: MODIFIERS.to_vec(),
    }
}

/// The encoded token data (relative positions, LSP's five-integer form).
pub fn tokens(source: &Source, encoding: Encoding) -> Vec<SemanticToken> {
    let parse = source.parse();
    let mut words: HashMap<u32, (u32, u32)> = HashMap::new();
    for occurrence in source.index().occurrences.iter().cloned() {
        let class = match occurrence.role {
            Role::StateDecl(_) => (CLASS, DECLARATION),
            Role::StateRef { .. } => (CLASS, 0),
            Role::PortDecl { .. } => (PROPERTY, DECLARATION),
            Role::LinkPort { .. } => (PROPERTY, 0),
            Role::LinkTarget { .. } => (NAMESPACE, 0),
            Role::Member { .. } | Role::ChildResult { .. } => (PROPERTY, 0),
            Role::FieldDecl { .. } => (PROPERTY, DECLARATION),
            Role::TypeKeyword { .. } => continue,
            Role::Builtin(name) => match name {
                "parameter" | "result" | "variable" | "parent" => (VARIABLE, DEFAULT_LIBRARY),
                _ => (FUNCTION, DEFAULT_LIBRARY),
            },
            Role::PortRef { .. } => continue,
        };
        words.insert(occurrence.span.start, class);
    }
    if let Some(root) = &parse.file.root {
        collect_types_and_keys(root, &mut words);
    }
    let mut out = Vec::new();
    let mut previous = (0u32, 0u32);
    for token in &parse.tokens {
        let class = match token.kind {
            TokenKind::Whitespace | TokenKind::Bom => continue,
            TokenKind::Comment => Some((COMMENT, 0)),
            TokenKind::String | TokenKind::Error(lf_syntax::token::LexError::UnclosedString) => {
                Some((STRING, 0))
            }
            TokenKind::Script | TokenKind::Error(lf_syntax::token::LexError::UnclosedScript) => {
                Some((MACRO, 0))
            }
            TokenKind::Number => Some((NUMBER, 0)),
            TokenKind::Ident => words.get(&token.span.start).copied(),
            kind if kind.is_structural_keyword() => Some(
                words
                    .get(&token.span.start)
                    .copied()
                    .unwrap_or((KEYWORD, 0)),
            ),
            TokenKind::True
            | TokenKind::False
            | TokenKind::Nil
            | TokenKind::And
            | TokenKind::Or
            | TokenKind::Not => Some((KEYWORD, 0)),
            TokenKind::FirstChild | TokenKind::Arrow | TokenKind::LinkArrow => Some((OPERATOR, 0)),
            _ => None,
        };
        let Some((kind, modifiers)) = class else {
            continue;
        };
        // Tokens spanning lines (scripts, comments never do) are split per line.
        push_token(
            source,
            encoding,
            token.span,
            kind,
            modifiers,
            &mut previous,
            &mut out,
        );
    }
    out
}

fn push_token(
    source: &Source,
    encoding: Encoding,
    span: Span,
    kind: u32,
    modifiers: u32,
    previous: &mut (u32, u32),
    out: &mut Vec<SemanticToken>,
) {
    let start = source
        .line_index
        .line_col(&source.text, span.start, encoding);
    let end = source.line_index.line_col(&source.text, span.end, encoding);
    for line in start.line..=end.line {
        let from = if line == start.line { start.column } else { 0 };
        let to = if line == end.line {
            end.column
        } else {
            let line_span = source.line_index.line_span(line, &source.text);
            convert::position(source, line_span.end, encoding).character
        };
        if to <= from {
            continue;
        }
        let delta_line = line - previous.0;
        let delta_start = if delta_line == 0 {
            from - previous.1
        } else {
            from
        };
        out.push(SemanticToken {
            delta_line,
            delta_start,
            length: to - from,
            token_type: kind,
            token_modifiers_bitset: modifiers,
        });
        *previous = (line, from);
    }
}

/// Type words in type positions and clientData keys / struct literal field names.
fn collect_types_and_keys(state: &State, words: &mut HashMap<u32, (u32, u32)>) {
    fn ty(t: &ast::Type, words: &mut HashMap<u32, (u32, u32)>) {
        match &t.kind {
            ast::TypeKind::Base(_) => {
                words.insert(t.span.start, (TYPE, DEFAULT_LIBRARY));
            }
            ast::TypeKind::Array { element, .. } => ty(element, words),
            ast::TypeKind::Struct(fields) => {
                for field in fields {
                    ty(&field.ty, words);
                }
            }
            ast::TypeKind::Interface(members) => {
                for member in members {
                    match member {
                        ast::Member::Port(name) => {
                            words.insert(name.span.start, (PROPERTY, DECLARATION));
                        }
                        ast::Member::TypeDecl(decl) => ty(&decl.ty, words),
                    }
                }
            }
            ast::TypeKind::Error => {}
        }
    }
    fn expr(e: &ast::Expr, words: &mut HashMap<u32, (u32, u32)>) {
        match &e.kind {
            ast::ExprKind::Struct(fields) => {
                for field in fields {
                    words.entry(field.name.span.start).or_insert((PROPERTY, 0));
                    expr(&field.value, words);
                }
            }
            ast::ExprKind::Array(items) => items.iter().for_each(|i| expr(i, words)),
            ast::ExprKind::Member { object, name } => {
                words.entry(name.span.start).or_insert((PROPERTY, 0));
                expr(object, words);
            }
            ast::ExprKind::Call { callee, args } => {
                expr(callee, words);
                args.iter().for_each(|a| expr(a, words));
            }
            ast::ExprKind::Index { object, index } => {
                expr(object, words);
                expr(index, words);
            }
            ast::ExprKind::Unary { operand, .. } => expr(operand, words),
            ast::ExprKind::Binary { lhs, rhs, .. } => {
                expr(lhs, words);
                expr(rhs, words);
            }
            ast::ExprKind::Paren(inner) => expr(inner, words),
            _ => {}
        }
    }
    fn client_data(data: &ast::ClientData, words: &mut HashMap<u32, (u32, u32)>) {
        for entry in &data.entries {
            words.insert(entry.key.span.start, (PROPERTY, 0));
            expr(&entry.value, words);
        }
    }
    match &state.kind {
        StateKind::Inline(body) => {
            for element in &body.elements {
                match element {
                    Element::TypeDecl(decl) => ty(&decl.ty, words),
                    Element::ClientData(data) => client_data(data, words),
                    Element::Port(port) => {
                        if let Some(c) = &port.condition {
                            expr(c, words)
                        }
                    }
                    Element::Action(action) => {
                        if let Some(c) = &action.condition {
                            expr(c, words)
                        }
                    }
                    Element::Child(child) => collect_types_and_keys(child, words),
                    _ => {}
                }
            }
        }
        StateKind::Link(link) => {
            for item in &link.body.items {
                if let LinkItem::ClientData(data) = item {
                    client_data(data, words);
                }
            }
            if let ast::LinkTarget::Dynamic(e) = &link.target {
                expr(e, words);
            }
        }
        StateKind::Barrier(_) => {}
    }
    if let Some(where_clause) = &state.where_clause {
        expr(&where_clause.value, words);
    }
}

/// The tokens of `tokens` (a full result) that intersect `range`, re-encoded relative to each
/// other (the first relative to the document start, as LSP wants).
pub fn in_range(tokens: &[SemanticToken], range: Range) -> Vec<SemanticToken> {
    let start = (range.start.line, range.start.character);
    let end = (range.end.line, range.end.character);
    let mut out = Vec::new();
    let mut position = (0u32, 0u32);
    let mut previous = (0u32, 0u32);
    for token in tokens {
        position = if token.delta_line == 0 {
            (position.0, position.1 + token.delta_start)
        } else {
            (position.0 + token.delta_line, token.delta_start)
        };
        if position >= end {
            break;
        }
        let token_end = (position.0, position.1 + token.length);
        if token_end <= start {
            continue;
        }
        let delta_line = position.0 - previous.0;
        out.push(SemanticToken {
            delta_line,
            delta_start: if delta_line == 0 {
                position.1 - previous.1
            } else {
                position.1
            },
            ..*token
        });
        previous = position;
    }
    out
}

/// The edits that turn `old` into `new`: none if equal, else one edit replacing everything
/// between their common prefix and common suffix. `start` and `deleteCount` count integers of
/// the flat array (five per token), as LSP defines them.
pub fn delta(old: &[SemanticToken], new: &[SemanticToken]) -> Vec<SemanticTokensEdit> {
    let prefix = old.iter().zip(new).take_while(|(a, b)| a == b).count();
    let rest_old = &old[prefix..];
    let rest_new = &new[prefix..];
    let suffix = rest_old
        .iter()
        .rev()
        .zip(rest_new.iter().rev())
        .take_while(|(a, b)| a == b)
        .count();
    let deleted = rest_old.len() - suffix;
    let inserted = &rest_new[..rest_new.len() - suffix];
    if deleted == 0 && inserted.is_empty() {
        return Vec::new();
    }
    vec![SemanticTokensEdit {
        start: (prefix * 5) as u32,
        delete_count: (deleted * 5) as u32,
        data: (!inserted.is_empty()).then(|| inserted.to_vec()),
    }]
}

/// How many documents keep a previous result; beyond it the least recently computed is dropped.
const CACHED_DOCUMENTS: usize = 256;

/// The last full result of each document, by URI, for `semanticTokens/full/delta`.
#[derive(Default)]
pub struct Cache {
    inner: Mutex<CacheInner>,
}

#[derive(Default)]
struct CacheInner {
    next: u64,
    /// URI → (result id number, tokens).
    last: HashMap<String, (u64, Arc<Vec<SemanticToken>>)>,
}

impl Cache {
    fn lock(&self) -> std::sync::MutexGuard<'_, CacheInner> {
        // Every update is a single insert or remove: a poisoned lock still holds whole entries.
        self.inner
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
    }

    /// Records `tokens` as the document's latest result (replacing the previous one) and
    /// returns its result id.
    pub fn store(&self, uri: &str, tokens: Vec<SemanticToken>) -> String {
        let mut inner = self.lock();
        inner.next += 1;
        let id = inner.next;
        inner.last.insert(uri.to_string(), (id, Arc::new(tokens)));
        if inner.last.len() > CACHED_DOCUMENTS {
            let oldest = inner
                .last
                .iter()
                .min_by_key(|(_, (id, _))| *id)
                .map(|(uri, _)| uri.clone());
            if let Some(oldest) = oldest {
                inner.last.remove(&oldest);
            }
        }
        id.to_string()
    }

    /// The document's latest result if its id is `result_id`.
    pub fn previous(&self, uri: &str, result_id: &str) -> Option<Arc<Vec<SemanticToken>>> {
        let inner = self.lock();
        let (id, tokens) = inner.last.get(uri)?;
        (id.to_string() == result_id).then(|| tokens.clone())
    }

    /// How many documents have a cached result.
    pub fn len(&self) -> usize {
        self.lock().last.len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tower_lsp_server::ls_types::Position;

    fn token(delta_line: u32, delta_start: u32, length: u32, kind: u32) -> SemanticToken {
        SemanticToken {
            delta_line,
            delta_start,
            length,
            token_type: kind,
            token_modifiers_bitset: 0,
        }
    }

    fn apply(old: &[SemanticToken], edits: &[SemanticTokensEdit]) -> Vec<SemanticToken> {
        let mut out = old.to_vec();
        for edit in edits.iter().rev() {
            let start = edit.start as usize / 5;
            let end = start + edit.delete_count as usize / 5;
            out.splice(start..end, edit.data.clone().unwrap_or_default());
        }
        out
    }

    #[test]
    fn delta_replaces_the_middle_and_applies_back() {
        let old = vec![token(0, 0, 3, 0), token(1, 2, 4, 1), token(0, 5, 1, 2)];
        let new = vec![token(0, 0, 3, 0), token(1, 2, 6, 1), token(0, 7, 1, 2)];
        let edits = delta(&old, &new);
        assert_eq!(edits.len(), 1);
        assert_eq!(edits[0].start, 5);
        assert_eq!(edits[0].delete_count, 10);
        assert_eq!(apply(&old, &edits), new);
        assert!(delta(&new, &new).is_empty());
        // Pure insertion and pure deletion.
        let shorter = vec![token(0, 0, 3, 0)];
        assert_eq!(apply(&old, &delta(&old, &shorter)), shorter);
        assert_eq!(apply(&shorter, &delta(&shorter, &old)), old);
        assert_eq!(apply(&[], &delta(&[], &old)), old);
    }

    #[test]
    fn range_keeps_intersecting_tokens_relative_to_each_other() {
        // Absolute: (0,0,3) (1,2,4) (1,7,1) (3,0,2)
        let tokens = vec![
            token(0, 0, 3, 0),
            token(1, 2, 4, 1),
            token(0, 5, 1, 2),
            token(2, 0, 2, 3),
        ];
        let r = Range::new(Position::new(1, 4), Position::new(3, 0));
        assert_eq!(
            in_range(&tokens, r),
            vec![token(1, 2, 4, 1), token(0, 5, 1, 2)]
        );
    }

    #[test]
    fn cache_keeps_one_result_per_document() {
        let cache = Cache::default();
        let first = cache.store("a", vec![token(0, 0, 1, 0)]);
        assert!(cache.previous("a", &first).is_some());
        let second = cache.store("a", vec![]);
        assert!(cache.previous("a", &first).is_none());
        assert!(cache.previous("a", &second).is_some());
        assert!(cache.previous("b", &second).is_none());
        for i in 0..CACHED_DOCUMENTS + 10 {
            cache.store(&format!("doc{i}"), vec![]);
        }
        assert_eq!(cache.len(), CACHED_DOCUMENTS);
    }
}
