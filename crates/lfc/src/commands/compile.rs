//! `lfc compile FILE.lf [-o OUT.json] [--deny-warnings]`: one state machine to the JSON the core
//! installs (spec §5). Refuses files with errors; warnings block only with `--deny-warnings`.

use crate::args::{Color, DenyWarnings, LibPath};
use crate::{
    render::{self, FileDiagnostics},
    source::SourceFile,
    Outcome,
};
use anyhow::Context;
use lf_check::{Analysis, DiskFiles, FileId, Options, Workspace};
use lf_syntax::{Diagnostic, Severity};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;

#[derive(clap::Args)]
pub struct Args {
    /// The `.lf` file to compile.
    file: PathBuf,
    /// Write the JSON here (atomically) instead of to stdout.
    #[arg(short, long)]
    output: Option<PathBuf>,
    #[command(flatten)]
    warnings: DenyWarnings,
    #[command(flatten)]
    lib_path: LibPath,
    #[command(flatten)]
    color: Color,
}

pub fn run(args: Args) -> anyhow::Result<Outcome> {
    let color = args.color.for_stderr();
    let Some(compiled) = compile_file(
        &args.file,
        &args.lib_path,
        args.warnings.deny_warnings,
        color,
    )?
    else {
        return Ok(Outcome::Errors);
    };
    match &args.output {
        Some(path) => write_atomic(path, compiled.json.as_bytes())?,
        None => {
            let stdout = std::io::stdout();
            let mut out = stdout.lock();
            out.write_all(compiled.json.as_bytes())?;
            out.flush()?;
        }
    }
    Ok(Outcome::Clean)
}

/// A compiled source: its JSON text.
pub(crate) struct Compiled {
    pub json: String,
}

/// The checked sources of a run, ready to be lowered.
pub(crate) struct Checked {
    pub analysis: Analysis,
}

/// Checks `paths` (files or bundle folders) as one workspace with the full checker, prints every
/// diagnostic to stderr and returns the analysis when nothing blocks compiling.
pub(crate) fn check(
    paths: &[PathBuf],
    lib_path: &[PathBuf],
    deny_warnings: bool,
    color: bool,
) -> anyhow::Result<Option<Checked>> {
    let options = Options {
        read_config_file: true,
        ..Options::from_env(lib_path.to_vec())
    };
    let workspace = Workspace::load(Arc::new(DiskFiles), paths, options)?;
    let mut analysis = Analysis::new(workspace);
    let report = analysis.check();
    let mut blocking = false;
    for document in &report.documents {
        let file = SourceFile::new(
            document.path.display().to_string(),
            document.text.to_string(),
        );
        if !gate(&file, &document.diagnostics, deny_warnings, color)? {
            blocking = true;
        }
    }
    Ok((!blocking).then_some(Checked { analysis }))
}

impl Checked {
    /// Lowers one checked file; LF5016 diagnostics are printed and give `None`.
    pub(crate) fn compile(&self, id: FileId, color: bool) -> anyhow::Result<Option<Compiled>> {
        let Some(source) = self.analysis.workspace().file(id) else {
            anyhow::bail!("internal: no file {id:?}");
        };
        match lf_model::lower(&source.syntax().file, &source.text) {
            Ok(root) => Ok(Some(Compiled {
                json: lf_model::to_json(&root),
            })),
            Err(error) => {
                let file =
                    SourceFile::new(source.path.display().to_string(), source.text.to_string());
                print_diagnostics(&file, &error.diagnostics, color)?;
                Ok(None)
            }
        }
    }
}

/// Checks and compiles one file. `Ok(None)` means it was refused and its diagnostics printed.
pub(crate) fn compile_file(
    path: &Path,
    lib_path: &[PathBuf],
    deny_warnings: bool,
    color: bool,
) -> anyhow::Result<Option<Compiled>> {
    if !path.is_file() {
        anyhow::bail!("cannot read `{}`: not a file", path.display());
    }
    let Some(checked) = check(&[path.to_path_buf()], lib_path, deny_warnings, color)? else {
        return Ok(None);
    };
    let wanted = std::fs::canonicalize(path)?;
    let id = checked
        .analysis
        .workspace()
        .files()
        .find(|(_, file)| {
            file.requested && std::fs::canonicalize(&file.path).ok().as_ref() == Some(&wanted)
        })
        .map(|(id, _)| id)
        .with_context(|| format!("`{}` is not a .lf file", path.display()))?;
    checked.compile(id, color)
}

/// Prints `diagnostics` to stderr and tells whether compiling may go on.
pub(crate) fn gate(
    file: &SourceFile,
    diagnostics: &[Diagnostic],
    deny_warnings: bool,
    color: bool,
) -> anyhow::Result<bool> {
    print_diagnostics(file, diagnostics, color)?;
    let blocking = diagnostics.iter().any(|d| {
        d.severity == Severity::Error || (deny_warnings && d.severity == Severity::Warning)
    });
    Ok(!blocking)
}

pub(crate) fn print_diagnostics(
    file: &SourceFile,
    diagnostics: &[Diagnostic],
    color: bool,
) -> anyhow::Result<()> {
    if diagnostics.is_empty() {
        return Ok(());
    }
    let stderr = std::io::stderr();
    let mut err = stderr.lock();
    let files = [FileDiagnostics { file, diagnostics }];
    render::write_all(&mut err, render::Format::Human, &files, color)?;
    Ok(())
}

/// Writes `bytes` to `path` through a temporary file in the same folder and a rename, so that
/// readers never see a half-written file.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    let dir = match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .with_context(|| format!("`{}` is not a file path", path.display()))?;
    let temp = dir.join(format!(
        ".{}.{}.tmp",
        name.to_string_lossy(),
        std::process::id()
    ));
    let result = (|| -> std::io::Result<()> {
        let mut file = std::fs::File::create(&temp)?;
        file.write_all(bytes)?;
        file.sync_all()?;
        std::fs::rename(&temp, path)
    })();
    if let Err(error) = result {
        let _ = std::fs::remove_file(&temp);
        return Err(error).with_context(|| format!("cannot write `{}`", path.display()));
    }
    Ok(())
}
