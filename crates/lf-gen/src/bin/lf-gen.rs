//! `lf-gen machine NAME BYTES SEED [OUT]` writes one generated source (to stdout without OUT);
//! `lf-gen workspace DIR BUNDLES FILES BYTES SEED` writes a workspace of bundles.

use std::process::ExitCode;

const USAGE: &str = "usage:\n  lf-gen machine NAME BYTES SEED [OUT]\n  lf-gen workspace DIR BUNDLES FILES BYTES_PER_FILE SEED";

fn number(text: &str, what: &str) -> Result<u64, String> {
    text.parse()
        .map_err(|_| format!("{what} must be a whole number, got `{text}`"))
}

fn run(args: &[String]) -> Result<(), String> {
    match args {
        [cmd, name, bytes, seed, rest @ ..] if cmd == "machine" && rest.len() <= 1 => {
            let text = lf_gen::state_machine(
                name,
                number(bytes, "BYTES")? as usize,
                number(seed, "SEED")?,
            );
            match rest.first() {
                Some(out) => std::fs::write(out, text).map_err(|e| format!("{out}: {e}")),
                None => {
                    print!("{text}");
                    Ok(())
                }
            }
        }
        [cmd, dir, bundles, files, bytes, seed] if cmd == "workspace" => lf_gen::workspace(
            std::path::Path::new(dir),
            number(bundles, "BUNDLES")? as usize,
            number(files, "FILES")? as usize,
            number(bytes, "BYTES_PER_FILE")? as usize,
            number(seed, "SEED")?,
        )
        .map_err(|e| format!("{dir}: {e}")),
        _ => Err(USAGE.to_string()),
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("lf-gen: {message}");
            ExitCode::from(2)
        }
    }
}
