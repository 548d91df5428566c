//! One module per subcommand.

pub mod bundle;
pub mod compile;
pub mod decompile;
pub mod demo;
pub mod check;
pub mod explain;
pub mod graph;
pub mod lsp;
pub mod parse;
pub mod bundles;
pub mod core;
pub mod push;
pub mod fmt;
