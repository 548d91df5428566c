//! `lf-gen machine [--clean] NAME BYTES SEED [OUT]` writes one generated source (to stdout
//! without OUT); `lf-gen workspace [--clean] DIR BUNDLES FILES BYTES SEED` writes a workspace of
//! bundles. `--clean` output checks without diagnostics (see `lf_gen::clean_state_machine`).

use std::process::ExitCode;

const USAGE: &str = "usage:\n  lf-gen machine [--clean] NAME BYTES SEED [OUT]\n  lf-gen workspace [--clean] DIR BUNDLES FILES BYTES_PER_FILE SEED";

fn number(text: &str, what: &str) -> Result<u64, String> {
    text.parse()
        .map_err(|_| format!("{what} must be a whole number, got `{text}`"))
}

fn run(args: &[String]) -> Result<(), String> {
    // `--clean` right after the command selects the semantically clean generators.
    let clean = args.get(1).is_some_and(|a| a == "--clean");
    let args: Vec<String> = if clean {
        args.iter()
            .enumerate()
            .filter(|(i, _)| *i != 1)
            .map(|(_, a)| a.clone())
            .collect()
    } else {
        args.to_vec()
    };
    match args.as_slice() {
        [cmd, name, bytes, seed, rest @ ..] if cmd == "machine" && rest.len() <= 1 => {
            let generate = if clean {
                lf_gen::clean_state_machine
            } else {
                lf_gen::state_machine
            };
            let text = generate(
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
        [cmd, dir, bundles, files, bytes, seed] if cmd == "workspace" => (if clean {
            lf_gen::clean_workspace
        } else {
            lf_gen::workspace
        })(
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
