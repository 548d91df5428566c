//! Mermaid `stateDiagram-v2` text of a [`Node`] tree: composites are `state … { }` blocks,
//! `[*] -->` marks the first child, exits are small `port` states inside their owner, barriers
//! are dark `barrier` states (a `<<fork>>` bar would hide the barrier's name), links say what
//! they link to.

use super::coverage::{edge_source, Coverage, Mark};
use super::model::{Kind, Node, To};
use std::fmt::Write;

/// The classes that the nodes use; the colours read on light and dark backgrounds.
const CLASSES: &str = "  classDef port fill:#fff8e1,stroke:#b26a00,color:#5d3a00,font-size:12px\n  classDef barrier fill:#37474f,stroke:#263238,color:#fff\n  classDef link fill:#e3f2fd,stroke:#1565c0,color:#0d47a1\n";

/// The classes of a coverage overlay (the same colours as `diagram.css`'s legend).
const COVERAGE_CLASSES: &str = "  classDef covered fill:#e8f5e9,stroke:#2e7d32,color:#1b5e20\n  classDef never fill:#ffebee,stroke:#c62828,color:#b71c1c,stroke-dasharray:4\n";

pub fn render(top: &Node, coverage: Option<&Coverage>) -> String {
    let mut out = String::from("stateDiagram-v2\n");
    out.push_str(CLASSES);
    if coverage.is_some() {
        out.push_str(COVERAGE_CLASSES);
    }
    node(top, true, 1, coverage, &mut out);
    let mut classes: Vec<(&str, Vec<&str>)> = vec![
        ("port", vec![]),
        ("barrier", vec![]),
        ("link", vec![]),
        ("covered", vec![]),
        ("never", vec![]),
    ];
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
        if let Some(coverage) = coverage {
            // Listed after the kinds' classes, so that their colours win.
            let marks = std::iter::once((n.id.as_str(), coverage.state(n)))
                .chain((n.exits.iter()).map(|e| (e.id.as_str(), coverage.exit(n, &e.port))));
            for (id, mark) in marks {
                match mark {
                    Some(Mark::Covered(_)) => classes[3].1.push(id),
                    Some(Mark::Never) => classes[4].1.push(id),
                    None => {}
                }
            }
        }
    }
    for (class, ids) in classes {
        if !ids.is_empty() {
            let _ = writeln!(out, "  class {} {class}", ids.join(","));
        }
    }
    out
}

fn label(node: &Node, coverage: Option<&Coverage>) -> String {
    let text = match &node.kind {
        Kind::Link(target) => format!("{} ← {target}", node.name),
        Kind::State | Kind::Barrier => node.name.clone(),
    };
    let mark = coverage.and_then(|c| c.state(node));
    Mark::label(mark, Some(text))
        .unwrap_or_default()
        .replace('"', "'")
}

fn node(node: &Node, top: bool, depth: usize, coverage: Option<&Coverage>, out: &mut String) {
    let indent = "  ".repeat(depth);
    let text = label(node, coverage);
    if !node.is_box(top) {
        let _ = writeln!(out, "{indent}state \"{text}\" as {}", node.id);
        return;
    }
    let inner = "  ".repeat(depth + 1);
    let _ = writeln!(out, "{indent}state \"{text}\" as {} {{", node.id);
    for child in &node.children {
        if child.first {
            let _ = writeln!(out, "{inner}[*] --> {}", child.id);
        }
        self::node(child, false, depth + 1, coverage, out);
    }
    for exit in &node.exits {
        let mark = coverage.and_then(|c| c.exit(node, &exit.port));
        let text = Mark::label(mark, Some(exit.port.clone())).unwrap_or_default();
        let _ = writeln!(
            out,
            "{inner}state \"{}\" as {}",
            text.replace('"', "'"),
            exit.id
        );
    }
    for edge in &node.edges {
        let mark = coverage.and_then(|c| c.edge(edge_source(node, edge)?, edge));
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
        let _ = match Mark::label(mark, label) {
            Some(label) => writeln!(out, "{inner}{} --> {to} : {label}", edge.from),
            None => writeln!(out, "{inner}{} --> {to}", edge.from),
        };
    }
    let _ = writeln!(out, "{indent}}}");
}
