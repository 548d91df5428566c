//! Highlighting classes: lexical classes from the token stream, refined by the roles of names
//! in the AST (state names, ports, fields, builtins, types). The language server encodes them
//! as semantic tokens.

use crate::source::Source;
use lf_check::model::Role;
use lf_syntax::ast::{self, Element, LinkItem, State, StateKind};
use lf_syntax::{Span, TokenKind};
use std::collections::HashMap;

/// What a piece of text is, for colouring.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TokenClass {
    Keyword,
    Comment,
    String,
    Number,
    Operator,
    Type,
    /// A state name.
    Class,
    /// Ports, fields, clientData keys, members.
    Property,
    /// Built-in functions (`child`, `service`, `.port`, …).
    Function,
    /// `parameter`, `result`, `variable`, `parent`.
    Variable,
    /// A link target (a machine's name).
    Namespace,
    /// A Lua script block.
    Macro,
}

/// One highlighted span; tokens spanning lines (scripts) are one span.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Highlight {
    pub span: Span,
    pub class: TokenClass,
    /// The name is declared here (a state, port or field name).
    pub declaration: bool,
    /// The name is a built-in (or a base type).
    pub builtin: bool,
}

/// Class, declaration, built-in.
type Classified = (TokenClass, bool, bool);
const PLAIN: bool = false;

/// Every highlighted token of `source`, in text order.
pub fn highlights(source: &Source) -> Vec<Highlight> {
    let parse = source.parse();
    let mut words: HashMap<u32, Classified> = HashMap::new();
    for occurrence in source.model().occurrences().iter() {
        let class = match occurrence.role {
            Role::StateDecl(_) => (TokenClass::Class, true, PLAIN),
            Role::StateRef { .. } => (TokenClass::Class, PLAIN, PLAIN),
            Role::PortDecl { .. } => (TokenClass::Property, true, PLAIN),
            Role::LinkPort { .. } => (TokenClass::Property, PLAIN, PLAIN),
            Role::LinkTarget { .. } => (TokenClass::Namespace, PLAIN, PLAIN),
            Role::Member { .. } | Role::ChildResult { .. } | Role::WhereField { .. } => {
                (TokenClass::Property, PLAIN, PLAIN)
            }
            Role::FieldDecl { .. } => (TokenClass::Property, true, PLAIN),
            Role::TypeKeyword { .. } => continue,
            Role::Builtin(name) => match name {
                "parameter" | "result" | "variable" | "parent" => {
                    (TokenClass::Variable, PLAIN, true)
                }
                _ => (TokenClass::Function, PLAIN, true),
            },
            // Names inside string literals stay strings.
            Role::PortRef { .. } | Role::Service { .. } | Role::ServiceItem { .. } => continue,
            Role::ServiceField { .. } => (TokenClass::Property, PLAIN, PLAIN),
            Role::LuaLocal { .. } => {
                let declared = matches!(
                    occurrence.resolved,
                    lf_check::model::Resolved::Local(lf_check::model::Def::LuaLocal { decl })
                        if decl == occurrence.span
                );
                (TokenClass::Variable, declared, PLAIN)
            }
            Role::LuaGlobal { ref name } => lua_global(name),
        };
        words.insert(occurrence.span.start, class);
    }
    if let Some(root) = &parse.file.root {
        collect_types_and_keys(root, &mut words);
    }
    let mut out = Vec::new();
    for token in &parse.tokens {
        let class = match token.kind {
            TokenKind::Whitespace | TokenKind::Bom => continue,
            TokenKind::Comment => Some((TokenClass::Comment, PLAIN, PLAIN)),
            TokenKind::String | TokenKind::Error(lf_syntax::token::LexError::UnclosedString) => {
                Some((TokenClass::String, PLAIN, PLAIN))
            }
            TokenKind::Script | TokenKind::Error(lf_syntax::token::LexError::UnclosedScript) => {
                if script_tokens(&source.text, token.span, &words, &mut out) {
                    continue;
                }
                Some((TokenClass::Macro, PLAIN, PLAIN))
            }
            TokenKind::Number => Some((TokenClass::Number, PLAIN, PLAIN)),
            TokenKind::Ident => words.get(&token.span.start).copied(),
            kind if kind.is_structural_keyword() => {
                Some(words.get(&token.span.start).copied().unwrap_or((
                    TokenClass::Keyword,
                    PLAIN,
                    PLAIN,
                )))
            }
            TokenKind::True
            | TokenKind::False
            | TokenKind::Nil
            | TokenKind::And
            | TokenKind::Or
            | TokenKind::Not => Some((TokenClass::Keyword, PLAIN, PLAIN)),
            TokenKind::FirstChild | TokenKind::Arrow | TokenKind::LinkArrow => {
                Some((TokenClass::Operator, PLAIN, PLAIN))
            }
            _ => None,
        };
        if let Some((class, declaration, builtin)) = class {
            out.push(Highlight {
                span: token.span,
                class,
                declaration,
                builtin,
            });
        }
    }
    out
}

/// A Lua global: a standard function or library (built-in), or a name the scripts set.
fn lua_global(name: &str) -> Classified {
    use lf_check::lua::stdlib;
    match stdlib::std_name(name) {
        Some(std) if std.signature.is_some() => (TokenClass::Function, PLAIN, true),
        Some(_) => (TokenClass::Namespace, PLAIN, true),
        None if stdlib::is_sandboxed(name) => (TokenClass::Namespace, PLAIN, true),
        None => (TokenClass::Variable, PLAIN, PLAIN),
    }
}

/// The highlights of a script block `@{ … }@` by its Lua tokens: keywords, strings, numbers,
/// comments, operators, and names by what the model says they are (robot API, fields,
/// locals, globals). `false` for the string form and unclosed blocks (one span, as before).
fn script_tokens(
    text: &str,
    span: Span,
    words: &HashMap<u32, Classified>,
    out: &mut Vec<Highlight>,
) -> bool {
    let Some(whole) = text.get(span.range()) else {
        return false;
    };
    if !whole.starts_with("@{") || !whole.ends_with("}@") || whole.len() < 4 {
        return false;
    }
    let content = Span::new(span.start + 2, span.end - 2);
    let mut push = |span: Span, (class, declaration, builtin): Classified| {
        out.push(Highlight {
            span,
            class,
            declaration,
            builtin,
        })
    };
    push(
        Span::new(span.start, span.start + 2),
        (TokenClass::Macro, PLAIN, PLAIN),
    );
    let mut after_dot = false;
    for (token, class) in lf_check::lua::tokens::classify(&text[content.range()], content.start) {
        use lf_check::lua::tokens::LuaClass;
        let classified = match class {
            LuaClass::Keyword => (TokenClass::Keyword, PLAIN, PLAIN),
            LuaClass::String => (TokenClass::String, PLAIN, PLAIN),
            LuaClass::Number => (TokenClass::Number, PLAIN, PLAIN),
            LuaClass::Comment => (TokenClass::Comment, PLAIN, PLAIN),
            LuaClass::Operator => (TokenClass::Operator, PLAIN, PLAIN),
            LuaClass::Name => words.get(&token.start).copied().unwrap_or(match after_dot {
                true => (TokenClass::Property, PLAIN, PLAIN),
                false => (TokenClass::Variable, PLAIN, PLAIN),
            }),
        };
        after_dot =
            class == LuaClass::Operator && matches!(text.get(token.range()), Some("." | ":"));
        push(token, classified);
    }
    push(
        Span::new(span.end - 2, span.end),
        (TokenClass::Macro, PLAIN, PLAIN),
    );
    true
}

/// Type words in type positions and clientData keys / struct literal field names.
fn collect_types_and_keys(state: &State, words: &mut HashMap<u32, Classified>) {
    fn ty(t: &ast::Type, words: &mut HashMap<u32, Classified>) {
        match &t.kind {
            ast::TypeKind::Base(_) => {
                words.insert(t.span.start, (TokenClass::Type, PLAIN, true));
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
                            words.insert(name.span.start, (TokenClass::Property, true, PLAIN));
                        }
                        ast::Member::TypeDecl(decl) => ty(&decl.ty, words),
                    }
                }
            }
            ast::TypeKind::Error => {}
        }
    }
    fn expr(e: &ast::Expr, words: &mut HashMap<u32, Classified>) {
        match &e.kind {
            ast::ExprKind::Struct(fields) => {
                for field in fields {
                    words.entry(field.name.span.start).or_insert((
                        TokenClass::Property,
                        PLAIN,
                        PLAIN,
                    ));
                    expr(&field.value, words);
                }
            }
            ast::ExprKind::Array(items) => items.iter().for_each(|i| expr(i, words)),
            ast::ExprKind::Member { object, name } => {
                words
                    .entry(name.span.start)
                    .or_insert((TokenClass::Property, PLAIN, PLAIN));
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
    fn client_data(data: &ast::ClientData, words: &mut HashMap<u32, Classified>) {
        for entry in &data.entries {
            words.insert(entry.key.span.start, (TokenClass::Property, PLAIN, PLAIN));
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
