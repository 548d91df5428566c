//! Semantic tokens (full, range, delta): the highlight classes of `highlight` in LSP's encoding.
//! Deltas compare the previous and the new token arrays (common prefix and suffix → one edit);
//! the cache keeps only the last result of each document.

use crate::convert;
use lf_ide::highlight::TokenClass;
use lf_ide::source::Source;
use lf_syntax::{Encoding, Span};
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

/// The encoded token data (relative positions, LSP's five-integer form) of `source`'s
/// highlights; tokens spanning lines are split per line.
pub fn tokens(source: &Source, encoding: Encoding) -> Vec<SemanticToken> {
    let mut out = Vec::new();
    let mut previous = (0u32, 0u32);
    for highlight in lf_ide::highlight::highlights(source) {
        let modifiers = if highlight.declaration {
            DECLARATION
        } else {
            0
        } | if highlight.builtin {
            DEFAULT_LIBRARY
        } else {
            0
        };
        push_token(
            source,
            encoding,
            highlight.span,
            type_index(highlight.class),
            modifiers,
            &mut previous,
            &mut out,
        );
    }
    out
}

/// The class's index in the legend ([`TYPES`]).
fn type_index(class: TokenClass) -> u32 {
    match class {
        TokenClass::Keyword => KEYWORD,
        TokenClass::Comment => COMMENT,
        TokenClass::String => STRING,
        TokenClass::Number => NUMBER,
        TokenClass::Operator => OPERATOR,
        TokenClass::Type => TYPE,
        TokenClass::Class => CLASS,
        TokenClass::Property => PROPERTY,
        TokenClass::Function => FUNCTION,
        TokenClass::Variable => VARIABLE,
        TokenClass::Namespace => NAMESPACE,
        TokenClass::Macro => MACRO,
    }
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
