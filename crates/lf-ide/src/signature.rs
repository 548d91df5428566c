//! Signature help inside Lua scripts (issue 14): the call around the cursor, its signature and
//! which argument is being typed. The call is found in the script's Lua tokens (full_moon's
//! lexer, as highlighting reads them), so strings, comments, nested calls and tables are single
//! tokens or balanced groups and a half-typed script still answers. The callee is evaluated
//! like completion's member chains (locals followed), and the robot's functions describe this
//! state: `setResult` its `resultType`, `child` its children, `.port` the child's ports.

use crate::script::{is_value_block, script_content_at, string_literal, Context, Step};
use crate::snapshot::Snapshot;
use crate::source::Source;
use lf_check::lua::sema::{placeholders, Value};
use lf_check::lua::stdlib::{self, StdName};
use lf_check::lua::tokens::{classify, LuaClass};
use lf_check::services::{Catalog, Kind};
use lf_check::types::scope::Scope;
use lf_check::Ty;
use lf_syntax::Span;
use std::ops::Range;

/// The signature of the call around the cursor.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SignatureHelp {
    /// `setResult({ grasped: bool, width: float })`.
    pub label: String,
    /// Markdown.
    pub documentation: String,
    /// Each parameter's byte range in `label`.
    pub parameters: Vec<Range<usize>>,
    /// The argument the cursor is in (0-based; past the last parameter when too many are
    /// written, except that a `...` parameter takes every further argument).
    pub active_parameter: u32,
}

impl SignatureHelp {
    /// The text of each parameter in the label.
    pub fn parameter_labels(&self) -> Vec<&str> {
        self.parameters
            .iter()
            .map(|range| self.label.get(range.clone()).unwrap_or(""))
            .collect()
    }
}

/// The signature help at `offset`: `None` outside scripts (and in script blocks written as
/// values, such as `description: @{ … }@`), outside a call, in a comment, or for a callee that
/// is not known (a script's own functions, unknown globals).
pub fn signature_help(snapshot: &Snapshot, source: &Source, offset: u32) -> Option<SignatureHelp> {
    let content = script_content_at(source, offset)?;
    if is_value_block(source, content) {
        return None;
    }
    let lua = source.text.get(content.range())?;
    let tokens: Vec<Tok> = classify(lua, content.start)
        .into_iter()
        .filter(|(span, _)| span.start < offset)
        .filter_map(|(span, class)| {
            let text = source.text.get(span.range())?;
            Some(Tok { span, class, text })
        })
        .collect();
    if tokens
        .last()
        .is_some_and(|t| t.class == LuaClass::Comment && in_comment(t, offset))
    {
        return None;
    }
    let call = enclosing_call(&tokens)?;
    let (steps, method) = callee(&tokens, call.open)?;
    let context = Context::at(snapshot, source, offset);
    let arguments = &tokens[call.open + 1..];
    let signature = describe(&context, &steps, method, arguments)?;
    Some(signature.finish(call.commas))
}

/// A Lua token before the cursor.
struct Tok<'a> {
    span: Span,
    class: LuaClass,
    text: &'a str,
}

impl Tok<'_> {
    fn is(&self, symbol: &str) -> bool {
        matches!(self.class, LuaClass::Operator | LuaClass::Keyword) && self.text == symbol
    }
}

/// Whether the cursor at `offset` is inside `comment` (a `--` comment runs to its line's end,
/// so the cursor right after it is still in it; a `--[[ … ]]` one ends at its `]]`).
fn in_comment(comment: &Tok, offset: u32) -> bool {
    let long = comment
        .text
        .strip_prefix("--[")
        .is_some_and(|rest| rest.trim_start_matches('=').starts_with('['));
    offset < comment.span.end || (offset == comment.span.end && !long)
}

/// The call whose argument list holds the cursor.
struct OpenCall {
    /// The index of its `(` (or the `{` of `f{…}`).
    open: usize,
    /// Top-level commas between the `(` and the cursor.
    commas: u32,
}

/// Walks back from the cursor to the unmatched `(` of a call, counting the commas at its
/// level. Brackets and `function`/`if`/`do` … `end` blocks are skipped as groups; a table
/// constructor around the cursor discards the commas inside it. Stops (no call) at what cannot
/// stand inside an argument list: a statement keyword, or an `=`/`;` outside a table.
fn enclosing_call(tokens: &[Tok]) -> Option<OpenCall> {
    let mut depth = 0u32;
    let mut commas = 0u32;
    // An `=` or `;` seen at this level: fine inside a table, a statement otherwise.
    let mut statement = false;
    for (i, token) in tokens.iter().enumerate().rev() {
        let symbol = match token.class {
            LuaClass::Operator | LuaClass::Keyword => token.text,
            _ => continue,
        };
        match symbol {
            ")" | "]" | "}" | "end" | "until" => depth += 1,
            "(" | "[" | "{" | "function" | "if" | "do" | "repeat" if depth > 0 => depth -= 1,
            "(" if statement => return None,
            "(" => return Some(OpenCall { open: i, commas }),
            "{" if ends_callee(tokens, i) => return Some(OpenCall { open: i, commas: 0 }),
            "{" | "[" => {
                commas = 0;
                statement = false;
            }
            _ if depth > 0 => {}
            "," => commas += 1,
            "=" | ";" => statement = true,
            "function" | "if" | "do" | "repeat" | "then" | "else" | "elseif" | "local"
            | "return" | "while" | "for" | "in" | "break" | "goto" | "::" => return None,
            _ => {}
        }
    }
    None
}

/// Whether the token before `tokens[at]` ends a callee (`f{…}`, `g(x){…}`: Lua has no other
/// place where a name or a closing bracket stands right before `{`).
fn ends_callee(tokens: &[Tok], at: usize) -> bool {
    at.checked_sub(1)
        .and_then(|i| tokens.get(i))
        .is_some_and(|t| t.class == LuaClass::Name || t.is(")") || t.is("]"))
}

/// The member chain before the call's `(` (`child("x").port` → [child, ("x"), port]) and
/// whether its last step is a method (`s:format`).
fn callee(tokens: &[Tok], open: usize) -> Option<(Vec<Step>, bool)> {
    let mut steps = Vec::new();
    let mut method = false;
    let mut at = open.checked_sub(1);
    while let Some(i) = at {
        let token = &tokens[i];
        if token.class == LuaClass::Name {
            steps.push(Step::Name(token.text.to_string()));
            let before = i.checked_sub(1).map(|j| &tokens[j]);
            match before {
                Some(dot) if dot.is(".") => at = i.checked_sub(2),
                Some(colon) if colon.is(":") && steps.len() == 1 => {
                    method = true;
                    at = i.checked_sub(2);
                }
                _ => {
                    at = i.checked_sub(1);
                    break;
                }
            }
            continue;
        }
        let (close, open_symbol) = match token.text {
            ")" if token.class == LuaClass::Operator => (i, "("),
            "]" if token.class == LuaClass::Operator => (i, "["),
            _ if token.class == LuaClass::String && !steps.is_empty() => {
                steps.push(Step::Call(string_literal(token.text))); // `child"x"`
                at = i.checked_sub(1);
                continue;
            }
            _ => break,
        };
        let start = matching(tokens, close, open_symbol)?;
        let inner = &tokens[start + 1..close];
        steps.push(match open_symbol {
            "(" => match inner {
                [only] if only.class == LuaClass::String => Step::Call(string_literal(only.text)),
                _ => Step::Call(None),
            },
            _ => Step::Index,
        });
        at = start.checked_sub(1);
    }
    // `function f(` and `function t:m(` declare parameters; they call nothing.
    if at.is_some_and(|i| tokens[i].is("function")) {
        return None;
    }
    steps.reverse();
    match steps.first() {
        Some(Step::Name(_)) => Some((steps, method)),
        Some(_) if method => Some((steps, method)), // `("%d"):format(`
        _ => None,
    }
}

/// The index of the bracket `open` matching the closing one at `close`.
fn matching(tokens: &[Tok], close: usize, open: &str) -> Option<usize> {
    let shut = &tokens[close].text;
    let mut depth = 0u32;
    for i in (0..close).rev() {
        let token = &tokens[i];
        if token.class != LuaClass::Operator {
            continue;
        }
        if token.text == *shut {
            depth += 1;
        } else if token.text == open {
            if depth == 0 {
                return Some(i);
            }
            depth -= 1;
        }
    }
    None
}

/// A signature being written: the label with its parameters' ranges.
struct Label {
    text: String,
    parameters: Vec<Range<usize>>,
    /// Whether the last parameter takes any number of arguments (`...`).
    variadic: bool,
    /// Whether `text` is the whole label already (a standard signature, `)` included).
    closed: bool,
    documentation: String,
}

impl Label {
    fn new(head: &str, documentation: String) -> Label {
        Label {
            text: format!("{head}("),
            parameters: Vec::new(),
            variadic: false,
            closed: false,
            documentation,
        }
    }

    fn parameter(mut self, text: &str) -> Label {
        if !self.parameters.is_empty() {
            self.text.push_str(", ");
        }
        let start = self.text.len();
        self.text.push_str(text);
        self.parameters.push(start..self.text.len());
        self.variadic = text == "...";
        self
    }

    fn finish(mut self, commas: u32) -> SignatureHelp {
        if !self.closed {
            self.text.push(')');
        }
        let last = self.parameters.len().saturating_sub(1) as u32;
        let active_parameter = match self.variadic {
            true => commas.min(last),
            false => commas,
        };
        SignatureHelp {
            label: self.text,
            documentation: self.documentation,
            parameters: self.parameters,
            active_parameter,
        }
    }
}

/// The signature of the callee `steps`; `arguments` are the tokens written after its `(`.
fn describe(context: &Context, steps: &[Step], method: bool, arguments: &[Tok]) -> Option<Label> {
    let (Step::Name(name), object) = steps.split_last()? else {
        return None;
    };
    if method {
        // `s:format(…)`: strings index the `string` library.
        return Some(std_method(stdlib::std_name(&format!("string.{name}"))?));
    }
    let scope = context.scope;
    let services = context.services;
    if !object.is_empty() {
        match (context.evaluate(object), name.as_str()) {
            (Some(Value::Child(child)), "port") => return Some(port(scope, &child)),
            (Some(Value::Service(service)), "operation") => {
                return Some(service_member(services, &service, Kind::Operation));
            }
            (Some(Value::Service(service)), "event") => {
                return Some(service_member(services, &service, Kind::Event));
            }
            // `service("s").operation("o").call(…)`, or through a local holding the operation.
            (
                Some(Value::ServiceItem {
                    service,
                    kind: Kind::Operation,
                    name: operation,
                    fields,
                }),
                "call",
            ) if fields.is_empty() => return Some(call(services, &service, &operation)),
            _ => {}
        }
    }
    match context.evaluate(steps)? {
        Value::Function("service") => Some(service(services)),
        Value::Function(function) => robot(scope, function, arguments),
        Value::Library(library) => std_function(stdlib::std_name(library)?),
        _ => None,
    }
}

fn doc(name: &str) -> String {
    crate::hover::builtin_doc(name).unwrap_or("").to_string()
}

/// The robot's Lua functions (spec §7.8), told about this state where that helps.
fn robot(scope: Option<&Scope>, function: &str, arguments: &[Tok]) -> Option<Label> {
    Some(match function {
        "setResult" => setter(scope, function, "resultType", |s| &s.result),
        "setVariable" => setter(scope, function, "variableType", |s| &s.variable),
        "child" => children(scope),
        "print" => Label::new("print", doc("print")).parameter("..."),
        "printf" => printf(arguments),
        "abs" => Label::new("abs", doc("abs")).parameter("x: number"),
        _ => return None,
    })
}

/// `setResult`/`setVariable` with the state's declared type as their parameter.
fn setter(scope: Option<&Scope>, function: &str, keyword: &str, ty: fn(&Scope) -> &Ty) -> Label {
    let mut documentation = doc(function);
    let Some(scope) = scope else {
        return Label::new(function, documentation).parameter("v");
    };
    let declared = ty(scope);
    let declares = match keyword {
        "resultType" => scope.declares_result,
        _ => !declared.is_empty_struct(),
    };
    if !declares || declared.is_unknown() {
        documentation.push_str(&format!(
            "\n\n`{}` declares no `{keyword}`: the value is not checked.",
            scope.state
        ));
        return Label::new(function, documentation).parameter("v");
    }
    documentation.push_str(&format!(
        "\n\n`{}`'s `{keyword}`: `{}`\n\nIn Lua: `{function}({})`",
        scope.state,
        declared.display_short(),
        lua_example(declared, 0),
    ));
    Label::new(function, documentation).parameter(&lua_type(declared, 0))
}

/// A type as Lua sees it: a struct is a table with named fields (`{ grasped: bool }`).
fn lua_type(ty: &Ty, depth: usize) -> String {
    match ty {
        Ty::Struct(fields) if fields.is_empty() => "{}".to_string(),
        Ty::Struct(_) if depth > 1 => "{…}".to_string(),
        Ty::Struct(fields) => {
            let inner: Vec<String> = fields
                .iter()
                .map(|(name, ty)| format!("{name}: {}", lua_type(ty, depth + 1)))
                .collect();
            format!("{{ {} }}", inner.join(", "))
        }
        Ty::Array { length, element } => match length {
            Some(n) => format!("[{n}]{}", lua_type(element, depth + 1)),
            None => format!("[]{}", lua_type(element, depth + 1)),
        },
        other => other.display(),
    }
}

/// A Lua value of `ty` (`{ grasped = false, width = 0.0 }`), for the documentation.
fn lua_example(ty: &Ty, depth: usize) -> String {
    match ty {
        Ty::Bool => "false".to_string(),
        Ty::Int => "0".to_string(),
        Ty::Float => "0.0".to_string(),
        Ty::String => "\"\"".to_string(),
        Ty::Struct(fields) if !fields.is_empty() && depth < 2 => {
            let inner: Vec<String> = fields
                .iter()
                .map(|(name, ty)| format!("{name} = {}", lua_example(ty, depth + 1)))
                .collect();
            format!("{{ {} }}", inner.join(", "))
        }
        Ty::Struct(_) | Ty::Array { .. } => "{}".to_string(),
        _ => "…".to_string(),
    }
}

/// Names offered in a label as a union of strings, up to this many (the documentation lists
/// them all).
const UNION_LIMIT: usize = 6;

fn string_union(names: &[&str]) -> String {
    match names.len() {
        0 => "string".to_string(),
        n if n > UNION_LIMIT => "string".to_string(),
        _ => names
            .iter()
            .map(|n| format!("\"{n}\""))
            .collect::<Vec<_>>()
            .join(" | "),
    }
}

/// `child(name: "close" | "open")`: this state's children.
fn children(scope: Option<&Scope>) -> Label {
    let mut documentation = doc("child");
    let Some(scope) = scope else {
        return Label::new("child", documentation).parameter("name: string");
    };
    let names: Vec<&str> = scope.children.iter().map(|c| c.name.as_str()).collect();
    if names.is_empty() {
        documentation.push_str(&format!("\n\n`{}` has no children.", scope.state));
    } else {
        let list: Vec<String> = scope
            .children
            .iter()
            .map(|child| format!("- `{}` ({})", child.name, crate::script::child_kind(child)))
            .collect();
        documentation.push_str(&format!(
            "\n\nChildren of `{}`:\n{}",
            scope.state,
            list.join("\n")
        ));
    }
    Label::new("child", documentation).parameter(&format!("name: {}", string_union(&names)))
}

/// `child("x").port(name: "done" | "failed")`: x's ports.
fn port(scope: Option<&Scope>, child: &str) -> Label {
    let mut documentation = doc("port");
    let head = format!("child(\"{child}\").port");
    let ports = scope
        .and_then(|s| s.child(child))
        .and_then(|c| c.ports.as_ref());
    let Some(ports) = ports else {
        return Label::new(&head, documentation).parameter("name: string");
    };
    let names: Vec<&str> = ports.iter().map(String::as_str).collect();
    let list: Vec<String> = names.iter().map(|n| format!("`{n}`")).collect();
    documentation.push_str(&format!(
        "\n\nPorts of `{child}`: {}",
        match list.is_empty() {
            true => "none".to_string(),
            false => list.join(", "),
        }
    ));
    Label::new(&head, documentation).parameter(&format!("name: {}", string_union(&names)))
}

/// `service(name: "gripper" | "robot")`: the services the bundle's worlds name.
fn service(services: Option<&Catalog>) -> Label {
    let mut documentation = doc("service");
    let names = services.map(Catalog::services).unwrap_or_default();
    if !names.is_empty() {
        let list: Vec<String> = names.iter().map(|n| format!("`{n}`")).collect();
        documentation.push_str(&format!("\n\nServices of this bundle: {}", list.join(", ")));
    }
    Label::new("service", documentation).parameter(&format!("name: {}", string_union(&names)))
}

/// `service("s").operation(name: "grasp" | "move")` / `.event(name: …)`: the names the
/// bundle's descriptors and worlds give for `service`.
fn service_member(services: Option<&Catalog>, service: &str, kind: Kind) -> Label {
    let member = kind.word();
    let head = format!("service(\"{service}\").{member}");
    let mut documentation = doc(member);
    let known = services
        .map(|catalog| catalog.names(service, kind))
        .unwrap_or_default();
    let names: Vec<&str> = known.iter().map(|(name, _)| name.as_str()).collect();
    if !names.is_empty() {
        let list: Vec<String> = names.iter().map(|n| format!("`{n}`")).collect();
        documentation.push_str(&format!(
            "\n\n{member}s of `{service}`: {}",
            list.join(", ")
        ));
    }
    Label::new(&head, documentation).parameter(&format!("name: {}", string_union(&names)))
}

/// `service("s").operation("o").call(request: T)`: T from the operation's descriptor when
/// one is known.
fn call(services: Option<&Catalog>, service: &str, operation: &str) -> Label {
    let head = format!("service(\"{service}\").operation(\"{operation}\").call");
    let mut documentation = format!(
        "`.call(request)` (Lua) — starts operation `{operation}` of service `{service}` with \
         `request`; `.status`, `.result` and `.error` of the operation observe it."
    );
    let described = services.and_then(|catalog| catalog.operation(service, operation));
    let Some(described) = described else {
        return Label::new(&head, documentation).parameter("request");
    };
    let request = Ty::from_model(&described.request);
    documentation.push_str(&format!(
        "\n\nThe request is `{}` (`{}`)\n\nIn Lua: `.call({})`",
        request.display_short(),
        described.file.display(),
        lua_example(&request, 0),
    ));
    Label::new(&head, documentation).parameter(&format!("request: {}", lua_type(&request, 0)))
}

/// `printf(fmt: string, ...)`, or with the format written as a literal, one parameter per
/// placeholder it uses (`printf(fmt: string, %1, %2)`).
fn printf(arguments: &[Tok]) -> Label {
    let documentation = format!(
        "{}\n\nPlaceholders are `%1`…`%n` (not C's `%d`/`%s`): `%1` is the first argument \
         after the format, `%%` is a `%`.",
        doc("printf")
    );
    let label = Label::new("printf", documentation).parameter("fmt: string");
    let format = match arguments {
        [format, rest @ ..] if format.class == LuaClass::String => {
            match rest.first().is_none_or(|t| t.is(",")) {
                true => string_literal(format.text),
                false => None,
            }
        }
        _ => None,
    };
    let highest = format
        .map(|f| placeholders(&f).into_iter().max().unwrap_or(0))
        .unwrap_or(0);
    if highest == 0 {
        return label.parameter("...");
    }
    (1..=highest).fold(label, |label, n| label.parameter(&format!("%{n}")))
}

/// A standard function: its signature as written in the stdlib table, its parameters the
/// names (and `...`) inside the parentheses.
fn std_function(std: &StdName) -> Option<Label> {
    let signature = std.signature?;
    let open = signature.find('(')?;
    let mut label = Label::new(&signature[..open], std.doc.to_string());
    label.text = signature.to_string();
    label.closed = true;
    label.parameters = parameter_names(signature, open + 1);
    label.variadic = label
        .parameters
        .last()
        .is_some_and(|r| &signature[r.clone()] == "...");
    Some(label)
}

/// `s:rep(n [, sep])` for `string.rep(s, n [, sep])`: the method form drops the string (the
/// object is called `s`, as the Lua manual writes them).
fn std_method(std: &StdName) -> Label {
    let signature = std.signature.unwrap_or(std.name);
    let short = std.name.rsplit('.').next().unwrap_or(std.name);
    let names = signature
        .find('(')
        .map(|open| parameter_names(signature, open + 1))
        .unwrap_or_default();
    let rest = match names.first() {
        Some(first) => {
            let rest = signature[first.end..].trim_start();
            match rest.strip_prefix("[,") {
                Some(optional) => format!("[{}", optional.trim_start()),
                None => rest
                    .strip_prefix(',')
                    .unwrap_or(rest)
                    .trim_start()
                    .to_string(),
            }
        }
        None => ")".to_string(),
    };
    let text = format!("s:{short}({rest}");
    let open = short.len() + 3;
    let parameters = parameter_names(&text, open);
    let variadic = parameters.last().is_some_and(|r| &text[r.clone()] == "...");
    Label {
        text,
        parameters,
        variadic,
        closed: true,
        documentation: std.doc.to_string(),
    }
}

/// The ranges of the parameter names (and `...`) in `signature` from byte `from` on.
fn parameter_names(signature: &str, from: usize) -> Vec<Range<usize>> {
    let bytes = signature.as_bytes();
    let mut out = Vec::new();
    let mut i = from;
    while i < bytes.len() {
        let c = bytes[i];
        if c.is_ascii_alphabetic() || c == b'_' {
            let start = i;
            while i < bytes.len() && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'_') {
                i += 1;
            }
            out.push(start..i);
        } else if signature[i..].starts_with("...") {
            out.push(i..i + 3);
            i += 3;
        } else {
            i += 1;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn standard_signatures_split_into_parameters() {
        let names = |s: &str| -> Vec<String> {
            parameter_names(s, s.find('(').unwrap() + 1)
                .into_iter()
                .map(|r| s[r].to_string())
                .collect()
        };
        assert_eq!(
            names("table.insert(list, [pos,] value)"),
            ["list", "pos", "value"]
        );
        assert_eq!(
            names("string.format(formatstring, ...)"),
            ["formatstring", "..."]
        );
        assert_eq!(names("collectgarbage([opt [, arg]])"), ["opt", "arg"]);
        assert!(names("coroutine.running()").is_empty());
    }

    #[test]
    fn every_standard_function_has_a_signature_help() {
        for std in stdlib::STD.iter().filter(|s| s.signature.is_some()) {
            let label = std_function(std).expect("a label").finish(0);
            assert_eq!(Some(label.label.as_str()), std.signature);
            let open = label.label.find('(').unwrap();
            for range in &label.parameters {
                assert!(
                    range.start > open && range.end < label.label.len(),
                    "{std:?}"
                );
            }
        }
    }

    #[test]
    fn the_method_form_drops_the_string() {
        let rep = std_method(stdlib::std_name("string.rep").unwrap()).finish(1);
        assert_eq!(rep.label, "s:rep(n [, sep])");
        assert_eq!(rep.parameter_labels(), ["n", "sep"]);
        assert_eq!(rep.active_parameter, 1);
        let byte = std_method(stdlib::std_name("string.byte").unwrap()).finish(0);
        assert_eq!(byte.label, "s:byte([i [, j]])");
        let format = std_method(stdlib::std_name("string.format").unwrap()).finish(3);
        assert_eq!(format.label, "s:format(...)");
        assert_eq!(format.active_parameter, 0);
    }
}
