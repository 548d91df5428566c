//! The workspace model as the language server uses it: overlays, incremental re-analysis, the
//! library path (loose JSON, `.bundle` files) and link navigation.

mod common;

use common::codes;
use lf_check::{Analysis, DiskFiles, LinkTarget, Options, Overlay, Workspace};
use lf_syntax::Code;
use std::{
    path::{Path, PathBuf},
    sync::Arc,
};

use lf_test_support::corpus_root;

struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> TempDir {
        let dir = std::env::temp_dir().join(format!("lf-check-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("temp dir");
        TempDir(dir)
    }

    fn write(&self, path: &str, text: &str) -> PathBuf {
        let path = self.0.join(path);
        std::fs::create_dir_all(path.parent().expect("parent")).expect("mkdir");
        std::fs::write(&path, text).expect("write");
        path
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

const WAIT: &str =
    "wait {\n  parameterType { float seconds; }\n  port done true\n} where { seconds: 1; }\n";
const APP: &str = "app {\n  port Success child(\"w\").port(\"done\")\n  --> w <- wait {\n    port done -> w\n  } where { seconds: 2; }\n}\n";
const OTHER: &str = "other {\n  port ok true\n}\n";

fn workspace(dir: &TempDir) -> (Arc<Overlay<DiskFiles>>, Analysis) {
    dir.write("b/manifest.json", "{\"version\": \"1\"}");
    dir.write("b/sources/wait.lf", WAIT);
    dir.write("b/sources/app.lf", APP);
    dir.write("b/sources/other.lf", OTHER);
    let files = Arc::new(Overlay::new(DiskFiles));
    let ws = Workspace::load(
        files.clone(),
        std::slice::from_ref(&dir.0),
        Options::default(),
    )
    .expect("loads");
    let mut analysis = Analysis::new(ws);
    let report = analysis.check();
    assert!(!report.has_errors(), "{report:#?}");
    (files, analysis)
}

#[test]
fn an_edit_reanalyses_the_file_and_its_dependents_only() {
    let dir = TempDir::new("incremental");
    let (files, mut analysis) = workspace(&dir);
    let id = |a: &Analysis, name: &str| {
        a.workspace()
            .file_id(&dir.0.join("b/sources").join(name))
            .expect("file")
    };
    let (wait, app) = (id(&analysis, "wait.lf"), id(&analysis, "app.lf"));

    // A comment in wait.lf changes nothing its dependents see: only wait.lf is stale.
    files.set(dir.0.join("b/sources/wait.lf"), format!("-- note\n{WAIT}"));
    let stale = analysis.update(&dir.0.join("b/sources/wait.lf"));
    assert_eq!(stale, vec![wait]);

    // Renaming wait's port changes its interface: app.lf is re-analysed and reports it.
    let renamed = WAIT.replace("port done", "port finished");
    files.set(dir.0.join("b/sources/wait.lf"), renamed);
    let stale = analysis.update(&dir.0.join("b/sources/wait.lf"));
    assert_eq!(stale, vec![app, wait]);
    assert!(codes(&mut analysis, app).contains(&Code::LF1016));
    assert!(codes(&mut analysis, app).contains(&Code::LF1011));

    // Closing the buffer: the disk text wins again and the error goes away.
    files.remove(dir.0.join("b/sources/wait.lf"));
    let stale = analysis.update(&dir.0.join("b/sources/wait.lf"));
    assert!(stale.contains(&app));
    assert!(!codes(&mut analysis, app).contains(&Code::LF1016));
}

#[test]
fn unsaved_buffers_win_and_new_files_appear() {
    let dir = TempDir::new("overlay");
    let (files, mut analysis) = workspace(&dir);
    let app = analysis
        .workspace()
        .file_id(&dir.0.join("b/sources/app.lf"))
        .expect("app");
    // A link to a machine that exists only in an unsaved buffer resolves.
    files.set(
        dir.0.join("b/sources/app.lf"),
        APP.replace("<- wait", "<- fresh"),
    );
    analysis.update(&dir.0.join("b/sources/app.lf"));
    assert!(codes(&mut analysis, app).contains(&Code::LF5009));
    files.set(
        dir.0.join("b/sources/fresh.lf"),
        WAIT.replace("wait {", "fresh {"),
    );
    let stale = analysis.update(&dir.0.join("b/sources/fresh.lf"));
    assert!(stale.contains(&app), "{stale:?}");
    assert!(!codes(&mut analysis, app).contains(&Code::LF5009));
    let links = &analysis.file(app).links;
    match &links[0].target {
        LinkTarget::File { path, root, .. } => {
            assert!(path.ends_with("fresh.lf"));
            assert_eq!(root.start, 0);
        }
        other => panic!("unexpected {other:?}"),
    }
    // Deleting the buffer-only file unresolves the link again.
    files.remove(dir.0.join("b/sources/fresh.lf"));
    let stale = analysis.update(&dir.0.join("b/sources/fresh.lf"));
    assert!(stale.contains(&app));
    assert!(codes(&mut analysis, app).contains(&Code::LF5009));
}

#[test]
fn a_manifest_change_reaches_the_bundle() {
    let dir = TempDir::new("manifest");
    dir.write("lib/manifest.json", "{\"version\": \"1\"}");
    dir.write("lib/sources/wait.lf", WAIT);
    dir.write("app/manifest.json", "{\"version\": \"1\"}");
    dir.write("app/sources/app.lf", APP);
    let files = Arc::new(Overlay::new(DiskFiles));
    let ws = Workspace::load(
        files.clone(),
        std::slice::from_ref(&dir.0),
        Options::default(),
    )
    .expect("loads");
    let mut analysis = Analysis::new(ws);
    analysis.check();
    let app = analysis
        .workspace()
        .file_id(&dir.0.join("app/sources/app.lf"))
        .expect("app");
    assert!(codes(&mut analysis, app).contains(&Code::LF5010));
    files.set(
        dir.0.join("app/manifest.json"),
        "{\"version\": \"1\", \"dependencies\": [\"lib\"]}",
    );
    let stale = analysis.update(&dir.0.join("app/manifest.json"));
    assert_eq!(stale, vec![app]);
    assert!(!codes(&mut analysis, app).contains(&Code::LF5010));
}

fn library_app(dir: &TempDir, where_value: &str) -> PathBuf {
    let text = format!(
        "app {{\n  port Success child(\"w\").port(\"success\")\n  port Error child(\"w\").port(\"error\")\n  --> w <- fe_lib_weight__wait {{\n    port success -> w\n  }} where {where_value}\n}}\n"
    );
    dir.write("app/app.lf", &text)
}

fn check_with_library(path: &Path, library: &Path) -> Vec<(Code, String)> {
    let options = Options {
        lib_path: vec![library.to_path_buf()],
        ..Options::default()
    };
    let report = lf_check::check_paths(&[path.to_path_buf()], options).expect("loads");
    report
        .documents
        .iter()
        .flat_map(|d| &d.diagnostics)
        .map(|d| (d.code, d.message.clone()))
        .collect()
}

#[test]
fn library_interfaces_type_where_values() {
    if lf_test_support::missing_corpus() {
        return;
    }
    let library = corpus_root().join("measure_beer/5.3.0/extracted/statemachines");
    let dir = TempDir::new("library");
    let wrong = library_app(&dir, "{ timeout: \"5\"; desired_wieght: 0.3; }");
    let found = check_with_library(&wrong, &library);
    let has = |code| found.iter().any(|(c, _)| *c == code);
    assert!(has(Code::LF2001) && has(Code::LF2003), "{found:?}");
    assert!(!has(Code::LF5009), "{found:?}");

    let right = library_app(&dir, "{ timeout: 5; desired_weight: 0.3; }");
    let found = check_with_library(&right, &library);
    assert!(
        found.iter().all(|(c, _)| !matches!(
            c,
            Code::LF2001 | Code::LF2002 | Code::LF2003 | Code::LF5009 | Code::LF1016
        )),
        "{found:?}"
    );
    // A port the library machine does not have.
    let typo = dir.write(
        "app/app.lf",
        "app {\n  port Success child(\"w\").port(\"sucess\")\n  --> w <- fe_lib_weight__wait {\n    port succes -> w\n  } where { timeout: 5; desired_weight: 0.3; }\n}\n",
    );
    let found = check_with_library(&typo, &library);
    assert!(
        found
            .iter()
            .any(|(c, m)| *c == Code::LF1016 && m.contains("`success`, `error`")),
        "{found:?}"
    );
    assert!(found.iter().any(|(c, _)| *c == Code::LF1011), "{found:?}");
}

#[test]
fn bundle_files_on_the_library_path() {
    if lf_test_support::missing_corpus() {
        return;
    }
    let extracted = corpus_root().join("measure_beer/5.3.0/extracted");
    let read = |p: &str| std::fs::read(extracted.join(p)).expect("corpus file");
    let contents = lf_model::bundle::BundleContents {
        manifest: serde_json::from_slice(&read("manifest.json")).expect("manifest"),
        state_machines: vec![
            (
                "fe_lib_weight__wait".into(),
                read("statemachines/fe_lib_weight__wait.json"),
            ),
            (
                "measure_beer".into(),
                read("statemachines/measure_beer.json"),
            ),
        ],
        resources: Vec::new(),
    };
    let bytes = lf_model::bundle::write(&contents).expect("bundle");
    let dir = TempDir::new("bundle-lib");
    std::fs::create_dir_all(dir.0.join("lib")).expect("mkdir");
    std::fs::write(dir.0.join("lib/measure_beer.bundle"), &bytes).expect("write");
    // A truncated copy is LF5014 and does not hide the good one.
    std::fs::write(
        dir.0.join("lib/truncated.bundle"),
        &bytes[..bytes.len() / 2],
    )
    .expect("write");
    let app = library_app(&dir, "{ timeout: 5; desired_weight: \"heavy\"; }");
    let found = check_with_library(&app, &dir.0.join("lib"));
    assert!(found.iter().any(|(c, _)| *c == Code::LF2003), "{found:?}");
    assert!(
        found
            .iter()
            .any(|(c, m)| *c == Code::LF5014 && m.contains("truncated.bundle")),
        "{found:?}"
    );
    // The machine's bundle is `measure_beer`, which app (a loose file) cannot list: no LF5010.
    assert!(
        !found
            .iter()
            .any(|(c, _)| matches!(c, Code::LF5009 | Code::LF5010)),
        "{found:?}"
    );
}

#[test]
fn parallel_results_are_deterministic() {
    let dir = TempDir::new("order");
    for i in 0..40 {
        dir.write(
            &format!("b/sources/m{i}.lf"),
            &format!("m{i} {{\n  port ok child(\"a\").port(\"x{i}\")\n  --> a {{\n    port y true -> nowhere\n  }}\n}}\n"),
        );
    }
    dir.write("b/manifest.json", "{\"version\": \"1\"}");
    let run = || {
        let report =
            lf_check::check_paths(std::slice::from_ref(&dir.0), Options::default()).expect("loads");
        report
            .documents
            .iter()
            .map(|d| {
                format!(
                    "{}: {:?}",
                    d.path.display(),
                    d.diagnostics
                        .iter()
                        .map(|x| (x.code, x.span))
                        .collect::<Vec<_>>()
                )
            })
            .collect::<Vec<_>>()
    };
    let first = run();
    assert_eq!(first.len(), 40);
    let mut sorted = first.clone();
    sorted.sort();
    assert_eq!(first, sorted);
    assert_eq!(first, run());
}

/// The incremental path (overlay edits, `update`, cached links, interfaces and Lua verdicts)
/// reports exactly what a fresh analysis of the same texts reports, edit after edit.
#[test]
fn incremental_results_equal_a_fresh_analysis_after_every_edit() {
    let dir = TempDir::new("equivalence");
    lf_gen::clean_workspace(&dir.0, 3, 4, 3_000, 9).expect("workspace");
    let files = Arc::new(Overlay::new(DiskFiles));
    let load = |files: &Arc<Overlay<DiskFiles>>| {
        let access: Arc<dyn lf_check::FileAccess> = files.clone();
        Workspace::load(access, std::slice::from_ref(&dir.0), Options::default()).expect("loads")
    };
    let mut analysis = Analysis::new(load(&files));
    let render = |report: &lf_check::Report| -> Vec<String> {
        report
            .documents
            .iter()
            .flat_map(|d| {
                d.diagnostics.iter().map(move |x| {
                    format!("{} {} {:?} {}", d.path.display(), x.code, x.span, x.message)
                })
            })
            .collect()
    };
    assert!(render(&analysis.check()).is_empty(), "clean to start with");
    let mut paths: Vec<PathBuf> = analysis
        .workspace()
        .files()
        .map(|(_, f)| f.path.clone())
        .collect();
    paths.sort();
    let mut seen_diagnostics = 0;
    for (round, path) in paths.iter().cycle().take(24).enumerate() {
        let text = files
            .get(path)
            .map(|t| t.to_string())
            .unwrap_or_else(|| std::fs::read_to_string(path).expect("read"));
        // Edits that change interfaces (ports, types), scripts and syntax in turn.
        let edited = match round % 6 {
            0 => text.replacen("port ", "port renamed_", 1),
            1 => text.replacen("float", "string", 1),
            2 => text.replacen("@{", "@{ local = ", 1),
            3 => text.replacen("}", "", 1),
            4 => text.replacen("port renamed_", "port ", 1),
            _ => format!("-- round {round}\n{text}"),
        };
        files.set(path, edited);
        analysis.update(path);
        let incremental = render(&analysis.check());
        let fresh = render(&Analysis::new(load(&files)).check());
        assert_eq!(
            incremental,
            fresh,
            "after round {round} ({})",
            path.display()
        );
        seen_diagnostics += incremental.len();
    }
    assert!(
        seen_diagnostics > 0,
        "the edits must produce diagnostics to compare"
    );
}

/// A buffer set with its parse and lines is analysed from that very parse and indexed by those
/// lines (the language server parses and indexes each edit once), and a buffer set as text
/// alone is parsed and indexed by the workspace.
#[test]
fn a_buffer_with_its_parse_is_not_parsed_again() {
    let dir = TempDir::new("parsed");
    let (files, mut analysis) = workspace(&dir);
    let path = dir.0.join("b/sources/other.lf");
    let text = format!("{OTHER}-- edited\n");
    let parse = Arc::new(lf_syntax::parse(&text));
    let line_index = Arc::new(lf_syntax::LineIndex::new(&text));
    let parsed = lf_check::Parsed {
        text: Arc::from(text.as_str()),
        line_index: line_index.clone(),
        parse: parse.clone(),
    };
    files.set_parsed(&path, parsed);
    analysis.update(&path);
    let id = analysis.workspace().file_id(&path).expect("file");
    let file = analysis.workspace().file(id).expect("file");
    assert!(
        Arc::ptr_eq(&file.syntax(), &parse),
        "the buffer's parse is used"
    );
    assert!(
        Arc::ptr_eq(&file.line_index, &line_index),
        "the buffer's lines are used"
    );
    assert_eq!(&*file.text, text.as_str());

    files.set(&path, OTHER);
    analysis.update(&path);
    let file = analysis.workspace().file(id).expect("file");
    assert!(
        !Arc::ptr_eq(&file.syntax(), &parse),
        "text alone is parsed afresh"
    );
    assert!(!Arc::ptr_eq(&file.line_index, &line_index));
    assert_eq!(file.line_index.line_count(), OTHER.lines().count() + 1);
    assert_eq!(&*file.text, OTHER);
}

#[test]
fn a_file_reached_by_several_given_paths_is_loaded_once_and_requested() {
    let dir = TempDir::new("given-twice");
    dir.write("ws/b/manifest.json", "{\"version\": \"1\"}");
    let wait = dir.write("ws/b/sources/wait.lf", WAIT);
    dir.write("ws/b/sources/app.lf", APP);
    dir.write("ws/c/manifest.json", "{\"version\": \"1\"}");
    dir.write("ws/c/sources/other.lf", OTHER);
    // The file alone first (its bundle and siblings become context), then its folder, its
    // bundle and the file again.
    let paths = [
        wait.clone(),
        dir.0.join("ws"),
        dir.0.join("ws/b"),
        wait.clone(),
    ];
    let files = Arc::new(Overlay::new(DiskFiles));
    let ws = Workspace::load(files.clone(), &paths, Options::default()).expect("loads");
    let mut loaded: Vec<(String, bool)> = ws
        .files()
        .map(|(_, f)| (f.stem().to_string(), f.requested))
        .collect();
    loaded.sort();
    let expected = [("app", true), ("other", true), ("wait", true)];
    let expected: Vec<(String, bool)> = expected.iter().map(|(s, r)| (s.to_string(), *r)).collect();
    assert_eq!(loaded, expected);
    assert_eq!(Workspace::source_paths(files.as_ref(), &paths).len(), 3);
    let report = Analysis::new(ws).check();
    assert_eq!(report.files, 3, "{report:#?}");
}
