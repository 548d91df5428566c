//! Services over real JSON-RPC against `lfc lsp` (issue 14): in Franka's layout (an app's
//! `services/msg/` beside `statemachines/bundles/<bundle>`, a world in the bundle's `tests/`
//! binding the service), completion inside `.operation("…")` lists the RaceCom descriptors'
//! operations (an emoji before the cursor under UTF-16), go to definition on the name opens the
//! `.op` file, an unknown name is published as LF3112 (a warning), and a changed world is seen
//! through `workspace/didChangeWatchedFiles`.

mod support;

use serde_json::{json, Value};
use support::*;

const PICK: &str = "pick {
  port Success service(\"gripper\").operation(\"grasp\").status == \"success\"
  entry @{
    print(\"🤖\") service(\"gripper\").operation(\"\").call({ width = 0.02, force = 10 })
    local g = service(\"gripper\").operation(\"grasp\")
    service(\"gripper\").operation(\"grsp\").call({ width = 0.02, force = 10 })
  }@
}
";

const GRASP: &str =
    "{ float width; float force; } request;\n{ float width; } result;\nstring error;\n";

#[test]
fn operation_names_come_from_the_descriptors_in_the_workspace() {
    let dir = temp_dir("services");
    write_files(
        &dir,
        &[
            ("app/services/msg/Grasp.op", GRASP),
            (
                "app/services/msg/Release.op",
                "{} request;\n{} result;\nstring error;\n",
            ),
            (
                "app/statemachines/bundles/pick/manifest.json",
                r#"{"version":"1.0"}"#,
            ),
            (
                "app/statemachines/bundles/pick/tests/world.toml",
                "[services.gripper]\ndescriptors = [\"../../../../services/msg\"]\n",
            ),
            ("app/statemachines/bundles/pick/sources/pick.lf", PICK),
        ],
    );
    let mut client = Client::start(Some(&dir), &["utf-16"]);
    let pick = uri(&dir.join("app/statemachines/bundles/pick/sources/pick.lf"));
    client.open(&pick, 1, PICK);
    let diagnostics = client.diagnostics(&pick, Some(1));
    // `grsp`, and the empty name being typed.
    let unknown: Vec<&Value> = diagnostics
        .iter()
        .filter(|d| d["code"] == "LF3112")
        .collect();
    assert_eq!(unknown.len(), 2, "{diagnostics:?}");
    let unknown: Vec<&Value> = unknown
        .into_iter()
        .filter(|d| d["message"].as_str().is_some_and(|m| m.contains("`grsp`")))
        .collect();
    assert_eq!(unknown.len(), 1, "{diagnostics:?}");
    assert_eq!(unknown[0]["severity"], 2, "a warning: {:?}", unknown[0]);
    assert_eq!(
        unknown[0]["range"]["start"],
        position_of(PICK, "grsp", 0, 0, false)
    );

    // Inside the empty `operation("")`, after an emoji on its line (2 UTF-16 units).
    let position = position_of(PICK, "operation(\"\")", 0, 11, false);
    let result = client.call(
        "textDocument/completion",
        text_document_position(&pick, position),
    );
    let items = result
        .as_array()
        .or_else(|| result["items"].as_array())
        .cloned()
        .unwrap_or_default();
    let names: Vec<&str> = items.iter().filter_map(|i| i["label"].as_str()).collect();
    assert_eq!(names, vec!["Grasp", "Release"], "{result}");
    assert!(
        items[0]["detail"]
            .as_str()
            .is_some_and(|d| d.contains("request { float width; float force; }")),
        "{result}"
    );

    // On `grasp` in the local's declaration: the descriptor file.
    let position = position_of(PICK, "grasp\")\n", 0, 2, false);
    let result = client.call(
        "textDocument/definition",
        text_document_position(&pick, position),
    );
    let target = result["uri"].as_str().unwrap_or_default();
    assert!(target.ends_with("/app/services/msg/Grasp.op"), "{result}");

    // The world stops binding `gripper`: its names are no longer checked, once the watcher
    // reports the change.
    let world = dir.join("app/statemachines/bundles/pick/tests/world.toml");
    std::fs::write(&world, "# no services\n").expect("rewrite the world");
    client.forget_diagnostics(&pick);
    client.notify(
        "workspace/didChangeWatchedFiles",
        json!({ "changes": [{ "uri": uri(&world), "type": 2 }] }),
    );
    let diagnostics = client.diagnostics(&pick, Some(1));
    assert!(
        diagnostics.iter().all(|d| d["code"] != "LF3112"),
        "{diagnostics:?}"
    );

    assert!(client.shutdown().success());
    std::fs::remove_dir_all(&dir).expect("clean up");
}
