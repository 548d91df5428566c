//! `lfc bundles list|pull|remove`: what is installed on a core.

use crate::commands::push::{CoreArgs, Transport};
use crate::Outcome;
use anyhow::Context;
use lf_upload::CoreClient;
use std::io::Write;
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    command: BundlesCommand,
}

#[derive(clap::Subcommand)]
enum BundlesCommand {
    /// List the installed bundles.
    List {
        /// Output format.
        #[arg(long, value_enum, default_value_t = ListFormat::Human)]
        format: ListFormat,
        #[command(flatten)]
        core: CoreArgs,
    },
    /// Download an installed bundle.
    Pull {
        name: String,
        /// Where to write it [default: ./<NAME>.bundle]; `-` for stdout.
        #[arg(short, long, value_name = "FILE")]
        output: Option<PathBuf>,
        #[command(flatten)]
        core: CoreArgs,
    },
    /// Remove an installed bundle.
    Remove {
        name: String,
        /// Remove it even when other bundles depend on it.
        #[arg(long)]
        force: bool,
        #[command(flatten)]
        core: CoreArgs,
    },
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum ListFormat {
    Human,
    Json,
}

pub fn run(args: Args) -> anyhow::Result<Outcome> {
    match args.command {
        BundlesCommand::List { format, core } => list(format, &core),
        BundlesCommand::Pull { name, output, core } => pull(&name, output, &core),
        BundlesCommand::Remove { name, force, core } => remove(&name, force, &core),
    }
}

fn list(format: ListFormat, args: &CoreArgs) -> anyhow::Result<Outcome> {
    let core = match args.transport()? {
        Transport::Core(core) => core,
        Transport::Ride(ride) => {
            // ride's listing is shown as ride printed it; lfc does not know its format.
            if matches!(format, ListFormat::Json) {
                anyhow::bail!(
                    "`--format json` is not available with --via ride (ride prints its own text)"
                );
            }
            let text = ride
                .list_text()
                .with_context(|| format!("listing the bundles of {}", ride.describe()))?;
            std::io::stdout().lock().write_all(text.as_bytes())?;
            return Ok(Outcome::Clean);
        }
    };
    let bundles = core
        .list()
        .with_context(|| format!("listing the bundles of {}", core.describe()))?;
    let mut stdout = std::io::stdout().lock();
    match format {
        ListFormat::Json => {
            writeln!(stdout, "{}", serde_json::to_string_pretty(&bundles)?)?;
        }
        ListFormat::Human if bundles.is_empty() => {
            eprintln!("no bundles installed on {}", core.describe());
        }
        ListFormat::Human => {
            let rows: Vec<[String; 5]> = bundles
                .iter()
                .map(|bundle| {
                    [
                        bundle.name.clone(),
                        bundle.version.clone(),
                        bundle.installed_at.clone(),
                        bundle.statemachines.join(", "),
                        bundle.dependencies.join(", "),
                    ]
                })
                .collect();
            let header = [
                "NAME",
                "VERSION",
                "INSTALLED",
                "STATE MACHINES",
                "DEPENDENCIES",
            ];
            let mut widths = header.map(str::len);
            for row in &rows {
                for (width, cell) in widths.iter_mut().zip(row) {
                    *width = (*width).max(cell.chars().count());
                }
            }
            let line = |cells: [&str; 5]| {
                let mut text = String::new();
                for (index, cell) in cells.iter().enumerate() {
                    if index + 1 == cells.len() {
                        text.push_str(cell);
                    } else {
                        text.push_str(&format!("{cell:<width$}  ", width = widths[index]));
                    }
                }
                text.trim_end().to_owned()
            };
            writeln!(stdout, "{}", line(header))?;
            for row in &rows {
                writeln!(stdout, "{}", line(row.each_ref().map(String::as_str)))?;
            }
        }
    }
    Ok(Outcome::Clean)
}

fn pull(name: &str, output: Option<PathBuf>, args: &CoreArgs) -> anyhow::Result<Outcome> {
    let transport = args.transport()?;
    let core = transport.client();
    let bytes = core
        .pull(name)
        .with_context(|| format!("pulling `{name}` from {}", core.describe()))?;
    // Check what came back before writing it anywhere.
    lf_model::bundle::read(&bytes, &super::push::client_limits()).with_context(|| {
        format!(
            "malformed answer from {}: the bytes of `{name}` are not a valid .bundle",
            core.describe()
        )
    })?;
    let output = output.unwrap_or_else(|| PathBuf::from(format!("{name}.bundle")));
    if output == Path::new("-") {
        std::io::stdout().lock().write_all(&bytes)?;
        return Ok(Outcome::Clean);
    }
    write_atomically(&output, &bytes)
        .with_context(|| format!("cannot write {}", output.display()))?;
    eprintln!(
        "pulled {name} ({} bytes) to {}",
        bytes.len(),
        output.display()
    );
    Ok(Outcome::Clean)
}

/// Write beside the target and rename, so an interrupted pull leaves no half file.
fn write_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let file_name = path
        .file_name()
        .map(|name| name.to_string_lossy().into_owned())
        .unwrap_or_else(|| "bundle".into());
    let temporary = path.with_file_name(format!(".{file_name}.{}.part", std::process::id()));
    let result = (|| {
        let mut file = std::fs::File::create(&temporary)?;
        file.write_all(bytes)?;
        file.sync_all()?;
        std::fs::rename(&temporary, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&temporary);
    }
    result
}

fn remove(name: &str, force: bool, args: &CoreArgs) -> anyhow::Result<Outcome> {
    let transport = args.transport()?;
    let core = transport.client();
    let receipt = core
        .remove(name, force)
        .with_context(|| format!("removing `{name}` from {}", core.describe()))?;
    if matches!(transport, Transport::Ride(_)) {
        eprintln!("removed {name} from {}", core.describe());
        return Ok(Outcome::Clean);
    }
    eprintln!(
        "removed {} {} from {}",
        receipt.removed.name,
        receipt.removed.version,
        core.describe()
    );
    if !receipt.dependants.is_empty() {
        eprintln!(
            "warning: {} still depend(s) on it",
            receipt.dependants.join(", ")
        );
    }
    Ok(Outcome::Clean)
}
