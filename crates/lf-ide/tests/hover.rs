//! Hover texts at a `$0` cursor.

mod support;
use support::Fixture;

fn hover(text: &str) -> Option<(String, String)> {
    let fixture = Fixture::new(text);
    let hover = lf_ide::hover::hover(&fixture.resolver(), &fixture.file, fixture.offset)?;
    let covered = Fixture::text(&fixture.file, hover.span).to_string();
    Some((hover.markdown, covered))
}

const MACHINE: &str = "machine {
  port done child(\"work\").port(\"ok\")
  --> work {
    port ok true
    resultType { float x; }
  }
}
";

fn at(needle: &str, delta: usize) -> String {
    let at = MACHINE.find(needle).expect("needle") + delta;
    format!("{}$0{}", &MACHINE[..at], &MACHINE[at..])
}

#[test]
fn a_child_name_in_child_call_hovers_as_the_state() {
    let (markdown, covered) = hover(&at("work\")", 1)).expect("a hover");
    assert!(
        markdown.starts_with("**state** `work` in `machine`"),
        "{markdown}"
    );
    assert!(
        markdown.contains("`ok`"),
        "its ports are listed: {markdown}"
    );
    assert_eq!(covered, "work");
}

#[test]
fn a_state_declaration_hovers_with_its_kind() {
    let (markdown, covered) = hover(&at("machine", 2)).expect("a hover");
    assert!(
        markdown.starts_with("**state machine** `machine`"),
        "{markdown}"
    );
    assert!(markdown.contains("children: `work`"), "{markdown}");
    assert_eq!(covered, "machine");
}

#[test]
fn a_port_reference_hovers_as_the_port() {
    let (markdown, covered) = hover(&at("ok\")", 1)).expect("a hover");
    assert!(
        markdown.starts_with("**port** `ok` of `machine.work`"),
        "{markdown}"
    );
    assert_eq!(covered, "ok");
}

#[test]
fn builtins_hover_with_the_table_text() {
    let (markdown, covered) = hover(&at("child(", 2)).expect("a hover");
    assert_eq!(
        markdown,
        lf_check::builtins::builtin("child").expect("child").doc
    );
    assert_eq!(covered, "child");
}

#[test]
fn set_result_inside_lua_hovers() {
    let text = "m {\n  entry @{ setRe$0sult(1) }@\n}\n";
    let (markdown, covered) = hover(text).expect("a hover");
    assert!(markdown.starts_with("`setResult(v)` (Lua)"), "{markdown}");
    assert_eq!(covered, "setResult");
}

#[test]
fn whitespace_has_no_hover() {
    assert!(hover("m {\n $0 port done true\n}\n").is_none());
}

#[test]
fn a_link_names_the_linked_file_by_its_workspace_relative_path() {
    let text = "//- app/sources/app.lf
app {
  --> w$0ork <- motion {
    port done -> work
  }
}
//- app/sources/motion.lf
motion {
  port done true
}
";
    let fixture = Fixture::workspace(text);
    let hover =
        lf_ide::hover::hover(&fixture.resolver(), &fixture.file, fixture.offset).expect("a hover");
    assert!(
        hover.markdown.starts_with("**link** `work`"),
        "{}",
        hover.markdown
    );
    let root = fixture.snapshot.roots[0].display();
    let link =
        format!("defined in [app/sources/motion.lf:1](file://{root}/app/sources/motion.lf#L1)");
    assert!(hover.markdown.contains(&link), "{}", hover.markdown);
}

#[test]
fn a_linked_result_field_hovers_with_the_type_lf_check_resolved() {
    let text = "//- app/sources/app.lf
app {
  port done child(\"work\").result.wei$0ght > 1
  --> work <- motion {
    port done -> work
  }
}
//- app/sources/motion.lf
motion {
  port done true
  resultType { float weight; }
}
";
    let fixture = Fixture::analysed("linked-result", text);
    let hover =
        lf_ide::hover::hover(&fixture.resolver(), &fixture.file, fixture.offset).expect("a hover");
    assert!(
        hover
            .markdown
            .starts_with("**field** `child(\"work\").result.weight`\n```lf\nfloat weight;\n```"),
        "{}",
        hover.markdown
    );
    assert!(
        hover.markdown.contains("`motion` (linked by `work`)"),
        "{}",
        hover.markdown
    );
}
