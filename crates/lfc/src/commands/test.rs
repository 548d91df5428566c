//! `lfc test [PATH…] [--format human|json|junit] [--filter TEXT] [--skip TEXT] [--jobs N]
//! [--coverage [lcov|cobertura|json]] [--coverage-out PATH] [--fail-under PERCENT]`: runs the
//! test files in the `tests/` folders of the given bundles (format: lf-run's README), in
//! parallel, each on its own deterministic runner. One line per test, failures with expected
//! vs actual and the end of the trace, then `N passed, M failed`; with `--coverage`, the
//! coverage file (`crate::coverage`), and in the human format a table and what was never
//! reached. Exit 0 when all pass (and coverage is at least `--fail-under`), 1 otherwise, 2 for
//! usage errors.

use crate::args::{Color, LibPath};
use crate::commands::{compile, run};
use crate::coverage;
use crate::Outcome;
use lf_run::load::WorkspaceMachines;
use lf_run::testing::{self, TestCase, TestResult};
use lf_run::End;
use std::io::Write;
use std::path::{Path, PathBuf};

#[derive(Clone, Copy, PartialEq, Eq, Debug, clap::ValueEnum)]
pub enum TestFormat {
    Human,
    Json,
    Junit,
}

#[derive(clap::Args)]
pub struct Args {
    /// Bundles or workspaces whose `tests/` folders hold test files (default: `.`).
    paths: Vec<PathBuf>,
    #[arg(long, value_enum, default_value = "human")]
    format: TestFormat,
    /// Run only tests whose `file: name` contains this text.
    #[arg(long, value_name = "TEXT")]
    filter: Option<String>,
    #[command(flatten)]
    lib_path: LibPath,
    /// Leave out tests whose `file: name` contains this text.
    #[arg(long, value_name = "TEXT")]
    skip: Option<String>,
    /// Tests run at once (default: the number of cores).
    #[arg(long, value_name = "N")]
    jobs: Option<usize>,
    /// Record model coverage and write it: `lcov` (default, `lcov.info`), `cobertura`
    /// (`coverage.xml`) or `json` (`coverage.json`).
    #[arg(long, value_enum, num_args = 0..=1, default_missing_value = "lcov", value_name = "FORMAT")]
    coverage: Option<CoverageFormat>,
    /// Where to write the coverage file (default: by format, in the working folder).
    #[arg(long, value_name = "PATH", requires = "coverage")]
    coverage_out: Option<PathBuf>,
    /// Exit 1 when less than this percentage of all coverage items was reached.
    #[arg(long, value_name = "PERCENT", requires = "coverage")]
    fail_under: Option<f64>,
    /// Real seconds each test may take, unless its file says `max_wall_time` (0: unbounded).
    #[arg(long, value_name = "SECONDS", default_value_t = lf_run::engine::DEFAULT_WALL_LIMIT.as_secs_f64())]
    max_wall_time: f64,
    #[command(flatten)]
    color: Color,
}

#[derive(Clone, Copy, PartialEq, Eq, Debug, clap::ValueEnum)]
pub enum CoverageFormat {
    Lcov,
    Cobertura,
    Json,
}

impl CoverageFormat {
    fn default_path(self) -> &'static str {
        match self {
            CoverageFormat::Lcov => "lcov.info",
            CoverageFormat::Cobertura => "coverage.xml",
            CoverageFormat::Json => "coverage.json",
        }
    }
}

/// One entry of the report: a test that ran, or a test file that could not be read.
enum Entry {
    Ran(Box<TestCase>, Box<TestResult>),
    Broken { file: PathBuf, message: String },
}

pub fn run(args: Args) -> anyhow::Result<Outcome> {
    let paths = if args.paths.is_empty() {
        vec![PathBuf::from(".")]
    } else {
        args.paths.clone()
    };
    let color = args.color.for_stdout();
    let color_err = args.color.for_stderr();
    let lib_path = args.lib_path.resolved();
    let wall_limit = run::wall_limit(args.max_wall_time)?.unwrap_or_default();
    let Some(checked) = compile::check(&paths, &lib_path, false, color_err)? else {
        return Ok(Outcome::Errors);
    };
    let analysis = &checked.analysis;
    let mut entries = Vec::new();
    let mut jobs = Vec::new();
    for (bundle_id, bundle) in analysis.workspace().bundles() {
        if !bundle.requested {
            continue;
        }
        for file in test_files(&bundle.dir.join("tests")) {
            let text = match std::fs::read_to_string(&file) {
                Ok(text) => text,
                Err(e) => {
                    entries.push(Entry::Broken {
                        file: file.clone(),
                        message: format!("cannot read: {e}"),
                    });
                    continue;
                }
            };
            let cases = match testing::parse_file(&file, &text) {
                Ok(cases) => cases,
                Err(e) => {
                    entries.push(Entry::Broken {
                        file: file.clone(),
                        message: e.to_string(),
                    });
                    continue;
                }
            };
            for mut case in cases {
                case.wall_limit.get_or_insert(wall_limit);
                let label = format!("{}: {}", display(&case.file), case.name);
                let filtered = args
                    .filter
                    .as_ref()
                    .is_some_and(|f| !label.contains(f.as_str()));
                let skipped = args
                    .skip
                    .as_ref()
                    .is_some_and(|s| label.contains(s.as_str()));
                if filtered || skipped {
                    continue;
                }
                let machines = WorkspaceMachines {
                    analysis,
                    bundle: bundle_id,
                    stubs: case.world.stubs.keys().cloned().collect(),
                };
                match run::build(&case.machine, &machines) {
                    Ok(program) => jobs.push((case, program)),
                    Err(e) => entries.push(Entry::Broken {
                        file: case.file.clone(),
                        message: format!("test `{}`: {e}", case.name),
                    }),
                }
            }
        }
    }
    // Each test has its own runner (and Lua state): they run in parallel and stay deterministic.
    let threads = args
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(2, |n| n.get()));
    let results = run_parallel(jobs, threads.max(1), args.coverage.is_some());
    entries.extend(
        results
            .into_iter()
            .map(|(case, result)| Entry::Ran(Box::new(case), Box::new(result))),
    );
    let failed = entries
        .iter()
        .filter(|e| !matches!(e, Entry::Ran(_, r) if r.passed()))
        .count();
    let passed = entries.len() - failed;
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    match args.format {
        TestFormat::Human => write_human(&mut out, &entries, passed, failed, color)?,
        TestFormat::Json => write_json(&mut out, &entries, passed, failed)?,
        TestFormat::Junit => write_junit(&mut out, &entries, failed)?,
    }
    let mut below = false;
    if let Some(format) = args.coverage {
        let bundles: Vec<(PathBuf, String)> = analysis
            .workspace()
            .bundles()
            .map(|(_, b)| (b.dir.clone(), b.name.clone()))
            .collect();
        below = write_coverage(&mut out, &args, format, &entries, &bundles)?;
    }
    out.flush()?;
    Ok(if failed == 0 && !below {
        Outcome::Clean
    } else {
        Outcome::Errors
    })
}

/// `tests/**/*.toml`, sorted; worlds shared by tests live there too, so a file is a test file
/// when it holds a `[[test]]` table.
fn test_files(dir: &Path) -> Vec<PathBuf> {
    let mut found = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(dir) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        for entry in entries.flatten() {
            let path = entry.path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "toml")
                && std::fs::read_to_string(&path)
                    .is_ok_and(|t| t.lines().any(|l| l.trim() == "[[test]]"))
            {
                found.push(path);
            }
        }
    }
    found.sort();
    found
}

/// Writes the merged coverage of the tests that ran; true when it is below `--fail-under`.
fn write_coverage(
    out: &mut dyn Write,
    args: &Args,
    format: CoverageFormat,
    entries: &[Entry],
    bundles: &[(PathBuf, String)],
) -> anyhow::Result<bool> {
    let mut total = lf_run::coverage::Coverage::default();
    for entry in entries {
        if let Entry::Ran(_, result) = entry {
            if let Some(coverage) = &result.coverage {
                total.merge(coverage.clone());
            }
        }
    }
    let files = coverage::report(total, bundles);
    let text = match format {
        CoverageFormat::Lcov => coverage::lcov::render(&files),
        CoverageFormat::Cobertura => coverage::cobertura::render(&files, env!("CARGO_PKG_VERSION")),
        CoverageFormat::Json => coverage::json::render(&files),
    };
    let path = args
        .coverage_out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format.default_path()));
    compile::write_atomic(&path, text.as_bytes())?;
    if args.format == TestFormat::Human {
        write!(out, "{}", coverage::table::render(&files))?;
        writeln!(out, "coverage written to {}", path.display())?;
    }
    let all = files
        .iter()
        .fold(coverage::Summary::default(), |s, f| s.plus(&f.summary()))
        .all();
    let Some(minimum) = args.fail_under else {
        return Ok(false);
    };
    let below = all.percent() < minimum;
    if below {
        eprintln!(
            "coverage {:.2}% ({} of {} items) is below --fail-under {minimum}",
            all.percent(),
            all.covered,
            all.total
        );
    }
    Ok(below)
}

fn run_parallel(
    jobs: Vec<(TestCase, lf_run::Program)>,
    threads: usize,
    coverage: bool,
) -> Vec<(TestCase, TestResult)> {
    let threads = threads.min(jobs.len().max(1));
    let next = std::sync::atomic::AtomicUsize::new(0);
    let slots: Vec<std::sync::Mutex<Option<TestResult>>> =
        jobs.iter().map(|_| std::sync::Mutex::new(None)).collect();
    std::thread::scope(|scope| {
        for _ in 0..threads {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let Some((case, program)) = jobs.get(i) else {
                    break;
                };
                let result = testing::run(case, program.clone(), coverage);
                if let Ok(mut slot) = slots[i].lock() {
                    *slot = Some(result);
                }
            });
        }
    });
    jobs.into_iter()
        .zip(slots)
        .filter_map(|((case, _), slot)| Some((case, slot.into_inner().ok()??)))
        .collect()
}

fn display(path: &Path) -> String {
    let cwd = std::env::current_dir().ok();
    let relative = cwd
        .as_ref()
        .and_then(|c| path.strip_prefix(c).ok())
        .unwrap_or(path);
    relative.display().to_string()
}

fn paint(color: bool, code: &str, text: &str) -> String {
    if color {
        format!("\x1b[{code}m{text}\x1b[0m")
    } else {
        text.to_string()
    }
}

fn write_human(
    out: &mut dyn Write,
    entries: &[Entry],
    passed: usize,
    failed: usize,
    color: bool,
) -> std::io::Result<()> {
    for entry in entries {
        match entry {
            Entry::Ran(case, result) => {
                let status = if result.passed() {
                    paint(color, "1;32", "PASS")
                } else {
                    paint(color, "1;31", "FAIL")
                };
                writeln!(
                    out,
                    "{status} {}:{}  {}  ({:.3} s virtual)",
                    display(&case.file),
                    case.line,
                    case.name,
                    lf_run::trace::seconds(result.time_ms)
                )?;
                if !result.passed() {
                    for failure in &result.failures {
                        writeln!(out, "     {failure}")?;
                    }
                    let tail = result.trace.len().saturating_sub(8);
                    writeln!(
                        out,
                        "     trace (last {} events):",
                        result.trace.len() - tail
                    )?;
                    for event in &result.trace[tail..] {
                        writeln!(out, "     {event}")?;
                    }
                }
            }
            Entry::Broken { message, .. } => {
                // The message names the file (and the position, when there is one).
                writeln!(out, "{} {message}", paint(color, "1;31", "FAIL"))?;
            }
        }
    }
    let summary = format!("{passed} passed, {failed} failed");
    let code = if failed == 0 { "1;32" } else { "1;31" };
    writeln!(out, "{}", paint(color, code, &summary))
}

fn end_json(result: &TestResult) -> serde_json::Value {
    run::end_json(&result.end, result.time_ms, result.steps)
}

fn write_json(
    out: &mut dyn Write,
    entries: &[Entry],
    passed: usize,
    failed: usize,
) -> std::io::Result<()> {
    for entry in entries {
        let object = match entry {
            Entry::Ran(case, result) => serde_json::json!({
                "file": display(&case.file),
                "line": case.line,
                "name": case.name,
                "passed": result.passed(),
                "failures": result.failures,
                "end": end_json(result),
            }),
            Entry::Broken { file, message } => serde_json::json!({
                "file": display(file),
                "passed": false,
                "failures": [message],
            }),
        };
        writeln!(out, "{object}")?;
    }
    writeln!(
        out,
        "{}",
        serde_json::json!({ "summary": { "passed": passed, "failed": failed } })
    )
}

fn xml(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn write_junit(out: &mut dyn Write, entries: &[Entry], failed: usize) -> std::io::Result<()> {
    writeln!(out, r#"<?xml version="1.0" encoding="UTF-8"?>"#)?;
    writeln!(
        out,
        r#"<testsuites name="lfc test" tests="{}" failures="{failed}">"#,
        entries.len()
    )?;
    writeln!(
        out,
        r#"  <testsuite name="lfc test" tests="{}" failures="{failed}">"#,
        entries.len()
    )?;
    for entry in entries {
        match entry {
            Entry::Ran(case, result) => {
                write!(
                    out,
                    r#"    <testcase classname="{}" name="{}" time="{:.3}""#,
                    xml(&display(&case.file)),
                    xml(&case.name),
                    lf_run::trace::seconds(result.time_ms)
                )?;
                if result.passed() {
                    writeln!(out, "/>")?;
                } else {
                    let mut details = result.failures.join("\n");
                    if let End::Error(error) = &result.end {
                        details.push_str(&format!("\nstate: {}", error.state));
                    }
                    writeln!(out, ">")?;
                    writeln!(
                        out,
                        r#"      <failure message="{}">{}</failure>"#,
                        xml(result.failures.first().map_or("", String::as_str)),
                        xml(&details)
                    )?;
                    writeln!(out, "    </testcase>")?;
                }
            }
            Entry::Broken { file, message } => {
                writeln!(
                    out,
                    r#"    <testcase classname="{}" name="(test file)">"#,
                    xml(&display(file))
                )?;
                writeln!(out, r#"      <error message="{}"/>"#, xml(message))?;
                writeln!(out, "    </testcase>")?;
            }
        }
    }
    writeln!(out, "  </testsuite>")?;
    writeln!(out, "</testsuites>")
}
