//! `lfc check [PATH…]`: the whole analysis of lf-check over files, bundles and workspaces given
//! together, rendered in one of the formats of `render`.

use crate::args::{Color, DenyWarnings, LibPath};
use crate::{
    render::{self, FileDiagnostics, Format},
    source::SourceFile,
    Outcome,
};
use anyhow::Context;
use lf_check::{
    Analysis, DependencyFound, DiskFiles, Level, Options, Overlay, Severities, Workspace,
};
use lf_syntax::Severity;
use std::{io::Write, path::PathBuf, sync::Arc};

/// The name stdin gets when `--stdin-filename` is absent; shown as `-`, no file-name rules.
const STDIN_PATH: &str = "<stdin>.lf";

#[derive(clap::Args)]
pub struct Args {
    /// Files, bundle folders and workspace folders, checked as one workspace (`-` reads stdin).
    #[arg(default_value = ".")]
    paths: Vec<PathBuf>,
    /// The path stdin's text stands for (its bundle and file-name rules apply).
    #[arg(long, value_name = "PATH")]
    stdin_filename: Option<PathBuf>,
    #[arg(long, value_enum, default_value = "human")]
    format: Format,
    #[command(flatten)]
    color: Color,
    #[command(flatten)]
    warnings: DenyWarnings,
    #[command(flatten)]
    lib_path: LibPath,
    /// Report CODE as a warning (repeatable).
    #[arg(long, value_name = "CODE")]
    warn: Vec<String>,
    /// Report CODE as an error (repeatable; wins over --warn and --allow).
    #[arg(long, value_name = "CODE")]
    deny: Vec<String>,
    /// Do not report CODE (repeatable).
    #[arg(long, value_name = "CODE")]
    allow: Vec<String>,
    /// Print diagnostics only, no summary line.
    #[arg(short, long)]
    quiet: bool,
    /// Also say on stderr where each declared dependency was found.
    #[arg(short, long)]
    verbose: bool,
}

pub fn run(args: Args) -> anyhow::Result<Outcome> {
    let mut severities = Severities::default();
    for (codes, level) in [
        (&args.allow, Level::Allow),
        (&args.warn, Level::Warn),
        (&args.deny, Level::Deny),
    ] {
        for code in codes {
            severities.set_named(code, level)?;
        }
    }
    let options = Options {
        severities,
        read_config_file: true,
        unnamed: Vec::new(),
        drop_tokens: true,
        drop_syntax: true,
        ..Options::from_env(args.lib_path.to_vec())
    };

    let files = Arc::new(Overlay::new(DiskFiles));
    let mut paths = Vec::with_capacity(args.paths.len());
    let mut options = options;
    let mut stdin_path = None;
    for path in &args.paths {
        if path.as_os_str() != "-" {
            paths.push(path.clone());
            continue;
        }
        if stdin_path.is_some() {
            anyhow::bail!("`-` (stdin) can be given only once");
        }
        let bytes =
            lf_syntax::read::read_stream(std::io::stdin().lock()).context("cannot read stdin")?;
        let text = String::from_utf8(bytes).context("cannot read stdin")?;
        let name = match &args.stdin_filename {
            Some(name) => name.clone(),
            None => {
                options.unnamed.push(PathBuf::from(STDIN_PATH));
                PathBuf::from(STDIN_PATH)
            }
        };
        files.set(&name, text);
        stdin_path = Some(lf_check::fs::normalize(&name));
        paths.push(name);
    }

    let workspace = Workspace::load(files, &paths, options)?;
    if args.verbose {
        print_dependencies(&workspace);
    }
    let report = Analysis::new(workspace).into_report();

    let shown = |path: &PathBuf| {
        if Some(path) == stdin_path.as_ref() && args.stdin_filename.is_none() {
            "-".to_string()
        } else {
            path.display().to_string()
        }
    };
    let sources: Vec<SourceFile> = report
        .documents
        .iter()
        .map(|document| {
            SourceFile::shared(
                shown(&document.path),
                document.text.clone(),
                document.line_index.clone(),
            )
        })
        .collect();
    let checked: Vec<String> = report.checked.iter().map(shown).collect();
    let entries: Vec<FileDiagnostics> = sources
        .iter()
        .zip(&report.documents)
        .map(|(file, document)| FileDiagnostics {
            file,
            diagnostics: &document.diagnostics,
        })
        .collect();
    // Buffered: stdout alone flushes at every line (a syscall per line of a large report).
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    render::write_report(
        &mut out,
        args.format,
        &entries,
        &checked,
        args.color.for_stdout(),
    )?;
    let errors = report.count(Severity::Error);
    let warnings = report.count(Severity::Warning);
    if args.format == Format::Human && !args.quiet {
        render::summary(&mut out, report.files, report.bundles, errors, warnings)?;
    }
    out.flush()?;
    if errors > 0 || (args.warnings.deny_warnings && warnings > 0) {
        Ok(Outcome::Errors)
    } else {
        Ok(Outcome::Clean)
    }
}

/// `--verbose`: one line per declared dependency of each bundle that was asked for.
fn print_dependencies(workspace: &Workspace) {
    for (bundle, dependency, found) in workspace.dependency_locations() {
        let place = match found {
            DependencyFound::Workspace(dir) => format!("in the workspace at {}", dir.display()),
            DependencyFound::Beside(dir) => format!("beside it at {}", dir.display()),
            DependencyFound::Library => "on the library path".to_owned(),
            DependencyFound::Missing => "not found".to_owned(),
        };
        eprintln!("lfc: `{bundle}` depends on `{dependency}`: {place}");
    }
}
