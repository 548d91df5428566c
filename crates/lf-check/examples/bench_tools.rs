//! Helpers for `benches/check_workspace.sh` (see README.md, "Benchmark"):
//!
//! - `bench_tools check PATH…`: what `lfc check` does (load, analyse in parallel), printing the
//!   file count, diagnostic counts and the wall time;
//! - `bench_tools parse DIR`: only lexing and parsing every `.lf` file under DIR, one thread;
//! - `bench_tools lua DIR OUT`: writes every entry/exit/action script as `OUT/<n>.lua`.

use lf_check::Options;
use lf_syntax::{ast, Severity};
use std::{
    path::{Path, PathBuf},
    process::ExitCode,
    time::Instant,
};

fn lf_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut paths: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
    paths.sort();
    for path in paths {
        if path.is_dir() {
            lf_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "lf") {
            out.push(path);
        }
    }
}

fn scripts(state: &ast::State, source: &str, out: &mut Vec<String>) {
    let Some(body) = state.body() else {
        return;
    };
    for element in &body.elements {
        match element {
            ast::Element::Entry(s) | ast::Element::Exit(s) => {
                out.push(s.script.value(source).into_owned())
            }
            ast::Element::Action(a) => out.push(a.script.value(source).into_owned()),
            ast::Element::Child(child) => scripts(child, source, out),
            _ => {}
        }
    }
}

fn run(args: &[String]) -> Result<(), String> {
    match args {
        [cmd, paths @ ..] if cmd == "check" && !paths.is_empty() => {
            let paths: Vec<PathBuf> = paths.iter().map(PathBuf::from).collect();
            let start = Instant::now();
            let options = Options {
                drop_tokens: true,
                drop_syntax: true,
                ..Options::default()
            };
            let report = lf_check::check_paths(&paths, options).map_err(|e| e.to_string())?;
            let elapsed = start.elapsed();
            println!(
                "checked {} files in {} bundles: {} errors, {} warnings, {} hints in {:.3} s",
                report.files,
                report.bundles,
                report.count(Severity::Error),
                report.count(Severity::Warning),
                report.count(Severity::Hint),
                elapsed.as_secs_f64()
            );
            let mut by_code = std::collections::BTreeMap::new();
            for d in report.documents.iter().flat_map(|d| &d.diagnostics) {
                *by_code.entry(d.code.as_str()).or_insert(0usize) += 1;
            }
            if !by_code.is_empty() {
                println!("by code: {by_code:?}");
            }
            Ok(())
        }
        [cmd, dir] if cmd == "parse" => {
            let mut files = Vec::new();
            lf_files(Path::new(dir), &mut files);
            let texts: Vec<String> = files
                .iter()
                .map(|f| std::fs::read_to_string(f).map_err(|e| format!("{}: {e}", f.display())))
                .collect::<Result<_, _>>()?;
            let bytes: usize = texts.iter().map(String::len).sum();
            let start = Instant::now();
            let mut errors = 0;
            for text in &texts {
                errors += lf_syntax::parse(text).diagnostics.len();
            }
            println!(
                "parsed {} files ({bytes} bytes, {errors} syntax diagnostics) in {:.3} s",
                texts.len(),
                start.elapsed().as_secs_f64()
            );
            Ok(())
        }
        [cmd, dir, out] if cmd == "lua" => {
            let mut files = Vec::new();
            lf_files(Path::new(dir), &mut files);
            std::fs::create_dir_all(out).map_err(|e| format!("{out}: {e}"))?;
            let (mut count, mut bytes) = (0usize, 0usize);
            for file in files {
                let text = std::fs::read_to_string(&file).map_err(|e| e.to_string())?;
                let parse = lf_syntax::parse(&text);
                let mut found = Vec::new();
                if let Some(root) = &parse.file.root {
                    scripts(root, &text, &mut found);
                }
                for script in found {
                    bytes += script.len();
                    let path = Path::new(out).join(format!("{count}.lua"));
                    std::fs::write(&path, script).map_err(|e| e.to_string())?;
                    count += 1;
                }
            }
            println!("wrote {count} Lua scripts ({bytes} bytes) to {out}");
            Ok(())
        }
        _ => Err("usage: bench_tools check PATH… | parse DIR | lua DIR OUT".into()),
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("bench_tools: {message}");
            ExitCode::from(2)
        }
    }
}
