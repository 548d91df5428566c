//! Quick fixes: the root named unlike its file, an unknown sibling/child/port with a close match
//! ("did you mean"), a missing `-->`, and any fix the checker attached to a diagnostic.

use crate::index::{self, Role};
use crate::resolve::Resolver;
use crate::source::Source;
use lf_syntax::ast::{self, StateKind};
use lf_syntax::{Code, Span};

pub struct Fix {
    pub title: String,
    /// The diagnostic code the fix answers, to link it with the client's diagnostics.
    pub code: Option<Code>,
    pub edits: Vec<(Span, String)>,
    pub preferred: bool,
}

/// Edit distance with adjacent transpositions (optimal string alignment), for "did you mean":
/// `wrok` is one edit from `work`.
pub fn distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let width = b.len() + 1;
    let mut d = vec![0usize; (a.len() + 1) * width];
    for i in 0..=a.len() {
        d[i * width] = i;
    }
    for (j, cell) in d.iter_mut().enumerate().take(width) {
        *cell = j;
    }
    for i in 1..=a.len() {
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut best = (d[(i - 1) * width + j] + 1)
                .min(d[i * width + j - 1] + 1)
                .min(d[(i - 1) * width + j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                best = best.min(d[(i - 2) * width + j - 2] + 1);
            }
            d[i * width + j] = best;
        }
    }
    d[a.len() * width + b.len()]
}

/// The closest candidate within a small distance (case differences count as close).
pub fn closest<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let limit = (name.chars().count() / 3).clamp(1, 3);
    candidates
        .into_iter()
        .filter(|c| *c != name)
        .map(|c| {
            let d = if c.eq_ignore_ascii_case(name) {
                0
            } else {
                distance(name, c)
            };
            (d, c)
        })
        .filter(|(d, _)| *d <= limit)
        .min_by_key(|(d, c)| (*d, *c))
        .map(|(_, c)| c)
}

pub fn fixes(resolver: &Resolver, source: &Source, range: Span) -> Vec<Fix> {
    let mut out = Vec::new();
    let parse = source.parse();
    let file = &parse.file;
    let Some(root) = &file.root else {
        return out;
    };

    // Root named unlike its file.
    if let Some(stem) = source.stem() {
        if root.name.text != stem
            && crate::rename::is_valid_name(&stem)
            && overlaps(root.name.span, range)
        {
            out.push(Fix {
                title: format!("Rename the state to `{stem}` (the file's name)"),
                code: Some(Code::LF1001),
                edits: vec![(root.name.span, stem.clone())],
                preferred: true,
            });
        }
    }

    // Unknown names with a close match.
    let index = source.index();
    for occurrence in &index.occurrences {
        if !overlaps(occurrence.span, range) {
            continue;
        }
        if resolver.symbol(source, &occurrence.role).is_some()
            && !matches!(occurrence.role, Role::LinkPort { .. })
        {
            continue;
        }
        let (name, candidates, code): (&str, Vec<String>, Code) = match &occurrence.role {
            Role::StateRef {
                parent: Some(parent),
                name,
                via,
            } => {
                let Some(parent_state) = index::state_at(file, parent) else {
                    continue;
                };
                let code = match via {
                    index::Via::Target => Code::LF1006,
                    index::Via::Barrier => Code::LF1007,
                    index::Via::Child => Code::LF1010,
                };
                (
                    name,
                    parent_state
                        .children()
                        .map(|c| c.name.text.clone())
                        .collect(),
                    code,
                )
            }
            Role::PortRef {
                parent: Some(parent),
                child,
                name,
            } => {
                let mut path = parent.clone();
                path.push(child.clone());
                let Some(state) = index::state_at(file, &path) else {
                    continue;
                };
                (name, port_names(resolver, source, state), Code::LF1011)
            }
            Role::LinkPort {
                machine: Some(machine),
                name,
                ..
            } => {
                let Some(target) = resolver.snapshot.machine(machine, Some(source)) else {
                    continue;
                };
                let Some(target_root) = &target.parse().file.root else {
                    continue;
                };
                let ports: Vec<String> = target_root
                    .ports()
                    .iter()
                    .map(|p| p.name.text.clone())
                    .collect();
                if ports.iter().any(|p| p == name) {
                    continue;
                }
                (name, ports, Code::LF1016)
            }
            _ => continue,
        };
        if let Some(best) = closest(name, candidates.iter().map(String::as_str)) {
            out.push(Fix {
                title: format!("Did you mean `{best}`? (`{name}` → `{best}`)"),
                code: Some(code),
                edits: vec![(occurrence.span, best.to_string())],
                preferred: true,
            });
        }
    }

    // A state with children but no `-->`.
    visit(root, &mut |state| {
        let Some(body) = state.body() else {
            return;
        };
        let mut children = body.children().peekable();
        let Some(first) = children.peek().copied() else {
            return;
        };
        if body.children().any(|c| c.first.is_some()) {
            return;
        }
        let touches = overlaps(state.name.span, range)
            || body.children().any(|c| overlaps(c.name.span, range));
        if !touches {
            return;
        }
        out.push(Fix {
            title: format!("Mark `{}` as the first child (`-->`)", first.name.text),
            code: Some(Code::LF1005),
            edits: vec![(Span::empty(child_start(first)), "--> ".to_string())],
            preferred: true,
        });
    });

    // Fixes the analysis attached to its diagnostics.
    for diagnostic in crate::analysis::file_diagnostics(resolver.snapshot, source) {
        if !overlaps(diagnostic.span, range) {
            continue;
        }
        for fix in &diagnostic.fixes {
            if fix.edits.iter().all(|e| e.file.is_none()) {
                out.push(Fix {
                    title: fix.title.clone(),
                    code: Some(diagnostic.code),
                    edits: fix
                        .edits
                        .iter()
                        .map(|e| (e.span, e.replacement.clone()))
                        .collect(),
                    preferred: false,
                });
            }
        }
    }
    out
}

/// A child starts at `barrier` for barriers, else at its name.
fn child_start(state: &ast::State) -> u32 {
    match &state.kind {
        StateKind::Barrier(barrier) => barrier.keyword.start,
        _ => state.name.span.start,
    }
}

fn port_names(resolver: &Resolver, source: &Source, state: &ast::State) -> Vec<String> {
    match &state.kind {
        StateKind::Inline(body) => body.ports().map(|p| p.name.text.clone()).collect(),
        StateKind::Link(link) => match &link.target {
            ast::LinkTarget::Static(target) => resolver
                .snapshot
                .machine(&target.text, Some(source))
                .and_then(|m| {
                    m.parse()
                        .file
                        .root
                        .as_ref()
                        .map(|r| r.ports().iter().map(|p| p.name.text.clone()).collect())
                })
                .unwrap_or_default(),
            ast::LinkTarget::Dynamic(_) => Vec::new(),
        },
        StateKind::Barrier(_) => Vec::new(),
    }
}

fn visit<'a>(state: &'a ast::State, f: &mut dyn FnMut(&'a ast::State)) {
    f(state);
    for child in state.children() {
        visit(child, f);
    }
}

fn overlaps(a: Span, b: Span) -> bool {
    a.start <= b.end && b.start <= a.end
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transpositions_and_typos_are_close() {
        assert_eq!(distance("wrok", "work"), 1);
        assert_eq!(distance("sucess", "success"), 1);
        assert_eq!(distance("", "abc"), 3);
        assert_eq!(closest("sucess", ["error", "success"]), Some("success"));
        assert_eq!(closest("Success", ["success", "error"]), Some("success"));
        assert_eq!(closest("xyz", ["success", "error"]), None);
    }
}
