//! Completion inside Lua scripts (issue 14): the robot API typed by the state's scope, locals
//! in scope, the standard library, Lua keywords — never the state-body snippets. The context
//! comes from the text before the cursor (robust while the script is half-typed); what names
//! mean comes from lf-check's model (the state's scope, the script's locals and what they
//! hold).

use crate::completion::{item, struct_fields, CompletionItem, CompletionKind};
use crate::snapshot::Snapshot;
use crate::source::Source;
use lf_check::lua::sema::Value;
use lf_check::lua::{stdlib, LUA_KEYWORDS};
use lf_check::services::{Catalog, Kind};
use lf_check::types::scope::Scope;
use lf_syntax::ast::TypeDeclKind;
use lf_syntax::{Span, TokenKind};

/// The content span (between `@{` and `}@`) of the script block holding `offset`.
pub fn script_content_at(source: &Source, offset: u32) -> Option<Span> {
    let token = source.parse().tokens.iter().find(|t| {
        matches!(
            t.kind,
            TokenKind::Script | TokenKind::Error(lf_syntax::token::LexError::UnclosedScript)
        ) && t.span.start < offset
            && offset <= t.span.end
    })?;
    let text = source.text.get(token.span.range())?;
    if !text.starts_with("@{") {
        return None;
    }
    let end = match text.ends_with("}@") && text.len() >= 4 {
        true => token.span.end - 2,
        false => token.span.end,
    };
    let content = Span::new(token.span.start + 2, end);
    (content.start <= offset && offset <= content.end).then_some(content)
}

/// The completions at `offset` when it is inside a script block; `None` outside scripts.
pub fn complete(snapshot: &Snapshot, source: &Source, offset: u32) -> Option<Vec<CompletionItem>> {
    let content = script_content_at(source, offset)?;
    let before = source.text.get(content.start as usize..offset as usize)?;
    let model = analysed_model(snapshot, source);
    let scope = model
        .state_containing(offset)
        .and_then(|state| model.scope(&state.path));
    let context = Context {
        snapshot,
        source,
        offset,
        scope,
        services: crate::services::catalog_of(snapshot, source),
    };
    Some(context.items(before))
}

/// lf-check's model of the snapshot's copy of `source` when it has one (resolved links).
pub(crate) fn analysed_model<'s>(
    snapshot: &'s Snapshot,
    source: &'s Source,
) -> &'s lf_check::model::FileModel {
    snapshot
        .get(&source.key)
        .filter(|s| s.text == source.text)
        .map(|s| s.model())
        .unwrap_or_else(|| source.model())
}

struct Context<'a> {
    snapshot: &'a Snapshot,
    source: &'a Source,
    offset: u32,
    scope: Option<&'a Scope>,
    /// What the file's bundle knows of services.
    services: Option<&'a Catalog>,
}

/// One step of a member chain written before the cursor.
#[derive(Debug, PartialEq)]
enum Step {
    Name(String),
    /// A call; with its argument when that is one string literal.
    Call(Option<String>),
    Index,
}

impl Context<'_> {
    fn items(&self, before: &str) -> Vec<CompletionItem> {
        let line = before.rsplit(['\n', '\r']).next().unwrap_or("");
        if in_comment(line) {
            return Vec::new();
        }
        if let Some(items) = self.in_string(before) {
            return items;
        }
        let partial_len = before.len()
            - before
                .trim_end_matches(|c: char| c.is_ascii_alphanumeric() || c == '_')
                .len();
        let head = &before[..before.len() - partial_len];
        if let Some(chain) = head.strip_suffix('.') {
            if chain.ends_with('.') {
                return Vec::new(); // `..`, the concatenation
            }
            return match steps(chain).and_then(|s| self.evaluate(&s)) {
                Some(value) => self.members(&value),
                None => Vec::new(),
            };
        }
        if head.ends_with(':') {
            return Vec::new();
        }
        self.names()
    }

    /// Inside `child("…")` or `child("x").port("…")`: the children or x's ports; inside
    /// `service("…")`, `.operation("…")`, `.event("…")`: the services, operations, events.
    fn in_string(&self, before: &str) -> Option<Vec<CompletionItem>> {
        let quote = open_quote(before)?;
        let head = before[..quote].trim_end();
        let Some(callee) = head.strip_suffix('(') else {
            return Some(Vec::new());
        };
        let callee = callee.trim_end();
        if is_global_call(callee, "child") {
            return Some(self.children());
        }
        if is_global_call(callee, "service") {
            return Some(crate::services::service_names(self.services));
        }
        if let Some(object) = callee.strip_suffix(".port") {
            if let Some(Value::Child(child)) = steps(object).and_then(|s| self.evaluate(&s)) {
                return Some(self.ports(&child));
            }
        }
        for kind in [Kind::Operation, Kind::Event] {
            let Some(object) = callee.strip_suffix(&format!(".{}", kind.word())) else {
                continue;
            };
            if let Some(Value::Service(service)) = steps(object).and_then(|s| self.evaluate(&s)) {
                let snapshot = self.snapshot;
                return Some(crate::services::item_names(
                    snapshot,
                    self.services,
                    &service,
                    kind,
                ));
            }
        }
        Some(Vec::new())
    }

    fn children(&self) -> Vec<CompletionItem> {
        let Some(scope) = self.scope else {
            return Vec::new();
        };
        scope
            .children
            .iter()
            .map(|child| {
                let kind = match &child.kind {
                    lf_check::types::ChildKind::Inline => "state".to_string(),
                    lf_check::types::ChildKind::Link(target) => format!("link to `{target}`"),
                    lf_check::types::ChildKind::DynamicLink => "dynamic link".to_string(),
                    lf_check::types::ChildKind::Barrier => "barrier".to_string(),
                };
                item(&child.name, CompletionKind::State, Some(kind))
            })
            .collect()
    }

    fn ports(&self, child: &str) -> Vec<CompletionItem> {
        let Some(found) = self.scope.and_then(|s| s.child(child)) else {
            return Vec::new();
        };
        found
            .ports
            .iter()
            .flatten()
            .map(|port| {
                item(
                    port,
                    CompletionKind::Property,
                    Some(format!("port of `{child}`")),
                )
            })
            .collect()
    }

    /// What a chain written before the cursor holds.
    fn evaluate(&self, steps: &[Step]) -> Option<Value> {
        let (Step::Name(root), rest) = steps.split_first()? else {
            return None;
        };
        let mut value = match self.local(root) {
            Some(held) => held,
            None => match root.as_str() {
                "parameter" => Value::Root(TypeDeclKind::Parameter, Vec::new()),
                "result" => Value::Root(TypeDeclKind::Result, Vec::new()),
                "variable" => Value::Root(TypeDeclKind::Variable, Vec::new()),
                "child" => Value::Function("child"),
                "service" => Value::Function("service"),
                name => Value::Library(stdlib::std_name(name).map(|s| s.name)?),
            },
        };
        for step in rest {
            value = match (value, step) {
                (Value::Root(decl, mut fields), Step::Name(name)) => {
                    fields.push(name.clone());
                    Value::Root(decl, fields)
                }
                (Value::ChildResult(child, mut fields), Step::Name(name)) => {
                    fields.push(name.clone());
                    Value::ChildResult(child, fields)
                }
                (held @ (Value::Root(..) | Value::ChildResult(..)), Step::Index) => held,
                (Value::Child(child), Step::Name(name)) if name == "result" => {
                    Value::ChildResult(child, Vec::new())
                }
                (Value::Function("child"), Step::Call(Some(name))) => Value::Child(name.clone()),
                (Value::Function("service"), Step::Call(Some(name))) => {
                    Value::Service(name.clone())
                }
                (Value::Service(service), Step::Name(word)) => match word.as_str() {
                    "operation" => Value::ServiceItemOf(service, Kind::Operation),
                    "event" => Value::ServiceItemOf(service, Kind::Event),
                    _ => return None,
                },
                (Value::ServiceItemOf(service, kind), Step::Call(Some(name))) => {
                    Value::ServiceItem {
                        service,
                        kind,
                        name: name.clone(),
                        fields: Vec::new(),
                    }
                }
                (
                    Value::ServiceItem {
                        service,
                        kind,
                        name,
                        mut fields,
                    },
                    Step::Name(field),
                ) => {
                    fields.push(field.clone());
                    Value::ServiceItem {
                        service,
                        kind,
                        name,
                        fields,
                    }
                }
                (held @ Value::ServiceItem { .. }, Step::Index) => held,
                (Value::Library(library), Step::Name(name)) => {
                    let member = format!("{library}.{name}");
                    Value::Library(stdlib::std_name(&member)?.name)
                }
                _ => return None,
            };
        }
        Some(value)
    }

    /// What the local `name` visible at the cursor holds.
    fn local(&self, name: &str) -> Option<Value> {
        let script = self.source.model().script_at(self.offset)?;
        script
            .locals
            .iter()
            .rev()
            .find(|l| l.name == name && l.visible.touches(self.offset))
            .map(|l| l.holds.clone())
    }

    /// The members after `value.`.
    fn members(&self, value: &Value) -> Vec<CompletionItem> {
        match value {
            Value::Root(decl, fields) => {
                let Some(scope) = self.scope else {
                    return Vec::new();
                };
                let whole = match decl {
                    TypeDeclKind::Parameter => &scope.parameter,
                    TypeDeclKind::Result => &scope.result,
                    TypeDeclKind::Variable => &scope.variable,
                };
                struct_fields(whole, fields)
            }
            Value::ChildResult(child, fields) => match self.scope.and_then(|s| s.child(child)) {
                Some(found) => struct_fields(&found.result, fields),
                None => Vec::new(),
            },
            Value::Child(_) => vec![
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
            Value::Service(_) => ["operation", "event"]
                .iter()
                .map(|name| {
                    item(
                        name,
                        CompletionKind::Method,
                        crate::hover::builtin_doc(name).map(Into::into),
                    )
                })
                .collect(),
            Value::ServiceItem {
                service,
                kind,
                name,
                fields,
            } => crate::services::members(self.services, service, *kind, name, fields),
            Value::Library(library) => stdlib::members(library)
                .map(|member| {
                    let name = member.name.rsplit('.').next().unwrap_or(member.name);
                    let kind = match member.signature {
                        Some(_) => CompletionKind::Function,
                        None => CompletionKind::Value,
                    };
                    item(
                        name,
                        kind,
                        Some(member.signature.unwrap_or(member.doc).to_string()),
                    )
                })
                .collect(),
            _ => Vec::new(),
        }
    }

    /// A name starts: the locals in scope, the robot's globals, the standard library, keywords.
    fn names(&self) -> Vec<CompletionItem> {
        let mut items: Vec<CompletionItem> = Vec::new();
        if let Some(script) = self.source.model().script_at(self.offset) {
            for local in script.locals.iter().rev() {
                if local.visible.touches(self.offset)
                    && !items.iter().any(|i| i.label == local.name)
                {
                    let detail = match local.holds.describe() {
                        Some(holds) => format!("local: {holds}"),
                        None => "local".to_string(),
                    };
                    items.push(item(&local.name, CompletionKind::Value, Some(detail)));
                }
            }
        }
        for builtin in lf_check::builtins::BUILTINS {
            if builtin.place != lf_check::builtins::Place::Member && builtin.name != "parent" {
                items.push(item(
                    builtin.name,
                    CompletionKind::Function,
                    Some(builtin.doc.to_string()),
                ));
            }
        }
        for std in stdlib::STD.iter().filter(|s| !s.name.contains('.')) {
            let kind = match std.signature {
                Some(_) => CompletionKind::Function,
                None => CompletionKind::Value,
            };
            items.push(item(
                std.name,
                kind,
                Some(std.signature.unwrap_or(std.doc).to_string()),
            ));
        }
        for keyword in LUA_KEYWORDS {
            items.push(item(keyword, CompletionKind::Keyword, None));
        }
        items
    }
}

/// Whether `callee` ends with the global function `name` (not a member `x.name` or a longer
/// word `mychild`).
fn is_global_call(callee: &str, name: &str) -> bool {
    let Some(before) = callee.strip_suffix(name) else {
        return false;
    };
    !before.ends_with('.')
        && !before
            .chars()
            .next_back()
            .is_some_and(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// Whether a line (up to the cursor) has entered a `--` comment outside strings.
fn in_comment(line: &str) -> bool {
    let mut quote: Option<char> = None;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match quote {
            Some(q) if c == '\\' => {
                let _ = q;
                chars.next();
            }
            Some(q) if c == q => quote = None,
            Some(_) => {}
            None if c == '"' || c == '\'' => quote = Some(c),
            None if c == '-' && chars.peek() == Some(&'-') => return true,
            None => {}
        }
    }
    false
}

/// The byte index of the quote that opens a string still open at the end of `text` (on its
/// last line).
fn open_quote(text: &str) -> Option<usize> {
    let line_start = text.rfind(['\n', '\r']).map_or(0, |i| i + 1);
    let mut open: Option<(usize, char)> = None;
    let mut escaped = false;
    for (i, c) in text[line_start..].char_indices() {
        match open {
            Some(_) if escaped => escaped = false,
            Some(_) if c == '\\' => escaped = true,
            Some((_, q)) if c == q => open = None,
            Some(_) => {}
            None if c == '"' || c == '\'' => open = Some((line_start + i, c)),
            None => {}
        }
    }
    open.map(|(i, _)| i)
}

/// The steps of the member chain that ends `text` (`child("x").result.a` →
/// [child, ("x"), result, a]); `None` when it does not end with one.
fn steps(text: &str) -> Option<Vec<Step>> {
    let mut out = Vec::new();
    let mut rest = text.trim_end();
    loop {
        if let Some(inner) = rest.strip_suffix(')') {
            let open = matching(inner, '(', ')')?;
            let argument = inner[open + 1..].trim();
            out.push(Step::Call(string_literal(argument)));
            rest = inner[..open].trim_end();
            continue;
        }
        if let Some(inner) = rest.strip_suffix(']') {
            let open = matching(inner, '[', ']')?;
            out.push(Step::Index);
            rest = inner[..open].trim_end();
            continue;
        }
        let word_start = rest
            .char_indices()
            .rev()
            .take_while(|(_, c)| c.is_ascii_alphanumeric() || *c == '_')
            .last()
            .map(|(i, _)| i)?;
        let word = &rest[word_start..];
        if word.starts_with(|c: char| c.is_ascii_digit()) {
            return None;
        }
        out.push(Step::Name(word.to_string()));
        rest = rest[..word_start].trim_end();
        match rest.strip_suffix('.') {
            Some(object) if !object.ends_with('.') => rest = object.trim_end(),
            _ => break,
        }
    }
    out.reverse();
    Some(out)
}

/// The index of the `open` matching a `close` just past the end of `text`.
fn matching(text: &str, open: char, close: char) -> Option<usize> {
    let mut depth = 1;
    for (i, c) in text.char_indices().rev() {
        if c == close {
            depth += 1;
        } else if c == open {
            depth -= 1;
            if depth == 0 {
                return Some(i);
            }
        }
    }
    None
}

/// `"x"` or `'x'` (no escapes) → `x`.
fn string_literal(text: &str) -> Option<String> {
    let quote = text.chars().next().filter(|c| *c == '"' || *c == '\'')?;
    let inner = text.strip_prefix(quote)?.strip_suffix(quote)?;
    (!inner.contains(quote) && !inner.contains('\\')).then(|| inner.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chains_are_read_back_to_their_root() {
        assert_eq!(
            steps("x = child(\"close\").result.pose[1]"),
            Some(vec![
                Step::Name("child".into()),
                Step::Call(Some("close".into())),
                Step::Name("result".into()),
                Step::Name("pose".into()),
                Step::Index,
            ])
        );
        assert_eq!(steps("a .. b"), Some(vec![Step::Name("b".into())]));
    }

    #[test]
    fn strings_and_comments_are_seen() {
        assert_eq!(open_quote("print(child(\"cl"), Some(12));
        assert_eq!(open_quote("print(\"a\") child("), None);
        assert!(in_comment("x = 1 -- parameter."));
        assert!(!in_comment("x = \"--\" .. parameter."));
    }
}
