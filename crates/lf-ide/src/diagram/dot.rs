//! Graphviz DOT of a [`Node`] tree: composites are clusters entered through a start point (edges
//! to and from a cluster attach to that point with `lhead`/`ltail`), exits are small `cds`
//! shapes inside their owner, barriers are black bars with their name, ends are double circles.

use super::model::{Kind, Node, To};
use std::fmt::Write;

pub fn render(top: &Node) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "digraph {} {{", quote(&top.id));
    out.push_str("  compound=true;\n  node [shape=box, style=rounded];\n");
    node(top, true, 1, &mut out);
    out.push_str("}\n");
    out
}

fn quote(text: &str) -> String {
    format!("\"{}\"", text.replace('\\', "\\\\").replace('"', "\\\""))
}

fn label(node: &Node) -> String {
    match &node.kind {
        Kind::Link(target) => format!("{} ← {target}", node.name),
        Kind::State | Kind::Barrier => node.name.clone(),
    }
}

fn start(node: &Node) -> String {
    format!("{}__start", node.id)
}

fn node(node: &Node, top: bool, depth: usize, out: &mut String) {
    let indent = "  ".repeat(depth);
    if !node.is_box(top) {
        let attrs = match node.kind {
            Kind::Barrier => {
                ", shape=box, style=filled, fillcolor=black, fontcolor=white, height=0.2"
            }
            _ => "",
        };
        let _ = writeln!(
            out,
            "{indent}{} [label={}{attrs}];",
            quote(&node.id),
            quote(&label(node))
        );
        return;
    }
    let inner = "  ".repeat(depth + 1);
    let _ = writeln!(
        out,
        "{indent}subgraph {} {{",
        quote(&format!("cluster_{}", node.id))
    );
    let _ = writeln!(out, "{inner}label={};", quote(&label(node)));
    let _ = writeln!(
        out,
        "{inner}{} [shape=point, label=\"\"];",
        quote(&start(node))
    );
    for child in &node.children {
        self::node(child, false, depth + 1, out);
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
        let _ = writeln!(
            out,
            "{inner}{} [shape=cds, label={}];",
            quote(&exit.id),
            quote(&exit.port)
        );
    }
    let mut end_needed = false;
    for edge in &node.edges {
        let Some(from) = node.children.iter().find(|c| c.id == edge.from) else {
            continue;
        };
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
        if let Some(label) = label {
            attrs.push(format!("label={}", quote(&label)));
        }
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
