//! `lfc decompile FILE.json|FILE.bundle [-o DIR]`: compiled state machines back to `.lf` source.
//! A `.json` prints its source (or writes `DIR/<Root>.lf`); a `.bundle` becomes a source bundle
//! folder (`manifest.json`, `sources/`, `resources/`), by default named like the bundle next to
//! the file. Hostile or broken archives are rejected before anything is written.

use super::compile::write_atomic;
use crate::Outcome;
use anyhow::{bail, Context};
use lf_model::bundle::Limits;
use std::io::Write;
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct Args {
    /// A compiled `statemachines/<Root>.json` or a `.bundle`.
    file: PathBuf,
    /// Output folder: for a `.json`, where `<Root>.lf` goes; for a `.bundle`, the bundle folder.
    #[arg(short, long)]
    output: Option<PathBuf>,
}

pub fn run(args: Args) -> anyhow::Result<Outcome> {
    let bytes = std::fs::read(&args.file)
        .with_context(|| format!("cannot read `{}`", args.file.display()))?;
    let is_bundle = args.file.extension().is_some_and(|e| e == "bundle")
        || (bytes.len() >= 512 && &bytes[257..262] == b"ustar");
    if is_bundle {
        bundle(&args, &bytes)
    } else {
        json(&args, &bytes)
    }
}

fn json(args: &Args, bytes: &[u8]) -> anyhow::Result<Outcome> {
    let name = args
        .file
        .file_stem()
        .and_then(|s| s.to_str())
        .context("the file name gives no state machine name")?;
    let root = lf_model::from_json(bytes)
        .with_context(|| format!("`{}` is not a compiled state machine", args.file.display()))?;
    let source = lf_model::decompile(&root, name)
        .with_context(|| format!("cannot decompile `{}`", args.file.display()))?;
    match &args.output {
        Some(dir) => {
            std::fs::create_dir_all(dir)
                .with_context(|| format!("cannot create `{}`", dir.display()))?;
            let path = dir.join(format!("{name}.lf"));
            write_atomic(&path, source.as_bytes())?;
            eprintln!("wrote {}", path.display());
        }
        None => {
            let stdout = std::io::stdout();
            let mut out = stdout.lock();
            out.write_all(source.as_bytes())?;
            out.flush()?;
        }
    }
    Ok(Outcome::Clean)
}

fn bundle(args: &Args, bytes: &[u8]) -> anyhow::Result<Outcome> {
    let contents = lf_model::bundle::read(bytes, &Limits::default())
        .with_context(|| format!("`{}` is not a usable .bundle", args.file.display()))?;
    let source = lf_model::folder::decompile_bundle(&contents)
        .with_context(|| format!("cannot decompile `{}`", args.file.display()))?;
    let out = match &args.output {
        Some(dir) => dir.clone(),
        None => default_folder(&args.file, contents.name())?,
    };
    lf_model::folder::write_source_bundle(&out, &source)?;
    eprintln!("wrote {}", out.display());
    Ok(Outcome::Clean)
}

/// `<folder of the file>/<bundle name>`, the name from the manifest or else the file stem.
fn default_folder(file: &Path, name: Option<&str>) -> anyhow::Result<PathBuf> {
    let stem = file.file_stem().and_then(|s| s.to_str());
    let name = name
        .filter(|n| is_folder_name(n))
        .or(stem.filter(|n| is_folder_name(n)));
    let Some(name) = name else {
        bail!("no usable bundle name; give an output folder with -o");
    };
    let parent = match file.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent.to_path_buf(),
        _ => PathBuf::from("."),
    };
    Ok(parent.join(name))
}

fn is_folder_name(name: &str) -> bool {
    !name.is_empty() && name != "." && name != ".." && !name.contains(['/', '\\', '\0'])
}
