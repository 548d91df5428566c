//! Analysis of Lingua Franka workspaces, shared by `lfc check` and the language server.
//! See README.md for the map of modules.

pub mod interface;
pub mod ty;

pub use interface::{MachineInterface, Machines, Origin};
pub use ty::Ty;
