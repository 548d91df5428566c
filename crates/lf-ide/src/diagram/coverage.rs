//! What a coverage run reached, drawn over a diagram (`lfc graph --coverage`): activated states
//! and taken ports marked covered, the others marked never reached, each with its count. Plain
//! data, filled by the caller from `coverage.json` (lfc's `coverage::overlay`).

use super::model::{Edge, Kind, Node};
use std::collections::HashMap;

/// Counts by dotted state path from the file's root (`app.pick`), as `coverage.json` names
/// states. A state or port the run did not know (absent) is drawn without a mark.
#[derive(Clone, Default, Debug, PartialEq, Eq)]
pub struct Coverage {
    /// Activations of each state (a barrier: times it fired).
    pub states: HashMap<String, u64>,
    /// Times each (state path, port) was taken.
    pub ports: HashMap<(String, String), u64>,
}

/// How an element of the diagram was reached.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Mark {
    /// Reached this many times (> 0).
    Covered(u64),
    Never,
}

impl Mark {
    fn of(count: u64) -> Mark {
        if count > 0 {
            Mark::Covered(count)
        } else {
            Mark::Never
        }
    }

    /// The text added to a label: `3×` or `never`.
    pub fn text(self) -> String {
        match self {
            Mark::Covered(count) => format!("{count}×"),
            Mark::Never => "never".into(),
        }
    }

    /// `label (3×)`, or the mark alone for an unlabelled edge.
    pub fn label(mark: Option<Mark>, label: Option<String>) -> Option<String> {
        match (mark, label) {
            (Some(mark), Some(label)) => Some(format!("{label} ({})", mark.text())),
            (Some(mark), None) => Some(mark.text()),
            (None, label) => label,
        }
    }
}

impl Coverage {
    /// The mark of a state.
    pub fn state(&self, node: &Node) -> Option<Mark> {
        self.states.get(&node.path).copied().map(Mark::of)
    }

    /// The mark of `owner`'s own port `port` (an exit drawn inside it).
    pub fn exit(&self, owner: &Node, port: &str) -> Option<Mark> {
        self.port(&owner.path, port)
    }

    /// The mark of an edge leaving `from`: its port taken, or a barrier having fired.
    pub fn edge(&self, from: &Node, edge: &Edge) -> Option<Mark> {
        match (&edge.port, &from.kind) {
            (Some(port), _) => self.port(&from.path, port),
            (None, Kind::Barrier) => self.state(from),
            (None, _) => None,
        }
    }

    fn port(&self, state: &str, port: &str) -> Option<Mark> {
        self.ports
            .get(&(state.to_string(), port.to_string()))
            .copied()
            .map(Mark::of)
    }
}

/// The child of `parent` an edge leaves.
pub fn edge_source<'n>(parent: &'n Node, edge: &Edge) -> Option<&'n Node> {
    parent.children.iter().find(|c| c.id == edge.from)
}
