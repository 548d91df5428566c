//! Quick fixes at a `$0` cursor: exactly lf-check's attached fixes, each problem once.

mod support;
use lf_syntax::Span;
use support::Fixture;

fn fixes(name: &str, text: &str) -> Vec<(String, Vec<(String, String)>)> {
    let fixture = Fixture::analysed(name, text);
    lf_ide::actions::fixes(&fixture.file, Span::empty(fixture.offset))
        .into_iter()
        .map(|fix| {
            let edits = fix
                .edits
                .iter()
                .map(|(span, new)| (Fixture::text(&fixture.file, *span).to_string(), new.clone()))
                .collect();
            (fix.title, edits)
        })
        .collect()
}

#[test]
fn a_root_named_unlike_its_file_gets_one_rename() {
    // The server once recomputed this fix beside lf-check's: two renames for one problem.
    let got = fixes("root", "//- hello.lf\nHel$0lo {\n  port done true\n}\n");
    assert_eq!(
        got,
        [(
            "Rename the state to `hello` (the file's name)".to_string(),
            vec![("Hello".to_string(), "hello".to_string())]
        )]
    );
}

#[test]
fn a_misspelt_child_gets_did_you_mean() {
    let got = fixes(
        "child",
        "//- m.lf\nm {\n  port done child(\"wr$0ok\").port(\"ok\")\n  --> work { port ok true }\n}\n",
    );
    assert_eq!(
        got,
        [(
            "Did you mean `work`? (`wrok` → `work`)".to_string(),
            vec![("wrok".to_string(), "work".to_string())]
        )]
    );
}

#[test]
fn a_misspelt_sibling_target_gets_did_you_mean() {
    let got = fixes(
        "sibling",
        "//- m.lf\nm {\n  --> a { port done true -> sucess$0 }\n  success { port ok true }\n}\n",
    );
    assert_eq!(got.len(), 1, "{got:?}");
    assert_eq!(got[0].1, [("sucess".to_string(), "success".to_string())]);
}

#[test]
fn children_without_a_first_get_the_arrow() {
    let got = fixes(
        "first",
        "//- m.lf\nm$0 {\n  port done child(\"a\").port(\"ok\")\n  a { port ok true }\n}\n",
    );
    assert_eq!(
        got,
        [(
            "Mark `a` as the first child (`-->`)".to_string(),
            vec![(String::new(), "--> ".to_string())]
        )]
    );
}

#[test]
fn no_fix_where_there_is_no_problem() {
    let got = fixes(
        "clean",
        "//- m.lf\nm {\n  port done child(\"a\").port(\"ok\")\n  --> a$0 { port ok true }\n}\n",
    );
    assert_eq!(got, []);
}
