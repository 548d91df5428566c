//! The one table of diagnostic codes: default severity, message template and a failing example
//! (spec §4.5). Docs and `lfc explain` are generated from it; call sites format the template.

use crate::diagnostic::Severity;
use serde::Serialize;

macro_rules! codes {
    ($($code:ident $sev:ident $template:literal $example:literal;)*) => {
        /// A stable diagnostic code such as `LF1006`.
        #[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
        pub enum Code { $($code,)* }

        impl Code {
            /// Every code, in numeric order.
            pub const ALL: &'static [Code] = &[$(Code::$code,)*];

            /// `"LF1006"`.
            pub fn as_str(self) -> &'static str {
                match self { $(Code::$code => stringify!($code),)* }
            }

            /// The severity used when configuration does not override it.
            pub fn default_severity(self) -> Severity {
                match self { $(Code::$code => Severity::$sev,)* }
            }

            /// The message template of the spec, `{x}` marking placeholders.
            pub fn template(self) -> &'static str {
                match self { $(Code::$code => $template,)* }
            }

            /// A short input that triggers the diagnostic.
            pub fn example(self) -> &'static str {
                match self { $(Code::$code => $example,)* }
            }
        }
    };
}

codes! {
    // §4.5.1 Syntax
    LF0001 Error "file is not valid UTF-8" "byte 0xFF";
    LF0002 Error "script block is never closed with `}@`" "entry @{ f()";
    LF0003 Error "string not closed before the end of the line" "x == \"a";
    LF0004 Error "unknown escape `\\{c}`" "\"a\\q\"";
    LF0005 Error "malformed number `{text}`" "0x1F, 3px";
    LF0006 Error "a number starts with a digit: write `0{text}`" ".5";
    LF0007 Error "unexpected character `{c}`{hint}" "a = 1, 'x'";
    LF0008 Error "`<-` in an expression; write `< -`" "port p x<-1";
    LF0010 Error "expected {expected}, found {found}" "Foo { port }";
    LF0011 Error "expected `;` after {what}" "{ float x }";
    LF0012 Error "`{open}` is never closed" "Foo { port p true";
    LF0013 Error "only one root state per file" "A {} B {}";
    LF0014 Error "file contains no state" "(empty file)";
    LF0015 Error "port `{p}` needs a condition" "s { port done }";
    LF0016 Error "action needs a condition" "action @{ f() }@";
    LF0017 Error "{element} is not allowed {where}" "l <- lib { entry @{}@ }";
    LF0018 Error "keyword `{kw}` cannot name a state" "exit <- reset_errors_library {}";
    LF0019 Error "only names and member paths can be called" "(f)(1)";
    LF0020 Warning "script given as a string; use `@{ … }@`" "entry \"f()\"";
    LF0021 Error "anonymous states are not supported yet" "} where { port done true }";
    LF0022 Error "`require` lines are legacy syntax" "require fe_lib";
    LF0023 Error "nesting is deeper than {limit} levels" "200000 nested (";
    LF0024 Error "`-->` must precede a child" "--> port p true";
    LF0025 Error "array length must be a whole number" "[2.5]float x;";
    // §4.5.2 Names and structure
    LF1001 Error "root `{name}` must be named like its file `{stem}`" "hello.lf: HelloWorld {…}";
    LF1002 Error "file name `{stem}` is not a valid state name" "my-app.lf";
    LF1003 Error "`{parent}` already has a child `{name}`" "two children a";
    LF1004 Error "`{s}` has more than one first child" "--> a {…} --> b {…}";
    LF1005 Error "`{s}` has children but none is marked `-->`" "r { port p true  a { port q true } }";
    LF1006 Error "`{t}` is not a sibling of `{s}`" "port ok true -> nowhere";
    LF1007 Error "barrier target `{t}` is not a sibling" "barrier b { -> nowhere }";
    LF1008 Error "port `{p}` is declared twice" "port ok a  port ok b";
    LF1009 Error "`{element}` is given twice in `{s}`" "two entry";
    LF1010 Error "`{s}` has no child `{x}`" "child(\"nope\").port(\"a\")";
    LF1011 Error "`{x}` has no port `{p}`; it has {list}" "child(\"wait\").port(\"sucess\")";
    LF1012 Warning "`{x}` is never activated (not first, no port or barrier leads to it)" "an untargeted child";
    LF1013 Hint "port `{p}` can never fire" "port Error false";
    LF1014 Hint "child name is not a string literal; not checked" "child(parameter.n)";
    LF1015 Warning "unknown name `{n}`" "port ok foo > 1";
    LF1016 Error "`{p}` is not a port of `{target}`; it has {list}" "w <- fe_lib_robot__wait { port done -> x }";
    LF1017 Error "port `{p}` of `{x}` is connected twice" "port ok -> a  port ok -> b";
    LF1018 Error "names must start with a letter" "_tmp {…}";
    LF1019 Warning "barrier `{b}` starts nothing" "barrier b {}";
    LF1020 Hint "`port {p}` without `->` only checks that the port exists" "l <- lib { port success }";
    // §4.5.3 Types
    LF2001 Error "`{T}` has no field `{f}`" "where { widht: 0.1; }";
    LF2002 Warning "the parameter of `{x}` lacks {fields}; rejected when run" "{ width: 0.1; } for {float width; float speed;}";
    LF2003 Error "expected `{T}`, found `{U}`" "duration: \"5\" for float";
    LF2004 Error "`{n}` is not whole but `{path}` is `int`" "K_x: [1.5, …] for [6]int";
    LF2005 Hint "`{n}` is float-spelled but `{path}` is `int`" "mode: 2.0";
    LF2006 Error "`{path}` needs {N} items, found {M}" "[0.01, 0.01] for [3]float";
    LF2007 Warning "float value for `int` `{path}`; fails unless whole" "float field into int";
    LF2008 Hint "length of `{path}` cannot be checked" "[]float into [3]float";
    LF2009 Warning "`{s}` declares no resultType; its result stays empty" "port done result ~= nil";
    LF2010 Error "`{T}` has no field `{f}`" "parameter.tolerence";
    LF2011 Error "`{path}` is `{T}`; {op} is not possible" "parameter.duration.x";
    LF2012 Error "array length must be at least 1" "[0]float x;";
    LF2013 Error "field `{f}` is declared twice" "{ float a; int a; }";
    LF2014 Error "field `{f}` is given twice" "{ a: 1; a: 2; }";
    LF2015 Error "root defaults must be constants" "root where { t: parameter.x; }";
    LF2016 Warning "index {i} is outside 1..{N}" "parameter.pose[0]";
    LF2017 Hint "condition is always true" "port p \"yes\"";
    LF2018 Error "a value for interface `{path}` must be `{ state: \"<machine>\"; parameter: … }`" "get_name_state: \"jane\"";
    LF2019 Error "`{m}` does not fulfil `{path}`: {reason}" "machine lacks port done";
    LF2020 Warning "comparing `{T}` with `{U}`" "parameter.duration == \"5\"";
    LF2021 Warning "operator `{op}` is not known to the core" "a % 2 == 0";
    // §4.5.4 Lua
    LF3001 Error "Lua: {message}" "entry @{ if x then }@";
    LF3002 Error "`<{attr}>` needs Lua 5.4; the robot runs Lua 5.3.5, which rejects it" "local x <const> = 1";
    LF3003 Hint "field `{f}` is a Lua keyword; scripts need `parameter[\"{f}\"]`" "parameterType { float end; }";
    LF3004 Hint "empty script" "entry @{ }@";
    LF3101 Warning "`{path}` has no field `{f}`" "parameter.widht";
    LF3102 Warning "`{path}` is read-only: assigning to it fails on the robot" "parameter.width = 1";
    LF3103 Warning "`{state}` has no child `{x}`" "child(\"clsoe\")";
    LF3104 Warning "child `{x}` has no port `{p}`" "child(\"close\").port(\"don\")";
    LF3105 Warning "this table for `{path}` lacks the field(s) {f}, which are declared" "setResult({ grasped = true })";
    LF3106 Warning "`{path}` has no field `{f}`" "setResult({ grasped = true, widht = 1 })";
    LF3107 Warning "`{path}` is `{T}`, but this is {kind}" "setResult({ grasped = \"yes\" })";
    LF3108 Warning "`{name}` is not defined: no script of this file sets it and Lua has no such global" "prnt(\"hi\")";
    LF3109 Warning "the format uses `%{n}` but {m} argument(s) follow it" "printf(\"%1 of %2\", done)";
    LF3110 Warning "`{name}` is not available on the robot: scripts cannot reach the host" "io.write(\"x\")";
    LF3111 Warning "`parent` is reserved; its meaning is unknown and using it fails at run time" "parent.result";
    LF3112 Warning "service `{s}` has no {operation|event} `{o}` (its descriptors give {names})" "service(\"gripper\").operation(\"grsp\")";
    LF3113 Warning "RaceCom descriptor: {message}" "{ flot x; } result;";
    // §4.5.5 Desk apps and clientData
    LF4001 Error "{kind} `{root}` needs a port `{port}`" "app with port success …";
    LF4002 Error "{kind} needs a `name`" "the docs' Timer example";
    LF4003 Warning "type `{v}` is neither \"app\" nor \"group\"; Desk rules not applied" "type: \"skill\"";
    LF4004 Hint "`{k}` is not a known clientData field" "colour: \"red\"";
    LF4005 Error "`{k}` must be {expected}" "hiddenInLibrary: \"yes\"";
    LF4006 Error "group `{root}` needs `containers`" "type: \"group\" alone";
    LF4007 Warning "`containers` is only used by groups" "containers on an app";
    LF4008 Error "container path {path} does not name a state" "[[\"bdy\"]]";
    LF4009 Error "container `{s}` needs ports `Success` and `Error`" "--> body { port done true }";
    LF4010 Warning "clientData on a child is not used by Desk" "--> a { clientData {…} … }";
    LF4011 Error "clientData key `{k}` is given twice" "name: \"a\"; name: \"b\";";
    LF4012 Hint "`{feature}` is experimental" "executionDashboard, wrapper";
    LF4013 Warning "resource `{path}` is not in `resources/` of `{b}`" "missing bundles/ride_tutorial/logo.svg";
    // §4.5.6 Bundles, manifests, links
    LF5001 Error "bundle `{b}` has no manifest.json" "sources/ only";
    LF5002 Error "manifest.json is not valid JSON: {detail}" "{\"version\": \"1\",}";
    LF5003 Error "manifest.json must hold an object" "[]";
    LF5004 Error "`version` must be a string" "{\"version\": 1.0}";
    LF5005 Error "`version` must be dotted numbers `^[0-9]+(\\.[0-9]+)*$`" "\"1.0-beta\"";
    LF5006 Error "`name` `{n}` differs from the folder name `{f}`" "folder tutorial, \"name\": \"Tutorial\"";
    LF5007 Error "`dependencies` must be an array of strings" "\"dependencies\": \"fe_lib_robot\"";
    LF5008 Warning "unknown manifest key `{k}`" "\"deps\": []";
    LF5009 Warning "cannot find state machine `{t}` (searched {places})" "x <- move_velocity {}";
    LF5010 Warning "`{t}` is from bundle `{b2}`, not a dependency of `{b}`" "plug_in_fci_app.lf → convert_safety";
    LF5011 Warning "`{t}` is defined by {list}; using `{chosen}`" "two sources/wait.lf";
    LF5012 Error "link cycle: {chain}" "a.lf: x <- b {}; b.lf: y <- a {}";
    LF5013 Warning "`{file}` is ignored: only `sources/*.lf` compile" "sources/notes.txt";
    LF5014 Warning "library `{file}` cannot be read: {detail}" "truncated .bundle";
    LF5015 Warning "dependency `{d}` not found" "[\"fe_lib_robto\"]";
    LF5016 Error "{construct} cannot be compiled yet" "a state interface type";
    LF5017 Warning "bundle `{b}` depends on itself" "a listing \"a\"";
}

impl Code {
    /// Parses `"LF1006"` (case-insensitive).
    pub fn parse(text: &str) -> Option<Code> {
        Code::ALL
            .iter()
            .copied()
            .find(|code| code.as_str().eq_ignore_ascii_case(text))
    }
}

impl std::fmt::Display for Code {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl Serialize for Code {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.as_str())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_are_sorted_and_unique() {
        let names: Vec<&str> = Code::ALL.iter().map(|c| c.as_str()).collect();
        let mut sorted = names.clone();
        sorted.sort();
        sorted.dedup();
        assert_eq!(names, sorted);
    }

    #[test]
    fn parse_round_trips() {
        for &code in Code::ALL {
            assert_eq!(Code::parse(code.as_str()), Some(code));
        }
        assert_eq!(Code::parse("lf1006"), Some(Code::LF1006));
        assert_eq!(Code::parse("LF9999"), None);
    }
}
