//! Diagnostics rendered for people and machines: `human` (source line and carets), `short`
//! (one line each), `json` (objects with 1-based positions) and `github` (workflow commands)
//! here; the CI report formats `sarif`, `junit` and `gitlab` in their own modules.
//! This is the only place in lfc that turns diagnostics into text.

mod gitlab;
mod junit;
mod sarif;

use crate::source::{Position, SourceFile};
use lf_syntax::{Diagnostic, Severity};
use serde::Serialize;
use std::io::{self, IsTerminal, Write};
use unicode_width::UnicodeWidthStr;

#[derive(Clone, Copy, PartialEq, Eq, Debug, clap::ValueEnum)]
pub enum Format {
    Human,
    Short,
    Json,
    /// GitHub Actions workflow commands (annotations on the pull request).
    Github,
    /// SARIF 2.1.0, for code scanning.
    Sarif,
    /// JUnit XML: a test case per file, a failure per error or warning.
    Junit,
    /// GitLab Code Quality JSON.
    Gitlab,
}

#[derive(Clone, Copy, PartialEq, Eq, Debug, Default, clap::ValueEnum)]
pub enum ColorChoice {
    #[default]
    Auto,
    Always,
    Never,
}

impl ColorChoice {
    /// Whether to colour a stream: `auto` means a terminal and no `NO_COLOR` in the environment.
    pub fn enabled(self, stream_is_terminal: bool) -> bool {
        match self {
            ColorChoice::Always => true,
            ColorChoice::Never => false,
            ColorChoice::Auto => {
                stream_is_terminal && std::env::var_os("NO_COLOR").is_none_or(|v| v.is_empty())
            }
        }
    }

    pub fn for_stdout(self) -> bool {
        self.enabled(io::stdout().is_terminal())
    }

    pub fn for_stderr(self) -> bool {
        self.enabled(io::stderr().is_terminal())
    }
}

/// The diagnostics of one file, with the file they point into.
pub struct FileDiagnostics<'a> {
    pub file: &'a SourceFile,
    pub diagnostics: &'a [Diagnostic],
}

struct Style {
    color: bool,
}

impl Style {
    fn paint(&self, code: &str, text: &str) -> String {
        if self.color {
            format!("\x1b[{code}m{text}\x1b[0m")
        } else {
            text.to_string()
        }
    }

    fn severity(&self, severity: Severity) -> &'static str {
        match severity {
            Severity::Error => "1;31",
            Severity::Warning => "1;33",
            Severity::Hint => "1;36",
        }
    }
}

/// Renders one diagnostic as `file:line:col: severity[CODE]: message`, then the source line with
/// carets under the range, related locations and help.
pub fn human(
    out: &mut dyn Write,
    file: &SourceFile,
    diagnostic: &Diagnostic,
    color: bool,
) -> io::Result<()> {
    let style = Style { color };
    let start = file.position(diagnostic.span.start);
    let severity = style.paint(
        style.severity(diagnostic.severity),
        &format!("{}[{}]", diagnostic.severity, diagnostic.code),
    );
    writeln!(
        out,
        "{}:{}:{}: {severity}: {}",
        file.path,
        start.line,
        start.column,
        style.paint("1", &diagnostic.message)
    )?;
    let gutter = start.line.to_string().len();
    let line = file.line_text(start.line - 1);
    let line_span = file.line_index.line_span(start.line - 1, &file.text);
    let from = (diagnostic.span.start - line_span.start) as usize;
    let to = (diagnostic
        .span
        .end
        .min(line_span.end)
        .max(diagnostic.span.start)
        - line_span.start) as usize;
    let before = line.get(..from).unwrap_or(line);
    let marked = line.get(from..to).unwrap_or("");
    let carets = "^".repeat(expand_tabs(marked).width().max(1));
    snippet(
        out,
        &style,
        start.line,
        line,
        before,
        &style.paint(style.severity(diagnostic.severity), &carets),
    )?;
    for related in &diagnostic.related {
        let location = match &related.file {
            Some(path) => format!("{path}:{}", related.span.start),
            None => {
                let at = file.position(related.span.start);
                format!("{}:{}:{}", file.path, at.line, at.column)
            }
        };
        writeln!(
            out,
            "{:gutter$} {} {location}: {}",
            "",
            style.paint("1;34", "="),
            related.label
        )?;
    }
    if let Some(help) = &diagnostic.help {
        writeln!(
            out,
            "{:gutter$} {} {}: {help}",
            "",
            style.paint("1;34", "="),
            style.paint("1", "help")
        )?;
    }
    writeln!(out)
}

fn expand_tabs(text: &str) -> String {
    text.replace('\t', "    ")
}

/// `file:line:col: severity[CODE] message`.
pub fn short(out: &mut dyn Write, file: &SourceFile, diagnostic: &Diagnostic) -> io::Result<()> {
    let start = file.position(diagnostic.span.start);
    writeln!(
        out,
        "{}:{}:{}: {}[{}] {}",
        file.path,
        start.line,
        start.column,
        diagnostic.severity,
        diagnostic.code,
        diagnostic.message
    )
}

/// A GitHub Actions workflow command (`::error file=…,line=…,col=…,title=LF1006::message`).
pub fn github(out: &mut dyn Write, file: &SourceFile, diagnostic: &Diagnostic) -> io::Result<()> {
    let start = file.position(diagnostic.span.start);
    let end = file.position(diagnostic.span.end);
    let command = match diagnostic.severity {
        Severity::Error => "error",
        Severity::Warning => "warning",
        Severity::Hint => "notice",
    };
    writeln!(
        out,
        "::{command} file={},line={},col={},endLine={},endColumn={},title={}::{}",
        escape_property(&file.path),
        start.line,
        start.column,
        end.line,
        end.column,
        diagnostic.code,
        escape_data(&diagnostic.message)
    )
}

fn escape_data(text: &str) -> String {
    text.replace('%', "%25")
        .replace('\r', "%0D")
        .replace('\n', "%0A")
}

fn escape_property(text: &str) -> String {
    escape_data(text).replace(':', "%3A").replace(',', "%2C")
}

/// A JSON array whose items are made while it is written: a report of many diagnostics is
/// never held whole (the JSON formats took 17-34 × the input's memory that way).
pub struct Streamed<F>(pub F);

impl<F, I> Serialize for Streamed<F>
where
    F: Fn() -> I,
    I: Iterator,
    I::Item: Serialize,
{
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_seq((self.0)())
    }
}

/// A diagnostic as the JSON formats print it.
#[derive(Serialize)]
pub struct JsonDiagnostic<'a> {
    pub code: &'static str,
    pub severity: Severity,
    pub message: &'a str,
    pub file: &'a str,
    pub start: Position,
    pub end: Position,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub related: Vec<JsonRelated<'a>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub help: Option<&'a str>,
}

#[derive(Serialize)]
pub struct JsonRelated<'a> {
    pub file: &'a str,
    /// Positions are given for the diagnostic's own file; other files give byte offsets only.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub start: Option<Position>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub end: Option<Position>,
    pub offset: u32,
    pub label: &'a str,
}

pub fn json_diagnostic<'a>(file: &'a SourceFile, diagnostic: &'a Diagnostic) -> JsonDiagnostic<'a> {
    JsonDiagnostic {
        code: diagnostic.code.as_str(),
        severity: diagnostic.severity,
        message: &diagnostic.message,
        file: &file.path,
        start: file.position(diagnostic.span.start),
        end: file.position(diagnostic.span.end),
        related: diagnostic
            .related
            .iter()
            .map(|related| match &related.file {
                Some(path) => JsonRelated {
                    file: path,
                    start: None,
                    end: None,
                    offset: related.span.start,
                    label: &related.label,
                },
                None => JsonRelated {
                    file: &file.path,
                    start: Some(file.position(related.span.start)),
                    end: Some(file.position(related.span.end)),
                    offset: related.span.start,
                    label: &related.label,
                },
            })
            .collect(),
        help: diagnostic.help.as_deref(),
    }
}

/// Writes a whole report: like [`write_all`], but a JUnit report also lists the `checked` files
/// that have no diagnostics, as passing test cases.
pub fn write_report(
    out: &mut dyn Write,
    format: Format,
    files: &[FileDiagnostics],
    checked: &[String],
    color: bool,
) -> io::Result<()> {
    match format {
        Format::Sarif => {
            serde_json::to_writer_pretty(&mut *out, &sarif::log(files))?;
            writeln!(out)
        }
        Format::Gitlab => {
            serde_json::to_writer_pretty(&mut *out, &gitlab::report(files))?;
            writeln!(out)
        }
        Format::Junit => junit::write(out, files, checked),
        Format::Human | Format::Short | Format::Json | Format::Github => {
            write_all(out, format, files, color)
        }
    }
}

/// Writes every diagnostic of every file in `format` (for `json`, one `{"diagnostics": […]}`).
pub fn write_all(
    out: &mut dyn Write,
    format: Format,
    files: &[FileDiagnostics],
    color: bool,
) -> io::Result<()> {
    if matches!(format, Format::Sarif | Format::Junit | Format::Gitlab) {
        let checked: Vec<String> = files.iter().map(|f| f.file.path.clone()).collect();
        return write_report(out, format, files, &checked, color);
    }
    if format == Format::Json {
        #[derive(Serialize)]
        struct Report<D> {
            diagnostics: D,
        }
        let diagnostics = Streamed(|| {
            files
                .iter()
                .flat_map(|f| f.diagnostics.iter().map(|d| json_diagnostic(f.file, d)))
        });
        serde_json::to_writer_pretty(&mut *out, &Report { diagnostics })?;
        return writeln!(out);
    }
    for entry in files {
        for diagnostic in entry.diagnostics {
            match format {
                Format::Human => human(out, entry.file, diagnostic, color)?,
                Format::Short => short(out, entry.file, diagnostic)?,
                Format::Github => github(out, entry.file, diagnostic)?,
                Format::Json | Format::Sarif | Format::Junit | Format::Gitlab => {
                    unreachable!("handled above")
                }
            }
        }
    }
    Ok(())
}

/// The closing line of `lfc check`: `checked 11 files in 4 bundles: 0 errors, 7 warnings`.
pub fn summary(
    out: &mut dyn Write,
    files: usize,
    bundles: usize,
    errors: usize,
    warnings: usize,
) -> io::Result<()> {
    fn count(n: usize, one: &str, many: &str) -> String {
        format!("{n} {}", if n == 1 { one } else { many })
    }
    writeln!(
        out,
        "checked {} in {}: {}, {}",
        count(files, "file", "files"),
        count(bundles, "bundle", "bundles"),
        count(errors, "error", "errors"),
        count(warnings, "warning", "warnings")
    )
}

/// The source line under a `|` gutter with `marker` (carets, already styled) below the text
/// that `before` precedes on that line: the layout every located error shares.
fn snippet(
    out: &mut dyn Write,
    style: &Style,
    line_number: u32,
    line: &str,
    before: &str,
    marker: &str,
) -> io::Result<()> {
    let gutter = line_number.to_string().len();
    let bar = style.paint("1;34", "|");
    let pad = " ".repeat(expand_tabs(before).width());
    writeln!(out, "{:gutter$} {bar}", "")?;
    writeln!(
        out,
        "{} {bar} {}",
        style.paint("1;34", &line_number.to_string()),
        expand_tabs(line)
    )?;
    writeln!(out, "{:gutter$} {bar} {pad}{marker}", "")
}

/// A run-time error of `lfc run` / `lfc test`, in the layout of [`human`]: the position, then
/// the source line with a caret when the `.lf` (or world) file can be read, then `= state: …`.
pub fn run_error(out: &mut dyn Write, error: &lf_run::RunError, color: bool) -> io::Result<()> {
    let style = Style { color };
    let header = style.paint(
        style.severity(Severity::Error),
        &format!("error[run/{}]", error.kind.name()),
    );
    let message = style.paint("1", &error.message);
    match &error.place {
        Some(lf_run::Place::Source(at)) | Some(lf_run::Place::World(at)) => {
            writeln!(out, "{}: {header}: {message}", at)?;
            let text = std::fs::read_to_string(&at.file).unwrap_or_default();
            if let Some(line) = text.lines().nth(at.line.saturating_sub(1) as usize) {
                let before: String = line
                    .chars()
                    .take(at.column.saturating_sub(1) as usize)
                    .collect();
                let caret = style.paint(style.severity(Severity::Error), "^");
                snippet(out, &style, at.line, line, &before, &caret)?;
            }
        }
        Some(place @ lf_run::Place::Compiled { .. }) => {
            writeln!(out, "{header}: {message}")?;
            writeln!(out, "  {} in {place}", style.paint("1;34", "="))?;
        }
        None => writeln!(out, "{header}: {message}")?,
    }
    writeln!(out, "  {} state: {}", style.paint("1;34", "="), error.state)
}

#[cfg(test)]
mod tests {
    use super::*;
    use lf_syntax::{Code, Span};

    fn render(text: &str, span: Span) -> String {
        let file = SourceFile::new("a.lf", text);
        let diagnostic = Diagnostic::new(Code::LF1006, span, "`x` is not a sibling of `a`")
            .with_help("did you mean `y`?");
        let mut out = Vec::new();
        human(&mut out, &file, &diagnostic, false).unwrap();
        String::from_utf8(out).unwrap()
    }

    #[test]
    fn human_output_points_at_the_range() {
        let text = "a {\n  port ok true -> x\n}\n";
        let at = text.find("x\n").unwrap() as u32;
        insta::assert_snapshot!(render(text, Span::new(at, at + 1)), @r"
        a.lf:2:19: error[LF1006]: `x` is not a sibling of `a`
          |
        2 |   port ok true -> x
          |                   ^
          = help: did you mean `y`?
        ");
    }

    #[test]
    fn carets_align_under_wide_characters() {
        let text = "状态 { port ok true -> x }";
        let at = text.find('x').unwrap() as u32;
        let rendered = render(text, Span::new(at, at + 1));
        assert!(
            rendered.starts_with("a.lf:1:22: error[LF1006]"),
            "{rendered}"
        );
        let lines: Vec<&str> = rendered.lines().collect();
        let source_column = lines[2].find('x').unwrap() - "状态".len() + "状态".width();
        assert_eq!(lines[3].find('^').unwrap(), source_column);
    }

    #[test]
    fn github_escapes_messages() {
        let file = SourceFile::new("dir,a:b.lf", "a {}");
        let diagnostic = Diagnostic::new(Code::LF1015, Span::new(0, 1), "50% done\nnext");
        let mut out = Vec::new();
        github(&mut out, &file, &diagnostic).unwrap();
        assert_eq!(
            String::from_utf8(out).unwrap(),
            "::warning file=dir%2Ca%3Ab.lf,line=1,col=1,endLine=1,endColumn=2,title=LF1015::50%25 done%0Anext\n"
        );
    }
}
