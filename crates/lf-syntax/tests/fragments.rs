//! Expressions and types parsed alone (`parse_expression`, `parse_type`): the same rules as in
//! a file, spans into the fragment's own text, and one LF0010 for text after the fragment.

use lf_syntax::ast::{Element, ExprKind, StateKind, TypeKind};
use lf_syntax::{parse, parse_expression, parse_type, Code};

fn codes<T>(fragment: &lf_syntax::Fragment<T>) -> Vec<Code> {
    fragment.diagnostics.iter().map(|d| d.code).collect()
}

#[test]
fn an_expression_alone_is_read_as_in_a_port_condition() {
    let text = r#"child("grip").port("held") and parameter.width > 0.02"#;
    let fragment = parse_expression(text);
    assert!(
        fragment.diagnostics.is_empty(),
        "{:?}",
        fragment.diagnostics
    );
    let expr = fragment.node.expect("an expression");
    assert_eq!(expr.span.range(), 0..text.len());

    // The same text as a port's condition in a file gives the same tree, spans aside.
    let file = format!("m {{\n  port done {text} -> done\n}}\n");
    let parse = parse(&file);
    let Some(StateKind::Inline(body)) = parse.file.root.map(|root| root.kind) else {
        panic!("an inline root");
    };
    let Some(Element::Port(port)) = body.elements.first() else {
        panic!("a port");
    };
    let in_file = port.condition.as_ref().expect("a condition");
    assert_eq!(without_spans(&in_file.kind), without_spans(&expr.kind));
}

/// A tree's Debug text with every `start..end` span left out.
fn without_spans(kind: &ExprKind) -> String {
    let text = format!("{kind:?}");
    let mut out = String::new();
    let mut rest = text.as_str();
    while let Some(at) = rest.find("..") {
        let (before, after) = rest.split_at(at);
        out.push_str(before.trim_end_matches(|c: char| c.is_ascii_digit()));
        rest = after[2..].trim_start_matches(|c: char| c.is_ascii_digit());
    }
    out.push_str(rest);
    out
}

#[test]
fn text_after_an_expression_is_one_error_at_its_start() {
    let fragment = parse_expression("a + 1 b c");
    assert_eq!(codes(&fragment), vec![Code::LF0010]);
    let diagnostic = &fragment.diagnostics[0];
    assert_eq!(diagnostic.span.range(), 6..7);
    assert_eq!(
        diagnostic.message,
        "expected the end of the expression, found `b`"
    );
    assert!(matches!(
        fragment.node.map(|e| e.kind),
        Some(ExprKind::Binary { .. })
    ));
}

#[test]
fn an_empty_expression_is_an_error_not_a_missing_state() {
    let fragment = parse_expression("   ");
    assert!(fragment.has_errors());
    assert!(
        !codes(&fragment).contains(&Code::LF0014),
        "{:?}",
        fragment.diagnostics
    );
}

#[test]
fn types_alone() {
    for (text, check) in [
        (
            "int",
            (|k: &TypeKind| matches!(k, TypeKind::Base(_))) as fn(&TypeKind) -> bool,
        ),
        ("[3]float", |k| {
            matches!(
                k,
                TypeKind::Array {
                    length: Some(_),
                    ..
                }
            )
        }),
        ("[]string", |k| {
            matches!(k, TypeKind::Array { length: None, .. })
        }),
        (
            "{ int request; { bool ok; } result; string error; }",
            |k| matches!(k, TypeKind::Struct(fields) if fields.len() == 3),
        ),
    ] {
        let fragment = parse_type(text);
        assert!(
            fragment.diagnostics.is_empty(),
            "{text}: {:?}",
            fragment.diagnostics
        );
        let ty = fragment.node.expect("a type");
        assert!(check(&ty.kind), "{text}: {:?}", ty.kind);
        assert_eq!(ty.span.range(), 0..text.len(), "{text}");
    }
}

#[test]
fn a_type_followed_by_more_is_an_error_there() {
    let fragment = parse_type("{ int a; } } other {");
    assert_eq!(codes(&fragment), vec![Code::LF0010]);
    assert_eq!(fragment.diagnostics[0].span.start, 11);
    assert_eq!(
        fragment.diagnostics[0].message,
        "expected the end of the type, found `}`"
    );
}

#[test]
fn an_unknown_type_word_is_the_file_rules_error() {
    let fragment = parse_type("integer");
    assert_eq!(codes(&fragment), vec![Code::LF0010]);
    assert_eq!(
        fragment.diagnostics[0].message,
        "expected a type, found `integer`"
    );
}

#[test]
fn deep_fragments_keep_the_nesting_limit() {
    let text = format!("{}1{}", "(".repeat(400), ")".repeat(400));
    let fragment = parse_expression(&text);
    assert_eq!(codes(&fragment), vec![Code::LF0023]);
}
