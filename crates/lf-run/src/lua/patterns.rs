//! Lua 5.3's pattern functions (`string.find`, `match`, `gmatch`, `gsub`) in Rust, a line-by-line
//! port of `lstrlib.c` (5.3.6) whose every step is charged to the call's [`Budget`]: the C ones
//! run where the instruction-count hook never fires, so `("a"):rep(5000):find(("a*"):rep(30) ..
//! "b")` would hang the run. A pattern that runs past the budget (or the wall-clock deadline)
//! ends like an endless loop.
//!
//! Each function returns `true, results…` or `false, message`; the prelude's wrappers (tail
//! calls) raise the message as a Lua string at level 2, the wrapped function's caller, whose
//! position `luaL_error` puts in front of the C library's messages too; so scripts catching
//! errors with `pcall` see what the C library gives them.

use super::budget::{Budget, Stop};
use mlua::{Function, Lua, MultiValue, Table, Value};
use std::rc::Rc;

/// `LUA_MAXCAPTURES`.
const MAX_CAPTURES: usize = 32;
/// `MAXCCALLS`: the recursion depth of one match.
const MAX_DEPTH: u32 = 200;
/// `SPECIALS`: a pattern without these is searched for as plain text.
const SPECIALS: &[u8] = b"^$*+?.([%-";

/// Why a pattern function stopped early.
enum Fail {
    /// A Lua error of the pattern library (raised as a string, without position).
    Error(String),
    /// The budget or the deadline ran out.
    Stop(Stop),
    /// An error of the Lua state itself (memory, a replacement function's error).
    Lua(mlua::Error),
}

impl From<Stop> for Fail {
    fn from(stop: Stop) -> Self {
        Fail::Stop(stop)
    }
}

impl From<mlua::Error> for Fail {
    fn from(error: mlua::Error) -> Self {
        Fail::Lua(error)
    }
}

fn error<T>(message: impl Into<String>) -> Result<T, Fail> {
    Err(Fail::Error(message.into()))
}

/// The length of a capture (`CAP_UNFINISHED`, `CAP_POSITION` or a length).
#[derive(Clone, Copy, PartialEq, Debug)]
enum Length {
    Unfinished,
    Position,
    Bytes(usize),
}

/// One capture's value.
#[derive(Clone, Copy, PartialEq, Debug)]
enum Capture {
    /// `src[start..end]`.
    Text(usize, usize),
    /// A position capture `()`: the 1-based index.
    Position(usize),
}

/// `MatchState`: one attempt of `pattern` against `source`.
struct Matcher<'a> {
    source: &'a [u8],
    pattern: &'a [u8],
    depth: u32,
    level: usize,
    captures: [(usize, Length); MAX_CAPTURES],
    budget: &'a Budget,
}

impl<'a> Matcher<'a> {
    fn new(source: &'a [u8], pattern: &'a [u8], budget: &'a Budget) -> Self {
        Matcher {
            source,
            pattern,
            depth: MAX_DEPTH,
            level: 0,
            captures: [(0, Length::Unfinished); MAX_CAPTURES],
            budget,
        }
    }

    /// `reprepstate`.
    fn reset(&mut self) {
        self.level = 0;
        self.depth = MAX_DEPTH;
    }

    /// The pattern byte at `p`, or 0 past its end (C reads the string's terminating zero).
    fn pat(&self, p: usize) -> u8 {
        self.pattern.get(p).copied().unwrap_or(0)
    }

    fn src(&self, s: usize) -> u8 {
        self.source.get(s).copied().unwrap_or(0)
    }

    fn charge(&self, cost: usize) -> Result<(), Fail> {
        Ok(self.budget.charge(cost as i64)?)
    }

    /// `classEnd`: the index after the single-character class at `p`.
    fn class_end(&self, p: usize) -> Result<usize, Fail> {
        let end = self.pattern.len();
        let first = self.pat(p);
        let mut p = p + 1;
        match first {
            b'%' => {
                if p >= end {
                    return error("malformed pattern (ends with '%')");
                }
                Ok(p + 1)
            }
            b'[' => {
                let start = p;
                if self.pat(p) == b'^' {
                    p += 1;
                }
                loop {
                    if p >= end {
                        return error("malformed pattern (missing ']')");
                    }
                    let c = self.pattern[p];
                    p += 1;
                    if c == b'%' && p < end {
                        p += 1;
                    }
                    if self.pat(p) == b']' {
                        break;
                    }
                }
                self.charge(p - start)?;
                Ok(p + 1)
            }
            _ => Ok(p),
        }
    }

    /// `matchbracketclass`: whether `c` is in the set from `p` (`[`) to `ec` (`]`).
    fn bracket(&self, c: u8, p: usize, ec: usize) -> Result<bool, Fail> {
        self.charge(ec.saturating_sub(p))?;
        let mut p = p;
        let mut sig = true;
        if self.pat(p + 1) == b'^' {
            sig = false;
            p += 1;
        }
        loop {
            p += 1;
            if p >= ec {
                return Ok(!sig);
            }
            let here = self.pattern[p];
            if here == b'%' {
                p += 1;
                if class(c, self.pat(p)) {
                    return Ok(sig);
                }
            } else if self.pat(p + 1) == b'-' && p + 2 < ec {
                p += 2;
                if here <= c && c <= self.pattern[p] {
                    return Ok(sig);
                }
            } else if here == c {
                return Ok(sig);
            }
        }
    }

    /// `singlematch`: whether the class at `p` (ending at `ep`) matches the byte at `s`.
    fn single(&self, s: usize, p: usize, ep: usize) -> Result<bool, Fail> {
        let Some(&c) = self.source.get(s) else {
            return Ok(false);
        };
        Ok(match self.pattern[p] {
            b'.' => true,
            b'%' => class(c, self.pat(p + 1)),
            b'[' => self.bracket(c, p, ep - 1)?,
            other => other == c,
        })
    }

    /// `matchbalance` (`%bxy` with `p` at `x`).
    fn balance(&self, s: usize, p: usize) -> Result<Option<usize>, Fail> {
        if p + 1 >= self.pattern.len() {
            return error("malformed pattern (missing arguments to '%b')");
        }
        if s >= self.source.len() || self.source[s] != self.pattern[p] {
            return Ok(None);
        }
        let (open, close) = (self.pattern[p], self.pattern[p + 1]);
        let mut depth = 1;
        for (i, &c) in self.source.iter().enumerate().skip(s + 1) {
            if c == close {
                depth -= 1;
                if depth == 0 {
                    self.charge(i - s)?;
                    return Ok(Some(i + 1));
                }
            } else if c == open {
                depth += 1;
            }
        }
        self.charge(self.source.len() - s)?;
        Ok(None)
    }

    fn max_expand(&mut self, s: usize, p: usize, ep: usize) -> Result<Option<usize>, Fail> {
        let mut i = 0;
        while self.single(s + i, p, ep)? {
            i += 1;
        }
        self.charge(i)?;
        loop {
            if let Some(end) = self.step(s + i, ep + 1)? {
                return Ok(Some(end));
            }
            if i == 0 {
                return Ok(None);
            }
            i -= 1;
        }
    }

    fn min_expand(&mut self, mut s: usize, p: usize, ep: usize) -> Result<Option<usize>, Fail> {
        loop {
            if let Some(end) = self.step(s, ep + 1)? {
                return Ok(Some(end));
            }
            if self.single(s, p, ep)? {
                s += 1;
            } else {
                return Ok(None);
            }
        }
    }

    fn start_capture(&mut self, s: usize, p: usize, what: Length) -> Result<Option<usize>, Fail> {
        if self.level >= MAX_CAPTURES {
            return error("too many captures");
        }
        self.captures[self.level] = (s, what);
        self.level += 1;
        let end = self.step(s, p)?;
        if end.is_none() {
            self.level -= 1;
        }
        Ok(end)
    }

    fn end_capture(&mut self, s: usize, p: usize) -> Result<Option<usize>, Fail> {
        let Some(l) = (0..self.level)
            .rev()
            .find(|&l| self.captures[l].1 == Length::Unfinished)
        else {
            return error("invalid pattern capture");
        };
        self.captures[l].1 = Length::Bytes(s - self.captures[l].0);
        let end = self.step(s, p)?;
        if end.is_none() {
            self.captures[l].1 = Length::Unfinished;
        }
        Ok(end)
    }

    /// `match_capture` (`%1`–`%9`, with `digit` the pattern's byte).
    fn back_reference(&self, s: usize, digit: u8) -> Result<Option<usize>, Fail> {
        let l = i32::from(digit) - i32::from(b'1');
        if l < 0 || l as usize >= self.level || self.captures[l as usize].1 == Length::Unfinished {
            return error(format!("invalid capture index %{}", l + 1));
        }
        let (init, length) = self.captures[l as usize];
        let Length::Bytes(len) = length else {
            return Ok(None);
        };
        self.charge(len)?;
        let fits = self.source.len() - s >= len
            && self.source[init..init + len] == self.source[s..s + len];
        Ok(fits.then_some(s + len))
    }

    /// `match`: the end of a match of `pattern[p..]` at `s`.
    fn step(&mut self, s: usize, p: usize) -> Result<Option<usize>, Fail> {
        if self.depth == 0 {
            return error("pattern too complex");
        }
        self.depth -= 1;
        let end = self.step_body(s, p);
        self.depth += 1;
        end
    }

    fn step_body(&mut self, mut s: usize, mut p: usize) -> Result<Option<usize>, Fail> {
        let end = self.pattern.len();
        loop {
            self.charge(1)?;
            if p >= end {
                return Ok(Some(s));
            }
            match self.pattern[p] {
                b'(' => {
                    return if self.pat(p + 1) == b')' {
                        self.start_capture(s, p + 2, Length::Position)
                    } else {
                        self.start_capture(s, p + 1, Length::Unfinished)
                    };
                }
                b')' => return self.end_capture(s, p + 1),
                b'$' if p + 1 == end => {
                    return Ok((s == self.source.len()).then_some(s));
                }
                b'%' if self.pat(p + 1) == b'b' => match self.balance(s, p + 2)? {
                    Some(after) => {
                        s = after;
                        p += 4;
                    }
                    None => return Ok(None),
                },
                b'%' if self.pat(p + 1) == b'f' => {
                    p += 2;
                    if self.pat(p) != b'[' {
                        return error("missing '[' after '%f' in pattern");
                    }
                    let ep = self.class_end(p)?;
                    let previous = if s == 0 { 0 } else { self.source[s - 1] };
                    if !self.bracket(previous, p, ep - 1)?
                        && self.bracket(self.src(s), p, ep - 1)?
                    {
                        p = ep;
                    } else {
                        return Ok(None);
                    }
                }
                b'%' if self.pat(p + 1).is_ascii_digit() => {
                    match self.back_reference(s, self.pat(p + 1))? {
                        Some(after) => {
                            s = after;
                            p += 2;
                        }
                        None => return Ok(None),
                    }
                }
                _ => {
                    let ep = self.class_end(p)?;
                    let suffix = self.pat(ep);
                    if !self.single(s, p, ep)? {
                        if matches!(suffix, b'*' | b'?' | b'-') {
                            p = ep + 1;
                            continue;
                        }
                        return Ok(None);
                    }
                    match suffix {
                        b'?' => {
                            if let Some(found) = self.step(s + 1, ep + 1)? {
                                return Ok(Some(found));
                            }
                            p = ep + 1;
                        }
                        b'+' => return self.max_expand(s + 1, p, ep),
                        b'*' => return self.max_expand(s, p, ep),
                        b'-' => return self.min_expand(s, p, ep),
                        _ => {
                            s += 1;
                            p = ep;
                        }
                    }
                }
            }
        }
    }

    /// `push_onecapture`'s value: capture `i`, or the whole match `s..e` when there is none.
    fn capture(&self, i: usize, s: usize, e: usize) -> Result<Capture, Fail> {
        if i >= self.level {
            if i == 0 {
                return Ok(Capture::Text(s, e));
            }
            return error(format!("invalid capture index %{}", i + 1));
        }
        let (init, length) = self.captures[i];
        match length {
            Length::Unfinished => error("unfinished capture"),
            Length::Position => Ok(Capture::Position(init + 1)),
            Length::Bytes(len) => Ok(Capture::Text(init, init + len)),
        }
    }

    /// `push_captures`: every capture, or the whole match when the pattern has none and
    /// `whole` is given.
    fn captures(&self, whole: Option<(usize, usize)>) -> Result<Vec<Capture>, Fail> {
        let (s, e) = whole.unwrap_or((0, 0));
        let count = if self.level == 0 && whole.is_some() {
            1
        } else {
            self.level
        };
        (0..count).map(|i| self.capture(i, s, e)).collect()
    }

    fn to_lua(&self, lua: &Lua, capture: Capture) -> mlua::Result<Value> {
        Ok(match capture {
            Capture::Text(s, e) => Value::String(lua.create_string(&self.source[s..e])?),
            Capture::Position(at) => Value::Integer(at as i64),
        })
    }
}

/// `match_class`: whether `c` is in class `%cl` (C locale).
fn class(c: u8, cl: u8) -> bool {
    let found = match cl.to_ascii_lowercase() {
        b'a' => c.is_ascii_alphabetic(),
        b'c' => c.is_ascii_control(),
        b'd' => c.is_ascii_digit(),
        b'g' => c.is_ascii_graphic(),
        b'l' => c.is_ascii_lowercase(),
        b'p' => c.is_ascii_punctuation(),
        // C's isspace: Rust's is_ascii_whitespace leaves out \v.
        b's' => c == b' ' || (b'\t'..=b'\r').contains(&c),
        b'u' => c.is_ascii_uppercase(),
        b'w' => c.is_ascii_alphanumeric(),
        b'x' => c.is_ascii_hexdigit(),
        b'z' => c == 0,
        _ => return cl == c,
    };
    if cl.is_ascii_uppercase() {
        !found
    } else {
        found
    }
}

/// `posrelat`: a 1-based position from `pos` (negative: from the end).
fn relative(pos: i64, len: usize) -> i64 {
    if pos >= 0 {
        pos
    } else if pos.unsigned_abs() > len as u64 {
        0
    } else {
        len as i64 + pos + 1
    }
}

/// The arguments of one call, checked as `luaL_check*` does.
struct Args<'a> {
    lua: &'a Lua,
    name: &'static str,
    values: Vec<Value>,
}

impl<'a> Args<'a> {
    fn bad(&self, n: usize, message: String) -> Fail {
        Fail::Error(format!("bad argument #{n} to '{}' ({message})", self.name))
    }

    fn type_error(&self, n: usize, expected: &str) -> Fail {
        let got = match self.values.get(n - 1) {
            None => "no value",
            Some(value) => value.type_name(),
        };
        self.bad(n, format!("{expected} expected, got {got}"))
    }

    fn string(&self, n: usize) -> Result<Vec<u8>, Fail> {
        let value = self.values.get(n - 1).cloned().unwrap_or(Value::Nil);
        match value {
            Value::String(s) => Ok(s.as_bytes().to_vec()),
            Value::Integer(_) | Value::Number(_) => match self.lua.coerce_string(value)? {
                Some(s) => Ok(s.as_bytes().to_vec()),
                None => Err(self.type_error(n, "string")),
            },
            _ => Err(self.type_error(n, "string")),
        }
    }

    fn optional_integer(&self, n: usize, default: i64) -> Result<i64, Fail> {
        let value = self.values.get(n - 1).cloned().unwrap_or(Value::Nil);
        match value {
            Value::Nil => Ok(default),
            Value::Integer(i) => Ok(i),
            other => match self.lua.coerce_integer(other.clone())? {
                Some(i) => Ok(i),
                None if self.lua.coerce_number(other)?.is_some() => {
                    Err(self.bad(n, "number has no integer representation".into()))
                }
                None => Err(self.type_error(n, "number")),
            },
        }
    }

    fn truthy(&self, n: usize) -> bool {
        !matches!(
            self.values.get(n - 1),
            None | Some(Value::Nil | Value::Boolean(false))
        )
    }
}

/// `true, values…` for the prelude's wrapper, `false, message` for an error it raises, or an
/// error of the Lua state (memory) passed through.
fn reply(
    lua: &Lua,
    budget: &Budget,
    outcome: Result<Vec<Value>, Fail>,
) -> mlua::Result<MultiValue> {
    match outcome {
        Ok(values) => Ok(std::iter::once(Value::Boolean(true))
            .chain(values)
            .collect()),
        Err(Fail::Lua(error)) => Err(error),
        Err(Fail::Error(message)) => failed(lua, message),
        Err(Fail::Stop(stop)) => {
            // The wrapper's `error(…, 2)` puts the caller's position in front, as here.
            budget.record(&stop.message(lua));
            failed(lua, stop.text())
        }
    }
}

fn failed(lua: &Lua, message: String) -> mlua::Result<MultiValue> {
    Ok(MultiValue::from_iter([
        Value::Boolean(false),
        Value::String(lua.create_string(message)?),
    ]))
}

/// `str_find_aux`: `find` (positions, then captures) or `match` (captures).
fn find_or_match(args: &Args, budget: &Budget, find: bool) -> Result<Vec<Value>, Fail> {
    let lua = args.lua;
    let source = args.string(1)?;
    let pattern = args.string(2)?;
    let init = relative(args.optional_integer(3, 1)?, source.len()).max(1);
    if init > source.len() as i64 + 1 {
        return Ok(vec![Value::Nil]);
    }
    let start = init as usize - 1;
    if find && (args.truthy(4) || !pattern.iter().any(|c| SPECIALS.contains(c))) {
        budget.charge(source.len().saturating_sub(start) as i64)?;
        let found = if pattern.is_empty() {
            Some(start)
        } else {
            memchr::memmem::find(&source[start..], &pattern).map(|at| start + at)
        };
        return Ok(match found {
            Some(at) => vec![
                Value::Integer(at as i64 + 1),
                Value::Integer((at + pattern.len()) as i64),
            ],
            None => vec![Value::Nil],
        });
    }
    let (anchor, body) = match pattern.first() {
        Some(b'^') => (true, &pattern[1..]),
        _ => (false, &pattern[..]),
    };
    let mut matcher = Matcher::new(&source, body, budget);
    let mut s = start;
    loop {
        matcher.reset();
        if let Some(end) = matcher.step(s, 0)? {
            let mut values = Vec::new();
            if find {
                values.push(Value::Integer(s as i64 + 1));
                values.push(Value::Integer(end as i64));
                for capture in matcher.captures(None)? {
                    values.push(matcher.to_lua(lua, capture)?);
                }
            } else {
                for capture in matcher.captures(Some((s, end)))? {
                    values.push(matcher.to_lua(lua, capture)?);
                }
            }
            return Ok(values);
        }
        s += 1;
        if s > source.len() || anchor {
            return Ok(vec![Value::Nil]);
        }
    }
}

/// `gmatch`'s iterator state.
struct Iteration {
    source: Vec<u8>,
    pattern: Vec<u8>,
    at: usize,
    last: Option<usize>,
}

impl Iteration {
    /// `gmatch_aux`: the next match's captures, or nothing at the end.
    fn next(&mut self, lua: &Lua, budget: &Budget) -> Result<Vec<Value>, Fail> {
        let mut matcher = Matcher::new(&self.source, &self.pattern, budget);
        let mut found = None;
        for s in self.at..=self.source.len() {
            matcher.reset();
            if let Some(end) = matcher.step(s, 0)? {
                if Some(end) != self.last {
                    let values = matcher
                        .captures(Some((s, end)))?
                        .into_iter()
                        .map(|c| matcher.to_lua(lua, c))
                        .collect::<mlua::Result<Vec<_>>>()?;
                    found = Some((end, values));
                    break;
                }
            }
        }
        Ok(match found {
            Some((end, values)) => {
                self.at = end;
                self.last = Some(end);
                values
            }
            None => {
                self.at = self.source.len() + 1;
                Vec::new()
            }
        })
    }
}

/// How `gsub` replaces a match (its third argument).
enum Replacement {
    Text(Vec<u8>),
    Table(Table),
    Function(Function),
}

/// `add_s`: the replacement text with `%0`–`%9` and `%%`.
fn expand(
    matcher: &Matcher,
    text: &[u8],
    s: usize,
    e: usize,
    out: &mut Vec<u8>,
) -> Result<(), Fail> {
    let mut i = 0;
    while i < text.len() {
        let c = text[i];
        i += 1;
        if c != b'%' {
            out.push(c);
            continue;
        }
        let next = text.get(i).copied().unwrap_or(0);
        i += 1;
        if !next.is_ascii_digit() {
            if next != b'%' {
                return error("invalid use of '%' in replacement string");
            }
            out.push(b'%');
        } else if next == b'0' {
            out.extend_from_slice(&matcher.source[s..e]);
        } else {
            match matcher.capture(usize::from(next - b'1'), s, e)? {
                Capture::Text(a, b) => out.extend_from_slice(&matcher.source[a..b]),
                Capture::Position(at) => out.extend_from_slice(at.to_string().as_bytes()),
            }
        }
    }
    Ok(())
}

/// `add_value`: the replacement of the match `s..e`.
fn replace(
    matcher: &Matcher,
    lua: &Lua,
    how: &Replacement,
    s: usize,
    e: usize,
    out: &mut Vec<u8>,
) -> Result<(), Fail> {
    let value = match how {
        Replacement::Text(text) => return expand(matcher, text, s, e, out),
        Replacement::Table(table) => {
            let key = matcher.to_lua(lua, matcher.capture(0, s, e)?)?;
            table.get::<Value>(key)?
        }
        Replacement::Function(function) => {
            let captures = matcher
                .captures(Some((s, e)))?
                .into_iter()
                .map(|c| matcher.to_lua(lua, c))
                .collect::<mlua::Result<MultiValue>>()?;
            function.call::<Value>(captures)?
        }
    };
    match value {
        Value::Nil | Value::Boolean(false) => out.extend_from_slice(&matcher.source[s..e]),
        Value::String(text) => out.extend_from_slice(&text.as_bytes()[..]),
        number @ (Value::Integer(_) | Value::Number(_)) => {
            if let Some(text) = lua.coerce_string(number)? {
                out.extend_from_slice(&text.as_bytes()[..]);
            }
        }
        other => {
            return error(format!(
                "invalid replacement value (a {})",
                other.type_name()
            ))
        }
    }
    Ok(())
}

/// `str_gsub`.
fn gsub(args: &Args, budget: &Budget) -> Result<Vec<Value>, Fail> {
    let lua = args.lua;
    let source = args.string(1)?;
    let pattern = args.string(2)?;
    let max = args.optional_integer(4, source.len() as i64 + 1)?;
    let how = match args.values.get(2) {
        Some(Value::String(s)) => Replacement::Text(s.as_bytes().to_vec()),
        Some(Value::Integer(_) | Value::Number(_)) => Replacement::Text(args.string(3)?),
        Some(Value::Table(t)) => Replacement::Table(t.clone()),
        Some(Value::Function(f)) => Replacement::Function(f.clone()),
        _ => return Err(args.bad(3, "string/function/table expected".into())),
    };
    let (anchor, body) = match pattern.first() {
        Some(b'^') => (true, &pattern[1..]),
        _ => (false, &pattern[..]),
    };
    let mut matcher = Matcher::new(&source, body, budget);
    let mut out = Vec::new();
    let mut s = 0;
    let mut last = None;
    let mut count = 0i64;
    while count < max {
        matcher.reset();
        match matcher.step(s, 0)? {
            Some(e) if Some(e) != last => {
                count += 1;
                replace(&matcher, lua, &how, s, e, &mut out)?;
                s = e;
                last = Some(e);
            }
            _ if s < source.len() => {
                out.push(source[s]);
                s += 1;
            }
            _ => break,
        }
        if anchor {
            break;
        }
    }
    out.extend_from_slice(&source[s..]);
    budget.charge(out.len() as i64 / 64)?;
    Ok(vec![
        Value::String(lua.create_string(&out)?),
        Value::Integer(count),
    ])
}

fn args<'a>(lua: &'a Lua, name: &'static str, values: MultiValue) -> Args<'a> {
    Args {
        lua,
        name,
        values: values.into_iter().collect(),
    }
}

/// The four functions, for the prelude to wrap (`find`, `match`, `gmatch`, `gsub`).
pub(crate) fn functions(
    lua: &Lua,
    budget: Rc<Budget>,
) -> mlua::Result<Vec<(&'static str, Function)>> {
    let find_budget = budget.clone();
    let find = lua.create_function(move |lua, values: MultiValue| {
        reply(
            lua,
            &find_budget,
            find_or_match(&args(lua, "find", values), &find_budget, true),
        )
    })?;
    let match_budget = budget.clone();
    let matches = lua.create_function(move |lua, values: MultiValue| {
        reply(
            lua,
            &match_budget,
            find_or_match(&args(lua, "match", values), &match_budget, false),
        )
    })?;
    let gsub_budget = budget.clone();
    let gsub = lua.create_function(move |lua, values: MultiValue| {
        reply(
            lua,
            &gsub_budget,
            gsub(&args(lua, "gsub", values), &gsub_budget),
        )
    })?;
    let gmatch = lua.create_function(move |lua, values: MultiValue| {
        let call = args(lua, "gmatch", values);
        let strings = call.string(1).and_then(|s| Ok((s, call.string(2)?)));
        let (source, pattern) = match strings {
            Ok(strings) => strings,
            Err(fail) => return reply(lua, &budget, Err(fail)),
        };
        let mut iteration = Iteration {
            source,
            pattern,
            at: 0,
            last: None,
        };
        let shared = budget.clone();
        let next = lua.create_function_mut(move |lua, ()| {
            let values = iteration.next(lua, &shared);
            reply(lua, &shared, values)
        })?;
        reply(lua, &budget, Ok(vec![Value::Function(next)]))
    })?;
    Ok(vec![
        ("find", find),
        ("match", matches),
        ("gmatch", gmatch),
        ("gsub", gsub),
    ])
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Calls the C function `string.NAME` and the Rust one (wrapped as the prelude wraps them)
    /// with the same arguments; each outcome is written out as text (`gmatch`: every match).
    const HARNESS: &str = r##"
local rs = ...
local function unwrap(ok, ...)
  if ok then return ... end
  error((...), 2)
end
local rust = {
  find = function(...) return unwrap(rs.find(...)) end,
  match = function(...) return unwrap(rs.match(...)) end,
  gsub = function(...) return unwrap(rs.gsub(...)) end,
  gmatch = function(...)
    local next_match = unwrap(rs.gmatch(...))
    return function() return unwrap(next_match()) end
  end,
}
local function show(ok, ...)
  local out = { tostring(ok) }
  for i = 1, select("#", ...) do
    local v = select(i, ...)
    out[#out + 1] = (math.type(v) or type(v)) .. ":" .. tostring(v)
  end
  return table.concat(out, "|")
end
local function all(f, ...)
  local it = f(...)
  local out = {}
  for _ = 1, 50 do
    local packed = table.pack(it())
    if packed[1] == nil then break end
    out[#out + 1] = show(true, table.unpack(packed, 1, packed.n))
  end
  return table.concat(out, " ; ")
end
return function(name, ...)
  if name == "gmatch" then
    return show(pcall(all, string.gmatch, ...)), show(pcall(all, rust.gmatch, ...))
  end
  return show(pcall(string[name], ...)), show(pcall(rust[name], ...))
end
"##;

    fn harness(budget: Rc<Budget>) -> (Lua, Function) {
        let lua = Lua::new();
        let table = lua.create_table().unwrap();
        for (name, function) in functions(&lua, budget).unwrap() {
            table.set(name, function).unwrap();
        }
        let compare: Function = lua.load(HARNESS).call(table).unwrap();
        (lua, compare)
    }

    const TOKENS: &[&str] = &[
        "a", "b", "1", " ", ".", "%a", "%A", "%c", "%d", "%D", "%g", "%l", "%p", "%s", "%S", "%u",
        "%w", "%W", "%x", "%z", "%.", "%%", "[ab]", "[^a]", "[a-c]", "[%d_]", "[%]]", "[]", "[",
        "]", "%b()", "%bab", "%b", "%f[%w]", "%f[^a]", "%f", "(", ")", "()", "%1", "%2", "%0", "*",
        "+", "-", "?", "^", "$", "%", "(a*)", "(.-)b",
    ];

    fn pattern() -> impl Strategy<Value = String> {
        prop::collection::vec(prop::sample::select(TOKENS), 0..7).prop_map(|t| t.concat())
    }

    fn subject() -> impl Strategy<Value = String> {
        let bytes: Vec<char> = "ab1 ()_.A%\0-[]\n".chars().collect();
        prop::collection::vec(prop::sample::select(bytes), 0..10)
            .prop_map(|c| c.into_iter().collect())
    }

    fn replacement() -> impl Strategy<Value = String> {
        prop::collection::vec(
            prop::sample::select(&["x", "%0", "%1", "%2", "%%", "%", "-"][..]),
            0..4,
        )
        .prop_map(|t| t.concat())
    }

    fn same(compare: &Function, name: &str, args: impl mlua::IntoLuaMulti) {
        let (c, rust): (String, String) = compare.call((name, args)).unwrap();
        assert_eq!(c, rust, "string.{name}");
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(3000))]

        #[test]
        fn the_rust_functions_give_what_the_c_ones_give(
            s in subject(),
            p in pattern(),
            init in prop::option::of(-12i64..14),
            plain in any::<bool>(),
            text in replacement(),
            kind in 0..3u8,
            max in prop::option::of(0i64..4),
        ) {
            let budget = Rc::new(Budget::default());
            budget.reset(u64::MAX);
            let (lua, compare) = harness(budget);
            same(&compare, "find", (s.as_str(), p.as_str(), init, plain));
            same(&compare, "match", (s.as_str(), p.as_str(), init));
            same(&compare, "gmatch", (s.as_str(), p.as_str()));
            let replacement: Value = match kind {
                0 => Value::String(lua.create_string(&text).unwrap()),
                1 => lua.load("return { a = '<A>', b = false, [''] = 1.5, [3] = 'three', ['1'] = {} }").eval().unwrap(),
                _ => lua.load("return function(first, ...) if first == 'b' then return nil end return (first or '?') .. select('#', ...) end").eval().unwrap(),
            };
            same(&compare, "gsub", (s.as_str(), p.as_str(), replacement, max));
        }
    }

    #[test]
    fn a_backtracking_pattern_runs_out_of_budget() {
        let budget = Rc::new(Budget::default());
        budget.reset(1_000_000);
        let (lua, _) = harness(budget.clone());
        let rs: Table = lua.create_table().unwrap();
        for (name, function) in functions(&lua, budget.clone()).unwrap() {
            rs.set(name, function).unwrap();
        }
        lua.globals().set("rs", rs).unwrap();
        let started = std::time::Instant::now();
        let (ok, message): (bool, String) = lua
            .load(r#"return rs.find(string.rep("a", 5000), string.rep("a*", 30) .. "b")"#)
            .eval()
            .unwrap();
        assert!(!ok);
        assert!(
            message.contains(super::super::INSTRUCTION_LIMIT),
            "{message}"
        );
        assert!(
            started.elapsed().as_secs_f64() < 5.0,
            "{:?}",
            started.elapsed()
        );
    }

    #[test]
    fn classes_follow_the_c_locale() {
        assert!(class(0x0b, b's'), "\\v is a space in C");
        assert!(!class(0xe9, b'a') && class(0xe9, b'A'));
        assert!(class(b'%', b'p') && !class(b'_', b'w'));
        assert!(class(b'.', b'.'), "a non-letter class is itself");
    }
}
