//! `console` blocks are transcripts, as trycmd reads them: each `$ lfc …` line is run, in a
//! fresh copy of the tutorial's files (`docs/book/tutorial/`) shared by one page's commands in
//! order, and the lines after it are its output (stdout, then stderr). A last output line
//! `? N` is the expected exit code (default 0). In the shown output, `[..]` stands for any text
//! within a line and a line `...` for any number of lines (times, temporary paths, ports).

use crate::pages;
use std::path::Path;
use std::process::{Command, Stdio};

/// One command of a transcript and what it must print.
struct Step {
    line: usize,
    words: Vec<String>,
    expected: Vec<String>,
    exit: i32,
}

fn steps(block: &pages::Block) -> Result<Vec<Step>, String> {
    let mut steps: Vec<Step> = Vec::new();
    for (offset, line) in block.text.lines().enumerate() {
        let line_number = block.line + 1 + offset;
        if let Some(command) = line.strip_prefix("$ ") {
            let words = split(command).map_err(|e| format!("line {line_number}: {e}"))?;
            if words.first().map(String::as_str) != Some("lfc") {
                return Err(format!(
                    "line {line_number}: a transcript runs only `lfc …`"
                ));
            }
            steps.push(Step {
                line: line_number,
                words,
                expected: Vec::new(),
                exit: 0,
            });
        } else {
            let Some(step) = steps.last_mut() else {
                return Err(format!(
                    "line {line_number}: output before any `$ lfc` line"
                ));
            };
            step.expected.push(line.trim_end().to_string());
        }
    }
    for step in &mut steps {
        while step.expected.last().is_some_and(|l| l.is_empty()) {
            step.expected.pop();
        }
        if let Some(code) = step.expected.last().and_then(|l| l.strip_prefix("? ")) {
            step.exit = code
                .trim()
                .parse()
                .map_err(|_| format!("line {}: `? {code}` is no exit code", step.line))?;
            step.expected.pop();
        }
    }
    Ok(steps)
}

/// Shell-like words: spaces separate, '…' and "…" quote.
fn split(command: &str) -> Result<Vec<String>, String> {
    let mut words = Vec::new();
    let mut word = String::new();
    let mut quote: Option<char> = None;
    let mut started = false;
    for c in command.chars() {
        match (quote, c) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), c) => word.push(c),
            (None, '\'' | '"') => {
                quote = Some(c);
                started = true;
            }
            (None, c) if c.is_whitespace() => {
                if started {
                    words.push(std::mem::take(&mut word));
                    started = false;
                }
            }
            (None, c) => {
                word.push(c);
                started = true;
            }
        }
    }
    if quote.is_some() {
        return Err("an unclosed quote".to_string());
    }
    if started {
        words.push(word);
    }
    Ok(words)
}

/// Whether one line matches its shown form (`[..]`: any text).
fn line_matches(shown: &str, actual: &str) -> bool {
    let parts: Vec<&str> = shown.split("[..]").collect();
    if parts.len() == 1 {
        return shown == actual;
    }
    let mut rest = actual;
    for (index, part) in parts.iter().enumerate() {
        if index == 0 {
            let Some(after) = rest.strip_prefix(part) else {
                return false;
            };
            rest = after;
        } else if index == parts.len() - 1 {
            return rest.ends_with(part);
        } else {
            let Some(at) = rest.find(part) else {
                return false;
            };
            rest = &rest[at + part.len()..];
        }
    }
    true
}

/// Whether the output lines match the shown lines (`...`: any number of lines).
fn matches(shown: &[String], actual: &[&str]) -> bool {
    match shown.split_first() {
        None => actual.is_empty(),
        Some((first, rest)) if first == "..." => {
            (0..=actual.len()).any(|skip| matches(rest, &actual[skip..]))
        }
        Some((first, rest)) => {
            actual.first().is_some_and(|line| line_matches(first, line))
                && matches(rest, &actual[1..])
        }
    }
}

#[test]
fn every_console_transcript_prints_what_it_shows() {
    let mut failures = Vec::new();
    let mut ran = 0;
    for page in pages::all() {
        let blocks: Vec<pages::Block> = pages::blocks(&page)
            .into_iter()
            .filter(|b| b.language() == "console")
            .collect();
        if blocks.is_empty() {
            continue;
        }
        let dir = tempfile::tempdir().expect("a scratch folder");
        lf_test_support::copy_dir(&Path::new(pages::BOOK).join("tutorial"), dir.path());
        let path = stand_in_ride_path();
        for block in &blocks {
            let steps = match steps(block) {
                Ok(steps) => steps,
                Err(error) => {
                    failures.push(format!("{}: {error}", page.at(block.line)));
                    continue;
                }
            };
            for step in steps {
                ran += 1;
                let output = Command::new(env!("CARGO_BIN_EXE_lfc-under-test"))
                    .args(&step.words[1..])
                    .current_dir(dir.path())
                    .env("NO_COLOR", "1")
                    .env("PATH", &path)
                    .env_remove("LFC_LIB_PATH")
                    .stdin(Stdio::null())
                    .output()
                    .expect("lfc runs");
                let text = format!(
                    "{}{}",
                    String::from_utf8_lossy(&output.stdout),
                    String::from_utf8_lossy(&output.stderr)
                );
                let actual: Vec<&str> = text.lines().map(str::trim_end).collect();
                let exit = output.status.code().unwrap_or(-1);
                if exit != step.exit || !matches(&step.expected, &actual) {
                    failures.push(format!(
                        "{}: `{}` exited {exit} (shown: {}) and printed:\n{text}",
                        page.at(step.line),
                        step.words.join(" "),
                        step.exit
                    ));
                }
            }
        }
    }
    assert!(ran > 5, "only {ran} transcript commands found");
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

#[test]
fn placeholders_match_as_documented() {
    assert!(line_matches("took [..] ms", "took 12.5 ms"));
    assert!(line_matches("[..]/greeter.bundle", "/tmp/x/greeter.bundle"));
    assert!(!line_matches("took [..] ms", "took 12.5 s"));
    let shown: Vec<String> = ["a", "...", "d"].map(String::from).to_vec();
    assert!(matches(&shown, &["a", "b", "c", "d"]));
    assert!(matches(&shown, &["a", "d"]));
    assert!(!matches(&shown, &["a", "b"]));
    assert_eq!(
        split("lfc run 'a b' --param \"{}\"").unwrap(),
        ["lfc", "run", "a b", "--param", "{}"]
    );
}

/// `PATH` with `tests/book/fixtures/` first, where a stand-in plays Franka's closed `ride` CLI
/// for the tutorial's `--via ride` step (lfc's own output in that step is real; ride's is the
/// stand-in's, and the page says so).
fn stand_in_ride_path() -> std::ffi::OsString {
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("book/fixtures");
    let mut paths = vec![fixtures];
    paths.extend(std::env::split_paths(
        &std::env::var_os("PATH").unwrap_or_default(),
    ));
    std::env::join_paths(paths).expect("a PATH")
}
