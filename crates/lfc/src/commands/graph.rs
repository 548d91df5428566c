//! `lfc graph FILE [--state PATH] [--format mermaid|dot]`: the state-machine diagram that the
//! language server's `lfc/stateMachineDiagram` request returns, on stdout.

use crate::{
    render::{self, FileDiagnostics},
    source::SourceFile,
    Outcome,
};
use anyhow::Context;
use lf_ide::diagram::{self, Format};
use std::{io::Write, path::PathBuf};

#[derive(Clone, Copy, PartialEq, Eq, Debug, clap::ValueEnum)]
pub enum GraphFormat {
    /// Mermaid `stateDiagram-v2`.
    Mermaid,
    /// Graphviz DOT.
    Dot,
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
}

pub fn run(args: Args) -> anyhow::Result<Outcome> {
    let bytes = lf_syntax::read_file(&args.file)
        .with_context(|| format!("cannot read `{}`", args.file.display()))?;
    let parse = lf_syntax::parse_bytes(&bytes);
    let format = match args.format {
        GraphFormat::Mermaid => Format::Mermaid,
        GraphFormat::Dot => Format::Dot,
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
    let text = diagram::render(&parse.file, args.state.as_deref(), format)
        .with_context(|| format!("cannot draw `{}`", args.file.display()))?;
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    out.write_all(text.as_bytes())?;
    Ok(outcome)
}
