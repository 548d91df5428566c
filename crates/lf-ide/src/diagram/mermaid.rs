//! Mermaid `stateDiagram-v2` text of a [`Node`] tree: composites are `state … { }` blocks,
//! `[*] -->` marks the first child, exits are small `port` states inside their owner, barriers
//! are dark `barrier` states (a `<<fork>>` bar would hide the barrier's name), links say what
//! they link to.

use super::model::{Kind, Node, To};
use std::fmt::Write;

/// The classes that the nodes use; the colours read on light and dark backgrounds.
const CLASSES: &str = "  classDef port fill:#fff8e1,stroke:#b26a00,color:#5d3a00,font-size:12px\n  classDef barrier fill:#37474f,stroke:#263238,color:#fff\n  classDef link fill:#e3f2fd,stroke:#1565c0,color:#0d47a1\n";

pub fn render(top: &Node) -> String {
    let mut out = String::from("stateDiagram-v2\n");
    out.push_str(CLASSES);
    node(top, true, 1, &mut out);
    let mut classes: Vec<(&str, Vec<&str>)> =
        vec![("port", vec![]), ("barrier", vec![]), ("link", vec![])];
    for n in top.walk() {
        let class = match n.kind {
            Kind::Barrier => Some(1),
            Kind::Link(_) => Some(2),
            Kind::State => None,
        };
        if let Some(index) = class {
            classes[index].1.push(&n.id);
        }
        // Only boxes have exits (see `model::build`).
        classes[0].1.extend(n.exits.iter().map(|e| e.id.as_str()));
    }
    for (class, ids) in classes {
        if !ids.is_empty() {
            let _ = writeln!(out, "  class {} {class}", ids.join(","));
        }
    }
    out
}

fn label(node: &Node) -> String {
    let text = match &node.kind {
        Kind::Link(target) => format!("{} ← {target}", node.name),
        Kind::State | Kind::Barrier => node.name.clone(),
    };
    text.replace('"', "'")
}

fn node(node: &Node, top: bool, depth: usize, out: &mut String) {
    let indent = "  ".repeat(depth);
    if !node.is_box(top) {
        let _ = writeln!(out, "{indent}state \"{}\" as {}", label(node), node.id);
        return;
    }
    let inner = "  ".repeat(depth + 1);
    let _ = writeln!(out, "{indent}state \"{}\" as {} {{", label(node), node.id);
    for child in &node.children {
        if child.first {
            let _ = writeln!(out, "{inner}[*] --> {}", child.id);
        }
        self::node(child, false, depth + 1, out);
    }
    for exit in &node.exits {
        let _ = writeln!(
            out,
            "{inner}state \"{}\" as {}",
            exit.port.replace('"', "'"),
            exit.id
        );
    }
    for edge in &node.edges {
        let (to, label) = match &edge.to {
            To::Node(id) | To::Exit(id) => (id.as_str(), edge.port.clone()),
            To::End => ("[*]", edge.port.clone()),
            To::Missing(name) => {
                let port = edge.port.as_deref().unwrap_or("");
                (
                    "[*]",
                    Some(format!("{port} → {name}?").trim_start().to_string()),
                )
            }
        };
        let _ = match label {
            Some(label) => writeln!(out, "{inner}{} --> {to} : {label}", edge.from),
            None => writeln!(out, "{inner}{} --> {to}", edge.from),
        };
    }
    let _ = writeln!(out, "{indent}}}");
}
