//! `lfc parse FILE…`: syntax diagnostics, or the AST / token stream as JSON.

use crate::args::Color;
use crate::{
    render::{self, FileDiagnostics},
    source::SourceFile,
    Outcome,
};
use anyhow::Context;
use std::{io::Write, path::PathBuf};

#[derive(Clone, Copy, PartialEq, Eq, Debug, clap::ValueEnum)]
pub enum ParseFormat {
    /// Diagnostics with the source line and carets.
    Human,
    /// One line per diagnostic.
    Short,
    /// Per file, one JSON object `{ "file", "ast", "diagnostics" }` (JSON Lines for several files).
    Json,
    /// The lossless token stream as a JSON array (one file).
    Tokens,
}

#[derive(clap::Args)]
pub struct Args {
    /// The `.lf` files to parse.
    #[arg(required = true)]
    files: Vec<PathBuf>,
    #[arg(long, value_enum, default_value = "human")]
    format: ParseFormat,
    #[command(flatten)]
    color: Color,
}

pub fn run(args: Args) -> anyhow::Result<Outcome> {
    if args.format == ParseFormat::Tokens && args.files.len() != 1 {
        anyhow::bail!("--format tokens takes exactly one file");
    }
    let mut outcome = Outcome::Clean;
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    let color = args.color.for_stdout();
    for path in &args.files {
        let bytes = lf_syntax::read_file(path)
            .with_context(|| format!("cannot read `{}`", path.display()))?;
        let parse = lf_syntax::parse_bytes(&bytes);
        if parse.has_errors() {
            outcome = Outcome::Errors;
        }
        let file = SourceFile::new(path.display().to_string(), String::from_utf8_lossy(&bytes));
        match args.format {
            ParseFormat::Human | ParseFormat::Short => {
                let format = if args.format == ParseFormat::Human {
                    render::Format::Human
                } else {
                    render::Format::Short
                };
                let files = [FileDiagnostics {
                    file: &file,
                    diagnostics: &parse.diagnostics,
                }];
                render::write_all(&mut out, format, &files, color)?;
            }
            ParseFormat::Json => {
                let diagnostics: Vec<_> = parse
                    .diagnostics
                    .iter()
                    .map(|d| render::json_diagnostic(&file, d))
                    .collect();
                let object = serde_json::json!({ "file": file.path, "ast": parse.file, "diagnostics": diagnostics });
                serde_json::to_writer(&mut out, &object)?;
                writeln!(out)?;
            }
            ParseFormat::Tokens => {
                let tokens: Vec<_> = parse
                    .tokens
                    .iter()
                    .map(|token| {
                        serde_json::json!({
                            "kind": token.kind.name(),
                            "text": String::from_utf8_lossy(&bytes[token.span.range()]),
                            "start": token.span.start,
                            "end": token.span.end,
                        })
                    })
                    .collect();
                serde_json::to_writer_pretty(&mut out, &tokens)?;
                writeln!(out)?;
            }
        }
    }
    Ok(outcome)
}
