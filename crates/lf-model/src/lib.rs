//! The compiled Lingua Franka model (spec §5, §6.3): serde types, lowering from the AST, the
//! exact JSON writer, the strict reader, `.bundle` read/write and decompile. See README.md.

pub mod bundle;
pub mod interface;
pub mod model;
pub mod read;

pub use interface::Interface;
pub use model::Root;
pub use read::{from_json, ReadError};
