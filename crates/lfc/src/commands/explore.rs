//! `lfc explore PATH [--machine NAME] [--param JSON|@FILE] [--world FILE] [--test FILE[:NAME]]
//! [--lib-path DIR] [--max-time S] [--depth N] [--budget SECONDS] [--jobs N]
//! [--format human|json] [--write-tests DIR]`: searches every world the given world allows
//! (lf-run's `explore`) and reports hangs, run-time errors and error ports without a cause.
//! Exit 0 clean, 1 violations (or checks that refuse the search), 3 budget spent before the
//! search finished with nothing found, 2 usage and I/O.

use crate::commands::run::{self, RunFormat};
use crate::Outcome;
use anyhow::{bail, Context};
use lf_run::explore::{self, tests::Origin, Config, Setup};
use lf_run::testing;
use lf_run::{Value, World};
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Duration;

#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    target: run::MachineArgs,
    /// Start from a test's machine, parameter and world instead (NAME: needed when the file
    /// holds several tests).
    #[arg(long, value_name = "FILE[:NAME]", conflicts_with_all = ["machine", "param", "world"])]
    test: Option<String>,
    /// Virtual seconds without a root port after which a run is a hang.
    #[arg(long, value_name = "SECONDS", default_value_t = 60.0)]
    max_time: f64,
    /// Choice points along one run beyond which only the world's own behaviour is taken.
    #[arg(long, value_name = "N", default_value_t = 30)]
    depth: usize,
    /// Wall-clock seconds the search may take.
    #[arg(long, value_name = "SECONDS", default_value_t = 60.0)]
    budget: f64,
    /// Threads (the results do not depend on it).
    #[arg(long, value_name = "N", default_value_t = 1)]
    jobs: usize,
    #[arg(long, value_enum, default_value = "human")]
    format: RunFormat,
    /// Write each violation as a `[[test]]` file into DIR (for `lfc test` and the debugger).
    #[arg(long = "write-tests", value_name = "DIR")]
    write_tests: Option<PathBuf>,
}

/// Where the search starts: a machine, its parameter and its world.
struct Start {
    machine: Option<String>,
    parameter: Value,
    world: World,
    world_file: Option<PathBuf>,
}

fn start(args: &Args) -> anyhow::Result<Start> {
    let Some(spec) = &args.test else {
        let world = match &args.target.world {
            Some(path) => run::load_world(path)?,
            None => World::default(),
        };
        return Ok(Start {
            machine: args.target.machine.clone(),
            parameter: run::parse_parameter(args.target.param.as_deref())?,
            world,
            world_file: args.target.world.clone(),
        });
    };
    let (file, name) = match spec.rsplit_once(':') {
        Some((file, name)) if !Path::new(spec).exists() => (PathBuf::from(file), Some(name)),
        _ => (PathBuf::from(spec), None),
    };
    let text = std::fs::read_to_string(&file)
        .with_context(|| format!("cannot read `{}`", file.display()))?;
    let cases = testing::parse_file(&file, &text).map_err(|e| anyhow::anyhow!("{e}"))?;
    let case = match name {
        Some(name) => cases
            .into_iter()
            .find(|c| c.name == name)
            .with_context(|| format!("`{}` has no test named `{name}`", file.display()))?,
        None => match <[_; 1]>::try_from(cases) {
            Ok([case]) => case,
            Err(cases) => bail!(
                "`{}` holds {} tests; name one: --test {}:NAME",
                file.display(),
                cases.len(),
                file.display()
            ),
        },
    };
    Ok(Start {
        machine: Some(case.machine),
        parameter: case.parameter,
        world: case.world,
        world_file: None,
    })
}

pub fn run(args: Args) -> anyhow::Result<Outcome> {
    let color_err = std::io::stderr().is_terminal();
    if !args.budget.is_finite() || args.budget < 0.0 {
        bail!(
            "--budget must be a number of seconds ≥ 0, not {}",
            args.budget
        );
    }
    let max_time_ms = run::seconds_to_ms(args.max_time, "--max-time")?;
    let start = start(&args)?;
    let lib_path = args.target.lib_path.resolved();
    let world = start.world;
    let built = run::with_machines(
        &args.target.path,
        start.machine.as_deref(),
        &world,
        &lib_path,
        color_err,
        &mut |name, machines| {
            Ok((
                name.to_string(),
                run::build(name, machines)?,
                explore::stub_interfaces(machines, &world),
            ))
        },
    )?;
    let Some((machine, program, interfaces)) = built else {
        return Ok(Outcome::Errors);
    };
    let setup = Setup::new(
        Arc::new(program),
        Arc::new(world.clone()),
        start.parameter.clone(),
        interfaces,
        max_time_ms,
    );
    let config = Config {
        depth: args.depth,
        budget: Duration::from_secs_f64(args.budget),
        jobs: args.jobs.max(1),
        ..Config::default()
    };
    let report = explore::explore(&setup, &config).map_err(|e| anyhow::anyhow!("{e}"))?;
    // The tests are written first, so that each JSON `violation` can name its own.
    let written = match &args.write_tests {
        Some(dir) => {
            let origin = Origin {
                machine: &machine,
                parameter: &start.parameter,
                world: start.world_file.as_deref(),
                max_time_ms,
            };
            explore::tests::write(&report, &origin, dir)
                .with_context(|| format!("cannot write the tests into `{}`", dir.display()))?
        }
        None => Vec::new(),
    };
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    match args.format {
        RunFormat::Human => {
            write!(out, "{}", explore::report::human(&report))?;
            for path in &written {
                writeln!(out, "wrote {}", path.display())?;
            }
        }
        RunFormat::Json => {
            for line in with_test_files(explore::report::json_lines(&report), &written) {
                writeln!(out, "{line}")?;
            }
        }
    }
    out.flush()?;
    Ok(match report.exit_code() {
        0 => Outcome::Clean,
        1 => Outcome::Errors,
        code => Outcome::Code(code as u8),
    })
}

/// `"test_file"` in each `violation` object: the file `--write-tests` wrote for it (one per
/// violation, in the same order), so that editors need not rebuild the file names.
fn with_test_files(
    mut lines: Vec<serde_json::Value>,
    written: &[PathBuf],
) -> Vec<serde_json::Value> {
    let violations = lines
        .iter_mut()
        .filter(|line| line["kind"] == "violation")
        .filter_map(|line| line.as_object_mut());
    for (object, path) in violations.zip(written) {
        object.insert("test_file".into(), path.display().to_string().into());
    }
    lines
}
