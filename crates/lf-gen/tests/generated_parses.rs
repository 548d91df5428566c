//! Generated input must be valid: no syntax diagnostics, for several seeds and sizes.

#[test]
fn generated_machines_parse_cleanly() {
    for seed in 0..20 {
        let text = lf_gen::state_machine("gen", 5_000 + seed as usize * 3_000, seed);
        let parse = lf_syntax::parse(&text);
        assert!(
            parse.diagnostics.is_empty(),
            "seed {seed}: {:?}\n{text}",
            parse.diagnostics
        );
        assert_eq!(
            parse.file.root.as_ref().map(|r| r.name.text.as_str()),
            Some("gen")
        );
    }
}

#[test]
fn workspace_links_resolve_within_it() {
    let dir = std::env::temp_dir().join(format!("lf-gen-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    lf_gen::workspace(&dir, 3, 4, 4_000, 1).unwrap();
    let mut names = std::collections::HashSet::new();
    let mut targets = Vec::new();
    for bundle in 0..3 {
        let b = dir.join(format!("bundle_{bundle}"));
        assert!(b.join("manifest.json").is_file());
        for entry in std::fs::read_dir(b.join("sources")).unwrap() {
            let path = entry.unwrap().path();
            let text = std::fs::read_to_string(&path).unwrap();
            let parse = lf_syntax::parse(&text);
            assert!(parse.diagnostics.is_empty(), "{}", path.display());
            let root = parse.file.root.unwrap();
            names.insert(root.name.text.clone());
            for child in root.children() {
                if let lf_syntax::ast::StateKind::Link(link) = &child.kind {
                    if let lf_syntax::ast::LinkTarget::Static(name) = &link.target {
                        targets.push(name.text.clone());
                    }
                }
            }
        }
    }
    assert_eq!(names.len(), 12);
    assert!(!targets.is_empty());
    for target in targets {
        assert!(names.contains(&target), "{target} does not resolve");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
