//! Highlighting classes of a small file.

mod support;
use lf_ide::highlight::{self, TokenClass};
use support::Fixture;

fn classes(text: &str) -> Vec<(String, TokenClass, bool, bool)> {
    let fixture = Fixture::new(text);
    highlight::highlights(&fixture.file)
        .into_iter()
        .map(|h| {
            (
                Fixture::text(&fixture.file, h.span).to_string(),
                h.class,
                h.declaration,
                h.builtin,
            )
        })
        .collect()
}

#[test]
fn names_are_classed_by_their_role() {
    let got =
        classes("m {\n  port done child(\"a\").port(\"ok\") -- c\n  --> a { port ok true }\n}\n");
    use TokenClass::*;
    let expected = [
        ("m", Class, true, false),
        ("port", Keyword, false, false),
        ("done", Property, true, false),
        ("child", Function, false, true),
        ("\"a\"", String, false, false),
        ("port", Function, false, true),
        ("\"ok\"", String, false, false),
        ("-- c", Comment, false, false),
        ("-->", Operator, false, false),
        ("a", Class, true, false),
        ("port", Keyword, false, false),
        ("ok", Property, true, false),
        ("true", Keyword, false, false),
    ];
    let expected: Vec<(std::string::String, TokenClass, bool, bool)> = expected
        .iter()
        .map(|(t, c, d, b)| (t.to_string(), *c, *d, *b))
        .collect();
    assert_eq!(got, expected);
}

#[test]
fn types_links_and_scripts() {
    let got = classes("m {\n  parameterType { float x; }\n  --> l <- motion { port done }\n  entry @{ x = 1 }@\n}\n");
    let find = |text: &str| {
        got.iter()
            .find(|(t, ..)| t == text)
            .map(|(_, c, d, b)| (*c, *d, *b))
    };
    assert_eq!(find("float"), Some((TokenClass::Type, false, true)));
    assert_eq!(find("x"), Some((TokenClass::Property, true, false)));
    assert_eq!(find("motion"), Some((TokenClass::Namespace, false, false)));
    // A script block is highlighted by its Lua tokens between its delimiters (issue 14).
    assert_eq!(find("@{"), Some((TokenClass::Macro, false, false)));
    assert_eq!(find("="), Some((TokenClass::Operator, false, false)));
    assert_eq!(find("1"), Some((TokenClass::Number, false, false)));
    assert_eq!(find("}@"), Some((TokenClass::Macro, false, false)));
}
