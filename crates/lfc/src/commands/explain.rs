//! `lfc explain CODE`: what a diagnostic code means, why it matters on the robot, how to fix it,
//! and a failing and a passing example, like `rustc --explain`. Without a code: the table of
//! all codes. `--markdown`: docs/codes.md, generated from the same table (a test keeps the
//! committed file equal to it).
//!
//! The prose is lf-syntax's `explanations.rs`; the examples are lf-check's fixture twins,
//! embedded by `build.rs` (the files the tests check, so they still give / do not give the code).

use crate::args::Color;
use crate::Outcome;
use anyhow::bail;
use lf_syntax::codes::{Group, GROUPS};
use lf_syntax::{Code, Severity};
use std::fmt::Write as _;
use std::io::Write as _;

include!(concat!(env!("OUT_DIR"), "/explain_examples.rs"));

/// Text is wrapped to this many columns.
const WIDTH: usize = 80;
/// Example lines longer than this are cut (LF0023's is 600 brackets long).
const MAX_LINE: usize = 100;

#[derive(clap::Args)]
pub struct Args {
    /// A code such as LF1006; without one, every code is listed.
    code: Option<String>,
    /// Print the Markdown reference of every code (docs/codes.md) instead.
    #[arg(long, conflicts_with = "code")]
    markdown: bool,
    #[command(flatten)]
    color: Color,
}

pub fn run(args: Args) -> anyhow::Result<Outcome> {
    let text = match (&args.code, args.markdown) {
        (_, true) => markdown(),
        (Some(text), false) => {
            let Some(code) = Code::parse(text) else {
                bail!("`{text}` is not a diagnostic code (they look like LF1006; `lfc explain` lists them)");
            };
            explain(code, Style(args.color.for_stdout()))
        }
        (None, false) => list(),
    };
    let mut stdout = std::io::stdout().lock();
    // A closed pipe (`lfc explain | head`) is not an error worth a message.
    let _ = stdout
        .write_all(text.as_bytes())
        .and_then(|()| stdout.flush());
    Ok(Outcome::Clean)
}

/// ANSI styling when colour is on; plain text otherwise.
#[derive(Clone, Copy)]
struct Style(bool);

impl Style {
    fn paint(self, sgr: &str, text: &str) -> String {
        if self.0 {
            format!("\x1b[{sgr}m{text}\x1b[0m")
        } else {
            text.to_string()
        }
    }

    fn heading(self, text: &str) -> String {
        self.paint("1", text)
    }

    fn severity(self, severity: Severity, text: &str) -> String {
        let sgr = match severity {
            Severity::Error => "1;31",
            Severity::Warning => "1;33",
            Severity::Hint => "1;36",
        };
        self.paint(sgr, text)
    }
}

/// The terminal page of one code.
fn explain(code: Code, style: Style) -> String {
    let severity = code.default_severity();
    let prose = code.explanation();
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{}: {}",
        style.severity(severity, code.as_str()),
        style.heading(code.title())
    );
    let _ = writeln!(out, "Message: {}", code.template());
    let _ = writeln!(
        out,
        "{severity} by default (change it with --allow/--warn/--deny or [lints] in lfc.toml)"
    );
    for (title, text) in [
        ("What it means", prose.meaning),
        ("Why it matters on the robot", prose.why),
        ("How to fix it", prose.fix),
    ] {
        let _ = writeln!(out, "\n{}", style.heading(title));
        for line in wrap(text, WIDTH - 2) {
            let _ = writeln!(out, "  {line}");
        }
    }
    for (title, case, gives) in [
        ("Fails", prose.example.to_string(), true),
        ("Passes", format!("{}_ok", prose.example), false),
    ] {
        let verdict = if gives { "reports" } else { "does not report" };
        let _ = writeln!(
            out,
            "\n{} ({case}; `lfc check` {verdict} {code})",
            style.heading(title)
        );
        for (path, text) in example_files(&case) {
            let _ = writeln!(out, "  {}", style.paint("4", path));
            let lines: Vec<&str> = text.lines().collect();
            let gutter = lines.len().to_string().len();
            for (number, line) in lines.iter().enumerate() {
                let number = format!("{:>gutter$} |", number + 1);
                let _ = writeln!(out, "  {} {}", style.paint("2", &number), cut(line));
            }
        }
    }
    let _ = writeln!(out, "\nIn the book: {}", code.book_url());
    out
}

/// `CODE  severity  title` for every code.
fn list() -> String {
    let mut out = String::new();
    for &code in Code::ALL {
        let _ = writeln!(
            out,
            "{code}  {:<7}  {}",
            code.default_severity().as_str(),
            code.title()
        );
    }
    out.push_str("\n`lfc explain CODE` explains one code, with a failing and a passing example.\n");
    out
}

/// The Markdown reference, docs/codes.md: every group's section one after the other.
pub fn markdown() -> String {
    let mut out = String::from(
        "# Diagnostic codes\n\n\
         <!-- Generated by `lfc explain --markdown` from crates/lf-syntax/src/codes.rs and \
         explanations.rs; do not edit by hand (tests/cli/explain.rs fails when this \
         file is stale). -->\n\n\
         Every diagnostic of `lfc check`, the language server and `lfc compile` has a code. \
         `lfc explain CODE` prints the same text on the terminal. Severities are the defaults; \
         `--allow`/`--warn`/`--deny` and `[lints]` in `lfc.toml` change them. The examples are \
         the fixtures of lf-check's tests (`crates/lf-check/tests/fixtures/`), checked to still \
         give (and, for the passing twin, not give) their code.\n",
    );
    for group in GROUPS {
        let _ = write!(out, "\n## {}\n", group.title);
        out.push_str(&group_markdown(group, "###"));
    }
    out
}

/// The book's page of one group (`docs/book/src/reference/diagnostics/<slug>.md`).
pub fn group_page(group: Group) -> String {
    let mut out = format!(
        "# {}\n\n\
         <!-- Generated by `lfc reference` from crates/lf-syntax/src/codes.rs and \
         explanations.rs; do not edit by hand (tests/book fails when this file is stale). -->\n\n\
         `lfc explain CODE` prints each of these on the terminal. Severities are the defaults; \
         `--allow`/`--warn`/`--deny` and `[lints]` in `lfc.toml` change them \
         ([configuration](../lfc-toml.md)). The failing and passing examples are fixtures of \
         lf-check's tests, checked to still give (and not give) their code.\n",
        group.title
    );
    out.push_str(&group_markdown(group, "##"));
    out
}

/// A group's table of codes and the explanation of each, its headings at `level`.
fn group_markdown(group: Group, level: &str) -> String {
    let mut out =
        String::from("\n| code | severity | title | message |\n| --- | --- | --- | --- |\n");
    for code in group.codes() {
        let _ = writeln!(
            out,
            "| [{code}](#{}) | {} | {} | {} |",
            code.anchor(),
            code.default_severity(),
            code.title(),
            code.template().replace('|', "\\|")
        );
    }
    for code in group.codes() {
        let prose = code.explanation();
        let _ = write!(
            out,
            "\n<a id=\"{}\"></a>\n\n{level} {code}: {}\n\n**Message:** {} — {} by default.\n\n\
             **What it means.** {}\n\n**Why it matters on the robot.** {}\n\n\
             **How to fix it.** {}\n",
            code.anchor(),
            code.title(),
            code.template(),
            code.default_severity(),
            prose.meaning,
            prose.why,
            prose.fix
        );
        for (title, case) in [
            ("Fails", prose.example.to_string()),
            ("Passes", format!("{}_ok", prose.example)),
        ] {
            let _ = write!(out, "\n{title} (`{case}`):\n");
            for (path, text) in example_files(&case) {
                // `text` fences: the book checks every `lf` block, and a failing example shows
                // codes of other files of its fixture too; tests/cli/explain.rs checks these.
                let _ = write!(out, "\n`{path}`\n\n```text\n");
                for line in text.lines() {
                    let _ = writeln!(out, "{}", cut(line));
                }
                out.push_str("```\n");
            }
        }
    }
    out
}

/// The files of an embedded fixture case as text: relative path and content. Bytes that are
/// not UTF-8 (LF0001's example) show as U+FFFD; binary files are described, not printed.
fn example_files(case: &str) -> Vec<(&'static str, String)> {
    let Some((_, files)) = EXAMPLES.iter().find(|(name, _)| *name == case) else {
        // The tests make sure every named example exists; a build without it says so.
        return vec![("(missing)", format!("fixture `{case}` was not embedded"))];
    };
    files
        .iter()
        .map(|(path, bytes)| {
            let text = if bytes.contains(&0) {
                format!("({} bytes of binary data)", bytes.len())
            } else if bytes.is_empty() {
                "(an empty file)".to_string()
            } else {
                String::from_utf8_lossy(bytes).into_owned()
            };
            (*path, text)
        })
        .collect()
}

/// `line`, cut at [`MAX_LINE`] characters with a note of how much was left out.
fn cut(line: &str) -> String {
    let count = line.chars().count();
    if count <= MAX_LINE {
        return line.to_string();
    }
    let kept: String = line.chars().take(MAX_LINE).collect();
    format!("{kept} … ({} more characters)", count - MAX_LINE)
}

/// Greedy word wrap at `width` columns (words longer than that stand alone).
fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines = Vec::new();
    let mut line = String::new();
    for word in text.split_whitespace() {
        if !line.is_empty() && line.chars().count() + 1 + word.chars().count() > width {
            lines.push(std::mem::take(&mut line));
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(word);
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_code_names_an_embedded_example_with_its_twin() {
        for &code in Code::ALL {
            let example = code.explanation().example;
            for case in [example.to_string(), format!("{example}_ok")] {
                assert!(
                    EXAMPLES.iter().any(|(name, _)| *name == case),
                    "{code}: no fixture `{case}`"
                );
            }
            let family = &code.as_str().to_lowercase()[..6];
            let case_name = example.rsplit('/').next().unwrap_or("");
            assert!(case_name.starts_with(family), "{code}: example `{example}`");
        }
    }

    #[test]
    fn wrapping_keeps_every_word_within_the_width() {
        let text = "one two three four five six seven eight nine ten";
        let lines = wrap(text, 12);
        assert!(lines.iter().all(|l| l.chars().count() <= 12), "{lines:?}");
        assert_eq!(lines.join(" "), text);
    }
}
