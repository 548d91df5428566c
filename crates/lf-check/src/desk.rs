//! Desk apps, groups and clientData (spec §4.5.5): LF4001–LF4013, and LF5010 for resources of
//! bundles that are not dependencies.
//!
//! A root is an app / group when its clientData has `type: "app"` / `type: "group"`; only then
//! are field shapes checked. Duplicate keys (LF4011), clientData on children (LF4010) and
//! resource references (LF4013) are checked in every file.

use lf_syntax::ast::{self, ClientData, Expr, ExprKind, StateKind};
use lf_syntax::visit::{self, Visitor};
use lf_syntax::{Code, Diagnostic, Span};

/// What the Desk checks need to know about the bundle a file belongs to.
#[derive(Clone, PartialEq, Debug, Default)]
pub struct BundleInfo {
    pub name: String,
    pub dependencies: Vec<String>,
    /// Paths under `resources/` (`logo.svg`, `icons/cube.svg`), `/`-separated.
    pub resources: Vec<String>,
    /// The other bundles of the workspace and their resources.
    pub workspace_bundles: Vec<(String, Vec<String>)>,
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Kind {
    App,
    Group,
}

impl Kind {
    fn as_str(self) -> &'static str {
        match self {
            Kind::App => "app",
            Kind::Group => "group",
        }
    }
}

/// The clientData fields Desk knows, each with the shape it needs (shown by completion).
pub const KNOWN_FIELDS: &[(&str, &str)] = &[
    ("type", "`\"app\"` or `\"group\"` (required for Desk)"),
    ("name", "the name Desk shows"),
    ("color", "string or script"),
    ("image", "string or script"),
    ("description", "string or script"),
    ("contextMenu", "string or script"),
    ("components", "string or script"),
    ("tags", "array of strings"),
    ("hiddenInLibrary", "`true` or `false`"),
    (
        "requiredParameters",
        "array of `{ source: N; localParameter: N; }`",
    ),
    ("containers", "groups only: state paths from the root"),
    ("executionDashboard", "experimental (groups)"),
];

pub fn check(file: &ast::File, source: &str, bundle: &BundleInfo) -> Vec<Diagnostic> {
    let Some(root) = &file.root else {
        return Vec::new();
    };
    let mut diagnostics = Vec::new();
    let blocks = client_data_blocks(root);
    for &(data, is_root) in &blocks {
        duplicate_keys(data, &mut diagnostics);
        if !is_root {
            diagnostics.push(Diagnostic::new(
                Code::LF4010,
                data.keyword,
                "clientData on a child is not used by Desk",
            ));
        }
    }
    resources(&blocks, source, bundle, &mut diagnostics);

    // Desk reads the root's first clientData block (a second one is LF1009).
    if let Some(data) = root.client_data().first() {
        desk_rules(root, data, &mut diagnostics);
    }
    lf_syntax::diagnostic::sort(&mut diagnostics);
    diagnostics
}

fn entry<'d>(data: &'d ClientData, key: &str) -> Option<&'d ast::Entry> {
    data.entries.iter().find(|entry| entry.key.text == key)
}

fn desk_rules(root: &ast::State, data: &ClientData, diagnostics: &mut Vec<Diagnostic>) {
    let Some(type_entry) = entry(data, "type") else {
        return;
    };
    let kind = match &type_entry.value.unparen().kind {
        ExprKind::String(value) if value == "app" => Kind::App,
        ExprKind::String(value) if value == "group" => Kind::Group,
        ExprKind::String(value) => {
            diagnostics.push(Diagnostic::new(
                Code::LF4003,
                type_entry.value.span,
                format!("type `{value}` is neither \"app\" nor \"group\"; Desk rules not applied"),
            ));
            return;
        }
        _ => {
            diagnostics.push(Diagnostic::new(
                Code::LF4005,
                type_entry.value.span,
                "`type` must be \"app\" or \"group\"",
            ));
            return;
        }
    };
    let root_name = &root.name.text;

    // LF4001: ports `Success` and `Error` (unknown for a root link: its ports are the target's).
    if let StateKind::Inline(body) = &root.kind {
        let ports: Vec<&ast::Port> = body.ports().collect();
        for wanted in ["Success", "Error"] {
            if ports.iter().any(|port| port.name.text == wanted) {
                continue;
            }
            let near = ports
                .iter()
                .find(|port| port.name.text.eq_ignore_ascii_case(wanted));
            let mut message = format!("{} `{root_name}` needs a port `{wanted}`", kind.as_str());
            let span = match near {
                Some(port) => {
                    message.push_str(&format!(" (`{}` differs only in case)", port.name.text));
                    port.name.span
                }
                None => root.name.span,
            };
            diagnostics.push(Diagnostic::new(Code::LF4001, span, message));
        }
    }

    if entry(data, "name").is_none() {
        diagnostics.push(Diagnostic::new(
            Code::LF4002,
            type_entry.span,
            format!("{} needs a `name`", kind.as_str()),
        ));
    }

    let mut seen: Vec<&str> = Vec::new();
    for field in &data.entries {
        let key = field.key.text.as_str();
        if seen.contains(&key) {
            continue; // LF4011 already
        }
        seen.push(key);
        let value = &field.value;
        let shape = match key {
            "type" => None,
            "name" => (!is_string(value)).then_some("a string"),
            "color" | "image" | "description" | "contextMenu" | "components" => {
                (!is_string(value)).then_some("a string or a script")
            }
            "tags" => (!is_array_of(value, is_string)).then_some("an array of strings"),
            "hiddenInLibrary" => {
                (!matches!(value.unparen().kind, ExprKind::Bool(_))).then_some("`true` or `false`")
            }
            "requiredParameters" => (!is_array_of(value, is_required_parameter))
                .then_some("an array of `{ source: …; localParameter: …; }`"),
            "containers" => {
                containers(root, kind, field, diagnostics);
                None
            }
            "executionDashboard" => {
                diagnostics.push(Diagnostic::new(
                    Code::LF4012,
                    field.key.span,
                    "`executionDashboard` is experimental",
                ));
                None
            }
            _ => {
                if !KNOWN_FIELDS.iter().any(|(known, _)| *known == key) {
                    diagnostics.push(Diagnostic::new(
                        Code::LF4004,
                        field.key.span,
                        format!("`{key}` is not a known clientData field"),
                    ));
                }
                None
            }
        };
        if let Some(expected) = shape {
            diagnostics.push(Diagnostic::new(
                Code::LF4005,
                value.span,
                format!("`{key}` must be {expected}"),
            ));
        }
    }

    if kind == Kind::Group && entry(data, "containers").is_none() {
        diagnostics.push(Diagnostic::new(
            Code::LF4006,
            type_entry.span,
            format!("group `{root_name}` needs `containers`"),
        ));
    }
}

fn is_string(expr: &Expr) -> bool {
    matches!(
        expr.unparen().kind,
        ExprKind::String(_) | ExprKind::Script(_)
    )
}

fn is_array_of(expr: &Expr, item: fn(&Expr) -> bool) -> bool {
    match &expr.unparen().kind {
        ExprKind::Array(items) => items.iter().all(item),
        _ => false,
    }
}

fn is_name_or_string(expr: &Expr) -> bool {
    matches!(expr.unparen().kind, ExprKind::Name(_) | ExprKind::String(_))
}

/// `{ source: N; localParameter: N; }`, N an identifier or a string.
fn is_required_parameter(expr: &Expr) -> bool {
    let ExprKind::Struct(fields) = &expr.unparen().kind else {
        return false;
    };
    let has = |name: &str| {
        fields
            .iter()
            .any(|field| field.name.text == name && is_name_or_string(&field.value))
    };
    has("source")
        && has("localParameter")
        && fields
            .iter()
            .all(|field| field.name.text == "source" || field.name.text == "localParameter")
}

/// LF4005 (shape), LF4007, LF4008, LF4009, LF4012 for `containers`.
fn containers(
    root: &ast::State,
    kind: Kind,
    field: &ast::Entry,
    diagnostics: &mut Vec<Diagnostic>,
) {
    if kind == Kind::App {
        diagnostics.push(Diagnostic::new(
            Code::LF4007,
            field.key.span,
            "`containers` is only used by groups",
        ));
        return;
    }
    let expected = "`containers` must be an array of state paths (`[\"body\"]`) or of \
                    `{ path: […]; wrapper: \"<group>\"; }`";
    let ExprKind::Array(items) = &field.value.unparen().kind else {
        diagnostics.push(Diagnostic::new(Code::LF4005, field.value.span, expected));
        return;
    };
    for item in items {
        let path_expr = match &item.unparen().kind {
            ExprKind::Array(_) => Some(item),
            ExprKind::Struct(fields) => {
                let mut path = None;
                let mut valid = true;
                for f in fields {
                    match f.name.text.as_str() {
                        "path" => path = Some(&f.value),
                        "wrapper" => {
                            diagnostics.push(Diagnostic::new(
                                Code::LF4012,
                                f.name.span,
                                "`wrapper` is experimental",
                            ));
                            valid &= matches!(f.value.unparen().kind, ExprKind::String(_));
                        }
                        _ => valid = false,
                    }
                }
                if valid {
                    path
                } else {
                    None
                }
            }
            _ => None,
        };
        let Some(segments) = path_expr.and_then(string_array) else {
            diagnostics.push(Diagnostic::new(
                Code::LF4005,
                item.span,
                expected.to_string(),
            ));
            continue;
        };
        let span = path_expr.map_or(item.span, |p| p.span);
        let display = format!(
            "[{}]",
            segments
                .iter()
                .map(|s| format!("\"{s}\""))
                .collect::<Vec<_>>()
                .join(", ")
        );
        match state_at(root, &segments) {
            None => diagnostics.push(Diagnostic::new(
                Code::LF4008,
                span,
                format!("container path {display} does not name a state"),
            )),
            Some(state) => {
                if let StateKind::Inline(body) = &state.kind {
                    let has = |p: &str| body.ports().any(|port| port.name.text == p);
                    if !has("Success") || !has("Error") {
                        diagnostics.push(Diagnostic::new(
                            Code::LF4009,
                            span,
                            format!(
                                "container `{}` needs ports `Success` and `Error`",
                                state.name.text
                            ),
                        ));
                    }
                }
            }
        }
    }
}

fn string_array(expr: &Expr) -> Option<Vec<String>> {
    match &expr.unparen().kind {
        ExprKind::Array(items) if !items.is_empty() => items
            .iter()
            .map(|item| match &item.unparen().kind {
                ExprKind::String(s) => Some(s.clone()),
                _ => None,
            })
            .collect(),
        _ => None,
    }
}

/// The state at a path of child names below the root (barriers name no state).
fn state_at<'s>(root: &'s ast::State, path: &[String]) -> Option<&'s ast::State> {
    let state = crate::model::descendant(root, path)?;
    (!state.is_barrier() && !std::ptr::eq(state, root)).then_some(state)
}

/// LF4011 within one clientData block.
fn duplicate_keys(data: &ClientData, diagnostics: &mut Vec<Diagnostic>) {
    for (i, entry) in data.entries.iter().enumerate() {
        if let Some(first) = data.entries[..i]
            .iter()
            .find(|e| e.key.text == entry.key.text)
        {
            diagnostics.push(
                Diagnostic::new(
                    Code::LF4011,
                    entry.key.span,
                    format!("clientData key `{}` is given twice", entry.key.text),
                )
                .with_related(first.key.span, "first given here"),
            );
        }
    }
}

/// Every clientData block of the machine in source order, with whether it is the root's own.
fn client_data_blocks(root: &ast::State) -> Vec<(&ClientData, bool)> {
    struct Blocks<'a> {
        depth: usize,
        out: Vec<(&'a ClientData, bool)>,
    }
    impl<'a> Visitor<'a> for Blocks<'a> {
        fn visit_state(&mut self, state: &'a ast::State) {
            self.depth += 1;
            visit::walk_state(self, state);
            self.depth -= 1;
        }
        fn visit_client_data(&mut self, data: &'a ClientData) {
            self.out.push((data, self.depth == 1));
        }
        // Values hold no states Desk reads (an anonymous state is LF0021).
        fn visit_expr(&mut self, _: &'a Expr) {}
    }
    let mut blocks = Blocks {
        depth: 0,
        out: Vec::new(),
    };
    blocks.visit_state(root);
    blocks.out
}

/// A resource reference found in a string: `bundles/<b>/<file>` or `src="<b>/<file>"`.
#[derive(Debug, PartialEq)]
struct Reference<'t> {
    bundle: &'t str,
    file: &'t str,
    /// Byte range of the whole reference in the scanned text.
    range: std::ops::Range<usize>,
}

fn is_word_byte(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b == b'_'
}

/// A file path ends at a quote, whitespace, `#`, `?`, `)`, `<`, `>` or `'`.
fn path_end(text: &str, from: usize) -> usize {
    text[from..]
        .find(|c: char| c.is_whitespace() || "\"'#?)<>;,\\".contains(c))
        .map_or(text.len(), |at| from + at)
}

fn references(text: &str) -> Vec<Reference<'_>> {
    let mut found = Vec::new();
    for (start, prefix) in text
        .match_indices("bundles/")
        .map(|(at, _)| (at, "bundles/".len()))
        .chain(
            text.match_indices("src=\"")
                .map(|(at, _)| (at, "src=\"".len())),
        )
    {
        // `mybundles/…` is not a reference; `src=` must start a word too.
        if start > 0 && is_word_byte(text.as_bytes()[start - 1]) {
            continue;
        }
        let bundle_start = start + prefix;
        let rest = &text[bundle_start..];
        let bundle_len = rest.bytes().take_while(|b| is_word_byte(*b)).count();
        if bundle_len == 0
            || !rest.as_bytes()[0].is_ascii_alphabetic()
            || rest.as_bytes().get(bundle_len) != Some(&b'/')
        {
            continue;
        }
        let file_start = bundle_start + bundle_len + 1;
        let file_end = path_end(text, file_start);
        if file_end == file_start {
            continue;
        }
        // For `src="…"` the reference is the quoted value.
        let range_start = if prefix == "bundles/".len() {
            start
        } else {
            bundle_start
        };
        found.push(Reference {
            bundle: &text[bundle_start..bundle_start + bundle_len],
            file: &text[file_start..file_end],
            range: range_start..file_end,
        });
    }
    found.sort_by_key(|r| r.range.start);
    found
}

/// LF4013 / LF5010 for the string and script values of every clientData block.
fn resources(
    blocks: &[(&ClientData, bool)],
    source: &str,
    bundle: &BundleInfo,
    diagnostics: &mut Vec<Diagnostic>,
) {
    let values = blocks
        .iter()
        .flat_map(|(data, _)| data.entries.iter().map(|entry| &entry.value));
    for value in values {
        let mut strings = Vec::new();
        collect_strings(value, &mut strings);
        for (span, escaped) in strings {
            let Some(raw) = source.get(span.range()) else {
                continue;
            };
            let (text, offsets) = if escaped {
                unescape(raw, span.start)
            } else {
                let offsets = (0..=raw.len()).map(|i| span.start + i as u32).collect();
                (raw.to_string(), offsets)
            };
            for reference in references(&text) {
                let path = &text[reference.range.clone()];
                let start = offsets
                    .get(reference.range.start)
                    .copied()
                    .unwrap_or(span.start);
                let end = offsets
                    .get(reference.range.end)
                    .copied()
                    .unwrap_or(span.end);
                if let Some(diagnostic) = resolve(&reference, path, Span::new(start, end), bundle) {
                    diagnostics.push(diagnostic);
                }
            }
        }
    }
}

/// The text of a string's content with `\x` escapes resolved, and for each byte of it (and its
/// end) the source offset it came from. Script content has no escapes and maps one to one.
fn unescape(raw: &str, base: u32) -> (String, Vec<u32>) {
    let mut text = String::with_capacity(raw.len());
    let mut offsets = Vec::with_capacity(raw.len() + 1);
    let mut chars = raw.char_indices();
    while let Some((at, c)) = chars.next() {
        let value = if c == '\\' {
            match chars.next() {
                Some((_, 'n')) => '\n',
                Some((_, 't')) => '\t',
                Some((_, 'r')) => '\r',
                Some((_, other)) => other,
                None => c,
            }
        } else {
            c
        };
        for _ in 0..value.len_utf8() {
            offsets.push(base + at as u32);
        }
        text.push(value);
    }
    offsets.push(base + raw.len() as u32);
    (text, offsets)
}

fn resolve(reference: &Reference, path: &str, at: Span, bundle: &BundleInfo) -> Option<Diagnostic> {
    let missing = |b: &str| {
        Diagnostic::new(
            Code::LF4013,
            at,
            format!("resource `{path}` is not in `resources/` of `{b}`"),
        )
    };
    if reference.bundle == bundle.name {
        // A bundle checked without any resources (the folder is absent) is not judged: the
        // sources may be shipped without their icons.
        let known =
            bundle.resources.is_empty() || bundle.resources.iter().any(|r| r == reference.file);
        return (!known).then(|| missing(&bundle.name));
    }
    let other = bundle
        .workspace_bundles
        .iter()
        .find(|(name, _)| name == reference.bundle)?;
    if !bundle.dependencies.iter().any(|d| d == reference.bundle) {
        return Some(Diagnostic::new(
            Code::LF5010,
            at,
            format!(
                "`{path}` is from bundle `{}`, not a dependency of `{}`",
                reference.bundle, bundle.name
            ),
        ));
    }
    let known = other.1.is_empty() || other.1.iter().any(|r| r == reference.file);
    (!known).then(|| missing(reference.bundle))
}

/// The content spans of string and script literals in a value (nested in arrays and structs
/// too), each with whether it holds escapes (strings) or raw text (scripts).
fn collect_strings(expr: &Expr, out: &mut Vec<(Span, bool)>) {
    match &expr.kind {
        ExprKind::String(_) => out.push((
            Span::new(
                expr.span.start + 1,
                expr.span.end.saturating_sub(1).max(expr.span.start + 1),
            ),
            true,
        )),
        ExprKind::Script(script) => out.push((script.content, false)),
        ExprKind::Paren(inner) => collect_strings(inner, out),
        ExprKind::Array(items) => items.iter().for_each(|item| collect_strings(item, out)),
        ExprKind::Struct(fields) => fields
            .iter()
            .for_each(|field| collect_strings(&field.value, out)),
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_bundle_paths_and_src_attributes() {
        let text = r#"<use xlink:href="bundles/ride_tutorial/logo.svg#icon"> <script src="tools/js/a.js"></script> mybundles/x/y src="https://e.org/x""#;
        let found: Vec<(&str, &str)> = references(text)
            .iter()
            .map(|r| (r.bundle, r.file))
            .collect();
        assert_eq!(
            found,
            vec![("ride_tutorial", "logo.svg"), ("tools", "js/a.js")]
        );
        let first = &references(text)[0];
        assert_eq!(&text[first.range.clone()], "bundles/ride_tutorial/logo.svg");
    }
}
