//! `lfc test --coverage`: lf-run's coverage (plain data) as a report per file, and its
//! renderers: LCOV ([`lcov`]), Cobertura XML ([`cobertura`]), JSON ([`json`]) and the human
//! table with the list of what was never reached ([`table`]); [`overlay`] reads a
//! `coverage.json` back for `lfc graph --coverage`. Definitions of the items and
//! the formats: the book's `reference/coverage.md`.

pub mod cobertura;
pub mod json;
pub mod lcov;
pub mod overlay;
pub mod table;

use lf_run::coverage::{Coverage, Item, Key, Position, Unit, What};
use lf_run::source::Part;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The coverage of one unit (a `.lf` file or a compiled machine), its items in file order.
pub struct FileReport {
    pub unit: Unit,
    /// The file relative to the working folder (`/`-separated), or the compiled machine's name.
    pub name: String,
    /// The bundle the file belongs to (Cobertura's package); empty when none.
    pub bundle: String,
    pub items: Vec<(Key, Item)>,
}

/// Covered and total items of one kind.
#[derive(Clone, Copy, PartialEq, Eq, Debug, Default)]
pub struct Tally {
    pub covered: u64,
    pub total: u64,
}

impl Tally {
    fn add(&mut self, covered: bool) {
        self.total += 1;
        self.covered += u64::from(covered);
    }

    pub fn plus(self, other: Tally) -> Tally {
        Tally {
            covered: self.covered + other.covered,
            total: self.total + other.total,
        }
    }

    /// The percentage (100 when there is nothing to cover).
    pub fn percent(self) -> f64 {
        if self.total == 0 {
            100.0
        } else {
            self.covered as f64 * 100.0 / self.total as f64
        }
    }
}

/// The kinds of items the table and the summaries count.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Kind {
    States,
    Ports,
    Conditions,
    Scripts,
    Wheres,
    Lines,
}

impl Kind {
    pub const ALL: [Kind; 6] = [
        Kind::States,
        Kind::Ports,
        Kind::Conditions,
        Kind::Scripts,
        Kind::Wheres,
        Kind::Lines,
    ];

    pub fn of(what: What) -> Kind {
        match what {
            What::State => Kind::States,
            What::Port(_) => Kind::Ports,
            What::Condition(..) => Kind::Conditions,
            What::Script(_) => Kind::Scripts,
            What::Where => Kind::Wheres,
            What::Line(..) => Kind::Lines,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Kind::States => "states",
            Kind::Ports => "ports",
            Kind::Conditions => "conditions",
            Kind::Scripts => "scripts",
            Kind::Wheres => "wheres",
            Kind::Lines => "lines",
        }
    }
}

/// Per kind, and `all` items (the measure of `--fail-under`).
#[derive(Clone, Copy, Debug, Default)]
pub struct Summary {
    pub kinds: [Tally; 6],
}

impl Summary {
    pub fn of(&self, kind: Kind) -> Tally {
        self.kinds[kind as usize]
    }

    pub fn all(&self) -> Tally {
        self.kinds.iter().fold(Tally::default(), |a, b| a.plus(*b))
    }

    pub fn plus(&self, other: &Summary) -> Summary {
        let mut out = *self;
        for (mine, theirs) in out.kinds.iter_mut().zip(other.kinds) {
            *mine = mine.plus(theirs);
        }
        out
    }
}

impl FileReport {
    pub fn summary(&self) -> Summary {
        let mut summary = Summary::default();
        for (key, item) in &self.items {
            summary.kinds[Kind::of(key.what) as usize].add(item.count > 0);
        }
        summary
    }

    /// Whether the file has source positions (compiled machines are left out of LCOV and
    /// Cobertura, which need files).
    pub fn is_file(&self) -> bool {
        matches!(self.unit, Unit::File(_))
    }
}

/// The report of `coverage`: files in name order; `bundles` maps bundle folders to names.
pub fn report(coverage: Coverage, bundles: &[(PathBuf, String)]) -> Vec<FileReport> {
    let mut files: BTreeMap<Unit, Vec<(Key, Item)>> = BTreeMap::new();
    for (key, item) in coverage.items {
        files.entry(key.unit.clone()).or_default().push((key, item));
    }
    let mut reports: Vec<FileReport> = files
        .into_iter()
        .map(|(unit, mut items)| {
            items.sort_by(|a, b| (&a.1.position, &a.0).cmp(&(&b.1.position, &b.0)));
            let (name, bundle) = match &unit {
                Unit::File(path) => (relative(path), bundle_of(path, bundles)),
                Unit::Compiled(machine) => (machine.clone(), String::new()),
            };
            FileReport {
                unit,
                name,
                bundle,
                items,
            }
        })
        .collect();
    reports.sort_by(|a, b| (!a.is_file(), &a.name).cmp(&(!b.is_file(), &b.name)));
    reports
}

fn bundle_of(path: &Path, bundles: &[(PathBuf, String)]) -> String {
    let absolute = absolute(path);
    bundles
        .iter()
        .filter(|(dir, _)| absolute.starts_with(absolute_dir(dir)))
        .max_by_key(|(dir, _)| dir.components().count())
        .map(|(_, name)| name.clone())
        .unwrap_or_default()
}

fn absolute(path: &Path) -> PathBuf {
    std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf())
}

fn absolute_dir(dir: &Path) -> PathBuf {
    absolute(dir)
}

/// `path` relative to the working folder when it is inside it, `/`-separated.
pub fn relative(path: &Path) -> String {
    let absolute = absolute(path);
    let shown = std::env::current_dir()
        .ok()
        .and_then(|cwd| absolute.strip_prefix(cwd).ok().map(Path::to_path_buf))
        .unwrap_or_else(|| path.to_path_buf());
    shown
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect::<Vec<_>>()
        .join("/")
}

/// The state as messages name it: its path below the machine's root (the root by its name).
pub fn state_name(path: &str) -> &str {
    path.split_once('.').map_or(path, |(_, rest)| rest)
}

/// The line of a source item (0 for compiled ones).
pub fn line(item: &Item) -> u32 {
    match item.position {
        Position::Source { line, .. } => line,
        Position::Compiled { .. } => 0,
    }
}

/// What an item is, in words: `port dropped of watch_grip`.
pub fn describe(key: &Key, item: &Item) -> String {
    let state = state_name(&key.state);
    match key.what {
        What::State => format!("state {state}"),
        What::Port(_) => format!("port {} of {state}", item.port),
        What::Condition(Part::Port(_), _) => {
            format!("the condition of port {} of {state}", item.port)
        }
        What::Condition(part, _) => format!("the condition of {} of {state}", part_name(part)),
        What::Script(part) => format!("{} of {state}", part_name(part)),
        What::Where => format!("the `where` of {state}"),
        What::Line(part, line) => format!("Lua line {line} of {} of {state}", part_name(part)),
    }
}

/// An unreached item's sentence: `port dropped of watch_grip never taken`.
pub fn never(key: &Key, item: &Item) -> String {
    let verb = match key.what {
        What::State => "never activated",
        What::Port(_) => "never taken",
        What::Condition(_, true) => "never true",
        What::Condition(_, false) => "never false",
        What::Script(_) | What::Line(..) => "never run",
        What::Where => "never evaluated",
    };
    format!("{} {verb}", describe(key, item))
}

/// `action #2`, `entry`, `exit`.
pub fn part_name(part: Part) -> String {
    match part {
        Part::Action(i) | Part::ActionCondition(i) => format!("action #{}", i + 1),
        Part::Port(i) => format!("port #{}", i + 1),
        Part::Entry => "entry".into(),
        Part::Exit => "exit".into(),
        Part::Where => "where".into(),
    }
}

/// A part's name in JSON: `port#1`, `action#2`, `entry`, `exit`, `where`.
pub fn part_label(part: Part) -> String {
    match part {
        Part::ActionCondition(i) => Part::Action(i).label(),
        other => other.label(),
    }
}
