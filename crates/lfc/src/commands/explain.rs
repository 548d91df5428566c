//! `lfc explain CODE`: the code table entry for one diagnostic, or all of them.

use crate::Outcome;
use anyhow::bail;
use lf_syntax::Code;

#[derive(clap::Args)]
pub struct Args {
    /// A code such as LF1006; without one, every code is listed.
    code: Option<String>,
}

pub fn run(args: Args) -> anyhow::Result<Outcome> {
    match args.code {
        Some(text) => {
            let Some(code) = Code::parse(&text) else {
                bail!("`{text}` is not a diagnostic code (they look like LF1006; `lfc explain` lists them)");
            };
            println!("{code} ({}): {}", code.default_severity(), code.template());
            println!("\nexample: {}", code.example());
        }
        None => {
            for &code in Code::ALL {
                println!(
                    "{code}  {:<7}  {}",
                    code.default_severity().as_str(),
                    code.template()
                );
            }
        }
    }
    Ok(Outcome::Clean)
}
