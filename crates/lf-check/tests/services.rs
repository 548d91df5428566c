//! Services in a workspace (issue 14): which worlds bind RaceCom descriptors to services, the
//! app's unbound descriptors, and what a change of a descriptor or world re-analyses.

mod common;

use common::codes;
use lf_check::services::Kind;
use lf_check::{Analysis, DiskFiles, Options, Workspace};
use lf_syntax::Code;
use std::path::{Path, PathBuf};
use std::sync::Arc;

fn temp_dir(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("services-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

fn write(dir: &Path, files: &[(&str, &str)]) {
    for (path, text) in files {
        let path = dir.join(path);
        std::fs::create_dir_all(path.parent().expect("a parent")).expect("folder");
        std::fs::write(path, text).expect("write");
    }
}

const GRASP: &str = "{ float width; } request;\n{ float width; } result;\nstring error;\n";
const PICK: &str = "pick {\n  port Success true\n  entry @{ service(\"gripper\").operation(\"grasp\").call({ width = 1 }) }@\n}\n";
const BUNDLE: &str = "app/statemachines/bundles/pick";

/// A world named by a test file (outside `tests/`) binds the service; renaming the descriptor
/// makes the call unknown, and taking the binding out of the world makes it unchecked again.
#[test]
fn a_change_of_a_descriptor_or_world_re_analyses_the_bundle() {
    let dir = temp_dir("reload");
    write(
        &dir,
        &[
            ("app/services/msg/Grasp.op", GRASP),
            (&format!("{BUNDLE}/manifest.json"), r#"{"version":"1.0"}"#),
            (&format!("{BUNDLE}/sources/pick.lf"), PICK),
            (
                &format!("{BUNDLE}/tests/pick.toml"),
                "world = \"../worlds/cell.toml\"\n[[test]]\nname = \"t\"\nmachine = \"pick\"\nexpect = { port = \"Success\" }\n",
            ),
            (
                &format!("{BUNDLE}/worlds/cell.toml"),
                "[services.gripper]\ndescriptors = [\"../../../../services/msg\"]\n",
            ),
        ],
    );
    let workspace = Workspace::load(
        Arc::new(DiskFiles),
        std::slice::from_ref(&dir),
        Options::default(),
    )
    .expect("loads");
    let mut analysis = Analysis::new(workspace);
    let pick = lf_check::fs::normalize(&dir.join(BUNDLE).join("sources/pick.lf"));
    let id = analysis.workspace().file_id(&pick).expect("pick");
    assert_eq!(codes(&mut analysis, id), Vec::<Code>::new());
    let bundle = analysis.workspace().file(id).expect("file").bundle;
    let catalog = analysis.workspace().services(bundle);
    assert_eq!(catalog.services(), vec!["gripper"]);
    assert!(catalog.bound("gripper").is_some());

    let old = dir.join("app/services/msg/Grasp.op");
    std::fs::remove_file(&old).expect("remove");
    write(&dir, &[("app/services/msg/Grip.op", GRASP)]);
    let stale = analysis.update(&dir.join("app/services/msg/Grip.op"));
    assert_eq!(stale, vec![id]);
    assert_eq!(codes(&mut analysis, id), vec![Code::LF3112]);

    write(
        &dir,
        &[(&format!("{BUNDLE}/worlds/cell.toml"), "# no binding\n")],
    );
    assert_eq!(
        analysis.update(&dir.join(BUNDLE).join("worlds/cell.toml")),
        vec![id]
    );
    assert_eq!(codes(&mut analysis, id), Vec::<Code>::new());
    // A change that changes nothing re-analyses nothing.
    assert!(analysis
        .update(&dir.join(BUNDLE).join("worlds/cell.toml"))
        .is_empty());
    std::fs::remove_dir_all(&dir).expect("clean up");
}

/// Given only the bundle folder, the app's `services/` three levels up still gives types by
/// name (no world: no check), and `call` requests are checked against them.
#[test]
fn the_apps_descriptors_serve_a_bundle_given_alone() {
    let dir = temp_dir("alone");
    let pick = PICK.replace("width = 1", "width = \"wide\"");
    write(
        &dir,
        &[
            ("app/services/msg/Grasp.op", GRASP),
            (&format!("{BUNDLE}/manifest.json"), r#"{"version":"1.0"}"#),
            (&format!("{BUNDLE}/sources/pick.lf"), &pick),
        ],
    );
    let report = lf_check::check_paths(&[dir.join(BUNDLE)], Options::default()).expect("checks");
    let found: Vec<(Code, String)> = report
        .documents
        .iter()
        .flat_map(|d| &d.diagnostics)
        .map(|d| (d.code, d.message.clone()))
        .collect();
    assert_eq!(
        found,
        vec![(
            Code::LF3107,
            "`grasp.request.width` is `float`, but this is a string".to_string()
        )]
    );
    let workspace = Workspace::load(Arc::new(DiskFiles), &[dir.join(BUNDLE)], Options::default())
        .expect("loads");
    let (bundle, _) = workspace.bundles().next().expect("a bundle");
    let catalog = workspace.services(bundle);
    assert!(catalog.bound.is_empty());
    assert!(catalog.operation("any", "GRASP").is_some());
    assert_eq!(catalog.names("any", Kind::Operation).len(), 1);
    std::fs::remove_dir_all(&dir).expect("clean up");
}

/// One name in two folders of one service is LF3113 at the second file; a folder that does not
/// exist is LF3113 at the world's string.
#[test]
fn descriptor_problems_are_reported_where_they_are() {
    let dir = temp_dir("problems");
    write(
        &dir,
        &[
            ("b/services/a/Grasp.op", GRASP),
            ("b/services/b/grasp.op", GRASP),
            ("b/manifest.json", r#"{"version":"1.0"}"#),
            ("b/sources/b.lf", "b {\n  port Success true\n}\n"),
            (
                "b/tests/world.toml",
                "[services.gripper]\ndescriptors = [\"../services/a\", \"../services/b\", \"../services/none\"]\n",
            ),
        ],
    );
    let report = lf_check::check_paths(&[dir.join("b")], Options::default()).expect("checks");
    let mut found: Vec<(String, String)> = report
        .documents
        .iter()
        .flat_map(|d| {
            let name = d
                .path
                .strip_prefix(&dir)
                .unwrap_or(&d.path)
                .display()
                .to_string();
            d.diagnostics
                .iter()
                .filter(|x| x.code == Code::LF3113)
                .map(move |x| (name.clone(), x.message.clone()))
        })
        .collect();
    found.sort();
    assert_eq!(found.len(), 2, "{found:?}");
    assert_eq!(found[0].0, "b/services/b/grasp.op");
    assert!(found[0].1.contains("described twice"), "{found:?}");
    assert_eq!(found[1].0, "b/tests/world.toml");
    assert!(found[1].1.contains("services/none"), "{found:?}");
    std::fs::remove_dir_all(&dir).expect("clean up");
}

/// With the service bound, a member the descriptor's result or event type lacks is LF3101
/// (did you mean); the app's unbound descriptors give types but no such check.
#[test]
fn members_of_described_results_and_events_are_checked_for_bound_services() {
    let dir = temp_dir("members");
    let script = "local g = service(\"gripper\").operation(\"grasp\")\n    print(g.result.widht, g.result.width, service(\"gripper\").event(\"state\").opne)";
    let pick = format!("pick {{\n  port Success true\n  entry @{{\n    {script}\n  }}@\n}}\n");
    write(
        &dir,
        &[
            ("app/services/msg/Grasp.op", GRASP),
            ("app/services/msg/State.ev", "{ bool open; };\n"),
            (&format!("{BUNDLE}/manifest.json"), r#"{"version":"1.0"}"#),
            (&format!("{BUNDLE}/sources/pick.lf"), &pick),
            (
                &format!("{BUNDLE}/tests/world.toml"),
                "[services.gripper]\ndescriptors = [\"../../../../services/msg\"]\n",
            ),
        ],
    );
    let messages = |report: &lf_check::Report| -> Vec<String> {
        report
            .documents
            .iter()
            .flat_map(|d| &d.diagnostics)
            .map(|d| {
                let fix = d.fixes.first().map(|f| f.title.as_str()).unwrap_or("");
                format!("{}: {} [{fix}]", d.code.as_str(), d.message)
            })
            .collect()
    };
    let report =
        lf_check::check_paths(std::slice::from_ref(&dir), Options::default()).expect("checks");
    assert_eq!(
        messages(&report),
        vec![
            "LF3101: `service(\"gripper\").operation(\"grasp\").result` has no field `widht` [Did you mean `width`? (`widht` → `width`)]".to_string(),
            "LF3101: `service(\"gripper\").event(\"state\")` has no field `opne` [Did you mean `open`? (`opne` → `open`)]".to_string(),
        ]
    );
    std::fs::remove_file(dir.join(BUNDLE).join("tests/world.toml")).expect("remove");
    let report =
        lf_check::check_paths(std::slice::from_ref(&dir), Options::default()).expect("checks");
    assert_eq!(messages(&report), Vec::<String>::new());
    std::fs::remove_dir_all(&dir).expect("clean up");
}
