//! Services inside scripts (issue 14) at a `$0` cursor, in workspaces with RaceCom
//! descriptors: completion of service, operation and event names and of the fields after them,
//! hovers with the descriptor's types and file, go to the descriptor, the LF3112 quick fix.

mod support;
use lf_ide::completion;
use support::Fixture;

/// Franka's layout as in `support::GRIPPER_APP` (a world binds `gripper`), without a world:
/// the app's descriptors give types by name to any service. Its state's entry script is
/// `SCRIPT` too.
const UNBOUND: &str = r#"//- app/services/msg/GetSocketPose.op
{} request;
{ [16]float socket_pose; } result;
string error;
//- app/services/msg/SocketInfo.ev
{int number_of_sockets;};
//- app/statemachines/bundles/vision/manifest.json
{"version": "1.0"}
//- app/statemachines/bundles/vision/sources/vision.lf
vision {
  port Success true
  entry @{
    SCRIPT
  }@
}
"#;

fn bound(script: &str) -> Fixture {
    Fixture::workspace(&support::GRIPPER_APP.replace("SCRIPT", script))
}

fn unbound(script: &str) -> Fixture {
    Fixture::workspace(&UNBOUND.replace("SCRIPT", script))
}

fn items(fixture: &Fixture) -> Vec<(String, String)> {
    completion::complete(&fixture.snapshot, &fixture.file, fixture.offset)
        .into_iter()
        .map(|item| (item.label, item.detail.unwrap_or_default()))
        .collect()
}

fn labels(fixture: &Fixture) -> Vec<String> {
    items(fixture).into_iter().map(|(label, _)| label).collect()
}

fn hover(fixture: &Fixture) -> String {
    lf_ide::hover::hover(&fixture.resolver(), &fixture.file, fixture.offset)
        .map(|h| h.markdown)
        .unwrap_or_default()
}

#[test]
fn service_names_come_from_the_worlds() {
    assert_eq!(
        labels(&bound("service(\"$0\")")),
        vec!["camera".to_string(), "gripper".to_string()]
    );
}

#[test]
fn operation_names_come_from_the_descriptors_with_their_types() {
    let got = items(&bound("service(\"gripper\").operation(\"gr$0\")"));
    let names: Vec<&str> = got.iter().map(|(l, _)| l.as_str()).collect();
    assert_eq!(names, vec!["Grasp", "Release"]);
    let (_, detail) = &got[0];
    assert!(
        detail.contains("request { float width; float force; }"),
        "{detail}"
    );
    assert!(detail.contains("app/services/msg/Grasp.op"), "{detail}");
    // A service the worlds only name: their names (here none for operations).
    assert!(labels(&bound("service(\"camera\").operation(\"$0\")")).is_empty());
    assert_eq!(
        labels(&bound("service(\"camera\").event(\"$0\")")),
        vec!["frame".to_string()]
    );
}

#[test]
fn descriptors_bound_to_no_service_serve_any_service_by_name() {
    assert_eq!(
        labels(&unbound("service(\"socket-pose\").event(\"$0\")")),
        vec!["SocketInfo".to_string()]
    );
    // `socket_info` is `SocketInfo.ev` (case, `_` and `-` ignored).
    assert_eq!(
        items(&unbound(
            "local n = service(\"socket-pose\").event(\"socket_info\").$0"
        )),
        vec![("number_of_sockets".to_string(), "int".to_string())]
    );
}

#[test]
fn a_local_holding_an_operation_gives_its_handle_and_result_fields() {
    let script = "local grasp = service(\"gripper\").operation(\"grasp\")\n    print(grasp.$0)";
    let got = items(&bound(script));
    let names: Vec<&str> = got.iter().map(|(l, _)| l.as_str()).collect();
    assert_eq!(names, vec!["status", "result", "error", "call"]);
    assert!(
        got[1].1.starts_with("{ float width; bool grasped; }"),
        "{:?}",
        got[1]
    );
    let script =
        "local grasp = service(\"gripper\").operation(\"grasp\")\n    print(grasp.result.$0)";
    assert_eq!(
        items(&bound(script)),
        vec![
            ("width".to_string(), "float".to_string()),
            ("grasped".to_string(), "bool".to_string())
        ]
    );
}

#[test]
fn completion_on_the_script_opening_line_after_non_ascii_text() {
    let text = support::GRIPPER_APP.replace(
        "  entry @{\n    SCRIPT\n  }@",
        "  entry @{ print(\"😀 grip\") service(\"gripper\").operation(\"$0\") }@",
    );
    assert_eq!(
        labels(&Fixture::workspace(&text)),
        vec!["Grasp".to_string(), "Release".to_string()]
    );
}

#[test]
fn hovers_give_the_descriptor_types_and_file() {
    let text = hover(&bound(
        "service(\"gripper\").operation(\"gra$0sp\").call({ width = 0.1, force = 5 })",
    ));
    assert!(
        text.contains("{ float width; float force; } request;"),
        "{text}"
    );
    assert!(
        text.contains("{ float width; bool grasped; } result;"),
        "{text}"
    );
    assert!(text.contains("[app/services/msg/Grasp.op]("), "{text}");
    let text = hover(&bound(
        "local grasp = service(\"gripper\").operation(\"grasp\")\n    print(grasp.result.wid$0th)",
    ));
    assert!(text.starts_with("```lf\nfloat\n```"), "{text}");
    assert!(
        text.contains("service(\"gripper\").operation(\"grasp\").result.width"),
        "{text}"
    );
    assert!(text.contains("Grasp.op"), "{text}");
    let text = hover(&bound(
        "local grasp = service(\"gripper\").operation(\"grasp\")\n    print(grasp.sta$0tus)",
    ));
    assert!(text.starts_with("```lf\nstring\n```"), "{text}");
    assert!(text.contains("\"success\" or \"error\""), "{text}");
    let text = hover(&bound("service(\"grip$0per\")"));
    assert!(text.contains("tests/world.toml"), "{text}");
}

#[test]
fn definition_of_an_operation_or_event_is_its_descriptor_file() {
    let fixture =
        bound("service(\"gripper\").operation(\"gr$0asp\").call({ width = 0.1, force = 5 })");
    let (target, _) =
        lf_ide::navigation::definition(&fixture.resolver(), &fixture.file, fixture.offset)
            .expect("a definition");
    let path = target.path.as_deref().expect("a path");
    assert!(
        path.ends_with("app/services/msg/Grasp.op"),
        "{}",
        path.display()
    );
    let fixture = unbound("local n = service(\"s\").event(\"socket_info\").number_of$0_sockets");
    let (target, _) =
        lf_ide::navigation::definition(&fixture.resolver(), &fixture.file, fixture.offset)
            .expect("a definition");
    let path = target.path.as_deref().expect("a path");
    assert!(
        path.ends_with("app/services/msg/SocketInfo.ev"),
        "{}",
        path.display()
    );
}

#[test]
fn an_unknown_operation_of_a_bound_service_has_a_quick_fix() {
    let fixture =
        bound("service(\"gripper\").operation(\"grsp$0\").call({ width = 0.1, force = 5 })");
    let at = lf_syntax::Span::empty(fixture.offset);
    let fixes = lf_ide::actions::fixes(&fixture.file, at);
    let fix = fixes
        .iter()
        .find(|f| f.code == Some(lf_syntax::Code::LF3112))
        .expect("an LF3112 fix");
    assert_eq!(fix.edits.len(), 1);
    assert_eq!(fix.edits[0].1, "Grasp");
    assert_eq!(Fixture::text(&fixture.file, fix.edits[0].0), "grsp");
}

#[test]
fn conditions_know_services_too() {
    let text = support::GRIPPER_APP.replace(
        "  port Success true",
        "  port Success service(\"gripper\").operation(\"grasp\").result.gra$0sped",
    );
    let fixture = Fixture::workspace(&text);
    let text = hover(&fixture);
    assert!(text.starts_with("```lf\nbool\n```"), "{text}");
    assert!(text.contains("Grasp.op"), "{text}");
}

#[test]
fn conditions_complete_services_operations_and_fields() {
    let condition = |written: &str| {
        let text = support::GRIPPER_APP
            .replace("  port Success true", &format!("  port Success {written}"));
        labels(&Fixture::workspace(&text))
    };
    assert_eq!(condition("service(\"$0\")"), vec!["camera", "gripper"]);
    assert_eq!(
        condition("service(\"gripper\").operation(\"$0\")"),
        vec!["Grasp", "Release"]
    );
    assert_eq!(
        condition("service(\"gripper\").operation(\"grasp\").$0"),
        vec!["status", "result", "error", "call"]
    );
    assert_eq!(
        condition("service(\"gripper\").operation(\"grasp\").result.$0"),
        vec!["width", "grasped"]
    );
    assert_eq!(
        condition("service(\"camera\").event(\"$0\")"),
        vec!["frame"]
    );
}

#[test]
fn crlf_files_complete_at_the_same_places() {
    let text = support::GRIPPER_APP
        .replace(
            "SCRIPT",
            "local g = service(\"gripper\").operation(\"grasp\")\n    print(g.result.$0)",
        )
        .replace('\n', "\r\n");
    let got = labels(&Fixture::workspace(&text));
    assert_eq!(got, vec!["width", "grasped"]);
    let text = support::GRIPPER_APP
        .replace(
            "SCRIPT",
            "local g = service(\"gripper\").operation(\"gra$0sp\")",
        )
        .replace('\n', "\r\n");
    assert!(hover(&Fixture::workspace(&text)).contains("Grasp.op"));
}
