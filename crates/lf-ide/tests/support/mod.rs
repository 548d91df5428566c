//! Cursor-marker fixtures, as rust-analyzer writes them: a text with one `$0` where the cursor
//! is; several files are separated by `//- name.lf` lines. [`Fixture::analysed`] also runs
//! lf-check over the files (written to a temporary folder) and hands each its analysis, as the
//! language server does after a publish.

#![allow(dead_code)]

use lf_ide::{Snapshot, Source};
use std::path::{Path, PathBuf};
use std::sync::Arc;

pub struct Fixture {
    pub snapshot: Snapshot,
    /// The file holding the cursor.
    pub file: Arc<Source>,
    /// The cursor's byte offset in it.
    pub offset: u32,
}

/// `(name, text)` of each file.
type Files = Vec<(String, String)>;

/// The files, and the cursor as (file index, offset).
fn split(text: &str) -> (Files, Option<(usize, u32)>) {
    let mut files: Vec<(String, String)> = Vec::new();
    if !text.trim_start().starts_with("//- ") {
        files.push(("main.lf".to_string(), String::new()));
    }
    for line in text.split_inclusive('\n') {
        if let Some(name) = line.trim_start().strip_prefix("//- ") {
            files.push((name.trim().to_string(), String::new()));
        } else if let Some((_, body)) = files.last_mut() {
            body.push_str(line);
        }
    }
    let mut cursor = None;
    for (index, (_, body)) in files.iter_mut().enumerate() {
        if let Some(at) = body.find("$0") {
            body.replace_range(at..at + 2, "");
            cursor = Some((index, at as u32));
        }
    }
    (files, cursor)
}

fn sources(root: &Path, files: &[(String, String)]) -> Vec<Arc<Source>> {
    files
        .iter()
        .map(|(name, text)| {
            let path = root.join(name);
            let key = format!("file://{}", path.display());
            Arc::new(Source::from_text(key, Some(path), None, text.clone()))
        })
        .collect()
}

fn snapshot(root: &Path, sources: &[Arc<Source>]) -> Snapshot {
    let mut files = sources.to_vec();
    files.sort_by(|a, b| a.key.cmp(&b.key));
    Snapshot {
        files,
        roots: vec![root.to_path_buf()],
        ..Snapshot::default()
    }
}

impl Fixture {
    /// The files parsed only: answers within one file (links reach nothing before analysis).
    pub fn new(text: &str) -> Fixture {
        let (files, cursor) = split(text);
        let sources = sources(Path::new("/w"), &files);
        Fixture::finish(Path::new("/w"), sources, cursor)
    }

    /// The files written to a fresh folder and analysed by lf-check.
    pub fn analysed(name: &str, text: &str) -> Fixture {
        let (files, cursor) = split(text);
        let root = temp_dir(name);
        for (file, body) in &files {
            let path = root.join(file);
            std::fs::create_dir_all(path.parent().expect("a parent")).expect("create folder");
            std::fs::write(&path, body).expect("write fixture");
        }
        let root = lf_check::fs::normalize(&root);
        // Other files (RaceCom descriptors, worlds) are only on disk, for lf-check.
        let cursor = cursor.map(|(index, offset)| {
            let before = files[..index]
                .iter()
                .filter(|(n, _)| !n.ends_with(".lf"))
                .count();
            (index - before, offset)
        });
        let files: Files = files
            .into_iter()
            .filter(|(n, _)| n.ends_with(".lf"))
            .collect();
        let sources = sources(&root, &files);
        let workspace = lf_check::Workspace::load(
            Arc::new(lf_check::DiskFiles),
            std::slice::from_ref(&root),
            lf_check::Options::default(),
        )
        .expect("workspace loads");
        let mut analysis = lf_check::Analysis::new(workspace);
        for source in &sources {
            let path = source.path.as_deref().expect("a path");
            let id = analysis
                .workspace()
                .file_id(path)
                .expect("a workspace file");
            let result = analysis.file(id);
            let parse = analysis.workspace().file(id).expect("file").syntax();
            source.adopt_analysis(&source.text, parse, &result);
        }
        // Every text is in memory now; the folder was only for the workspace walk.
        let _ = std::fs::remove_dir_all(&root);
        Fixture::finish(&root, sources, cursor)
    }

    /// [`Fixture::analysed`] in a folder of its own: what an editor shows once lf-check has
    /// resolved the links (cross-file answers come from that resolution, spec §4.4).
    pub fn workspace(text: &str) -> Fixture {
        static NEXT: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
        let n = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let thread = format!("{:?}", std::thread::current().id());
        let thread: String = thread.chars().filter(char::is_ascii_digit).collect();
        Fixture::analysed(&format!("ws-{thread}-{n}"), text)
    }

    fn finish(root: &Path, sources: Vec<Arc<Source>>, cursor: Option<(usize, u32)>) -> Fixture {
        let (index, offset) = cursor.unwrap_or((0, 0));
        Fixture {
            snapshot: snapshot(root, &sources),
            file: sources[index].clone(),
            offset,
        }
    }

    pub fn resolver(&self) -> lf_ide::resolve::Resolver<'_> {
        lf_ide::resolve::Resolver::new(&self.snapshot)
    }

    /// The text of `span` in `file`.
    pub fn text(file: &Source, span: lf_syntax::Span) -> &str {
        &file.text[span.range()]
    }

    /// The file named `name` (as in its `//-` line).
    pub fn file(&self, name: &str) -> Arc<Source> {
        self.snapshot
            .files
            .iter()
            .find(|s| s.path.as_deref().is_some_and(|p| p.ends_with(name)))
            .cloned()
            .expect("a fixture file of that name")
    }
}

/// The labels completion offers at the cursor of a parsed-only fixture, in order.
pub fn labels(text: &str) -> Vec<String> {
    let fixture = Fixture::new(text);
    lf_ide::completion::complete(&fixture.snapshot, &fixture.file, fixture.offset)
        .into_iter()
        .map(|item| item.label)
        .collect()
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lf-ide-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// A gripper with typed parameter, result and variable, two children and a parent whose
/// `where` fills its parameter; its entry script is `CURSOR` (see [`cell`]). The script suites
/// (completion, hover, rename, signature help) share it.
pub const CELL: &str = "cell {
  port done child(\"grip\").port(\"done\")
  --> grip {
    port done child(\"close\").port(\"done\")
    parameterType {
      float width;
      { float x; float y; } offset;
    }
    resultType {
      bool grasped;
      float width;
    }
    variableType { int tries; }
    entry @{
      CURSOR
    }@
    --> close {
      port done true
      port failed false
      resultType { bool grasped; string error; }
    }
    open { port done true }
  } where { width: 0.04; offset: { x: 1; y: 2; }; }
}
";

/// [`CELL`] with `script` as the entry script of `grip`.
pub fn cell(script: &str) -> String {
    CELL.replace("CURSOR", script)
}

/// Franka's layout: an app's `services/msg/` beside `statemachines/bundles/<bundle>`, with a
/// gripper service bound to those RaceCom descriptors by the bundle's world, a camera event the
/// world publishes, and one state whose entry script is `SCRIPT` (replace it).
pub const GRIPPER_APP: &str = r#"//- app/services/msg/Grasp.op
{ float width; float force; } request;
{ float width; bool grasped; } result;
string error;
//- app/services/msg/Release.op
{} request;
{} result;
string error;
//- app/statemachines/bundles/pick/manifest.json
{"version": "1.0"}
//- app/statemachines/bundles/pick/tests/world.toml
[services.gripper]
descriptors = ["../../../../services/msg"]

[events.camera.frame]
value = 1
//- app/statemachines/bundles/pick/sources/pick.lf
pick {
  port Success true
  entry @{
    SCRIPT
  }@
}
"#;
