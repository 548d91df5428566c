//! Signature help inside Lua scripts (issue 14) at a `$0` cursor: which call, which argument,
//! and what the robot's functions say about this state.

mod support;
use lf_ide::signature::{signature_help, SignatureHelp};
use support::{cell, Fixture};

fn help(text: &str) -> Option<SignatureHelp> {
    let fixture = Fixture::new(text);
    signature_help(&fixture.snapshot, &fixture.file, fixture.offset)
}

/// The label and the active parameter's text.
fn at(script: &str) -> (String, String) {
    let found = help(&cell(script)).unwrap_or_else(|| panic!("no signature help in {script:?}"));
    let active = found
        .parameter_labels()
        .get(found.active_parameter as usize)
        .map(|s| s.to_string())
        .unwrap_or_default();
    (found.label, active)
}

fn pair(label: &str, active: &str) -> (String, String) {
    (label.to_string(), active.to_string())
}

#[test]
fn set_result_shows_the_states_result_type() {
    let found = help(&cell("setResult($0)")).expect("help");
    assert_eq!(found.label, "setResult({ grasped: bool, width: float })");
    assert_eq!(
        found.parameter_labels(),
        ["{ grasped: bool, width: float }"]
    );
    assert_eq!(found.active_parameter, 0);
    assert!(
        found.documentation.contains("`grip`'s `resultType`"),
        "{}",
        found.documentation
    );
    assert!(
        found
            .documentation
            .contains("setResult({ grasped = false, width = 0.0 })"),
        "{}",
        found.documentation
    );
}

#[test]
fn set_variable_shows_the_variable_type() {
    assert_eq!(
        at("setVariable({ tries = $0 })"),
        pair("setVariable({ tries: int })", "{ tries: int }")
    );
}

#[test]
fn a_state_without_a_result_type_says_so() {
    let text = "m {\n  --> a {\n    port done true\n    entry @{ setResult($0) }@\n  }\n}\n";
    let found = help(text).expect("help");
    assert_eq!(found.label, "setResult(v)");
    assert!(
        found.documentation.contains("`a` declares no `resultType`"),
        "{}",
        found.documentation
    );
}

#[test]
fn the_table_call_form_is_a_call_too() {
    assert_eq!(
        at("setResult{ grasped = true, $0 }"),
        pair(
            "setResult({ grasped: bool, width: float })",
            "{ grasped: bool, width: float }"
        )
    );
}

#[test]
fn child_lists_the_states_children() {
    let found = help(&cell("local c = child(\"$0\")")).expect("help");
    assert_eq!(found.label, "child(name: \"close\" | \"open\")");
    assert!(found.documentation.contains("- `close` (state)"));
    assert!(found.documentation.contains("- `open` (state)"));
}

#[test]
fn port_lists_the_childs_ports() {
    assert_eq!(
        at("if child(\"close\").port($0"),
        pair(
            "child(\"close\").port(name: \"done\" | \"failed\")",
            "name: \"done\" | \"failed\""
        )
    );
    // Through a local holding the child.
    assert_eq!(
        at("local c = child(\"close\")\n      print(c.port(\"d$0\"))").0,
        "child(\"close\").port(name: \"done\" | \"failed\")"
    );
}

#[test]
fn printf_says_its_placeholders_are_numbered() {
    let found = help(&cell("printf($0)")).expect("help");
    assert_eq!(found.label, "printf(fmt: string, ...)");
    assert!(found.documentation.contains("`%1`…`%n`"));
    // A literal format: one parameter per placeholder.
    assert_eq!(
        at("printf(\"%1 of %2\", a, $0)"),
        pair("printf(fmt: string, %1, %2)", "%2")
    );
}

#[test]
fn print_takes_any_number_of_arguments() {
    assert_eq!(at("print(a, b, c$0)"), pair("print(...)", "..."));
}

#[test]
fn services_operations_events_and_calls() {
    assert_eq!(
        at("service($0"),
        pair("service(name: string)", "name: string")
    );
    assert_eq!(
        at("local g = service(\"gripper\").operation($0)").0,
        "service(\"gripper\").operation(name: string)"
    );
    assert_eq!(
        at("local e = service(\"gripper\").event($0)").0,
        "service(\"gripper\").event(name: string)"
    );
    assert_eq!(
        at("service(\"gripper\").operation(\"grasp\").call({ width = 1 }$0)"),
        pair(
            "service(\"gripper\").operation(\"grasp\").call(request)",
            "request"
        )
    );
}

#[test]
fn abs_and_standard_functions() {
    assert_eq!(at("x = abs($0)"), pair("abs(x: number)", "x: number"));
    assert_eq!(
        at("local s = string.format(\"%d\", $0)"),
        pair("string.format(formatstring, ...)", "...")
    );
    assert_eq!(
        at("x = math.max(1, 2, $0)"),
        pair("math.max(x, ...)", "...")
    );
    assert_eq!(
        at("table.insert(t, $0)"),
        pair("table.insert(list, [pos,] value)", "pos")
    );
    assert_eq!(at("x = tostring($0)"), pair("tostring(v)", "v"));
    assert_eq!(
        at("x = string.sub(s, 1, $0)"),
        pair("string.sub(s, i [, j])", "j")
    );
}

#[test]
fn the_method_form_of_string_functions() {
    assert_eq!(
        at("local s = name:rep(3, $0)"),
        pair("s:rep(n [, sep])", "sep")
    );
    assert_eq!(
        at("local s = (\"%d\"):format($0)"),
        pair("s:format(...)", "...")
    );
}

#[test]
fn the_active_parameter_counts_top_level_commas() {
    assert_eq!(at("string.rep($0)").1, "s");
    assert_eq!(at("string.rep(\"a\"$0)").1, "s");
    assert_eq!(at("string.rep(\"a\",$0)").1, "n");
    assert_eq!(at("string.rep(\"a\", 3, $0)").1, "sep");
}

#[test]
fn a_nested_call_inside_an_argument_is_the_one_answered() {
    assert_eq!(at("string.rep(tostring($0), 2)"), pair("tostring(v)", "v"));
    // Back in the outer call after the inner one closed.
    assert_eq!(
        at("string.rep(tostring(x), $0)"),
        pair("string.rep(s, n [, sep])", "n")
    );
}

#[test]
fn commas_and_parentheses_in_strings_tables_and_comments_do_not_count() {
    assert_eq!(at("string.rep(\"a, (b\", $0)").1, "n");
    assert_eq!(at("string.rep('(,', $0)").1, "n");
    assert_eq!(at("string.rep({ 1, 2, 3 }, $0)").1, "n");
    assert_eq!(at("string.rep(t[f(1, 2)], $0)").1, "n");
    assert_eq!(
        at("string.rep(\"a\", -- a comment, with (commas\n        $0)").1,
        "n"
    );
    assert_eq!(at("string.rep(\"a\", --[[ x, y ]] $0)").1, "n");
    assert_eq!(at("string.rep(function(a, b) return a end, $0)").1, "n");
}

#[test]
fn inside_a_table_argument_the_call_stays_and_its_commas_are_the_tables() {
    assert_eq!(at("string.rep(s, { 1, 2, $0 })").1, "n");
    assert_eq!(
        at("setResult({ grasped = true, width = $0 })").1,
        "{ grasped: bool, width: float }"
    );
}

#[test]
fn a_multi_line_call() {
    assert_eq!(
        at("string.format(\n        \"%d %d\",\n        1,\n        $0\n      )"),
        pair("string.format(formatstring, ...)", "...")
    );
    assert_eq!(
        at("printf(\n        \"%1 %2\",\n        x,\n        $0\n      )").1,
        "%2"
    );
}

#[test]
fn a_script_on_the_at_line() {
    let text = "m {\n  --> a {\n    port done true\n    resultType bool\n    entry @{ setResult($0) }@\n  }\n}\n";
    let found = help(text).expect("help");
    assert_eq!(found.label, "setResult(bool)");
}

#[test]
fn a_crlf_file() {
    let text = cell("x = 1\n      string.rep(\"a\",\n        $0)").replace('\n', "\r\n");
    let found = help(&text).expect("help");
    assert_eq!(found.label, "string.rep(s, n [, sep])");
    assert_eq!(found.active_parameter, 1);
}

#[test]
fn emoji_before_the_cursor() {
    assert_eq!(at("print(\"🤖 grasp\") string.rep(\"🤖, 🦾\", $0)").1, "n");
}

#[test]
fn an_unfinished_string_argument_still_answers() {
    assert_eq!(at("printf(\"%1 and %2$0").0, "printf(fmt: string, ...)");
}

#[test]
fn no_help_outside_calls_scripts_or_known_functions() {
    for script in [
        "x = 1$0",
        "print(x)$0",
        "print$0(x)",
        "mine(1, $0)",
        "local t = { a = 1, $0 }",
        "print(x) -- string.rep($0",
        "-- print($0",
        "x = unknown.thing($0)",
        "local function f(a, $0",
        "function t:m(a, $0",
        "print(a\n      x = 1 $0",
    ] {
        assert_eq!(help(&cell(script)), None, "{script:?}");
    }
    // A description block is text, not Lua.
    let description = "m {\n  clientData { description: @{ print($0 }@; }\n  port done true\n}\n";
    assert_eq!(help(description), None);
    // In a port condition (not a script).
    let condition =
        "m {\n  port done child($0\"a\").port(\"done\")\n  --> a { port done true }\n}\n";
    assert_eq!(help(condition), None);
}

#[test]
fn a_local_shadowing_a_robot_function_is_not_it() {
    assert_eq!(help(&cell("local print = 1\n      print($0)")), None);
    // A local holding one is.
    assert_eq!(at("local say = print\n      say(1, $0)").0, "print(...)");
}

#[test]
fn every_call_in_frankas_scripts_gets_the_signature_of_its_callee() {
    if lf_test_support::missing_corpus() {
        return;
    }
    use lf_check::lua::tokens::{classify, LuaClass};
    let sources = lf_test_support::corpus_lf_files("");
    assert!(sources.len() >= 11, "{sources:?}");
    let (mut answered, mut robot) = (0, 0);
    for path in sources {
        let text = std::fs::read_to_string(&path).expect("a corpus source");
        let fixture = Fixture::new(&text);
        let source = &fixture.file;
        let parse = source.parse();
        for token in &parse.tokens {
            if token.kind != lf_syntax::TokenKind::Script {
                continue;
            }
            let content = lf_syntax::Span::new(token.span.start + 2, token.span.end - 2);
            for (span, class) in classify(&text[content.range()], content.start) {
                let symbol = &text[span.range()];
                if class != LuaClass::Operator || (symbol != "(" && symbol != ",") {
                    continue;
                }
                // What an editor asks after each trigger character: never a panic.
                let found = signature_help(&fixture.snapshot, source, span.end);
                if symbol != "(" {
                    continue;
                }
                let before = &text[..span.start as usize];
                let callee_start = before
                    .trim_end_matches(|c: char| c.is_ascii_alphanumeric() || c == '_' || c == '.')
                    .len();
                let callee = &before[callee_start..];
                let is_robot = [
                    "setResult",
                    "setVariable",
                    "print",
                    "printf",
                    "abs",
                    "child",
                ]
                .contains(&callee);
                let std = lf_check::lua::stdlib::std_name(callee).and_then(|s| s.signature);
                let where_ = format!("{}:{}", path.display(), span.start);
                if is_robot {
                    let help = found
                        .as_ref()
                        .unwrap_or_else(|| panic!("{callee} at {where_}"));
                    assert!(
                        help.label.starts_with(&format!("{callee}(")),
                        "{where_}: {help:?}"
                    );
                    robot += 1;
                } else if let Some(signature) = std {
                    let help = found
                        .as_ref()
                        .unwrap_or_else(|| panic!("{callee} at {where_}"));
                    assert_eq!(help.label, signature, "{where_}");
                }
                if found.is_some() {
                    answered += 1;
                }
            }
        }
    }
    assert!(robot >= 50, "robot calls answered: {robot}");
    assert!(answered >= robot, "{answered}");
}

/// Signature help at the cursor in Franka's layout with RaceCom descriptors: the world binds
/// `gripper` to `services/msg` and names an event of `camera`.
fn with_services(script: &str) -> SignatureHelp {
    let fixture = Fixture::workspace(&support::GRIPPER_APP.replace("SCRIPT", script));
    signature_help(&fixture.snapshot, &fixture.file, fixture.offset)
        .unwrap_or_else(|| panic!("no signature help in {script:?}"))
}

#[test]
fn services_operations_and_requests_come_from_the_descriptors() {
    let found = with_services("local g = service($0)");
    assert_eq!(found.label, "service(name: \"camera\" | \"gripper\")");
    assert_eq!(
        with_services("service(\"gripper\").operation(\"$0\")").label,
        "service(\"gripper\").operation(name: \"Grasp\" | \"Release\")"
    );
    assert_eq!(
        with_services("service(\"camera\").event($0)").label,
        "service(\"camera\").event(name: \"frame\")"
    );
    let call = with_services("service(\"gripper\").operation(\"Grasp\").call($0)");
    assert_eq!(
        call.label,
        "service(\"gripper\").operation(\"Grasp\").call(request: { width: float, force: float })"
    );
    assert!(
        call.documentation
            .contains(".call({ width = 0.0, force = 0.0 })"),
        "{}",
        call.documentation
    );
    // Through a local holding the operation.
    let local = with_services(
        "local grasp = service(\"gripper\").operation(\"Grasp\")\n    grasp.call({ $0 })",
    );
    assert_eq!(local.label, call.label);
}
