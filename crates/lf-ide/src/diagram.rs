//! State-machine diagrams from the AST: Mermaid `stateDiagram-v2` (the `lfc/stateMachineDiagram`
//! request, parity with RIDE's Mermaid view) and Graphviz DOT (`lfc graph --format dot`).
//! States nest as composites, `-->` becomes `[*] -->`, port connections are labelled edges, a
//! barrier is a fork with an edge to each target, and a child's ports without `->` end it.

use lf_syntax::ast::{self, StateKind};
use std::fmt::Write;

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Format {
    Mermaid,
    Dot,
}

#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum DiagramError {
    #[error("the file defines no state machine")]
    NoRoot,
    #[error("no state `{0}` in this file")]
    NoState(String),
}

/// The state at a dotted path; the root's name may be given first or left out.
pub fn find<'a>(
    file: &'a ast::File,
    path: Option<&str>,
) -> Result<(Vec<String>, &'a ast::State), DiagramError> {
    let root = file.root.as_ref().ok_or(DiagramError::NoRoot)?;
    let Some(path) = path.map(str::trim).filter(|p| !p.is_empty()) else {
        return Ok((vec![root.name.text.clone()], root));
    };
    let mut names: Vec<&str> = path.split('.').map(str::trim).collect();
    if names.first() == Some(&root.name.text.as_str()) {
        names.remove(0);
    }
    let mut state = root;
    let mut full = vec![root.name.text.clone()];
    for name in names {
        state = state
            .children()
            .find(|c| c.name.text == name)
            .ok_or_else(|| DiagramError::NoState(path.to_string()))?;
        full.push(name.to_string());
    }
    Ok((full, state))
}

pub fn render(
    file: &ast::File,
    path: Option<&str>,
    format: Format,
) -> Result<String, DiagramError> {
    let (full, state) = find(file, path)?;
    Ok(match format {
        Format::Mermaid => mermaid(state, &full),
        Format::Dot => dot(state, &full),
    })
}

fn id(path: &[String]) -> String {
    path.join("__")
}

fn label(state: &ast::State) -> String {
    match &state.kind {
        StateKind::Link(link) => match &link.target {
            ast::LinkTarget::Static(target) => format!("{} ← {}", state.name.text, target.text),
            ast::LinkTarget::Dynamic(_) => format!("{} ← (dynamic)", state.name.text),
        },
        _ => state.name.text.clone(),
    }
}

/// Mermaid text for `state` (whose path from the root is `path`).
pub fn mermaid(state: &ast::State, path: &[String]) -> String {
    let mut out = String::from("stateDiagram-v2\n");
    mermaid_state(state, path, 1, &mut out);
    out
}

fn mermaid_state(state: &ast::State, path: &[String], depth: usize, out: &mut String) {
    let indent = "  ".repeat(depth);
    let me = id(path);
    let quoted = label(state).replace('"', "'");
    match &state.kind {
        StateKind::Barrier(_) => {
            let _ = writeln!(out, "{indent}state {me} <<fork>>");
        }
        StateKind::Inline(body) if body.children().next().is_some() => {
            let _ = writeln!(out, "{indent}state \"{quoted}\" as {me} {{");
            let inner = "  ".repeat(depth + 1);
            for child in body.children() {
                let mut child_path = path.to_vec();
                child_path.push(child.name.text.clone());
                if child.first.is_some() {
                    let _ = writeln!(out, "{inner}[*] --> {}", id(&child_path));
                }
                mermaid_state(child, &child_path, depth + 1, out);
            }
            for child in body.children() {
                edges(child, path, &mut |from, to, port| {
                    let _ = match (to, port) {
                        (Some(to), Some(port)) => writeln!(out, "{inner}{from} --> {to} : {port}"),
                        (Some(to), None) => writeln!(out, "{inner}{from} --> {to}"),
                        (None, Some(port)) => writeln!(out, "{inner}{from} --> [*] : {port}"),
                        (None, None) => Ok(()),
                    };
                });
            }
            let _ = writeln!(out, "{indent}}}");
        }
        _ => {
            let _ = writeln!(out, "{indent}state \"{quoted}\" as {me}");
        }
    }
}

/// Receives (from, to, port) for each edge; `to` is `None` for a port that ends the child.
type EdgeSink<'a> = dyn FnMut(String, Option<String>, Option<&str>) + 'a;

/// The edges leaving `child` inside its parent at `parent`: port connections, barrier edges
/// and ports without `->` (which end the child; `to` is `None`).
fn edges(child: &ast::State, parent: &[String], emit: &mut EdgeSink) {
    let mut from_path = parent.to_vec();
    from_path.push(child.name.text.clone());
    let from = id(&from_path);
    let sibling = |name: &str| {
        let mut p = parent.to_vec();
        p.push(name.to_string());
        id(&p)
    };
    match &child.kind {
        StateKind::Barrier(barrier) => {
            for target in &barrier.targets {
                emit(from.clone(), Some(sibling(&target.name.text)), None);
            }
        }
        _ => {
            for port in child.ports() {
                let to = port.target.as_ref().map(|t| sibling(&t.name.text));
                emit(from.clone(), to, Some(&port.name.text));
            }
        }
    }
}

fn dot_quote(text: &str) -> String {
    format!("\"{}\"", text.replace('\\', "\\\\").replace('"', "\\\""))
}

/// Graphviz DOT for `state`: composites are clusters entered through their start point.
pub fn dot(state: &ast::State, path: &[String]) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "digraph {} {{", dot_quote(&id(path)));
    out.push_str("  compound=true;\n  node [shape=box, style=rounded];\n");
    dot_state(state, path, 1, &mut out);
    out.push_str("}\n");
    out
}

fn is_composite(state: &ast::State) -> bool {
    state.body().is_some_and(|b| b.children().next().is_some())
}

fn dot_state(state: &ast::State, path: &[String], depth: usize, out: &mut String) {
    let indent = "  ".repeat(depth);
    let me = id(path);
    match &state.kind {
        StateKind::Barrier(_) => {
            let _ = writeln!(
                out,
                "{indent}{} [shape=box, style=filled, fillcolor=black, fontcolor=white, height=0.2, label={}];",
                dot_quote(&me),
                dot_quote(&state.name.text)
            );
        }
        StateKind::Inline(body) if is_composite(state) => {
            let _ = writeln!(
                out,
                "{indent}subgraph {} {{",
                dot_quote(&format!("cluster_{me}"))
            );
            let inner = "  ".repeat(depth + 1);
            let _ = writeln!(out, "{inner}label={};", dot_quote(&label(state)));
            let start = format!("{me}__start");
            let _ = writeln!(
                out,
                "{inner}{} [shape=point, label=\"\"];",
                dot_quote(&start)
            );
            for child in body.children() {
                let mut child_path = path.to_vec();
                child_path.push(child.name.text.clone());
                dot_state(child, &child_path, depth + 1, out);
                if child.first.is_some() {
                    let (target, attrs) = dot_endpoint(child, &child_path, "lhead");
                    let _ = writeln!(
                        out,
                        "{inner}{} -> {}{};",
                        dot_quote(&start),
                        dot_quote(&target),
                        attrs
                    );
                }
            }
            let mut end_needed = false;
            for child in body.children() {
                let mut child_path = path.to_vec();
                child_path.push(child.name.text.clone());
                let (from, from_attr) = dot_endpoint(child, &child_path, "ltail");
                edges(child, path, &mut |_, to, port| {
                    let mut attrs: Vec<String> = Vec::new();
                    if !from_attr.is_empty() {
                        attrs.push(
                            from_attr
                                .trim_start_matches(" [")
                                .trim_end_matches(']')
                                .to_string(),
                        );
                    }
                    let target = match &to {
                        Some(to) => {
                            let name = to.rsplit("__").next().unwrap_or(to);
                            match body.children().find(|c| c.name.text == name) {
                                Some(target_state) => {
                                    let (t, a) = dot_endpoint(
                                        target_state,
                                        &{
                                            let mut p = path.to_vec();
                                            p.push(name.to_string());
                                            p
                                        },
                                        "lhead",
                                    );
                                    if !a.is_empty() {
                                        attrs.push(
                                            a.trim_start_matches(" [")
                                                .trim_end_matches(']')
                                                .to_string(),
                                        );
                                    }
                                    t
                                }
                                None => to.clone(),
                            }
                        }
                        None => {
                            end_needed = true;
                            format!("{me}__end")
                        }
                    };
                    if let Some(port) = port {
                        attrs.push(format!("label={}", dot_quote(port)));
                    }
                    let attrs = if attrs.is_empty() {
                        String::new()
                    } else {
                        format!(" [{}]", attrs.join(", "))
                    };
                    let _ = writeln!(
                        out,
                        "{inner}{} -> {}{};",
                        dot_quote(&from),
                        dot_quote(&target),
                        attrs
                    );
                });
            }
            if end_needed {
                let _ = writeln!(
                    out,
                    "{inner}{} [shape=doublecircle, label=\"\", width=0.15];",
                    dot_quote(&format!("{me}__end"))
                );
            }
            let _ = writeln!(out, "{indent}}}");
        }
        _ => {
            let _ = writeln!(
                out,
                "{indent}{} [label={}];",
                dot_quote(&me),
                dot_quote(&label(state))
            );
        }
    }
}

/// The node an edge attaches to: a composite's start point (with `lhead`/`ltail`), else the
/// state's own node.
fn dot_endpoint(state: &ast::State, path: &[String], attr: &str) -> (String, String) {
    let me = id(path);
    if is_composite(state) {
        (
            format!("{me}__start"),
            format!(" [{attr}={}]", dot_quote(&format!("cluster_{me}"))),
        )
    } else {
        (me, String::new())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SOURCE: &str = "m {\n  port done child(\"c\").port(\"ok\")\n  --> a { port go true -> b }\n  barrier b { -> c -> d }\n  c <- lib { port ok }\n  d { port stop true\n    --> e { port p true }\n  }\n}\n";

    #[test]
    fn mermaid_shows_first_children_connections_forks_and_ends() {
        let parse = lf_syntax::parse(SOURCE);
        let text = render(&parse.file, None, Format::Mermaid).unwrap();
        assert_eq!(
            text,
            "stateDiagram-v2\n  state \"m\" as m {\n    [*] --> m__a\n    state \"a\" as m__a\n    state m__b <<fork>>\n    state \"c ← lib\" as m__c\n    state \"d\" as m__d {\n      [*] --> m__d__e\n      state \"e\" as m__d__e\n      m__d__e --> [*] : p\n    }\n    m__a --> m__b : go\n    m__b --> m__c\n    m__b --> m__d\n    m__c --> [*] : ok\n    m__d --> [*] : stop\n  }\n"
        );
    }

    #[test]
    fn a_state_path_selects_a_subtree_with_or_without_the_root_name() {
        let parse = lf_syntax::parse(SOURCE);
        let a = render(&parse.file, Some("d"), Format::Mermaid).unwrap();
        let b = render(&parse.file, Some("m.d"), Format::Mermaid).unwrap();
        assert_eq!(a, b);
        assert!(a.contains("state \"d\" as m__d {"));
        assert_eq!(
            render(&parse.file, Some("d.x"), Format::Mermaid),
            Err(DiagramError::NoState("d.x".into()))
        );
        assert_eq!(
            render(&lf_syntax::parse("").file, None, Format::Dot),
            Err(DiagramError::NoRoot)
        );
    }

    #[test]
    fn dot_uses_clusters_for_composites() {
        let parse = lf_syntax::parse(SOURCE);
        let text = render(&parse.file, None, Format::Dot).unwrap();
        assert!(text.starts_with("digraph \"m\" {\n"));
        assert!(text.contains("subgraph \"cluster_m__d\" {"));
        assert!(text.contains("\"m__a\" -> \"m__b\" [label=\"go\"];"));
        assert!(text.contains("\"m__b\" -> \"m__d__start\" [lhead=\"cluster_m__d\"];"));
        assert!(text.ends_with("}\n"));
    }
}
