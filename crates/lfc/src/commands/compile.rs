//! `lfc compile FILE.lf [-o OUT.json] [--deny-warnings]`: one state machine to the JSON the core
//! installs (spec §5). Refuses files with errors; warnings block only with `--deny-warnings`.

use crate::{
    render::{self, ColorChoice, FileDiagnostics},
    source::SourceFile,
    Outcome,
};
use anyhow::Context;
use lf_syntax::{Diagnostic, Severity};
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct Args {
    /// The `.lf` file to compile.
    file: PathBuf,
    /// Write the JSON here (atomically) instead of to stdout.
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Refuse to compile when there are warnings too.
    #[arg(long)]
    deny_warnings: bool,
    #[arg(long, value_enum, default_value = "auto")]
    color: ColorChoice,
}

pub fn run(args: Args) -> anyhow::Result<Outcome> {
    let color = args.color.enabled(std::io::stderr().is_terminal());
    let Some(compiled) = compile_file(&args.file, args.deny_warnings, color)? else {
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

/// A compiled source: its root name and JSON text.
pub(crate) struct Compiled {
    pub root: String,
    pub json: String,
}

/// Parses, gates on diagnostics (printed to stderr) and lowers one file. `Ok(None)` means the
/// file was refused and its diagnostics were printed.
pub(crate) fn compile_file(
    path: &Path,
    deny_warnings: bool,
    color: bool,
) -> anyhow::Result<Option<Compiled>> {
    let bytes = std::fs::read(path).with_context(|| format!("cannot read `{}`", path.display()))?;
    let parse = lf_syntax::parse_bytes(&bytes);
    let file = SourceFile::new(path.display().to_string(), String::from_utf8_lossy(&bytes));
    let mut diagnostics = parse.diagnostics.clone();
    if let (Some(root), Some(stem)) = (&parse.file.root, path.file_stem().and_then(|s| s.to_str()))
    {
        if root.name.text != stem && !parse.has_errors() {
            diagnostics.push(Diagnostic::new(
                lf_syntax::Code::LF1001,
                root.name.span,
                format!(
                    "root `{}` must be named like its file `{stem}`",
                    root.name.text
                ),
            ));
        }
    }
    if !gate(&file, &diagnostics, deny_warnings, color)? {
        return Ok(None);
    }
    match lf_model::lower(&parse.file, &file.text) {
        Ok(root) => Ok(Some(Compiled {
            root: parse
                .file
                .root
                .as_ref()
                .map(|r| r.name.text.clone())
                .unwrap_or_default(),
            json: lf_model::to_json(&root),
        })),
        Err(error) => {
            print_diagnostics(&file, &error.diagnostics, color)?;
            Ok(None)
        }
    }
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
