//! Completion at a `$0` cursor.

mod support;
use lf_ide::completion::{self, CompletionKind, Insert};
use support::{labels, Fixture};

#[test]
fn child_call_offers_the_children() {
    let text =
        "m {\n  port done child(\"$0\n  --> alpha { port ok true }\n  beta { port ok true }\n}\n";
    let got = labels(text);
    assert!(
        got.contains(&"alpha".to_string()) && got.contains(&"beta".to_string()),
        "{got:?}"
    );
}

#[test]
fn a_port_target_offers_the_siblings() {
    let text = "m {\n  --> alpha { port ok true -> $0 }\n  beta { port ok true }\n}\n";
    let got = labels(text);
    assert!(got.contains(&"beta".to_string()), "{got:?}");
}

#[test]
fn an_expression_start_offers_builtins_then_keywords() {
    let text = "m {\n  port done $0\n}\n";
    let got = labels(text);
    assert_eq!(
        got,
        [
            "parameter",
            "result",
            "variable",
            "child",
            "service",
            "not",
            "true",
            "false",
            "nil"
        ]
    );
}

#[test]
fn an_element_start_offers_snippets_with_a_plain_fallback() {
    let text = "m {\n  $0\n}\n";
    let fixture = Fixture::new(text);
    let items = completion::complete(&fixture.snapshot, &fixture.file, fixture.offset);
    let port = items.iter().find(|i| i.label == "port").expect("port");
    assert_eq!(port.kind, CompletionKind::Keyword);
    assert_eq!(
        port.insert,
        Some(Insert::Snippet("port ${1:name} ${2:condition}".into()))
    );
    assert_eq!(port.plain_insert().as_deref(), Some("port name condition"));
    let entry = items.iter().find(|i| i.label == "entry").expect("entry");
    assert_eq!(entry.plain_insert().as_deref(), Some("entry @{\n\t\n}@"));
}

#[test]
fn client_data_offers_the_desk_keys() {
    let text = "m {\n  clientData {\n    $0\n  }\n}\n";
    let fixture = Fixture::new(text);
    let items = completion::complete(&fixture.snapshot, &fixture.file, fixture.offset);
    let keys: Vec<&str> = items.iter().map(|i| i.label.as_str()).collect();
    let known: Vec<&str> = lf_check::desk::KNOWN_FIELDS
        .iter()
        .map(|(k, _)| *k)
        .collect();
    assert_eq!(keys, known);
    assert_eq!(items[0].insert, Some(Insert::Text("type: ".into())));
}

#[test]
fn a_result_field_offers_the_result_type_fields() {
    let text = "m {\n  port done child(\"w\").result.$0\n  --> w {\n    port ok true\n    resultType { float x; int y; }\n  }\n}\n";
    let got = labels(text);
    assert_eq!(got, ["x", "y"]);
}

#[test]
fn a_link_target_offers_workspace_machines() {
    let text = "//- app.lf
app {
  --> work <- $0
}
//- motion.lf
motion {
  port done true
}
";
    let got = labels(text);
    assert!(got.contains(&"motion".to_string()), "{got:?}");
}

#[test]
fn a_linked_result_offers_the_fields_lf_check_resolved() {
    let text = "//- app/sources/app.lf
app {
  port done child(\"work\").result.$0
  --> work <- motion {
    port done -> work
  }
}
//- app/sources/motion.lf
motion {
  port done true
  resultType { float weight; string cause; }
}
";
    let fixture = Fixture::analysed("linked-completion", text);
    let items = lf_ide::completion::complete(&fixture.snapshot, &fixture.file, fixture.offset);
    let labels: Vec<&str> = items.iter().map(|i| i.label.as_str()).collect();
    assert_eq!(labels, ["weight", "cause"]);
}

#[test]
fn a_half_typed_member_at_the_end_of_a_line_leaves_the_next_element_alone() {
    // `result.` at the end of a line, `parameterType {` on the next: the type block stays a
    // type block, so the dynamic link it types still has its result fields.
    let text = "app {\n  port probe true and child(\"ask\").result.$0\n  parameterType {\n    { port done resultType { string name; } } asker;\n  }\n  --> ask <- parameter.asker {\n    port done\n  }\n}\n";
    assert_eq!(labels(text), ["name"]);
}

#[test]
fn an_edited_text_completes_links_as_the_last_analysis_resolved_them() {
    let text = "//- app/sources/app.lf
app {
  port done child(\"work\").result.weight > 0.0
  --> work <- motion {
    port done -> work
  }
}
//- app/sources/motion.lf
motion {
  port done true
  resultType { float weight; string cause; }
}
$0";
    let fixture = Fixture::analysed("inherited-completion", text);
    let analysed = fixture.file("app.lf");
    let typing = analysed
        .text
        .replacen(".result.weight > 0.0", ".result.", 1);
    let offset = typing.find(".result.").expect("typed") as u32 + 8;
    let complete = |edited: lf_ide::Source| {
        let edited = std::sync::Arc::new(edited);
        let mut snapshot = fixture.snapshot.clone();
        for file in &mut snapshot.files {
            if file.key == edited.key {
                *file = edited.clone();
            }
        }
        completion::complete(&snapshot, &edited, offset)
    };
    let edited = || {
        lf_ide::Source::from_text(
            analysed.key.clone(),
            analysed.path.clone(),
            Some(2),
            typing.clone(),
        )
    };
    assert!(
        complete(edited()).is_empty(),
        "nothing known without the earlier analysis"
    );
    let mut inheriting = edited();
    inheriting.inherit(&analysed);
    let items = complete(inheriting);
    let labels: Vec<&str> = items.iter().map(|i| i.label.as_str()).collect();
    assert_eq!(labels, ["weight", "cause"]);
}
