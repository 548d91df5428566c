//! LF2xxx fixtures: every `tests/fixtures/types/*.lf` is checked with `types::check` and its
//! diagnostics are snapshotted (code, severity, line:col range, message). Link targets resolve
//! to the machines in `tests/fixtures/types/lib/*.lf` (their roots' interfaces), standing in for
//! a workspace or the library path.

use lf_check::model::FileModel;
use lf_check::types;
use lf_check::{MachineInterface, Machines, Origin, Ty};
use lf_syntax::{ast, Diagnostic};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

mod common;
use common::{corpus_sources, render};

const FIXTURES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/types");
use lf_test_support::corpus_root;

/// Interfaces of the roots of some `.lf` files, by root name.
struct TestMachines(BTreeMap<String, MachineInterface>);

impl Machines for TestMachines {
    fn interface(&self, target: &str) -> Option<&MachineInterface> {
        self.0.get(target)
    }
}

fn interface_of(root: &ast::State, path: &Path) -> MachineInterface {
    let ty = |kind| {
        root.type_decl(kind)
            .map_or_else(Ty::empty, |decl| Ty::from_ast(&decl.ty))
    };
    MachineInterface {
        name: root.name.text.clone(),
        ports: root
            .ports()
            .iter()
            .map(|port| port.name.text.clone())
            .collect(),
        parameter: ty(ast::TypeDeclKind::Parameter),
        result: ty(ast::TypeDeclKind::Result),
        origin: Origin::Source {
            path: path.to_path_buf(),
            bundle: None,
        },
    }
}

fn machines_from(paths: &[PathBuf]) -> TestMachines {
    let mut map = BTreeMap::new();
    for path in paths {
        let text = common::read(path);
        let parse = lf_syntax::parse(&text);
        let root = parse
            .file
            .root
            .as_ref()
            .unwrap_or_else(|| panic!("{}: no root state", path.display()));
        map.insert(root.name.text.clone(), interface_of(root, path));
    }
    TestMachines(map)
}

fn check_text(text: &str, machines: &TestMachines) -> Vec<Diagnostic> {
    let parse = lf_syntax::parse(text);
    assert!(
        !parse.has_errors(),
        "fixture has syntax errors: {:?}",
        parse.diagnostics
    );
    let model = FileModel::build(&parse.file, text, machines, Vec::new());
    types::check(&parse.file, text, machines, &model)
}

#[test]
fn fixtures() {
    let machines = machines_from(&lf_test_support::lf_files(&Path::new(FIXTURES).join("lib")));
    assert!(!machines.0.is_empty(), "no library fixtures");
    insta::glob!("fixtures/types/*.lf", |path| {
        let text = common::read(path);
        let diagnostics = check_text(&text, &machines);
        let name = path.file_stem().and_then(|s| s.to_str()).unwrap_or("");
        if name.ends_with("_ok") {
            assert!(
                diagnostics.is_empty(),
                "{name}: {}",
                render(&text, &diagnostics)
            );
        } else {
            assert!(!diagnostics.is_empty(), "{name} reports nothing");
            // The code a failing fixture is named after is among its diagnostics.
            let code = name.split('_').next().unwrap_or("").to_uppercase();
            if code.starts_with("LF") {
                assert!(
                    diagnostics.iter().any(|d| d.code.as_str() == code),
                    "{name}: {}",
                    render(&text, &diagnostics)
                );
            }
        }
        insta::assert_snapshot!(render(&text, &diagnostics));
    });
}

#[test]
fn every_type_code_has_a_failing_and_a_passing_fixture() {
    common::assert_fixture_pairs(std::path::Path::new(FIXTURES), "LF2");
}

/// No false positives: the 11 official sources, with each other's interfaces known (the whole
/// corpus as one workspace), give no LF2xxx at all.
#[test]
fn corpus_has_no_type_diagnostics() {
    if lf_test_support::missing_corpus() {
        return;
    }
    let files = corpus_sources();
    assert_eq!(files.len(), 11);
    let machines = machines_from(&files);
    for path in &files {
        let text = common::read(path);
        let diagnostics = check_text(&text, &machines);
        assert!(
            diagnostics.is_empty(),
            "{}:\n{}",
            path.display(),
            render(&text, &diagnostics)
        );
    }
}

/// The pre-fix `plug_in_wrapper` computed floats for `int` arrays inside its Lua entry script;
/// its `.lf` declarations and `where` values are the same as the fixed file's, so the static
/// check has nothing to report there (the fault is only visible when the script runs).
#[test]
fn history_wrapper_differs_only_in_lua() {
    if lf_test_support::missing_corpus() {
        return;
    }
    let files = corpus_sources();
    let machines = machines_from(&files);
    let path =
        corpus_root().join("the_reference_platform/history/plug_in_wrapper.lf.before-int-fix");
    let text = common::read(&path);
    assert!(text.contains("K_x = {50*parameter"));
    assert!(check_text(&text, &machines).is_empty());
}

/// A library from the corpus' compiled JSON, read back with lf-model: a mistyped `where` field
/// gives LF2001 / LF2003, a correct one nothing.
#[test]
fn compiled_library_interface_types_where_values() {
    if lf_test_support::missing_corpus() {
        return;
    }
    let path =
        corpus_root().join("measure_beer/5.3.0/extracted/statemachines/fe_lib_weight__wait.json");
    let bytes =
        std::fs::read(&path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    let Ok(root) = lf_model::read::from_json(&bytes) else {
        panic!("cannot read {}", path.display());
    };
    let interface = lf_model::Interface::of(&root);
    let mut map = BTreeMap::new();
    map.insert(
        "fe_lib_weight__wait".to_string(),
        MachineInterface {
            name: "fe_lib_weight__wait".into(),
            ports: interface.ports.clone(),
            parameter: Ty::from_model(&interface.parameter_type),
            result: Ty::from_model(&interface.result_type),
            origin: Origin::Library {
                path,
                bundle: Some("measure_beer".into()),
            },
        },
    );
    let machines = TestMachines(map);
    let app = |value: &str| {
        format!(
            "weigh {{\n  port done child(\"w\").port(\"success\")\n  --> w <- fe_lib_weight__wait {{}} where {value}\n}}\n"
        )
    };
    let good = app("{ timeout: 5; desired_weight: 0.5; }");
    assert!(check_text(&good, &machines).is_empty());
    let typo = app("{ timeot: 5; desired_weight: 0.5; }");
    let codes: Vec<&str> = check_text(&typo, &machines)
        .iter()
        .map(|d| d.code.as_str())
        .collect();
    assert_eq!(codes, vec!["LF2002", "LF2001"]);
    let mistyped = app("{ timeout: \"5\"; desired_weight: 0.5; }");
    let diagnostics = check_text(&mistyped, &machines);
    assert_eq!(
        render(&mistyped, &diagnostics),
        "3:52-3:55 error[LF2003] expected `float`, found `string`\n"
    );
}

#[test]
fn the_model_names_the_types_of_each_state_scope() {
    let text = "r {\n  port p child(\"a\").port(\"d\")\n  parameterType { float x; }\n  --> a {\n    port d parameter.y > 1\n    parameterType { float y; }\n    resultType bool\n  } where { y: parameter.x; }\n}\n";
    let parse = lf_syntax::parse(text);
    let machines = TestMachines(BTreeMap::new());
    let model = FileModel::build(&parse.file, text, &machines, Vec::new());
    let path = |names: &[&str]| names.iter().map(|n| n.to_string()).collect::<Vec<_>>();
    let Some(scope) = model.scope(&path(&["r", "a"])) else {
        panic!("no scope for r.a");
    };
    assert_eq!(scope.parameter.field("y"), Some(&Ty::Float));
    assert_eq!(scope.result, Ty::Bool);
    let Some(root) = model.scope(&path(&["r"])) else {
        panic!("no scope for r");
    };
    assert_eq!(root.child("a").map(|c| c.result.clone()), Some(Ty::Bool));
    assert!(model.scope(&path(&["r", "nope"])).is_none());

    // Hover: `parameter.x` in the child's where value is the root's float.
    let offset = text.find("parameter.x").map_or(0, |at| at + 11) as u32;
    let found = types::type_at(&parse.file, text, offset, &machines, &model);
    assert_eq!(found.map(|(_, ty)| ty), Some(Ty::Float));
}

/// No input makes the checks panic: every corpus file cut at many places (unclosed braces,
/// scripts and strings, half expressions) goes through types, Desk and Lua checks.
#[test]
fn truncated_corpus_files_never_panic() {
    let files = corpus_sources();
    let machines = machines_from(&files);
    let bundle = lf_check::desk::BundleInfo {
        name: "ride_tutorial".into(),
        resources: vec!["logo.svg".into()],
        ..Default::default()
    };
    for path in &files {
        let text = common::read(path);
        let step = (text.len() / 40).max(1);
        for cut in (0..text.len()).step_by(step) {
            if !text.is_char_boundary(cut) {
                continue;
            }
            let part = &text[..cut];
            let parse = lf_syntax::parse(part);
            let model = FileModel::build(&parse.file, part, &machines, Vec::new());
            let _ = types::check(&parse.file, part, &machines, &model);
            let _ = lf_check::desk::check(&parse.file, part, &bundle);
            let _ = lf_check::lua::check(&parse.file, part, "m");
        }
    }
}

#[test]
fn dynamic_links_take_their_types_from_the_interface() {
    let text = "r {\n  port done child(\"g\").port(\"done\")\n  parameterType { { port done parameterType { string name; } resultType { float w; } } greeter; }\n  --> g <- parameter.greeter {} where { name: \"jane\"; }\n  action child(\"g\").result.w > 1 @{ print(1) }@\n}\n";
    let parse = lf_syntax::parse(text);
    assert!(!parse.has_errors(), "{:?}", parse.diagnostics);
    let machines = TestMachines(BTreeMap::new());
    let model = FileModel::build(&parse.file, text, &machines, Vec::new());
    let Some(scope) = model.scope(&["r".to_string()]) else {
        panic!("no scope for r");
    };
    let Some(g) = scope.child("g") else {
        panic!("no child g");
    };
    assert_eq!(g.kind, types::ChildKind::DynamicLink);
    assert_eq!(g.parameter.field("name"), Some(&Ty::String));
    assert_eq!(g.ports.as_deref(), Some(&["done".to_string()][..]));
    let offset = text.find(".w > 1").map_or(0, |at| at + 1) as u32;
    let found = types::type_at(&parse.file, text, offset, &machines, &model);
    assert_eq!(
        found.map(|(span, ty)| (span.text(text).to_string(), ty)),
        Some(("child(\"g\").result.w".to_string(), Ty::Float))
    );
    // A wrong field in the where value of the dynamic link is found through the interface.
    let wrong = text.replace("name: \"jane\"", "nam: \"jane\"");
    let codes: Vec<&str> = check_text(&wrong, &machines)
        .iter()
        .map(|d| d.code.as_str())
        .collect();
    assert_eq!(codes, vec!["LF2002", "LF2001"]);
}
