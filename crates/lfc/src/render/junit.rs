//! `--format junit`: a JUnit XML report for CI test views (GitLab, Jenkins, Azure). Each checked
//! file is one test case; each error or warning in it is one `<failure>` (its code as the type);
//! hints do not fail a case and are listed in its `<system-out>`.

use super::FileDiagnostics;
use crate::source::SourceFile;
use lf_syntax::{Diagnostic, Severity};
use std::{fmt::Write as _, io};

/// Text escaped for an XML attribute value (line breaks kept as character references);
/// characters XML 1.0 cannot hold at all (controls other than tab and line breaks) are written
/// as `\u{…}`.
pub fn escape(text: &str) -> String {
    escape_with(text, true)
}

/// Text escaped for XML element content (line breaks stay as they are).
fn escape_text(text: &str) -> String {
    escape_with(text, false)
}

fn escape_with(text: &str, attribute: bool) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            '\n' | '\r' | '\t' if !attribute => out.push(c),
            '\n' => out.push_str("&#10;"),
            '\r' => out.push_str("&#13;"),
            '\t' => out.push_str("&#9;"),
            c if c.is_control() || c == '\u{FFFE}' || c == '\u{FFFF}' => {
                let _ = write!(out, "{}", c.escape_unicode());
            }
            c => out.push(c),
        }
    }
    out
}

fn fails(diagnostic: &Diagnostic) -> bool {
    diagnostic.severity != Severity::Hint
}

fn line(file: &SourceFile, diagnostic: &Diagnostic) -> String {
    let at = file.position(diagnostic.span.start);
    let mut text = format!(
        "{}:{}:{}: {}[{}]: {}",
        file.path, at.line, at.column, diagnostic.severity, diagnostic.code, diagnostic.message
    );
    if let Some(help) = &diagnostic.help {
        let _ = write!(text, "\nhelp: {help}");
    }
    text
}

/// The report. `checked` names every file that was checked, so clean files appear as passing
/// cases; files with diagnostics that were not asked for (a bundle's manifest) are added.
/// Written as it is made (never held whole).
pub fn write(
    out: &mut dyn io::Write,
    files: &[FileDiagnostics],
    checked: &[String],
) -> io::Result<()> {
    let mut names: Vec<&str> = checked.iter().map(String::as_str).collect();
    for entry in files {
        if !names.contains(&entry.file.path.as_str()) {
            names.push(&entry.file.path);
        }
    }
    names.sort_unstable();
    // `failures` counts failed test cases (files), as JUnit readers expect.
    let failed_cases = names
        .iter()
        .filter(|name| {
            files
                .iter()
                .any(|f| f.file.path == **name && f.diagnostics.iter().any(fails))
        })
        .count();
    out.write_all(b"<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n")?;
    writeln!(
        out,
        "<testsuites name=\"lfc check\" tests=\"{}\" failures=\"{failed_cases}\">",
        names.len()
    )?;
    writeln!(
        out,
        "  <testsuite name=\"lfc check\" tests=\"{}\" failures=\"{failed_cases}\" errors=\"0\" skipped=\"0\">",
        names.len()
    )?;
    for name in names {
        let entry = files.iter().find(|f| f.file.path == name);
        let diagnostics = entry.map_or(&[][..], |e| e.diagnostics);
        let name = escape(name);
        write!(
            out,
            "    <testcase classname=\"lfc.check\" name=\"{name}\" file=\"{name}\""
        )?;
        let Some(entry) = entry.filter(|_| !diagnostics.is_empty()) else {
            out.write_all(b"/>\n")?;
            continue;
        };
        out.write_all(b">\n")?;
        let mut hints = Vec::new();
        for diagnostic in diagnostics {
            if !fails(diagnostic) {
                hints.push(line(entry.file, diagnostic));
                continue;
            }
            let at = entry.file.position(diagnostic.span.start);
            writeln!(
                out,
                "      <failure type=\"{}\" message=\"{}:{}: {}\">{}</failure>",
                diagnostic.code,
                at.line,
                at.column,
                escape(&diagnostic.message),
                escape_text(&line(entry.file, diagnostic))
            )?;
        }
        if !hints.is_empty() {
            writeln!(
                out,
                "      <system-out>{}</system-out>",
                escape_text(&hints.join("\n"))
            )?;
        }
        out.write_all(b"    </testcase>\n")?;
    }
    out.write_all(b"  </testsuite>\n</testsuites>\n")
}

#[cfg(test)]
mod tests {
    use super::escape;

    #[test]
    fn escapes_markup_and_controls() {
        assert_eq!(
            escape("a<b & \"c\"\n\u{1}"),
            "a&lt;b &amp; &quot;c&quot;&#10;\\u{1}"
        );
    }
}
