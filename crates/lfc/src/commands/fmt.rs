//! `lfc fmt [--check] [--diff] [PATH…]`: the canonical formatter (lf_syntax::format) over files
//! and folders. Writes are atomic (a temp file in the same folder, then rename); files with
//! syntax errors are reported and left alone.

use crate::{
    render::{self, FileDiagnostics},
    source::SourceFile,
    Outcome,
};
use anyhow::Context;
use std::{
    io::Write,
    path::{Path, PathBuf},
};

#[derive(clap::Args)]
pub struct Args {
    /// Files or folders (searched for `*.lf`); the current folder when none is given.
    paths: Vec<PathBuf>,
    /// Change nothing; list the files that would change and exit 1 if there are any.
    #[arg(long)]
    check: bool,
    /// Change nothing; print a unified diff of what would change (exit 1 if anything would).
    #[arg(long)]
    diff: bool,
}

/// The `.lf` files under `path` (itself if it is a file), sorted; hidden folders are skipped.
fn collect(path: &Path, out: &mut Vec<PathBuf>) -> anyhow::Result<()> {
    let meta =
        std::fs::metadata(path).with_context(|| format!("cannot read `{}`", path.display()))?;
    if meta.is_file() {
        out.push(path.to_path_buf());
        return Ok(());
    }
    let mut entries: Vec<PathBuf> = std::fs::read_dir(path)
        .with_context(|| format!("cannot read `{}`", path.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .collect();
    entries.sort();
    for entry in entries {
        let hidden = entry
            .file_name()
            .is_some_and(|n| n.to_string_lossy().starts_with('.'));
        if hidden {
            continue;
        }
        if entry.is_dir() {
            collect(&entry, out)?;
        } else if entry.extension().is_some_and(|e| e == "lf") {
            out.push(entry);
        }
    }
    Ok(())
}

/// Replaces `path` with `text` atomically: write a sibling temp file, then rename over it.
fn write_atomic(path: &Path, text: &str) -> anyhow::Result<()> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let temp = dir.join(format!(".{name}.lfc-fmt-{}.tmp", std::process::id()));
    let result = (|| -> anyhow::Result<()> {
        let mut file = std::fs::File::create(&temp)
            .with_context(|| format!("cannot write `{}`", temp.display()))?;
        file.write_all(text.as_bytes())?;
        file.sync_all()?;
        if let Ok(meta) = std::fs::metadata(path) {
            std::fs::set_permissions(&temp, meta.permissions())?;
        }
        std::fs::rename(&temp, path)
            .with_context(|| format!("cannot replace `{}`", path.display()))?;
        Ok(())
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&temp);
    }
    result
}

fn unified_diff(path: &str, before: &str, after: &str) -> String {
    similar::TextDiff::from_lines(before, after)
        .unified_diff()
        .context_radius(3)
        .header(
            &format!("{path}\t(original)"),
            &format!("{path}\t(formatted)"),
        )
        .to_string()
}

pub fn run(args: Args) -> anyhow::Result<Outcome> {
    let roots = if args.paths.is_empty() {
        vec![PathBuf::from(".")]
    } else {
        args.paths.clone()
    };
    let mut files = Vec::new();
    for root in &roots {
        collect(root, &mut files)?;
    }
    let dry_run = args.check || args.diff;
    let mut outcome = Outcome::Clean;
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    let stderr = std::io::stderr();
    let mut err = stderr.lock();
    for path in &files {
        let shown = path.strip_prefix(".").unwrap_or(path);
        let display = shown.display().to_string();
        let bytes =
            lf_syntax::read_file(path).with_context(|| format!("cannot read `{display}`"))?;
        let Ok(text) = String::from_utf8(bytes.clone()) else {
            let parse = lf_syntax::parse_bytes(&bytes);
            let file = SourceFile::new(display.clone(), String::from_utf8_lossy(&bytes));
            let entry = [FileDiagnostics {
                file: &file,
                diagnostics: &parse.diagnostics,
            }];
            render::write_all(&mut err, render::Format::Short, &entry, false)?;
            writeln!(err, "lfc fmt: `{display}` has syntax errors; not formatted")?;
            outcome = Outcome::Errors;
            continue;
        };
        match lf_syntax::format::format(&text) {
            Err(lf_syntax::format::FormatError::SyntaxErrors(diagnostics)) => {
                let file = SourceFile::new(display.clone(), text);
                let entry = [FileDiagnostics {
                    file: &file,
                    diagnostics: &diagnostics,
                }];
                render::write_all(&mut err, render::Format::Short, &entry, false)?;
                writeln!(err, "lfc fmt: `{display}` has syntax errors; not formatted")?;
                outcome = Outcome::Errors;
            }
            Ok(formatted) if formatted == text => {}
            Ok(formatted) => {
                if dry_run {
                    outcome = Outcome::Errors;
                    if args.diff {
                        write!(out, "{}", unified_diff(&display, &text, &formatted))?;
                    } else {
                        writeln!(out, "{display}")?;
                    }
                } else {
                    write_atomic(path, &formatted)?;
                    writeln!(err, "formatted {display}")?;
                }
            }
        }
    }
    Ok(outcome)
}
