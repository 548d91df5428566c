//! `lfc demo [WORKSPACE]`: the whole loop without a robot. Checks and builds every bundle of a
//! workspace (default `examples`), starts a throwaway local core on a free loopback port, pushes
//! the bundles in dependency order and lists what the core installed.

use crate::args::{Color, LibPath};
use crate::Outcome;
use anyhow::{bail, Context};
use lf_upload::{CoreClient, HttpCore, HttpCoreOptions, NoProgress};
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct Args {
    /// A folder of bundle folders.
    #[arg(default_value = "examples", value_name = "WORKSPACE")]
    workspace: PathBuf,
    #[command(flatten)]
    lib_path: LibPath,
    #[command(flatten)]
    color: Color,
}

pub fn run(args: Args) -> anyhow::Result<Outcome> {
    let color = args.color.for_stderr();
    let folders = bundle_folders(&args.workspace)?;
    eprintln!(
        "checking and building {} bundles in {}",
        folders.len(),
        args.workspace.display()
    );
    let Some(bundles) = super::push::bundles(&folders, &args.lib_path, color)? else {
        eprintln!("lfc: nothing pushed: a bundle has errors");
        return Ok(Outcome::Errors);
    };

    let data = std::env::temp_dir().join(format!("lfc-demo-core-{}", std::process::id()));
    let listen = "127.0.0.1:0".parse().context("loopback address")?;
    let config = lf_core::CoreConfig::new(listen, data.clone(), lf_core::Auth::Disabled);
    let core = lf_core::Background::start(config).context("starting the local core")?;
    eprintln!(
        "started a local core at {} (store in {})",
        core.url(),
        data.display()
    );
    let result = push_and_list(core.url(), &bundles);
    drop(core);
    let _ = std::fs::remove_dir_all(&data);
    result?;
    eprintln!(
        "done: the core stopped and its store was removed; `lfc core serve` runs one that stays"
    );
    Ok(Outcome::Clean)
}

fn push_and_list(url: &str, bundles: &[(String, Vec<u8>)]) -> anyhow::Result<()> {
    let client = HttpCore::new(url, HttpCoreOptions::default())?;
    for (name, bytes) in bundles {
        let receipt = client
            .push(name, bytes, &NoProgress)
            .with_context(|| format!("pushing `{name}`"))?;
        eprintln!(
            "pushed {} {} ({} bytes)",
            receipt.bundle.name,
            receipt.bundle.version,
            bytes.len()
        );
    }
    println!("installed on the core:");
    for bundle in client.list()? {
        println!(
            "  {} {}  state machines: {}  dependencies: {}",
            bundle.name,
            bundle.version,
            bundle.statemachines.join(", "),
            if bundle.dependencies.is_empty() {
                "none".to_owned()
            } else {
                bundle.dependencies.join(", ")
            }
        );
    }
    Ok(())
}

/// The workspace's bundle folders, each after the bundles it depends on (the core refuses a
/// bundle whose dependencies are not installed yet).
fn bundle_folders(workspace: &Path) -> anyhow::Result<Vec<PathBuf>> {
    let entries = std::fs::read_dir(workspace)
        .with_context(|| format!("cannot read `{}`", workspace.display()))?;
    let mut bundles: Vec<(String, PathBuf, Vec<String>)> = Vec::new();
    for entry in entries {
        let path = entry?.path();
        let manifest = path.join("manifest.json");
        if !manifest.is_file() {
            continue;
        }
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let text = std::fs::read_to_string(&manifest)
            .with_context(|| format!("cannot read `{}`", manifest.display()))?;
        // Malformed manifests are reported by the checker with positions; here they only order.
        let dependencies = serde_json::from_str::<serde_json::Value>(&text)
            .ok()
            .and_then(|value| value.get("dependencies").cloned())
            .and_then(|deps| serde_json::from_value::<Vec<String>>(deps).ok())
            .unwrap_or_default();
        bundles.push((name, path, dependencies));
    }
    if bundles.is_empty() {
        bail!(
            "`{}` holds no bundle folders (folders with a manifest.json)",
            workspace.display()
        );
    }
    bundles.sort();
    let mut ordered: Vec<PathBuf> = Vec::new();
    let mut placed: Vec<String> = Vec::new();
    while !bundles.is_empty() {
        let ready = bundles.iter().position(|(_, _, deps)| {
            deps.iter()
                .all(|d| placed.contains(d) || !bundles.iter().any(|(n, _, _)| n == d))
        });
        // A dependency cycle: keep name order for the rest and let the core say what is wrong.
        let index = ready.unwrap_or(0);
        let (name, path, _) = bundles.remove(index);
        placed.push(name);
        ordered.push(path);
    }
    Ok(ordered)
}
