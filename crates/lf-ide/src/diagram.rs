//! State-machine diagrams from the AST: Mermaid `stateDiagram-v2` (the `lfc/stateMachineDiagram`
//! request and `lfc graph`), Graphviz DOT, and a self-contained HTML page that draws the Mermaid
//! text offline. [`model`] decides what is drawn (every state, every port once); the other
//! modules only write it down.

pub mod coverage;
pub mod dot;
pub mod html;
pub mod mermaid;
pub mod model;

pub use coverage::Coverage;
pub use model::{LinkedMachines, NoLinks};

/// The ports of the machines a file's links reached, as its semantic model knows them
/// (lf-check's resolution once analysed, the last analysis's just after an edit).
pub struct ModelLinks<'a>(pub &'a lf_check::model::FileModel);

impl LinkedMachines for ModelLinks<'_> {
    fn ports(&self, target: &str) -> Option<Vec<String>> {
        self.0.linked(target)?.ports.clone()
    }
}

use lf_syntax::ast;

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Format {
    Mermaid,
    Dot,
    /// The HTML page (with the Mermaid text inside).
    Html,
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

/// The diagram of `file` (or of the state at `path` in it) in `format`; `links` tells the ports
/// of linked machines.
pub fn render(
    file: &ast::File,
    path: Option<&str>,
    format: Format,
    links: &dyn LinkedMachines,
) -> Result<String, DiagramError> {
    render_covered(file, path, format, links, None)
}

/// [`render`] with what a coverage run reached drawn over it (`lfc graph --coverage`).
pub fn render_covered(
    file: &ast::File,
    path: Option<&str>,
    format: Format,
    links: &dyn LinkedMachines,
    coverage: Option<&Coverage>,
) -> Result<String, DiagramError> {
    let (full, state) = find(file, path)?;
    let top = model::build(state, &full, links);
    Ok(match format {
        Format::Mermaid => mermaid::render(&top, coverage),
        Format::Dot => dot::render(&top, coverage),
        Format::Html => html::page(
            &full.join("."),
            &mermaid::render(&top, coverage),
            coverage.is_some(),
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const SOURCE: &str = "m {\n  port done child(\"c\").port(\"ok\")\n  --> a { port go true -> b }\n  barrier b { -> c -> d }\n  c <- lib { port ok }\n  d { port stop child(\"e\").port(\"p\")\n    --> e { port p true }\n  }\n}\n";

    struct Lib;
    impl LinkedMachines for Lib {
        fn ports(&self, target: &str) -> Option<Vec<String>> {
            (target == "lib").then(|| vec!["ok".to_string(), "error".to_string()])
        }
    }

    #[test]
    fn mermaid_draws_every_port_once() {
        let parse = lf_syntax::parse(SOURCE);
        let text = render(&parse.file, None, Format::Mermaid, &Lib).unwrap();
        let body: String = text
            .lines()
            .filter(|l| !l.contains("classDef"))
            .map(|l| format!("{l}\n"))
            .collect();
        assert_eq!(
            body,
            "stateDiagram-v2\n  state \"m\" as m {\n    [*] --> m__a\n    state \"a\" as m__a\n    state \"b\" as m__b\n    state \"c ← lib\" as m__c\n    state \"d\" as m__d {\n      [*] --> m__d__e\n      state \"e\" as m__d__e\n      state \"stop\" as m__d__port__stop\n      m__d__e --> m__d__port__stop : p\n    }\n    state \"done\" as m__port__done\n    m__a --> m__b : go\n    m__b --> m__c\n    m__b --> m__d\n    m__c --> m__port__done : ok\n    m__c --> [*] : error\n    m__d --> [*] : stop\n  }\n  class m__port__done,m__d__port__stop port\n  class m__b barrier\n  class m__c link\n"
        );
    }

    /// `m` ran twice: `a` took `go`, the barrier fired, `d` ended through `e`'s `p`; the link
    /// `c` was never activated.
    fn covered() -> Coverage {
        let mut coverage = Coverage::default();
        for (state, count) in [("m", 2), ("m.a", 2), ("m.b", 2), ("m.c", 0)] {
            coverage.states.insert(state.into(), count);
        }
        coverage
            .states
            .extend([("m.d".into(), 2), ("m.d.e".into(), 2)]);
        for (state, port, count) in [
            ("m", "done", 0),
            ("m.a", "go", 2),
            ("m.c", "ok", 0),
            ("m.c", "error", 0),
            ("m.d", "stop", 2),
            ("m.d.e", "p", 2),
        ] {
            coverage.ports.insert((state.into(), port.into()), count);
        }
        coverage
    }

    #[test]
    fn mermaid_overlay_counts_states_and_ports_and_marks_the_unreached() {
        let parse = lf_syntax::parse(SOURCE);
        let text =
            render_covered(&parse.file, None, Format::Mermaid, &Lib, Some(&covered())).unwrap();
        for line in [
            "state \"m (2×)\" as m {",
            "state \"c ← lib (never)\" as m__c",
            "state \"done (never)\" as m__port__done",
            "m__a --> m__b : go (2×)",
            "m__b --> m__c : 2×",
            "m__c --> m__port__done : ok (never)",
            "m__d --> [*] : stop (2×)",
            "m__d__e --> m__d__port__stop : p (2×)",
            "class m,m__a,m__b,m__d,m__d__port__stop,m__d__e covered",
            "class m__port__done,m__c never",
        ] {
            assert!(text.contains(line), "{line}\n{text}");
        }
        // Without coverage: the plain diagram.
        let plain = render(&parse.file, None, Format::Mermaid, &Lib).unwrap();
        assert_eq!(
            plain,
            render_covered(&parse.file, None, Format::Mermaid, &Lib, None).unwrap()
        );
        assert!(!plain.contains("covered") && !plain.contains('×'));
    }

    #[test]
    fn dot_overlay_colours_and_dashes() {
        let parse = lf_syntax::parse(SOURCE);
        let text = render_covered(&parse.file, None, Format::Dot, &Lib, Some(&covered())).unwrap();
        for line in [
            "\"m__a\" -> \"m__b\" [label=\"go (2×)\", color=\"#2e7d32\", penwidth=2];",
            "\"m__c\" [label=\"c ← lib (never)\", color=\"#c62828\", style=\"rounded,dashed\"];",
            "\"m__c\" -> \"m__port__done\" [label=\"ok (never)\", color=\"#c62828\", style=\"dashed\"];",
            "\"m__b\" [label=\"b (2×)\", shape=box, style=filled, fillcolor=black, fontcolor=white, height=0.2, color=\"#2e7d32\", penwidth=2];",
            "\"m__port__done\" [shape=cds, label=\"done (never)\", color=\"#c62828\", style=\"rounded,dashed\"];",
        ] {
            assert!(text.contains(line), "{line}\n{text}");
        }
        // A composite's cluster is coloured with statements.
        assert!(
            text.contains("label=\"d (2×)\";\n      color=\"#2e7d32\";\n      penwidth=2;"),
            "{text}"
        );
    }

    #[test]
    fn without_the_linked_machine_a_link_shows_its_body_ports() {
        let parse = lf_syntax::parse(SOURCE);
        let text = render(&parse.file, None, Format::Mermaid, &NoLinks).unwrap();
        assert!(text.contains("m__c --> m__port__done : ok"));
        assert!(!text.contains(": error"));
    }

    #[test]
    fn a_state_path_selects_a_subtree_with_or_without_the_root_name() {
        let parse = lf_syntax::parse(SOURCE);
        let a = render(&parse.file, Some("d"), Format::Mermaid, &NoLinks).unwrap();
        let b = render(&parse.file, Some("m.d"), Format::Mermaid, &NoLinks).unwrap();
        assert_eq!(a, b);
        assert!(a.contains("state \"d\" as m__d {"));
        assert!(a.contains("m__d__e --> m__d__port__stop : p"));
        assert_eq!(
            render(&parse.file, Some("d.x"), Format::Mermaid, &NoLinks),
            Err(DiagramError::NoState("d.x".into()))
        );
        assert_eq!(
            render(&lf_syntax::parse("").file, None, Format::Dot, &NoLinks),
            Err(DiagramError::NoRoot)
        );
    }

    #[test]
    fn a_leaf_on_its_own_shows_its_ports_as_exits() {
        let parse = lf_syntax::parse("m {\n  --> a { port go true }\n}\n");
        let text = render(&parse.file, Some("a"), Format::Mermaid, &NoLinks).unwrap();
        assert!(
            text.contains("state \"a\" as m__a {\n    state \"go\" as m__a__port__go\n  }"),
            "{text}"
        );
    }

    #[test]
    fn a_connection_to_no_sibling_invents_no_state() {
        let parse =
            lf_syntax::parse("m {\n  --> a { port go true -> nope }\n  barrier b { -> gone }\n}\n");
        let mermaid = render(&parse.file, None, Format::Mermaid, &NoLinks).unwrap();
        assert!(mermaid.contains("m__a --> [*] : go → nope?"), "{mermaid}");
        assert!(mermaid.contains("m__b --> [*] : → gone?"), "{mermaid}");
        assert!(
            !mermaid.contains("m__nope") && !mermaid.contains("m__gone"),
            "{mermaid}"
        );
        let dot = render(&parse.file, None, Format::Dot, &NoLinks).unwrap();
        assert!(
            dot.contains("\"m__a\" -> \"m__end\" [label=\"go → nope?\"];"),
            "{dot}"
        );
    }

    #[test]
    fn dot_uses_clusters_for_composites() {
        let parse = lf_syntax::parse(SOURCE);
        let text = render(&parse.file, None, Format::Dot, &Lib).unwrap();
        assert!(text.starts_with("digraph \"m\" {\n"));
        assert!(text.contains("subgraph \"cluster_m__d\" {"));
        assert!(text.contains("\"m__a\" -> \"m__b\" [label=\"go\"];"));
        assert!(text.contains("\"m__b\" -> \"m__d__start\" [lhead=\"cluster_m__d\"];"));
        assert!(text.contains("\"m__c\" -> \"m__port__done\" [label=\"ok\"];"));
        assert!(text.contains("\"m__port__done\" [shape=cds, label=\"done\"];"));
        assert!(text.ends_with("}\n"));
    }
}
