//! The formatter on every corpus file and fixture: idempotent, the same comments in the same
//! order, script blocks byte for byte, and the same AST modulo spans. Formatted corpus files are
//! snapshots so the style can be reviewed.

mod common;

use lf_syntax::{format::format, TokenKind};

fn comments(text: &str) -> Vec<String> {
    lf_syntax::parse(text)
        .tokens
        .iter()
        .filter(|t| t.kind == TokenKind::Comment)
        .map(|t| t.span.text(text).trim_end().to_owned())
        .collect()
}

fn scripts(text: &str) -> Vec<String> {
    lf_syntax::parse(text)
        .tokens
        .iter()
        .filter(|t| t.kind == TokenKind::Script)
        .map(|t| t.span.text(text).to_owned())
        .collect()
}

fn check(name: &str, text: &str) -> String {
    let formatted = format(text).unwrap_or_else(|e| panic!("{name}: {e}"));
    let again = format(&formatted).unwrap_or_else(|e| panic!("{name} (second pass): {e}"));
    assert_eq!(again, formatted, "{name}: not idempotent");
    assert_eq!(
        comments(&formatted),
        comments(text),
        "{name}: comments changed"
    );
    assert_eq!(
        scripts(&formatted),
        scripts(text),
        "{name}: scripts changed"
    );
    let before = lf_syntax::parse(text);
    let after = lf_syntax::parse(&formatted);
    assert_eq!(
        common::print_file(&after.file, &formatted, false),
        common::print_file(&before.file, text, false),
        "{name}: meaning changed"
    );
    assert_eq!(after.diagnostics.len(), before.diagnostics.len(), "{name}");
    formatted
}

#[test]
fn corpus_files_format_stably() {
    for path in common::corpus_files() {
        let text = std::fs::read_to_string(&path).unwrap();
        let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
        let formatted = check(&stem, &text);
        insta::assert_snapshot!(format!("fmt_{stem}"), formatted);
    }
}

#[test]
fn fixtures_format_stably() {
    for path in common::fixture_files("valid") {
        let text = std::fs::read_to_string(&path).unwrap();
        let formatted = check(&path.display().to_string(), &text);
        let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
        insta::assert_snapshot!(format!("fmt_{stem}"), formatted);
    }
    // Malformed fixtures without errors (warnings only) format too; the others are refused.
    for path in common::fixture_files("errors") {
        let Ok(text) = std::fs::read_to_string(&path) else {
            continue;
        };
        let parse = lf_syntax::parse(&text);
        if parse.has_errors() {
            assert!(format(&text).is_err(), "{} must be refused", path.display());
        } else {
            check(&path.display().to_string(), &text);
        }
    }
}

#[test]
fn canonical_style() {
    let messy = "-- head\n\nr{port done result~=nil->a\n  clientData{name:\"r\"}\n--> a{port ok true}  b<-lib{port success->a} where {x:1;y:[1,2,3]}\n  parameterType{float x;[3]int y;}\n}where{x: - -1;}\n";
    let formatted = format(messy).unwrap();
    insta::assert_snapshot!(formatted);
    assert_eq!(format(&formatted).unwrap(), formatted);
}

#[test]
fn refuses_syntax_errors() {
    let error = format("a {\n  port done\n}\n").unwrap_err();
    assert!(error.to_string().contains("1 syntax error"), "{error}");
}

mod properties {
    use super::check;
    use proptest::prelude::*;

    const BASE: &str = "r {\n  port done child(\"a\").port(\"ok\") or x[1] > -2 and not y\n  clientData { name: \"r\"; d: @{ x }@; tags: [\"a\", \"b\"]; }\n  parameterType { []{ [3]float p; } ps; { port done resultType int } s; }\n  --> a <- lib { port ok -> b } where { ps: [1, 2.5]; q: { z: - -1; }; }\n  barrier b { -> c -> a }\n  c { action result == nil @{ f() }@ entry @{ g() }@ } where (1 + 2) * 3 .. \"s\"\n} where { t: 1; }\n";
    const TRIVIA: &[&str] = &[" ", "\n", "\n\n", "-- note\n", "\n  -- own line\n", "\t"];
    const TOKENS: &[&str] = &[
        " - ",
        " not ",
        " # ",
        " -1 ",
        " or ",
        " and ",
        " .. ",
        " + x ",
        " * 2 ",
        "(",
        ")",
        "[1]",
        ".m",
        "(1, 2)",
        " { a: 1; } ",
        " [1, 2] ",
        " ; ",
        ",",
        " x ",
        " 60. ",
        " \"s\" ",
        " @{ s }@ ",
        " port q true ",
        " --> z { } ",
        " barrier y { } ",
        " where 1 ",
        " <- lib { } ",
    ];

    proptest! {
        #![proptest_config(ProptestConfig { cases: 2_000, ..ProptestConfig::default() })]

        /// Whitespace and comments dropped between random tokens never break the formatter.
        #[test]
        fn comments_anywhere(inserts in prop::collection::vec((0usize..200, prop::sample::select(TRIVIA)), 0..8)) {
            let parse = lf_syntax::parse(BASE);
            let boundaries: Vec<u32> = parse.tokens.iter().map(|t| t.span.start).collect();
            let mut cuts: Vec<(usize, &str)> = inserts
                .iter()
                .map(|&(i, s)| (boundaries[i % boundaries.len()] as usize, s))
                .collect();
            cuts.sort();
            let mut text = String::new();
            let mut last = 0;
            for (at, s) in cuts {
                text.push_str(&BASE[last..at]);
                text.push_str(s);
                last = at;
            }
            text.push_str(&BASE[last..]);
            if !lf_syntax::parse(&text).has_errors() {
                check("generated", &text);
            }
        }

        /// Tokens spliced in at random: whatever still parses cleanly must format faithfully.
        #[test]
        fn tokens_anywhere(inserts in prop::collection::vec((0usize..200, prop::sample::select(TOKENS)), 1..4)) {
            let parse = lf_syntax::parse(BASE);
            let boundaries: Vec<u32> = parse.tokens.iter().map(|t| t.span.start).collect();
            let mut cuts: Vec<(usize, &str)> = inserts
                .iter()
                .map(|&(i, s)| (boundaries[i % boundaries.len()] as usize, s))
                .collect();
            cuts.sort();
            let mut text = String::new();
            let mut last = 0;
            for (at, s) in cuts {
                text.push_str(&BASE[last..at]);
                text.push_str(s);
                last = at;
            }
            text.push_str(&BASE[last..]);
            if !lf_syntax::parse(&text).has_errors() {
                check("generated", &text);
            }
        }
    }
}

#[test]
fn generated_machines_format_stably() {
    for seed in 0..8 {
        let text = lf_gen::state_machine("gen", 20_000, seed);
        check(&format!("lf-gen seed {seed}"), &text);
    }
}
