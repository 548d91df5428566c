//! `lfc bundle BUNDLE_DIR… [-o OUT]`: compiles every `sources/*.lf` of each bundle folder and
//! packs `<bundle>.bundle` (spec §6.3) next to the folder, or to `-o` (a file for one bundle, a
//! folder for several). Identical input gives identical bytes. A bundle with errors is not packed.

use super::compile::{check, write_atomic, Checked};
use crate::{render::ColorChoice, Outcome};
use anyhow::{bail, Context};
use lf_check::FileId;
use lf_model::bundle::BundleContents;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct Args {
    /// Bundle folders (each with manifest.json and sources/).
    #[arg(required = true)]
    bundles: Vec<PathBuf>,
    /// Output file (one bundle) or folder (several bundles).
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Refuse to pack when there are warnings too.
    #[arg(long)]
    deny_warnings: bool,
    /// Library folders searched for linked state machines (also `LFC_LIB_PATH`).
    #[arg(long = "lib-path", value_name = "DIR")]
    lib_path: Vec<PathBuf>,
    #[arg(long, value_enum, default_value = "auto")]
    color: ColorChoice,
}

pub fn run(args: Args) -> anyhow::Result<Outcome> {
    let color = args.color.enabled(std::io::stderr().is_terminal());
    for dir in &args.bundles {
        if !dir.is_dir() {
            bail!("`{}` is not a bundle folder", dir.display());
        }
    }
    // All bundles are checked together, so that links between them resolve.
    let Some(checked) = check(&args.bundles, &args.lib_path, args.deny_warnings, color)? else {
        eprintln!("lfc: nothing written: a bundle has errors");
        return Ok(Outcome::Errors);
    };
    let mut packed = Vec::new();
    let mut failed = false;
    for dir in &args.bundles {
        match pack(&checked, dir, color)? {
            Some((name, bytes)) => packed.push((dir, name, bytes)),
            None => failed = true,
        }
    }
    if failed {
        eprintln!("lfc: nothing written: a bundle has errors");
        return Ok(Outcome::Errors);
    }
    if let (Some(out), true) = (&args.output, packed.len() > 1) {
        std::fs::create_dir_all(out)
            .with_context(|| format!("cannot create `{}`", out.display()))?;
    }
    for (dir, name, bytes) in &packed {
        let target = match &args.output {
            Some(out) if packed.len() == 1 => out.clone(),
            Some(out) => out.join(format!("{name}.bundle")),
            None => bundle_parent(dir)?.join(format!("{name}.bundle")),
        };
        write_atomic(&target, bytes)?;
        eprintln!("wrote {}", target.display());
    }
    Ok(Outcome::Clean)
}

/// The folder holding a bundle folder.
fn bundle_parent(dir: &Path) -> anyhow::Result<PathBuf> {
    let absolute = std::fs::canonicalize(dir)
        .with_context(|| format!("cannot find bundle folder `{}`", dir.display()))?;
    Ok(absolute
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("/")))
}

/// Compiles one bundle folder into `.bundle` bytes; `None` when it has errors (printed).
pub(crate) fn pack(
    checked: &Checked,
    dir: &Path,
    color: bool,
) -> anyhow::Result<Option<(String, Vec<u8>)>> {
    let absolute = std::fs::canonicalize(dir)
        .with_context(|| format!("cannot find bundle folder `{}`", dir.display()))?;
    if !absolute.is_dir() {
        bail!("`{}` is not a bundle folder", dir.display());
    }
    let name = absolute
        .file_name()
        .and_then(|n| n.to_str())
        .with_context(|| format!("`{}` has no usable folder name", dir.display()))?
        .to_string();
    let manifest_path = dir.join("manifest.json");
    let Ok(manifest_bytes) = std::fs::read(&manifest_path) else {
        eprintln!("error[LF5001]: bundle `{name}` has no manifest.json");
        return Ok(None);
    };
    let manifest = match lf_model::manifest::compile(&manifest_bytes, &name) {
        Ok(manifest) => manifest,
        Err(error) => {
            eprintln!("error: {}: {error}", manifest_path.display());
            return Ok(None);
        }
    };

    let workspace = checked.analysis.workspace();
    let files: Vec<FileId> = workspace
        .bundles()
        .filter(|(_, bundle)| std::fs::canonicalize(&bundle.dir).ok().as_ref() == Some(&absolute))
        .flat_map(|(_, bundle)| bundle.files.iter().copied())
        .collect();
    let mut ok = true;
    let mut state_machines = Vec::new();
    for id in files {
        let Some(file) = workspace.file(id) else {
            continue;
        };
        // Only `sources/*.lf` compile (§6.1); the checker warns about the rest (LF5013).
        let in_sources = file
            .path
            .parent()
            .and_then(|p| std::fs::canonicalize(p).ok())
            .is_some_and(|p| p == absolute.join("sources"));
        if !in_sources {
            continue;
        }
        match checked.compile(id, color)? {
            Some(compiled) => state_machines.push((compiled.root, compiled.json.into_bytes())),
            None => ok = false,
        }
    }
    if !ok {
        return Ok(None);
    }
    let resources = lf_model::folder::resources(&dir.join("resources"))
        .with_context(|| format!("cannot read `{}`", dir.join("resources").display()))?;
    let contents = BundleContents {
        manifest,
        state_machines,
        resources,
    };
    let bytes = lf_model::bundle::write(&contents)
        .with_context(|| format!("cannot pack bundle `{name}`"))?;
    Ok(Some((name, bytes)))
}
