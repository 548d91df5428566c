//! LF3xxx: fixtures in `tests/fixtures/lua/*.lf` (snapshots of code, severity, range,
//! message) and the exact `.lf` positions of Lua errors (spec §4.5.4).

use lf_check::lua;
use lf_syntax::{Diagnostic, Encoding, LineIndex};

mod common;
use common::{corpus_sources, render};

const FIXTURES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/lua");

fn check(text: &str) -> Vec<Diagnostic> {
    let parse = lf_syntax::parse(text);
    assert!(
        !parse.has_errors(),
        "syntax errors: {:?}",
        parse.diagnostics
    );
    let machine = parse
        .file
        .root
        .as_ref()
        .map_or("", |r| r.name.text.as_str())
        .to_string();
    lua::check(&parse.file, text, &machine)
}

/// Syntax (LF30xx) and meaning (LF31xx) of the scripts.
fn check_all(text: &str) -> Vec<Diagnostic> {
    let parse = lf_syntax::parse(text);
    let mut diagnostics = check(text);
    // What the scripts mean (LF31xx) comes with the semantic model.
    let model = lf_check::model::FileModel::build(
        &parse.file,
        text,
        &lf_check::model::NoMachines,
        Vec::new(),
    );
    diagnostics.extend(model.lua_diagnostics().iter().cloned());
    lf_syntax::diagnostic::sort(&mut diagnostics);
    diagnostics
}

/// `line:col` (1-based, Unicode scalars) of the first diagnostic, and its message.
fn first(text: &str) -> (String, String) {
    let diagnostics = check(text);
    let Some(d) = diagnostics.first() else {
        panic!("no diagnostic for {text:?}");
    };
    let index = LineIndex::new(text);
    let at = index.line_col(text, d.span.start, Encoding::Scalar);
    (
        format!("{}:{}", at.line + 1, at.column + 1),
        d.message.clone(),
    )
}

#[test]
fn fixtures() {
    insta::glob!("fixtures/lua/*.lf", |path| {
        let text = std::fs::read_to_string(path).unwrap_or_default();
        let diagnostics = check_all(&text);
        let name = path.file_stem().and_then(|s| s.to_str()).unwrap_or("");
        if name.ends_with("_ok") {
            assert!(
                diagnostics.is_empty(),
                "{name}: {}",
                render(&text, &diagnostics)
            );
        } else {
            let code = name.split('_').next().unwrap_or("").to_uppercase();
            assert!(
                !code.starts_with("LF") || diagnostics.iter().any(|d| d.code.as_str() == code),
                "{name}: {}",
                render(&text, &diagnostics)
            );
            assert!(!diagnostics.is_empty(), "{name} reports nothing");
        }
        insta::assert_snapshot!(render(&text, &diagnostics));
    });
}

#[test]
fn undefined_globals_may_be_misspelt_lua_words() {
    // `tru` and `nill` are globals to Lua: LF3108 offers the literal they were meant to be.
    let path = std::path::Path::new(FIXTURES).join("lf3108_misspelt_literal.lf");
    let text = std::fs::read_to_string(&path).expect("fixture");
    let helps: Vec<String> = check_all(&text)
        .into_iter()
        .filter(|d| d.code.as_str() == "LF3108")
        .filter_map(|d| d.help)
        .collect();
    assert_eq!(helps, ["did you mean `true`?", "did you mean `nil`?"]);
}

#[test]
fn every_lua_code_has_a_failing_and_a_passing_fixture() {
    // Service checks need a workspace (descriptors, worlds): their cases are folders in
    // `fixtures/bundles/`, run by `checks.rs`.
    let fixtures = std::path::Path::new(FIXTURES)
        .parent()
        .expect("fixtures folder");
    common::assert_fixture_pairs(fixtures, "LF3");
}

#[test]
fn error_on_the_first_line_counts_columns_after_the_opening() {
    // The `=` of `==` before `@{` must not be taken for Lua's token.
    let text = "s {\n  port p true\n  action parameter == 1 @{ local = 2 }@\n}\n";
    let (at, message) = first(text);
    assert_eq!(at, "3:34");
    assert_eq!(message, "Lua: <name> expected near '='");
}

#[test]
fn error_inside_a_multi_line_script() {
    let text = "s {\n  port p true\n  entry @{\n    local a = 1\n    local b = a +\n    print(b)\n    x y\n  }@\n}\n";
    let (at, message) = first(text);
    // Lua line 5 of the script (the `@{` line is 1) is `.lf` line 7; `y` is the token.
    assert_eq!(at, "7:7");
    assert_eq!(message, "Lua: syntax error near 'y'");
}

#[test]
fn error_at_eof_points_at_the_closing_delimiter() {
    let text = "s {\n  port p true\n  entry @{\n    if ready then\n      go()\n  }@\n}\n";
    let (at, message) = first(text);
    assert_eq!(at, "6:3");
    assert_eq!(
        message,
        "Lua: 'end' expected (to close 'if' at line 2) near <eof>"
    );
    // Lua's "line 2" is the `if` line of the file, given as the related position.
    let diagnostics = check(text);
    let related = diagnostics
        .first()
        .and_then(|d| d.related.first())
        .map(|r| r.span);
    assert_eq!(related.map(|span| span.text(text)), Some("if ready then"));
}

#[test]
fn crlf_files_map_to_the_same_lines() {
    let lf = "s {\n  port p true\n  entry @{\n    local a = 1\n    local b = = 2\n  }@\n}\n";
    let crlf = lf.replace('\n', "\r\n");
    assert_eq!(first(lf), first(&crlf));
    assert_eq!(first(&crlf).0, "5:13");
}

#[test]
fn non_ascii_text_before_the_error_counts_in_characters() {
    let text = "s {\n  port p true\n  entry @{\n    print(\"Größe ✓\")\n    print(\"ä\") x = = 1\n  }@\n}\n";
    let (at, message) = first(text);
    // `print("ä") x ` is 13 characters (14 bytes) after the 4-space indent: the first `=`.
    assert_eq!(at, "5:18");
    assert_eq!(message, "Lua: unexpected symbol near '='");
}

#[test]
fn a_token_lua_cannot_print_falls_back_to_the_first_non_blank() {
    let text = "s {\n  port p true\n  entry @{\n    local ü = 1\n  }@\n}\n";
    let (at, message) = first(text);
    assert_eq!(at, "4:5");
    assert!(message.starts_with("Lua: "), "{message}");
}

#[test]
fn chunks_are_named_after_the_state_path() {
    let text = "m {\n  port p true\n  --> a {\n    port q true\n    action true @{ print(1) }@\n    action true @{ print( }@\n  }\n}\n";
    let (_, message) = first(text);
    // The chunk name (`m.a.action#2`) prefixes Lua's message and is stripped.
    assert_eq!(message, "Lua: unexpected symbol near <eof>");
}

#[test]
fn checks_run_on_many_threads() {
    let text = "s {\n  port p true\n  entry @{ if x then }@\n}\n".to_string();
    let handles: Vec<_> = (0..4)
        .map(|_| {
            let text = text.clone();
            std::thread::spawn(move || check(&text).len())
        })
        .collect();
    for handle in handles {
        assert_eq!(handle.join().ok(), Some(1));
    }
}

#[test]
fn corpus_scripts_compile() {
    if lf_test_support::missing_corpus() {
        return;
    }
    let files = corpus_sources();
    assert_eq!(files.len(), 11);
    for path in files {
        let text = std::fs::read_to_string(&path).unwrap_or_default();
        let diagnostics = check(&text);
        assert!(
            diagnostics.is_empty(),
            "{}:\n{}",
            path.display(),
            render(&text, &diagnostics)
        );
    }
}

#[test]
fn an_unclosed_script_is_left_to_the_syntax_error() {
    let text = "s {\n  port p true\n  entry @{ if x then\n}\n";
    let parse = lf_syntax::parse(text);
    assert!(parse
        .diagnostics
        .iter()
        .any(|d| d.code == lf_syntax::Code::LF0002));
    let body = parse.file.root.as_ref().and_then(|root| root.body());
    assert!(
        body.is_some_and(|body| body.entry().is_some()),
        "the script is kept"
    );
    assert!(lua::check(&parse.file, text, "s").is_empty());
}

/// lfc and `luac5.3 -p` (Debian `lua5.3`, installed by `.ci/run`) agree on what compiles:
/// 5.3-only and 5.4-only syntax, integer division, `goto`, bit operators.
#[test]
fn agrees_with_luac_5_3() {
    let scripts = [
        ("local x = 1 // 2", true),
        ("local y = 3 & 5 | 1 ~ 2 << 1", true),
        ("goto done ::done::", true),
        ("local s <const> = 1", false),
        ("local f <close> = nil", false),
        ("if x then", false),
        ("for i = 1, 3 do print(i) end", true),
        ("local t = { 1, 2, }; return t", true),
        ("x = = 1", false),
    ];
    let dir = std::env::temp_dir().join(format!("lf-check-luac-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    for (script, compiles) in scripts {
        let file = dir.join("script.lua");
        std::fs::write(&file, script).expect("write script");
        let luac = std::process::Command::new("luac5.3")
            .arg("-p")
            .arg(&file)
            .output()
            .expect("luac5.3 runs (Debian package lua5.3; .ci/run installs it)");
        assert_eq!(luac.status.success(), compiles, "luac5.3 on {script:?}");
        let text = format!("m {{\n  port done true\n  entry @{{ {script} }}@\n}}\n");
        let errors = check(&text)
            .iter()
            .filter(|d| d.severity == lf_syntax::Severity::Error)
            .count();
        assert_eq!(errors == 0, compiles, "lfc on {script:?}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The uses of the robot API in scripts are occurrences at exact `.lf` bytes: a script on the
/// `@{` line, CRLF line ends, non-ASCII text before the name.
#[test]
fn script_uses_keep_exact_positions() {
    use lf_check::model::{Def, FileModel, NoMachines, Resolved, Role};
    let text = "m {\r\n  port done child(\"c\").port(\"ok\")\r\n  parameterType { float width; }\r\n  entry @{ print(\"🤖\", parameter.width) }@\r\n  exit @{\r\n    -- ロボット\r\n    local g = child(\"c\")\r\n    print(g.result.ok, g.port(\"ok\"))\r\n  }@\r\n  --> c { port ok true resultType { bool ok; } }\r\n}\r\n";
    let parse = lf_syntax::parse(text);
    assert!(!parse.has_errors(), "{:?}", parse.diagnostics);
    let model = FileModel::build(&parse.file, text, &NoMachines, Vec::new());
    let written = |role: fn(&Role) -> bool| -> Vec<&str> {
        model
            .occurrences()
            .iter()
            .filter(|o| role(&o.role))
            .filter(|o| {
                text.find("entry @{")
                    .is_some_and(|at| o.span.start as usize > at)
            })
            .map(|o| &text[o.span.range()])
            .collect()
    };
    assert_eq!(written(|r| matches!(r, Role::Member { .. })), vec!["width"]);
    assert_eq!(
        written(|r| matches!(r, Role::ChildResult { fields, .. } if !fields.is_empty())),
        vec!["ok"]
    );
    assert_eq!(
        written(|r| matches!(r, Role::LuaLocal { .. })),
        vec!["g", "g", "g"]
    );
    // `child("c")` in the script names the state c; `g.port("ok")` its port.
    let child = model
        .occurrences()
        .iter()
        .rfind(|o| matches!(o.role, Role::StateRef { .. }))
        .expect("child(\"c\") in the script");
    assert_eq!(&text[child.span.range()], "c");
    assert_eq!(
        child.resolved,
        Resolved::Local(Def::State(["m".to_string(), "c".to_string()].into()))
    );
    let port = model
        .occurrences()
        .iter()
        .rfind(|o| matches!(o.role, Role::PortRef { .. }))
        .expect("g.port(\"ok\")");
    assert_eq!(&text[port.span.range()], "ok");
    assert!(matches!(port.resolved, Resolved::Local(Def::Port { .. })));
    assert!(
        model.lua_diagnostics().is_empty(),
        "{:?}",
        model.lua_diagnostics()
    );
}
