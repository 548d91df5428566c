//! `lfc dap`: the Debug Adapter Protocol server on stdin/stdout (lf-dap). Programs are loaded
//! as `lfc run` loads them (the same machine choice, link resolution, world and library path),
//! except that diagnostics go into the failed `launch` response instead of stderr.

use crate::args::LibPath;
use crate::commands::run::{build, choose_machine, is_compiled, load_world};
use crate::render;
use crate::source::SourceFile;
use crate::Outcome;
use anyhow::Context;
use lf_check::{Analysis, DiskFiles, Options, Workspace};
use lf_dap::{LaunchArgs, Launched, Loader};
use lf_run::load::{CompiledMachines, WorkspaceMachines};
use lf_run::testing;
use lf_run::World;
use lf_syntax::Severity;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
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
    if let Some(test) = &args.test {
        return load_test(args, test);
    }
    let world = match &args.world {
        Some(path) => load_world(path)?,
        None => World::default(),
    };
    let parameter = args.parameter_value().map_err(anyhow::Error::msg)?;
    let lib_path = LibPath {
        dirs: args.lib_path.folders(),
    }
    .resolved();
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
        max_time_ms: None,
    })
}

/// `test`: one case of an `lfc test` file (lf-run's reader), its machine built from the bundle
/// whose `tests/` folder holds the file (or from `program`), exactly as `lfc test` builds it.
fn load_test(args: &LaunchArgs, file: &Path) -> anyhow::Result<Launched> {
    let text = std::fs::read_to_string(file)
        .with_context(|| format!("cannot read the test file `{}`", file.display()))?;
    let cases = testing::parse_file(file, &text).map_err(|e| anyhow::anyhow!("{e}"))?;
    let case = testing::pick(cases, args.test_name.as_deref()).map_err(|names| {
        let names = names
            .iter()
            .map(|n| format!("`{n}`"))
            .collect::<Vec<_>>()
            .join(", ");
        match &args.test_name {
            _ if names.is_empty() => anyhow::anyhow!("`{}` holds no [[test]]", file.display()),
            Some(name) => anyhow::anyhow!(
                "`{}` has no test named `{name}`; its tests: {names}",
                file.display()
            ),
            None => anyhow::anyhow!(
                "`{}` holds several tests; choose one with `testName`: {names}",
                file.display()
            ),
        }
    })?;
    let sources = match &args.program {
        Some(program) => program.clone(),
        None => bundle_of(file).ok_or_else(|| {
            anyhow::anyhow!(
                "`{}` is not in a bundle's `tests/` folder; name the sources with `program`",
                file.display()
            )
        })?,
    };
    let lib_path = LibPath {
        dirs: args.lib_path.folders(),
    }
    .resolved();
    let analysis = check(&sources, &lib_path)?;
    let (bundle, _) = choose_machine(&analysis, &sources, Some(&case.machine))?;
    let machines = WorkspaceMachines {
        analysis: &analysis,
        bundle,
        stubs: case.world.stubs.keys().cloned().collect(),
    };
    let program = build(&case.machine, &machines)
        .with_context(|| format!("test `{}` of `{}`", case.name, file.display()))?;
    Ok(Launched {
        program,
        world: case.world,
        parameter: case.parameter,
        max_time_ms: Some(case.max_time_ms),
    })
}

/// The bundle folder above the `tests/` folder a test file is in.
fn bundle_of(file: &Path) -> Option<PathBuf> {
    let file = std::fs::canonicalize(file).ok()?;
    file.ancestors()
        .find(|dir| dir.file_name().is_some_and(|n| n == "tests"))
        .and_then(Path::parent)
        .map(Path::to_path_buf)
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
