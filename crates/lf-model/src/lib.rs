//! The compiled Lingua Franka model (spec §5, §6.3): serde types, lowering from the AST, the
//! exact JSON writer, the strict reader, `.bundle` read/write and decompile. See README.md.

pub mod bundle;
pub mod decompile;
pub mod dedent;
pub mod folder;
pub mod interface;
pub mod lower;
pub mod manifest;
pub mod model;
pub mod number;
pub mod read;
pub mod spans;
pub mod write;

pub use decompile::{decompile, DecompileError};
pub use interface::Interface;
pub use lower::{lower, lower_expression, lower_type, lower_with_spans, LowerError};
pub use model::Root;
pub use read::{from_json, ReadError};
pub use write::to_json;
