//! The human view after `lfc test`'s summary: a table per file (states, ports, conditions,
//! Lua lines and all items: covered/total and %) and one line per item never reached, with
//! its position (`pick_and_place.lf:66:5 port dropped of watch_grip never taken`). Items of
//! a state never activated, and Lua lines of a script never run, are not listed one by one:
//! the state or the script is.

use super::{never, FileReport, Kind, Summary, Tally};
use lf_run::coverage::{Position, What};
use std::collections::BTreeSet;
use std::fmt::Write;

const COLUMNS: [Kind; 4] = [Kind::States, Kind::Ports, Kind::Conditions, Kind::Lines];

fn cell(t: Tally) -> String {
    format!("{}/{} {:.0}%", t.covered, t.total, t.percent().floor())
}

pub fn render(files: &[FileReport]) -> String {
    let mut rows: Vec<(String, Summary)> = files
        .iter()
        .map(|f| (f.name.clone(), f.summary()))
        .collect();
    let total = rows.iter().fold(Summary::default(), |s, (_, f)| s.plus(f));
    rows.push(("total".into(), total));
    let width = rows.iter().map(|(n, _)| n.len()).max().unwrap_or(0).max(8);
    let mut out = String::new();
    let _ = write!(out, "{:width$}", "coverage");
    for kind in COLUMNS {
        let _ = write!(out, "  {:>14}", kind.name());
    }
    let _ = writeln!(out, "  {:>14}", "all");
    for (name, summary) in &rows {
        let _ = write!(out, "{name:width$}");
        for kind in COLUMNS {
            let _ = write!(out, "  {:>14}", cell(summary.of(kind)));
        }
        let _ = writeln!(out, "  {:>14}", cell(summary.all()));
    }
    let unreached = unreached(files);
    if !unreached.is_empty() {
        let _ = writeln!(out, "never reached ({}):", unreached.len());
        for line in unreached {
            let _ = writeln!(out, "  {line}");
        }
    }
    out
}

/// One line per item never reached (see the module's comment for what is left out).
pub fn unreached(files: &[FileReport]) -> Vec<String> {
    let mut out = Vec::new();
    for file in files {
        let inactive: BTreeSet<&str> = file
            .items
            .iter()
            .filter(|(k, i)| k.what == What::State && i.count == 0)
            .map(|(k, _)| k.state.as_str())
            .collect();
        let unrun: BTreeSet<(&str, lf_run::source::Part)> = file
            .items
            .iter()
            .filter_map(|(k, i)| match k.what {
                What::Script(part) if i.count == 0 => Some((k.state.as_str(), part)),
                _ => None,
            })
            .collect();
        for (key, item) in &file.items {
            if item.count > 0 {
                continue;
            }
            let inside_inactive = key.what != What::State && inactive.contains(key.state.as_str());
            let inside_unrun = matches!(key.what, What::Line(part, _) if unrun.contains(&(key.state.as_str(), part)));
            if inside_inactive || inside_unrun {
                continue;
            }
            let at = match &item.position {
                Position::Source { line, column } => format!("{}:{line}:{column}", file.name),
                Position::Compiled { part, lua_line } => match lua_line {
                    Some(l) => format!("{part} (compiled `{}`, Lua line {l})", file.name),
                    None => format!("{part} (compiled `{}`)", file.name),
                },
            };
            out.push(format!("{at} {}", never(key, item)));
        }
    }
    out
}
