//! Every internal link and `#anchor` of the book resolves, and every page is in `SUMMARY.md`.

use crate::pages::{self, Page};
use std::path::{Component, Path, PathBuf};

/// `a/../b` → `b`, without touching the disk.
fn normal(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for component in path.components() {
        match component {
            Component::ParentDir => {
                out.pop();
            }
            Component::CurDir => {}
            other => out.push(other),
        }
    }
    out
}

fn external(target: &str) -> bool {
    target.contains("://") || target.starts_with("mailto:")
}

#[test]
fn every_internal_link_and_anchor_resolves() {
    let pages = pages::all();
    let mut failures = Vec::new();
    for page in &pages {
        for (line, target) in pages::links(page) {
            if external(&target) {
                continue;
            }
            let (path, anchor) = match target.split_once('#') {
                Some((path, anchor)) => (path, Some(anchor)),
                None => (target.as_str(), None),
            };
            let linked: &Page = if path.is_empty() {
                page
            } else if !path.ends_with(".md") {
                // A picture (or another file) beside the pages: mdbook copies what is in src/.
                let wanted = normal(&page.path.parent().unwrap_or(Path::new("")).join(path));
                if !pages::src().join(&wanted).is_file() {
                    failures.push(format!("{}: no file {}", page.at(line), wanted.display()));
                }
                continue;
            } else {
                let wanted = normal(&page.path.parent().unwrap_or(Path::new("")).join(path));
                match pages.iter().find(|p| p.path == wanted) {
                    Some(linked) => linked,
                    None => {
                        failures.push(format!("{}: no page {}", page.at(line), wanted.display()));
                        continue;
                    }
                }
            };
            if let Some(anchor) = anchor {
                if !pages::ids(linked).iter().any(|id| id == anchor) {
                    failures.push(format!(
                        "{}: {} has no heading #{anchor}",
                        page.at(line),
                        linked.path.display()
                    ));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn every_page_is_in_the_summary() {
    let pages = pages::all();
    let summary = pages
        .iter()
        .find(|p| p.path == Path::new("SUMMARY.md"))
        .expect("src/SUMMARY.md");
    let listed: Vec<PathBuf> = pages::links(summary)
        .into_iter()
        .map(|(_, target)| PathBuf::from(target))
        .collect();
    let missing: Vec<String> = pages
        .iter()
        .filter(|p| p.path != Path::new("SUMMARY.md") && !listed.contains(&p.path))
        .map(|p| p.path.display().to_string())
        .collect();
    assert!(missing.is_empty(), "not in SUMMARY.md: {missing:?}");
}

#[test]
fn the_link_reader_finds_links_and_heading_ids() {
    let page = Page {
        path: PathBuf::from("a.md"),
        text: "# The `lfc check` command\n\nSee [x](b.md#y) and `[not](c.md)`.\n\
               ```text\n# not a heading\n```\n## LF1006: Target, not a sibling\n## Twice\n## Twice\n"
            .to_string(),
    };
    assert_eq!(pages::links(&page), vec![(3, "b.md#y".to_string())]);
    assert_eq!(
        pages::ids(&page),
        [
            "the-lfc-check-command",
            "lf1006-target-not-a-sibling",
            "twice",
            "twice-1"
        ]
    );
}
