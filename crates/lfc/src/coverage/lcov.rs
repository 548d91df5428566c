//! LCOV tracefile (`lcov.info`, geninfo(1)'s format): per `.lf` file `SF`; `FN`/`FNDA` per
//! state (its header line, named by its path); `BRDA` per port (one block per state, one
//! branch per port: taken count, `-` when the state was never activated) and per condition
//! (one block, branch 0 = seen true, 1 = seen false, `-` when never evaluated); `DA` per line
//! holding a state header, port, script, `where` or executable Lua line (the most any of its
//! items was reached); the `LF`/`LH`, `BRF`/`BRH`, `FNF`/`FNH` totals. Compiled machines
//! without sources have no file and are left out.

use super::{line, FileReport};
use lf_run::coverage::{Item, Key, What};
use std::collections::BTreeMap;
use std::fmt::Write;

pub fn render(files: &[FileReport]) -> String {
    let mut out = String::new();
    for file in files.iter().filter(|f| f.is_file()) {
        render_file(&mut out, file);
    }
    out
}

fn render_file(out: &mut String, file: &FileReport) {
    let _ = writeln!(out, "TN:");
    let _ = writeln!(out, "SF:{}", file.name);
    let states: Vec<_> = file
        .items
        .iter()
        .filter(|(key, _)| key.what == What::State)
        .collect();
    for (key, item) in &states {
        let _ = writeln!(out, "FN:{},{}", line(item), key.state);
    }
    for (key, item) in &states {
        let _ = writeln!(out, "FNDA:{},{}", item.count, key.state);
    }
    let _ = writeln!(out, "FNF:{}", states.len());
    let _ = writeln!(
        out,
        "FNH:{}",
        states.iter().filter(|(_, i)| i.count > 0).count()
    );

    let branches = branches(file);
    for b in &branches {
        let taken = b.taken.map_or("-".to_string(), |n| n.to_string());
        let _ = writeln!(out, "BRDA:{},{},{},{taken}", b.line, b.block, b.branch);
    }
    let _ = writeln!(out, "BRF:{}", branches.len());
    let hit = branches
        .iter()
        .filter(|b| b.taken.is_some_and(|n| n > 0))
        .count();
    let _ = writeln!(out, "BRH:{hit}");

    let lines = line_hits(file);
    for (line, hits) in &lines {
        let _ = writeln!(out, "DA:{line},{hits}");
    }
    let _ = writeln!(out, "LF:{}", lines.len());
    let _ = writeln!(out, "LH:{}", lines.values().filter(|h| **h > 0).count());
    let _ = writeln!(out, "end_of_record");
}

/// Each line holding a state header, a port, a script, a `where` or a Lua line, with the most
/// any of its items was reached (shared with Cobertura).
pub fn line_hits(file: &FileReport) -> BTreeMap<u32, u64> {
    let mut lines: BTreeMap<u32, u64> = BTreeMap::new();
    for (key, item) in &file.items {
        if matches!(key.what, What::Condition(..)) || line(item) == 0 {
            continue;
        }
        let hits = lines.entry(line(item)).or_default();
        *hits = (*hits).max(item.count);
    }
    lines
}

/// One LCOV branch: `taken` is `None` when its block never ran.
pub struct Branch {
    pub line: u32,
    pub block: usize,
    pub branch: usize,
    pub taken: Option<u64>,
}

/// The branches of `file`, blocks numbered in file order of the states: a state's ports (one
/// block, a branch per port), then each of its conditions (one block: seen true, seen false).
pub fn branches(file: &FileReport) -> Vec<Branch> {
    let mut by_state: BTreeMap<&str, Vec<&(Key, Item)>> = BTreeMap::new();
    for entry in &file.items {
        by_state
            .entry(entry.0.state.as_str())
            .or_default()
            .push(entry);
    }
    let mut out = Vec::new();
    let mut block = 0;
    let states = file.items.iter().filter(|(key, _)| key.what == What::State);
    for (state, activation) in states {
        let items = by_state
            .get(state.state.as_str())
            .map_or(&[][..], |v| &v[..]);
        let mut ports = items
            .iter()
            .filter_map(|(key, item)| match key.what {
                What::Port(i) => Some((i, item)),
                _ => None,
            })
            .peekable();
        if ports.peek().is_some() {
            for (i, item) in ports {
                let taken = (activation.count > 0).then_some(item.count);
                out.push(Branch {
                    line: line(item),
                    block,
                    branch: i,
                    taken,
                });
            }
            block += 1;
        }
        let mut conditions: BTreeMap<_, [Option<&Item>; 2]> = BTreeMap::new();
        for (key, item) in items {
            if let What::Condition(part, outcome) = key.what {
                conditions.entry(part).or_default()[usize::from(!outcome)] = Some(item);
            }
        }
        for outcomes in conditions.values() {
            let evaluated = outcomes.iter().flatten().map(|i| i.count).sum::<u64>() > 0;
            for (branch, item) in outcomes.iter().enumerate() {
                if let Some(item) = item {
                    let taken = evaluated.then_some(item.count);
                    out.push(Branch {
                        line: line(item),
                        block,
                        branch,
                        taken,
                    });
                }
            }
            block += 1;
        }
    }
    out.sort_by_key(|b| (b.line, b.block, b.branch));
    out
}
