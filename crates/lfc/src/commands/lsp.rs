//! `lfc lsp`: the language server on stdin/stdout (all of it lives in lf-lsp).

use crate::Outcome;

#[derive(clap::Args)]
pub struct Args {
    /// Accepted for editors that pass it; stdio is the only transport.
    #[arg(long)]
    stdio: bool,
}

pub fn run(args: Args) -> anyhow::Result<Outcome> {
    let _ = args.stdio;
    lf_lsp::serve_stdio()?;
    Ok(Outcome::Clean)
}
