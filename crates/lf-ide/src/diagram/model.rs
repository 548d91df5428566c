//! What a diagram shows, independent of the notation: the states as a tree, each composite with
//! the edges between its children and the exits (its own ports) that those edges may end in.
//!
//! Every port of every state is drawn exactly once, by the parent that holds the state:
//! - a port connected with `->` is an edge to the sibling it activates;
//! - a port without `->` that the parent's own port conditions read (`child("c").port("p")`) is
//!   an edge to each such parent port, drawn as an exit inside the parent;
//! - a port that nobody connects or reads ends the state: an edge to the end marker.
//!
//! A link's ports are its linked machine's root ports (spec §7.2) as far as the caller can
//! resolve the target, plus the ports its body names.

use lf_syntax::ast::{self, StateKind};
use lf_syntax::visit::{self, Visitor};

/// The root ports of the machines that links name, for the diagram to draw a link's ports.
pub trait LinkedMachines {
    /// The port names of machine `target`, in declaration order; `None` when it is not found.
    fn ports(&self, target: &str) -> Option<Vec<String>>;
}

/// No link targets are known: a link shows the ports its body names.
pub struct NoLinks;

impl LinkedMachines for NoLinks {
    fn ports(&self, _target: &str) -> Option<Vec<String>> {
        None
    }
}

#[derive(Clone, PartialEq, Eq, Debug)]
pub enum Kind {
    State,
    /// `name <- target`; the target's text (`(dynamic)` for a dynamic link).
    Link(String),
    Barrier,
}

#[derive(Clone, PartialEq, Eq, Debug)]
pub struct Node {
    /// Unique in the diagram and safe as a Mermaid or DOT identifier: the state path joined by `__`.
    pub id: String,
    /// The state's dotted path from the file's root (`app.pick`), as coverage names it.
    pub path: String,
    pub name: String,
    pub kind: Kind,
    /// Marked `-->` in its parent.
    pub first: bool,
    pub children: Vec<Node>,
    /// This state's own ports, drawn inside it (only when it is drawn as a box of its children,
    /// see [`Node::is_composite`]); the edges of its children may end in them.
    pub exits: Vec<Exit>,
    /// The edges leaving the children, in source order.
    pub edges: Vec<Edge>,
}

#[derive(Clone, PartialEq, Eq, Debug)]
pub struct Exit {
    pub id: String,
    pub port: String,
}

#[derive(Clone, PartialEq, Eq, Debug)]
pub struct Edge {
    /// A child's id.
    pub from: String,
    pub to: To,
    /// The port that fires; `None` for a barrier's edges.
    pub port: Option<String>,
}

#[derive(Clone, PartialEq, Eq, Debug)]
pub enum To {
    /// A sibling of `from` (a child of the same parent).
    Node(String),
    /// One of the parent's exits (the parent's port reads this one).
    Exit(String),
    /// Nobody connects or reads the port: the state just ends.
    End,
    /// `->` names no sibling (LF1006): drawn as an end whose label names the missing state, so
    /// that the diagram invents no node for it.
    Missing(String),
}

impl Node {
    /// Drawn as a box around its children (and exits), not as a single node.
    pub fn is_composite(&self) -> bool {
        !self.children.is_empty()
    }

    /// Drawn as a box holding its children and exits: a composite, or the diagram's top state
    /// when it has ports.
    pub fn is_box(&self, top: bool) -> bool {
        self.is_composite() || (top && !self.exits.is_empty())
    }

    /// Every node of the tree, this one first, depth first in source order.
    pub fn walk(&self) -> Vec<&Node> {
        let mut out = vec![self];
        for child in &self.children {
            out.extend(child.walk());
        }
        out
    }
}

/// The diagram of `state`, whose path from the root is `path`. The top state shows its own ports
/// as exits even when it has no children, so that a diagram always shows how its state ends.
pub fn build(state: &ast::State, path: &[String], links: &dyn LinkedMachines) -> Node {
    let mut node = node(state, path, false, links);
    if node.exits.is_empty() {
        node.exits = exits(state, &node.id);
    }
    node
}

fn id(path: &[String]) -> String {
    path.join("__")
}

fn node(state: &ast::State, path: &[String], first: bool, links: &dyn LinkedMachines) -> Node {
    let me = id(path);
    let kind = match &state.kind {
        StateKind::Inline(_) => Kind::State,
        StateKind::Link(link) => Kind::Link(match &link.target {
            ast::LinkTarget::Static(target) => target.text.clone(),
            ast::LinkTarget::Dynamic(_) => "(dynamic)".to_string(),
        }),
        StateKind::Barrier(_) => Kind::Barrier,
    };
    let mut node = Node {
        id: me.clone(),
        path: path.join("."),
        name: state.name.text.clone(),
        kind,
        first: first || state.first.is_some(),
        children: Vec::new(),
        exits: Vec::new(),
        edges: Vec::new(),
    };
    let StateKind::Inline(body) = &state.kind else {
        return node;
    };
    let children: Vec<&ast::State> = body.children().collect();
    if children.is_empty() {
        return node;
    }
    node.exits = exits(state, &me);
    let sibling = |name: &str| {
        let mut p = path.to_vec();
        p.push(name.to_string());
        id(&p)
    };
    // (parent port, child, child port) for every `child("c").port("p")` in a port condition.
    let mut reads: Vec<(String, String, String)> = Vec::new();
    for own in body.ports() {
        let mut found = Vec::new();
        if let Some(condition) = &own.condition {
            child_ports_read(condition, &mut found);
        }
        reads.extend(
            found
                .into_iter()
                .map(|(c, p)| (own.name.text.clone(), c, p)),
        );
    }
    for child in &children {
        let from = sibling(&child.name.text);
        let mut ports = ports_of(child, links);
        if !ports_known(child, links) {
            // The machine is not at hand: the ports the parent reads exist too.
            for (_, c, p) in &reads {
                if *c == child.name.text && !ports.iter().any(|(name, _)| name == p) {
                    ports.push((p.clone(), None));
                }
            }
        }
        for (port, target) in ports {
            if let Some(target) = target {
                let barrier = matches!(child.kind, StateKind::Barrier(_));
                let known = children.iter().any(|c| c.name.text == target);
                node.edges.push(Edge {
                    from: from.clone(),
                    to: if known {
                        To::Node(sibling(&target))
                    } else {
                        To::Missing(target)
                    },
                    port: (!barrier).then_some(port),
                });
                continue;
            }
            let mut readers: Vec<&str> = reads
                .iter()
                .filter(|(_, c, p)| *c == child.name.text && *p == port)
                .map(|(own, _, _)| own.as_str())
                .collect();
            readers.dedup();
            if readers.is_empty() {
                node.edges.push(Edge {
                    from: from.clone(),
                    to: To::End,
                    port: Some(port.clone()),
                });
            }
            for reader in readers {
                node.edges.push(Edge {
                    from: from.clone(),
                    to: To::Exit(exit_id(&me, reader)),
                    port: Some(port.clone()),
                });
            }
        }
    }
    for child in children {
        let mut child_path = path.to_vec();
        child_path.push(child.name.text.clone());
        node.children
            .push(self::node(child, &child_path, false, links));
    }
    node
}

fn exit_id(owner: &str, port: &str) -> String {
    format!("{owner}__port__{port}")
}

/// A state's own ports as exits (`port` is a keyword, never a state name, so the ids are unique).
fn exits(state: &ast::State, me: &str) -> Vec<Exit> {
    let names: Vec<String> = match &state.kind {
        StateKind::Inline(body) => body.ports().map(|p| p.name.text.clone()).collect(),
        StateKind::Link(link) => link.body.ports().map(|p| p.name.text.clone()).collect(),
        StateKind::Barrier(_) => Vec::new(),
    };
    let mut seen = Vec::new();
    names
        .into_iter()
        .filter(|name| {
            let new = !seen.contains(name);
            seen.push(name.clone());
            new
        })
        .map(|port| Exit {
            id: exit_id(me, &port),
            port,
        })
        .collect()
}

/// (port, `->` target) for every port of `child`; a barrier's targets come with an empty port.
fn ports_of(child: &ast::State, links: &dyn LinkedMachines) -> Vec<(String, Option<String>)> {
    let target = |port: &ast::Port| port.target.as_ref().map(|t| t.name.text.clone());
    match &child.kind {
        StateKind::Inline(body) => body
            .ports()
            .map(|port| (port.name.text.clone(), target(port)))
            .collect(),
        StateKind::Link(link) => {
            let body: Vec<&ast::Port> = link.body.ports().collect();
            let machine = match &link.target {
                ast::LinkTarget::Static(name) => links.ports(&name.text).unwrap_or_default(),
                ast::LinkTarget::Dynamic(_) => Vec::new(),
            };
            let mut out: Vec<(String, Option<String>)> = Vec::new();
            for name in machine {
                // The body connects the machine's port; a port connected twice (LF1017) draws
                // both edges.
                let connected: Vec<&&ast::Port> =
                    body.iter().filter(|p| p.name.text == name).collect();
                if connected.is_empty() {
                    out.push((name, None));
                } else {
                    out.extend(connected.iter().map(|p| (name.clone(), target(p))));
                }
            }
            for port in body {
                if !out.iter().any(|(name, _)| *name == port.name.text) {
                    out.push((port.name.text.clone(), target(port)));
                }
            }
            out
        }
        StateKind::Barrier(barrier) => barrier
            .targets
            .iter()
            .map(|t| (String::new(), Some(t.name.text.clone())))
            .collect(),
    }
}

/// Whether every port of `child` is known: not a link whose machine could not be found.
fn ports_known(child: &ast::State, links: &dyn LinkedMachines) -> bool {
    match &child.kind {
        StateKind::Link(link) => match &link.target {
            ast::LinkTarget::Static(name) => links.ports(&name.text).is_some(),
            ast::LinkTarget::Dynamic(_) => false,
        },
        _ => true,
    }
}

/// Every `child("c").port("p")` in `expr`, as (c, p), in source order.
fn child_ports_read(expr: &ast::Expr, out: &mut Vec<(String, String)>) {
    struct Reads<'o>(&'o mut Vec<(String, String)>);
    impl<'a> Visitor<'a> for Reads<'_> {
        fn visit_expr(&mut self, expr: &'a ast::Expr) {
            match lf_check::model::port_call(expr) {
                Some((child, port)) => self.0.push((child.to_string(), port.to_string())),
                None => visit::walk_expr(self, expr),
            }
        }
        // An anonymous state (LF0021) reads its own children, not the parent's.
        fn visit_body(&mut self, _: &'a ast::StateBody) {}
    }
    Reads(out).visit_expr(expr);
}
