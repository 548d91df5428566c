//! `lfc bundle BUNDLE_DIR… [-o OUT]`: compiles every `sources/*.lf` of each bundle folder and
//! packs `<bundle>.bundle` (spec §6.3) next to the folder, or to `-o` (a file for one bundle, a
//! folder for several). Identical input gives identical bytes. A bundle with errors is not packed.

use super::compile::{print_diagnostics, write_atomic};
use crate::args::{Color, DenyWarnings, LibPath};
use crate::{source::SourceFile, Outcome};
use anyhow::Context;
use lf_check::bundle::Packed;
use lf_check::Options;
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct Args {
    /// Bundle folders (each with manifest.json and sources/).
    #[arg(required = true)]
    bundles: Vec<PathBuf>,
    /// Output file (one bundle) or folder (several bundles).
    #[arg(short, long)]
    output: Option<PathBuf>,
    #[command(flatten)]
    warnings: DenyWarnings,
    #[command(flatten)]
    lib_path: LibPath,
    #[command(flatten)]
    color: Color,
}

pub fn run(args: Args) -> anyhow::Result<Outcome> {
    let color = args.color.for_stderr();
    let Some(packed) = build(
        &args.bundles,
        &args.lib_path,
        args.warnings.deny_warnings,
        color,
    )?
    else {
        eprintln!("lfc: nothing written: a bundle has errors");
        return Ok(Outcome::Errors);
    };
    if let (Some(out), true) = (&args.output, packed.len() > 1) {
        std::fs::create_dir_all(out)
            .with_context(|| format!("cannot create `{}`", out.display()))?;
    }
    for bundle in &packed {
        let target = match &args.output {
            Some(out) if packed.len() == 1 => out.clone(),
            Some(out) => out.join(format!("{}.bundle", bundle.name)),
            None => bundle_parent(&bundle.dir)?.join(format!("{}.bundle", bundle.name)),
        };
        write_atomic(&target, &bundle.bytes)?;
        eprintln!("wrote {}", target.display());
    }
    Ok(Outcome::Clean)
}

/// Checks the bundle folders together and packs each (lf-check's `bundle::build`), printing
/// every diagnostic through the one renderer; `None` when a diagnostic blocks packing.
pub(crate) fn build(
    dirs: &[PathBuf],
    lib_path: &[PathBuf],
    deny_warnings: bool,
    color: bool,
) -> anyhow::Result<Option<Vec<Packed>>> {
    let options = Options {
        read_config_file: true,
        ..Options::from_env(lib_path.to_vec())
    };
    let build = lf_check::bundle::build(dirs, options, deny_warnings)?;
    for document in &build.documents {
        let file = SourceFile::new(
            document.path.display().to_string(),
            document.text.to_string(),
        );
        print_diagnostics(&file, &document.diagnostics, color)?;
    }
    Ok((!build.bundles.is_empty()).then_some(build.bundles))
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
