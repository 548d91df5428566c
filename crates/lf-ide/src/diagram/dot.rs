//! Graphviz DOT of a [`Node`] tree: composites are clusters entered through a start point (edges
//! to and from a cluster attach to that point with `lhead`/`ltail`), exits are small `cds`
//! shapes inside their owner, barriers are black bars with their name, ends are double circles.

use super::coverage::{edge_source, Coverage, Mark};
use super::model::{Kind, Node, To};
use std::fmt::Write;

/// A coverage overlay's colours (as the Mermaid classes'): covered green, never reached red
/// and dashed.
const COVERED: &str = "#2e7d32";
const NEVER: &str = "#c62828";

pub fn render(top: &Node, coverage: Option<&Coverage>) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "digraph {} {{", quote(&top.id));
    out.push_str("  compound=true;\n  node [shape=box, style=rounded];\n");
    node(top, true, 1, coverage, &mut out);
    out.push_str("}\n");
    out
}

fn quote(text: &str) -> String {
    format!("\"{}\"", text.replace('\\', "\\\\").replace('"', "\\\""))
}

fn label(node: &Node, coverage: Option<&Coverage>) -> String {
    let text = match &node.kind {
        Kind::Link(target) => format!("{} ← {target}", node.name),
        Kind::State | Kind::Barrier => node.name.clone(),
    };
    let mark = coverage.and_then(|c| c.state(node));
    Mark::label(mark, Some(text)).unwrap_or_default()
}

/// The attributes of a mark: its colour (and a dashed line for never reached, added to the
/// element's own `style`: `rounded`, a barrier's `filled`, or none).
fn mark_attrs(mark: Option<Mark>, style: &str) -> Vec<String> {
    let style = if style.is_empty() {
        String::new()
    } else {
        format!("{style},")
    };
    match mark {
        None => Vec::new(),
        Some(Mark::Covered(_)) => vec![format!("color=\"{COVERED}\""), "penwidth=2".into()],
        Some(Mark::Never) => vec![
            format!("color=\"{NEVER}\""),
            format!("style=\"{style}dashed\""),
        ],
    }
}

/// `, a=1, b=2` after a node's other attributes.
fn more(attrs: Vec<String>) -> String {
    attrs.iter().map(|a| format!(", {a}")).collect()
}

fn start(node: &Node) -> String {
    format!("{}__start", node.id)
}

fn node(node: &Node, top: bool, depth: usize, coverage: Option<&Coverage>, out: &mut String) {
    let indent = "  ".repeat(depth);
    let mark = coverage.and_then(|c| c.state(node));
    if !node.is_box(top) {
        let barrier = matches!(node.kind, Kind::Barrier);
        let kind = match node.kind {
            Kind::Barrier => {
                ", shape=box, style=filled, fillcolor=black, fontcolor=white, height=0.2"
            }
            _ => "",
        };
        let marked = more(mark_attrs(mark, if barrier { "filled" } else { "rounded" }));
        let _ = writeln!(
            out,
            "{indent}{} [label={}{kind}{marked}];",
            quote(&node.id),
            quote(&label(node, coverage))
        );
        return;
    }
    let inner = "  ".repeat(depth + 1);
    let _ = writeln!(
        out,
        "{indent}subgraph {} {{",
        quote(&format!("cluster_{}", node.id))
    );
    let _ = writeln!(out, "{inner}label={};", quote(&label(node, coverage)));
    for attr in mark_attrs(mark, "") {
        let _ = writeln!(out, "{inner}{attr};");
    }
    let _ = writeln!(
        out,
        "{inner}{} [shape=point, label=\"\"];",
        quote(&start(node))
    );
    for child in &node.children {
        self::node(child, false, depth + 1, coverage, out);
        if child.first {
            let (target, attr) = endpoint(child, "lhead");
            let _ = writeln!(
                out,
                "{inner}{} -> {}{};",
                quote(&start(node)),
                quote(&target),
                brackets(attr)
            );
        }
    }
    for exit in &node.exits {
        let mark = coverage.and_then(|c| c.exit(node, &exit.port));
        let _ = writeln!(
            out,
            "{inner}{} [shape=cds, label={}{}];",
            quote(&exit.id),
            quote(&Mark::label(mark, Some(exit.port.clone())).unwrap_or_default()),
            more(mark_attrs(mark, "rounded"))
        );
    }
    let mut end_needed = false;
    for edge in &node.edges {
        let Some(from) = edge_source(node, edge) else {
            continue;
        };
        let mark = coverage.and_then(|c| c.edge(from, edge));
        let (from, tail) = endpoint(from, "ltail");
        let mut attrs: Vec<String> = tail.into_iter().collect();
        let to = match &edge.to {
            To::Node(id) => match node.children.iter().find(|c| &c.id == id) {
                Some(target) => {
                    let (to, head) = endpoint(target, "lhead");
                    attrs.extend(head);
                    to
                }
                None => id.clone(),
            },
            To::Exit(id) => id.clone(),
            To::End | To::Missing(_) => {
                end_needed = true;
                format!("{}__end", node.id)
            }
        };
        let label = match &edge.to {
            To::Missing(name) => Some(
                format!("{} → {name}?", edge.port.as_deref().unwrap_or(""))
                    .trim_start()
                    .to_string(),
            ),
            _ => edge.port.clone(),
        };
        if let Some(label) = Mark::label(mark, label) {
            attrs.push(format!("label={}", quote(&label)));
        }
        attrs.extend(mark_attrs(mark, ""));
        let _ = writeln!(
            out,
            "{inner}{} -> {}{};",
            quote(&from),
            quote(&to),
            brackets(attrs)
        );
    }
    if end_needed {
        let _ = writeln!(
            out,
            "{inner}{} [shape=doublecircle, label=\"\", width=0.15];",
            quote(&format!("{}__end", node.id))
        );
    }
    let _ = writeln!(out, "{indent}}}");
}

fn brackets(attrs: impl IntoIterator<Item = String>) -> String {
    let attrs: Vec<String> = attrs.into_iter().collect();
    if attrs.is_empty() {
        String::new()
    } else {
        format!(" [{}]", attrs.join(", "))
    }
}

/// The node an edge attaches to: a composite's start point (with `lhead`/`ltail` naming its
/// cluster), else the state's own node.
fn endpoint(node: &Node, attr: &str) -> (String, Option<String>) {
    if node.is_composite() {
        (
            start(node),
            Some(format!("{attr}={}", quote(&format!("cluster_{}", node.id)))),
        )
    } else {
        (node.id.clone(), None)
    }
}
