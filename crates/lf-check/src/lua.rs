//! Lua syntax of `entry`, `exit` and `action` scripts (spec §4.5.4): LF3001–LF3004.
//!
//! Each script is compiled, never run, by Lua 5.3 (mlua, vendored; the robot's version) as a chunk named like
//! `=plug_in.monitor_pose.action#1`. Lua's one error (line L, `near 'tok'` / `near <eof>`) is
//! mapped to the `.lf` position: the line of `@{` + L − 1, the column of the first `tok` on that
//! line (`<eof>`: the `}@`; otherwise the first non-blank). One Lua state per thread: mlua values
//! never cross threads.

pub mod sema;
pub mod stdlib;
pub mod tokens;

use lf_syntax::ast::{self, Element, StateKind};
use lf_syntax::{Code, Diagnostic, Span};
use mlua::chunk::ChunkMode;
use mlua::{Lua, LuaOptions, StdLib};
use std::cell::RefCell;
use std::collections::HashMap;
use std::sync::Mutex;

thread_local! {
    /// A bare Lua state (no standard library: nothing is ever run) for this thread.
    static LUA: RefCell<Option<Lua>> = const { RefCell::new(None) };
}

/// The words Lua reserves; a field with one of these names cannot be written `p.name`.
pub const LUA_KEYWORDS: &[&str] = &[
    "and", "break", "do", "else", "elseif", "end", "false", "for", "function", "goto", "if", "in",
    "local", "nil", "not", "or", "repeat", "return", "then", "true", "until", "while",
];

pub fn is_lua_keyword(word: &str) -> bool {
    LUA_KEYWORDS.contains(&word)
}

/// Checks every script of the file and the parameterType field names (LF3003).
/// `machine` names the chunks (normally the root's name).
pub fn check(file: &ast::File, source: &str, machine: &str) -> Vec<Diagnostic> {
    check_with(file, source, machine, None)
}

/// Like [`check`], asking `cache` before compiling a script.
pub fn check_cached(
    file: &ast::File,
    source: &str,
    machine: &str,
    cache: &ScriptCache,
) -> Vec<Diagnostic> {
    check_with(file, source, machine, Some(cache))
}

fn check_with(
    file: &ast::File,
    source: &str,
    machine: &str,
    cache: Option<&ScriptCache>,
) -> Vec<Diagnostic> {
    let mut diagnostics = Vec::new();
    if let Some(root) = &file.root {
        let mut path = vec![machine.to_string()];
        let mut scripts = Scripts {
            source,
            cache,
            diagnostics: &mut diagnostics,
        };
        scripts.state(root, &mut path);
    }
    diagnostics
}

/// Lua's verdict on each script compiled so far, by chunk name and text. Compiling is most of
/// the time of a file's analysis, and an edit touches few scripts: the language server keeps
/// one cache for its whole session. Bounded: cleared when the texts it holds pass
/// [`ScriptCache::LIMIT`] bytes.
#[derive(Default, Debug)]
pub struct ScriptCache {
    entries: Mutex<CacheEntries>,
}

/// A chunk name and Lua's verdict on the text under that name (`None`: it compiles).
type ChunkVerdict = (Box<str>, Option<String>);

#[derive(Default, Debug)]
struct CacheEntries {
    /// By text, then chunk name: looked up with borrowed strings, since every analysis asks
    /// for every script of its file (copying each text into a key made the lookups cost as
    /// much as a small file's other rules).
    verdicts: HashMap<Box<str>, Vec<ChunkVerdict>>,
    bytes: usize,
}

impl ScriptCache {
    pub const LIMIT: usize = 64 << 20;

    fn compile(&self, text: &str, chunk_name: &str) -> Option<String> {
        let known = self.lock().verdicts.get(text).and_then(|chunks| {
            chunks
                .iter()
                .find(|(name, _)| &**name == chunk_name)
                .map(|(_, verdict)| verdict.clone())
        });
        if let Some(verdict) = known {
            return verdict;
        }
        let verdict = compile(text, chunk_name);
        let mut entries = self.lock();
        entries.bytes += text.len() + chunk_name.len();
        if entries.bytes > Self::LIMIT {
            entries.verdicts.clear();
            entries.bytes = text.len() + chunk_name.len();
        }
        entries
            .verdicts
            .entry(text.into())
            .or_default()
            .push((chunk_name.into(), verdict.clone()));
        verdict
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, CacheEntries> {
        // Entries are inserted whole; a poisoned lock still holds a consistent map.
        self.entries.lock().unwrap_or_else(|p| p.into_inner())
    }
}

/// The walk over a file's states, collecting diagnostics.
struct Scripts<'a> {
    source: &'a str,
    cache: Option<&'a ScriptCache>,
    diagnostics: &'a mut Vec<Diagnostic>,
}

impl Scripts<'_> {
    fn state(&mut self, state: &ast::State, path: &mut Vec<String>) {
        let StateKind::Inline(body) = &state.kind else {
            return;
        };
        let mut action_index = 0;
        for element in &body.elements {
            match element {
                Element::Entry(script) => {
                    let name = format!("={}.entry", path.join("."));
                    self.script(&script.script, &name);
                }
                Element::Exit(script) => {
                    let name = format!("={}.exit", path.join("."));
                    self.script(&script.script, &name);
                }
                Element::Action(action) => {
                    action_index += 1;
                    let name = format!("={}.action#{action_index}", path.join("."));
                    self.script(&action.script, &name);
                }
                Element::TypeDecl(decl) => {
                    let parameter = decl.kind == ast::TypeDeclKind::Parameter;
                    keyword_fields(&decl.ty, parameter, self.diagnostics);
                }
                Element::Child(child) => {
                    path.push(child.name.text.clone());
                    self.state(child, path);
                    path.pop();
                }
                _ => {}
            }
        }
    }

    fn script(&mut self, script: &ast::Script, chunk_name: &str) {
        let compile = |text: &str| match self.cache {
            Some(cache) => cache.compile(text, chunk_name),
            None => compile(text, chunk_name),
        };
        check_script(script, self.source, &compile, self.diagnostics);
    }
}

/// LF3003 for struct fields (at any depth of a parameterType, also of a state interface's
/// parameterType anywhere) named like a Lua keyword. `read_as_parameter`: whether fields of `ty`
/// are what a state reads as `parameter`.
fn keyword_fields(ty: &ast::Type, read_as_parameter: bool, diagnostics: &mut Vec<Diagnostic>) {
    match &ty.kind {
        ast::TypeKind::Struct(fields) => {
            for field in fields {
                if read_as_parameter && is_lua_keyword(&field.name.text) {
                    let f = &field.name.text;
                    diagnostics.push(Diagnostic::new(
                        Code::LF3003,
                        field.name.span,
                        format!("field `{f}` is a Lua keyword; scripts need `parameter[\"{f}\"]`"),
                    ));
                }
                keyword_fields(&field.ty, read_as_parameter, diagnostics);
            }
        }
        ast::TypeKind::Array { element, .. } => {
            keyword_fields(element, read_as_parameter, diagnostics)
        }
        // A state interface's own parameterType is read as `parameter` by the linked state.
        ast::TypeKind::Interface(members) => {
            for member in members {
                if let ast::Member::TypeDecl(decl) = member {
                    let parameter = decl.kind == ast::TypeDeclKind::Parameter;
                    keyword_fields(&decl.ty, parameter, diagnostics);
                }
            }
        }
        ast::TypeKind::Base(_) | ast::TypeKind::Error => {}
    }
}

/// Compiles one script (with `compile`, which gives Lua's error) and reports LF3001, LF3002 or
/// LF3004.
fn check_script(
    script: &ast::Script,
    source: &str,
    compile: &dyn Fn(&str) -> Option<String>,
    diagnostics: &mut Vec<Diagnostic>,
) {
    let Some(content) = source.get(script.content.range()) else {
        return;
    };
    // An unclosed block (LF0002) runs to the end of the file: Lua's error would only repeat it.
    if script.form == ast::ScriptForm::Block
        && !source
            .get(script.span.range())
            .is_some_and(|text| text.len() >= 4 && text.ends_with("}@"))
    {
        return;
    }
    let value = script.value(source);
    if value.trim().is_empty() {
        diagnostics.push(Diagnostic::new(Code::LF3004, script.span, "empty script"));
        return;
    }
    let Some(error) = compile(&value) else {
        return;
    };
    // Lua 5.3 rejects 5.4's `<const>`/`<close>` with a bare syntax error: name the cause.
    let attributes = attributes_5_4(&value);
    if attributes.is_empty() {
        diagnostics.push(map_error(&error, script, source, content));
        return;
    }
    for attribute in attributes {
        let span = if script.form == ast::ScriptForm::Block {
            Span::new(
                script.content.start + attribute.start as u32,
                script.content.start + attribute.end as u32,
            )
        } else {
            script.span
        };
        let attr = &value[attribute.clone()];
        let attr = attr.trim_matches(|c: char| c == '<' || c == '>' || c.is_whitespace());
        diagnostics.push(Diagnostic::new(
            Code::LF3002,
            span,
            format!("`<{attr}>` needs Lua 5.4; the robot runs Lua 5.3.5, which rejects it"),
        ));
    }
}

/// Lua's error for a chunk, `None` when it compiles.
fn compile(text: &str, chunk_name: &str) -> Option<String> {
    LUA.with(|cell| {
        let mut slot = cell.borrow_mut();
        let lua = slot.get_or_insert_with(|| {
            Lua::new_with(StdLib::NONE, LuaOptions::default()).unwrap_or_else(|_| Lua::new())
        });
        let result = lua
            .load(text)
            .set_name(chunk_name)
            .set_mode(ChunkMode::Text)
            .into_function();
        match result {
            Ok(_) => None,
            Err(mlua::Error::SyntaxError { message, .. }) => Some(message),
            Err(other) => Some(other.to_string()),
        }
    })
}

/// Where Lua's message points, as parsed from `chunk:L: text near 'tok'`.
#[derive(Debug, PartialEq)]
struct LuaError<'a> {
    line: usize,
    message: &'a str,
    near: Near<'a>,
}

#[derive(Debug, PartialEq)]
enum Near<'a> {
    Token(&'a str),
    Eof,
    Nothing,
}

fn parse_error(text: &str) -> LuaError<'_> {
    // `=name` chunks print as `name:L: message`; the name has no `:` (machine and state names
    // are words), so the first `:<digits>:` ends the prefix.
    let mut line = 1;
    let mut message = text;
    if let Some(colon) = text.find(':') {
        let rest = &text[colon + 1..];
        let digits: String = rest.chars().take_while(char::is_ascii_digit).collect();
        if !digits.is_empty() && rest[digits.len()..].starts_with(':') {
            line = digits.parse().unwrap_or(1);
            message = rest[digits.len() + 1..].trim_start();
        }
    }
    let near = if message.ends_with("near <eof>") {
        Near::Eof
    } else if let Some(at) = message.rfind(" near '") {
        let tok = &message[at + 7..];
        Near::Token(tok.strip_suffix('\'').unwrap_or(tok))
    } else {
        Near::Nothing
    };
    LuaError {
        line,
        message,
        near,
    }
}

fn map_error(error: &str, script: &ast::Script, source: &str, content: &str) -> Diagnostic {
    let parsed = parse_error(error);
    let message = format!("Lua: {}", parsed.message);
    let span = match script.form {
        ast::ScriptForm::Block => locate(&parsed, script, source, content),
        ast::ScriptForm::String => script.span,
    };
    let mut diagnostic = Diagnostic::new(Code::LF3001, span, message);
    // `'end' expected (to close 'if' at line 2)`: Lua's line 2 of the script, shown in the file.
    if script.form == ast::ScriptForm::Block {
        if let Some(opened) = opened_at(parsed.message) {
            let line = lua_line(content, opened);
            let text = &content[line.clone()];
            let end = line.start + text.trim_end().len();
            let start = (line.start + (text.len() - text.trim_start().len())).min(end);
            let span = Span::new(
                script.content.start + start as u32,
                script.content.start + end as u32,
            );
            diagnostic = diagnostic.with_related(span, "the block Lua means starts here");
        }
    }
    diagnostic
}

/// N of `… at line N)` in a Lua message.
fn opened_at(message: &str) -> Option<usize> {
    let at = message.find(" at line ")?;
    let digits: String = message[at + 9..]
        .chars()
        .take_while(char::is_ascii_digit)
        .collect();
    digits.parse().ok()
}

/// The `.lf` span of a Lua error in a block script.
fn locate(error: &LuaError, script: &ast::Script, source: &str, content: &str) -> Span {
    let base = script.content.start;
    if error.near == Near::Eof {
        let closed = source
            .get(script.span.range())
            .is_some_and(|text| text.ends_with("}@") && text.len() >= 4);
        return if closed {
            Span::new(script.span.end - 2, script.span.end)
        } else {
            Span::empty(script.span.end)
        };
    }
    let line = lua_line(content, error.line);
    let text = &content[line.clone()];
    if let Near::Token(tok) = error.near {
        if !tok.is_empty() {
            if let Some(at) = text.find(tok) {
                let start = base + (line.start + at) as u32;
                return Span::new(start, start + tok.len() as u32);
            }
        }
    }
    let trimmed_start = text.len() - text.trim_start().len();
    let trimmed = text.trim();
    let start = base + (line.start + trimmed_start) as u32;
    Span::new(start, start + trimmed.len() as u32)
}

/// The byte range of Lua's line `line` (1-based) in `content`, counting line breaks as Lua does
/// (`\n`, `\r`, `\r\n`, `\n\r` are one each). Past the end: the last line.
fn lua_line(content: &str, line: usize) -> std::ops::Range<usize> {
    let bytes = content.as_bytes();
    let mut start = 0;
    let mut current = 1;
    let mut i = 0;
    while i < bytes.len() {
        let b = bytes[i];
        if b == b'\n' || b == b'\r' {
            if current == line {
                return start..i;
            }
            let pair = bytes.get(i + 1).copied();
            i += if (pair == Some(b'\n') || pair == Some(b'\r')) && pair != Some(b) {
                2
            } else {
                1
            };
            start = i;
            current += 1;
        } else {
            i += 1;
        }
    }
    start..bytes.len()
}

/// The byte ranges of `<const>` / `<close>` attributes of `local` declarations: the 5.4-only
/// syntax. Strings and comments are skipped by a small Lua scanner.
fn attributes_5_4(text: &str) -> Vec<std::ops::Range<usize>> {
    let tokens = lua_tokens(text);
    let mut found = Vec::new();
    let mut i = 0;
    while i < tokens.len() {
        if tokens[i].text(text) == "local"
            && tokens
                .get(i + 1)
                .is_some_and(|t| t.text(text) != "function")
        {
            // local NAME [<attr>] {, NAME [<attr>]}
            let mut j = i + 1;
            while tokens.get(j).is_some_and(|t| t.is_name) {
                j += 1;
                if tokens.get(j).is_some_and(|t| t.text(text) == "<")
                    && tokens.get(j + 1).is_some_and(|t| t.is_name)
                    && tokens.get(j + 2).is_some_and(|t| t.text(text) == ">")
                {
                    let attr = tokens[j + 1].text(text);
                    if attr == "const" || attr == "close" {
                        found.push(tokens[j].start..tokens[j + 2].end);
                    }
                    j += 3;
                }
                if tokens.get(j).is_some_and(|t| t.text(text) == ",") {
                    j += 1;
                } else {
                    break;
                }
            }
            i = j.max(i + 1);
        } else {
            i += 1;
        }
    }
    found
}

#[derive(Debug)]
struct LuaToken {
    start: usize,
    end: usize,
    is_name: bool,
}

impl LuaToken {
    fn text<'a>(&self, source: &'a str) -> &'a str {
        &source[self.start..self.end]
    }
}

/// Names and single punctuation characters of a Lua chunk, skipping strings, numbers and
/// comments. Only as precise as [`attributes_5_4`] needs.
fn lua_tokens(text: &str) -> Vec<LuaToken> {
    let bytes = text.as_bytes();
    let mut tokens = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let b = bytes[i];
        if b.is_ascii_whitespace() {
            i += 1;
        } else if b == b'-' && bytes.get(i + 1) == Some(&b'-') {
            i += 2;
            if let Some(level) = long_bracket(bytes, i) {
                i = skip_long(bytes, i, level);
            } else {
                while i < bytes.len() && bytes[i] != b'\n' && bytes[i] != b'\r' {
                    i += 1;
                }
            }
        } else if b == b'"' || b == b'\'' {
            i += 1;
            while i < bytes.len() && bytes[i] != b {
                if bytes[i] == b'\\' {
                    i += 1;
                } else if bytes[i] == b'\n' {
                    break;
                }
                i += 1;
            }
            i += 1;
        } else if b == b'[' && long_bracket(bytes, i).is_some() {
            let level = long_bracket(bytes, i).unwrap_or(0);
            i = skip_long(bytes, i, level);
        } else if b.is_ascii_alphabetic() || b == b'_' {
            let start = i;
            while i < bytes.len() && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'_') {
                i += 1;
            }
            tokens.push(LuaToken {
                start,
                end: i,
                is_name: true,
            });
        } else if b.is_ascii_digit() {
            while i < bytes.len() && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'.') {
                i += 1;
            }
        } else {
            let len = text[i..].chars().next().map_or(1, char::len_utf8);
            tokens.push(LuaToken {
                start: i,
                end: i + len,
                is_name: false,
            });
            i += len;
        }
    }
    tokens
}

/// At `[` followed by `=`* and `[`: the number of `=`.
fn long_bracket(bytes: &[u8], at: usize) -> Option<usize> {
    if bytes.get(at) != Some(&b'[') {
        return None;
    }
    let mut level = 0;
    while bytes.get(at + 1 + level) == Some(&b'=') {
        level += 1;
    }
    (bytes.get(at + 1 + level) == Some(&b'[')).then_some(level)
}

/// Skips a long bracket starting at `at`; returns the offset after its close (or the end).
fn skip_long(bytes: &[u8], at: usize, level: usize) -> usize {
    let mut i = at + level + 2;
    while i < bytes.len() {
        if bytes[i] == b']' {
            let mut j = i + 1;
            let mut eq = 0;
            while bytes.get(j) == Some(&b'=') {
                eq += 1;
                j += 1;
            }
            if eq == level && bytes.get(j) == Some(&b']') {
                return j + 1;
            }
        }
        i += 1;
    }
    bytes.len()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_lua_messages() {
        let e = parse_error("a.b.action#1:3: 'end' expected (to close 'if' at line 1) near <eof>");
        assert_eq!(e.line, 3);
        assert_eq!(e.near, Near::Eof);
        assert_eq!(
            e.message,
            "'end' expected (to close 'if' at line 1) near <eof>"
        );
        let e = parse_error("a.entry:1: unexpected symbol near ')'");
        assert_eq!(e.near, Near::Token(")"));
    }

    #[test]
    fn finds_the_line_a_block_was_opened_on() {
        assert_eq!(
            opened_at("'end' expected (to close 'if' at line 12) near <eof>"),
            Some(12)
        );
        assert_eq!(opened_at("unexpected symbol near '='"), None);
    }

    #[test]
    fn lua_lines_count_like_lua() {
        let text = "a\r\nb\rc\n\rd";
        assert_eq!(&text[lua_line(text, 1)], "a");
        assert_eq!(&text[lua_line(text, 2)], "b");
        assert_eq!(&text[lua_line(text, 3)], "c");
        assert_eq!(&text[lua_line(text, 4)], "d");
        assert_eq!(&text[lua_line(text, 9)], "d");
    }

    #[test]
    fn finds_5_4_attributes_outside_strings() {
        let text = "local a <const>, b <close> = 1, 2\nlocal s = '<const>' -- local x <const>";
        let found: Vec<&str> = attributes_5_4(text).into_iter().map(|r| &text[r]).collect();
        assert_eq!(found, vec!["<const>", "<close>"]);
    }

    #[test]
    fn compiles_without_running() {
        assert_eq!(compile("error('boom')", "=t"), None);
        let error = compile("if x then", "=t.entry").unwrap_or_default();
        assert!(error.starts_with("t.entry:1:"), "{error}");
    }
}
