//! The one table of diagnostic codes: default severity, title, message template and a failing
//! example (spec §4.5). Docs, the book's diagnostics pages and `lfc explain` are generated from
//! it; call sites format the template.

use crate::diagnostic::Severity;
use serde::Serialize;

macro_rules! codes {
    ($($code:ident $sev:ident $title:literal $template:literal $example:literal;)*) => {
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

            /// What the code is about, in words ("Transition target is not a sibling"): the
            /// heading of its explanation, where the template's placeholders would read badly.
            pub fn title(self) -> &'static str {
                match self { $(Code::$code => $title,)* }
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
    LF0001 Error "File is not UTF-8" "file is not valid UTF-8" "byte 0xFF";
    LF0002 Error "Unclosed script block" "script block is never closed with `}@`" "entry @{ f()";
    LF0003 Error "Unclosed string" "string not closed before the end of the line" "x == \"a";
    LF0004 Error "Unknown escape in a string" "unknown escape `\\{c}`" "\"a\\q\"";
    LF0005 Error "Malformed number" "malformed number `{text}`" "0x1F, 3px";
    LF0006 Error "Number without a leading digit" "a number starts with a digit: write `0{text}`" ".5";
    LF0007 Error "Unexpected character" "unexpected character `{c}`{hint}" "a = 1, 'x'";
    LF0008 Error "Link arrow inside an expression" "`<-` in an expression; write `< -`" "port p x<-1";
    LF0010 Error "Unexpected token" "expected {expected}, found {found}" "Foo { port }";
    LF0011 Error "Missing semicolon" "expected `;` after {what}" "{ float x }";
    LF0012 Error "Unclosed bracket" "`{open}` is never closed" "Foo { port p true";
    LF0013 Error "More than one root state" "only one root state per file" "A {} B {}";
    LF0014 Error "File without a state" "file contains no state" "(empty file)";
    LF0015 Error "Port without a condition" "port `{p}` needs a condition" "s { port done }";
    LF0016 Error "Action without a condition" "action needs a condition" "action @{ f() }@";
    LF0017 Error "Element in the wrong place" "{element} is not allowed {where}" "l <- lib { entry @{}@ }";
    LF0018 Error "Keyword used as a state name" "keyword `{kw}` cannot name a state" "exit <- reset_errors_library {}";
    LF0019 Error "Call of something that is not a name" "only names and member paths can be called" "(f)(1)";
    LF0020 Warning "Script given as a string" "script given as a string; use `@{ … }@`" "entry \"f()\"";
    LF0021 Error "Anonymous state" "anonymous states are not supported yet" "} where { port done true }";
    LF0022 Error "Legacy require line" "`require` lines are legacy syntax" "require fe_lib";
    LF0023 Error "Nesting too deep" "nesting is deeper than {limit} levels" "200000 nested (";
    LF0024 Error "First-child marker without a child" "`-->` must precede a child" "--> port p true";
    LF0025 Error "Array length that is not whole" "array length must be a whole number" "[2.5]float x;";
    // §4.5.2 Names and structure
    LF1001 Error "Root named unlike its file" "root `{name}` must be named like its file `{stem}`" "hello.lf: HelloWorld {…}";
    LF1002 Error "File name that is not a state name" "file name `{stem}` is not a valid state name" "my-app.lf";
    LF1003 Error "Duplicate child name" "`{parent}` already has a child `{name}`" "two children a";
    LF1004 Error "More than one first child" "`{s}` has more than one first child" "--> a {…} --> b {…}";
    LF1005 Error "Children without a first child" "`{s}` has children but none is marked `-->`" "r { port p true  a { port q true } }";
    LF1006 Error "Transition target is not a sibling" "`{t}` is not a sibling of `{s}`" "port ok true -> nowhere";
    LF1007 Error "Barrier target is not a sibling" "barrier target `{t}` is not a sibling" "barrier b { -> nowhere }";
    LF1008 Error "Duplicate port" "port `{p}` is declared twice" "port ok a  port ok b";
    LF1009 Error "Element given twice" "`{element}` is given twice in `{s}`" "two entry";
    LF1010 Error "Unknown child" "`{s}` has no child `{x}`" "child(\"nope\").port(\"a\")";
    LF1011 Error "Unknown port of a child" "`{x}` has no port `{p}`; it has {list}" "child(\"wait\").port(\"sucess\")";
    LF1012 Warning "Child that is never activated" "`{x}` is never activated (not first, no port or barrier leads to it)" "an untargeted child";
    LF1013 Hint "Port that can never fire" "port `{p}` can never fire" "port Error false";
    LF1014 Hint "Child name not checked" "child name is not a string literal; not checked" "child(parameter.n)";
    LF1015 Warning "Unknown name in a condition" "unknown name `{n}`" "port ok foo > 1";
    LF1016 Error "Unknown port of a linked machine" "`{p}` is not a port of `{target}`; it has {list}" "w <- fe_lib_robot__wait { port done -> x }";
    LF1017 Error "Port connected twice" "port `{p}` of `{x}` is connected twice" "port ok -> a  port ok -> b";
    LF1018 Error "Name that does not start with a letter" "names must start with a letter" "_tmp {…}";
    LF1019 Warning "Barrier that starts nothing" "barrier `{b}` starts nothing" "barrier b {}";
    LF1020 Hint "Port checked but not connected" "`port {p}` without `->` only checks that the port exists" "l <- lib { port success }";
    // §4.5.3 Types
    LF2001 Error "Unknown field in a parameter value" "`{T}` has no field `{f}`" "where { widht: 0.1; }";
    LF2002 Warning "Parameter value lacks fields" "the parameter of `{x}` lacks {fields}; rejected when run" "{ width: 0.1; } for {float width; float speed;}";
    LF2003 Error "Value of the wrong type" "expected `{T}`, found `{U}`" "duration: \"5\" for float";
    LF2004 Error "Fractional value for an int" "`{n}` is not whole but `{path}` is `int`" "K_x: [1.5, …] for [6]int";
    LF2005 Hint "Float-spelled value for an int" "`{n}` is float-spelled but `{path}` is `int`" "mode: 2.0";
    LF2006 Error "Array of the wrong length" "`{path}` needs {N} items, found {M}" "[0.01, 0.01] for [3]float";
    LF2007 Warning "Float value for an int" "float value for `int` `{path}`; fails unless whole" "float field into int";
    LF2008 Hint "Array length not checkable" "length of `{path}` cannot be checked" "[]float into [3]float";
    LF2009 Warning "Result without a resultType" "`{s}` declares no resultType; its result stays empty" "port done result ~= nil";
    LF2010 Error "Unknown field in a path" "`{T}` has no field `{f}`" "parameter.tolerence";
    LF2011 Error "Operation not possible on a type" "`{path}` is `{T}`; {op} is not possible" "parameter.duration.x";
    LF2012 Error "Array length below one" "array length must be at least 1" "[0]float x;";
    LF2013 Error "Field declared twice" "field `{f}` is declared twice" "{ float a; int a; }";
    LF2014 Error "Field given twice" "field `{f}` is given twice" "{ a: 1; a: 2; }";
    LF2015 Error "Root default that is not a constant" "root defaults must be constants" "root where { t: parameter.x; }";
    LF2016 Warning "Index out of range" "index {i} is outside 1..{N}" "parameter.pose[0]";
    LF2017 Hint "Condition that is always true" "condition is always true" "port p \"yes\"";
    LF2018 Error "Malformed interface value" "a value for interface `{path}` must be `{ state: \"<machine>\"; parameter: … }`" "get_name_state: \"jane\"";
    LF2019 Error "Machine does not fulfil an interface" "`{m}` does not fulfil `{path}`: {reason}" "machine lacks port done";
    LF2020 Warning "Comparison of different types" "comparing `{T}` with `{U}`" "parameter.duration == \"5\"";
    LF2021 Warning "Operator unknown to the core" "operator `{op}` is not known to the core" "a % 2 == 0";
    // §4.5.4 Lua
    LF3001 Error "Lua syntax error" "Lua: {message}" "entry @{ if x then }@";
    LF3002 Error "Lua 5.4 attribute" "`<{attr}>` needs Lua 5.4; the robot runs Lua 5.3.5, which rejects it" "local x <const> = 1";
    LF3003 Hint "Field named like a Lua keyword" "field `{f}` is a Lua keyword; scripts need `parameter[\"{f}\"]`" "parameterType { float end; }";
    LF3004 Hint "Empty script" "empty script" "entry @{ }@";
    LF3101 Warning "Unknown field in a script" "`{path}` has no field `{f}`" "parameter.widht";
    LF3102 Warning "Assignment to a read-only value" "`{path}` is read-only: assigning to it fails on the robot" "parameter.width = 1";
    LF3103 Warning "Unknown child in a script" "`{state}` has no child `{x}`" "child(\"clsoe\")";
    LF3104 Warning "Unknown child port in a script" "child `{x}` has no port `{p}`" "child(\"close\").port(\"don\")";
    LF3105 Warning "Result table lacks fields" "this table for `{path}` lacks the field(s) {f}, which are declared" "setResult({ grasped = true })";
    LF3106 Warning "Result table with an unknown field" "`{path}` has no field `{f}`" "setResult({ grasped = true, widht = 1 })";
    LF3107 Warning "Result field of the wrong type" "`{path}` is `{T}`, but this is {kind}" "setResult({ grasped = \"yes\" })";
    LF3108 Warning "Undefined global in a script" "`{name}` is not defined: no script of this file sets it and Lua has no such global" "prnt(\"hi\")";
    LF3109 Warning "Format placeholders without arguments" "the format uses `%{n}` but {m} argument(s) follow it" "printf(\"%1 of %2\", done)";
    LF3110 Warning "Host library not available on the robot" "`{name}` is not available on the robot: scripts cannot reach the host" "io.write(\"x\")";
    LF3111 Warning "Reserved name parent" "`parent` is reserved; its meaning is unknown and using it fails at run time" "parent.result";
    LF3112 Warning "Unknown service operation or event" "service `{s}` has no {operation|event} `{o}` (its descriptors give {names})" "service(\"gripper\").operation(\"grsp\")";
    LF3113 Warning "Malformed RaceCom descriptor" "RaceCom descriptor: {message}" "{ flot x; } result;";
    // §4.5.5 Desk apps and clientData
    LF4001 Error "Desk app or group lacks a port" "{kind} `{root}` needs a port `{port}`" "app with port success …";
    LF4002 Error "Desk app or group without a name" "{kind} needs a `name`" "the docs' Timer example";
    LF4003 Warning "Unknown Desk type" "type `{v}` is neither \"app\" nor \"group\"; Desk rules not applied" "type: \"skill\"";
    LF4004 Hint "Unknown clientData field" "`{k}` is not a known clientData field" "colour: \"red\"";
    LF4005 Error "clientData value of the wrong kind" "`{k}` must be {expected}" "hiddenInLibrary: \"yes\"";
    LF4006 Error "Group without containers" "group `{root}` needs `containers`" "type: \"group\" alone";
    LF4007 Warning "Containers outside a group" "`containers` is only used by groups" "containers on an app";
    LF4008 Error "Container path that names no state" "container path {path} does not name a state" "[[\"bdy\"]]";
    LF4009 Error "Container without Success and Error ports" "container `{s}` needs ports `Success` and `Error`" "--> body { port done true }";
    LF4010 Warning "clientData on a child" "clientData on a child is not used by Desk" "--> a { clientData {…} … }";
    LF4011 Error "Duplicate clientData key" "clientData key `{k}` is given twice" "name: \"a\"; name: \"b\";";
    LF4012 Hint "Experimental Desk feature" "`{feature}` is experimental" "executionDashboard, wrapper";
    LF4013 Warning "Resource missing from the bundle" "resource `{path}` is not in `resources/` of `{b}`" "missing bundles/ride_tutorial/logo.svg";
    // §4.5.6 Bundles, manifests, links
    LF5001 Error "Bundle without a manifest" "bundle `{b}` has no manifest.json" "sources/ only";
    LF5002 Error "Manifest is not valid JSON" "manifest.json is not valid JSON: {detail}" "{\"version\": \"1\",}";
    LF5003 Error "Manifest is not an object" "manifest.json must hold an object" "[]";
    LF5004 Error "Version is not a string" "`version` must be a string" "{\"version\": 1.0}";
    LF5005 Error "Malformed version" "`version` must be dotted numbers `^[0-9]+(\\.[0-9]+)*$`" "\"1.0-beta\"";
    LF5006 Error "Manifest name differs from the folder" "`name` `{n}` differs from the folder name `{f}`" "folder tutorial, \"name\": \"Tutorial\"";
    LF5007 Error "Malformed dependencies" "`dependencies` must be an array of strings" "\"dependencies\": \"fe_lib_robot\"";
    LF5008 Warning "Unknown manifest key" "unknown manifest key `{k}`" "\"deps\": []";
    LF5009 Warning "Linked machine not found" "cannot find state machine `{t}` (searched {places})" "x <- move_velocity {}";
    LF5010 Warning "Linked machine from an undeclared bundle" "`{t}` is from bundle `{b2}`, not a dependency of `{b}`" "plug_in_fci_app.lf → convert_safety";
    LF5011 Warning "Machine defined more than once" "`{t}` is defined by {list}; using `{chosen}`" "two sources/wait.lf";
    LF5012 Error "Link cycle" "link cycle: {chain}" "a.lf: x <- b {}; b.lf: y <- a {}";
    LF5013 Warning "Ignored file in a bundle" "`{file}` is ignored: only `sources/*.lf` compile" "sources/notes.txt";
    LF5014 Warning "Unreadable library" "library `{file}` cannot be read: {detail}" "truncated .bundle";
    LF5015 Warning "Dependency not found" "dependency `{d}` not found" "[\"fe_lib_robto\"]";
    LF5016 Error "Construct that cannot be compiled yet" "{construct} cannot be compiled yet" "a state interface type";
    LF5017 Warning "Bundle that depends on itself" "bundle `{b}` depends on itself" "a listing \"a\"";
}

/// Where the lfc book is published; the diagnostics pages are under `reference/diagnostics/`.
/// The one place that names it (editors' code links, `lfc explain`, generated pages).
pub const BOOK_URL: &str = "https://OWNER.github.io/lfc/";

/// A group of codes: one page of the book's diagnostics reference and one section of docs/codes.md.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct Group {
    /// The codes' common start, `"LF1"`.
    pub prefix: &'static str,
    /// The page's file stem, `"structure"`.
    pub slug: &'static str,
    /// `"Names and structure (LF1xxx)"`.
    pub title: &'static str,
}

/// Every group, in code order (spec §4.5.1–§4.5.6).
pub const GROUPS: [Group; 6] = [
    Group {
        prefix: "LF0",
        slug: "syntax",
        title: "Syntax (LF0xxx)",
    },
    Group {
        prefix: "LF1",
        slug: "structure",
        title: "Names and structure (LF1xxx)",
    },
    Group {
        prefix: "LF2",
        slug: "types",
        title: "Types (LF2xxx)",
    },
    Group {
        prefix: "LF3",
        slug: "lua",
        title: "Lua (LF3xxx)",
    },
    Group {
        prefix: "LF4",
        slug: "desk",
        title: "Desk apps and clientData (LF4xxx)",
    },
    Group {
        prefix: "LF5",
        slug: "bundles",
        title: "Bundles, manifests and links (LF5xxx)",
    },
];

impl Group {
    /// The codes of this group, in numeric order.
    pub fn codes(self) -> impl Iterator<Item = Code> {
        Code::ALL
            .iter()
            .copied()
            .filter(move |code| code.as_str().starts_with(self.prefix))
    }

    /// The page's path inside the book, `reference/diagnostics/structure.md`.
    pub fn page(self) -> String {
        format!("reference/diagnostics/{}.md", self.slug)
    }
}

impl Code {
    /// The group this code belongs to.
    pub fn group(self) -> Group {
        GROUPS
            .iter()
            .copied()
            .find(|group| self.as_str().starts_with(group.prefix))
            .expect("every code starts with a group's prefix (codes_fall_in_groups)")
    }

    /// The heading anchor of this code on its group's page, `lf1006`.
    pub fn anchor(self) -> String {
        self.as_str().to_ascii_lowercase()
    }

    /// The published page of this code: `BOOK_URL` + its group page (as HTML) + its anchor.
    pub fn book_url(self) -> String {
        let page = self.group().page();
        let page = page.strip_suffix(".md").unwrap_or(&page);
        format!("{BOOK_URL}{page}.html#{}", self.anchor())
    }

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
    fn codes_fall_in_groups() {
        for &code in Code::ALL {
            assert!(
                GROUPS.iter().any(|g| code.as_str().starts_with(g.prefix)),
                "{code}"
            );
        }
        let grouped: usize = GROUPS.iter().map(|g| g.codes().count()).sum();
        assert_eq!(grouped, Code::ALL.len());
    }

    #[test]
    fn titles_are_words_without_placeholders() {
        for &code in Code::ALL {
            let title = code.title();
            assert!(
                !title.is_empty() && !title.contains('{') && !title.contains('`'),
                "{code}: {title}"
            );
        }
        assert_eq!(
            Code::LF1006.book_url(),
            format!("{BOOK_URL}reference/diagnostics/structure.html#lf1006")
        );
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
