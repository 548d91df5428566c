//! Completion. The context comes from the token stream before the cursor (robust while the
//! text is half-typed); names come from the AST and the workspace.

use crate::snapshot::Snapshot;
use crate::source::Source;
use lf_check::model::{self, FileModel};
use lf_check::Ty;
use lf_syntax::ast;
use lf_syntax::{Token, TokenKind};

const ELEMENTS: &[(&str, &str, &str)] = &[
    (
        "port",
        "port ${1:name} ${2:condition}",
        "a port: `port name condition [-> target]`",
    ),
    (
        "entry",
        "entry @{\n\t$0\n}@",
        "Lua run when the state activates",
    ),
    ("exit", "exit @{\n\t$0\n}@", "Lua run when the state ends"),
    (
        "action",
        "action ${1:condition} @{\n\t$0\n}@",
        "Lua run while the condition holds",
    ),
    (
        "parameterType",
        "parameterType {\n\t$0\n}",
        "the type of `parameter`",
    ),
    ("resultType", "resultType ${0:bool}", "the type of `result`"),
    (
        "variableType",
        "variableType {\n\t$0\n}",
        "the type of `variable`",
    ),
    ("clientData", "clientData {\n\t$0\n}", "Desk metadata"),
    (
        "barrier",
        "barrier ${1:name} {\n\t-> $0\n}",
        "start several siblings in parallel",
    ),
    ("-->", "--> ", "mark the first child"),
];

/// The keywords an expression may start with, after the built-in names.
const EXPRESSION_KEYWORDS: &[&str] = &["not", "true", "false", "nil"];

/// One completion, in plain terms; the language server maps `kind` to its protocol's kinds.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CompletionItem {
    pub label: String,
    pub kind: CompletionKind,
    /// A short description (some still carry Markdown marks; LSP's detail is plain text, so the
    /// language server drops them).
    pub detail: Option<String>,
    /// Markdown shown beside the list (the language server sends it as the client reads it).
    pub documentation: Option<String>,
    /// What to insert instead of the label.
    pub insert: Option<Insert>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CompletionKind {
    Keyword,
    Value,
    Property,
    Function,
    Type,
    State,
    Machine,
    Method,
    Field,
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Insert {
    Text(String),
    /// A snippet with tab stops (`${1:name}`, `$0`), for clients that support snippets.
    Snippet(String),
    /// A snippet that adds a call's parentheses to the label (`print($0)`, `child("$1")$0`);
    /// a client without snippets inserts the label alone (empty parentheses would leave the
    /// cursor after them).
    Call(String),
}

impl CompletionItem {
    /// The text to insert for a client without snippet support: tab stops dropped, each
    /// placeholder replaced by its default text (`port ${1:name}` → `port name`).
    pub fn plain_insert(&self) -> Option<String> {
        match self.insert.as_ref()? {
            Insert::Text(text) => Some(text.clone()),
            Insert::Snippet(snippet) => Some(plain_snippet(snippet)),
            Insert::Call(_) => None,
        }
    }

    /// The snippet to insert for a client with snippet support.
    pub fn snippet(&self) -> Option<&str> {
        match self.insert.as_ref()? {
            Insert::Snippet(snippet) | Insert::Call(snippet) => Some(snippet),
            Insert::Text(_) => None,
        }
    }
}

/// `${N:default}` → `default`, `$N` → nothing; any other `$` is kept.
fn plain_snippet(snippet: &str) -> String {
    let mut out = String::with_capacity(snippet.len());
    let mut rest = snippet;
    while let Some(at) = rest.find('$') {
        out.push_str(&rest[..at]);
        rest = &rest[at + 1..];
        if let Some(inner) = rest.strip_prefix('{') {
            let Some(end) = inner.find('}') else {
                out.push('$');
                continue;
            };
            let body = &inner[..end];
            out.push_str(body.split_once(':').map(|(_, d)| d).unwrap_or(""));
            rest = &inner[end + 1..];
        } else {
            let digits = rest.len() - rest.trim_start_matches(|c: char| c.is_ascii_digit()).len();
            if digits == 0 {
                out.push('$');
            }
            rest = &rest[digits..];
        }
    }
    out.push_str(rest);
    out
}

pub(crate) fn item(label: &str, kind: CompletionKind, detail: Option<String>) -> CompletionItem {
    CompletionItem {
        label: label.to_string(),
        kind,
        detail,
        documentation: None,
        insert: None,
    }
}

/// An item with a plain `detail` and Markdown `documentation`.
pub(crate) fn documented(
    label: &str,
    kind: CompletionKind,
    detail: Option<String>,
    documentation: &str,
) -> CompletionItem {
    CompletionItem {
        documentation: Some(documentation.to_string()),
        ..item(label, kind, detail)
    }
}

/// The non-trivia tokens that end at or before `offset`, and whether the last of them is the
/// word or string being typed (the cursor touches its end or sits inside it).
fn context(tokens: &[Token], offset: u32) -> (Vec<&Token>, Option<&Token>) {
    let mut before: Vec<&Token> = Vec::new();
    let mut current = None;
    for token in tokens {
        if token.kind.is_trivia() {
            if token.span.start < offset && offset < token.span.end {
                break; // inside a comment or whitespace
            }
            continue;
        }
        if token.span.start >= offset {
            break;
        }
        if token.span.end >= offset {
            let typing = token.kind.is_word()
                || matches!(
                    token.kind,
                    TokenKind::String
                        | TokenKind::Error(lf_syntax::token::LexError::UnclosedString)
                );
            if typing {
                current = Some(token);
                break;
            }
        }
        before.push(token);
    }
    (before, current)
}

/// The path of the state whose scope holds an expression at `offset` (lf-check's model).
fn scope_at(source: &Source, offset: u32) -> Option<Vec<String>> {
    source.model().scope_path_at(offset).map(<[String]>::to_vec)
}

/// What the innermost unclosed `{` before the cursor opens.
enum Block {
    ClientData,
    Type,
    LinkBody,
    StateBody,
    Other,
}

fn enclosing_block(before: &[&Token], source: &str) -> Option<Block> {
    let mut depth = 0usize;
    for (i, token) in before.iter().enumerate().rev() {
        match token.kind {
            TokenKind::RBrace => depth += 1,
            TokenKind::LBrace if depth > 0 => depth -= 1,
            TokenKind::LBrace => {
                let prev = i.checked_sub(1).map(|j| before[j]);
                let prev2 = i.checked_sub(2).map(|j| before[j]);
                return Some(match prev.map(|t| t.kind) {
                    Some(TokenKind::ClientData) => Block::ClientData,
                    Some(
                        TokenKind::ParameterType | TokenKind::ResultType | TokenKind::VariableType,
                    ) => Block::Type,
                    Some(TokenKind::RBracket) => Block::Type,
                    Some(TokenKind::Ident)
                        if prev2.map(|t| t.kind) == Some(TokenKind::LinkArrow) =>
                    {
                        Block::LinkBody
                    }
                    Some(TokenKind::Ident) => {
                        // `T name;` fields inside a type block: a type word before `{` means a
                        // nested struct; an IDENT state name means a state body.
                        let word = prev.map(|t| t.span.text(source)).unwrap_or("");
                        if lf_syntax::ast::BaseType::from_word(word).is_some() {
                            Block::Type
                        } else {
                            Block::StateBody
                        }
                    }
                    Some(TokenKind::LBrace | TokenKind::Semicolon)
                        if matches!(enclosing_block(&before[..i], source), Some(Block::Type)) =>
                    {
                        Block::Type
                    }
                    _ => Block::Other,
                });
            }
            _ => {}
        }
    }
    None
}

pub fn complete(snapshot: &Snapshot, source: &Source, offset: u32) -> Vec<CompletionItem> {
    // Inside a script: Lua, never the state body's elements.
    if let Some(items) = crate::script::complete(snapshot, source, offset) {
        return items;
    }
    let parse = source.parse();
    let text = source.text.as_str();
    let (before, current) = context(&parse.tokens, offset);
    let last = before.last().copied();
    let kind_at = |back: usize| -> Option<TokenKind> {
        before.len().checked_sub(back + 1).map(|i| before[i].kind)
    };
    let text_at = |back: usize| -> &str {
        before
            .len()
            .checked_sub(back + 1)
            .map(|i| before[i].span.text(text))
            .unwrap_or("")
    };

    // Inside a string: `child("…")` or `.port("…")`.
    if let Some(token) = current.filter(|t| !t.kind.is_word()) {
        let _ = token;
        if kind_at(0) == Some(TokenKind::LParen) && text_at(1) == "child" {
            return child_names(source, offset);
        }
        if kind_at(0) == Some(TokenKind::LParen)
            && kind_at(1) == Some(TokenKind::Port)
            && kind_at(2) == Some(TokenKind::Dot)
            && kind_at(3) == Some(TokenKind::RParen)
            && kind_at(4) == Some(TokenKind::String)
            && kind_at(5) == Some(TokenKind::LParen)
            && text_at(6) == "child"
        {
            let child = lf_syntax::lexer::string_value(text_at(4));
            let child = child.trim_matches('"');
            return port_names(snapshot, source, offset, child);
        }
        if let Some(items) =
            crate::services::in_condition_string(snapshot, source, &kind_at, &text_at)
        {
            return items;
        }
        if kind_at(0) == Some(TokenKind::Colon) && text_at(1) == "type" {
            return ["app", "group"]
                .iter()
                .map(|v| item(v, CompletionKind::Value, Some("Desk kind".into())))
                .collect();
        }
        return Vec::new();
    }

    match last.map(|t| t.kind) {
        Some(TokenKind::Arrow) => return siblings(source, offset),
        Some(TokenKind::LinkArrow) => return machines(snapshot, source),
        Some(TokenKind::Dot) => {
            // A cursor right before a name (`result.|name`): the text parses as it is.
            let at_name = text
                .get(offset as usize..)
                .and_then(|rest| rest.chars().next())
                .is_some_and(|c| c.is_ascii_alphanumeric() || c == '_');
            if at_name {
                return members(snapshot, source, &before, offset);
            }
            // `parameter.` right before the next line's `parameterType` would parse as one
            // member path; complete against the text with a name typed at the cursor.
            let patched = format!(
                "{}lfcCompletion {}",
                &text[..offset as usize],
                &text[offset as usize..]
            );
            let reparsed =
                Source::from_text(source.key.clone(), source.path.clone(), None, patched);
            return members(snapshot, &reparsed, &before, offset);
        }
        Some(TokenKind::ParameterType | TokenKind::ResultType | TokenKind::VariableType)
        | Some(TokenKind::RBracket) => return base_types(),
        _ => {}
    }

    match enclosing_block(&before, text) {
        Some(Block::ClientData) => {
            if matches!(
                last.map(|t| t.kind),
                Some(TokenKind::LBrace | TokenKind::Semicolon)
            ) {
                return lf_check::desk::KNOWN_FIELDS
                    .iter()
                    .map(|(key, doc)| CompletionItem {
                        insert: Some(Insert::Text(format!("{key}: "))),
                        ..item(key, CompletionKind::Property, Some(doc.to_string()))
                    })
                    .collect();
            }
            if last.map(|t| t.kind) == Some(TokenKind::Colon) {
                return match text_at(1) {
                    "type" => ["\"app\"", "\"group\""]
                        .iter()
                        .map(|v| item(v, CompletionKind::Value, Some("Desk kind".into())))
                        .collect(),
                    "hiddenInLibrary" => ["true", "false"]
                        .iter()
                        .map(|v| item(v, CompletionKind::Value, None))
                        .collect(),
                    _ => Vec::new(),
                };
            }
            return Vec::new();
        }
        Some(Block::Type) => {
            if matches!(
                last.map(|t| t.kind),
                Some(TokenKind::LBrace | TokenKind::Semicolon)
            ) {
                let mut items = base_types();
                if last.map(|t| t.kind) == Some(TokenKind::LBrace) {
                    for word in ["port", "parameterType", "resultType", "variableType"] {
                        items.push(item(
                            word,
                            CompletionKind::Keyword,
                            Some("state interface".into()),
                        ));
                    }
                }
                return items;
            }
            return Vec::new();
        }
        Some(Block::LinkBody) if at_element_start(last) => {
            return ["port", "clientData"]
                .iter()
                .map(|k| item(k, CompletionKind::Keyword, None))
                .collect();
        }
        _ => {}
    }

    // After `port name`, `action`, `where` or an operator: an expression starts.
    let expression_start = match last.map(|t| t.kind) {
        Some(
            TokenKind::Action | TokenKind::Where | TokenKind::Not | TokenKind::And | TokenKind::Or,
        ) => true,
        Some(
            TokenKind::EqEq
            | TokenKind::NotEq
            | TokenKind::Lt
            | TokenKind::LtEq
            | TokenKind::Gt
            | TokenKind::GtEq
            | TokenKind::Plus
            | TokenKind::Minus
            | TokenKind::Star
            | TokenKind::Slash
            | TokenKind::Percent
            | TokenKind::DotDot
            | TokenKind::LParen
            | TokenKind::Comma
            | TokenKind::Hash,
        ) => true,
        Some(kind) if kind.is_word() => kind_at(1) == Some(TokenKind::Port),
        _ => false,
    };
    if expression_start {
        let builtins = lf_check::builtins::roots()
            .filter(|b| b.completes)
            .map(|b| item(b.name, CompletionKind::Function, Some(b.doc.to_string())));
        let keywords = EXPRESSION_KEYWORDS
            .iter()
            .map(|word| item(word, CompletionKind::Keyword, None));
        return builtins.chain(keywords).collect();
    }

    if at_element_start(last) {
        return ELEMENTS
            .iter()
            .map(|(label, snippet, doc)| CompletionItem {
                insert: Some(Insert::Snippet(snippet.to_string())),
                ..item(label, CompletionKind::Keyword, Some(doc.to_string()))
            })
            .collect();
    }
    Vec::new()
}

/// An element may start after `{`, `}`, or after a complete element (heuristic: a token that
/// can end one — a script, a name, a literal).
fn at_element_start(last: Option<&Token>) -> bool {
    match last.map(|t| t.kind) {
        None => false,
        Some(
            TokenKind::LBrace
            | TokenKind::RBrace
            | TokenKind::Script
            | TokenKind::Ident
            | TokenKind::Number
            | TokenKind::String
            | TokenKind::RParen
            | TokenKind::RBracket
            | TokenKind::True
            | TokenKind::False
            | TokenKind::Nil,
        ) => true,
        _ => false,
    }
}

fn base_types() -> Vec<CompletionItem> {
    ["int", "float", "string", "bool"]
        .iter()
        .map(|t| item(t, CompletionKind::Type, Some("base type".into())))
        .collect()
}

/// The children of `state` as items, with their kinds.
fn state_items(state: &ast::State) -> Vec<CompletionItem> {
    state
        .children()
        .map(|child| {
            let (_, kind) = crate::outline::state_kind(child, false);
            item(
                &child.name.text,
                CompletionKind::State,
                Some(kind.to_string()),
            )
        })
        .collect()
}

fn child_names(source: &Source, offset: u32) -> Vec<CompletionItem> {
    let file = &source.parse().file;
    let Some(scope) = scope_at(source, offset) else {
        return Vec::new();
    };
    let Some(state) = model::state_at(file, &scope) else {
        return Vec::new();
    };
    state_items(state)
}

/// The ports `child("x").port("…")` may name: the model's ports of child x (an inline
/// state's, a resolved link's, a typed dynamic link's), else the ports its link body names.
fn port_names(
    snapshot: &Snapshot,
    source: &Source,
    offset: u32,
    child: &str,
) -> Vec<CompletionItem> {
    let model = analysed_model(snapshot, source);
    let Some(scope) = model.scope_at(offset) else {
        return Vec::new();
    };
    let Some(found) = scope.child(child) else {
        return Vec::new();
    };
    let detail = match &found.kind {
        lf_check::types::ChildKind::Link(target) => {
            match snapshot.library_machine(target, source).is_some() {
                true => format!("port of `{target}` (library)"),
                false => format!("port of `{target}`"),
            }
        }
        _ => format!("port of `{child}`"),
    };
    let names: Vec<String> = match &found.ports {
        Some(ports) => ports.clone(),
        None => {
            let mut path = scope_at(source, offset).unwrap_or_default();
            path.push(child.to_string());
            model::state_at(&source.parse().file, &path)
                .map(|state| state.ports().iter().map(|p| p.name.text.clone()).collect())
                .unwrap_or_default()
        }
    };
    names
        .into_iter()
        .map(|name| item(&name, CompletionKind::Property, Some(detail.clone())))
        .collect()
}

/// The model of the snapshot's copy of `source` (lf-check's, with links resolved, once
/// analysed): completion may pass a re-parsed copy whose text differs only after the cursor.
fn analysed_model<'s>(snapshot: &'s Snapshot, source: &'s Source) -> &'s FileModel {
    snapshot
        .get(&source.key)
        .map(|s| s.model())
        .unwrap_or_else(|| source.model())
}

fn siblings(source: &Source, offset: u32) -> Vec<CompletionItem> {
    let file = &source.parse().file;
    let Some(state) = source.model().state_containing(offset) else {
        return Vec::new();
    };
    let parent_path = &state.path[..state.path.len().saturating_sub(1)];
    let Some(parent) = model::state_at(file, parent_path) else {
        return Vec::new();
    };
    state_items(parent)
}

fn machines(snapshot: &Snapshot, source: &Source) -> Vec<CompletionItem> {
    let own = source.machine_name();
    let mut names: Vec<(String, String)> = snapshot
        .files
        .iter()
        .filter_map(|file| {
            let name = file.machine_name()?;
            (Some(name) != own && file.stem().as_deref() == Some(name)).then(|| {
                let at = file
                    .path
                    .as_ref()
                    .map(|p| p.display().to_string())
                    .unwrap_or_else(|| file.key.clone());
                (name.to_string(), at)
            })
        })
        .collect();
    for machine in snapshot.library.iter() {
        if !names.iter().any(|(n, _)| n == &machine.name) {
            names.push((machine.name.clone(), format!("library: {}", machine.origin)));
        }
    }
    names.sort();
    names.dedup_by(|a, b| a.0 == b.0);
    names
        .into_iter()
        .map(|(name, at)| item(&name, CompletionKind::Machine, Some(at)))
        .collect()
}

/// After `.`: fields of `parameter` / `result` / `variable` paths, `port`/`result` after
/// `child("x")`, `operation`/`event` after `service("s")`.
fn members(
    snapshot: &Snapshot,
    source: &Source,
    before: &[&Token],
    offset: u32,
) -> Vec<CompletionItem> {
    let text = source.text.as_str();
    // Walk back over `word . word [ … ] .` to the chain's start.
    let mut names: Vec<String> = Vec::new();
    let mut i = before.len().saturating_sub(1); // the final `.`
    loop {
        if i == 0 {
            return Vec::new();
        }
        i -= 1;
        let token = before[i];
        match token.kind {
            TokenKind::RBracket => {
                let mut depth = 1;
                while depth > 0 {
                    if i == 0 {
                        return Vec::new();
                    }
                    i -= 1;
                    match before[i].kind {
                        TokenKind::RBracket => depth += 1,
                        TokenKind::LBracket => depth -= 1,
                        _ => {}
                    }
                }
                continue;
            }
            TokenKind::RParen => {
                // `child("x").` or `service("s").`
                if i >= 3
                    && before[i - 1].kind == TokenKind::String
                    && before[i - 2].kind == TokenKind::LParen
                {
                    let callee = before[i - 3].span.text(text);
                    if let Some(items) =
                        crate::services::condition_members(snapshot, source, before, i, &names)
                    {
                        return items;
                    }
                    if !names.is_empty() {
                        // `child("x").result.a.` — names were collected back to front.
                        names.reverse();
                        if callee != "child" || names[0] != "result" {
                            return Vec::new();
                        }
                        let child = lf_syntax::lexer::string_value(before[i - 1].span.text(text));
                        return child_result_fields(snapshot, source, offset, &child, &names[1..]);
                    }
                    return match callee {
                        "child" => vec![
                            item(
                                "port",
                                CompletionKind::Method,
                                crate::hover::builtin_doc("port").map(Into::into),
                            ),
                            item(
                                "result",
                                CompletionKind::Field,
                                Some("the child's result".into()),
                            ),
                        ],
                        "service" => vec![
                            item(
                                "operation",
                                CompletionKind::Method,
                                crate::hover::builtin_doc("operation").map(Into::into),
                            ),
                            item(
                                "event",
                                CompletionKind::Method,
                                crate::hover::builtin_doc("event").map(Into::into),
                            ),
                        ],
                        _ => Vec::new(),
                    };
                }
                return Vec::new();
            }
            kind if kind.is_word() => {
                names.push(token.span.text(text).to_string());
                if i > 0 && before[i - 1].kind == TokenKind::Dot {
                    i -= 1;
                    continue;
                }
                break;
            }
            _ => return Vec::new(),
        }
    }
    names.reverse();
    let Some((root, fields)) = names.split_first() else {
        return Vec::new();
    };
    let Some(scope) = source.model().scope_at(offset) else {
        return Vec::new();
    };
    let whole = match root.as_str() {
        "parameter" => &scope.parameter,
        "result" => &scope.result,
        "variable" => &scope.variable,
        _ => return Vec::new(),
    };
    struct_fields(whole, fields)
}

/// Fields of `child("x").result` followed by `fields`: the static type of x's result in the
/// model's scope (an inline state's resultType, a linked machine's, a dynamic link's
/// interface's).
fn child_result_fields(
    snapshot: &Snapshot,
    source: &Source,
    offset: u32,
    child: &str,
    fields: &[String],
) -> Vec<CompletionItem> {
    let model = analysed_model(snapshot, source);
    match model.scope_at(offset).and_then(|scope| scope.child(child)) {
        Some(found) => struct_fields(&found.result, fields),
        None => Vec::new(),
    }
}

/// The fields of the struct that `fields` leads to inside `ty` (through arrays), as items.
pub(crate) fn struct_fields(ty: &Ty, fields: &[String]) -> Vec<CompletionItem> {
    let Some(mut ty) = ty.field_path(fields) else {
        return Vec::new();
    };
    while let Ty::Array { element, .. } = ty {
        ty = element;
    }
    ty.fields()
        .iter()
        .map(|(name, ty)| item(name, CompletionKind::Field, Some(ty.display())))
        .collect()
}
