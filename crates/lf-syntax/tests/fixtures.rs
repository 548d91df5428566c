//! Fixture-driven tests: the reference corpus, the valid examples and the malformed fixtures,
//! each with an insta snapshot (AST outline or rendered diagnostics with exact positions).

mod common;

use common::{print_file, render_diagnostics};
use lf_syntax::{Code, Severity};

fn assert_lossless(text: &str, tokens: &[lf_syntax::Token]) {
    let mut offset = 0;
    let mut rebuilt = String::with_capacity(text.len());
    for token in tokens {
        assert_eq!(token.span.start, offset, "tokens must tile the input");
        assert!(token.span.end > token.span.start, "no empty tokens");
        rebuilt.push_str(token.span.text(text));
        offset = token.span.end;
    }
    assert_eq!(offset as usize, text.len());
    assert_eq!(rebuilt, text);
}

#[test]
fn corpus_files_parse_cleanly() {
    if lf_test_support::missing_corpus() {
        return;
    }
    let files = common::corpus_files();
    assert_eq!(files.len(), 11, "the reference platform has 11 sources");
    for path in files {
        let text = std::fs::read_to_string(&path).unwrap();
        let parse = lf_syntax::parse(&text);
        assert_lossless(&text, &parse.tokens);
        assert!(
            parse.diagnostics.is_empty(),
            "{}:\n{}",
            path.display(),
            render_diagnostics(&text, &parse.diagnostics)
        );
        let root = parse.file.root.as_ref().expect("a root");
        let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
        assert_eq!(root.name.text, stem);
        insta::assert_snapshot!(
            format!("corpus_{stem}"),
            print_file(&parse.file, &text, true)
        );
    }
}

#[test]
fn valid_fixtures_parse_cleanly() {
    insta::glob!("fixtures/valid/*.lf", |path| {
        let text = std::fs::read_to_string(path).unwrap();
        let parse = lf_syntax::parse(&text);
        assert_lossless(&text, &parse.tokens);
        assert!(
            parse.diagnostics.is_empty(),
            "{}:\n{}",
            path.display(),
            render_diagnostics(&text, &parse.diagnostics)
        );
        insta::assert_snapshot!(print_file(&parse.file, &text, true));
    });
}

#[test]
fn error_fixtures() {
    insta::glob!("fixtures/errors/*.lf", |path| {
        let bytes = std::fs::read(path).unwrap();
        let parse = lf_syntax::parse_bytes(&bytes);
        let text = String::from_utf8_lossy(&bytes);
        assert_lossless(&text, &parse.tokens);
        assert!(
            !parse.diagnostics.is_empty(),
            "{} should have diagnostics",
            path.display()
        );
        insta::assert_snapshot!(format!(
            "{}---\n{}",
            render_diagnostics(&text, &parse.diagnostics),
            print_file(&parse.file, &text, false)
        ));
    });
}

#[test]
fn invalid_utf8_is_lf0001_with_offset() {
    let bytes = b"a {\n  port done \xFF true\n}\n";
    let parse = lf_syntax::parse_bytes(bytes);
    assert_eq!(parse.diagnostics.len(), 1);
    let d = &parse.diagnostics[0];
    assert_eq!(d.code, Code::LF0001);
    assert_eq!(d.span.start, 16);
    assert!(d.message.contains("offset 16"), "{}", d.message);
    assert!(parse.file.root.is_none());
}

#[test]
fn depth_bomb_is_one_diagnostic() {
    let mut text = String::from("a {\n  port done ");
    text.extend(std::iter::repeat_n('(', 200_000));
    text.push_str("true");
    text.extend(std::iter::repeat_n(')', 200_000));
    text.push_str("\n}\n");
    let started = std::time::Instant::now();
    let parse = lf_syntax::parse(&text);
    assert!(started.elapsed().as_secs() < 5, "must be fast");
    assert_eq!(
        render_diagnostics(&text, &parse.diagnostics),
        "2:268-2:269 error[LF0023] nesting is deeper than 256 levels\n"
    );
    assert_lossless(&text, &parse.tokens);
}

#[test]
fn deep_but_allowed_nesting_parses() {
    // 250 levels of structs, parens and unary operators: within the limit, no diagnostics.
    for (open, close) in [("{ a: ", " }"), ("(", ")"), ("[", "]"), ("- ", "")] {
        let mut text = String::from("r {\n  port p true\n} where ");
        for _ in 0..250 {
            text.push_str(open);
        }
        text.push('1');
        for _ in 0..250 {
            text.push_str(close);
        }
        let parse = lf_syntax::parse(&text);
        assert_eq!(
            render_diagnostics(&text, &parse.diagnostics),
            "(no diagnostics)\n",
            "{open}"
        );
    }
}

#[test]
fn other_bombs_are_one_diagnostic() {
    let cases = [
        "not ".repeat(100_000),
        "x or ".repeat(100_000) + "x",
        "a .. ".repeat(100_000) + "a",
        "{ a: ".repeat(100_000),
        "[".repeat(100_000),
    ];
    for expr in cases {
        let text = format!("r {{ port p {expr} }}");
        let parse = lf_syntax::parse(&text);
        let codes: Vec<Code> = parse.diagnostics.iter().map(|d| d.code).collect();
        assert_eq!(codes, [Code::LF0023], "{}", &expr[..20]);
    }
    let states = "a { ".repeat(100_000);
    let parse = lf_syntax::parse(&states);
    let codes: Vec<Code> = parse.diagnostics.iter().map(|d| d.code).collect();
    assert_eq!(codes, [Code::LF0023]);
}

#[test]
fn string_script_is_a_warning_only() {
    let text = "a {\n  entry \"print(1)\"\n  port done true\n}\n";
    let parse = lf_syntax::parse(text);
    assert!(!parse.has_errors());
    assert_eq!(parse.diagnostics.len(), 1);
    assert_eq!(parse.diagnostics[0].code, Code::LF0020);
    assert_eq!(parse.diagnostics[0].severity, Severity::Warning);
}

#[test]
fn a_member_left_unfinished_at_a_line_end_leaves_the_next_element_to_the_body() {
    // Typing `result.` at the end of a line: the `parameterType` on the next line is the next
    // element, not a member name, so its block is still a type declaration.
    let text = "a {\n  port p true and result.\n  parameterType { float x; }\n}\n";
    let parse = lf_syntax::parse(text);
    assert_eq!(
        render_diagnostics(text, &parse.diagnostics),
        "3:3-3:16 error[LF0010] expected a member name, found `parameterType`\n"
    );
    let root = parse.file.root.as_ref().expect("a root");
    assert!(
        root.type_decl(lf_syntax::ast::TypeDeclKind::Parameter)
            .is_some(),
        "{}",
        print_file(&parse.file, text, false)
    );
    // On the same line, a structural keyword is a member name as before.
    let same_line = "a {\n  port p result.parameterType\n}\n";
    assert!(lf_syntax::parse(same_line).diagnostics.is_empty());
}
