//! Document symbols, workspace symbols and folding ranges.

mod support;
use lf_ide::outline::{self, FoldKind, SymbolKind};
use support::Fixture;

const TEXT: &str = "m {
  port done child(\"w\").port(\"ok\")
  parameterType {
    float x;
  }
  --> w {
    port ok true
  }
  l <- motion {
    port done -> w
  }
}
";

#[test]
fn document_symbols_are_the_state_tree() {
    let fixture = Fixture::new(TEXT);
    let symbols = outline::document_symbols(&fixture.file);
    assert_eq!(symbols.len(), 1);
    let root = &symbols[0];
    assert_eq!((root.name.as_str(), root.kind), ("m", SymbolKind::Machine));
    let children: Vec<(&str, SymbolKind)> = root
        .children
        .iter()
        .map(|c| (c.name.as_str(), c.kind))
        .collect();
    assert_eq!(
        children,
        [
            ("done", SymbolKind::Port),
            ("parameterType", SymbolKind::TypeDecl),
            ("w", SymbolKind::State),
            ("l", SymbolKind::Link)
        ]
    );
    assert_eq!(root.children[1].children[0].name, "x");
    assert_eq!(root.children[3].detail.as_deref(), Some("link to motion"));
    assert_eq!(
        Fixture::text(&fixture.file, root.children[2].selection),
        "w"
    );
}

#[test]
fn workspace_symbols_match_fuzzily_across_files() {
    let text = "//- a.lf\na {\n  --> working { port done true }\n}\n//- b.lf\nb {\n  --> walk { port done true }\n}\n";
    let fixture = Fixture::new(text);
    let mut found: Vec<(String, Option<String>)> =
        outline::workspace_symbols(&fixture.snapshot, "wk")
            .into_iter()
            .map(|s| (s.name, s.container))
            .collect();
    found.sort();
    assert_eq!(
        found,
        [
            ("walk".to_string(), Some("b".to_string())),
            ("working".to_string(), Some("a".to_string()))
        ]
    );
}

#[test]
fn folds_cover_states_types_and_comment_runs() {
    let text = "-- one\n-- two\nm {\n  parameterType {\n    float x;\n  }\n  --> w {\n    port ok true\n  }\n}\n";
    let fixture = Fixture::new(text);
    let folds: Vec<(u32, u32, Option<FoldKind>)> = outline::folding_ranges(&fixture.file)
        .into_iter()
        .map(|f| (f.start_line, f.end_line, f.kind))
        .collect();
    assert_eq!(
        folds,
        [
            (0, 1, Some(FoldKind::Comment)),
            (2, 9, Some(FoldKind::Region)),
            (3, 5, None),
            (6, 8, Some(FoldKind::Region))
        ]
    );
}
