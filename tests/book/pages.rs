//! Reading the book's pages: their fenced blocks, links and heading ids (as mdBook makes them).

use std::path::{Path, PathBuf};

/// The book's folder.
pub const BOOK: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/book");

/// `docs/book/src`.
pub fn src() -> PathBuf {
    Path::new(BOOK).join("src")
}

/// One page: its path under `src/` and its text.
pub struct Page {
    pub path: PathBuf,
    pub text: String,
}

impl Page {
    /// `path:line` for messages.
    pub fn at(&self, line: usize) -> String {
        format!("{}:{line}", self.path.display())
    }
}

/// Every `.md` file under `src/`, sorted.
pub fn all() -> Vec<Page> {
    let mut paths = Vec::new();
    walk(&src(), &mut paths);
    paths.sort();
    paths
        .into_iter()
        .map(|full| {
            let text = std::fs::read_to_string(&full).expect("a readable page");
            let path = full.strip_prefix(src()).expect("under src").to_path_buf();
            Page { path, text }
        })
        .collect()
}

fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("a book folder") {
        let path = entry.expect("an entry").path();
        if path.is_dir() {
            walk(&path, out);
        } else if path.extension().is_some_and(|e| e == "md") {
            out.push(path);
        }
    }
}

/// A fenced code block.
pub struct Block {
    /// The info string, `lf,codes=LF1006`.
    pub info: String,
    /// The text between the fences, `{{#include …}}` lines replaced by the file they name.
    pub text: String,
    /// The line of the opening fence (1-based).
    pub line: usize,
}

impl Block {
    /// The info string's words: language first, then `key` or `key=value` attributes.
    pub fn words(&self) -> Vec<&str> {
        self.info.split(',').map(str::trim).collect()
    }

    pub fn language(&self) -> &str {
        self.words().first().copied().unwrap_or("")
    }

    /// The value of `key=value` in the info string.
    pub fn attribute(&self, key: &str) -> Option<&str> {
        self.words()
            .into_iter()
            .find_map(|w| w.strip_prefix(key)?.strip_prefix('='))
    }
}

/// The fenced blocks of a page (backtick fences at the start of a line).
pub fn blocks(page: &Page) -> Vec<Block> {
    let mut blocks = Vec::new();
    let mut open: Option<(String, usize, String)> = None;
    for (index, line) in page.text.lines().enumerate() {
        match &mut open {
            None => {
                if let Some(info) = line.strip_prefix("```") {
                    open = Some((info.trim().to_string(), index + 1, String::new()));
                }
            }
            Some((info, start, text)) => {
                if line.trim_end() == "```" {
                    blocks.push(Block {
                        info: std::mem::take(info),
                        text: std::mem::take(text),
                        line: *start,
                    });
                    open = None;
                } else {
                    match include(page, line) {
                        Some(included) => text.push_str(&included),
                        None => {
                            text.push_str(line);
                            text.push('\n');
                        }
                    }
                }
            }
        }
    }
    assert!(
        open.is_none(),
        "{}: a code block is never closed",
        page.path.display()
    );
    blocks
}

/// mdBook's `{{#include path}}` (relative to the page), as the HTML will show it.
fn include(page: &Page, line: &str) -> Option<String> {
    let target = line
        .trim()
        .strip_prefix("{{#include ")?
        .strip_suffix("}}")?;
    let dir = src().join(&page.path);
    let file = dir.parent().expect("a page's folder").join(target.trim());
    Some(std::fs::read_to_string(&file).unwrap_or_else(|e| {
        panic!(
            "{}: cannot include {}: {e}",
            page.path.display(),
            file.display()
        )
    }))
}

/// The page's text outside fenced blocks, line by line with line numbers (1-based).
pub fn prose(page: &Page) -> Vec<(usize, &str)> {
    let mut inside = false;
    let mut lines = Vec::new();
    for (index, line) in page.text.lines().enumerate() {
        if line.starts_with("```") {
            inside = !inside;
            continue;
        }
        if !inside {
            lines.push((index + 1, line));
        }
    }
    lines
}

/// The ids a page's headings and `<a id="…">` anchors get in the HTML (mdBook's rule: the
/// heading's text in lower case, whitespace to `-`, only letters, digits, `-` and `_` kept;
/// a repeated id gets `-1`, `-2`, …).
pub fn ids(page: &Page) -> Vec<String> {
    let mut ids: Vec<String> = Vec::new();
    for (_, line) in prose(page) {
        if let Some(rest) = line.find("<a id=\"").map(|i| &line[i + 7..]) {
            if let Some(end) = rest.find('"') {
                ids.push(rest[..end].to_string());
            }
        }
        let hashes = line.chars().take_while(|&c| c == '#').count();
        if hashes == 0 || hashes > 6 || !line[hashes..].starts_with(' ') {
            continue;
        }
        let text = strip_markup(line[hashes..].trim());
        let base: String = text
            .chars()
            .filter_map(|c| {
                if c.is_whitespace() {
                    Some('-')
                } else if c.is_alphanumeric() || c == '_' || c == '-' {
                    Some(c.to_lowercase().next().unwrap_or(c))
                } else {
                    None
                }
            })
            .collect();
        let mut id = base.clone();
        let mut n = 1;
        while ids.contains(&id) {
            id = format!("{base}-{n}");
            n += 1;
        }
        ids.push(id);
    }
    ids
}

/// A heading's text without code marks, emphasis and link targets.
fn strip_markup(text: &str) -> String {
    let mut out = String::new();
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '`' | '*' => {}
            ']' if chars.peek() == Some(&'(') => {
                for c in chars.by_ref() {
                    if c == ')' {
                        break;
                    }
                }
            }
            '[' => {}
            _ => out.push(c),
        }
    }
    out
}

/// The targets of the page's Markdown links `[text](target)`, outside code, with their lines.
pub fn links(page: &Page) -> Vec<(usize, String)> {
    let mut links = Vec::new();
    for (number, line) in prose(page) {
        // Inline code spans are not links.
        let mut plain = String::new();
        let mut in_code = false;
        for c in line.chars() {
            if c == '`' {
                in_code = !in_code;
            } else if !in_code {
                plain.push(c);
            }
        }
        let mut rest = plain.as_str();
        while let Some(index) = rest.find("](") {
            let after = &rest[index + 2..];
            let Some(end) = after.find(')') else { break };
            links.push((number, after[..end].trim().to_string()));
            rest = &after[end..];
        }
    }
    links
}
