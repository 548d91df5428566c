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
    // LSP: exit code 0 after `shutdown` + `exit`, 1 when `exit` came without `shutdown`.
    if lf_lsp::serve_stdio()? {
        Ok(Outcome::Clean)
    } else {
        Ok(Outcome::Errors)
    }
}
