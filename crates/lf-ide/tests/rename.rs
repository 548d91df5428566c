//! Rename at a `$0` cursor: edits, and the refusals.

mod support;
use lf_ide::rename::{self, RenameError};
use support::Fixture;

fn renamed(text: &str, new_name: &str) -> Result<Vec<(String, String)>, RenameError> {
    let fixture = Fixture::workspace(text);
    let edits = rename::rename(&fixture.resolver(), &fixture.file, fixture.offset, new_name)?;
    let mut out = Vec::new();
    for (file, spans) in edits {
        let mut result = file.text.clone();
        let mut spans = spans;
        spans.sort_by_key(|s| std::cmp::Reverse(s.start));
        for span in spans {
            result.replace_range(span.range(), new_name);
        }
        let name = file
            .path
            .as_ref()
            .unwrap()
            .file_name()
            .unwrap()
            .to_string_lossy()
            .into_owned();
        out.push((name, result));
    }
    out.sort();
    Ok(out)
}

#[test]
fn a_state_and_every_use_are_renamed() {
    let text = "m {\n  port done child(\"b\").port(\"ok\")\n  --> a { port done true -> b }\n  b$0 { port ok true }\n}\n";
    let out = renamed(text, "c").expect("renamed");
    assert_eq!(
        out,
        vec![(
            "main.lf".to_string(),
            "m {\n  port done child(\"c\").port(\"ok\")\n  --> a { port done true -> c }\n  c { port ok true }\n}\n".to_string()
        )]
    );
}

#[test]
fn a_machine_port_is_renamed_in_the_linking_file_too() {
    let text = "//- app.lf
app {
  --> work <- motion {
    port done -> work
  }
}
//- motion.lf
motion {
  port do$0ne true
}
";
    let out = renamed(text, "finished").expect("renamed");
    assert_eq!(out.len(), 2);
    assert!(out[0].1.contains("port finished -> work"), "{}", out[0].1);
    assert!(out[1].1.contains("port finished true"), "{}", out[1].1);
}

#[test]
fn invalid_names_keywords_and_clashes_are_refused() {
    let text = "m {\n  --> a$0 { port done true -> b }\n  b { port ok true }\n}\n";
    assert!(matches!(
        renamed(text, "1x"),
        Err(RenameError::InvalidName(_))
    ));
    assert!(matches!(
        renamed(text, "port"),
        Err(RenameError::Keyword(_))
    ));
    assert!(renamed(text, "b").is_err(), "a sibling of that name exists");
}

#[test]
fn the_root_is_not_renamed() {
    let text = "m$0 {\n  port done true\n}\n";
    assert!(renamed(text, "n").is_err());
}

#[test]
fn prepare_gives_the_name_range() {
    let text = "m {\n  --> alpha { port done true -> al$0pha }\n}\n";
    let fixture = Fixture::new(text);
    let (_, span) =
        rename::prepare(&fixture.resolver(), &fixture.file, fixture.offset).expect("renamable");
    assert_eq!(Fixture::text(&fixture.file, span), "alpha");
}
