//! `lfc explore`: a search over every world the user's world allows (operations that fail,
//! replies early and late, stubs ending through other ports), checking each run.
//!
//! ```text
//! Setup (program, world, parameter) ─search::search─▶ Tally (runs, states, findings)
//!   ─shrink::shrink─▶ Violation (shortest choices, trace with the choices marked)
//!   ─report─▶ human / JSON lines;  tests::write ─▶ `[[test]]` files pinned to the choices
//! ```

pub mod checks;
pub mod choices;
mod hash;
pub mod report;
pub mod search;
pub mod shrink;
pub mod tests;

use crate::engine::Options;
use crate::program::{Machines, NodeId, NodeKind, Program};
use crate::source::{Part, Place};
use crate::trace::RunError;
use crate::value::Value;
use crate::world::World;
pub use checks::{Finding, Kind};
pub use choices::{Choices, Decision, StubInterface};
use lf_model::model::Body;
use std::collections::BTreeMap;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// What is explored.
pub struct Setup {
    pub program: Arc<Program>,
    pub world: Arc<World>,
    pub parameter: Value,
    pub choices: Choices,
    /// The runs' options (`max_time_ms`: the hang bound).
    pub options: Options,
}

impl Setup {
    pub fn new(
        program: Arc<Program>,
        world: Arc<World>,
        parameter: Value,
        interfaces: BTreeMap<String, StubInterface>,
        max_time_ms: u64,
    ) -> Setup {
        Setup {
            choices: Choices {
                world: (*world).clone(),
                interfaces,
                max_time_ms,
            },
            program,
            world,
            parameter,
            options: Options {
                max_time_ms,
                ..Options::default()
            },
        }
    }
}

/// The search's bounds besides the virtual time.
#[derive(Clone, Debug)]
pub struct Config {
    pub depth: usize,
    pub budget: Duration,
    pub jobs: usize,
    pub max_states: usize,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            depth: 30,
            budget: Duration::from_secs(60),
            jobs: 1,
            max_states: 200_000,
        }
    }
}

/// One violation, shrunk, with the run that shows it.
#[derive(Clone, Debug)]
pub struct Violation {
    pub finding: Finding,
    pub replay: shrink::Replay,
    /// How many explored runs broke this way.
    pub runs: u64,
}

impl Violation {
    pub fn decisions(&self) -> &[Decision] {
        &self.replay.used
    }
}

/// A state or port no explored run reached.
#[derive(Clone, PartialEq, Debug)]
pub struct Dead {
    pub state: String,
    pub port: Option<String>,
    pub place: Option<Place>,
}

/// Everything a search found.
#[derive(Clone, Debug)]
pub struct Report {
    pub machine: String,
    pub runs: u64,
    pub states: u64,
    pub steps: u64,
    pub longest_ms: u64,
    pub wall: Duration,
    /// Why the search did not finish, if it did not.
    pub incomplete: Option<String>,
    pub violations: Vec<Violation>,
    pub dead: Vec<Dead>,
    pub max_time_ms: u64,
    pub depth: usize,
}

impl Report {
    /// The exit code of `lfc explore`: 1 violations, 3 out of budget, 0 clean.
    pub fn exit_code(&self) -> i32 {
        if !self.violations.is_empty() {
            1
        } else if self.incomplete.is_some() {
            3
        } else {
            0
        }
    }
}

/// Searches, then shrinks each violation and collects the dead logic.
pub fn explore(setup: &Setup, config: &Config) -> Result<Report, RunError> {
    let started = Instant::now();
    let bounds = search::Bounds {
        depth: config.depth,
        deadline: started + config.budget,
        max_states: config.max_states,
        jobs: config.jobs,
    };
    let tally = search::search(setup, &bounds)?;
    let mut violations = Vec::new();
    for (finding, decisions, runs) in &tally.found {
        let replay = shrink::shrink(setup, decisions, &finding.identity)?;
        let finding = replay.finding.clone().unwrap_or_else(|| finding.clone());
        violations.push(Violation {
            finding,
            replay,
            runs: *runs,
        });
    }
    let incomplete = tally.stopped.clone().or_else(|| {
        tally
            .depth_cut
            .then(|| format!("the depth bound ({} choice points)", config.depth))
    });
    Ok(Report {
        machine: setup.program.root().name.clone(),
        runs: tally.runs,
        states: tally.states,
        steps: tally.steps,
        longest_ms: tally.longest_ms,
        wall: started.elapsed(),
        incomplete,
        dead: dead(&setup.program, &tally),
        violations,
        max_time_ms: setup.options.max_time_ms,
        depth: config.depth,
    })
}

/// States never activated and ports never left through, in program order.
fn dead(program: &Program, tally: &search::Tally) -> Vec<Dead> {
    let mut out = Vec::new();
    for (index, node) in program.nodes.iter().enumerate() {
        let id = NodeId(index as u32);
        let NodeKind::State(state) = &node.kind else {
            continue;
        };
        if !tally.reached_states.contains(&id) {
            let place = [Part::Entry, Part::Port(0), Part::Action(0)]
                .into_iter()
                .find_map(|part| crate::engine::place(program, id, part, None));
            out.push(Dead {
                state: node.path.clone(),
                port: None,
                place,
            });
            continue;
        }
        for (i, port) in state.state.ports.iter().enumerate() {
            if !tally
                .reached_ports
                .contains(&(node.path.clone(), port.name.clone()))
            {
                out.push(Dead {
                    state: node.path.clone(),
                    port: Some(port.name.clone()),
                    place: crate::engine::place(program, id, Part::Port(i), None),
                });
            }
        }
    }
    out
}

/// The interfaces of the machines the world stubs, where `machines` can load them.
pub fn stub_interfaces(machines: &dyn Machines, world: &World) -> BTreeMap<String, StubInterface> {
    let mut out = BTreeMap::new();
    for name in world.stubs.keys() {
        let mut target = name.clone();
        // A root that is itself a link names the machine that has the ports.
        for _ in 0..8 {
            let Ok(Some(loaded)) = machines.load(&target) else {
                break;
            };
            match &loaded.root.body {
                Body::State(state) => {
                    out.insert(
                        name.clone(),
                        StubInterface {
                            ports: state.ports.iter().map(|p| p.name.clone()).collect(),
                            result_type: Some(state.result_type.clone()),
                        },
                    );
                    break;
                }
                Body::Link(next) => target = next.clone(),
            }
        }
    }
    out
}
