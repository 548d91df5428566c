//! The names a robot script sees besides the robot API (spec §7.8): Lua 5.3's standard library
//! with signatures, and the parts of it the robot's sandbox removes. Hovers, completion,
//! signature help and the undefined-global check (LF3108) read this one table.

/// A global function or library of Lua 5.3, or a member of a library (`string.format`).
#[derive(Debug)]
pub struct StdName {
    /// `print`, `string`, `string.format`.
    pub name: &'static str,
    /// The call signature (`string.format(fmt, ...)`); a library has none.
    pub signature: Option<&'static str>,
    pub doc: &'static str,
}

const fn f(name: &'static str, signature: &'static str, doc: &'static str) -> StdName {
    StdName {
        name,
        signature: Some(signature),
        doc,
    }
}

const fn lib(name: &'static str, doc: &'static str) -> StdName {
    StdName {
        name,
        signature: None,
        doc,
    }
}

/// Lua 5.3's standard names that robot scripts have (the sandboxed ones are in [`SANDBOXED`]).
pub const STD: &[StdName] = &[
    f(
        "assert",
        "assert(v [, message])",
        "Raises an error when `v` is false or nil; returns its arguments.",
    ),
    f(
        "error",
        "error(message [, level])",
        "Raises an error with `message`.",
    ),
    f(
        "getmetatable",
        "getmetatable(object)",
        "The metatable of `object`, or nil.",
    ),
    f(
        "ipairs",
        "ipairs(t)",
        "Iterates `t[1]`, `t[2]`, … up to the first nil.",
    ),
    f(
        "next",
        "next(table [, index])",
        "The next key and value of `table` after `index`.",
    ),
    f("pairs", "pairs(t)", "Iterates every key and value of `t`."),
    f(
        "pcall",
        "pcall(f, ...)",
        "Calls `f` in protected mode: `true, results…` or `false, error`.",
    ),
    f(
        "rawequal",
        "rawequal(v1, v2)",
        "Whether `v1` equals `v2`, without metamethods.",
    ),
    f(
        "rawget",
        "rawget(table, index)",
        "`table[index]` without metamethods.",
    ),
    f(
        "rawlen",
        "rawlen(v)",
        "The length of `v` without metamethods.",
    ),
    f(
        "rawset",
        "rawset(table, index, value)",
        "`table[index] = value` without metamethods.",
    ),
    f(
        "select",
        "select(index, ...)",
        "The arguments after `index`, or their count with `'#'`.",
    ),
    f(
        "setmetatable",
        "setmetatable(table, metatable)",
        "Sets the metatable of `table`.",
    ),
    f(
        "tonumber",
        "tonumber(e [, base])",
        "`e` as a number, or nil.",
    ),
    f("tostring", "tostring(v)", "`v` as a string."),
    f(
        "type",
        "type(v)",
        "The type of `v` as a string (`\"number\"`, `\"table\"`, …).",
    ),
    f(
        "xpcall",
        "xpcall(f, msgh, ...)",
        "Like `pcall`, with a message handler.",
    ),
    f(
        "collectgarbage",
        "collectgarbage([opt [, arg]])",
        "Controls the garbage collector.",
    ),
    lib("_G", "The table of global variables."),
    lib("_VERSION", "The running Lua version, `\"Lua 5.3\"`."),
    lib(
        "coroutine",
        "Coroutines: `create`, `resume`, `yield`, `status`, `wrap`, `isyieldable`, `running`.",
    ),
    lib(
        "math",
        "Mathematical functions: `abs`, `floor`, `sqrt`, `sin`, `pi`, `huge`, …",
    ),
    lib(
        "string",
        "String functions: `format`, `sub`, `find`, `gsub`, `len`, `rep`, …",
    ),
    lib(
        "table",
        "Table functions: `insert`, `remove`, `concat`, `sort`, `unpack`, `pack`.",
    ),
    lib(
        "utf8",
        "UTF-8 functions: `char`, `charpattern`, `codepoint`, `len`, `offset`, `codes`.",
    ),
    f("math.abs", "math.abs(x)", "The absolute value of `x`."),
    f(
        "math.ceil",
        "math.ceil(x)",
        "The smallest integer not below `x`.",
    ),
    f(
        "math.floor",
        "math.floor(x)",
        "The largest integer not above `x`.",
    ),
    f(
        "math.fmod",
        "math.fmod(x, y)",
        "The remainder of `x / y` rounded towards zero.",
    ),
    f("math.max", "math.max(x, ...)", "The largest argument."),
    f("math.min", "math.min(x, ...)", "The smallest argument."),
    f("math.sqrt", "math.sqrt(x)", "The square root of `x`."),
    f("math.sin", "math.sin(x)", "The sine of `x` (radians)."),
    f("math.cos", "math.cos(x)", "The cosine of `x` (radians)."),
    f("math.tan", "math.tan(x)", "The tangent of `x` (radians)."),
    f(
        "math.asin",
        "math.asin(x)",
        "The arc sine of `x` (radians).",
    ),
    f(
        "math.acos",
        "math.acos(x)",
        "The arc cosine of `x` (radians).",
    ),
    f(
        "math.atan",
        "math.atan(y [, x])",
        "The arc tangent of `y / x` (radians).",
    ),
    f("math.exp", "math.exp(x)", "e to the power `x`."),
    f("math.log", "math.log(x [, base])", "The logarithm of `x`."),
    f(
        "math.modf",
        "math.modf(x)",
        "The integral and fractional parts of `x`.",
    ),
    f(
        "math.random",
        "math.random([m [, n]])",
        "A pseudo-random number.",
    ),
    f(
        "math.randomseed",
        "math.randomseed(x)",
        "Seeds the pseudo-random generator.",
    ),
    f(
        "math.tointeger",
        "math.tointeger(x)",
        "`x` as an integer, or nil.",
    ),
    f(
        "math.type",
        "math.type(x)",
        "`\"integer\"`, `\"float\"` or nil.",
    ),
    f(
        "math.ult",
        "math.ult(m, n)",
        "Whether `m < n` as unsigned integers.",
    ),
    f("math.rad", "math.rad(x)", "`x` degrees in radians."),
    f("math.deg", "math.deg(x)", "`x` radians in degrees."),
    lib("math.pi", "π."),
    lib("math.huge", "A value larger than any number."),
    lib("math.maxinteger", "The largest integer."),
    lib("math.mininteger", "The smallest integer."),
    f(
        "string.byte",
        "string.byte(s [, i [, j]])",
        "The codes of the characters `s[i..j]`.",
    ),
    f(
        "string.char",
        "string.char(...)",
        "The string of the given character codes.",
    ),
    f(
        "string.find",
        "string.find(s, pattern [, init [, plain]])",
        "Where `pattern` first matches in `s`.",
    ),
    f(
        "string.format",
        "string.format(formatstring, ...)",
        "Formats its arguments like C's `printf`.",
    ),
    f(
        "string.gmatch",
        "string.gmatch(s, pattern)",
        "Iterates the matches of `pattern` in `s`.",
    ),
    f(
        "string.gsub",
        "string.gsub(s, pattern, repl [, n])",
        "`s` with matches of `pattern` replaced.",
    ),
    f("string.len", "string.len(s)", "The length of `s` in bytes."),
    f("string.lower", "string.lower(s)", "`s` in lower case."),
    f(
        "string.match",
        "string.match(s, pattern [, init])",
        "The captures of the first match.",
    ),
    f(
        "string.rep",
        "string.rep(s, n [, sep])",
        "`n` copies of `s`.",
    ),
    f("string.reverse", "string.reverse(s)", "`s` reversed."),
    f(
        "string.sub",
        "string.sub(s, i [, j])",
        "The substring `s[i..j]`.",
    ),
    f("string.upper", "string.upper(s)", "`s` in upper case."),
    f(
        "string.pack",
        "string.pack(fmt, v1, ...)",
        "The values packed in binary form.",
    ),
    f(
        "string.unpack",
        "string.unpack(fmt, s [, pos])",
        "The values packed in `s`.",
    ),
    f(
        "string.packsize",
        "string.packsize(fmt)",
        "The size of a `string.pack` result.",
    ),
    f(
        "table.concat",
        "table.concat(list [, sep [, i [, j]]])",
        "The items of `list` joined by `sep`.",
    ),
    f(
        "table.insert",
        "table.insert(list, [pos,] value)",
        "Inserts `value` into `list`.",
    ),
    f(
        "table.move",
        "table.move(a1, f, e, t [, a2])",
        "Moves items of `a1` into `a2`.",
    ),
    f(
        "table.pack",
        "table.pack(...)",
        "A table of the arguments with `n` set.",
    ),
    f(
        "table.remove",
        "table.remove(list [, pos])",
        "Removes and returns an item of `list`.",
    ),
    f(
        "table.sort",
        "table.sort(list [, comp])",
        "Sorts `list` in place.",
    ),
    f(
        "table.unpack",
        "table.unpack(list [, i [, j]])",
        "The items of `list` as values.",
    ),
    f(
        "coroutine.create",
        "coroutine.create(f)",
        "A new coroutine running `f`.",
    ),
    f(
        "coroutine.resume",
        "coroutine.resume(co, ...)",
        "Starts or continues `co`.",
    ),
    f(
        "coroutine.yield",
        "coroutine.yield(...)",
        "Suspends the running coroutine.",
    ),
    f(
        "coroutine.status",
        "coroutine.status(co)",
        "The status of `co`.",
    ),
    f(
        "coroutine.wrap",
        "coroutine.wrap(f)",
        "A function resuming a new coroutine.",
    ),
    f(
        "coroutine.isyieldable",
        "coroutine.isyieldable()",
        "Whether the running coroutine can yield.",
    ),
    f(
        "coroutine.running",
        "coroutine.running()",
        "The running coroutine.",
    ),
    f(
        "utf8.char",
        "utf8.char(...)",
        "The UTF-8 string of the given code points.",
    ),
    f(
        "utf8.codepoint",
        "utf8.codepoint(s [, i [, j]])",
        "The code points of `s[i..j]`.",
    ),
    f(
        "utf8.len",
        "utf8.len(s [, i [, j]])",
        "The number of UTF-8 characters.",
    ),
    f(
        "utf8.offset",
        "utf8.offset(s, n [, i])",
        "The byte position of character `n`.",
    ),
    f(
        "utf8.codes",
        "utf8.codes(s)",
        "Iterates the code points of `s`.",
    ),
    lib("utf8.charpattern", "The pattern of one UTF-8 character."),
    f(
        "os.time",
        "os.time([table])",
        "The current time (the virtual clock under `lfc run`).",
    ),
    f(
        "os.clock",
        "os.clock()",
        "Processor time in seconds (the virtual clock under `lfc run`).",
    ),
];

/// Names Lua 5.3 has that the robot's sandbox removes (spec §7.8: a robot script cannot reach
/// the host). `os.time` and `os.clock` stay.
pub const SANDBOXED: &[&str] = &[
    "io",
    "os",
    "debug",
    "package",
    "require",
    "load",
    "loadfile",
    "loadstring",
    "dofile",
];

/// The members of `os` the sandbox keeps.
pub const OS_KEPT: &[&str] = &["time", "clock"];

/// The standard name `name` (`print` is the robot's, in lf-check's built-ins).
pub fn std_name(name: &str) -> Option<&'static StdName> {
    STD.iter().find(|s| s.name == name)
}

/// A global of the standard library (not a member such as `string.format`).
pub fn is_std_global(name: &str) -> bool {
    !name.contains('.') && std_name(name).is_some()
}

/// The members of library `library` (`string` → `format`, `sub`, …).
pub fn members(library: &str) -> impl Iterator<Item = &'static StdName> + '_ {
    STD.iter().filter(move |s| {
        s.name
            .strip_prefix(library)
            .and_then(|rest| rest.strip_prefix('.'))
            .is_some()
    })
}

pub fn is_sandboxed(name: &str) -> bool {
    SANDBOXED.contains(&name)
}
