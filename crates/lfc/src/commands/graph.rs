//! `lfc graph FILE [--state PATH] [--format mermaid|dot|html] [--coverage JSON] [-o OUT]`: the
//! state-machine diagram that the language server's `lfc/stateMachineDiagram` request returns,
//! on stdout or in a file, optionally with what a coverage run reached drawn over it. Links show their machine's ports, looked up as `lfc check` does (the file's bundle,
//! its declared dependencies beside it, the library path).

use crate::args::LibPath;
use crate::{
    render::{self, FileDiagnostics},
    source::SourceFile,
    Outcome,
};
use anyhow::Context;
use lf_check::{Analysis, BundleId, DiskFiles, Options, Workspace};
use lf_ide::diagram::{self, Format, LinkedMachines};
use std::{
    io::Write,
    path::{Path, PathBuf},
    sync::Arc,
};

#[derive(Clone, Copy, PartialEq, Eq, Debug, clap::ValueEnum)]
pub enum GraphFormat {
    /// Mermaid `stateDiagram-v2`.
    Mermaid,
    /// Graphviz DOT.
    Dot,
    /// A self-contained HTML page that draws the diagram offline (zoom with the wheel, pan by
    /// dragging).
    Html,
}

#[derive(clap::Args)]
pub struct Args {
    /// The `.lf` file.
    file: PathBuf,
    /// Only this state and what it contains: a dotted path from the root (`app.pick.grasp`).
    #[arg(long)]
    state: Option<String>,
    #[arg(long, value_enum, default_value = "mermaid")]
    format: GraphFormat,
    /// Write the diagram to this file (replaced whole) instead of stdout.
    #[arg(short, long, value_name = "FILE")]
    output: Option<PathBuf>,
    #[command(flatten)]
    lib_path: LibPath,
    /// Draw what a coverage run reached over the diagram: activated states and taken ports with
    /// their counts, the others marked never reached (a `coverage.json` of
    /// `lfc test --coverage json`).
    #[arg(long, value_name = "JSON")]
    coverage: Option<PathBuf>,
}

pub fn run(args: Args) -> anyhow::Result<Outcome> {
    let bytes = lf_syntax::read_file(&args.file)
        .with_context(|| format!("cannot read `{}`", args.file.display()))?;
    let parse = lf_syntax::parse_bytes(&bytes);
    let format = match args.format {
        GraphFormat::Mermaid => Format::Mermaid,
        GraphFormat::Dot => Format::Dot,
        GraphFormat::Html => Format::Html,
    };
    let mut outcome = Outcome::Clean;
    if parse.has_errors() {
        // The diagram shows what parsed; the syntax errors go to stderr.
        let file = SourceFile::new(
            args.file.display().to_string(),
            String::from_utf8_lossy(&bytes),
        );
        let files = [FileDiagnostics {
            file: &file,
            diagnostics: &parse.diagnostics,
        }];
        render::write_all(
            &mut std::io::stderr().lock(),
            render::Format::Short,
            &files,
            false,
        )?;
        outcome = Outcome::Errors;
    }
    let lib_path = args.lib_path.resolved();
    let links = Links::load(&args.file, lib_path);
    let coverage = match &args.coverage {
        Some(json) => Some(crate::coverage::overlay::load(
            json,
            &args.file,
            &parse.file,
        )?),
        None => None,
    };
    let text = diagram::render_covered(
        &parse.file,
        args.state.as_deref(),
        format,
        &links,
        coverage.as_ref(),
    )
    .with_context(|| format!("cannot draw `{}`", args.file.display()))?;
    match &args.output {
        Some(path) => write_whole(path, text.as_bytes())
            .with_context(|| format!("cannot write `{}`", path.display()))?,
        None => std::io::stdout().lock().write_all(text.as_bytes())?,
    }
    Ok(outcome)
}

/// Writes a temporary file beside `path` and renames it over `path`, so that a failed run never
/// leaves half a page behind.
fn write_whole(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let temp = path.with_file_name(format!(".{name}.{}.tmp", std::process::id()));
    let result = std::fs::write(&temp, bytes).and_then(|()| std::fs::rename(&temp, path));
    if result.is_err() {
        let _ = std::fs::remove_file(&temp);
    }
    result
}

/// The ports of linked machines as `lfc check` finds them from the file's bundle (with its
/// declared dependencies beside it, as lf-check's loader finds them). A workspace that cannot
/// be loaded leaves every link with the ports its body names.
struct Links {
    found: Option<(Analysis, BundleId)>,
}

impl Links {
    fn load(file: &Path, lib_path: Vec<PathBuf>) -> Links {
        let options = Options {
            lib_path,
            drop_tokens: true,
            ..Options::default()
        };
        let found = Workspace::load(Arc::new(DiskFiles), &[file.to_path_buf()], options)
            .ok()
            .and_then(|workspace| {
                let id = workspace.file_id(&lf_check::fs::normalize(file))?;
                let bundle = workspace.file(id)?.bundle;
                Some((Analysis::new(workspace), bundle))
            });
        Links { found }
    }
}

impl LinkedMachines for Links {
    fn ports(&self, target: &str) -> Option<Vec<String>> {
        let (analysis, bundle) = self.found.as_ref()?;
        analysis
            .lookup(*bundle, target)
            .map(|machine| machine.ports)
    }
}
