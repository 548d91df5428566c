//! What each diagnostic code means, why it matters on the robot and how to fix it: the one
//! source of `lfc explain CODE` and of `docs/codes.md` (the message templates and severities are
//! in `codes.rs`). Every entry names its example, a fixture case of lf-check's tests
//! (`crates/lf-check/tests/fixtures/GROUP/CASE`) that gives the code, with a twin `CASE_ok` that
//! does not; lfc's tests check both, so an example cannot silently stop showing its code.

use crate::Code;

/// The prose of one code.
#[derive(Clone, Copy, Debug)]
pub struct Explanation {
    /// What the code says about the file.
    pub meaning: &'static str,
    /// What goes wrong on the robot (or in Desk, or at install) if it is ignored.
    pub why: &'static str,
    /// How to make it go away.
    pub fix: &'static str,
    /// The failing fixture, `group/case` (a `.lf` file or a folder); `group/case_ok` passes.
    pub example: &'static str,
}

macro_rules! explanations {
    ($($code:ident $example:literal { $meaning:literal $why:literal $fix:literal })*) => {
        impl Code {
            /// The prose for `lfc explain` and docs/codes.md.
            pub fn explanation(self) -> Explanation {
                match self {
                    $(Code::$code => Explanation {
                        meaning: $meaning,
                        why: $why,
                        fix: $fix,
                        example: $example,
                    },)*
                }
            }
        }
    };
}

explanations! {
    LF0001 "syntax/lf0001_not_utf8" {
        "The file contains bytes that are not UTF-8, usually text saved as Latin-1 or Windows-1252 (an `é` written as the single byte 0xE9)."
        "The robot's compiler and Desk read sources as UTF-8; a stray byte garbles names and strings, or makes the whole file unreadable for them."
        "Re-save the file as UTF-8 in your editor (in VS Code: \"Save with Encoding\" → UTF-8)."
    }
    LF0002 "syntax/lf0002_unclosed_script" {
        "A Lua script opened with `@{` has no closing `}@`, so everything up to the end of the file was read as Lua."
        "Nothing after the `@{` is part of the state machine: its ports, children and closing braces are gone, and the file cannot be compiled."
        "Close the script with `}@`. A plain `}` ends a Lua table or block, not the script."
    }
    LF0003 "syntax/lf0003_unclosed_string" {
        "A string literal reaches the end of its line without its closing `\"`. Strings cannot span lines; a `\\` at the end of a line does not continue one."
        "The rest of the line is swallowed by the string, so the condition or value around it is wrong and the file does not compile."
        "Close the string on the same line. For text over several lines, use a script `@{ … }@` or join the parts with `..` in Lua."
    }
    LF0004 "syntax/lf0004_unknown_escape" {
        "A string contains a backslash followed by a character that is no escape (the known ones are `\\\"`, `\\\\`, `\\n`, `\\t`, `\\r`)."
        "Franka's compiler rejects the string; Windows-style paths such as `C:\\data` are the usual cause."
        "Double the backslash (`\\\\`) or use forward slashes in paths."
    }
    LF0005 "syntax/lf0005_malformed_number" {
        "A number is followed directly by letters or is written in a form Lingua Franka does not have (hexadecimal, units such as `3cm`)."
        "Values reach the robot as plain numbers in SI units; a unit suffix is not converted, it is an error."
        "Write the number alone, converted to SI units (metres, seconds, radians): `0.03`, not `3cm`."
    }
    LF0006 "syntax/lf0006_leading_dot" {
        "A number starts with a `.` (as in `.5`)."
        "Lingua Franka numbers must start with a digit; Franka's compiler rejects `.5`."
        "Write the leading zero: `0.5`."
    }
    LF0007 "syntax/lf0007_unexpected_character" {
        "A character that no token starts with, such as `'` (single quotes), `=` alone, `#` or a stray `\\`."
        "The parser cannot tell what was meant, so the element around it is lost and the file does not compile."
        "Strings use double quotes; comparisons use `==`; comments start with `--`. Remove or replace the character."
    }
    LF0008 "syntax/lf0008_link_arrow_in_expression" {
        "`<-` appears inside an expression, where it is read as the link arrow, not as \"less than minus\"."
        "A condition such as `force<-1` would not compare with -1 at all; the file does not compile."
        "Put a space between the operators: `force < -1`."
    }
    LF0010 "syntax/lf0010_unexpected_token" {
        "The parser expected one thing (a name, a condition, a `{`) and found another. The message says both."
        "The element is incomplete; the compiler rejects the file and what comes after it may be misread."
        "Complete the element at the position shown, e.g. give a port's `->` its target state."
    }
    LF0011 "syntax/lf0011_missing_semicolon" {
        "A field declaration, a `where` value or a clientData entry is not ended by `;`."
        "Franka's compiler requires the `;`; without it the next field is read as part of this one."
        "Add `;` after the field: `parameterType { float speed; }`."
    }
    LF0012 "syntax/lf0012_never_closed" {
        "A `{`, `(` or `[` has no matching closing bracket before the end of the file."
        "Everything after it is nested one level too deep, so states end up inside the wrong parent; the file does not compile."
        "Add the missing closing bracket where the block ends. The position shown is the opening one."
    }
    LF0013 "syntax/lf0013_two_roots" {
        "The file has more than one top-level state. A `.lf` file defines exactly one state machine, its root."
        "Only one machine can be installed from a file; Franka's compiler rejects the file."
        "Move the other state into a file of its own (named like the state) and link to it, or make it a child of the root."
    }
    LF0014 "syntax/lf0014_no_state" {
        "The file contains no state at all (it is empty or only comments)."
        "Every file in `sources/` is compiled into a state machine; an empty one cannot be, and the bundle does not build."
        "Write the root state, named like the file, or delete the file."
    }
    LF0015 "syntax/lf0015_port_without_condition" {
        "A port of an ordinary state has no condition. Only in a link body may a port stand alone (it then names the target's port)."
        "The core evaluates every port's condition to decide when the state is left; a port without one cannot be compiled."
        "Give the port a condition (`port done true`, `port done result.ok`) or a child's port (`child(\"x\").port(\"done\")`)."
    }
    LF0016 "syntax/lf0016_action_without_condition" {
        "An `action` has a script but no condition saying when it runs."
        "The core runs an action each cycle its condition holds; without one the action cannot be compiled."
        "Add the condition before the script: `action true @{ … }@` runs it every cycle."
    }
    LF0017 "syntax/lf0017_not_allowed_here" {
        "An element appears where the language does not allow it, such as `entry` in a link body or a `where` after a barrier."
        "A link body only connects the target's ports; scripts belong to the linked machine. Franka's compiler rejects the element."
        "Move the element into the linked machine's own file, or turn the link into an inline state."
    }
    LF0018 "syntax/lf0018_keyword_as_name" {
        "A keyword (`exit`, `entry`, `port`, `action`, `barrier`, …) is used as a state name."
        "Franka's compiler reads the keyword as the element it names, not as a state."
        "Rename the state (`leave` instead of `exit`) and the places that refer to it."
    }
    LF0019 "syntax/lf0019_call_of_expression" {
        "Something other than a name or a member path (`child`, `a.b.c`) is called, e.g. `(f)(1)` or `f(1)(2)`."
        "Expressions are compiled for the core, which only calls named functions."
        "Call the function by its name: `child(\"a\")`."
    }
    LF0020 "syntax/lf0020_script_as_string" {
        "A script (`entry`, `exit`, `action`) is given as a string instead of `@{ … }@`."
        "The string form is legacy: escapes inside it make Lua hard to read and easy to break."
        "Write the script as `@{ … }@`; `lfc fmt` keeps it as written."
    }
    LF0021 "syntax/lf0021_anonymous_state" {
        "A `where` holds state elements (ports, children), which would make an anonymous state."
        "Anonymous states are not supported by lfc yet, so the file cannot be checked or compiled as meant."
        "Give the state a name and make it a child, or put plain values in the `where`."
    }
    LF0022 "syntax/lf0022_require_line" {
        "The file starts with `require` lines, the legacy way of naming dependencies."
        "Today's compiler takes dependencies from the bundle's manifest.json; the lines are not valid syntax any more."
        "Delete the `require` lines and list the bundles under `\"dependencies\"` in manifest.json."
    }
    LF0023 "syntax/lf0023_nesting_too_deep" {
        "Brackets or states are nested more than 256 levels deep."
        "No real machine needs that depth; the limit keeps every tool (and the robot's compiler) from running out of stack on generated or corrupt input."
        "Flatten the expression or split the machine into linked files."
    }
    LF0024 "syntax/lf0024_first_child_marker" {
        "`-->`, the first-child marker, stands before something that is not a child state."
        "The marker says which child starts when its parent is entered; on a port it means nothing and the file does not compile."
        "Put `-->` before a child (`--> a { … }`) and remove it elsewhere."
    }
    LF0025 "syntax/lf0025_fractional_array_length" {
        "An array type's length is not a whole number (`[2.5]float`)."
        "Array lengths are counts of values the robot is given; Franka's compiler rejects a fraction."
        "Write a whole number: `[3]float`."
    }
    LF1001 "names/lf1001_root_name" {
        "The root state is not named like its file (`hello.lf` must hold `hello { … }`)."
        "Machines are installed and linked by file name; Desk and the core look up `hello` and would not find `HelloWorld`."
        "Rename the root or the file so that they match exactly (case included)."
    }
    LF1002 "names/lf1002_file_name" {
        "The file name is not a valid state name (it has a `-`, a space, or starts with a digit)."
        "The root must be named like the file, and a name like `my-app` cannot name a state."
        "Rename the file using letters, digits and `_`, starting with a letter: `my_app.lf`."
    }
    LF1003 "names/lf1003_duplicate_child" {
        "Two children of one state have the same name."
        "Ports and `child(\"…\")` name children; with two of the same name, which one runs is undefined and Franka's compiler rejects it."
        "Rename one of the children and update the ports that target it."
    }
    LF1004 "names/lf1004_two_first_children" {
        "More than one child is marked `-->` as the first child."
        "A state starts exactly one child when entered; the core cannot start two."
        "Keep `-->` on the child that should run first; use a barrier to run children side by side."
    }
    LF1005 "names/lf1005_no_first_child" {
        "A state has children but none is marked `-->`."
        "When the state is entered the core does not know which child to start, so none runs and the state never finishes."
        "Mark the child that runs first with `-->`."
    }
    LF1006 "names/lf1006_target_not_sibling" {
        "A port's `->` names a state that is not a sibling of the port's state (or the root's port has a target; the root has no siblings)."
        "Control can only move between siblings; the transition would go nowhere and Franka's compiler rejects it."
        "Target a sibling (check the spelling), or leave the state through its parent: give the parent a port that reads `child(\"x\").port(\"p\")`."
    }
    LF1007 "names/lf1007_barrier_target" {
        "A barrier's `->` names a state that is not a sibling of the barrier."
        "A barrier starts its targets when it is reached; a target outside its siblings cannot be started."
        "Name sibling states only, spelled as they are declared."
    }
    LF1008 "names/lf1008_port_twice" {
        "A state declares the same port twice."
        "A port is one exit with one condition; two of the same name make it ambiguous which condition leaves the state."
        "Join the conditions with `or` in one port, or rename one port."
    }
    LF1009 "names/lf1009_entry_twice" {
        "An element that may appear once (`entry`, `exit`, `parameterType`, `where`, `clientData`, …) is given twice in one state."
        "The core keeps one of each; the other would be silently ignored, so Franka's compiler rejects the state."
        "Merge the two into one element."
    }
    LF1010 "names/lf1010_no_such_child" {
        "`child(\"x\")` names a child the state does not have (in a `where`, `child` names siblings)."
        "At run time the lookup fails: the port condition errors and the state machine stops with an error."
        "Fix the name so that it matches a child (or, in a `where`, a sibling)."
    }
    LF1011 "names/lf1011_no_such_port" {
        "`.port(\"p\")` names a port the child does not have; the message lists the ones it has. Barriers have no ports or result."
        "The condition can never become true as meant; at run time the lookup errors and the machine stops."
        "Use one of the listed port names (they are case-sensitive)."
    }
    LF1012 "names/lf1012_never_activated" {
        "A child is not the first child and no port or barrier leads to it."
        "It is dead code: it never runs on the robot, which usually means a transition is missing or misspelt."
        "Add the transition that should reach it (`port ok true -> x`), or delete the child."
    }
    LF1013 "names/lf1013_never_fires" {
        "A port's condition is constant false (`port Error false`)."
        "The port can never be taken; a Desk app's `Error` port written like this never reports an error. Often it is a deliberate placeholder."
        "Give the port its real condition, or keep it and lower the level: `[lints] LF1013 = \"allow\"` in lfc.toml."
    }
    LF1014 "names/lf1014_child_name_not_literal" {
        "`child(…)` is given an expression, not a string literal, so lfc cannot check that the child exists."
        "A wrong name is found only when the robot evaluates it, and the machine then stops with an error."
        "Use a literal name where you can: `child(\"wait\")`."
    }
    LF1015 "names/lf1015_unknown_name" {
        "An expression uses a name that is none of the known roots (`parameter`, `result`, `variable`, `child`, …)."
        "The core evaluates unknown names to nothing, so the condition is never what was meant (or errors)."
        "Fix the spelling, or reach the value through `parameter.x`, `result.x` or `variable.x`."
    }
    LF1016 "names/lf1016_not_a_port_of_target" {
        "A link body connects a port that the linked machine does not have; the message lists its ports."
        "The connection can never fire: when the linked machine ends, the core finds no matching transition and the parent is stuck or errors."
        "Use one of the target's ports, as spelled in its file (hover the link target to see them)."
    }
    LF1017 "names/lf1017_connected_twice" {
        "One port of a linked machine is connected twice in the link body."
        "A port leads to one place; the second connection would never be taken, so Franka's compiler rejects it."
        "Keep one connection per port."
    }
    LF1018 "names/lf1018_leading_underscore" {
        "A name starts with something other than a letter (usually `_`)."
        "State names and link targets become machine names on the robot, which must start with a letter; other names are allowed but discouraged."
        "Rename it to start with a letter."
    }
    LF1019 "names/lf1019_barrier_starts_nothing" {
        "A barrier has no `->` targets."
        "Reaching it starts nothing, so the machine waits there forever."
        "List the states the barrier should start (`barrier b { -> x; -> y; }`), or remove it."
    }
    LF1020 "names/lf1020_port_without_target" {
        "A link body has `port p` without `->`: it only states that the target has port `p`."
        "Nothing happens when that port fires unless the parent reads it with `child(\"x\").port(\"p\")`; that is often intended."
        "Add `-> state` if the port should lead somewhere; otherwise this hint can be allowed in lfc.toml."
    }
    LF2001 "types/lf2001_field_typo" {
        "A `where` gives a field that the parameter type does not declare (often a typo, such as `widht`)."
        "The robot would reject the parameter, or ignore the value and use the default, so the motion runs with other values than intended."
        "Use a declared field name; the message names the type."
    }
    LF2002 "types/lf2002_missing_field" {
        "A link's `where` does not give all fields the target's parameter type requires."
        "The core rejects the parameter when the machine is started, and the task stops on the robot."
        "Give the missing fields (listed in the message) in the `where`."
    }
    LF2003 "types/lf2003_string_for_float" {
        "A value has the wrong type for its field, e.g. a string where a `float` is declared."
        "The core checks parameters when a machine starts and rejects this one; the task stops."
        "Give a value of the declared type (`speed: 0.5`, not `\"fast\"`)."
    }
    LF2004 "types/lf2004_fraction_for_int" {
        "A number with a fraction is given for an `int` field."
        "The core rejects a fractional value for an integer, so the machine does not start."
        "Round to a whole number, or declare the field `float` if fractions are meant."
    }
    LF2005 "types/lf2005_float_spelled_int" {
        "A whole number written with a decimal point (`2.0`) is given for an `int` field."
        "It is accepted, but reads as if a float were meant; a later edit to `2.5` would fail on the robot."
        "Write it as an integer: `2`."
    }
    LF2006 "types/lf2006_item_count" {
        "An array value has a different number of items than its fixed-length type (`[3]float`)."
        "The core rejects the parameter (a pose or stiffness vector of the wrong size cannot be commanded)."
        "Give exactly the number of items the type declares."
    }
    LF2007 "types/lf2007_float_into_int" {
        "A `float` value (from a parameter or result) flows into an `int` field."
        "It works only while the value happens to be whole; any fraction makes the core reject it at run time."
        "Declare both sides with the same type, or convert explicitly in a script."
    }
    LF2008 "types/lf2008_unsized_into_sized" {
        "An array of unknown length (`[]float`) is passed where a fixed length is required."
        "lfc cannot check the length; a wrong one is only found when the core rejects it on the robot."
        "Declare the source with its fixed length, if it has one."
    }
    LF2009 "types/lf2009_result_without_type" {
        "A state reads `result` but declares no `resultType`."
        "Its result stays empty on the robot, so conditions on it never hold."
        "Declare the `resultType` that its scripts set (`resultType { bool ok; }`)."
    }
    LF2010 "types/lf2010_no_such_field" {
        "An expression reads a field that its type does not have (`parameter.tolerence`)."
        "The value is nil at run time; the condition is wrong or errors on the robot."
        "Use a declared field; the message names the type."
    }
    LF2011 "types/lf2011_member_of_number" {
        "An expression does something its value's type does not allow, such as a member of a number (`parameter.duration.x`) or an index into a struct."
        "The core cannot evaluate it, and the machine stops with an error when it is reached."
        "Read the value as its type allows; the message names the type."
    }
    LF2012 "types/lf2012_zero_length" {
        "An array type has length 0."
        "An array that can hold nothing can never receive a value; Franka's compiler rejects it."
        "Give a length of at least 1, or `[]` for any length."
    }
    LF2013 "types/lf2013_field_declared_twice" {
        "A struct type declares the same field twice."
        "The parameter's layout would be ambiguous; Franka's compiler rejects it."
        "Remove or rename one of the fields."
    }
    LF2014 "types/lf2014_field_given_twice" {
        "A struct value gives the same field twice."
        "Only one value can reach the robot; which one would be a guess."
        "Keep one value for the field."
    }
    LF2015 "types/lf2015_root_default_not_constant" {
        "The root's `where` (its default parameter) uses an expression, not a constant."
        "The root's defaults are stored as plain values when installed; there is nothing to evaluate them against."
        "Write constant values in the root's `where`."
    }
    LF2016 "types/lf2016_index_out_of_range" {
        "A constant index is outside the array's 1..N (Lua arrays start at 1)."
        "The value read is nil on the robot, so the motion or condition gets nothing."
        "Use an index from 1 to N; `pose[0]` is usually meant as `pose[1]`."
    }
    LF2017 "types/lf2017_always_true" {
        "A port or action condition is constant and true without being the literal `true` (e.g. a string)."
        "A condition like `port p \"yes\"` is taken at once, which is rarely meant."
        "Write `true` if the port should fire at once; otherwise write the real condition."
    }
    LF2018 "types/lf2018_not_a_state_reference" {
        "A value for a state-interface field is not a state reference `{ state: \"machine\"; parameter: … }`."
        "The core starts the named machine for that field; anything else cannot be started."
        "Give `{ state: \"name\"; parameter: … }` naming a machine that fulfils the interface."
    }
    LF2019 "types/lf2019_machine_does_not_fulfil" {
        "A machine given for a state-interface field lacks a port, parameter or result that the interface requires."
        "When the core starts it, the transitions the interface promised do not exist."
        "Give a machine that has what the interface lists, or widen the interface."
    }
    LF2020 "types/lf2020_comparing_kinds" {
        "Two values of different types are compared (`parameter.duration == \"5\"`)."
        "In Lua a number never equals a string, so the condition is always false on the robot."
        "Compare values of the same type (`parameter.duration == 5`)."
    }
    LF2021 "types/lf2021_unknown_operator" {
        "An expression uses an operator the robot's core does not know (`%`, `..`)."
        "Conditions are evaluated by the core, not by Lua; it rejects operators it does not have."
        "Compute the value in a script and read it through `variable`, or rewrite without the operator."
    }
    LF3001 "lua/lf3001_syntax_error" {
        "A script is not valid Lua 5.3; the message is Lua's own, placed on the `.lf` line."
        "The robot loads each script when the state runs; a syntax error stops the machine there."
        "Fix the Lua at the line shown (a missing `end` or `then` is typical)."
    }
    LF3002 "lua/lf3002_lua54_attribute" {
        "A script uses `<const>` or `<close>`, which need Lua 5.4."
        "The robot runs Lua 5.3.5, which rejects the script when it loads it."
        "Drop the attribute: `local x = 1`."
    }
    LF3003 "lua/lf3003_keyword_field" {
        "A declared field is named like a Lua keyword (`end`, `for`, …)."
        "Scripts cannot write `parameter.end`; it is a Lua syntax error."
        "Read it as `parameter[\"end\"]` in scripts, or rename the field."
    }
    LF3004 "lua/lf3004_empty_script" {
        "A script block is empty."
        "It does nothing on the robot; often a leftover or an unfinished edit."
        "Write the script, or remove the element."
    }
    LF3101 "lua/lf3101_unknown_field" {
        "A script reads a field that the type of `parameter`, `result`, `variable` or a child's `result` does not declare; or a member of an operation other than `status`, `result`, `error` and `call`; or, for a service a world binds to RaceCom descriptors, a field of an operation's result or error or of an event that its descriptor does not declare."
        "Lua gives `nil` for it without complaint; the robot then moves with a missing value, or the script fails later where the value is used."
        "Use a declared field (the quick fix offers the closest one), or declare the field in the type."
    }
    LF3102 "lua/lf3102_parameter_assignment" {
        "A script assigns to `parameter` or to a field inside it."
        "`parameter` is read-only while the state runs; the assignment fails at run time and the state ends in an error."
        "Keep the value in a local, or in `variable` through `setVariable`."
    }
    LF3103 "lua/lf3103_unknown_child" {
        "A script calls `child(\"x\")` with a name that is not a child of its state."
        "`child` gives `nil` for it, so `.port(…)` or `.result` fails at run time (Franka's compiler does not notice: `fe_lib_weight__wait` reads a non-existent `child(\"service_error\")`)."
        "Name one of the state's children (the quick fix offers the closest one)."
    }
    LF3104 "lua/lf3104_unknown_port" {
        "A script asks `child(\"x\").port(\"p\")` for a port that child x does not have."
        "The port never fires, so the script waits forever or takes the wrong branch."
        "Name one of the child's ports (the quick fix offers the closest one)."
    }
    LF3105 "lua/lf3105_missing_field" {
        "A table literal given to `setResult` or `setVariable` lacks fields that the type declares, or a request given to an operation's `call({…})` lacks fields of the request type its RaceCom descriptor declares."
        "A value that does not fit the declared type is a run-time error naming the state and the field."
        "Give every declared field in the table."
    }
    LF3106 "lua/lf3106_unknown_table_field" {
        "A table literal given to `setResult`, `setVariable` or an operation's `call({…})` has a field that the type (the declared one, or the descriptor's request type) does not declare (often a misspelling)."
        "The value does not fit the declared type: a run-time error, and the declared field stays unset."
        "Use the declared field name (the quick fix offers the closest one), or declare the field."
    }
    LF3107 "lua/lf3107_wrong_literal" {
        "A literal in `setResult`/`setVariable` or in an operation's `call({…})` request (a number, string, boolean or table) is of another kind than the declared (or descriptor's) type of its field."
        "The value does not fit the declared type: a run-time error naming the state and the field."
        "Give a value of the declared type, or change the declaration."
    }
    LF3108 "lua/lf3108_undefined_global" {
        "A script reads a global that no script of the file sets and that is neither the robot's nor Lua 5.3's (often a misspelling such as `prnt`)."
        "It is `nil`: calling it fails at run time, comparing with it silently gives `false`."
        "Fix the name (the quick fix offers the closest known one), declare it `local`, or set it in an `entry` script."
    }
    LF3109 "lua/lf3109_printf_arguments" {
        "The placeholders `%1`, `%2`, … of a `printf` format and the arguments after it do not match."
        "The log shows a raw `%2`, or drops a value you meant to see, exactly when you need it to find a problem."
        "Give one argument per placeholder."
    }
    LF3110 "lua/lf3110_sandboxed_library" {
        "A script uses a part of Lua's library the robot removes: `io`, `os` (except `os.time` and `os.clock`), `debug`, `package`, `require`, `load`, `loadfile`, `dofile`."
        "Robot scripts cannot reach the host; the name is `nil` there and the script fails at run time."
        "Use the robot's API instead (`print`/`printf` for output, `os.clock` for time)."
    }
    LF3111 "lua/lf3111_parent" {
        "A script uses `parent`, a name Franka's editor lists but whose meaning is unknown."
        "Using it is a run-time error under `lfc run`; on the robot its behaviour is undocumented."
        "Read what you need from `parameter` (given by the parent's `where`), or pass it down explicitly."
    }
    LF3112 "bundles/lf3112_unknown_operation" {
        "A script or a condition names an operation or event of a service whose RaceCom descriptors are known (a world in the bundle's `tests/` binds `[services.S] descriptors = [...]`), and none of them has that name. Names are compared ignoring case, `_` and `-`, so `socket_info` is `SocketInfo.ev`."
        "RaceCom finds no such operation or event: a call never gets a reply and an event stays `nil`, so the state waits forever; `lfc run` stops with an error."
        "Use one of the names the descriptors give (the message lists them; the quick fix takes the closest), or add the missing `.op`/`.ev` file."
    }
    LF3113 "bundles/lf3113_malformed_descriptor" {
        "A RaceCom descriptor (`<operation>.op`: `T request; T result; T error;`, `<event>.ev`: `T;`) cannot be read as Lingua Franka types, is described twice, or a world names a descriptor folder that does not exist."
        "The checker and `lfc run` cannot know that operation's or event's types; `lfc run` refuses a world that names it."
        "Write the descriptor in the type syntax of `parameterType` (the message points at the first problem), keep one file per name, or fix the folder in `[services.S] descriptors`."
    }
    LF4001 "desk/lf4001_port_case" {
        "A Desk app or group lacks a port `Success` or `Error` (names are case-sensitive; `success` does not count)."
        "Desk connects apps through `Success` and `Error`; without them the app cannot be placed in a task, or never reports how it ended."
        "Name the ports exactly `Success` and `Error`."
    }
    LF4002 "desk/lf4002_missing_name" {
        "An app's or group's clientData has no `name`."
        "Desk shows apps in the library by that name; without it the app does not appear."
        "Add `name: \"…\";` to the clientData."
    }
    LF4003 "desk/lf4003_unknown_type" {
        "clientData `type` is neither \"app\" nor \"group\"."
        "Desk treats the machine as neither, so it does not appear in the app library."
        "Use `type: \"app\";` or `type: \"group\";`, or remove `type` for a library machine."
    }
    LF4004 "desk/lf4004_unknown_field" {
        "clientData has a field Desk does not know (often a misspelling such as `colour`)."
        "Desk ignores it, so the setting has no effect."
        "Use a known field name (`color`, `image`, `description`, `tags`, …)."
    }
    LF4005 "desk/lf4005_wrong_shape" {
        "A clientData field has the wrong kind of value (`hiddenInLibrary: \"yes\"`)."
        "Desk cannot read it and may refuse the app."
        "Give the kind the message names (`hiddenInLibrary: true;`)."
    }
    LF4006 "desk/lf4006_group_without_containers" {
        "A group has no `containers`."
        "A group holds other apps in its containers; without them there is nothing to drop apps into in Desk."
        "List the container states: `containers: [[\"body\"]];`."
    }
    LF4007 "desk/lf4007_containers_on_app" {
        "An app (not a group) declares `containers`."
        "Only groups have containers; Desk ignores them on an app."
        "Remove `containers`, or make the machine a group."
    }
    LF4008 "desk/lf4008_container_path" {
        "A container path does not lead to a state of the group."
        "Desk cannot find the container, so apps cannot be placed in it."
        "Give the path of child names from the root, spelled as declared."
    }
    LF4009 "desk/lf4009_container_ports" {
        "A container state lacks the ports `Success` and `Error`."
        "The apps placed in a container report through those ports; without them the group cannot continue after its content."
        "Give the container `port Success …` and `port Error …`."
    }
    LF4010 "desk/lf4010_child_client_data" {
        "A child state has clientData."
        "Desk only reads the root's clientData; a child's is ignored."
        "Move the clientData to the root, or remove it."
    }
    LF4011 "desk/lf4011_duplicate_key" {
        "A clientData key is given twice."
        "Only one value can reach Desk; which one would be a guess."
        "Keep one entry for the key."
    }
    LF4012 "desk/lf4012_experimental" {
        "The app uses an experimental Desk feature (`executionDashboard`, container `wrapper`)."
        "It may change or disappear with a Desk update."
        "Nothing is wrong; allow the hint in lfc.toml if you rely on the feature."
    }
    LF4013 "bundles/lf4013_missing_resource" {
        "clientData refers to a resource (`bundles/b/logo.svg`) that is not in that bundle's `resources/` folder."
        "Desk shows a broken image or component for the app."
        "Add the file under `resources/`, or fix the path."
    }
    LF5001 "bundles/lf5001_no_manifest" {
        "A bundle folder (one with `sources/`) has no manifest.json."
        "A bundle cannot be built or installed without its manifest (version and dependencies)."
        "Add `manifest.json` with at least `{ \"version\": \"1.0\" }`."
    }
    LF5002 "bundles/lf5002_json_syntax" {
        "manifest.json is not valid JSON (trailing commas and comments are common causes)."
        "The robot cannot read the bundle's version or dependencies, so it does not install it."
        "Fix the JSON at the position shown."
    }
    LF5003 "bundles/lf5003_not_an_object" {
        "manifest.json holds something other than a JSON object."
        "The manifest's keys (`version`, `dependencies`) live in an object."
        "Write an object: `{ \"version\": \"1.0\" }`."
    }
    LF5004 "bundles/lf5004_version_not_string" {
        "`version` is missing or not a string (`1.0` instead of `\"1.0\"`)."
        "The robot compares bundle versions as strings when installing; a number is rejected."
        "Write the version as a string: `\"version\": \"1.0\"`."
    }
    LF5005 "bundles/lf5005_version_not_dotted" {
        "`version` is not dotted numbers (`1.0-beta`)."
        "The robot only accepts versions such as `1.0` or `2.3.1` and refuses to install the bundle otherwise."
        "Use digits and dots only."
    }
    LF5006 "bundles/lf5006_name_differs" {
        "The manifest's `name` differs from the bundle's folder name."
        "Bundles are installed and found by folder name; the other name is ignored or confuses dependencies."
        "Make `name` equal to the folder name, or drop `name`."
    }
    LF5007 "bundles/lf5007_dependencies_not_array" {
        "`dependencies` is not an array of strings."
        "The robot cannot tell which bundles must be installed first."
        "Write a list: `\"dependencies\": [\"fe_lib_robot\"]`."
    }
    LF5008 "bundles/lf5008_unknown_key" {
        "manifest.json has a key lfc does not know (e.g. `deps`)."
        "The robot ignores it; a misspelt `dependencies` means none are declared."
        "Use the known keys (`version`, `name`, `dependencies`, …)."
    }
    LF5009 "bundles/lf5009_not_found" {
        "A link target cannot be found in the workspace or on the library path; the message lists where lfc looked."
        "If it is not installed on the robot either, the machine cannot start the link and the task fails."
        "Check the spelling, add the bundle that defines it as a dependency, or point `--lib-path` / `LFC_LIB_PATH` at the robot's libraries."
    }
    LF5010 "bundles/lf5010_not_a_dependency" {
        "A link target comes from a bundle that the linking bundle does not declare as a dependency."
        "On the robot that bundle may be missing or installed in another version; the link then fails."
        "Add the bundle to `dependencies` in manifest.json."
    }
    LF5011 "bundles/lf5011_defined_twice" {
        "Two files define a machine of the same name; the message says which one lfc uses."
        "On the robot the later install wins, so which machine runs depends on install order."
        "Rename or remove one of them."
    }
    LF5012 "bundles/lf5012_link_cycle" {
        "Machines link to each other in a cycle (`a` links `b`, `b` links `a`)."
        "Starting any of them would start the others without end; the robot refuses to install the cycle."
        "Break the cycle; repetition belongs in a port that targets the state itself (`-> self`)."
    }
    LF5013 "bundles/lf5013_ignored_file" {
        "A file in the bundle is not compiled: only `sources/*.lf` are."
        "It is not installed, so anything it defines is missing on the robot."
        "Move `.lf` files into `sources/`; other files belong in `resources/` or outside the bundle."
    }
    LF5014 "bundles/lf5014_broken_library" {
        "A file on the library path cannot be read (a truncated `.bundle`, invalid JSON)."
        "Its machines are unknown to lfc, so links to them are reported as not found."
        "Replace the file with a good copy from the robot or remove it from the library path."
    }
    LF5015 "bundles/lf5015_dependency_not_found" {
        "A declared dependency is found neither in the workspace nor on the library path."
        "The robot refuses to install a bundle whose dependencies are missing."
        "Fix the name in manifest.json or add the bundle to the library path."
    }
    LF5016 "compile/lf5016_state_interface" {
        "The file uses a construct lfc checks but cannot compile yet (state interfaces, dynamic links)."
        "`lfc compile` and `lfc push` produce nothing for the file, so it cannot be installed with lfc."
        "Write the machine without the construct (a static link), or compile it with Franka's tools."
    }
    LF5017 "bundles/lf5017_depends_on_itself" {
        "A bundle lists itself in its `dependencies`."
        "The install order becomes circular; at best the entry is useless."
        "Remove the bundle's own name from `dependencies`."
    }
}
