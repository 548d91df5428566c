//! Analysis of Lingua Franka workspaces, shared by `lfc check` and the language server.
//! See README.md for the map of modules.

pub mod desk;
pub mod interface;
pub mod lua;
pub mod ty;
pub mod types;

pub use interface::{MachineInterface, Machines, Origin};
pub use ty::Ty;
