//! Runs compiled Lingua Franka state machines offline, deterministically, on a virtual clock
//! (spec §7), against a world the user describes. See README.md for the map of modules, the
//! world format and the decisions taken where §7 is silent.
//!
//! ```text
//! Machines (lf-check's link resolution) ──Program::build──▶ Program (nodes)
//! World::load(world.toml) ─────────────────────────────────▶ World
//! Runner::new(program, world, parameter, options) ──start/step──▶ TraceEvents, Snapshot, End
//! ```

pub mod coverage;
// Reads Lua frames (locals, upvalues) through the Lua C API: the one module with `unsafe`.
#[allow(unsafe_code)]
pub mod debug;
pub mod descriptor;
pub mod engine;
pub mod explore;
pub mod expr;
pub mod load;
pub mod lua;
pub mod program;
pub mod properties;
pub mod source;
pub mod testing;
pub mod trace;
pub mod value;
pub mod world;

pub use engine::{Options, Runner, Snapshot};
pub use program::{Loaded, Machines, NodeId, Program};
pub use source::{Location, Place};
pub use trace::{End, ErrorKind, EventKind, RunError, TraceEvent};
pub use value::Value;
pub use world::{World, WorldError};
