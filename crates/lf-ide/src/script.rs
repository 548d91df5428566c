//! Completion inside Lua scripts (issue 14): the robot API typed by the state's scope, locals
//! in scope, the standard library, Lua keywords — never the state-body snippets. The context
//! comes from the text before the cursor (robust while the script is half-typed); what names
//! mean comes from lf-check's model (the state's scope, the script's locals and what they
//! hold).

use crate::completion::{documented, item, struct_fields, CompletionItem, CompletionKind, Insert};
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

/// Whether the script block with `content` is a value (`description: @{ … }@` after a `:`,
/// in `clientData` or a `where`): text the robot does not run as a state's Lua.
pub(crate) fn is_value_block(source: &Source, content: Span) -> bool {
    let tokens = &source.parse().tokens;
    let index = tokens.partition_point(|t| t.span.start < content.start.saturating_sub(2));
    tokens[..index]
        .iter()
        .rev()
        .find(|t| !t.kind.is_trivia())
        .is_some_and(|t| t.kind == TokenKind::Colon)
}

/// The completions at `offset` when it is inside a script block; `None` outside scripts.
pub fn complete(snapshot: &Snapshot, source: &Source, offset: u32) -> Option<Vec<CompletionItem>> {
    let content = script_content_at(source, offset)?;
    let before = source.text.get(content.start as usize..offset as usize)?;
    let context = Context::at(snapshot, source, offset);
    let mut items = context.items(before);
    // A call already written after the name (`pri|nt(x)`) keeps its arguments.
    let after = source.text.get(offset as usize..).unwrap_or("");
    let after = after.trim_start_matches(|c: char| c.is_ascii_alphanumeric() || c == '_');
    if after.starts_with(['(', '"', '\'', '{']) {
        for item in &mut items {
            if matches!(item.insert, Some(Insert::Call(_))) {
                item.insert = None;
            }
        }
    }
    Some(items)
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

/// A cursor inside a script, with what lf-check knows there.
pub(crate) struct Context<'a> {
    snapshot: &'a Snapshot,
    source: &'a Source,
    offset: u32,
    /// The scope of the state whose script it is.
    pub(crate) scope: Option<&'a Scope>,
    /// What the file's bundle knows of services.
    pub(crate) services: Option<&'a Catalog>,
}

/// One step of a member chain written before the cursor.
#[derive(Debug, PartialEq)]
pub(crate) enum Step {
    Name(String),
    /// A call; with its argument when that is one string literal.
    Call(Option<String>),
    Index,
}

impl<'a> Context<'a> {
    /// The context at `offset` (inside a script of `source`): its state's scope from the
    /// snapshot's analysis (resolved links) when it has one, else from the text alone.
    pub(crate) fn at(snapshot: &'a Snapshot, source: &'a Source, offset: u32) -> Context<'a> {
        let model = analysed_model(snapshot, source);
        let scope = model
            .state_containing(offset)
            .and_then(|state| model.scope(&state.path));
        Context {
            snapshot,
            source,
            offset,
            scope,
            services: crate::services::catalog_of(snapshot, source),
        }
    }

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
            .map(|child| item(&child.name, CompletionKind::State, Some(child_kind(child))))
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
    pub(crate) fn evaluate(&self, steps: &[Step]) -> Option<Value> {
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
                name => match lf_check::builtins::builtin(name) {
                    // `setResult`, `printf`, … (signature help reads them as callees).
                    Some(b) if b.place == lf_check::builtins::Place::Lua => Value::Function(b.name),
                    _ => Value::Library(stdlib::std_name(name).map(|s| s.name)?),
                },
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
                builtin_item("port", CompletionKind::Method),
                item(
                    "result",
                    CompletionKind::Field,
                    Some("the child's result".into()),
                ),
            ],
            Value::Service(_) => ["operation", "event"]
                .iter()
                .map(|name| builtin_item(name, CompletionKind::Method))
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
                    std_item(name, member)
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
                items.push(builtin_item(builtin.name, CompletionKind::Function));
            }
        }
        for std in stdlib::STD.iter().filter(|s| !s.name.contains('.')) {
            items.push(std_item(std.name, std));
        }
        for keyword in LUA_KEYWORDS {
            items.push(item(keyword, CompletionKind::Keyword, None));
        }
        items
    }
}

/// A robot built-in: its form as the detail (`setResult(v)`, the doc's first code span, plain
/// text), its doc as the documentation. Functions insert their call: `print($0)`,
/// `child("$1")$0` (for clients with snippets).
fn builtin_item(name: &str, kind: CompletionKind) -> CompletionItem {
    let doc = crate::hover::builtin_doc(name).unwrap_or("");
    let form = doc
        .split('`')
        .nth(1)
        .filter(|form| !form.is_empty() && *form != name);
    let call = match name {
        "child" | "service" | "port" | "operation" | "event" => Some(format!("{name}(\"$1\")$0")),
        "parameter" | "result" | "variable" | "parent" => None,
        _ => Some(format!("{name}($0)")),
    };
    CompletionItem {
        insert: call.map(Insert::Call),
        ..documented(name, kind, form.map(str::to_string), doc)
    }
}

/// A standard function (its signature as the detail, `name($0)` inserted) or value, its doc as
/// the documentation.
fn std_item(label: &str, std: &stdlib::StdName) -> CompletionItem {
    let (kind, insert) = match std.signature {
        Some(_) => (
            CompletionKind::Function,
            Some(Insert::Call(format!("{label}($0)"))),
        ),
        None => (CompletionKind::Value, None),
    };
    CompletionItem {
        insert,
        ..documented(label, kind, std.signature.map(str::to_string), std.doc)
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
pub(crate) fn string_literal(text: &str) -> Option<String> {
    let quote = text.chars().next().filter(|c| *c == '"' || *c == '\'')?;
    let inner = text.strip_prefix(quote)?.strip_suffix(quote)?;
    (!inner.contains(quote) && !inner.contains('\\')).then(|| inner.to_string())
}

/// What a child of a scope is, in a few words (`state`, ``link to `m` ``, …), for completion
/// details and signature documentation.
pub(crate) fn child_kind(child: &lf_check::types::ChildScope) -> String {
    match &child.kind {
        lf_check::types::ChildKind::Inline => "state".to_string(),
        lf_check::types::ChildKind::Link(target) => format!("link to `{target}`"),
        lf_check::types::ChildKind::DynamicLink => "dynamic link".to_string(),
        lf_check::types::ChildKind::Barrier => "barrier".to_string(),
    }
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
