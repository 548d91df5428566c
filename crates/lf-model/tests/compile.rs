//! Lowering and writing against the spec's worked example and Franka's real files; decompile
//! round trips and snapshots of its output; JSON snapshots of every corpus source and example.

use lf_model::model::Root;
use lf_test_support::lf_files;
use std::path::PathBuf;

fn corpus() -> PathBuf {
    lf_test_support::corpus_root()
}

fn examples() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples"))
}

fn fixture(name: &str) -> String {
    let path = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures")).join(name);
    std::fs::read_to_string(path).unwrap()
}

/// Parses and lowers; panics with the diagnostics on syntax errors or LF5016.
fn compile(source: &str, what: &str) -> Root {
    let parse = lf_syntax::parse(source);
    let errors: Vec<_> = parse.diagnostics.iter().filter(|d| d.is_error()).collect();
    assert!(
        errors.is_empty(),
        "{what}: syntax errors {errors:#?}\n{source}"
    );
    match lf_model::lower(&parse.file, source) {
        Ok(root) => root,
        Err(error) => panic!("{what}: {:#?}\n{source}", error.diagnostics),
    }
}

fn value(json: &str) -> serde_json::Value {
    serde_json::from_str(json).unwrap()
}

fn franka_json() -> Vec<PathBuf> {
    let mut out = Vec::new();
    for version in ["5.2.0", "5.3.0"] {
        let dir = corpus()
            .join("measure_beer")
            .join(version)
            .join("extracted/statemachines");
        let mut files: Vec<_> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        files.sort();
        out.extend(files);
    }
    assert_eq!(out.len(), 4);
    out
}

#[test]
fn worked_example_compiles_to_the_spec_bytes() {
    let root = compile(&fixture("wait_closed.lf"), "wait_closed.lf");
    let expected = fixture("wait_closed.json");
    assert_eq!(expected.len(), 2197);
    assert_eq!(lf_model::to_json(&root), expected);
}

#[test]
fn franka_json_reads_and_writes_back_byte_for_byte() {
    if lf_test_support::missing_corpus() {
        return;
    }
    for path in franka_json() {
        let bytes = std::fs::read(&path).unwrap();
        let root = lf_model::from_json(&bytes).unwrap();
        assert_eq!(
            lf_model::to_json(&root).as_bytes(),
            bytes.as_slice(),
            "{path:?}"
        );
    }
}

#[test]
fn franka_json_decompiles_and_compiles_back_to_an_equal_value() {
    if lf_test_support::missing_corpus() {
        return;
    }
    for path in franka_json() {
        let bytes = std::fs::read(&path).unwrap();
        let root = lf_model::from_json(&bytes).unwrap();
        let name = path.file_stem().unwrap().to_str().unwrap();
        let source = lf_model::decompile(&root, name).unwrap();
        let again = compile(&source, name);
        assert_eq!(
            value(&lf_model::to_json(&again)),
            value(std::str::from_utf8(&bytes).unwrap()),
            "{path:?}\n{source}"
        );
    }
}

#[test]
fn corpus_sources_are_a_fixed_point_of_compile_decompile() {
    if lf_test_support::missing_corpus() {
        return;
    }
    let files = lf_files(&corpus().join("the_reference_platform"));
    assert_eq!(files.len(), 11, "{files:?}");
    for path in files {
        let source = std::fs::read_to_string(&path).unwrap();
        let name = path.file_stem().unwrap().to_str().unwrap();
        let first = compile(&source, name);
        let decompiled = lf_model::decompile(&first, name).unwrap();
        let second = compile(&decompiled, name);
        assert_eq!(
            value(&lf_model::to_json(&first)),
            value(&lf_model::to_json(&second)),
            "{path:?}\n{decompiled}"
        );
        let again = lf_model::decompile(&second, name).unwrap();
        assert_eq!(again, decompiled, "{path:?}");
    }
}

fn snapshot_all(files: Vec<PathBuf>, prefix: &str) {
    for path in files {
        let source = std::fs::read_to_string(&path).unwrap();
        let name = path.file_stem().unwrap().to_str().unwrap();
        let root = compile(&source, name);
        let json = value(&lf_model::to_json(&root));
        let mut settings = insta::Settings::clone_current();
        settings.set_snapshot_suffix(format!("{prefix}{name}"));
        settings.set_prepend_module_to_snapshot(false);
        settings.bind(|| insta::assert_json_snapshot!("compiled", json));
    }
}

#[test]
fn corpus_json_snapshots() {
    if lf_test_support::missing_corpus() {
        return;
    }
    let files = lf_files(&corpus().join("the_reference_platform"));
    snapshot_all(files, "corpus__");
}

#[test]
fn example_json_snapshots() {
    let files = lf_files(&examples());
    snapshot_all(files, "example__");
}

/// The corpus sources, the examples and the worked example.
fn all_sources() -> Vec<PathBuf> {
    let mut files = lf_files(&corpus().join("the_reference_platform"));
    files.extend(lf_files(&examples()));
    files.push(PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/wait_closed.lf"
    )));
    files
}

#[test]
fn lfc_output_decompiles_and_compiles_back_to_the_same_bytes() {
    if lf_test_support::missing_corpus() {
        return;
    }
    for path in all_sources() {
        let source = std::fs::read_to_string(&path).unwrap();
        let name = path.file_stem().unwrap().to_str().unwrap();
        let json = lf_model::to_json(&compile(&source, name));
        let root = lf_model::from_json(json.as_bytes()).unwrap();
        let decompiled = lf_model::decompile(&root, name).unwrap();
        let again = lf_model::to_json(&compile(&decompiled, name));
        assert_eq!(again, json, "{path:?}\n{decompiled}");
    }
}

fn json_of(source: &str) -> String {
    lf_model::to_json(&compile(source, "snippet"))
}

#[test]
fn expressions_lower_per_section_5_3() {
    let json = json_of(
        "m {\n  port a not (x == -1) and #y > 2 % 3 or z .. \"s\" .. w\n  \
         port b -(-2) ~= -q[1] + true * false - nil\n}\n",
    );
    let root = value(&json);
    let ports = &root["state"]["ports"];
    let call = |op: &str, args: serde_json::Value| serde_json::json!({"funcall": {"accessPath": {"identifier": op}, "arguments": args}});
    let id = |n: &str| serde_json::json!({"accessPath": {"identifier": n}});
    let num = |v: i64| serde_json::json!({"float": v});
    let a = call(
        "or",
        serde_json::json!([
            call(
                "and",
                serde_json::json!([
                    call(
                        "not",
                        serde_json::json!([call("==", serde_json::json!([id("x"), num(-1)]))])
                    ),
                    call(
                        ">",
                        serde_json::json!([
                            call("#", serde_json::json!([id("y")])),
                            call("%", serde_json::json!([num(2), num(3)]))
                        ])
                    )
                ])
            ),
            call(
                "..",
                serde_json::json!([
                    id("z"),
                    call("..", serde_json::json!([{"string": "s"}, id("w")]))
                ])
            )
        ]),
    );
    assert_eq!(ports[0]["condition"], a);
    let index = serde_json::json!({"accessPath": {"index": num(1), "expression": id("q")}});
    let b = call(
        "~=",
        serde_json::json!([
            num(2),
            call(
                "-",
                serde_json::json!([
                    call(
                        "+",
                        serde_json::json!([
                            call("-", serde_json::json!([index])),
                            call("*", serde_json::json!([{"bool": true}, {"bool": false}]))
                        ])
                    ),
                    null
                ])
            )
        ]),
    );
    assert_eq!(ports[1]["condition"], b);
    assert!(json.contains(r#"{"float":-1}"#), "{json}");
}

#[test]
fn a_root_link_compiles_to_a_link_object() {
    let json = json_of(
        "app <- lib {\n  clientData {\n    type: \"app\";\n    name: \"A\";\n  }\n} where {\n  t: 1;\n}\n",
    );
    assert_eq!(
        json,
        r#"{"parameter":{"struct":{"t":{"float":1}}},"link":"lib","clientData":{"type":{"string":"app"},"name":{"string":"A"}}}"#
    );
    let root = lf_model::from_json(json.as_bytes()).unwrap();
    let interface = lf_model::Interface::of(&root);
    assert_eq!(interface.link.as_deref(), Some("lib"));
    let back = lf_model::decompile(&root, "app").unwrap();
    assert_eq!(lf_model::to_json(&compile(&back, "app")), json);
}

#[test]
fn newer_constructs_are_lf5016() {
    for (source, construct) in [
        (
            "m {\n  port done child(\"g\").port(\"done\")\n  parameterType { { port done resultType string } s; }\n  --> g <- parameter.s {\n  }\n}\n",
            "a state interface type",
        ),
        (
            "m {\n  port done true\n  --> g <- parameter.s {\n    port done -> g\n  }\n}\n",
            "a dynamic link",
        ),
    ] {
        let parse = lf_syntax::parse(source);
        let error = lf_model::lower(&parse.file, source).unwrap_err();
        assert!(
            error.diagnostics.iter().any(|d| d.code == lf_syntax::Code::LF5016
                && d.message == format!("{construct} cannot be compiled yet")),
            "{source}: {:#?}",
            error.diagnostics
        );
    }
    let parse = lf_syntax::parse("");
    assert!(lf_model::lower(&parse.file, "").is_err());
}

#[test]
fn scripts_are_dedented_and_entries_compiled() {
    let json = json_of(
        "m {\n  port done true\n  entry @{\n      local a = 1\n        f(a)\n    }@\n  exit @{}@\n  \
         action true @{ g() }@\n  clientData {\n    html: @{\n      <p>\n        x\n      </p>\n    }@;\n  }\n}\n",
    );
    let root = value(&json);
    assert_eq!(root["state"]["entry"], "local a = 1\n  f(a)");
    assert_eq!(root["state"]["exit"], "");
    assert_eq!(root["state"]["actions"][0]["function"], "g()");
    assert_eq!(root["clientData"]["html"]["string"], "<p>\n  x\n</p>");
}

fn decompile_snapshot(name: &str, suffix: &str, source: String) {
    let mut settings = insta::Settings::clone_current();
    settings.set_snapshot_suffix(suffix);
    settings.set_prepend_module_to_snapshot(false);
    settings.bind(|| insta::assert_snapshot!(format!("decompiled_{name}"), source));
}

/// Decompile's layout, one snapshot per machine: Franka's JSON.
#[test]
fn franka_json_decompile_snapshots() {
    if lf_test_support::missing_corpus() {
        return;
    }
    for path in franka_json() {
        let version = path.ancestors().nth(3).unwrap().file_name().unwrap();
        let name = path.file_stem().unwrap().to_str().unwrap();
        let root = lf_model::from_json(&std::fs::read(&path).unwrap()).unwrap();
        let source = lf_model::decompile(&root, name).unwrap();
        decompile_snapshot(
            name,
            &format!("franka_{}", version.to_string_lossy()),
            source,
        );
    }
}

/// Decompile's layout: lfc's JSON of the corpus sources, the examples and the worked example.
#[test]
fn lfc_json_decompile_snapshots() {
    if lf_test_support::missing_corpus() {
        return;
    }
    for path in all_sources() {
        let source = std::fs::read_to_string(&path).unwrap();
        let name = path.file_stem().unwrap().to_str().unwrap();
        let json = lf_model::to_json(&compile(&source, name));
        let root = lf_model::from_json(json.as_bytes()).unwrap();
        decompile_snapshot(name, "lfc", lf_model::decompile(&root, name).unwrap());
    }
}
