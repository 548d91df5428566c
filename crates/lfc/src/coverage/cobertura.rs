//! Cobertura XML (`coverage.xml`, the coverage-04 DTD), as GitLab's merge-request view and
//! Codecov read it: packages are bundles, classes are `.lf` files, methods are states, lines
//! are LCOV's `DA` lines with `branch`/`condition-coverage` where LCOV has branches.
//! The timestamp is 0 so that the file is the same on every run.

use super::lcov::{branches, line_hits};
use super::{line, FileReport};
use lf_run::coverage::What;
use std::collections::BTreeMap;
use std::fmt::Write;

/// Covered and total of lines and branches.
#[derive(Clone, Copy, Default)]
struct Rates {
    lines: (u64, u64),
    branches: (u64, u64),
}

impl Rates {
    fn plus(self, other: Rates) -> Rates {
        Rates {
            lines: (self.lines.0 + other.lines.0, self.lines.1 + other.lines.1),
            branches: (
                self.branches.0 + other.branches.0,
                self.branches.1 + other.branches.1,
            ),
        }
    }

    fn attributes(self) -> String {
        format!(
            r#"line-rate="{}" branch-rate="{}" complexity="0""#,
            rate(self.lines),
            rate(self.branches)
        )
    }
}

fn rate((covered, total): (u64, u64)) -> String {
    if total == 0 {
        "1".into()
    } else {
        format!("{:.4}", covered as f64 / total as f64)
    }
}

/// One `<line>`: hits, and branches covered/total on it.
struct Line {
    hits: u64,
    branches: (u64, u64),
}

fn lines_of(file: &FileReport) -> BTreeMap<u32, Line> {
    let mut lines: BTreeMap<u32, Line> = line_hits(file)
        .into_iter()
        .map(|(n, hits)| {
            (
                n,
                Line {
                    hits,
                    branches: (0, 0),
                },
            )
        })
        .collect();
    for branch in branches(file) {
        let line = lines.entry(branch.line).or_insert(Line {
            hits: 0,
            branches: (0, 0),
        });
        line.branches.1 += 1;
        line.branches.0 += u64::from(branch.taken.is_some_and(|n| n > 0));
    }
    lines
}

fn rates(lines: &BTreeMap<u32, Line>) -> Rates {
    let mut rates = Rates::default();
    for line in lines.values() {
        rates.lines.1 += 1;
        rates.lines.0 += u64::from(line.hits > 0);
        rates.branches.0 += line.branches.0;
        rates.branches.1 += line.branches.1;
    }
    rates
}

fn xml(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn write_line(out: &mut String, indent: &str, number: u32, line: &Line) {
    if line.branches.1 == 0 {
        let _ = writeln!(
            out,
            r#"{indent}<line number="{number}" hits="{}" branch="false"/>"#,
            line.hits
        );
    } else {
        let (covered, total) = line.branches;
        let percent = covered * 100 / total;
        let _ = writeln!(
            out,
            r#"{indent}<line number="{number}" hits="{}" branch="true" condition-coverage="{percent}% ({covered}/{total})"/>"#,
            line.hits
        );
    }
}

/// A class (a file) and its lines.
type Class<'a> = (&'a FileReport, BTreeMap<u32, Line>);

pub fn render(files: &[FileReport], version: &str) -> String {
    let files: Vec<&FileReport> = files.iter().filter(|f| f.is_file()).collect();
    let mut packages: BTreeMap<&str, Vec<Class>> = BTreeMap::new();
    for file in &files {
        packages
            .entry(file.bundle.as_str())
            .or_default()
            .push((file, lines_of(file)));
    }
    let total = packages
        .values()
        .flatten()
        .fold(Rates::default(), |r, (_, lines)| r.plus(rates(lines)));
    let mut out = String::new();
    let _ = writeln!(out, r#"<?xml version="1.0" ?>"#);
    let _ = writeln!(
        out,
        r#"<!DOCTYPE coverage SYSTEM "http://cobertura.sourceforge.net/xml/coverage-04.dtd">"#
    );
    let _ = writeln!(
        out,
        r#"<coverage line-rate="{}" branch-rate="{}" lines-covered="{}" lines-valid="{}" branches-covered="{}" branches-valid="{}" complexity="0" version="lfc {}" timestamp="0">"#,
        rate(total.lines),
        rate(total.branches),
        total.lines.0,
        total.lines.1,
        total.branches.0,
        total.branches.1,
        xml(version)
    );
    let _ = writeln!(out, "  <sources>\n    <source>.</source>\n  </sources>");
    let _ = writeln!(out, "  <packages>");
    for (bundle, classes) in &packages {
        let package = classes
            .iter()
            .fold(Rates::default(), |r, (_, lines)| r.plus(rates(lines)));
        let name = if bundle.is_empty() {
            "(no bundle)"
        } else {
            bundle
        };
        let _ = writeln!(
            out,
            r#"    <package name="{}" {}>"#,
            xml(name),
            package.attributes()
        );
        let _ = writeln!(out, "      <classes>");
        for (file, lines) in classes {
            let class = file.name.rsplit('/').next().unwrap_or(&file.name);
            let _ = writeln!(
                out,
                r#"        <class name="{}" filename="{}" {}>"#,
                xml(class),
                xml(&file.name),
                rates(lines).attributes()
            );
            let _ = writeln!(out, "          <methods>");
            for (key, item) in file.items.iter().filter(|(k, _)| k.what == What::State) {
                let number = line(item);
                let Some(at) = lines.get(&number) else {
                    continue;
                };
                let method = BTreeMap::from([(
                    number,
                    Line {
                        hits: at.hits,
                        branches: at.branches,
                    },
                )]);
                let _ = writeln!(
                    out,
                    r#"            <method name="{}" signature="" {}>"#,
                    xml(&key.state),
                    rates(&method).attributes()
                );
                let _ = writeln!(out, "              <lines>");
                write_line(&mut out, "                ", number, at);
                let _ = writeln!(out, "              </lines>");
                let _ = writeln!(out, "            </method>");
            }
            let _ = writeln!(out, "          </methods>");
            let _ = writeln!(out, "          <lines>");
            for (number, at) in lines {
                write_line(&mut out, "            ", *number, at);
            }
            let _ = writeln!(out, "          </lines>");
            let _ = writeln!(out, "        </class>");
        }
        let _ = writeln!(out, "      </classes>");
        let _ = writeln!(out, "    </package>");
    }
    let _ = writeln!(out, "  </packages>");
    let _ = writeln!(out, "</coverage>");
    out
}
