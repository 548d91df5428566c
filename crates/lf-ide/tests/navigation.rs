//! Definition, references and highlights at a `$0` cursor.

mod support;
use support::Fixture;

fn definition(text: &str) -> Option<(String, String)> {
    let fixture = Fixture::workspace(text);
    let (file, span) =
        lf_ide::navigation::definition(&fixture.resolver(), &fixture.file, fixture.offset)?;
    let name = file
        .path
        .as_ref()?
        .file_name()?
        .to_string_lossy()
        .into_owned();
    Some((name, Fixture::text(&file, span).to_string()))
}

#[test]
fn a_port_target_goes_to_the_sibling() {
    let text = "m {\n  --> a { port done true -> b$0 }\n  b { port done true }\n}\n";
    assert_eq!(definition(text), Some(("main.lf".into(), "b".into())));
}

#[test]
fn a_barrier_target_goes_to_the_sibling() {
    let text = "m {\n  --> barrier go { -> a$0 -> b }\n  a { port done true }\n  b { port done true }\n}\n";
    let fixture = Fixture::new(text);
    let (_, span) =
        lf_ide::navigation::definition(&fixture.resolver(), &fixture.file, fixture.offset)
            .expect("a definition");
    assert_eq!(
        span.start as usize,
        text.replace("$0", "").find("\n  a {").unwrap() + 3
    );
}

#[test]
fn child_call_goes_to_the_child() {
    let text = "m {\n  port done child(\"w$0\").port(\"ok\")\n  --> w { port ok true }\n}\n";
    assert_eq!(definition(text), Some(("main.lf".into(), "w".into())));
}

#[test]
fn a_link_target_goes_to_the_machine_file() {
    let text = "//- app.lf
app {
  --> work <- mot$0ion {
    port done -> work
  }
}
//- motion.lf
motion {
  port done true
}
";
    assert_eq!(
        definition(text),
        Some(("motion.lf".into(), "motion".into()))
    );
}

#[test]
fn a_link_body_port_goes_to_the_machine_root_port() {
    let text = "//- app.lf
app {
  --> work <- motion {
    port do$0ne -> work
  }
}
//- motion.lf
motion {
  port done true
}
";
    assert_eq!(definition(text), Some(("motion.lf".into(), "done".into())));
}

#[test]
fn a_result_field_goes_to_its_declaration() {
    let text = "m {\n  port done child(\"w\").result.x$0 > 1\n  --> w {\n    port ok true\n    resultType { float x; }\n  }\n}\n";
    assert_eq!(definition(text), Some(("main.lf".into(), "x".into())));
}

#[test]
fn nothing_to_go_to_in_a_keyword() {
    assert_eq!(definition("m {\n  po$0rt done true\n}\n"), None);
}

#[test]
fn references_of_a_state_cover_declaration_and_uses() {
    let text = "m {\n  port done child(\"b\").port(\"ok\")\n  --> a { port done true -> b }\n  b$0 { port ok true }\n}\n";
    let fixture = Fixture::new(text);
    let resolver = fixture.resolver();
    let all = lf_ide::navigation::references(&resolver, &fixture.file, fixture.offset, true)
        .expect("references");
    assert_eq!(all.len(), 3, "declaration, child(\"b\") and -> b");
    assert_eq!(all.iter().filter(|u| u.declaration).count(), 1);
    let uses = lf_ide::navigation::references(&resolver, &fixture.file, fixture.offset, false)
        .expect("references");
    assert_eq!(uses.len(), 2);
    assert!(uses.iter().all(|u| Fixture::text(&u.file, u.span) == "b"));
}

#[test]
fn references_of_a_machine_port_reach_other_files() {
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
    let fixture = Fixture::workspace(text);
    let uses =
        lf_ide::navigation::references(&fixture.resolver(), &fixture.file, fixture.offset, false)
            .expect("references");
    let files: Vec<String> = uses
        .iter()
        .map(|u| u.file.path.as_ref().unwrap().display().to_string())
        .collect();
    let root = &fixture.snapshot.roots[0];
    assert_eq!(files, vec![root.join("app.lf").display().to_string()]);
}

#[test]
fn highlights_stay_in_the_file_and_mark_the_declaration() {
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
    let fixture = Fixture::new(text);
    let here = lf_ide::navigation::highlights(&fixture.resolver(), &fixture.file, fixture.offset)
        .expect("highlights");
    assert_eq!(here.len(), 1);
    assert!(here[0].declaration);
}
