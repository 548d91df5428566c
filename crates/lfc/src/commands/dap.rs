//! `lfc dap`: the Debug Adapter Protocol server on stdin/stdout (lf-dap). Programs are loaded
//! as `lfc run` loads them (the same machine choice, link resolution, world and library path),
//! except that diagnostics go into the failed `launch` response instead of stderr.

use crate::commands::run::{build, choose_machine, is_compiled, lib_path, load_world};
use crate::render;
use crate::source::SourceFile;
use crate::Outcome;
use lf_check::{Analysis, DiskFiles, Options, Workspace};
use lf_dap::{LaunchArgs, Launched, Loader};
use lf_run::load::{CompiledMachines, WorkspaceMachines};
use lf_run::World;
use lf_syntax::Severity;
use std::collections::BTreeSet;
use std::path::PathBuf;
use std::sync::Arc;

#[derive(clap::Args)]
pub struct Args {}

pub fn run(_args: Args) -> anyhow::Result<Outcome> {
    let input = Box::new(std::io::BufReader::new(std::io::stdin()));
    let output = Box::new(std::io::stdout());
    lf_dap::serve(input, output, &LfcLoader)?;
    Ok(Outcome::Clean)
}

struct LfcLoader;

impl Loader for LfcLoader {
    fn load(&self, args: &LaunchArgs) -> Result<Launched, String> {
        load(args).map_err(|e| format!("{e:#}"))
    }
}

fn load(args: &LaunchArgs) -> anyhow::Result<Launched> {
    let world = match &args.world {
        Some(path) => load_world(path)?,
        None => World::default(),
    };
    let parameter = args.parameter_value().map_err(anyhow::Error::msg)?;
    let lib_path = lib_path(&args.lib_path.folders());
    let stubs: BTreeSet<String> = world.stubs.keys().cloned().collect();
    // `stateMachine` names a machine of the workspace (the folder the editor runs in).
    let (path, machine) = match (&args.program, &args.state_machine) {
        (Some(path), machine) => (path.clone(), args.machine.clone().or(machine.clone())),
        (None, Some(machine)) => (
            args.cwd.clone().unwrap_or_else(|| PathBuf::from(".")),
            Some(machine.clone()),
        ),
        (None, None) => anyhow::bail!("launch needs `program` or `stateMachine`"),
    };
    if !path.exists() {
        anyhow::bail!("cannot read `{}`: no such file or folder", path.display());
    }
    let program = if is_compiled(&path) {
        let mut machines = CompiledMachines::open(&path, &lib_path).map_err(anyhow::Error::msg)?;
        machines.stubs = stubs;
        let name = match machine {
            Some(name) => name,
            None => match machines.own.as_slice() {
                [(name, _, _)] => name.clone(),
                own => anyhow::bail!(
                    "`{}` holds several machines ({}); choose one with `machine`",
                    path.display(),
                    own.iter()
                        .map(|(n, _, _)| n.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            },
        };
        build(&name, &machines)?
    } else {
        let analysis = check(&path, &lib_path)?;
        let (bundle, name) = choose_machine(&analysis, &path, machine.as_deref())?;
        let machines = WorkspaceMachines {
            analysis: &analysis,
            bundle,
            stubs,
        };
        build(&name, &machines)?
    };
    Ok(Launched {
        program,
        world,
        parameter,
    })
}

/// Checks the sources as `lfc run` does; errors come back as `file:line:col: …` lines.
fn check(path: &std::path::Path, lib_path: &[PathBuf]) -> anyhow::Result<Analysis> {
    let options = Options {
        read_config_file: true,
        ..Options::from_env(lib_path.to_vec())
    };
    let workspace = Workspace::load(Arc::new(DiskFiles), &[path.to_path_buf()], options)?;
    let mut analysis = Analysis::new(workspace);
    let report = analysis.check();
    let mut errors = Vec::new();
    for document in &report.documents {
        let file = SourceFile::new(
            document.path.display().to_string(),
            document.text.to_string(),
        );
        for diagnostic in &document.diagnostics {
            if diagnostic.severity == Severity::Error {
                render::short(&mut errors, &file, diagnostic)?;
            }
        }
    }
    if !errors.is_empty() {
        anyhow::bail!(
            "the program has errors; fix them to debug it:\n{}",
            String::from_utf8_lossy(&errors).trim_end()
        );
    }
    Ok(analysis)
}
