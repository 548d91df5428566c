//! The clean generators: valid syntax for many seeds and sizes, sizes near the target,
//! determinism, workspace links that resolve; and the syntactic generators stay byte-identical
//! (benchmarks and snapshots depend on their exact output).

/// FNV-1a, 64 bit: a fingerprint of generated text.
fn fnv(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(*b)).wrapping_mul(0x0100_0000_01b3)
    })
}

#[test]
fn syntactic_generators_are_unchanged() {
    // Fingerprints of the output before the clean mode was added.
    assert_eq!(
        fnv(lf_gen::state_machine("bench", 50_000, 7).as_bytes()),
        0xb479_e968_d05c_7ef1
    );
    assert_eq!(
        fnv(lf_gen::state_machine("gen", 5_000, 0).as_bytes()),
        0xf032_06b2_4f17_cae3
    );
    assert_eq!(
        fnv(lf_gen::state_machine("app", 200_000, 1).as_bytes()),
        0x1e0e_616e_5c8c_ea36
    );
    let dir = std::env::temp_dir().join(format!("lf-gen-unchanged-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    lf_gen::workspace(&dir, 2, 3, 4_000, 3).unwrap();
    let mut all = Vec::new();
    for bundle in 0..2 {
        for file in 0..3 {
            let path = dir.join(format!(
                "bundle_{bundle}/sources/machine_{bundle}_{file}.lf"
            ));
            all.extend(std::fs::read(path).unwrap());
        }
    }
    for bundle in 0..2 {
        all.extend(std::fs::read(dir.join(format!("bundle_{bundle}/manifest.json"))).unwrap());
    }
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(fnv(&all), 0x20e4_8517_5b26_235a);
}

#[test]
fn clean_machines_parse_cleanly_and_are_sized() {
    for seed in 0..30 {
        let bytes = 2_000 + seed as usize * 4_000;
        let text = lf_gen::clean_state_machine("gen", bytes, seed);
        let parse = lf_syntax::parse(&text);
        assert!(
            parse.diagnostics.is_empty(),
            "seed {seed}: {:?}\n{text}",
            parse.diagnostics
        );
        let root = parse.file.root.as_ref().unwrap();
        assert_eq!(root.name.text, "gen");
        assert!(root.children().count() >= 1, "seed {seed}: no children");
        assert!(
            text.len().abs_diff(bytes) * 10 <= bytes,
            "seed {seed}: {} bytes for {bytes}",
            text.len()
        );
        assert_eq!(text, lf_gen::clean_state_machine("gen", bytes, seed));
    }
}

#[test]
fn clean_machines_use_the_whole_element_mix() {
    let text = lf_gen::clean_state_machine("mix", 200_000, 3);
    for needle in [
        "clientData {",
        "type: \"app\";",
        "parameterType {",
        "resultType bool",
        "[]{",
        "]float ",
        "--> step_0",
        "--> inner",
        "barrier step_",
        "entry @{",
        "exit @{",
        "action ",
        "} where {",
        "parameter.",
        "child(\"",
        " or\n",
        "\n  -- ",
    ] {
        assert!(text.contains(needle), "no `{needle}` in the output");
    }
    // No constant conditions (LF1013, LF2017): every port has a real condition.
    for line in text.lines() {
        let line = line.trim();
        if let Some(rest) = line.strip_prefix("port ") {
            let condition = rest.split_once(' ').map_or("", |(_, c)| c);
            for constant in ["true", "false", "nil"] {
                assert!(
                    condition != constant && !condition.starts_with(&format!("{constant} ->")),
                    "constant condition: {line}"
                );
            }
        }
    }
}

#[test]
fn clean_workspace_links_resolve_within_it() {
    let dir = std::env::temp_dir().join(format!("lf-gen-clean-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    lf_gen::clean_workspace(&dir, 3, 3, 5_000, 4).unwrap();
    let mut names = std::collections::HashSet::new();
    let mut links = Vec::new();
    for bundle in 0..3 {
        let b = dir.join(format!("bundle_{bundle}"));
        let manifest = std::fs::read_to_string(b.join("manifest.json")).unwrap();
        for file in 0..3 {
            let path = b.join(format!("sources/machine_{bundle}_{file}.lf"));
            let text = std::fs::read_to_string(&path).unwrap();
            let parse = lf_syntax::parse(&text);
            assert!(parse.diagnostics.is_empty(), "{}", path.display());
            let root = parse.file.root.unwrap();
            names.insert(root.name.text.clone());
            for child in root.children() {
                if let lf_syntax::ast::StateKind::Link(link) = &child.kind {
                    if let lf_syntax::ast::LinkTarget::Static(name) = &link.target {
                        links.push((bundle, name.text.clone(), manifest.clone()));
                    }
                }
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    assert!(!links.is_empty());
    for (bundle, target, manifest) in links {
        assert!(names.contains(&target), "{target} does not resolve");
        let from = target
            .strip_prefix("machine_")
            .and_then(|t| t.split('_').next())
            .unwrap();
        if from != bundle.to_string() {
            assert!(
                manifest.contains(&format!("\"bundle_{from}\"")),
                "bundle_{bundle} links {target} but its manifest is {manifest}"
            );
        }
    }
}
