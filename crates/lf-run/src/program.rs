//! A machine ready to run: the compiled tree with every link replaced by the machine it names
//! (spec §7.2.2), flattened into nodes with ids. Stubs from the world replace linked machines;
//! a link target that is neither found nor stubbed becomes a `Missing` node, an error only
//! when a run activates it.

use crate::source::SourceMap;
use lf_model::model::{Body, Child, Expr, State};
use lf_model::Root;
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;

/// How deep links may nest: a library cycle (impossible in checked sources) ends here.
const MAX_DEPTH: usize = 64;

#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Debug)]
pub struct NodeId(pub u32);

impl NodeId {
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// A machine as a loader found it.
#[derive(Clone, Debug)]
pub struct Loaded {
    pub root: Root,
    /// The `.lf` file or the JSON / `.bundle` it came from.
    pub file: Option<PathBuf>,
    /// Positions, for a machine compiled from source.
    pub source: Option<Arc<SourceMap>>,
}

/// Finds machines by name, as `lfc check` resolves links.
pub trait Machines {
    fn load(&self, name: &str) -> Result<Option<Loaded>, String>;
    /// Whether the world replaces `name` by a stub (asked before loading).
    fn is_stubbed(&self, _name: &str) -> bool {
        false
    }
}

/// One machine of the program (the run's root and every linked one).
#[derive(Clone, Debug)]
pub struct MachineInfo {
    pub name: String,
    pub file: Option<PathBuf>,
    pub source: Option<Arc<SourceMap>>,
}

#[derive(Clone, Debug)]
pub enum NodeKind {
    State(StateNode),
    /// A barrier: `incoming` counts the connections into it (a `first` barrier counts one).
    Barrier {
        incoming: usize,
        targets: Vec<NodeId>,
    },
    /// A linked machine the world replaces.
    Stub {
        machine: String,
    },
    /// A linked machine that was not found and has no stub.
    Missing {
        machine: String,
    },
}

#[derive(Clone, Debug)]
pub struct StateNode {
    pub state: Arc<State>,
    /// Children in the order of `children`.
    pub children: Vec<NodeId>,
    pub first: Option<NodeId>,
    /// (source, port, destination); barrier edges have no port.
    pub connections: Vec<(NodeId, Option<String>, NodeId)>,
}

#[derive(Clone, Debug)]
pub struct Node {
    pub name: String,
    /// Dotted path from the run's root (`app.pick.close`).
    pub path: String,
    pub parent: Option<NodeId>,
    pub kind: NodeKind,
    /// The `where` value, evaluated in the parent's scope at activation.
    pub parameter: Expr,
    /// Defaults under it: the root `where`s of the machines this node links (outermost last).
    pub defaults: Vec<Expr>,
    /// The machine whose scripts and conditions the node runs.
    pub machine: usize,
    /// The state's path inside that machine (for chunk names and positions).
    pub local_path: String,
    /// The machine and path where the node's `where` is written (the parent's).
    pub where_machine: Option<(usize, String)>,
}

impl Node {
    pub fn state(&self) -> Option<&StateNode> {
        match &self.kind {
            NodeKind::State(state) => Some(state),
            _ => None,
        }
    }
}

#[derive(Clone, Debug)]
pub struct Program {
    pub nodes: Vec<Node>,
    pub machines: Vec<MachineInfo>,
}

#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    #[error("machine `{0}` was not found")]
    NotFound(String),
    #[error("cannot load machine `{name}`: {detail}")]
    Load { name: String, detail: String },
    #[error("links nest deeper than {MAX_DEPTH} at `{0}` (a cycle of library machines?)")]
    TooDeep(String),
}

impl Program {
    pub const ROOT: NodeId = NodeId(0);

    /// Builds the program of machine `name` with `machines`.
    pub fn build(name: &str, machines: &dyn Machines) -> Result<Program, BuildError> {
        let mut builder = Builder {
            machines,
            program: Program {
                nodes: Vec::new(),
                machines: Vec::new(),
            },
            loaded: HashMap::new(),
        };
        let Some(machine) = builder.machine(name)? else {
            return Err(BuildError::NotFound(name.to_string()));
        };
        let root = builder.program.machines[machine].name.clone();
        builder.add_machine_node(root, None, Expr::empty_struct(), None, machine, 0)?;
        Ok(builder.program)
    }

    pub fn node(&self, id: NodeId) -> &Node {
        &self.nodes[id.index()]
    }

    pub fn root(&self) -> &Node {
        &self.nodes[0]
    }

    /// The node at a dotted path from the root (`app.pick`).
    pub fn find(&self, path: &str) -> Option<NodeId> {
        self.nodes
            .iter()
            .position(|n| n.path == path)
            .map(|i| NodeId(i as u32))
    }

    /// A state path as tests and properties write it, from the root's name or below the root
    /// (`pick.close` is `app.pick.close`), as the dotted path [`Program::find`] takes.
    pub fn full_path(&self, written: &str) -> String {
        let root = &self.root().path;
        if written == root || written.starts_with(&format!("{root}.")) {
            written.to_string()
        } else {
            format!("{root}.{written}")
        }
    }

    /// The child `name` of `parent`.
    pub fn child(&self, parent: NodeId, name: &str) -> Option<NodeId> {
        let state = self.node(parent).state()?;
        state
            .children
            .iter()
            .copied()
            .find(|c| self.node(*c).name == name)
    }
}

struct Builder<'a> {
    machines: &'a dyn Machines,
    program: Program,
    /// Loaded machines by name: index into `program.machines` and the root.
    loaded: HashMap<String, Option<(usize, Arc<Root>)>>,
}

impl Builder<'_> {
    /// Loads `name` once; `None` when not found.
    fn machine(&mut self, name: &str) -> Result<Option<usize>, BuildError> {
        Ok(self.machine_root(name)?.map(|(i, _)| i))
    }

    fn machine_root(&mut self, name: &str) -> Result<Option<(usize, Arc<Root>)>, BuildError> {
        if let Some(known) = self.loaded.get(name) {
            return Ok(known.clone());
        }
        let loaded = self
            .machines
            .load(name)
            .map_err(|detail| BuildError::Load {
                name: name.to_string(),
                detail,
            })?;
        let entry = loaded.map(|loaded| {
            self.program.machines.push(MachineInfo {
                name: name.to_string(),
                file: loaded.file,
                source: loaded.source,
            });
            (self.program.machines.len() - 1, Arc::new(loaded.root))
        });
        self.loaded.insert(name.to_string(), entry.clone());
        Ok(entry)
    }

    fn push(&mut self, node: Node) -> NodeId {
        self.program.nodes.push(node);
        NodeId(self.program.nodes.len() as u32 - 1)
    }

    fn path_of(&self, parent: Option<NodeId>, name: &str) -> String {
        match parent {
            Some(p) => format!("{}.{name}", self.program.nodes[p.index()].path),
            None => name.to_string(),
        }
    }

    /// A node running machine `machine` (its root state, root links followed).
    fn add_machine_node(
        &mut self,
        name: String,
        parent: Option<NodeId>,
        parameter: Expr,
        where_machine: Option<(usize, String)>,
        machine: usize,
        depth: usize,
    ) -> Result<NodeId, BuildError> {
        let mut current = machine;
        let mut defaults = Vec::new();
        let mut hops = 0;
        let state = loop {
            let machine_name = self.program.machines[current].name.clone();
            let Some((_, root)) = self.machine_root(&machine_name)? else {
                return Err(BuildError::NotFound(machine_name));
            };
            defaults.push(root.parameter.clone());
            match &root.body {
                Body::State(state) => break Arc::new((**state).clone()),
                Body::Link(target) => {
                    hops += 1;
                    if hops > MAX_DEPTH {
                        return Err(BuildError::TooDeep(target.clone()));
                    }
                    match self.machine(target)? {
                        Some(next) => current = next,
                        None => {
                            let path = self.path_of(parent, &name);
                            return Ok(self.push(Node {
                                name,
                                path,
                                parent,
                                kind: NodeKind::Missing {
                                    machine: target.clone(),
                                },
                                parameter,
                                defaults,
                                machine: current,
                                local_path: machine_name,
                                where_machine,
                            }));
                        }
                    }
                }
            }
        };
        defaults.reverse();
        let local_path = self.program.machines[current].name.clone();
        let path = self.path_of(parent, &name);
        let id = self.push(Node {
            name,
            path,
            parent,
            kind: NodeKind::Barrier {
                incoming: 0,
                targets: Vec::new(),
            },
            parameter,
            defaults,
            machine: current,
            local_path: local_path.clone(),
            where_machine,
        });
        self.add_body(id, state, current, local_path, depth)?;
        Ok(id)
    }

    /// Fills node `id` with `state`'s children and connections.
    fn add_body(
        &mut self,
        id: NodeId,
        state: Arc<State>,
        machine: usize,
        local_path: String,
        depth: usize,
    ) -> Result<(), BuildError> {
        if depth > MAX_DEPTH {
            return Err(BuildError::TooDeep(
                self.program.nodes[id.index()].path.clone(),
            ));
        }
        let mut children = Vec::new();
        for (child_name, child) in state.children.iter() {
            let child_id = self.add_child(id, child_name, child, machine, &local_path, depth)?;
            children.push((child_name.to_string(), child_id));
        }
        let by_name = |name: &str| children.iter().find(|(n, _)| n == name).map(|(_, id)| *id);
        let connections: Vec<(NodeId, Option<String>, NodeId)> = state
            .connections
            .iter()
            .filter_map(|c| {
                Some((
                    by_name(&c.source)?,
                    c.port.clone(),
                    by_name(&c.destination)?,
                ))
            })
            .collect();
        let first = state.first.as_deref().and_then(by_name);
        // Barriers: their incoming edges and targets.
        for (_, child) in &children {
            if let NodeKind::Barrier { .. } = self.program.nodes[child.index()].kind {
                let incoming = connections.iter().filter(|c| c.2 == *child).count()
                    + usize::from(first == Some(*child));
                let targets = connections
                    .iter()
                    .filter(|c| c.0 == *child && c.1.is_none())
                    .map(|c| c.2)
                    .collect();
                self.program.nodes[child.index()].kind = NodeKind::Barrier { incoming, targets };
            }
        }
        self.program.nodes[id.index()].kind = NodeKind::State(StateNode {
            state,
            children: children.into_iter().map(|(_, id)| id).collect(),
            first,
            connections,
        });
        Ok(())
    }

    fn add_child(
        &mut self,
        parent: NodeId,
        name: &str,
        child: &Child,
        machine: usize,
        parent_path: &str,
        depth: usize,
    ) -> Result<NodeId, BuildError> {
        let path = self.path_of(Some(parent), name);
        let local_path = format!("{parent_path}.{name}");
        let where_machine = Some((machine, parent_path.to_string()));
        let barrier = |kind| Node {
            name: name.to_string(),
            path: path.clone(),
            parent: Some(parent),
            kind,
            parameter: Expr::empty_struct(),
            defaults: Vec::new(),
            machine,
            local_path: local_path.clone(),
            where_machine: where_machine.clone(),
        };
        match child {
            Child::Barrier { .. } => Ok(self.push(barrier(NodeKind::Barrier {
                incoming: 0,
                targets: Vec::new(),
            }))),
            Child::Machine {
                parameter,
                body: Body::State(state),
                ..
            } => {
                let mut node = barrier(NodeKind::Barrier {
                    incoming: 0,
                    targets: Vec::new(),
                });
                node.parameter = parameter.clone();
                let id = self.push(node);
                self.add_body(
                    id,
                    Arc::new((**state).clone()),
                    machine,
                    local_path,
                    depth + 1,
                )?;
                Ok(id)
            }
            Child::Machine {
                parameter,
                body: Body::Link(target),
                ..
            } => {
                let stand_in = |kind| {
                    let mut node = barrier(kind);
                    node.parameter = parameter.clone();
                    node
                };
                if self.machines.is_stubbed(target) {
                    return Ok(self.push(stand_in(NodeKind::Stub {
                        machine: target.clone(),
                    })));
                }
                match self.machine(target)? {
                    Some(linked) => self.add_machine_node(
                        name.to_string(),
                        Some(parent),
                        parameter.clone(),
                        where_machine,
                        linked,
                        depth + 1,
                    ),
                    None => Ok(self.push(stand_in(NodeKind::Missing {
                        machine: target.clone(),
                    }))),
                }
            }
        }
    }
}
