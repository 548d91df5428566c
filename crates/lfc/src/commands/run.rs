//! `lfc run FILE.lf|FILE.json|BUNDLE [--machine NAME] [--param JSON|@FILE] [--world FILE]
//! [--lib-path DIR] [--max-time SECONDS] [--max-wall-time SECONDS] [--format human|json] [--quiet]`: runs a machine on
//! lf-run's virtual clock and prints its trace. Exit 0 through a root port, 1 on a run-time
//! error (or when checks refuse the run), 3 when `--max-time` passes, 2 for usage and I/O.

use crate::args::{Color, LibPath};
use crate::commands::compile;
use crate::render;
use crate::Outcome;
use anyhow::{bail, Context};
use lf_check::{Analysis, BundleId};
use lf_run::load::{CompiledMachines, WorkspaceMachines};
use lf_run::program::{Machines, Program};
use lf_run::{End, Options, Runner, TraceEvent, Value, World};
use std::collections::BTreeSet;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;

#[derive(Clone, Copy, PartialEq, Eq, Debug, clap::ValueEnum)]
pub enum RunFormat {
    Human,
    Json,
}

/// What to run and in which world: shared by `lfc run` and `lfc explore`.
#[derive(clap::Args)]
pub(crate) struct MachineArgs {
    /// A `.lf` file, a bundle folder, a compiled `.json` or a `.bundle`.
    pub path: PathBuf,
    /// The machine (default: the file's root, or the bundle's only app or machine).
    #[arg(long, value_name = "NAME")]
    pub machine: Option<String>,
    /// The root's parameter as JSON, or `@FILE` to read it from a file; merged over the root's
    /// `where`.
    #[arg(long, value_name = "JSON|@FILE")]
    pub param: Option<String>,
    /// The world file: services, operations and stubs (TOML; `lfc explore` also reads its
    /// `[explore]` section).
    #[arg(long, value_name = "FILE")]
    pub world: Option<PathBuf>,
    #[command(flatten)]
    pub lib_path: LibPath,
}

#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    target: MachineArgs,
    /// Virtual seconds after which a run without a root port stops (exit 3).
    #[arg(long, value_name = "SECONDS", default_value_t = 600.0)]
    max_time: f64,
    /// Real seconds the run may take before it ends with a `wall-clock-limit` error (exit 1);
    /// 0: unbounded.
    #[arg(long, value_name = "SECONDS", default_value_t = lf_run::engine::DEFAULT_WALL_LIMIT.as_secs_f64())]
    max_wall_time: f64,
    #[arg(long, value_enum, default_value = "human")]
    format: RunFormat,
    /// Print only the end of the run.
    #[arg(short, long)]
    quiet: bool,
    #[command(flatten)]
    color: Color,
}

pub fn run(args: Args) -> anyhow::Result<Outcome> {
    let color_out = args.color.for_stdout();
    let color_err = args.color.for_stderr();
    let world = match &args.target.world {
        Some(path) => load_world(path)?,
        None => World::default(),
    };
    let parameter = parse_parameter(args.target.param.as_deref())?;
    let max_time_ms = seconds_to_ms(args.max_time, "--max-time")?;
    let wall_limit = wall_limit(args.max_wall_time)?;
    let lib_path = args.target.lib_path.resolved();
    let Some(program) = with_machines(
        &args.target.path,
        args.target.machine.as_deref(),
        &world,
        &lib_path,
        color_err,
        &mut |name, machines| build(name, machines),
    )?
    else {
        return Ok(Outcome::Errors);
    };
    let options = Options {
        max_time_ms,
        wall_limit,
        ..Options::default()
    };
    let mut runner = Runner::new(Arc::new(program), Arc::new(world), parameter, options)
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    let mut write_error = None;
    let end = runner.run(&mut |event| {
        if args.quiet || write_error.is_some() {
            return;
        }
        let written = match args.format {
            RunFormat::Human => writeln!(out, "{}", human_event(event, color_out)),
            RunFormat::Json => writeln!(out, "{}", event.to_json()),
        };
        if let Err(e) = written {
            write_error = Some(e);
        }
    });
    if let Some(error) = write_error {
        return Err(error).context("cannot write the trace");
    }
    let steps = runner.snapshot().step;
    let time_ms = runner.time_ms();
    match args.format {
        RunFormat::Json => writeln!(out, "{}", end_json(&end, time_ms, steps))?,
        RunFormat::Human => write_end(&mut out, &end, time_ms, steps, color_out)?,
    }
    out.flush()?;
    if let End::Error(error) = &end {
        if args.format == RunFormat::Human {
            let stderr = std::io::stderr();
            render::run_error(&mut stderr.lock(), error, color_err)?;
        }
    }
    Ok(match end {
        End::Port { .. } => Outcome::Clean,
        End::Error(_) => Outcome::Errors,
        End::TimedOut => Outcome::Code(3),
    })
}

/// Finds the machine to run in `path` (a compiled file, a `.lf` file or a bundle, checked as
/// `lfc check` does) and hands its name and the machines its links resolve to to `use_them`;
/// `None` when the checks refuse it (they printed why).
pub(crate) fn with_machines<T>(
    path: &Path,
    machine: Option<&str>,
    world: &World,
    lib_path: &[PathBuf],
    color_err: bool,
    use_them: &mut dyn FnMut(&str, &dyn Machines) -> anyhow::Result<T>,
) -> anyhow::Result<Option<T>> {
    let stubs: BTreeSet<String> = world.stubs.keys().cloned().collect();
    if is_compiled(path) {
        let mut machines = CompiledMachines::open(path, lib_path).map_err(anyhow::Error::msg)?;
        machines.stubs = stubs;
        let name = match machine {
            Some(name) => name.to_string(),
            None => match machines.own.as_slice() {
                [(name, _, _)] => name.clone(),
                own => bail!(
                    "`{}` holds several machines ({}); choose one with --machine",
                    path.display(),
                    own.iter()
                        .map(|(n, _, _)| n.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            },
        };
        return use_them(&name, &machines).map(Some);
    }
    let Some(checked) = compile::check(&[path.to_path_buf()], lib_path, false, color_err)? else {
        return Ok(None);
    };
    let (bundle, name) = choose_machine(&checked.analysis, path, machine)?;
    let machines = WorkspaceMachines {
        analysis: &checked.analysis,
        bundle,
        stubs,
    };
    use_them(&name, &machines).map(Some)
}

pub(crate) fn load_world(path: &Path) -> anyhow::Result<World> {
    World::load(path).map_err(|e| anyhow::anyhow!("{e}"))
}

pub(crate) fn seconds_to_ms(seconds: f64, what: &str) -> anyhow::Result<u64> {
    if !seconds.is_finite() || seconds < 0.0 {
        bail!("{what} must be a number of seconds ≥ 0, not {seconds}");
    }
    Ok((seconds * 1000.0).round() as u64)
}

/// `--max-wall-time SECONDS` as `Options::wall_limit` (0: unbounded).
pub(crate) fn wall_limit(seconds: f64) -> anyhow::Result<Option<std::time::Duration>> {
    match lf_run::testing::wall_seconds(seconds) {
        Some(bound) => Ok(lf_run::testing::wall_limit(bound)),
        None => bail!("--max-wall-time must be a number of seconds ≥ 0, not {seconds}"),
    }
}

pub(crate) fn is_compiled(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e == "json" || e == "bundle")
}

pub(crate) fn parse_parameter(param: Option<&str>) -> anyhow::Result<Value> {
    let Some(param) = param else {
        return Ok(Value::Nil);
    };
    let (text, origin) = match param.strip_prefix('@') {
        Some(file) => (
            std::fs::read_to_string(file).with_context(|| format!("cannot read `{file}`"))?,
            format!("`{file}`"),
        ),
        None => (param.to_string(), "--param".to_string()),
    };
    let json: serde_json::Value = serde_json::from_str(&text).map_err(|e| {
        anyhow::anyhow!(
            "{origin} is not JSON: line {}, column {}: {e}",
            e.line(),
            e.column()
        )
    })?;
    Ok(Value::from_json(&json))
}

pub(crate) fn build(name: &str, machines: &dyn Machines) -> anyhow::Result<Program> {
    Program::build(name, machines).map_err(|e| anyhow::anyhow!("{e}"))
}

/// The bundle to resolve links from and the machine to run.
pub(crate) fn choose_machine(
    analysis: &Analysis,
    path: &Path,
    machine: Option<&str>,
) -> anyhow::Result<(BundleId, String)> {
    let workspace = analysis.workspace();
    let wanted =
        std::fs::canonicalize(path).with_context(|| format!("cannot read `{}`", path.display()))?;
    let requested: Vec<_> = workspace.files().filter(|(_, f)| f.requested).collect();
    let file = requested
        .iter()
        .find(|(_, f)| std::fs::canonicalize(&f.path).ok().as_ref() == Some(&wanted));
    if let Some((_, file)) = file {
        let name = machine
            .map(str::to_string)
            .unwrap_or_else(|| file.root_name().unwrap_or_else(|| file.stem()).to_string());
        return Ok((file.bundle, name));
    }
    let Some((_, first)) = requested.first() else {
        bail!("`{}` holds no .lf files", path.display());
    };
    let bundle = first.bundle;
    if let Some(name) = machine {
        return Ok((bundle, name.to_string()));
    }
    let names: Vec<String> = requested
        .iter()
        .filter(|(_, f)| f.bundle == bundle)
        .map(|(_, f)| f.root_name().unwrap_or_else(|| f.stem()).to_string())
        .collect();
    let apps: Vec<&String> = names
        .iter()
        .zip(requested.iter().filter(|(_, f)| f.bundle == bundle))
        .filter(|(_, (_, f))| is_app(f))
        .map(|(n, _)| n)
        .collect();
    match (apps.as_slice(), names.as_slice()) {
        ([app], _) => Ok((bundle, (*app).clone())),
        (_, [only]) => Ok((bundle, only.clone())),
        _ => bail!(
            "`{}` holds several machines ({}); choose one with --machine",
            path.display(),
            names.join(", ")
        ),
    }
}

/// A root with `clientData { type: "app"; }`.
fn is_app(file: &lf_check::SourceFile) -> bool {
    let parse = file.syntax();
    let Some(root) = &parse.file.root else {
        return false;
    };
    let lf_syntax::ast::StateKind::Inline(body) = &root.kind else {
        return false;
    };
    body.elements.iter().any(|e| match e {
        lf_syntax::ast::Element::ClientData(data) => data.entries.iter().any(|entry| {
            entry.key.text == "type"
                && file
                    .text
                    .get(entry.value.span.range())
                    .is_some_and(|t| t.trim_matches('"') == "app")
        }),
        _ => false,
    })
}

/// One trace line; kinds in colour on a terminal.
pub(crate) fn human_event(event: &TraceEvent, color: bool) -> String {
    let line = event.to_string();
    if !color {
        return line;
    }
    let code = match event.kind {
        lf_run::EventKind::Activate { .. } => "32",
        lf_run::EventKind::Exit { .. } => "33",
        lf_run::EventKind::Call { .. } | lf_run::EventKind::Reply { .. } => "36",
        lf_run::EventKind::Event { .. } => "35",
        lf_run::EventKind::Print { .. } => "1",
        lf_run::EventKind::Result { .. } => "34",
    };
    format!("\x1b[{code}m{line}\x1b[0m")
}

pub(crate) fn end_json(end: &End, time_ms: u64, steps: u64) -> serde_json::Value {
    let mut object = serde_json::json!({
        "t": lf_run::trace::seconds(time_ms),
        "step": steps,
        "kind": "end",
    });
    let extra = match end {
        End::Port { port, result } => {
            serde_json::json!({ "outcome": "port", "port": port, "result": result.to_json() })
        }
        End::TimedOut => serde_json::json!({ "outcome": "timeout" }),
        End::Error(error) => serde_json::json!({ "outcome": "error", "error": error.to_json() }),
    };
    if let (Some(object), serde_json::Value::Object(extra)) = (object.as_object_mut(), extra) {
        object.extend(extra);
    }
    object
}

pub(crate) fn write_end(
    out: &mut dyn Write,
    end: &End,
    time_ms: u64,
    steps: u64,
    color: bool,
) -> std::io::Result<()> {
    let paint = |code: &str, text: &str| {
        if color {
            format!("\x1b[{code}m{text}\x1b[0m")
        } else {
            text.to_string()
        }
    };
    let at = format!(
        "at {:.3} s (virtual) after {steps} steps",
        lf_run::trace::seconds(time_ms)
    );
    match end {
        End::Port { port, result } => {
            writeln!(out, "{} through `{port}` {at}", paint("1;32", "ended"))?;
            writeln!(out, "result: {}", result.to_json())
        }
        End::TimedOut => writeln!(
            out,
            "{} {at}: no root port fired (--max-time)",
            paint("1;33", "timed out")
        ),
        End::Error(_) => writeln!(out, "{} {at}", paint("1;31", "stopped by a run-time error")),
    }
}
