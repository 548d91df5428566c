//! Semantic tokens (full): lexical classes from the token stream, refined by the roles of
//! names in the AST (state names, ports, fields, builtins, types).

use crate::convert;
use crate::index::Role;
use crate::source::Source;
use lf_syntax::ast::{self, Element, LinkItem, State, StateKind};
use lf_syntax::{Encoding, Span, TokenKind};
use std::collections::HashMap;
use tower_lsp_server::ls_types::{
    SemanticToken, SemanticTokenModifier, SemanticTokenType, SemanticTokensLegend,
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
            Role::Member { .. } => (PROPERTY, 0),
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
